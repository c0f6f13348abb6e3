//! Frame and line timings for `--timings`, printed at exit.

/// Frame and line timings for `--timings`.
#[derive(Default)]
pub(super) struct Stats {
    /// From the start to the first fill on screen, and to the first exact lines.
    pub(super) first_fill_ms: Option<f64>,
    pub(super) first_lines_ms: Option<f64>,
    /// Frames drawn while lines were being computed (drafts), and the others.
    pub(super) frames_ms: Vec<f64>,
    pub(super) resting_ms: Vec<f64>,
    pub(super) last_frame_ms: f64,
    /// From the camera's last change to its exact lines on screen.
    pub(super) latencies_ms: Vec<f64>,
    /// The per-view time of each exact drawing.
    pub(super) lines_ms: Vec<f64>,
}

impl Stats {
    /// Prints the summary on stderr.
    pub(super) fn print(&mut self) {
        let summary = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            match (v.get(v.len() / 2), v.last()) {
                (Some(m), Some(w)) => format!("median {m:.1} ms, worst {w:.1} ms"),
                _ => "none".to_owned(),
            }
        };
        let opt = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.0} ms"));
        eprintln!(
            "linework view: fill shown after {}, exact lines after {}; {} frames while lines were computed ({}), {} with exact lines ({}); lines exact after the camera rests: {}; per view: {}",
            opt(self.first_fill_ms),
            opt(self.first_lines_ms),
            self.frames_ms.len(),
            summary(&mut self.frames_ms),
            self.resting_ms.len(),
            summary(&mut self.resting_ms),
            summary(&mut self.latencies_ms),
            summary(&mut self.lines_ms)
        );
    }
}
