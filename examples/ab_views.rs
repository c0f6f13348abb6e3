//! Shared rays on and off, views alternated in one process (these machines are noisy):
//! `cargo run --release --example ab_views MESH N`.
use linework::{CameraOptions, LineOptions, Model, WeldOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::open(args[1].as_ref(), &WeldOptions::default()).unwrap();
    let n: usize = args.get(2).map_or(20, |s| s.parse().unwrap());
    let mut lines = LineOptions::default();
    let mut ms = [Vec::new(), Vec::new()];
    let mut rays = [0, 0];
    model.draw(&CameraOptions::default(), &lines).unwrap();
    for i in 0..2 * n {
        let on = i % 2 == 0;
        lines.shared_rays = on;
        let t = std::time::Instant::now();
        let d = model.draw(&CameraOptions::default(), &lines).unwrap();
        ms[on as usize].push(t.elapsed().as_secs_f64() * 1e3);
        rays[on as usize] = d.stats.rays;
    }
    for k in [0, 1] {
        ms[k].sort_by(f64::total_cmp);
        let sum: f64 = ms[k].iter().sum();
        eprintln!(
            "shared rays {}: median {:.2} ms, mean {:.2}, min {:.2}, rays {}",
            k == 1,
            ms[k][n / 2],
            sum / n as f64,
            ms[k][0],
            rays[k]
        );
    }
}
