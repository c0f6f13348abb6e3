//! What a feature size costs: building the smoothed surface of each level (its filter,
//! then its edge table, BVH and the rest), and a later view drawn from a cached level
//! against a later view of the mesh as it is, alternated in one process:
//! `cargo run --release --example feature_cost MESH [PX …]` (default 3 px).
use std::time::Instant;

use linework::mesh::smooth::smooth;
use linework::model::FeatureSize;
use linework::{CameraOptions, Contours, LineOptions, Model, WeldOptions};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("a mesh");
    let sizes: Vec<f32> = args.map(|a| a.parse().expect("pixels")).collect();
    let sizes = if sizes.is_empty() { vec![3.0] } else { sizes };
    let model = Model::open(path.as_ref(), &WeldOptions::default()).unwrap();
    let cam = model.camera(&CameraOptions::default()).unwrap();
    let plain = LineOptions {
        contours: Contours::Smooth,
        ..Default::default()
    };
    model.draw_with(&cam, &plain);
    for px in sizes {
        let lines = LineOptions {
            feature_size: FeatureSize::Pixels(px),
            ..plain
        };
        let sigma = model.feature_sigma(&cam, lines.feature_size).unwrap();
        let t = Instant::now();
        let s = smooth(&model.topology, &model.mesh.positions, sigma, 40.0);
        let filter_ms = ms(t);
        let t = Instant::now();
        let (_, build_ms) = model.feature_level(sigma, 40.0);
        let level_ms = ms(t);
        // The first view of the level finds its intersection lines.
        let first = model.draw_with(&cam, &lines);
        let (mut at_level, mut as_is) = (Vec::new(), Vec::new());
        for _ in 0..5 {
            let t = Instant::now();
            model.draw_with(&cam, &lines);
            at_level.push(ms(t));
            let t = Instant::now();
            model.draw_with(&cam, &plain);
            as_is.push(ms(t));
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (a, b) = (median(&mut at_level), median(&mut as_is));
        println!(
            "{px} px: σ {sigma}, filter {filter_ms:.0} ms ({} CG steps), level built in {build_ms:.0} ms ({level_ms:.0} ms with the call); first view {:.0} ms; later views {a:.0} ms at the level against {b:.0} ms as is (ratio {:.2}); {} polylines",
            s.steps,
            first.stats.timings_ms.classify + first.stats.timings_ms.visibility + first.stats.timings_ms.chain + first.stats.timings_ms.intersections,
            a / b,
            first.polylines.len()
        );
    }
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
