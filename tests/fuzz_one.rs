//! One fuzz input through the whole pipeline: shared by the AFL++ target in `fuzz/` and
//! the regression test that replays its seeds and every crash it found.

use linework::{CameraOptions, Contours, HiddenLines, KindSet, LineOptions, Model, WeldOptions};

/// Parses `bytes` as a mesh file (OBJ, STL, PLY, glTF or LDraw) and, when that succeeds, draws it from two views with
/// every kind (mesh contours from one, smooth from the other), writes SVG and JSON, and
/// builds the inspect report. Errors are fine; a panic or a hang is the bug.
pub fn run(bytes: &[u8]) {
    // A name without an extension: the content's signature picks the reader (STL, PLY,
    // glTF, else OBJ). One input in seven is named .obj, for the mismatch checks.
    let name = if bytes.len() % 7 == 3 {
        "fuzz.obj"
    } else {
        "fuzz"
    };
    // In a folder of its own, empty: the files the input refers to (glTF buffers, OBJ
    // `mtllib`) resolve there, and the rule for untrusted files keeps every reference
    // inside it.
    let folder = std::env::temp_dir().join("linework-fuzz");
    let _ = std::fs::create_dir_all(&folder);
    let path = &folder.join(name);
    // A budget, so that a few nested LDraw lines cannot ask for billions of triangles.
    let options = linework::LoadOptions {
        max_triangles: Some(1 << 16),
        // (LDraw's edge lines read too, so that their parsing is fuzzed.)
        authored_lines: true,
        ..Default::default()
    };
    let mesh =
        match linework::mesh::load::parse_mesh_with(path, bytes, &options, &Default::default()) {
            Ok(mesh) => mesh,
            Err(e) => {
                // The glTF reader's last line of defence is not a way out.
                let message = e.to_string();
                assert!(
                    !message.contains(linework::load::formats::GLTF_PANIC),
                    "{message}"
                );
                return;
            }
        };
    let Ok(model) = Model::new(&mesh, &WeldOptions::default()) else {
        return;
    };
    for (k, contours) in [Contours::Mesh, Contours::Smooth].into_iter().enumerate() {
        let camera = CameraOptions {
            size: (96, 64),
            perspective_fov_deg: (k == 1).then_some(50.0),
            ..Default::default()
        };
        // The smooth view also draws at a feature size: the smoothed surface's filter,
        // edge table and curvatures on arbitrary input.
        let lines = LineOptions {
            hidden: HiddenLines::Dashed,
            kinds: KindSet::ALL,
            contours,
            feature_size: match contours {
                Contours::Smooth => linework::model::FeatureSize::Pixels(3.0),
                Contours::Mesh => linework::model::FeatureSize::Off,
            },
            ..Default::default()
        };
        if let Ok(d) = model.draw(&camera, &lines) {
            // What is drawn is finite: no NaN or infinity reaches an output.
            for p in &d.polylines {
                assert!(
                    p.points.iter().flatten().all(|x| x.is_finite())
                        && p.points3d.iter().flatten().all(|x| x.is_finite()),
                    "a non-finite point in {p:?}"
                );
            }
            let _ = linework::output::to_svg(&d, &Default::default());
            let _ = linework::output::to_json(&d);
            let _ = linework::pdf::to_pdf(&d, &Default::default());
        }
    }
    if let Ok((model, report)) =
        linework::inspect::Report::analyze(path, &mesh, &WeldOptions::default(), 40.0)
    {
        let size = linework::model::FeatureSize::Pixels(3.0);
        let report = match model.camera(&CameraOptions::default()) {
            Ok(cam) => report.with_noise(&model, &cam, size),
            Err(_) => report,
        };
        let _ = report.to_text();
        let _ = report.to_json();
    }
}
