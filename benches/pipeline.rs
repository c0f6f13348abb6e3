//! Per-stage benchmarks on the real meshes in `../shared/meshes` (criterion):
//! `cargo bench --bench pipeline`. Throughput is in triangles.
//!
//! Groups: `load`, `weld`, `adjacency`, `prepare` (weld + adjacency + BVH), `view`
//! (classify → visibility → chain for the default iso view, drawn again: the steady
//! state of a turntable or the viewer, piercings kept from the view before),
//! `view-first` (the same, as a fresh model's first view), `view-no-occlusion` (`view`
//! with the occlusion buffer off: what it saves), `view-alone` (a fresh model's one
//! view with its intersection lines, as `linework draw` draws a single view: the walk for
//! them pruned by the view's occlusion buffer; `view-first` plus the full walk is what a
//! first view of several costs), `inspect` (the inspection
//! report from a loaded mesh: weld, edge table, histogram; no BVH), and `whole` (load →
//! SVG string, what `linework draw` does minus the file write).

use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use linework::output::{to_svg, SvgOptions};
use linework::weld::weld;
use linework::{load_obj, CameraOptions, LineOptions, Model, Topology, WeldOptions};

const MESHES: [&str; 4] = [
    "stanford-bunny.obj",
    "stanford-dragon.obj",
    "ldraw-car.obj",
    "ldraw-10174-at-st.obj",
];

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(name)
}

fn stages(c: &mut Criterion) {
    for name in MESHES {
        let p = path(name);
        let mesh = load_obj(&p).unwrap();
        let n = mesh.triangles.len() as u64;
        let weld_opts = WeldOptions::default();
        let welded = weld(&mesh, &weld_opts).unwrap();
        let mut model = Model::new(&mesh, &weld_opts).unwrap();
        let cam = model.camera(&CameraOptions::default()).unwrap();
        let lines = LineOptions::default();
        let big = n > 200_000;

        let mut g = c.benchmark_group(name);
        g.throughput(Throughput::Elements(n));
        g.sample_size(if big { 10 } else { 20 });
        g.measurement_time(Duration::from_secs(if big { 8 } else { 4 }));
        g.warm_up_time(Duration::from_secs(1));
        g.bench_function(BenchmarkId::new("load", n), |b| {
            b.iter(|| load_obj(&p).unwrap())
        });
        g.bench_function(BenchmarkId::new("weld", n), |b| {
            b.iter(|| weld(&mesh, &weld_opts).unwrap())
        });
        g.bench_function(BenchmarkId::new("adjacency", n), |b| {
            b.iter(|| Topology::new(&welded))
        });
        g.bench_function(BenchmarkId::new("prepare", n), |b| {
            b.iter(|| Model::new(&mesh, &weld_opts).unwrap())
        });
        g.bench_function(BenchmarkId::new("view", n), |b| {
            b.iter(|| model.draw_with(&cam, &lines))
        });
        g.bench_function(BenchmarkId::new("view-first", n), |b| {
            b.iter_custom(|iters| first_views(iters, &mut model, |m| m.draw_with(&cam, &lines)))
        });
        let no_occlusion = LineOptions {
            occlusion: linework::Occlusion::Off,
            ..lines
        };
        g.bench_function(BenchmarkId::new("view-no-occlusion", n), |b| {
            b.iter(|| model.draw_with(&cam, &no_occlusion))
        });
        // A model that never finds all its intersection lines.
        let mut alone = Model::new(&mesh, &weld_opts).unwrap();
        g.bench_function(BenchmarkId::new("view-alone", n), |b| {
            b.iter_custom(|iters| {
                first_views(iters, &mut alone, |m| m.draw_single_view(&cam, &lines))
            })
        });
        drop(alone);
        g.bench_function(BenchmarkId::new("inspect", n), |b| {
            b.iter(|| linework::inspect::Report::analyze(&p, &mesh, &weld_opts, 40.0).unwrap())
        });
        g.bench_function(BenchmarkId::new("whole", n), |b| {
            b.iter(|| {
                let m = Model::open(&p, &weld_opts).unwrap();
                let cam = m.camera(&CameraOptions::default()).unwrap();
                let d = m.draw_single_view(&cam, &lines);
                to_svg(&d, &SvgOptions::default())
            })
        });
        g.finish();
    }
}

/// The time `iters` calls of `draw` take, each as `model`'s first view (its piercings
/// forgotten before, not timed).
fn first_views(
    iters: u64,
    model: &mut Model,
    draw: impl Fn(&Model) -> linework::Drawing,
) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        model.forget_piercings();
        let t = std::time::Instant::now();
        criterion::black_box(draw(model));
        total += t.elapsed();
    }
    total
}

criterion_group!(benches, stages);
criterion_main!(benches);
