//! `inspect`: analytic histograms, welding reports, the suggestion on a CAD part checked
//! against an independent count, and the command line.

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;
use linework::inspect::Report;
use linework::shapes::{cylinder, to_mesh, unwelded_cuboid, uv_sphere};
use linework::WeldOptions;

use crate::util::{asset, linework, shared_mesh};

fn report(parts: &[linework::shapes::Part]) -> Report {
    let mesh = to_mesh(parts);
    Report::analyze(Path::new("test.obj"), &mesh, &WeldOptions::default(), 40.0)
        .unwrap()
        .1
}

#[test]
fn cube_of_six_separate_faces() {
    let r = report(&unwelded_cuboid(DVec3::splat(-1.0), DVec3::splat(1.0)));
    assert_eq!(r.objects, 6);
    assert_eq!((r.vertices.input, r.vertices.welded), (24, 8));
    assert_eq!(
        r.vertices.cross_object_welds, 8,
        "every corner joins three faces"
    );
    assert_eq!(r.edges.boundary_before_weld, 24);
    assert_eq!(r.edges.boundary, 0);
    assert_eq!(r.edges.interior, 18);
    assert_eq!(r.dihedral_histogram_deg[90], 12, "the cube's 12 edges");
    assert_eq!(r.dihedral_histogram_deg[0], 6, "the faces' diagonals");
    assert_eq!(r.dihedral_histogram_deg.iter().sum::<usize>(), 18);
    assert_eq!((r.components.total, r.components.closed), (1, 1));
    assert_eq!(r.creases_at(40.0), Some(12));
    assert_eq!(r.creases_at(90.0), Some(12));
}

#[test]
fn regular_prism_has_its_analytic_angles() {
    for n in [5u32, 6, 8, 12] {
        let r = report(&[cylinder("prism", DVec3::ZERO, 1.0, 2.0, n, (true, true))]);
        let side = 360.0 / n as f32; // between neighbouring side faces
        let h = &r.dihedral_histogram_deg;
        // The bin holding 360/n: float noise may put an exact integer just below it.
        let side_count: usize = h[(side - 0.01).floor() as usize..=(side + 0.01).floor() as usize]
            .iter()
            .sum();
        assert_eq!(side_count, n as usize, "n = {n}: side edges at {side}°");
        let cap: usize = h[89..=90].iter().sum();
        assert_eq!(cap, 2 * n as usize, "n = {n}: cap edges at 90°");
        // Side quads' diagonals and cap fans are flat.
        assert_eq!(h[0], n as usize * 3, "n = {n}: flat edges");
        assert_eq!(r.edges.boundary, 0);
    }
}

#[test]
fn sphere_angles_stay_below_the_segment_angle() {
    for (seg, rings) in [(16, 8), (32, 16), (64, 32)] {
        let r = report(&[uv_sphere("s", DVec3::ZERO, 1.0, seg, rings)]);
        let limit = 360.0 / seg as f64 + 1e-3;
        let max_bin = r
            .dihedral_histogram_deg
            .iter()
            .rposition(|&n| n > 0)
            .unwrap();
        assert!(
            (max_bin as f64) < limit,
            "{seg}x{rings}: an angle in bin {max_bin}° ≥ {limit}"
        );
        assert_eq!(r.creases_at(40.0), Some(0));
        assert_eq!(
            r.suggested_crease_angle_deg, None,
            "a smooth sphere has no creases to suggest"
        );
    }
}

#[test]
fn borders_and_intersections_are_counted() {
    // Six faces as six objects: every cube edge is a border between two of them.
    let r = report(&unwelded_cuboid(DVec3::splat(-1.0), DVec3::splat(1.0)));
    assert_eq!(r.lines.border_edges_by_object, 12);
    assert_eq!(r.lines.border_edges_by_material, 0);
    assert_eq!(r.lines.intersection_segments, 0);
    // A box through another: its four long sides cross the other's two end faces (one
    // segment per pair of crossing triangles), and no edge joins the two boxes.
    let r = report(&[
        linework::shapes::cuboid("a", DVec3::ZERO, DVec3::splat(2.0)),
        linework::shapes::cuboid("b", DVec3::new(0.5, 0.5, -1.0), DVec3::new(1.5, 1.5, 3.0)),
    ]);
    assert_eq!(r.lines.border_edges_by_object, 0);
    assert!(r.lines.intersection_segments >= 8, "{:?}", r.lines);
    // 8 side triangles of b and the 4 end triangles of a.
    assert_eq!(r.lines.intersecting_triangles, 12, "{:?}", r.lines);
    let text = r.to_text();
    assert!(
        text.contains("intersections  ") && text.contains("border edges   0"),
        "{text}"
    );
}

