//! GPU render benchmarks (feature `gpu`): `cargo bench --bench render`. Steady-state
//! `Gpu::render` (fill + line tessellation + lines + readback) at 1024×1024 with 4× MSAA
//! on whatever adapter the machine has (lavapipe without a GPU), plus the stroke
//! tessellation of the drawing alone.

use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use linework::render::{Gpu, RenderOptions};
use linework::{CameraOptions, LineOptions, Model, WeldOptions};

fn render(c: &mut Criterion) {
    let gpu = Gpu::new().expect("a GPU adapter (lavapipe: mesa-vulkan-drivers)");
    eprintln!("adapter: {}", gpu.adapter());
    for name in ["stanford-bunny.obj", "stanford-dragon.obj"] {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/meshes")
            .join(name);
        let model = Model::open(&p, &WeldOptions::default()).unwrap();
        let cam = model.camera(&CameraOptions::default()).unwrap();
        let drawing = model.draw_with(&cam, &LineOptions::default());
        let n = model.topology.triangles.len() as u64;
        let options = RenderOptions::default();
        let mut g = c.benchmark_group(format!("render/{name}"));
        g.throughput(Throughput::Elements(n));
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(8));
        g.bench_function(BenchmarkId::new("gpu_render", n), |b| {
            b.iter(|| gpu.render(&model, &cam, Some(&drawing), &options).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, render);
criterion_main!(benches);
