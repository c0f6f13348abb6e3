//! Draws one mesh N times (for profiling the per-view stage), with the occlusion buffer
//! `auto`, `on` or `off`, and mesh or smooth contours:
//! `cargo run --release --example profile_views MESH N [auto|on|off] [mesh|smooth]`.
//! Prints the median wall time per view and the CPU time per view (user and system,
//! both cores): on a busy virtual machine the wall time moves with the host's load, the
//! CPU time much less.
use linework::{CameraOptions, LineOptions, Model, WeldOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::open(args[1].as_ref(), &WeldOptions::default()).unwrap();
    let n: usize = args.get(2).map_or(20, |s| s.parse().unwrap());
    let occlusion = match args.get(3).map(String::as_str) {
        Some("on") => linework::Occlusion::On,
        Some("off") => linework::Occlusion::Off,
        _ => linework::Occlusion::Auto,
    };
    let contours = match args.get(4).map(String::as_str) {
        Some("smooth") => linework::Contours::Smooth,
        _ => linework::Contours::Mesh,
    };
    let lines = LineOptions {
        occlusion,
        contours,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let cpu0 = cpu_seconds();
    let mut ms = Vec::new();
    let mut stages = Vec::new();
    for _ in 0..n {
        let d = model.draw(&CameraOptions::default(), &lines).unwrap();
        let s = d.stats.timings_ms;
        ms.push(s.classify + s.visibility + s.chain);
        stages.push((s.classify, s.visibility, s.chain));
    }
    eprintln!(
        "first view: classify {:.1}, visibility {:.1}, chain {:.1} ms; last: {:?}",
        stages[0].0,
        stages[0].1,
        stages[0].2,
        stages[n - 1]
    );
    let median = |k: usize| {
        let mut v: Vec<f64> = stages.iter().map(|s| [s.0, s.1, s.2][k]).collect();
        v.sort_by(f64::total_cmp);
        v[n / 2]
    };
    eprintln!(
        "medians: classify {:.2}, visibility {:.2}, chain {:.2} ms",
        median(0),
        median(1),
        median(2)
    );
    let cpu = (cpu_seconds() - cpu0) / n as f64 * 1e3;
    ms.sort_by(f64::total_cmp);
    let d = model.draw(&CameraOptions::default(), &lines).unwrap();
    eprintln!(
        "median per view {:.2} ms (least {:.2}) over {n} ({:?} total; CPU {cpu:.1} ms a view); {} triangles, {} candidates, {} rays",
        ms[n / 2],
        ms[0],
        t.elapsed(),
        d.stats.triangles,
        d.stats.candidate_edges,
        d.stats.rays
    );
}

/// User and system CPU time of this process so far (time stolen by the hypervisor from
/// a virtual machine is not in it, so it is steadier than wall time on a busy host).
fn cpu_seconds() -> f64 {
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `usage` is a valid, writable rusage.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    secs(usage.ru_utime) + secs(usage.ru_stime)
}
