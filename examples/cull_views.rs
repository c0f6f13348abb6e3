//! The occlusion buffer's culling on and off, views alternated in one process (these
//! machines are noisy): `cargo run --release --example cull_views MESH N`. Draws the
//! default view and the views around the model, N times each way, and prints per way
//! the median time of a later view, the median of its occlusion buffer's part, and the
//! buffer's work counters summed over the views.
use linework::{CameraOptions, LineOptions, Model, WeldOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::open(args[1].as_ref(), &WeldOptions::default()).unwrap();
    let n: usize = args.get(2).map_or(5, |s| s.parse().unwrap());
    let mut views = vec![CameraOptions::default()];
    views.extend(
        CameraOptions::views_around(model.mesh.center, model.mesh.diagonal)
            .into_iter()
            .take(3),
    );
    let mut lines = LineOptions::default();
    for v in &views {
        model.draw(v, &lines).unwrap();
    }
    let mut ms = [Vec::new(), Vec::new()];
    let mut work = [linework::occlusion::BufferWork::default(); 2];
    let mut rays = [0, 0];
    for i in 0..2 * n {
        let on = i % 2 == 0;
        lines.cull = on;
        for v in &views {
            let t = std::time::Instant::now();
            let d = model.draw(v, &lines).unwrap();
            ms[on as usize].push(t.elapsed().as_secs_f64() * 1e3);
            if i < 2 {
                work[on as usize] = work[on as usize].plus(&d.stats.occlusion_buffer);
                rays[on as usize] += d.stats.rays;
            }
        }
    }
    for k in [1, 0] {
        ms[k].sort_by(f64::total_cmp);
        let w = &work[k];
        eprintln!(
            "cull {}: median view {:.1} ms; over {} views: {} nodes tested, {} culled, {} faces rasterised, {} cells written, {} candidates culled, {} rays",
            k == 1,
            ms[k][ms[k].len() / 2],
            views.len(),
            w.nodes_tested,
            w.nodes_culled,
            w.faces_rasterised,
            w.cells_written,
            w.candidates_culled,
            rays[k]
        );
    }
}
