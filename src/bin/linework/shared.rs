//! What the commands share. In: the process as it starts, output names, a mesh path; out:
//! the process set up before any thread (allocator, Vulkan layer, interrupts, worker
//! threads), one output path per view (`{view}`, `{n}`), a prepared [`Model`] (with a
//! progress bar on stderr), the bar of views done, and [`Usage`] errors (exit code 2).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};
use std::time::Instant;

use anyhow::Context;
use linework::camera::{Camera, CameraOptions};
use linework::drawing::Drawing;
use linework::mesh::load::LoadOptions;
use linework::mesh::weld::WeldOptions;
use linework::model::{LineOptions, Model};

/// Sets up the process before it parses anything or starts a thread: the Vulkan layer's
/// environment, the allocator's threshold, and the interrupt handler.
pub fn prepare_process() {
    // Mesa's Vulkan device-select layer complains about XDG_RUNTIME_DIR on headless
    // machines; it only orders GPUs, which wgpu does itself. Set before any thread starts.
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    return_freed_memory();
    // SIGINT / SIGTERM: end without leaving a temporary output file (see
    // `output::interrupted`). Without the handler the process would just stop.
    let _ = ctrlc::set_handler(|| linework::output::interrupted());
}

/// Lets glibc hand big freed buffers back to the system. By default it raises its mmap
/// threshold up to 32 MiB after the first big free, so the preprocessing's large
/// temporaries (sort buffers, the BVH builder's arrays) land on the heap and stay in the
/// process after they are freed: on the dragon that is 100 MB of the resident peak and
/// of the memory the model then lives in. A fixed threshold keeps every buffer of 256 KiB
/// or more in its own mapping, returned as soon as it is dropped.
fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before any other thread.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 10);
    }
}

/// `--threads`: the size of the global worker pool, before any parallel work (the pool
/// is built once); `None` keeps one worker per core.
pub fn use_threads(n: Option<u16>) {
    if let Some(n) = n {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build_global();
    }
}

/// A usage error found after parsing: exit code 2, as clap's.
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// The output file of each view: `template` with `{view}` (the view's name) and `{n}`
/// (its 1-based index) replaced. Several views need one of them, and files, not stdout.
pub fn output_paths(
    template: &Path,
    views: &[(String, CameraOptions)],
) -> anyhow::Result<Vec<PathBuf>> {
    let text = template.to_string_lossy();
    let placeholder = text.contains("{view}") || text.contains("{n}");
    if !placeholder {
        if views.len() > 1 {
            return Err(Usage(format!(
                "{} views need an output name with {{view}} or {{n}}, e.g. -o out-{{view}}.svg",
                views.len()
            ))
            .into());
        }
        return Ok(vec![template.to_path_buf()]);
    }
    let paths: Vec<PathBuf> = views
        .iter()
        .enumerate()
        .map(|(k, (name, _))| {
            PathBuf::from(
                text.replace("{view}", name)
                    .replace("{n}", &(k + 1).to_string()),
            )
        })
        .collect();
    let mut sorted = paths.clone();
    sorted.sort();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(Usage(format!(
            "two views would write {}: use {{n}} in the output name",
            w[0].display()
        ))
        .into());
    }
    Ok(paths)
}

/// Fails early, before any work, when the output's folder does not exist.
pub fn check_output_dir(output: &Path) -> anyhow::Result<()> {
    if output.as_os_str() == "-" {
        return Ok(());
    }
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::metadata(dir).with_context(|| {
            format!(
                "{}: cannot write: folder {} does not exist",
                output.display(),
                dir.display()
            )
        })?;
    }
    if output.is_dir() {
        anyhow::bail!("{}: cannot write: it is a folder", output.display());
    }
    Ok(())
}

/// One view's lines in a run of `views` views: the only one is drawn alone (finding
/// only the intersection lines it may show), one of several as the model's views are.
pub fn draw_view(model: &Model, camera: &Camera, lines: &LineOptions, views: usize) -> Drawing {
    if views == 1 {
        model.draw_single_view(camera, lines)
    } else {
        model.draw_with(camera, lines)
    }
}

/// Opens a model, with a bar of the bytes parsed (then a note of the preparing stages)
/// on stderr when it is a terminal and opening takes more than a second. The mesh's
/// warnings go to stderr, one line each.
pub fn open_model(
    path: &Path,
    load: &LoadOptions,
    weld: &WeldOptions,
) -> linework::error::Result<Model> {
    use std::io::IsTerminal;
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let (parsed, done) = (AtomicU64::new(0), AtomicBool::new(false));
    std::thread::scope(|scope| {
        if std::io::stderr().is_terminal() && size > 0 {
            scope.spawn(|| load_bar(size, &parsed, &done));
        }
        let model = Model::load_with_progress(path, load, weld, &parsed, |_| {});
        done.store(true, Relaxed);
        if let Ok(m) = &model {
            for w in &m.mesh.warnings {
                eprintln!("linework: warning: {w}");
            }
        }
        model
    })
}

/// The bar of [`open_model`]: `parsed` of `size` bytes, shown after a second, until
/// `done`.
fn load_bar(size: u64, parsed: &AtomicU64, done: &AtomicBool) {
    let started = Instant::now();
    let bar = indicatif::ProgressBar::hidden();
    bar.set_length(size);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {bytes}/{total_bytes}, {elapsed}")
    {
        bar.set_style(style);
    }
    bar.set_message("loading");
    let mut shown = false;
    while !done.load(Relaxed) {
        let n = parsed.load(Relaxed);
        if !shown && started.elapsed().as_secs_f64() > 1.0 {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            shown = true;
        }
        if n >= size {
            bar.set_message("welding, edge table, BVH");
        }
        bar.set_position(n);
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    bar.finish_and_clear();
}

/// Views done out of all, on stderr when it is a terminal and the work takes more than a
/// second; nothing otherwise.
pub struct Progress {
    bar: indicatif::ProgressBar,
    started: Instant,
    shown: AtomicBool,
}

impl Progress {
    /// A bar of `total` views, hidden until a second has passed.
    pub fn new(total: usize) -> Progress {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(total as u64),
            indicatif::ProgressDrawTarget::hidden(),
        );
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} views, {elapsed} ({eta} left)",
        ) {
            bar.set_style(style);
        }
        Progress {
            bar,
            started: Instant::now(),
            shown: false.into(),
        }
    }

    /// One more view done.
    pub fn inc(&self) {
        use std::io::IsTerminal;
        if !self.shown.load(Relaxed)
            && self.started.elapsed().as_secs_f64() > 1.0
            && std::io::stderr().is_terminal()
            && !self.shown.swap(true, Relaxed)
        {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        self.bar.inc(1);
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
