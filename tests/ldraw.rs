//! LDraw documents read directly: the packed models of `../shared/ldraw` against their OBJ
//! conversions in `../shared/meshes` (the same triangles, so the same lines), their
//! colours and parts, and what hostile documents get.

use linework::{CameraOptions, Drawing, LineKind, LineOptions, Model, ViewPreset, WeldOptions};

use crate::util::*;

/// `../shared/ldraw/NAME` beside this repository.
fn shared_ldraw(name: &str) -> std::path::PathBuf {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/ldraw")
        .join(name);
    assert!(
        path.exists(),
        "{} is missing: the tests need ../shared/ldraw",
        path.display()
    );
    path
}

/// Total 3D length per kind and visibility.
fn lengths(d: &Drawing) -> Vec<(LineKind, bool, f64)> {
    let mut out: Vec<(LineKind, bool, f64)> = Vec::new();
    for kind in LineKind::DRAW_ORDER {
        for visible in [true, false] {
            out.push((kind, visible, total3d(d, Some(kind), visible)));
        }
    }
    out
}

/// `path` read as LDraw with the file's BFC certification forgotten: the triangles an
/// OBJ conversion holds, every winding left to repair.
fn uncertified(path: &std::path::Path) -> Model {
    let mut mesh = linework::load_mesh(path).unwrap();
    assert!(mesh.certified.iter().any(|&c| c), "{}", path.display());
    mesh.certified.clear();
    Model::new(&mesh, &WeldOptions::default()).unwrap()
}

/// The car draws the same lines from `car.mpd`, its BFC certification forgotten, as from
/// the OBJ made of it (turned to +Y up, one object per brick, coordinates written
/// exactly): the same welded triangles, the same lengths of every kind, seen and hidden,
/// from three views. Read with it, 7 edges where two bricks meet, wound alike, are
/// inconsistent instead of manifold (and no triangle is turned over, where repair turned
/// 278).
#[test]
fn the_car_draws_as_its_obj_conversion() {
    let certified = Model::open(&shared_ldraw("car.mpd"), &WeldOptions::default()).unwrap();
    let ldraw = uncertified(&shared_ldraw("car.mpd"));
    let conv = Model::open(&shared_mesh("ldraw-car.obj"), &WeldOptions::default()).unwrap();
    let [b, i, x, n] = conv.topology.edge_counts();
    assert_eq!(certified.topology.edge_counts(), [b, i - 7, x + 7, n]);
    assert_eq!(
        (
            certified.stats.reoriented_triangles,
            conv.stats.reoriented_triangles
        ),
        (0, 278)
    );
    assert_eq!(
        ldraw.topology.triangles.len(),
        conv.topology.triangles.len()
    );
    assert_eq!(ldraw.mesh.positions.len(), conv.mesh.positions.len());
    assert_eq!(ldraw.mesh.objects.len(), 61);
    let lines = LineOptions {
        kinds: linework::KindSet::NONE
            .with(LineKind::Silhouette)
            .with(LineKind::Crease)
            .with(LineKind::Boundary),
        ..with_hidden()
    };
    for view in [ViewPreset::Iso, ViewPreset::Front, ViewPreset::Top] {
        let camera = CameraOptions {
            view,
            ..Default::default()
        };
        let (a, b) = (
            ldraw.draw(&camera, &lines).unwrap(),
            conv.draw(&camera, &lines).unwrap(),
        );
        for ((kind, visible, la), (_, _, lb)) in lengths(&a).into_iter().zip(lengths(&b)) {
            assert_close(
                la,
                lb,
                1e-6 * lb.max(1.0),
                &format!("{view:?} {kind:?} visible {visible}"),
            );
        }
    }
}

