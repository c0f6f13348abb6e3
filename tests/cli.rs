//! The `linework` binary: outputs on real meshes, and every bad-input case.

use std::path::Path;
use std::process::{Command, Output};

use crate::util::{asset, linework, require_program, shared_mesh};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Parses an SVG with usvg, renders it with resvg, and returns the count of dark pixels.
fn render_dark_pixels(svg: &str) -> usize {
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default()).expect("usvg parses the SVG");
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap.pixels().iter().filter(|p| p.alpha() > 128).count()
}

#[test]
fn svg_of_real_meshes_parses_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "stanford-bunny.obj",
        "newell-teapot-patches.obj",
        "ldraw-car.obj",
    ] {
        let out = dir.path().join("out.svg");
        let o = linework(&[
            "draw",
            s(&shared_mesh(name)),
            "-o",
            s(&out),
            "--hidden",
            "dashed",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let svg = std::fs::read_to_string(&out).unwrap();
        for id in ["silhouette", "crease", "boundary", "hidden"] {
            assert!(
                svg.contains(&format!(
                    r#"<g id="{id}" inkscape:groupmode="layer" inkscape:label="{id}""#
                )),
                "{name}: layer {id}"
            );
        }
        assert!(svg.contains(r#"viewBox="0 0 1024 1024""#));
        assert!(svg.contains("<title>") && svg.contains("<desc>linework orthographic camera"));
        // Coordinates have at most two decimals.
        let max_decimals = svg
            .split(" d=\"")
            .skip(1)
            .flat_map(|p| {
                p.split('"')
                    .next()
                    .unwrap()
                    .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            })
            .filter_map(|w| w.split_once('.').map(|(_, d)| d.len()))
            .max()
            .unwrap_or(0);
        assert!(max_decimals <= 2, "{name}: {max_decimals} decimals");
        let dark = render_dark_pixels(&svg);
        assert!(dark > 2000, "{name}: only {dark} pixels drawn");
    }
}

#[test]
fn json_matches_the_schema() {
    let o = linework(&[
        "draw",
        s(&shared_mesh("ldraw-part-3649-split.obj")),
        "--format",
        "json",
        "--hidden",
        "show",
        "--perspective",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["width"], 1024);
    assert_eq!(v["height"], 1024);
    let cam = &v["camera"];
    assert_eq!(cam["projection"], "perspective");
    assert_eq!(cam["fov_deg"], 35.0);
    for k in ["eye", "target", "up"] {
        assert_eq!(cam[k].as_array().unwrap().len(), 3, "{k}");
    }
    let polylines = v["polylines"].as_array().unwrap();
    assert!(!polylines.is_empty());
    let mut seen_hidden = false;
    for p in polylines {
        assert!(["silhouette", "crease", "boundary", "intersection"]
            .contains(&p["kind"].as_str().unwrap()));
        seen_hidden |= !p["visible"].as_bool().unwrap();
        p["closed"].as_bool().unwrap();
        let (pts, pts3) = (
            p["points"].as_array().unwrap(),
            p["points3d"].as_array().unwrap(),
        );
        assert_eq!(pts.len(), pts3.len());
        assert!(pts.len() >= 2);
        assert!(pts.iter().all(|q| q.as_array().unwrap().len() == 2));
        assert!(pts3.iter().all(|q| q.as_array().unwrap().len() == 3));
    }
    assert!(seen_hidden, "--hidden show keeps hidden lines");
    let stats = &v["stats"];
    for k in [
        "input_vertices",
        "welded_vertices",
        "triangles",
        "degenerate_triangles",
        "edges",
        "boundary_edges",
        "nonmanifold_edges",
        "reoriented_triangles",
        "edges_classified",
        "candidate_edges",
        "candidates_split",
        "rays",
        "counted_pieces",
    ] {
        assert!(stats[k].is_u64(), "stats.{k}");
    }
    let by = ["webs", "groups", "checks", "fallbacks", "parts"].map(|k| {
        let n = &stats["rays_by"][k];
        assert!(n.is_u64(), "stats.rays_by.{k}");
        n.as_u64().unwrap()
    });
    assert_eq!(by.iter().sum::<u64>(), stats["rays"].as_u64().unwrap());
    for k in [
        "load",
        "weld",
        "adjacency",
        "bvh",
        "classify",
        "visibility",
        "chain",
        "write",
    ] {
        assert!(stats["timings_ms"][k].is_f64(), "timings_ms.{k}");
    }
    // The split part welds: 703 duplicates across its 72 objects.
    assert!(stats["welded_vertices"].as_u64().unwrap() < stats["input_vertices"].as_u64().unwrap());
    // Orthographic views report no fov; -o x.json picks JSON.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.json");
    let o = linework(&["draw", s(&asset("bricks.obj")), "-o", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(v["camera"]["fov_deg"].is_null());
    assert!(
        v["polylines"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["visible"] == true),
        "hidden lines only on request"
    );
}

#[test]
fn options_change_the_drawing() {
    let bracket = asset("bracket.obj");
    let run = |extra: &[&str]| -> String {
        let mut args = vec!["draw", s(&bracket)];
        args.extend_from_slice(extra);
        let o = linework(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let count = |svg: &str, id: &str| {
        let g = svg.split(&format!(r#"<g id="{id}""#)).nth(1).unwrap();
        g.split("</g>").next().unwrap().matches("<path").count()
    };
    let default = run(&[]);
    assert!(count(&default, "crease") > 0 && count(&default, "silhouette") > 0);
    assert_eq!(count(&default, "hidden"), 0);
    let only_sil = run(&["--kinds", "silhouette"]);
    assert_eq!(count(&only_sil, "crease"), 0);
    assert!(count(&run(&["--hidden", "dashed"]), "hidden") > 0);
    assert!(run(&["--hidden", "dashed"]).contains("stroke-dasharray"));
    assert!(run(&["--stroke-width", "crease=0.25"]).contains(r##"<g id="crease" inkscape:groupmode="layer" inkscape:label="crease" fill="none" stroke="#000000" stroke-width="0.25""##));
    let red = run(&["--line-color", "#123456", "--line-color", "crease=#ff0000"]);
    assert!(red.contains(r##"<g id="crease" inkscape:groupmode="layer" inkscape:label="crease" fill="none" stroke="#ff0000""##));
    assert!(red.contains(r##"<g id="silhouette" inkscape:groupmode="layer" inkscape:label="silhouette" fill="none" stroke="#123456""##));
    assert!(red.contains(r##"<g id="hidden" inkscape:groupmode="layer" inkscape:label="hidden" fill="none" stroke="#123456""##));
    // The fillets' smooth contours run across faces: other points than the mesh's.
    let smooth = run(&["--contours", "smooth"]);
    let layer = |svg: &str, id: &str| {
        let g = svg.split(&format!(r#"<g id="{id}""#)).nth(1).unwrap();
        g.split("</g>").next().unwrap().to_owned()
    };
    assert!(count(&smooth, "silhouette") > 0);
    assert_ne!(layer(&smooth, "silhouette"), layer(&default, "silhouette"));
    assert_eq!(layer(&smooth, "crease"), layer(&default, "crease"));
    // A low crease angle turns the tessellated fillets and holes into creases.
    assert!(count(&run(&["--crease-angle", "3"]), "crease") > count(&default, "crease"));
    assert!(run(&["--size", "300x200"]).contains(r#"viewBox="0 0 300 200""#));
    for v in ["front", "back", "left", "right", "top", "bottom"] {
        assert!(count(&run(&["--view", v]), "silhouette") > 0, "{v}");
    }
    let timings = linework(&["draw", s(&bracket), "-o", "-", "--timings"]);
    assert!(stderr(&timings).contains("visibility") && stderr(&timings).contains("total"));
    // --no-weld leaves the CAD groups apart: their seams become boundary lines.
    assert!(count(&run(&["--no-weld"]), "boundary") > count(&default, "boundary"));
}

/// Runs `linework` expecting failure; returns stderr, checking the one-line contract.
fn fails(args: &[&str], code: i32) -> String {
    let o = linework(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    if code == 1 {
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: not one line: {err}"
        );
        assert!(o.stdout.is_empty());
    }
    err
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, text: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let missing = d.join("missing.obj");
    let e = fails(&["draw", s(&missing)], 1);
    assert!(
        e.contains("missing.obj") && e.contains("cannot read"),
        "{e}"
    );

    let e = fails(&["draw", s(d)], 1); // a folder is not readable as a file
    assert!(e.contains("cannot read"), "{e}");

    let bad_face = write("face.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    let e = fails(&["draw", s(&bad_face)], 1);
    assert!(
        e.contains("face.obj:4:") && e.contains("missing vertex"),
        "{e}"
    );

    let bad_num = write("num.obj", b"v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
    let e = fails(&["draw", s(&bad_num)], 1);
    assert!(e.contains("num.obj:2:"), "{e}");

    let nan = write("nan.obj", b"v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
    let e = fails(&["draw", s(&nan)], 1);
    assert!(e.contains("nan.obj:3:") && e.contains("non-finite"), "{e}");

    let empty = write("empty.obj", b"# nothing here\nv 0 0 0\n");
    let e = fails(&["draw", s(&empty)], 1);
    assert!(e.contains("empty.obj") && e.contains("no triangles"), "{e}");

    let flat = write("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    let e = fails(&["draw", s(&flat)], 1);
    assert!(e.contains("flat.obj") && e.contains("zero area"), "{e}");

    let binary = write("binary.obj", &[0xff, 0xfe, 0x00, 0x81, b'\n', 0x90]);
    let e = fails(&["draw", s(&binary)], 1);
    assert!(e.contains("binary.obj"), "{e}");

    // Usage errors: clap's exit code 2.
    let cube = asset("cube-unwelded.obj");
    fails(&["draw", s(&cube), "--view", "sideways"], 2);
    fails(&["draw", s(&cube), "--kinds", "outline"], 2);
    fails(&["draw", s(&cube), "--line-color", "crease=red"], 2);
    fails(&["draw", s(&cube), "--line-color", "edge=#ffffff"], 2);
    fails(&["draw", s(&cube), "--contours", "round"], 2);
    fails(&["draw", s(&cube), "--size", "100"], 2);
    fails(&["draw", s(&cube), "--eye", "1,2"], 2);
    fails(&["draw", s(&cube), "--crease-angle", "400"], 2);
    fails(&["draw", s(&cube), "--stroke-width", "crease"], 2);
    fails(
        &["draw", s(&cube), "--no-weld", "--weld-tolerance", "0.1"],
        2,
    );
    fails(&["draw", s(&cube), "--format", "png"], 2);
    for bad in [
        "--feature-size=-1",
        "--feature-size=3mm",
        "--feature-size=px",
    ] {
        let e = fails(&["draw", s(&cube), bad], 2);
        assert!(e.contains("feature size"), "{e}");
    }
    fails(&["draw"], 2);
    let e = fails(&["draw", s(&cube), "--weld-tolerance", "-1"], 1);
    assert!(e.contains("tolerance"), "{e}");
    let e = fails(&["draw", s(&cube), "--margin", "600"], 1);
    assert!(e.contains("margin"), "{e}");

    // Unwritable output: a missing folder, or a folder; nothing is created.
    let e = fails(
        &["draw", s(&cube), "-o", s(&d.join("no/such/dir/out.svg"))],
        1,
    );
    assert!(e.contains("out.svg") && e.contains("cannot write"), "{e}");
    let e = fails(&["draw", s(&cube), "-o", s(d)], 1);
    assert!(e.contains("cannot write"), "{e}");

    // A failing run never clobbers an existing output, and leaves no temporary files.
    let out = write("keep.svg", b"precious");
    fails(&["draw", s(&bad_face), "-o", s(&out)], 1);
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let leftovers: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn output_under_a_file_is_unwritable_and_leaves_nothing() {
    // A path whose "folder" is a file cannot be written, even by root.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain");
    std::fs::write(&file, b"x").unwrap();
    let e = fails(
        &[
            "draw",
            s(&asset("cube-unwelded.obj")),
            "-o",
            s(&file.join("out.svg")),
        ],
        1,
    );
    assert!(e.contains("out.svg") && e.contains("cannot write"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// Dark pixels of a PNG against resvg's raster of `svg` (400×400): intersection over union.
fn iou_with_resvg(svg: &Path, other: &Path) -> f64 {
    let theirs = resvg::tiny_skia::Pixmap::decode_png(&std::fs::read(other).unwrap()).unwrap();
    assert_eq!((theirs.width(), theirs.height()), (400, 400));
    let tree = usvg::Tree::from_str(
        &std::fs::read_to_string(svg).unwrap(),
        &usvg::Options::default(),
    )
    .unwrap();
    let mut ours = resvg::tiny_skia::Pixmap::new(400, 400).unwrap();
    ours.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(&tree, Default::default(), &mut ours.as_mut());
    let dark = |p: &resvg::tiny_skia::PremultipliedColorU8| {
        let c = p.demultiply();
        c.alpha() > 128 && (c.red() as u32 + c.green() as u32 + c.blue() as u32) < 3 * 160
    };
    let a: Vec<bool> = theirs.pixels().iter().map(dark).collect();
    let b: Vec<bool> = ours.pixels().iter().map(dark).collect();
    let inter = a.iter().zip(&b).filter(|(x, y)| **x && **y).count();
    let union = a.iter().zip(&b).filter(|(x, y)| **x || **y).count();
    assert!(union > 1000, "{union} dark pixels");
    inter as f64 / union as f64
}

/// The LDraw car drawn with dashed hidden lines at 400×400, in `dir`.
fn car_svg(dir: &Path) -> std::path::PathBuf {
    let svg = dir.join("d.svg");
    let car = shared_mesh("ldraw-car.obj");
    let args = [
        "draw",
        s(&car),
        "-o",
        s(&svg),
        "--hidden",
        "dashed",
        "--size",
        "400x400",
    ];
    assert!(linework(&args).status.success());
    svg
}

/// resvg and librsvg (`rsvg-convert`) draw the same lines.
#[test]
fn svg_renders_the_same_in_resvg_and_librsvg() {
    if !require_program(
        "svg_renders_the_same_in_resvg_and_librsvg",
        "rsvg-convert",
        "librsvg2-bin",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let svg = car_svg(dir.path());
    let png = dir.path().join("d.png");
    let status = Command::new("rsvg-convert")
        .args(["-b", "white", "-o", s(&png), s(&svg)])
        .status()
        .unwrap();
    assert!(status.success());
    let iou = iou_with_resvg(&svg, &png);
    assert!(iou > 0.9, "librsvg: IoU {iou:.3}");
}

/// resvg and Chromium draw the same lines.
#[test]
fn svg_renders_the_same_in_resvg_and_chromium() {
    if !require_program(
        "svg_renders_the_same_in_resvg_and_chromium",
        "chromium",
        "chromium",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let svg = car_svg(dir.path());
    let shot = dir.path().join("chromium.png");
    let o = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--window-size=400,400",
        ])
        .arg(format!(
            "--user-data-dir={}",
            dir.path().join("profile").display()
        ))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", svg.display()))
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let iou = iou_with_resvg(&svg, &shot);
    assert!(iou > 0.9, "chromium: IoU {iou:.3}");
}

/// Several views from one run: each file equals the single-view run's; names from
/// `{view}` and `{n}`; without a placeholder, a usage error that writes nothing.
#[test]
fn several_views_equal_single_view_runs() {
    let dir = tempfile::tempdir().unwrap();
    let car = shared_mesh("ldraw-car.obj");
    let template = dir.path().join("car-{view}.svg");
    let o = linework(&[
        "draw",
        s(&car),
        "--view",
        "front,top,right,iso",
        "--hidden",
        "dashed",
        "-o",
        s(&template),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for view in ["front", "top", "right", "iso"] {
        let single = dir.path().join(format!("single-{view}.svg"));
        let args = [
            "draw",
            s(&car),
            "--view",
            view,
            "--hidden",
            "dashed",
            "-o",
            s(&single),
        ];
        assert!(linework(&args).status.success());
        let many = std::fs::read(dir.path().join(format!("car-{view}.svg"))).unwrap();
        assert!(
            many == std::fs::read(&single).unwrap(),
            "{view}: differs from the single-view run"
        );
    }
    // {n} is the 1-based index.
    let o = linework(&[
        "draw",
        s(&car),
        "--view",
        "top,front",
        "-o",
        s(&dir.path().join("n-{n}.json")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("n-1.json")).unwrap()).unwrap();
    assert!(first["camera"]["eye"][1].as_f64() > first["camera"]["target"][1].as_f64());
    assert!(dir.path().join("n-2.json").exists());

    let before = std::fs::read_dir(dir.path()).unwrap().count();
    for bad in [
        vec!["--view", "front,top", "-o", "plain.svg"],
        vec!["--view", "front,top"],
        vec!["--view", "front,front", "-o", "{view}.svg"],
        vec!["--view", "front,top", "--eye", "1,2,3", "-o", "{n}.svg"],
        vec!["--turntable", "4", "--view", "front,top", "-o", "{n}.svg"],
        vec!["--turntable", "0", "-o", "{n}.svg"],
    ] {
        let mut args = vec!["draw", s(&car)];
        let bad: Vec<String> = bad
            .iter()
            .map(|a| {
                if a.ends_with(".svg") {
                    dir.path().join(a).to_string_lossy().into_owned()
                } else {
                    a.to_string()
                }
            })
            .collect();
        args.extend(bad.iter().map(String::as_str));
        let o = linework(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(!stderr(&o).trim().is_empty(), "{bad:?}: says why");
        assert!(!stderr(&o).contains("panicked"), "{bad:?}");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        before,
        "nothing written"
    );
}

/// A turntable's frames share one scale and centre (the bounding sphere about the
/// target), keep the starting elevation, and each equals the single-view run with
/// `--orbit` and `--fit sphere`.
#[test]
fn turntable_frames_share_scale_and_centre() {
    let dir = tempfile::tempdir().unwrap();
    let bricks = asset("bricks.obj");
    let n = 6;
    let o = linework(&[
        "draw",
        s(&bricks),
        "--turntable",
        &n.to_string(),
        "--size",
        "400x300",
        "-o",
        s(&dir.path().join("tt-{view}.json")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mesh = linework::load_obj(&bricks).unwrap();
    let (lo, hi) = mesh.positions.iter().fold(
        (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let centre = (lo + hi) * 0.5;
    let radius = mesh
        .positions
        .iter()
        .map(|p| p.distance(centre))
        .fold(0.0, f64::max);
    // Sphere fit: radius maps to (300 - 2·16) / 2 px, centre at (200, 150).
    let scale = (300.0 - 32.0) / (2.0 * radius);
    let mut elevations = Vec::new();
    for k in 1..=n {
        let path = dir.path().join(format!("tt-turntable-{k}.json"));
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let eye = glam::DVec3::from_slice(
            &v["camera"]["eye"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect::<Vec<_>>(),
        );
        let dir3 = (eye - centre).normalize();
        elevations.push(dir3.y);
        // Every 3D point lands where the sphere-fitted orthographic camera puts it.
        let forward = -dir3;
        let right = forward.cross(glam::DVec3::Y).normalize();
        let up = right.cross(forward);
        for p in v["polylines"].as_array().unwrap() {
            for (q2, q3) in p["points"]
                .as_array()
                .unwrap()
                .iter()
                .zip(p["points3d"].as_array().unwrap())
            {
                let q3 = glam::DVec3::new(
                    q3[0].as_f64().unwrap(),
                    q3[1].as_f64().unwrap(),
                    q3[2].as_f64().unwrap(),
                ) - centre;
                let x = 200.0 + q3.dot(right) * scale;
                let y = 150.0 - q3.dot(up) * scale;
                assert!(
                    (x - q2[0].as_f64().unwrap()).abs() < 0.02
                        && (y - q2[1].as_f64().unwrap()).abs() < 0.02,
                    "frame {k}: ({x}, {y}) vs {q2}"
                );
            }
        }
        // Frame k is the single view orbited by (k - 1)·360/n degrees.
        let single = dir.path().join(format!("single-{k}.json"));
        let orbit = format!("{}", (k - 1) as f64 * 360.0 / n as f64);
        let args = [
            "draw",
            s(&bricks),
            "--orbit",
            &orbit,
            "--fit",
            "sphere",
            "--size",
            "400x300",
            "-o",
            s(&single),
        ];
        assert!(linework(&args).status.success());
        let a: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&single).unwrap()).unwrap();
        assert_eq!(a["polylines"], v["polylines"], "frame {k}");
    }
    for e in &elevations {
        assert!(
            (e - 3f64.sqrt().recip()).abs() < 1e-6,
            "iso elevation kept: {e}"
        );
    }
}

/// `-o -` into a pipe the reader closes early (`| head -c 10`) ends quietly with exit 0.
#[test]
fn closed_pipe_ends_quietly() {
    use std::io::Read;
    let dragon = shared_mesh("stanford-dragon.obj");
    let mut child = Command::new(env!("CARGO_BIN_EXE_linework"))
        .args(["draw", s(&dragon), "--format", "json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 10];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The pipe's read end is dropped here: the rest of the JSON cannot be written.
    let o = child.wait_with_output().unwrap();
    assert_eq!(&first[..1], b"{");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "quiet: {}", stderr(&o));
}

/// SIGINT or SIGTERM in the middle of a long run (the AT-ST) ends it with exit code 130,
/// leaving no temporary file and an existing output as it was.
#[cfg(unix)]
#[test]
fn interrupts_leave_no_temporary_file_and_the_old_output() {
    let at_st = shared_mesh("ldraw-10174-at-st.obj");
    let dir = tempfile::tempdir().unwrap();
    let mut interrupted = 0;
    let cases: &[(&str, &[&str], &str)] = &[
        ("draw", &[], "out.svg"),
        ("draw", &["--view", "front,top,iso"], "out-{view}.svg"),
        ("inspect", &["--png"], "out.png"),
    ];
    for &(command, extra, name) in cases {
        for (k, delay_ms) in [150u64, 600, 1200, 2000].into_iter().enumerate() {
            let signal = if k % 2 == 0 {
                libc::SIGINT
            } else {
                libc::SIGTERM
            };
            let out = dir.path().join(name);
            let outputs: Vec<std::path::PathBuf> = if name.contains("{view}") {
                ["front", "top", "iso"]
                    .iter()
                    .map(|v| dir.path().join(name.replace("{view}", v)))
                    .collect()
            } else {
                vec![out.clone()]
            };
            for o in &outputs {
                std::fs::write(o, "old").unwrap();
            }
            let mut args = vec![command, s(&at_st)];
            if command == "inspect" {
                args.extend_from_slice(extra);
                args.push(s(&out));
            } else {
                args.extend_from_slice(&["-o", s(&out)]);
                args.extend_from_slice(extra);
            }
            let mut child = Command::new(env!("CARGO_BIN_EXE_linework"))
                .args(&args)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            std::thread::sleep(std::time::Duration::from_millis(delay_ms));
            // SAFETY: kill(2) on our own child's pid; no memory is involved.
            unsafe { libc::kill(child.id() as libc::pid_t, signal) };
            let status = child.wait().unwrap();
            let code = status.code();
            assert!(
                code == Some(0) || code == Some(130),
                "{args:?} after {delay_ms} ms: {status:?}"
            );
            if code == Some(130) {
                interrupted += 1;
            }
            for o in &outputs {
                let bytes = std::fs::read(o).unwrap();
                if code == Some(130) {
                    // Each file is either untouched or complete (a write under way ends first).
                    assert!(
                        bytes == b"old" || bytes.len() > 1000,
                        "{o:?}: {} bytes",
                        bytes.len()
                    );
                } else {
                    assert!(bytes.len() > 1000, "{o:?}");
                }
            }
            let leftovers: Vec<_> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".tmp"))
                .collect();
            assert!(leftovers.is_empty(), "{args:?}: {leftovers:?}");
        }
    }
    assert!(interrupted >= 6, "only {interrupted} runs were interrupted");
}

/// `--threads 1`: one worker thread beside the main thread and the signal handler's,
/// and the same drawing as with one per core.
#[cfg(target_os = "linux")]
#[test]
fn threads_bounds_the_workers() {
    let dragon = shared_mesh("stanford-dragon.obj");
    let dir = tempfile::tempdir().unwrap();
    let (one, all) = (dir.path().join("one.svg"), dir.path().join("all.svg"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_linework"))
        .args(["--threads", "1", "draw", s(&dragon), "-o", s(&one)])
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut most = 0;
    while child.try_wait().unwrap().is_none() {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(n) = text
                .lines()
                .find_map(|l| l.strip_prefix("Threads:"))
                .and_then(|n| n.trim().parse::<usize>().ok())
            {
                most = most.max(n);
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(child.wait().unwrap().success());
    assert!((2..=3).contains(&most), "{most} threads");
    let o = linework(&["draw", s(&dragon), "-o", s(&all)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&one).unwrap() == std::fs::read(&all).unwrap());
    assert_eq!(
        linework(&["--threads", "0", "draw", s(&dragon)])
            .status
            .code(),
        Some(2)
    );
}

/// `-o out.pdf`: the SVG's drawing as PDF, one optional content group per layer, at the
/// SVG's size (1 px = 0.75 pt); poppler's raster of it draws the lines resvg draws.
#[test]
fn pdf_draws_what_the_svg_draws() {
    let dir = tempfile::tempdir().unwrap();
    let svg = car_svg(dir.path());
    let pdf = dir.path().join("d.pdf");
    let car = shared_mesh("ldraw-car.obj");
    let o = linework(&[
        "draw",
        s(&car),
        "-o",
        s(&pdf),
        "--hidden",
        "dashed",
        "--size",
        "400x400",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(bytes.starts_with(b"%PDF-"));
    assert!(text.contains("/MediaBox [0 0 300 300]"), "400 px = 300 pt");
    assert!(text.contains("/OCProperties"));
    for layer in [
        "hidden",
        "border",
        "crease",
        "intersection",
        "boundary",
        "silhouette",
    ] {
        assert!(text.contains(&format!("/Name ({layer})")), "{layer}");
    }
    if !require_program("pdf_draws_what_the_svg_draws", "pdftoppm", "poppler-utils") {
        return;
    }
    let status = Command::new("pdftoppm")
        .args([
            "-png",
            "-r",
            "96",
            "-singlefile",
            s(&pdf),
            s(&dir.path().join("p")),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let iou = iou_with_resvg(&svg, &dir.path().join("p.png"));
    assert!(iou > 0.9, "poppler: IoU {iou:.3}");
}

#[test]
fn completions_and_man_page_cover_every_command() {
    for shell in ["bash", "zsh", "fish"] {
        let o = linework(&["completions", shell]);
        assert!(o.status.success(), "{shell}");
        let text = String::from_utf8_lossy(&o.stdout);
        for word in [
            "sheet",
            "draw",
            "paper",
            "units",
            "crease-angle",
            "projection",
        ] {
            assert!(text.contains(word), "{shell} completions lack {word}");
        }
    }
    let o = linework(&["man"]);
    assert!(o.status.success());
    let roff = String::from_utf8_lossy(&o.stdout);
    assert!(roff.starts_with(".ie") || roff.starts_with(".TH"), "roff");
    for section in ["LINEWORK DRAW", "LINEWORK SHEET", "LINEWORK INSPECT"] {
        assert!(roff.contains(section), "{section}");
    }
    assert!(roff.contains("projection"));
    if require_program(
        "completions_and_man_page_cover_every_command",
        "man",
        "man-db",
    ) {
        let dir = tempfile::tempdir().unwrap();
        let page = dir.path().join("linework.1");
        std::fs::write(&page, roff.as_bytes()).unwrap();
        let out = Command::new("man").arg("-l").arg(&page).output().unwrap();
        assert!(out.status.success());
        assert!(String::from_utf8_lossy(&out.stdout).contains("Exact vector line drawings"));
    }
}

/// `linework ARGS --help` as its entries: each flag (`--view`, `--output` for `-o`, `<MESH>`)
/// with the lines of its text (the text, then possible values and defaults).
fn help_entries(args: &[&str]) -> Vec<(String, Vec<String>)> {
    let o = linework(&[args, &["--help"]].concat());
    assert!(o.status.success(), "{args:?} --help: {}", stderr(&o));
    let mut entries: Vec<(String, Vec<String>)> = Vec::new();
    for line in String::from_utf8(o.stdout).unwrap().lines() {
        let spec = line.trim_start();
        let indent = line.len() - spec.len();
        if (2..10).contains(&indent) && (spec.starts_with('-') || spec.starts_with('<')) {
            let name = spec
                .split_whitespace()
                .find(|w| w.starts_with("--"))
                .unwrap_or(spec);
            entries.push((name.to_owned(), Vec::new()));
        } else if let Some((_, text)) = entries.last_mut().filter(|_| indent >= 10) {
            text.push(spec.to_owned());
        }
    }
    assert!(
        entries.len() > 10,
        "{args:?} --help: too few entries to parse"
    );
    entries
}

/// The text of `flag` in `entries`: its first line.
fn help_of<'a>(entries: &'a [(String, Vec<String>)], flag: &str) -> &'a str {
    let (_, text) = entries
        .iter()
        .find(|(f, _)| f == flag)
        .unwrap_or_else(|| panic!("no {flag} in the help"));
    &text[0]
}

/// The commands whose help is in the long layout (a line of flags, then its text).
fn commands() -> Vec<&'static str> {
    let mut names = vec!["draw", "sheet", "inspect"];
    if cfg!(feature = "gpu") {
        names.push("render");
    }
    if cfg!(feature = "viewer") {
        names.push("view");
    }
    names
}

#[test]
fn help_prints_the_output_placeholders() {
    let mut commands = vec!["draw"];
    if cfg!(feature = "gpu") {
        commands.push("render");
    }
    for command in commands {
        let entries = help_entries(&[command]);
        // clap reads `{n}` in help as a line break: the text would stop at "{view} or".
        for flag in ["--output", "--view", "--turntable"] {
            let text = help_of(&entries, flag);
            assert!(
                text.contains("{view} or {n}"),
                "{command} --help, {flag}: {text}"
            );
        }
        let o = linework(&[command, "-h"]);
        let short = String::from_utf8_lossy(&o.stdout);
        assert!(
            short.lines().all(|l| !l.trim_end().ends_with("{view} or")),
            "{command} -h breaks at {{n}}"
        );
    }
}

#[test]
fn mesh_help_names_every_format_the_loader_reads() {
    use linework::mesh::load::Format;
    for command in commands() {
        let entries = help_entries(&[command]);
        let text = help_of(&entries, "<MESH>");
        for ext in ["obj", "stl", "ply", "gltf", "glb", "ldr", "mpd", "dat"] {
            let format = Format::from_extension(Path::new(&format!("mesh.{ext}")))
                .unwrap_or_else(|| panic!(".{ext} is no longer read"));
            // A new format fails to compile here until the help names it.
            let name = match format {
                Format::Obj => "OBJ",
                Format::Stl => "STL",
                Format::Ply => "PLY",
                Format::Gltf => "glTF",
                Format::Ldraw => "LDraw",
            };
            assert!(text.contains(name), "{command} <MESH> lacks {name}: {text}");
        }
        // Every extension the text names is one the loader knows.
        for word in text.split(|c: char| c.is_whitespace() || c == ')' || c == '(') {
            if let Some(ext) = word.strip_prefix('.').filter(|e| !e.is_empty()) {
                let ext = ext.trim_end_matches([',', ';']);
                assert!(
                    Format::from_extension(Path::new(&format!("mesh.{ext}"))).is_some(),
                    "{command} <MESH> names .{ext}"
                );
            }
        }
    }
}

/// The roff section `.SH "LINEWORK NAME"` of the man page, as the plain text of its lines.
fn man_section(roff: &str, command: &str) -> String {
    let title = format!(".SH \"LINEWORK {}\"", command.to_uppercase());
    let start = roff.find(&title).unwrap_or_else(|| panic!("no {title}"));
    let rest = &roff[start + title.len()..];
    let end = rest.find("\n.SH ").unwrap_or(rest.len());
    rest[..end]
        .replace("\\-", "-")
        .replace("\\*(Aq", "'")
        .replace("\\\\", "\\")
}

#[test]
fn man_page_and_completions_carry_the_help_texts() {
    let man = linework(&["man"]);
    assert!(man.status.success());
    let roff = String::from_utf8(man.stdout).unwrap();
    let shell = |name: &str| {
        let o = linework(&["completions", name]);
        assert!(o.status.success(), "{name}");
        String::from_utf8(o.stdout).unwrap()
    };
    let (fish, zsh) = (shell("fish"), shell("zsh"));
    for command in commands() {
        let entries = help_entries(&[command]);
        let section = man_section(&roff, command);
        let using = format!("\"__fish_linework_using_subcommand {command}\"");
        let fish_lines: Vec<&str> = fish.lines().filter(|l| l.contains(&using)).collect();
        for (flag, text) in &entries {
            let text = &text[0];
            if flag == "--help" {
                continue; // its short and long texts differ, by clap's design
            }
            assert!(
                section.contains(text.as_str()),
                "man {command} {flag}: {text}"
            );
            let Some(long) = flag.strip_prefix("--") else {
                continue; // completions offer flags, not the positional MESH
            };
            let fish_text = text.replace('\\', "\\\\").replace('\'', "\\'");
            assert!(
                fish_lines
                    .iter()
                    .any(|l| l.contains(&format!(" -l {long} "))
                        && l.contains(&format!("-d '{fish_text}'"))),
                "fish {command} {flag}: {text}"
            );
            let zsh_text = text
                .replace('\\', "\\\\")
                .replace('\'', "'\\''")
                .replace('[', "\\[")
                .replace(']', "\\]")
                .replace(':', "\\:")
                .replace('$', "\\$")
                .replace('`', "\\`");
            assert!(zsh.contains(&zsh_text), "zsh {command} {flag}: {text}");
        }
        // The completions offer every flag the help lists. clap_complete offers hidden
        // flags too (the one-view commands' --turntable): each must be refused.
        let offered: Vec<&str> = fish_lines
            .iter()
            .filter_map(|l| l.split(" -l ").nth(1)?.split_whitespace().next())
            .collect();
        let listed: Vec<&str> = entries
            .iter()
            .filter_map(|(f, _)| f.strip_prefix("--"))
            .collect();
        for flag in &listed {
            assert!(offered.contains(flag), "fish {command} lacks --{flag}");
        }
        for flag in offered.iter().filter(|f| !listed.contains(f)) {
            let mesh = asset("cube-unwelded.obj");
            let o = linework(&[command, s(&mesh), &format!("--{flag}"), "2"]);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{command} --{flag} is hidden but taken"
            );
        }
    }
    let draw = man_section(&roff, "draw");
    assert!(draw.contains("{view} or {n}"), "man draw");
    assert!(
        draw.contains("linework draw"),
        "man draw's synopsis names the command"
    );
}

#[test]
fn single_view_commands_offer_no_turntable() {
    let mut commands = vec!["inspect"];
    if cfg!(feature = "viewer") {
        commands.push("view");
    }
    for command in commands {
        let entries = help_entries(&[command]);
        assert!(entries.iter().all(|(f, _)| f != "--turntable"), "{command}");
        let view = help_of(&entries, "--view");
        assert!(!view.contains("-o"), "{command} --view: {view}");
    }
}

#[test]
fn sheet_help_states_the_hidden_default_it_uses() {
    let entries = help_entries(&["sheet"]);
    let (_, hidden) = entries.iter().find(|(f, _)| f == "--hidden").unwrap();
    let default = hidden
        .iter()
        .find_map(|l| l.strip_prefix("[default: ")?.strip_suffix(']'))
        .expect("--hidden states its default");
    let dir = tempfile::tempdir().unwrap();
    let sheet = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let bracket = asset("bracket.obj");
        let o = linework(&[&["sheet", s(&bracket), "-o", s(&out)], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(&out).unwrap()
    };
    assert_eq!(sheet("a.svg", &[]), sheet("b.svg", &["--hidden", default]));
    for other in ["hide", "dashed", "show"]
        .into_iter()
        .filter(|&h| h != default)
    {
        assert_ne!(
            sheet("a.svg", &[]),
            sheet("c.svg", &["--hidden", other]),
            "{other}"
        );
    }
}

#[cfg(feature = "viewer")]
#[test]
fn view_script_help_names_only_script_commands() {
    let entries = help_entries(&["view"]);
    let text = help_of(&entries, "--script");
    let list = text
        .split_once('(')
        .and_then(|(_, r)| r.split_once(')'))
        .map(|(l, _)| l)
        .expect("--script lists its commands in parentheses");
    for word in list.split(", ") {
        if let Err(e) = linework::view::script::parse(Path::new("script"), word) {
            let e = e.to_string();
            assert!(!e.contains("unknown command"), "{word}: {e}");
        }
    }
}
