//! What the occlusion buffer of a view costs, rasterised every face or front to back
//! over the BVH (culling), alternated in one process (these machines are noisy):
//! `cargo run --release --example buffer_cost MESH N`. Per way and view: the median
//! build time over N builds and the work counters (the same cells either way).
use linework::classify::classify;
use linework::visibility::{occlusion_buffer, Occlusion};
use linework::{CameraOptions, KindSet, Model, WeldOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::open(args[1].as_ref(), &WeldOptions::default()).unwrap();
    let n: usize = args.get(2).map_or(9, |s| s.parse().unwrap());
    let mut views = vec![CameraOptions::default()];
    views.extend(
        CameraOptions::views_around(model.mesh.center, model.mesh.diagonal)
            .into_iter()
            .skip(1)
            .take(3),
    );
    for (k, view) in views.iter().enumerate() {
        let cam = model.camera(view).unwrap();
        let eye_outside = model.eye_outside(&cam);
        let cls = classify(
            &model.topology,
            &model.mesh.positions,
            &cam,
            30.0,
            KindSet::default(),
            &eye_outside,
            &model.mesh.triangle_objects,
            false,
            None,
        );
        let build = |cull: bool| {
            let t = std::time::Instant::now();
            let b = occlusion_buffer(
                model.scene(),
                &eye_outside,
                &cam,
                &cls,
                cls.candidates.len(),
                Occlusion::Auto,
                cull,
            );
            (t.elapsed().as_secs_f64() * 1e3, b.map(|b| b.work()))
        };
        let mut ms = [Vec::new(), Vec::new()];
        let mut work = [None, None];
        let only = args.get(3).map(|s| s == "cull");
        for i in 0..2 * n {
            let cull = only.unwrap_or(i % 2 == 0);
            let (t, w) = build(cull);
            ms[cull as usize].push(t);
            work[cull as usize] = w;
        }
        for cull in [false, true] {
            let m = &mut ms[cull as usize];
            m.sort_by(f64::total_cmp);
            eprintln!(
                "view {k}, cull {cull}: median {:.1} ms (least {:.1}); {:?}",
                m[n / 2],
                m[0],
                work[cull as usize]
            );
        }
    }
}
