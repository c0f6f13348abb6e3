//! Hidden-line levels (`LineOptions::hidden_levels`): analytic counts of the front-facing
//! surfaces in front of each line, on plates and nested boxes, and the SVG's layers.

use glam::DVec3;
use linework::shapes::{cuboid, Part};
use linework::{CameraOptions, Drawing, KindSet, LineKind, LineOptions, ViewPreset};

use crate::util::*;

/// Total 3D length of the polylines of `kind` (or all) at hidden level `qi` (None: visible).
fn length_at(d: &Drawing, kind: Option<LineKind>, qi: Option<u32>) -> f64 {
    d.polylines
        .iter()
        .filter(|p| p.visible == qi.is_none() && p.qi == qi && kind.is_none_or(|k| p.kind == k))
        .map(length3d)
        .sum()
}

/// An open square sheet [−4, 4]² at z = 0 facing +Z, with two closed slabs in front of
/// its bottom edge (y = −4): A over x ∈ [−3, 3] at z ∈ [1, 2], B over x ∈ [−1, 3] at
/// z ∈ [3, 4].
fn sheet_and_slabs() -> Vec<Part> {
    let mut sheet = Part::new("sheet");
    for (x, y) in [(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)] {
        sheet.vertex(DVec3::new(x, y, 0.0));
    }
    sheet.quad(0, 1, 2, 3);
    vec![
        sheet,
        cuboid("a", DVec3::new(-3.0, -5.0, 1.0), DVec3::new(3.0, -3.0, 2.0)),
        cuboid("b", DVec3::new(-1.0, -5.0, 3.0), DVec3::new(3.0, -3.0, 4.0)),
    ]
}

/// Seen from the front, the sheet's bottom edge is behind no slab for x ∈ [−4, −3] and
/// [3, 4], one (A) for x ∈ [−3, −1] and two for x ∈ [−1, 3]: one closed slab counts one
/// front face. Deeper levels than asked are left out.
#[test]
fn a_sheet_behind_slabs_has_the_analytic_levels() {
    let m = model(&sheet_and_slabs());
    let camera = CameraOptions {
        view: ViewPreset::Front,
        ..Default::default()
    };
    let boundary = Some(LineKind::Boundary);
    for levels in [1, 2, 3] {
        let lines = LineOptions {
            kinds: KindSet::NONE.with(LineKind::Boundary),
            hidden_levels: levels,
            ..LineOptions::default()
        };
        let d = m.draw(&camera, &lines).unwrap();
        assert_close(
            length_at(&d, boundary, None),
            2.0 + 3.0 * 8.0,
            1e-4,
            "visible",
        );
        assert_close(length_at(&d, boundary, Some(1)), 2.0, 1e-4, "level 1");
        let two = if levels >= 2 { 4.0 } else { 0.0 };
        assert_close(length_at(&d, boundary, Some(2)), two, 1e-4, "level 2");
        assert!(d
            .polylines
            .iter()
            .all(|p| p.visible || p.qi.is_some_and(|q| q <= levels)));
    }
}

/// A cube [2, 4]³ inside a cube [0, 6]³, from a generic direction: the inner cube's nine
/// edges around its front faces are behind the outer cube's front face alone (level 1),
/// its three back edges behind its own front face too (level 2).
#[test]
fn a_cube_in_a_cube_has_the_analytic_levels() {
    let parts = [
        cuboid("outer", DVec3::ZERO, DVec3::splat(6.0)),
        cuboid("inner", DVec3::splat(2.0), DVec3::splat(4.0)),
    ];
    let m = model(&parts);
    for dir in [
        DVec3::new(0.3, 0.5, 1.0),
        DVec3::new(-1.0, 0.7, -0.4),
        DVec3::new(0.9, -0.6, 0.2),
    ] {
        let camera = CameraOptions {
            eye: Some(DVec3::splat(3.0) + dir * 40.0),
            target: Some(DVec3::splat(3.0)),
            ..Default::default()
        };
        let lines = LineOptions {
            hidden_levels: 3,
            group_by_object: true,
            ..LineOptions::default()
        };
        let d = m.draw(&camera, &lines).unwrap();
        let inner = |qi: Option<u32>| -> f64 {
            let of = |p: &&linework::Polyline| p.object.as_deref() == Some("inner");
            let mut copy = d.clone();
            copy.polylines.retain(|p| of(&p));
            length_at(&copy, None, qi)
        };
        assert_close(inner(None), 0.0, 1e-6, "inner visible");
        assert_close(inner(Some(1)), 9.0 * 2.0, 1e-4, "inner level 1");
        assert_close(inner(Some(2)), 3.0 * 2.0, 1e-4, "inner level 2");
        assert_close(inner(Some(3)), 0.0, 1e-6, "inner level 3");
    }
}