#[test]
fn duplicate_faces_are_counted_apart_from_degenerate_ones() {
    // A box with its top stored again (as another object, with its own vertices) and a
    // zero-area triangle.
    let mut parts = vec![linework::shapes::cuboid("box", DVec3::ZERO, DVec3::ONE)];
    let mut top = linework::shapes::Part::new("top again");
    let v: Vec<u32> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        .iter()
        .map(|&(x, z)| top.vertex(DVec3::new(x, 1.0, z)))
        .collect();
    top.quad(v[0], v[3], v[2], v[1]);
    let a = top.vertex(DVec3::new(2.0, 0.0, 0.0));
    let b = top.vertex(DVec3::new(3.0, 0.0, 0.0));
    let c = top.vertex(DVec3::new(4.0, 0.0, 0.0));
    top.triangles.push([a, b, c]);
    parts.push(top);
    let r = report(&parts);
    assert_eq!((r.triangles, r.degenerate, r.duplicates), (12, 3, 2));
    assert!(r
        .to_text()
        .contains("(3 dropped: 1 degenerate, 2 duplicates)"));
    assert_eq!(
        r.edges.nonmanifold + r.edges.inconsistent,
        0,
        "{:?}",
        r.edges
    );
}

#[test]
fn teapot_patches_report_their_seams_closed() {
    let path = shared_mesh("newell-teapot-patches.obj");
    let mesh = linework::load_obj(&path).unwrap();
    let r = Report::analyze(&path, &mesh, &WeldOptions::default(), 40.0)
        .unwrap()
        .1;
    assert_eq!(r.objects, 32);
    assert!(r.vertices.welded < r.vertices.input);
    assert!(
        r.vertices.cross_object_welds > 400,
        "{}",
        r.vertices.cross_object_welds
    );
    assert!(
        r.edges.boundary_before_weld >= 32 * 4 * 16,
        "every patch border open: {}",
        r.edges.boundary_before_weld
    );
    assert_eq!(r.edges.boundary, 256);
    let text = r.to_text();
    assert!(
        text.contains(&format!(
            "{} before welding -> 256 after",
            r.edges.boundary_before_weld
        )),
        "{text}"
    );
}