/// The TIE interceptor and the X-wing mini (whose OBJ conversions round coordinates to
/// 1e-3) and the AT-ST (1M triangles), their certification forgotten, read as their
/// conversions do: the same triangles, welded vertices and edge topology; with it, only
/// manifold edges become inconsistent ones.
#[test]
fn packed_models_have_the_topology_of_their_obj_conversions() {
    for (mpd, obj) in [
        (
            "6965-1-tieintercep_4h4mxk5.mpd",
            "ldraw-6965-tie-interceptor.obj",
        ),
        (
            "30051-1-x-wingfighter-mini.mpd",
            "ldraw-30051-x-wing-mini.obj",
        ),
        ("10174-1-imperialat-st-ucs.mpd", "ldraw-10174-at-st.obj"),
    ] {
        let certified = Model::open(&shared_ldraw(mpd), &WeldOptions::default()).unwrap();
        let ldraw = uncertified(&shared_ldraw(mpd));
        let conv = Model::open(&shared_mesh(obj), &WeldOptions::default()).unwrap();
        let [b, i, x, n] = conv.topology.edge_counts();
        let [cb, ci, cx, cn] = certified.topology.edge_counts();
        assert_eq!((cb, ci + cx, cn), (b, i + x, n), "{mpd}");
        assert_eq!(
            ldraw.topology.triangles.len(),
            conv.topology.triangles.len(),
            "{mpd}"
        );
        assert_eq!(
            ldraw.mesh.positions.len(),
            conv.mesh.positions.len(),
            "{mpd}"
        );
        assert_eq!(
            ldraw.topology.edge_counts(),
            conv.topology.edge_counts(),
            "{mpd}"
        );
    }
}

/// Each brick is an object named after its part and step, in its LDraw colour.
#[test]
fn bricks_are_objects_in_their_colours() {
    let mesh = linework::load_mesh(&shared_ldraw("car.mpd")).unwrap();
    assert!(
        mesh.objects
            .iter()
            .all(|o| o.ends_with(')') && o.contains(".dat (step ")),
        "{:?}",
        &mesh.objects[..3]
    );
    let steps: std::collections::BTreeSet<&str> = mesh
        .objects
        .iter()
        .filter_map(|o| o.rsplit("(step ").next())
        .collect();
    assert_eq!(steps.len(), 8, "{steps:?}"); // car.mpd has eight steps
    let red = mesh
        .materials
        .iter()
        .position(|m| m == "Red")
        .expect("red bricks");
    let rgb = mesh.material_colors[red].unwrap();
    assert!(
        (rgb[0] - 0xC9 as f32 / 255.0).abs() < 1e-6 && (rgb[2] - 0x09 as f32 / 255.0).abs() < 1e-6
    );
    assert!(mesh.material_colors.iter().all(|c| c.is_some()));
}

