//! Times the once-per-model stages on their own, each run N times on one loaded mesh:
//! `cargo run --release --example profile_stages MESH N [load|weld|adjacency|bvh|intersections|single]...`.
use linework::{Model, WeldOptions};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path: &std::path::Path = args[1].as_ref();
    let n: usize = args.get(2).map_or(5, |s| s.parse().unwrap());
    let stages: Vec<&str> = if args.len() > 3 {
        args[3..].iter().map(String::as_str).collect()
    } else {
        vec!["load", "weld", "adjacency", "bvh", "intersections"]
    };
    let mesh = linework::load_mesh(path).unwrap();
    let mut model = Model::open(path, &WeldOptions::default()).unwrap();
    for stage in stages {
        let mut ms: Vec<f64> = (0..n)
            .map(|_| {
                let t = Instant::now();
                match stage {
                    "load" => drop(linework::load_mesh(path).unwrap()),
                    "weld" => drop(linework::weld::weld(&mesh, &WeldOptions::default())),
                    "adjacency" => drop(linework::Topology::new(&model.mesh)),
                    "bvh" => drop(linework::bvh::MeshBvh::new(
                        &model.mesh.positions,
                        &model.mesh.triangles,
                    )),
                    "intersections" => drop(linework::intersect::find(
                        &model.mesh.positions,
                        &model.topology.triangles,
                        &model.topology.face_edges,
                        &model.bvh,
                        None,
                    )),
                    // The one view of a process that draws one: the walk for the
                    // intersection lines pruned by its occlusion buffer, then the view.
                    "single" => {
                        let cam = model.camera(&Default::default()).unwrap();
                        model.forget_piercings();
                        let d = model.draw_single_view(&cam, &Default::default());
                        eprintln!("  intersections {:.1} ms", d.stats.timings_ms.intersections);
                    }
                    other => panic!("no stage {other}"),
                }
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        ms.sort_by(f64::total_cmp);
        println!(
            "{stage:14} median {:7.1} ms (min {:.1}, max {:.1}) over {n}",
            ms[n / 2],
            ms[0],
            ms[n - 1]
        );
    }
}