/// The dihedral angles of a closed, consistently wound OBJ, computed here from its raw
/// `v`/`f` lines with a hash map of edges — independently of the library's stages.
fn raw_dihedral_angles(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut v: Vec<DVec3> = Vec::new();
    let mut faces: Vec<[usize; 3]> = Vec::new();
    for line in text.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first() {
            Some(&"v") => v.push(DVec3::new(
                w[1].parse().unwrap(),
                w[2].parse().unwrap(),
                w[3].parse().unwrap(),
            )),
            Some(&"f") => {
                let idx: Vec<usize> = w[1..]
                    .iter()
                    .map(|s| s.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                    .collect();
                for k in 1..idx.len() - 1 {
                    faces.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    let normal = |f: &[usize; 3]| (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]).normalize();
    let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (i, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    edges
        .values()
        .filter(|fs| fs.len() == 2)
        .map(|fs| {
            normal(&faces[fs[0]])
                .dot(normal(&faces[fs[1]]))
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees()
        })
        .collect()
}

#[test]
fn fandisk_suggestion_sits_in_the_valley_and_counts_match() {
    let path = shared_mesh("fandisk.obj");
    let mesh = linework::load_obj(&path).unwrap();
    let r = Report::analyze(&path, &mesh, &WeldOptions::default(), 40.0)
        .unwrap()
        .1;
    let s = r
        .suggested_crease_angle_deg
        .expect("fandisk has a clear valley");
    let h = &r.dihedral_histogram_deg;
    let interior: usize = h.iter().sum();
    // In the valley: the bins around the suggestion are nearly empty, with real creases above.
    let around: usize = h[s as usize - 2..=s as usize + 2].iter().sum();
    assert!(
        around * 1000 < interior,
        "bins around {s}° hold {around} of {interior}"
    );
    let above: usize = h[s as usize..].iter().sum();
    assert!(above > 500, "{above} creases above {s}°");
    assert!(
        r.suggestion_reason.contains("valley"),
        "{}",
        r.suggestion_reason
    );
    // Crease counts agree with the independent computation, at the suggestion and the rest.
    let raw = raw_dihedral_angles(&path);
    assert_eq!(raw.len(), r.edges.interior);
    // (f32 against f64: an edge within 1e-3° of a threshold may fall either way.)
    for (angle, count) in &r.creases_at.0 {
        let at_least = raw.iter().filter(|&&a| a >= *angle as f64 + 1e-3).count();
        let at_most = raw.iter().filter(|&&a| a >= *angle as f64 - 1e-3).count();
        assert!(
            (at_least..=at_most).contains(count),
            "creases at {angle}°: {count} not in {at_least}..={at_most}"
        );
    }
    assert!(r.creases_at(s).is_some());
}

#[test]
fn scans_get_no_invented_suggestion() {
    for name in ["stanford-bunny.obj", "spot.obj"] {
        let path = shared_mesh(name);
        let mesh = linework::load_obj(&path).unwrap();
        let r = Report::analyze(&path, &mesh, &WeldOptions::default(), 40.0)
            .unwrap()
            .1;
        assert_eq!(
            r.suggested_crease_angle_deg, None,
            "{name}: {}",
            r.suggestion_reason
        );
        assert!(r.suggestion_reason.starts_with("no clear valley"), "{name}");
    }
}

#[test]
fn inspect_command_text_json_and_pictures() {
    let car = shared_mesh("ldraw-car.obj");
    let car = car.to_str().unwrap();
    let o = linework(&["inspect", car]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for section in [
        "Input",
        "Welding",
        "Topology",
        "Crease angles",
        "suggested",
        "creases at",
    ] {
        assert!(
            text.contains(section),
            "text report lacks {section}:\n{text}"
        );
    }

    let o = linework(&["inspect", car, "--json", "--crease-angle", "37.5"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["file"].as_str().unwrap().ends_with("ldraw-car.obj"));
    assert_eq!(v["objects"], 61);
    for k in ["input", "welded", "cross_object_welds"] {
        assert!(v["vertices"][k].is_u64(), "vertices.{k}");
    }
    for k in [
        "interior",
        "boundary",
        "boundary_before_weld",
        "nonmanifold",
    ] {
        assert!(v["edges"][k].is_u64(), "edges.{k}");
    }
    assert!(v["components"]["total"].is_u64() && v["components"]["closed"].is_u64());
    assert!(
        v["triangles"].is_u64() && v["degenerate"].is_u64() && v["reoriented_triangles"].is_u64()
    );
    assert_eq!(v["dihedral_histogram_deg"].as_array().unwrap().len(), 181);
    let keys: Vec<&String> = v["creases_at"].as_object().unwrap().keys().collect();
    for k in ["10", "20", "30", "40", "60", "90", "37.5"] {
        assert!(
            keys.iter().any(|x| *x == k),
            "creases_at lacks {k}: {keys:?}"
        );
    }
    assert!(v["suggested_crease_angle_deg"].is_f64() || v["suggested_crease_angle_deg"].is_null());
    assert!(v["suggestion_reason"].is_string());

    let dir = tempfile::tempdir().unwrap();
    let (svg, png) = (dir.path().join("car.svg"), dir.path().join("car.png"));
    let o = linework(&[
        "inspect",
        car,
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--size",
        "600x500",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    let tree = usvg::Tree::from_str(&svg_text, &usvg::Options::default()).unwrap();
    assert_eq!(tree.size().to_int_size().width(), 600);
    assert_eq!(
        tree.size().to_int_size().height(),
        500 + linework::inspect::PANEL_HEIGHT
    );
    assert!(
        svg_text.contains(linework::inspect::BOUNDARY_COLOR),
        "LDraw parts have boundaries"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // The PNG shows the drawing: plenty of non-white pixels above the panel.
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
    let drawn = pixmap.pixels()[..(600 * 500) as usize]
        .iter()
        .filter(|p| p.red() < 200 || p.green() < 200)
        .count();
    assert!(drawn > 5000, "{drawn} drawn pixels");
}

#[test]
fn inspect_bad_input_is_the_same_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let o = linework(&["inspect", bad.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.obj:3:") && err.contains("missing vertex") && err.lines().count() == 1,
        "{err}"
    );
    assert!(o.stdout.is_empty());
    let o = linework(&["inspect", dir.path().join("none.obj").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let o = linework(&["inspect", bad.to_str().unwrap(), "--crease-angle", "x"]);
    assert_eq!(o.status.code(), Some(2));
    let out = dir.path().join("no/dir/p.png");
    let cube = asset("cube-unwelded.obj");
    let o = linework(&[
        "inspect",
        cube.to_str().unwrap(),
        "--png",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write"));
}