/// Hostile documents: a reference cycle and a nested repeat over the budget are errors
/// naming the file; a subfile the document lacks (a path out of it included) is a
/// warning, never a file read.
#[test]
fn hostile_documents_get_one_line_errors() {
    let dir = std::env::temp_dir().join("linework-ldraw-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let cycle = dir.join("cycle.ldr");
    std::fs::write(&cycle, "0 FILE a.ldr\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 b.ldr\n0 FILE b.ldr\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 a.ldr\n").unwrap();
    let out = linework(&[
        "draw",
        cycle.to_str().unwrap(),
        "-o",
        dir.join("c.svg").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("cycle.ldr") && err.contains("a.ldr → b.ldr → a.ldr"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let mut bomb = String::new();
    for k in 0..8 {
        bomb += &format!("0 FILE l{k}.ldr\n");
        for j in 0..10 {
            bomb += &format!("1 7 {j} 0 0 1 0 0 0 1 0 0 0 1 l{}.ldr\n", k + 1);
        }
    }
    bomb += "0 FILE l8.ldr\n3 7 0 0 0 1 0 0 0 1 0\n";
    let path = dir.join("bomb.ldr");
    std::fs::write(&path, bomb).unwrap();
    let out = linework(&[
        "draw",
        path.to_str().unwrap(),
        "-o",
        dir.join("b.svg").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("bomb.ldr") && err.contains("100000000 triangles"),
        "{err}"
    );
    let outside = dir.join("outside.ldr");
    std::fs::write(&outside, "1 7 0 0 0 1 0 0 0 1 0 0 0 1 /etc/passwd\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 ../../x.dat\n3 7 0 0 0 10 0 0 0 10 0\n").unwrap();
    let mesh = linework::load_mesh(&outside).unwrap();
    assert_eq!(mesh.triangles.len(), 1);
    assert_eq!(mesh.warnings.len(), 2, "{:?}", mesh.warnings);
    assert!(mesh.warnings[0].contains("/etc/passwd") && mesh.warnings[1].contains("../../x.dat"));
}

/// A model that references parts from a parts library on disk: found under `parts/`,
/// `parts/s/` and `p/` whatever the case of the names, through `--ldraw-library` or
/// `LDRAWDIR`; a name that would leave the library is never looked up.
#[test]
fn subfiles_come_from_a_parts_library() {
    let dir = std::env::temp_dir().join("linework-ldraw-library");
    let _ = std::fs::remove_dir_all(&dir);
    let lib = dir.join("ldraw");
    for folder in ["Parts/S", "P"] {
        std::fs::create_dir_all(lib.join(folder)).unwrap();
    }
    std::fs::write(
        lib.join("Parts/3001.DAT"),
        "0 !LDRAW_ORG Part\n0 BFC CERTIFY CCW\n1 16 0 0 0 1 0 0 0 1 0 0 0 1 s\\3001s01.dat\n1 16 0 -4 0 1 0 0 0 1 0 0 0 1 4-4DISC.dat\n",
    )
    .unwrap();
    std::fs::write(
        lib.join("Parts/S/3001s01.dat"),
        "3 16 0 0 0 20 0 0 0 0 20\n",
    )
    .unwrap();
    std::fs::write(
        lib.join("P/4-4disc.dat"),
        "4 16 0 0 0 10 0 0 10 0 10 0 0 10\n",
    )
    .unwrap();
    std::fs::write(dir.join("secret.dat"), "3 16 0 0 0 1 0 0 0 0 1\n").unwrap();
    let model = dir.join("model.ldr");
    std::fs::write(
        &model,
        "1 4 0 0 0 1 0 0 0 1 0 0 0 1 3001.dat\n1 1 50 0 0 1 0 0 0 1 0 0 0 1 3001.dat\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 ../secret.dat\n",
    )
    .unwrap();
    let options = linework::LoadOptions {
        ldraw_library: Some(lib.clone()),
        ..Default::default()
    };
    let mesh = linework::load::load_mesh_with(&model, &options, &Default::default()).unwrap();
    assert_eq!(
        mesh.triangles.len(),
        2 * 3,
        "two bricks of a triangle and a quad"
    );
    assert_eq!(mesh.objects, vec!["3001.dat (step 1)", "3001.dat (step 1)"]);
    assert_eq!(mesh.materials, vec!["Red", "Blue"]);
    assert_eq!(mesh.warnings.len(), 1, "{:?}", mesh.warnings);
    assert!(mesh.warnings[0].contains("../secret.dat") && mesh.warnings[0].contains("library"));
    // Without a library: warnings for the part; through LDRAWDIR, as with the flag.
    let alone = linework::load_mesh(&model);
    assert!(alone.is_err(), "no triangles without the library");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_linework"))
        .args([
            "draw",
            model.to_str().unwrap(),
            "-o",
            dir.join("m.svg").to_str().unwrap(),
        ])
        .env("LDRAWDIR", &lib)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A BFC-certified cube's six quads in LDraw coordinates, counter-clockwise seen from
/// outside (`inward`: from inside), under `0 BFC CERTIFY CCW`.
fn certified_cube(inward: bool) -> String {
    let mut out = String::from("0 BFC CERTIFY CCW\n");
    for axis in 0..3 {
        for sign in [-1.0f64, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f64, b: f64| {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u] = a;
                p[v] = b;
                glam::DVec3::from(p)
            };
            let mut quad = [
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ];
            let n = (quad[1] - quad[0]).cross(quad[2] - quad[0]);
            let outward = n[axis] * sign > 0.0;
            if outward == inward {
                quad.reverse();
            }
            let xyz: Vec<String> = quad
                .iter()
                .map(|p| format!("{} {} {}", p.x, p.y, p.z))
                .collect();
            out += &format!("4 16 {}\n", xyz.join(" "));
        }
    }
    out
}

/// BFC: a certified cube placed as it is, mirrored (a negative determinant), and an
/// inside-out certified cube under `0 BFC INVERTNEXT`, as it is and mirrored: every face
/// the reader writes (before any winding repair) turns away from its cube's centre.
#[test]
fn certified_winding_survives_mirrors_and_invertnext() {
    let dir = tempfile::tempdir().unwrap();
    let mut doc = String::from("0 FILE model.ldr\n0 BFC CERTIFY CCW\n");
    for (k, (invert, mirror)) in [(false, false), (false, true), (true, false), (true, true)]
        .into_iter()
        .enumerate()
    {
        let x = if mirror { "-1" } else { "1" };
        if invert {
            doc += "0 BFC INVERTNEXT\n";
        }
        let part = if invert { "inside.dat" } else { "box.dat" };
        doc += &format!("1 4 {} 0 0 {x} 0 0 0 1 0 0 0 1 {part}\n", 5 * k);
    }
    doc += &format!(
        "0 FILE box.dat\n{}0 FILE inside.dat\n{}",
        certified_cube(false),
        certified_cube(true)
    );
    let path = dir.path().join("bfc.mpd");
    std::fs::write(&path, doc).unwrap();
    let mesh = linework::load_mesh(&path).unwrap();
    assert_eq!(mesh.objects.len(), 4);
    assert_eq!(mesh.triangles.len(), 4 * 12);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
        let o = mesh.triangle_objects[t];
        // The cubes' centres, turned to +Y up as the reader turns them.
        let centre = glam::DVec3::new(5.0 * o as f64, 0.0, 0.0);
        let n = (b - a).cross(c - a);
        assert!(
            n.dot((a + b + c) / 3.0 - centre) > 0.0,
            "{}: triangle {t} faces inward",
            mesh.objects[o as usize]
        );
    }
}

/// `--ldraw-up`: the car's points in the file's own axes (native, −Y up), turned a half
/// turn about X for +Y up (the default) and a quarter turn for +Z up, the triangles the
/// same; and the flag through `draw`.
#[test]
fn ldraw_up_turns_the_model() {
    use linework::mesh::load::LdrawUp;
    let path = shared_ldraw("car.mpd");
    let load = |up: LdrawUp| {
        let options = linework::LoadOptions {
            ldraw_up: up,
            ..Default::default()
        };
        linework::load::load_mesh_with(&path, &options, &Default::default()).unwrap()
    };
    let (native, y, z) = (load(LdrawUp::Native), load(LdrawUp::Y), load(LdrawUp::Z));
    assert_eq!(native.triangles, y.triangles);
    assert_eq!(native.triangles, z.triangles);
    assert_eq!(linework::load_mesh(&path).unwrap().positions, y.positions);
    for ((n, y), z) in native.positions.iter().zip(&y.positions).zip(&z.positions) {
        assert_eq!(*y, glam::DVec3::new(n.x, -n.y, -n.z) + 0.0);
        assert_eq!(*z, glam::DVec3::new(n.x, n.z, -n.y) + 0.0);
    }
    // The car's roof is its top: highest in +Y, lowest in native Y, highest in +Z.
    let top = |m: &linework::Mesh, axis: usize| {
        m.positions.iter().map(|p| p[axis]).fold(f64::MIN, f64::max)
    };
    let bottom = |m: &linework::Mesh, axis: usize| {
        m.positions.iter().map(|p| p[axis]).fold(f64::MAX, f64::min)
    };
    assert_eq!(top(&y, 1), -bottom(&native, 1));
    assert_eq!(top(&z, 2), -bottom(&native, 1));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("car.svg");
    let run = linework(&[
        "draw",
        path.to_str().unwrap(),
        "--ldraw-up",
        "z",
        "--view",
        "top",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// The lines a part's author drew (type 2): on a cube of side 2, its 12 edges, the top
/// face's diagonal (a flat mesh edge, as the quad is split along it) and a line between
/// two edge midpoints (on no corner). Welded onto the corners: 13, all along mesh edges;
/// `inspect` finds the 12 creases among them at 40°, no crease more; drawn from the iso
/// view with silhouettes, creases and the authored kind, the 6 outline edges are
/// silhouettes, the 3 inner ones creases, and the authored kind adds only the diagonal,
/// seen (length 2√2); without silhouettes, the outline is the authors' too.
#[test]
fn authored_lines_are_read_drawn_and_counted() {
    let mut cube = certified_cube(false);
    let c = [-1.0f64, 1.0];
    for &a in &c {
        for &b in &c {
            for axis in 0..3 {
                let (mut p, mut q) = ([0.0; 3], [0.0; 3]);
                p[axis] = -1.0;
                q[axis] = 1.0;
                p[(axis + 1) % 3] = a;
                q[(axis + 1) % 3] = a;
                p[(axis + 2) % 3] = b;
                q[(axis + 2) % 3] = b;
                cube += &format!(
                    "2 24 {} {} {} {} {} {}\n",
                    p[0], p[1], p[2], q[0], q[1], q[2]
                );
            }
        }
    }
    // The top (LDraw's −Y) quad, outward, runs (x, z) = (1,−1) (1,1) (−1,1) (−1,−1): its
    // fan splits it along (1,−1)–(−1,1).
    cube += "2 24 1 -1 -1 -1 -1 1\n2 24 0 -1 -1 1 -1 0\n";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cube.ldr");
    std::fs::write(&path, cube).unwrap();
    let options = linework::LoadOptions {
        authored_lines: true,
        ..Default::default()
    };
    let mesh = linework::load::load_mesh_with(&path, &options, &Default::default()).unwrap();
    assert_eq!(mesh.authored_lines.len(), 14);
    assert!(linework::load_mesh(&path)
        .unwrap()
        .authored_lines
        .is_empty());
    let model = Model::new(&mesh, &WeldOptions::default()).unwrap();
    assert_eq!(model.mesh.authored.len(), 13);
    assert_eq!(model.authored_edges.len(), 13);
    let cov = linework::inspect::AuthoredCoverage::new(&model, 40.0).unwrap();
    assert_eq!(
        (cov.lines, cov.along_edges, cov.covered, cov.extra_creases),
        (13, 13, 12, 0)
    );
    assert_eq!((cov.best_covered, cov.best_extra_creases), (12, 0));
    let lines = LineOptions {
        kinds: linework::KindSet::NONE
            .with(LineKind::Silhouette)
            .with(LineKind::Crease)
            .with(LineKind::Authored),
        ..LineOptions::default()
    };
    let d = model.draw(&CameraOptions::default(), &lines).unwrap();
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-6, "{what}: {a} != {b}");
    close(
        total3d(&d, Some(LineKind::Silhouette), true),
        12.0,
        "silhouettes",
    );
    close(total3d(&d, Some(LineKind::Crease), true), 6.0, "creases");
    close(
        total3d(&d, Some(LineKind::Authored), true),
        8f64.sqrt(),
        "authored",
    );
    let lines = LineOptions {
        kinds: linework::KindSet::NONE.with(LineKind::Authored),
        ..LineOptions::default()
    };
    let d = model.draw(&CameraOptions::default(), &lines).unwrap();
    close(
        total3d(&d, None, true),
        18.0 + 8f64.sqrt(),
        "the authors' lines alone",
    );
    // Through the command line: the layer, and inspect's lines.
    let svg = dir.path().join("cube.svg");
    let out = linework(&[
        "draw",
        path.to_str().unwrap(),
        "--kinds",
        "crease,authored",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains(r#"<g id="authored""#));
    let out = linework(&["inspect", path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("lines          13 (13 along one mesh edge)"),
        "{text}"
    );
}

/// A small LDraw expander of its own, for the test below: the sections of a packed
/// document by `0 FILE`, the main model (the lines before the first `0 FILE` where it has
/// any faces or references, else the first file), references found by name without
/// regard to case or slashes, as given or under `parts/`, `p/` and `models/`, and each
/// type 3 line one triangle, each type 4 line two. Returns the triangles and the bounds
/// of every corner, turned +Y up.
fn expand_independently(text: &str) -> (usize, glam::DVec3, glam::DVec3) {
    use std::collections::HashMap;
    let mut sections: Vec<(String, Vec<Vec<String>>)> = vec![(String::new(), Vec::new())];
    for line in text.lines() {
        let f: Vec<String> = line.split_whitespace().map(str::to_owned).collect();
        if f.len() >= 3 && f[0] == "0" && f[1] == "FILE" {
            sections.push((
                f[2..].join(" ").to_ascii_lowercase().replace('\\', "/"),
                Vec::new(),
            ));
        } else if matches!(f.first().map(String::as_str), Some("1" | "3" | "4")) {
            sections.last_mut().unwrap().1.push(f);
        }
    }
    let by_name: HashMap<&str, usize> = sections
        .iter()
        .enumerate()
        .rev()
        .map(|(i, s)| (s.0.as_str(), i))
        .collect();
    let find = |name: &str| {
        let n = name.to_ascii_lowercase().replace('\\', "/");
        ["", "parts/", "p/", "models/"]
            .iter()
            .find_map(|p| by_name.get(format!("{p}{n}").as_str()).copied())
    };
    let main = if sections[0].1.is_empty() { 1 } else { 0 };
    let num = |s: &str| s.parse::<f64>().unwrap();
    let mut triangles = 0;
    let (mut lo, mut hi) = (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY);
    // (section, rotation, offset)
    let mut stack = vec![(main, glam::DMat3::IDENTITY, glam::DVec3::ZERO)];
    while let Some((s, rot, off)) = stack.pop() {
        for f in &sections[s].1 {
            let v: Vec<f64> = f[2..].iter().take(12).map(|x| num(x)).collect();
            match f[0].as_str() {
                "1" => {
                    let Some(t) = find(&f[14..].join(" ")) else {
                        continue;
                    };
                    let m = glam::DMat3::from_cols_array(&[
                        v[3], v[6], v[9], v[4], v[7], v[10], v[5], v[8], v[11],
                    ]);
                    stack.push((t, rot * m, rot * glam::DVec3::new(v[0], v[1], v[2]) + off));
                }
                kind => {
                    let corners = if kind == "3" { 3 } else { 4 };
                    triangles += corners - 2;
                    for c in v[..3 * corners].chunks(3) {
                        let p = rot * glam::DVec3::new(c[0], c[1], c[2]) + off;
                        let p = glam::DVec3::new(p.x, -p.y, -p.z);
                        (lo, hi) = (lo.min(p), hi.max(p));
                    }
                }
            }
        }
    }
    (triangles, lo, hi)
}

/// Every packed model of `../shared/ldraw` loads, with the triangles (kept and zero-area
/// ones) and the bounds that the independent expander above finds; the four with OBJ
/// conversions have those conversions' triangle counts.
#[test]
fn every_packed_model_expands_as_an_independent_reading() {
    let dir = shared_ldraw("car.mpd").parent().unwrap().to_owned();
    let mut models: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mpd"))
        .collect();
    models.sort();
    assert_eq!(models.len(), 13);
    for path in models {
        let mesh = linework::load_mesh(&path).unwrap();
        let (triangles, lo, hi) = expand_independently(&std::fs::read_to_string(&path).unwrap());
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(
            mesh.triangles.len() + mesh.degenerate_triangles,
            triangles,
            "{name}"
        );
        let (mlo, mhi) = mesh.bounds().unwrap();
        assert!(
            mlo.distance(lo) < 1e-9 && mhi.distance(hi) < 1e-9,
            "{name}: {mlo}..{mhi} != {lo}..{hi}"
        );
        let want = match name.as_str() {
            "car.mpd" => 25_677,
            "6965-1-tieintercep_4h4mxk5.mpd" => 10_410,
            "30051-1-x-wingfighter-mini.mpd" => 20_458,
            "10174-1-imperialat-st-ucs.mpd" => 1_030_054,
            _ => continue,
        };
        assert_eq!(triangles, want, "{name}");
    }
}

/// Winding repair and certification, on a tetrahedron with one face wound the wrong way:
/// uncertified, that face is turned (1 triangle); every face certified, nothing is
/// turned and its 3 edges are inconsistent; only the others certified, it is turned to
/// agree with them and every edge is manifold.
#[test]
fn certified_faces_keep_their_winding_and_the_rest_is_repaired() {
    use glam::DVec3;
    let positions = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    // Outward but the last, which is reversed.
    let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 3, 2]];
    for (certified, reoriented, inconsistent) in [
        ([false; 4], 1, 0),
        ([true; 4], 0, 3),
        ([true, true, true, false], 1, 0),
    ] {
        let mut mesh = linework::Mesh {
            positions: positions.clone(),
            objects: vec!["tetra".into()],
            ..Default::default()
        };
        for (t, c) in faces.iter().zip(certified) {
            mesh.push_certified_triangle(*t, 0, linework::mesh::load::NO_MATERIAL, c);
        }
        let model = Model::new(&mesh, &WeldOptions::default()).unwrap();
        let [_, _, x, _] = model.topology.edge_counts();
        assert_eq!(
            (model.stats.reoriented_triangles, x),
            (reoriented, inconsistent),
            "{certified:?}"
        );
    }
}

/// A document of nested edge lines and one triangle keeps at most twice its triangles
/// and 1024 of them, with one warning, however many it expands to.
#[test]
fn nested_edge_lines_are_bounded() {
    let mut bomb = String::from("3 7 0 0 0 1 0 0 0 1 0\n");
    for k in 0..6 {
        bomb += &format!("1 7 0 0 0 1 0 0 0 1 0 0 0 1 l{k}.ldr\n");
    }
    for k in 0..6 {
        bomb += &format!("0 FILE l{k}.ldr\n");
        for j in 0..10 {
            bomb += &format!("1 7 {j} 0 0 1 0 0 0 1 0 0 0 1 l{}.ldr\n", k + 1);
        }
    }
    bomb += "0 FILE l6.ldr\n2 24 0 0 0 1 0 0\n";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lines.ldr");
    std::fs::write(&path, bomb).unwrap();
    let options = linework::LoadOptions {
        authored_lines: true,
        ..Default::default()
    };
    let mesh = linework::load::load_mesh_with(&path, &options, &Default::default()).unwrap();
    assert_eq!(mesh.authored_lines.len(), 2 + 1024);
    assert_eq!(mesh.warnings.len(), 1, "{:?}", mesh.warnings);
    assert!(mesh.warnings[0].contains("edge lines"));
}

/// Colours from a parts library's `LDConfig.ldr` (at its root, whatever its case): they
/// name and colour the codes the document leaves to it, override the built-in table, and
/// yield to the document's own `0 !COLOUR` lines.
#[test]
fn colours_come_from_the_librarys_ldconfig() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("ldraw");
    std::fs::create_dir_all(lib.join("parts")).unwrap();
    std::fs::write(
        lib.join("LDCONFIG.LDR"),
        "0 !COLOUR Library_Red CODE 4 VALUE #102030 EDGE #000000\n0 !COLOUR Library_Blue CODE 1 VALUE #405060 EDGE #000000\n",
    )
    .unwrap();
    std::fs::write(lib.join("parts/tri.dat"), "3 16 0 0 0 20 0 0 0 0 20\n").unwrap();
    let model = dir.path().join("model.ldr");
    std::fs::write(
        &model,
        "0 !COLOUR Own_Blue CODE 1 VALUE #0000FF EDGE #000000\n1 4 0 0 0 1 0 0 0 1 0 0 0 1 tri.dat\n1 1 50 0 0 1 0 0 0 1 0 0 0 1 tri.dat\n1 14 99 0 0 1 0 0 0 1 0 0 0 1 tri.dat\n",
    )
    .unwrap();
    let options = linework::LoadOptions {
        ldraw_library: Some(lib.clone()),
        ..Default::default()
    };
    let mesh = linework::load::load_mesh_with(&model, &options, &Default::default()).unwrap();
    assert!(mesh.warnings.is_empty(), "{:?}", mesh.warnings);
    let colour = |t: usize| {
        let m = mesh.triangle_materials[t] as usize;
        (mesh.materials[m].as_str(), mesh.material_colors[m].unwrap())
    };
    let rgb = |h: u32| {
        [
            (h >> 16) as f32 / 255.0,
            ((h >> 8) & 255) as f32 / 255.0,
            (h & 255) as f32 / 255.0,
        ]
    };
    assert_eq!(colour(0), ("Library_Red", rgb(0x102030)));
    assert_eq!(colour(1), ("Own_Blue", rgb(0x0000FF)));
    // Yellow (14) from the built-in table.
    assert_eq!(colour(2).0, "Yellow");
}

/// The TIE interceptor and the X-wing mini draw as their OBJ conversions do, line for
/// line, once read as the conversions were written: certification forgotten, coordinates
/// rounded to 1e-4 (as the OBJ files print them). Every kind's length, seen and hidden,
/// agrees to 1e-6 of it from the iso and top views. (From the front, an axis-aligned
/// view, one 8-unit crease of the X-wing lies along an outline in front and is seen in
/// one and not the other: the grazing the README's limitations describe.)
#[test]
fn packed_models_draw_as_their_obj_conversions() {
    for (mpd, obj) in [
        (
            "6965-1-tieintercep_4h4mxk5.mpd",
            "ldraw-6965-tie-interceptor.obj",
        ),
        (
            "30051-1-x-wingfighter-mini.mpd",
            "ldraw-30051-x-wing-mini.obj",
        ),
    ] {
        let mut mesh = linework::load_mesh(&shared_ldraw(mpd)).unwrap();
        mesh.certified.clear();
        for p in &mut mesh.positions {
            *p = (*p * 1e4).round() / 1e4 + 0.0;
        }
        let ldraw = Model::new(&mesh, &WeldOptions::default()).unwrap();
        let conv = Model::open(&shared_mesh(obj), &WeldOptions::default()).unwrap();
        let lines = LineOptions {
            kinds: linework::KindSet::NONE
                .with(LineKind::Silhouette)
                .with(LineKind::Crease)
                .with(LineKind::Boundary),
            ..with_hidden()
        };
        for view in [ViewPreset::Iso, ViewPreset::Top] {
            let camera = CameraOptions {
                view,
                ..Default::default()
            };
            let (a, b) = (
                ldraw.draw(&camera, &lines).unwrap(),
                conv.draw(&camera, &lines).unwrap(),
            );
            for ((kind, visible, la), (_, _, lb)) in lengths(&a).into_iter().zip(lengths(&b)) {
                assert_close(
                    la,
                    lb,
                    1e-6 * lb.max(1.0),
                    &format!("{mpd} {view:?} {kind:?} visible {visible}"),
                );
            }
        }
    }
}

/// Colour 24 is the edge colour of the colour a line is placed in: a face in 24 inside a
/// part placed in red takes red's `EDGE` value; in a colour whose table gives no edge
/// (the built-in light grey), LDraw's usual #333333.
#[test]
fn colour_24_is_the_edge_colour() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("edge.ldr");
    std::fs::write(
        &model,
        "0 !COLOUR Red CODE 4 VALUE #C91A09 EDGE #800000\n1 4 0 0 0 1 0 0 0 1 0 0 0 1 tri.dat\n3 24 0 0 50 20 0 50 0 0 70\n0 FILE tri.dat\n3 24 0 0 0 20 0 0 0 0 20\n",
    )
    .unwrap();
    let mesh = linework::load_mesh(&model).unwrap();
    let colour = |t: usize| {
        let m = mesh.triangle_materials[t] as usize;
        (mesh.materials[m].as_str(), mesh.material_colors[m].unwrap())
    };
    // (In the file's order: the part's face, then the main model's own.)
    assert_eq!(colour(0), ("Red edge", [128.0 / 255.0, 0.0, 0.0]));
    assert_eq!(colour(1), ("Light_Grey edge", [0.2; 3]));
}
