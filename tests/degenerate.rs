//! Degenerate geometry and cameras: each case draws, without a panic or a hang, what the
//! geometry says, and every visibility mode draws it as one ray per piece does (where a
//! shortcut is in doubt, it falls back to rays).

use glam::DVec3;
use linework::shapes::{cuboid, Part};
use linework::{CameraOptions, LineKind, LineOptions, Mesh, Model, Polyline, WeldOptions};

use crate::same_drawings::assert_every_mode_draws_the_same;
use crate::util::*;

fn all_finite(p: &Polyline) -> bool {
    p.points
        .iter()
        .all(|q| q[0].is_finite() && q[1].is_finite())
        && p.points3d.iter().flatten().all(|x| x.is_finite())
}

/// Whether the point `q` (file coordinates) lies on one of the polylines selected.
fn on_lines(d: &linework::Drawing, q: DVec3, visible: bool) -> bool {
    d.polylines
        .iter()
        .filter(|p| p.visible == visible)
        .any(|p| {
            let pts: Vec<DVec3> = p.points3d.iter().map(|&a| DVec3::from(a)).collect();
            let n = pts.len();
            (0..if p.closed { n } else { n - 1 }).any(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                let t = ((q - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                q.distance(a.lerp(b, t)) < 1e-5
            })
        })
}

#[test]
fn eye_inside_the_model() {
    // From the centre of a box, looking at its far wall: every face turns away from the
    // eye, nothing is in front of the walls, so the wall's four edges are seen.
    let m = model(&[cuboid("room", DVec3::splat(-1.0), DVec3::splat(1.0))]);
    let view = CameraOptions {
        eye: Some(DVec3::ZERO),
        target: Some(DVec3::new(0.0, 0.0, -1.0)),
        perspective_fov_deg: Some(120.0),
        ..Default::default()
    };
    let d = m.draw(&view, &with_hidden()).unwrap();
    assert_every_mode_draws_the_same(&m, &view, "eye inside");
    assert!(d.polylines.iter().all(all_finite));
    for q in [
        DVec3::new(1.0, 0.0, -1.0),
        DVec3::new(-1.0, 0.0, -1.0),
        DVec3::new(0.0, 1.0, -1.0),
        DVec3::new(0.0, -1.0, -1.0),
    ] {
        assert!(
            on_lines(&d, q, true),
            "the far wall's edge through {q} is seen"
        );
    }
    assert!(
        d.polylines.iter().all(|p| p.visible),
        "nothing hides from inside"
    );
    assert!(d.polylines.iter().all(|p| p.kind == LineKind::Crease));
}

#[test]
fn eye_in_the_plane_of_a_face() {
    // The eye in the plane of the top face y = 1: that face is seen edge-on. The x = 1
    // face is the only one facing the eye; its square outline is the silhouette.
    let m = model(&[cuboid("box", DVec3::ZERO, DVec3::ONE)]);
    let view = CameraOptions {
        eye: Some(DVec3::new(3.0, 1.0, 0.5)),
        target: Some(DVec3::new(0.5, 1.0, 0.5)),
        perspective_fov_deg: Some(40.0),
        ..Default::default()
    };
    let d = m.draw(&view, &LineOptions::default()).unwrap();
    assert_every_mode_draws_the_same(&m, &view, "eye in a face's plane");
    assert!(d.polylines.iter().all(all_finite));
    let visible = total3d(&d, None, true);
    assert!((4.0 - 1e-4..=7.0 + 1e-4).contains(&visible), "{visible}");
    for q in [
        DVec3::new(1.0, 0.0, 0.5),
        DVec3::new(1.0, 1.0, 0.5),
        DVec3::new(1.0, 0.5, 0.0),
        DVec3::new(1.0, 0.5, 1.0),
    ] {
        assert!(on_lines(&d, q, true), "{q}");
    }
}

#[test]
fn coplanar_duplicate_and_overlapping_faces() {
    // LDraw's z-fighting: a box with its x = 1 face stored twice (as another object),
    // and a smaller quad lying on that face (a sticker).
    let boxed = cuboid("box", DVec3::ZERO, DVec3::ONE);
    let mut twin = Part::new("twin");
    let v: Vec<u32> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        .iter()
        .map(|&(y, z)| twin.vertex(DVec3::new(1.0, y, z)))
        .collect();
    twin.quad(v[0], v[1], v[2], v[3]);
    let mut sticker = Part::new("sticker");
    let v: Vec<u32> = [(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)]
        .iter()
        .map(|&(y, z)| sticker.vertex(DVec3::new(1.0, y, z)))
        .collect();
    sticker.quad(v[0], v[1], v[2], v[3]);
    let plain = model(std::slice::from_ref(&boxed));
    let m = model(&[boxed, twin, sticker]);
    let view = ortho_from(DVec3::new(1.0, 0.8, 0.6));
    let d = m.draw(&view, &with_hidden()).unwrap();
    let p = plain.draw(&view, &with_hidden()).unwrap();
    assert_every_mode_draws_the_same(&m, &view, "twin faces and a sticker");
    // The box's nine visible edges (length 9) and three hidden ones are still right.
    let box_only = |d: &linework::Drawing, visible: bool| {
        total3d(d, None, visible)
            - d.polylines
                .iter()
                .filter(|p| p.visible == visible)
                .filter(|p| {
                    p.points3d
                        .iter()
                        .all(|q| (q[0] - 1.0).abs() < 1e-9 && (0.2..0.8).contains(&q[1]))
                })
                .map(length3d)
                .sum::<f64>()
    };
    assert_close(box_only(&p, true), 9.0, 1e-4, "plain box, visible");
    assert_close(box_only(&d, true), 9.0, 1e-4, "with the twin, visible");
    assert_close(box_only(&d, false), 3.0, 1e-4, "with the twin, hidden");
    // The sticker's outline lies on the face it covers: seen, not hidden by the face.
    for q in [
        DVec3::new(1.0, 0.5, 0.25),
        DVec3::new(1.0, 0.5, 0.75),
        DVec3::new(1.0, 0.25, 0.5),
        DVec3::new(1.0, 0.75, 0.5),
    ] {
        assert!(on_lines(&d, q, true), "sticker edge through {q}");
    }
}

#[test]
fn needles_and_zero_length_edges() {
    // A unit square with a needle along its bottom edge (its apex 1e-9 above the edge),
    // and a triangle whose two corners are one point (stored twice).
    let positions = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.5, 1e-9, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    let triangles = vec![[0, 1, 4], [0, 4, 3], [4, 1, 2], [4, 2, 3], [3, 5, 2]];
    let mesh = Mesh::from_triangles(positions, triangles);
    let m = Model::new(&mesh, &WeldOptions::default()).unwrap();
    for dir in [
        DVec3::Z,
        DVec3::new(0.3, 0.2, 1.0),
        DVec3::new(0.0, -1.0, 0.2),
    ] {
        let d = m.draw(&ortho_from(dir), &with_hidden()).unwrap();
        assert_every_mode_draws_the_same(&m, &ortho_from(dir), &format!("needles, {dir}"));
        assert!(d.polylines.iter().all(all_finite));
        // Its outline is the square's: 4 long, all seen.
        assert_close(
            total3d(&d, Some(LineKind::Boundary), true),
            4.0,
            1e-4,
            "outline",
        );
        assert_close(total3d(&d, None, false), 0.0, 1e-9, "hidden");
    }
}

#[test]
fn a_million_identical_triangles() {
    // The same triangle a million times, each with its own three vertices: welded into
    // one triangle, drawn as its outline.
    let n = 1_000_000;
    let corners = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let positions: Vec<DVec3> = (0..n).flat_map(|_| corners).collect();
    let triangles: Vec<[u32; 3]> = (0..n as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    let mesh = Mesh::from_triangles(positions, triangles);
    let m = Model::new(&mesh, &WeldOptions::default()).unwrap();
    assert_eq!(m.stats.welded_vertices, 3);
    assert_eq!(m.stats.triangles, 1);
    assert_eq!(m.stats.degenerate_triangles, n - 1);
    let d = m.draw(&CameraOptions::default(), &with_hidden()).unwrap();
    let outline = 2.0 + std::f64::consts::SQRT_2;
    assert_close(
        total3d(&d, Some(LineKind::Boundary), true),
        outline,
        1e-6,
        "outline",
    );
    // Stored with shared vertices the same.
    let shared = Mesh::from_triangles(corners.to_vec(), vec![[0, 1, 2]; n]);
    let m = Model::new(&shared, &WeldOptions::default()).unwrap();
    assert_eq!(m.stats.triangles, 1);
}
