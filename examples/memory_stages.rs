//! Resident memory after each stage of preparing a model (for finding the peak):
//! `cargo run --release --example memory_stages MESH`.
fn rss() -> String {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let get = |k: &str| {
        s.lines()
            .find(|l| l.starts_with(k))
            .map(|l| l.split_whitespace().nth(1).unwrap_or("?").to_owned())
            .unwrap_or_default()
    };
    format!("rss {:>7} KB, peak {:>7} KB", get("VmRSS:"), get("VmHWM:"))
}
fn main() {
    let path = std::env::args().nth(1).expect("MESH");
    eprintln!("start        {}", rss());
    let mesh = linework::load_obj(path.as_ref()).unwrap();
    eprintln!("load         {}", rss());
    let welded = linework::weld::weld(&mesh, &Default::default()).unwrap();
    eprintln!("weld         {}", rss());
    drop(mesh);
    eprintln!("drop mesh    {}", rss());
    let topo = linework::Topology::new(&welded);
    eprintln!("adjacency    {}", rss());
    let tris: Vec<obvhs::triangle::Triangle> = welded
        .triangles
        .iter()
        .map(|t| {
            let [v0, v1, v2] = t.map(|i| glam::Vec3A::from(welded.positions[i as usize]));
            obvhs::triangle::Triangle { v0, v1, v2 }
        })
        .collect();
    eprintln!("tris         {}", rss());
    let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
        &tris,
        obvhs::BvhBuildParams::fastest_build(),
        &mut Default::default(),
    );
    eprintln!("bvh          {} ({} nodes)", rss(), bvh.nodes.len());
    drop((topo, tris, bvh));
    let mesh = linework::load_obj(path.as_ref()).unwrap();
    let model = linework::Model::new(&mesh, &Default::default()).unwrap();
    eprintln!("model        {}", rss());
    drop(mesh);
    let d = model
        .draw(&Default::default(), &Default::default())
        .unwrap();
    eprintln!("draw         {} ({} polylines)", rss(), d.polylines.len());
}
