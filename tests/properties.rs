//! Property tests (proptest): welding, the edge table, and the visible lines of random
//! convex bodies from random views, each against an independent computation.

use std::collections::HashMap;

use glam::{DMat3, DVec3};
use linework::adjacency::{EdgeTopology, Topology};
use linework::shapes::{to_mesh, uv_sphere, Part};
use linework::weld::{weld, WeldOptions};
use linework::{KindSet, LineKind, LineOptions, Mesh};
use proptest::prelude::*;

use crate::util::*;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 48,
        ..ProptestConfig::default()
    }
}

/// A soup over lattice points (spacing 0.1 in a 10³ box), each stored several times
/// with a jitter far below the weld tolerance.
fn soup() -> impl Strategy<Value = Mesh> {
    (
        prop::collection::vec((0..10i32, 0..10i32, 0..10i32), 3..30),
        prop::collection::vec((0..30usize, 0..30usize, 0..30usize), 1..60),
        prop::collection::vec(-1.0..1.0f64, 3),
    )
        .prop_map(|(sites, tris, jitter)| {
            let site = |i: usize| {
                let (x, y, z) = sites[i % sites.len()];
                DVec3::new(x as f64, y as f64, z as f64) * 0.1
            };
            let j = DVec3::new(jitter[0], jitter[1], jitter[2]) * 1e-8;
            let mut positions = Vec::new();
            let mut triangles = Vec::new();
            for (k, &(a, b, c)) in tris.iter().enumerate() {
                let base = positions.len() as u32;
                for (n, i) in [a, b, c].into_iter().enumerate() {
                    // Every corner its own copy, some nudged.
                    let nudge = if (k + n) % 3 == 0 { j } else { DVec3::ZERO };
                    positions.push(site(i) + nudge);
                }
                triangles.push([base, base + 1, base + 2]);
            }
            Mesh::from_triangles(positions, triangles)
        })
}

/// The triangles of a welded mesh as sets of positions (rounded), independent of the
/// vertex numbering.
fn as_position_sets(m: &linework::WeldedMesh) -> Vec<[[i64; 3]; 3]> {
    let key = |v: u32| {
        let p = m.to_file_coords(m.positions[v as usize]);
        (p * 1e6).round().to_array().map(|x| x as i64)
    };
    let mut out: Vec<[[i64; 3]; 3]> = m
        .triangles
        .iter()
        .map(|t| {
            let mut k = t.map(key);
            k.sort();
            k
        })
        .collect();
    out.sort();
    out
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn welding_twice_is_welding_once(mesh in soup()) {
        let options = WeldOptions::default();
        let Ok(once) = weld(&mesh, &options) else {
            return Ok(()); // every triangle collinear: nothing to weld
        };
        if once.triangles.is_empty() {
            return Ok(());
        }
        let again_mesh = Mesh::from_triangles(
            once.positions.iter().map(|&p| once.to_file_coords(p)).collect(),
            once.triangles.clone(),
        );
        let twice = weld(&again_mesh, &options).unwrap();
        prop_assert_eq!(twice.positions.len(), once.positions.len());
        prop_assert_eq!(as_position_sets(&twice), as_position_sets(&once));
        // Every lattice site is one vertex: copies and nudges are welded.
        let mut sites: Vec<[i64; 3]> = mesh
            .positions
            .iter()
            .map(|p| (*p * 10.0).round().to_array().map(|x| x as i64))
            .collect();
        sites.sort();
        sites.dedup();
        prop_assert!(once.positions.len() <= sites.len());
    }
}

