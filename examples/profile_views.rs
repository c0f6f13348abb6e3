//! Draws one mesh from N views (for profiling the per-view stage):
//! `cargo run --release --example profile_views MESH N`.
use linework::{CameraOptions, LineOptions, Model, WeldOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::open(args[1].as_ref(), &WeldOptions::default()).unwrap();
    let n: usize = args.get(2).map_or(20, |s| s.parse().unwrap());
    let t = std::time::Instant::now();
    let mut ms = Vec::new();
    for _ in 0..n {
        let d = model
            .draw(&CameraOptions::default(), &LineOptions::default())
            .unwrap();
        let s = d.stats.timings_ms;
        ms.push(s.classify + s.visibility + s.chain);
    }
    ms.sort_by(f64::total_cmp);
    eprintln!(
        "median per view {:.2} ms over {n} ({:?} total)",
        ms[n / 2],
        t.elapsed()
    );
}