/// The SVG has a layer per level, deepest first, and without levels one `hidden` layer;
/// the JSON names each hidden polyline's level.
#[test]
fn levels_have_their_own_layers_and_json_qi() {
    let m = model(&sheet_and_slabs());
    let camera = CameraOptions {
        view: ViewPreset::Front,
        ..Default::default()
    };
    let lines = LineOptions {
        hidden_levels: 2,
        ..LineOptions::default()
    };
    let svg = linework::output::to_svg(&m.draw(&camera, &lines).unwrap(), &Default::default());
    let at = |id: &str| {
        svg.find(&format!("id=\"{id}\""))
            .unwrap_or_else(|| panic!("no layer {id}"))
    };
    assert!(at("hidden-2") < at("hidden-1") && at("hidden-1") < at("silhouette"));
    assert!(!svg.contains("id=\"hidden\""));
    let json = linework::output::to_json(&m.draw(&camera, &lines).unwrap());
    assert!(json.contains("\"qi\":1") && json.contains("\"qi\":2"));
    let plain = linework::output::to_json(&m.draw(&camera, &with_hidden()).unwrap());
    assert!(!plain.contains("\"qi\""));
}

/// Front-facing surfaces (clusters of hits within twice the ray offset, front where any
/// is) on the ray from `p` along `dir` beyond `offset`, by testing every triangle in f64.
fn brute_front_surfaces(tris: &[([DVec3; 3], DVec3)], p: DVec3, dir: DVec3, offset: f64) -> u32 {
    let mut hits: Vec<(f64, bool)> = Vec::new();
    for ([a, b, c], n) in tris {
        let (e1, e2) = (*b - *a, *c - *a);
        let h = dir.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-300 {
            continue;
        }
        let s = p - *a;
        let u = s.dot(h) / det;
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        let t = e2.dot(q) / det;
        if u >= -1e-5 && v >= -1e-5 && u + v <= 1.0 + 1e-5 && t > offset {
            hits.push((t, n.dot(dir) > 1e-4));
        }
    }
    hits.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut surfaces, mut k) = (0, 0);
    while k < hits.len() {
        let (first, mut front) = (hits[k].0, false);
        while k < hits.len() && hits[k].0 - first <= 2.0 * offset {
            front |= hits[k].1;
            k += 1;
        }
        surfaces += front as u32;
    }
    surfaces
}

/// On the AT-ST (1M triangles), the level of sampled points on hidden lines equals a
/// brute-force count over every triangle at ≥ 99.9 % of them.
#[test]
fn at_st_levels_match_a_brute_force_count() {
    use rayon::prelude::*;
    let m =
        linework::Model::open(&shared_mesh("ldraw-10174-at-st.obj"), &Default::default()).unwrap();
    let lines = LineOptions {
        hidden_levels: 2,
        kinds: KindSet::NONE
            .with(LineKind::Silhouette)
            .with(LineKind::Crease),
        ..LineOptions::default()
    };
    let d = m.draw(&CameraOptions::default(), &lines).unwrap();
    let eye = DVec3::from(d.camera.eye);
    let toward_eye = (eye - DVec3::from(d.camera.target)).normalize(); // orthographic
    let pos = |v: u32| m.mesh.to_file_coords(m.mesh.positions[v as usize]);
    let tris: Vec<([DVec3; 3], DVec3)> = (0..m.topology.triangles.len())
        .map(|f| {
            (
                m.topology.triangles[f].map(pos),
                m.topology.normals[f].as_dvec3(),
            )
        })
        .collect();
    let mut samples: Vec<(DVec3, u32)> = Vec::new();
    for p in d.polylines.iter().filter(|p| !p.visible) {
        for w in p.points3d.windows(2) {
            samples.push(((DVec3::from(w[0]) + DVec3::from(w[1])) * 0.5, p.qi.unwrap()));
        }
    }
    let stride = (samples.len() / 1000).max(1);
    let picked: Vec<(DVec3, u32)> = samples.into_iter().step_by(stride).collect();
    let offset = linework::bvh::RAY_OFFSET_REL as f64 * m.mesh.diagonal;
    let agree = picked
        .par_iter()
        .filter(|&&(p, qi)| brute_front_surfaces(&tris, p, toward_eye, offset).max(1) == qi)
        .count();
    let share = agree as f64 / picked.len() as f64;
    assert!(picked.len() >= 900, "{} samples", picked.len());
    assert!(
        share >= 0.999,
        "{agree} of {} sampled points agree",
        picked.len()
    );
}
