//! Draws meshes from several views with every shortcut checked against its own ray
//! (`LineOptions::check_shortcuts`), and again with one ray per piece
//! (`Occlusion::Off`, no shared rays), and prints the disagreements and how far the
//! seen and hidden lengths differ:
//! `cargo run --release --example check_shortcuts MESH...` (`VIEW=k`: only the k-th
//! view, 0–5: iso, front, top, perspective, an eye off to one side, iso at 16384 px).
use linework::{CameraOptions, HiddenLines, LineOptions, Model, WeldOptions};

fn main() {
    for path in std::env::args().skip(1) {
        let m = Model::open(path.as_ref(), &WeldOptions::default()).unwrap();
        let mut views = CameraOptions::views_around(m.mesh.center, m.mesh.diagonal);
        views.push(CameraOptions {
            size: (16384, 16384),
            ..Default::default()
        });
        let only: Option<usize> = std::env::var("VIEW").ok().map(|v| v.parse().unwrap());
        for (k, view) in views
            .iter()
            .enumerate()
            .filter(|(k, _)| only.is_none_or(|o| o == *k))
        {
            let lines = LineOptions {
                hidden: HiddenLines::Dashed,
                check_shortcuts: true,
                ..Default::default()
            };
            let d = m.draw(view, &lines).unwrap();
            let plain = LineOptions {
                occlusion: linework::Occlusion::Off,
                shared_rays: false,
                check_shortcuts: false,
                ..lines
            };
            let p = m.draw(view, &plain).unwrap();
            let diff = |visible: bool| {
                let total = p.length(None, visible).max(1.0);
                (d.length(None, visible) - p.length(None, visible)).abs() / total
            };
            println!(
                "{path} view {k}: {} disagreements, {} rays ({} one per piece), seen length off by {:.2e}, hidden by {:.2e}",
                d.stats.shortcut_disagreements,
                d.stats.rays,
                p.stats.rays,
                diff(true),
                diff(false)
            );
        }
    }
}