/// A closed genus-0 body: a UV sphere with random resolution, random faces flipped and
/// random faces cut loose into another object (their vertices duplicated).
fn scrambled_sphere() -> impl Strategy<Value = (Part, Vec<bool>, Vec<bool>)> {
    (3u32..12, 2u32..8).prop_flat_map(|(seg, rings)| {
        let sphere = uv_sphere("ball", DVec3::ZERO, 1.0, seg, rings);
        let n = sphere.triangles.len();
        (
            Just(sphere),
            prop::collection::vec(any::<bool>(), n),
            prop::collection::vec(prop::bool::weighted(0.2), n),
        )
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn edge_table_invariants_after_welding_and_repair((sphere, flip, loose) in scrambled_sphere()) {
        let mut kept = sphere.clone();
        kept.triangles.clear();
        let mut cut = Part::new("cut");
        for (t, tri) in sphere.triangles.iter().enumerate() {
            let tri = if flip[t] { [tri[0], tri[2], tri[1]] } else { *tri };
            if loose[t] {
                let v = tri.map(|i| cut.vertex(sphere.positions[i as usize]));
                cut.triangles.push(v);
            } else {
                kept.triangles.push(tri);
            }
        }
        let welded = weld(&to_mesh(&[kept, cut]), &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        topo.validate().map_err(TestCaseError::fail)?;
        // Closed and orientable: every edge manifold, each once in each direction.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &topo.triangles {
            for k in 0..3 {
                *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        for e in &topo.edges {
            prop_assert_eq!(e.topology, EdgeTopology::Manifold);
            let [a, b] = e.v;
            prop_assert_eq!(directed.get(&(a, b)), Some(&1));
            prop_assert_eq!(directed.get(&(b, a)), Some(&1));
        }
        // Euler characteristic of a sphere, and outward normals.
        let (v, e, f) = (welded.positions.len() as i64, topo.edges.len() as i64, topo.triangles.len() as i64);
        prop_assert_eq!(v - e + f, 2);
        for (t, n) in topo.triangles.iter().zip(&topo.normals) {
            let c: glam::Vec3 = t.iter().map(|&i| welded.positions[i as usize]).sum::<glam::Vec3>() / 3.0;
            // The sphere is centred on the origin of the file.
            prop_assert!(n.as_dvec3().dot(welded.to_file_coords(c)) > 0.0);
        }
    }
}

/// A random convex body: a UV sphere stretched along its axes, turned and moved.
fn convex_body() -> impl Strategy<Value = Part> {
    (
        4u32..14,
        3u32..9,
        prop::collection::vec(0.3..3.0f64, 3),
        prop::collection::vec(-3.0..3.0f64, 3),
        prop::collection::vec(-5.0..5.0f64, 3),
    )
        .prop_map(|(seg, rings, scale, angles, offset)| {
            let mut p = uv_sphere("body", DVec3::ZERO, 1.0, seg, rings);
            let m = DMat3::from_euler(glam::EulerRot::XYZ, angles[0], angles[1], angles[2])
                * DMat3::from_diagonal(DVec3::new(scale[0], scale[1], scale[2]));
            let t = DVec3::new(offset[0], offset[1], offset[2]);
            for q in &mut p.positions {
                *q = m * *q + t;
            }
            p
        })
}

fn unit_dir() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("not too short", |(x, y, z)| x * x + y * y + z * z > 0.05)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn convex_bodies_show_exactly_their_front_region(body in convex_body(), dir in unit_dir()) {
        // Computed here from the part itself: per face, whether it faces the eye; per
        // edge, its faces. The visible silhouette is every edge between a front and a
        // back face; the visible creases are the sharp edges between two front faces,
        // the hidden ones those between two back faces — nothing else is hidden.
        let crease = 40.0f64;
        let normal = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| body.positions[i as usize]);
            (b - a).cross(c - a).normalize()
        };
        let normals: Vec<DVec3> = body.triangles.iter().map(normal).collect();
        if normals.iter().any(|n| n.dot(dir).abs() < 1e-3 || !n.is_finite()) {
            return Ok(()); // a face (nearly) edge-on: either answer is right
        }
        let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (f, t) in body.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push(f);
            }
        }
        let (mut silhouette, mut front_creases, mut back_creases) = (0.0, 0.0, 0.0);
        for (&(a, b), faces) in &edges {
            let len = body.positions[a as usize].distance(body.positions[b as usize]);
            let (n0, n1) = (normals[faces[0]], normals[faces[1]]);
            let (f0, f1) = (n0.dot(dir) > 0.0, n1.dot(dir) > 0.0);
            let angle = n0.angle_between(n1).to_degrees();
            if f0 != f1 {
                silhouette += len;
            } else if angle >= crease {
                if (angle - crease).abs() < 1e-3 {
                    return Ok(()); // at the threshold: f32 may decide either way
                }
                if f0 { front_creases += len } else { back_creases += len }
            }
        }
        let m = model(std::slice::from_ref(&body));
        let center = m.mesh.center;
        let d = m
            .draw(
                &linework::CameraOptions {
                    eye: Some(center + dir * 100.0),
                    target: Some(center),
                    ..Default::default()
                },
                &LineOptions {
                    kinds: KindSet::NONE.with(LineKind::Silhouette).with(LineKind::Crease),
                    ..with_hidden()
                },
            )
            .unwrap();
        let tol = 1e-4 * (1.0 + silhouette + front_creases + back_creases);
        prop_assert!((total3d(&d, Some(LineKind::Silhouette), true) - silhouette).abs() < tol);
        prop_assert!((total3d(&d, Some(LineKind::Silhouette), false)).abs() < tol);
        prop_assert!((total3d(&d, Some(LineKind::Crease), true) - front_creases).abs() < tol);
        prop_assert!((total3d(&d, Some(LineKind::Crease), false) - back_creases).abs() < tol);
    }
}
