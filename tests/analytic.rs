//! Cases whose right answer is known exactly: cubes, spheres, boxes in front of boxes, a
//! bar piercing a box, perspective against orthographic.

use glam::DVec3;
use linework::shapes::{cuboid, unwelded_cuboid, uv_sphere, Part};
use linework::{CameraOptions, KindSet, LineKind, LineOptions, Model, ViewPreset};

use crate::util::*;

const GENERIC_VIEWS: [DVec3; 4] = [
    DVec3::new(1.0, 0.8, 0.6),
    DVec3::new(0.3, 1.0, 0.7),
    DVec3::new(0.9, 0.4, 1.0),
    DVec3::new(0.55, 0.65, 0.75),
];

#[test]
fn unwelded_cube_welds_shut_and_draws_its_analytic_edges() {
    let m = model(&unwelded_cuboid(DVec3::splat(-1.0), DVec3::splat(1.0)));
    m.topology.validate().unwrap();
    assert_eq!(m.stats.input_vertices, 24);
    assert_eq!(m.stats.welded_vertices, 8);
    assert_eq!(m.stats.boundary_edges, 0);
    assert_eq!(m.stats.nonmanifold_edges, 0);
    for dir in GENERIC_VIEWS {
        // From a generic direction in the positive octant three faces show: the outline is
        // a hexagon of 6 edges, 3 creases meet at the near corner, and the 3 edges at the
        // far corner (-1,-1,-1) are hidden.
        let d = m.draw(&ortho_from(dir), &with_hidden()).unwrap();
        assert_close(
            total3d(&d, Some(LineKind::Silhouette), true),
            12.0,
            1e-4,
            "visible silhouette",
        );
        assert_close(
            total3d(&d, Some(LineKind::Crease), true),
            6.0,
            1e-4,
            "visible crease",
        );
        assert_close(total3d(&d, None, false), 6.0, 1e-4, "hidden");
        assert_close(
            total3d(&d, Some(LineKind::Boundary), true),
            0.0,
            0.0,
            "boundary",
        );
        let sil: Vec<_> = d
            .polylines
            .iter()
            .filter(|p| p.kind == LineKind::Silhouette)
            .collect();
        assert_eq!(sil.len(), 1, "the outline is one polyline");
        assert!(sil[0].closed && sil[0].points.len() == 6);
        for (a, b) in segments(&d, false) {
            // Every hidden segment touches the far corner's edges.
            let far = DVec3::splat(-1.0);
            let on_far_edge = |p: DVec3| {
                (p - far)
                    .to_array()
                    .iter()
                    .filter(|c| c.abs() < 1e-5)
                    .count()
                    >= 2
            };
            assert!(on_far_edge(a) && on_far_edge(b), "hidden {a} {b}");
        }
        // Image lengths agree with the camera's scale times the projected edge lengths.
        let cam = m.camera(&ortho_from(dir)).unwrap();
        let f = dir.normalize();
        let proj_len = |e: DVec3| (e - f * e.dot(f)).length() * 2.0;
        let expected: f64 = [DVec3::X, DVec3::Y, DVec3::Z]
            .iter()
            .map(|&e| proj_len(e))
            .sum::<f64>()
            * 2.0;
        assert_close(
            d.length(Some(LineKind::Silhouette), true) as f64,
            expected * cam.scale as f64,
            0.05,
            "image length",
        );
    }
}

#[test]
fn sphere_silhouette_is_one_closed_loop_on_the_projected_circle() {
    let r = 2.0;
    let m = model(&[uv_sphere("ball", DVec3::ZERO, r, 64, 32)]);
    for dir in GENERIC_VIEWS {
        let d = m.draw(&ortho_from(dir), &with_hidden()).unwrap();
        let visible: Vec<_> = d.polylines.iter().filter(|p| p.visible).collect();
        assert_eq!(
            visible.len(),
            1,
            "one visible line: {:?}",
            d.polylines
                .iter()
                .map(|p| (p.kind, p.points.len()))
                .collect::<Vec<_>>()
        );
        let loop_ = visible[0];
        assert_eq!(loop_.kind, LineKind::Silhouette);
        assert!(
            loop_.closed && loop_.points.len() >= 64,
            "{} points",
            loop_.points.len()
        );
        assert!(
            d.polylines.iter().all(|p| p.visible),
            "nothing hides on a convex body"
        );
        // Every point is a sphere vertex near the great circle facing the eye: its distance
        // from the view axis is the radius up to the tessellation (one ring step).
        let f = dir.normalize();
        let cam = m.camera(&ortho_from(dir)).unwrap();
        let (c2, _) = cam.project(glam::Vec3::ZERO);
        for (p3, p2) in loop_.points3d.iter().zip(&loop_.points) {
            let p = DVec3::from(*p3);
            let radial = (p - f * p.dot(f)).length();
            assert!(
                radial <= r * (1.0 + 1e-6) && radial >= r * (std::f64::consts::PI / 32.0).cos(),
                "radial {radial}"
            );
            let img = (glam::Vec2::from(*p2) - c2).length() as f64;
            assert_close(img, radial * cam.scale as f64, 0.01, "image radius");
        }
    }
}

#[test]
fn flipped_sphere_draws_like_the_clean_sphere() {
    let clean = uv_sphere("ball", DVec3::ZERO, 1.0, 48, 24);
    let mut flipped = clean.clone();
    for (i, t) in flipped.triangles.iter_mut().enumerate() {
        if i % 3 == 0 {
            t.swap(1, 2);
        }
    }
    let (a, b) = (model(&[clean]), model(&[flipped]));
    assert_eq!(b.stats.reoriented_triangles, b.stats.triangles.div_ceil(3));
    b.topology.validate().unwrap();
    for dir in GENERIC_VIEWS {
        let (da, db) = (
            a.draw(&ortho_from(dir), &with_hidden()).unwrap(),
            b.draw(&ortho_from(dir), &with_hidden()).unwrap(),
        );
        assert_eq!(da.polylines.len(), db.polylines.len());
        for (pa, pb) in da.polylines.iter().zip(&db.polylines) {
            assert_eq!(
                (pa.kind, pa.visible, pa.closed, pa.points.len()),
                (pb.kind, pb.visible, pb.closed, pb.points.len())
            );
            for (x, y) in pa.points.iter().zip(&pb.points) {
                assert!((x[0] - y[0]).abs() < 1e-3 && (x[1] - y[1]).abs() < 1e-3);
            }
        }
    }
}

/// Box A [0,2]³ and box B [1,3]×[1,3]×[3,4] in front of it, seen from the front (+Z):
/// B covers the top-right quarter of A's front face outline.
#[test]
fn box_in_front_of_box_hides_the_analytic_lengths() {
    let parts = [
        cuboid("a", DVec3::ZERO, DVec3::splat(2.0)),
        cuboid("b", DVec3::new(1.0, 1.0, 3.0), DVec3::new(3.0, 3.0, 4.0)),
    ];
    let m = model(&parts);
    let camera = CameraOptions {
        view: ViewPreset::Front,
        ..Default::default()
    };
    let lines = LineOptions {
        kinds: KindSet::NONE.with(LineKind::Silhouette),
        ..with_hidden()
    };
    let d = m.draw(&camera, &lines).unwrap();
    // A's outline: 8 long, of which its top edge x∈[1,2] and right edge y∈[1,2] are behind B.
    assert_close(total3d(&d, None, true), 8.0 + 6.0, 1e-4, "visible");
    assert_close(total3d(&d, None, false), 2.0, 1e-4, "hidden");
    for (a, b) in segments(&d, false) {
        let m = (a + b) * 0.5;
        assert!(
            m.z.abs() - 2.0 < 1e-6 && m.x >= 1.0 - 1e-6 && m.y >= 1.0 - 1e-6,
            "hidden piece {a}..{b}"
        );
    }
}

/// The same two boxes from generic directions, checked against an independent slab test:
/// sample each drawn segment and ask whether box B (or A) blocks the ray to the eye.
#[test]
fn boxes_agree_with_an_independent_ray_box_test() {
    let (alo, ahi) = (DVec3::ZERO, DVec3::splat(2.0));
    let (blo, bhi) = (DVec3::new(1.0, 1.0, 3.0), DVec3::new(3.0, 3.0, 4.0));
    let m = model(&[cuboid("a", alo, ahi), cuboid("b", blo, bhi)]);
    let hits = |o: DVec3, d: DVec3, lo: DVec3, hi: DVec3| {
        let (mut t0, mut t1) = (1e-6f64, f64::INFINITY);
        for k in 0..3 {
            let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        t0 < t1 - 1e-9
    };
    for dir in [
        DVec3::new(0.43, 0.29, 1.0),
        DVec3::new(-0.31, 0.47, 1.0),
        DVec3::new(0.61, -0.23, 0.93),
    ] {
        let d = m.draw(&ortho_from(dir), &with_hidden()).unwrap();
        let to_eye = dir.normalize();
        let mut checked = 0;
        for visible in [true, false] {
            for (a, b) in segments(&d, visible) {
                for f in [0.2, 0.5, 0.8] {
                    let p = a.lerp(b, f);
                    let blocked = hits(p, to_eye, alo, ahi) || hits(p, to_eye, blo, bhi);
                    assert_eq!(!blocked, visible, "{p} on {a}..{b} seen along {dir}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 30);
        // Every edge of both boxes is drawn once, visible or hidden: 2 × 12 edges × length.
        let total = total3d(&d, None, true) + total3d(&d, None, false);
        assert_close(
            total,
            4.0 * 2.0 * 3.0 + 4.0 * (2.0 + 2.0 + 1.0),
            1e-3,
            "all edges",
        );
    }
}

/// A square bar through a cube: the bar's edges are hidden where they are inside, though
/// no contour crosses them there — only the piercing split finds where they enter.
#[test]
fn bar_piercing_a_box_is_hidden_inside() {
    let parts: Vec<Part> = vec![
        cuboid("box", DVec3::splat(-1.0), DVec3::splat(1.0)),
        cuboid(
            "bar",
            DVec3::new(-0.2, -0.2, -3.0),
            DVec3::new(0.2, 0.2, 3.0),
        ),
    ];
    let m = model(&parts);
    let d = m
        .draw(&ortho_from(DVec3::new(1.0, 0.8, 1.1)), &with_hidden())
        .unwrap();
    // The bar's near edge x = y = 0.2 faces the eye along (1, 0.8, 1.1): visible for z ≥ 1
    // (outside, in front) and for z ≤ -1.88 (the ray (0.2+s, 0.2+0.8s, z+1.1s) leaves
    // through x = 1 at s = 0.8 before reaching z = -1), hidden between.
    let on_edge = |p: DVec3| (p.x - 0.2).abs() < 1e-6 && (p.y - 0.2).abs() < 1e-6;
    let len = |visible| -> f64 {
        segments(&d, visible)
            .iter()
            .filter(|(a, b)| on_edge(*a) && on_edge(*b))
            .map(|(a, b)| a.distance(*b))
            .sum()
    };
    assert_close(len(true), 2.0 + 1.12, 1e-4, "visible bar edge");
    assert_close(len(false), 2.88, 1e-4, "hidden bar edge");
    for (a, b) in segments(&d, true) {
        let mid = (a + b) * 0.5;
        let inside = mid.abs().max_element() < 1.0 - 1e-6;
        assert!(!inside, "visible piece {a}..{b} is inside the box");
    }
}

/// From a close eye beside the +X face, perspective sees that face (its far edge is on the
/// outline); orthographic along the same axis sees it edge-on, so it is not front-facing.
#[test]
fn perspective_and_orthographic_differ_on_a_face_seen_edge_on() {
    let m = model(&[cuboid("c", DVec3::splat(-1.0), DVec3::splat(1.0))]);
    let base = CameraOptions {
        eye: Some(DVec3::new(1.5, 0.0, 5.0)),
        target: Some(DVec3::new(1.5, 0.0, 0.0)),
        ..Default::default()
    };
    let persp = CameraOptions {
        perspective_fov_deg: Some(60.0),
        ..base.clone()
    };
    let lines = LineOptions {
        kinds: KindSet::NONE.with(LineKind::Silhouette),
        ..with_hidden()
    };
    let on_far_right = |(a, b): &(DVec3, DVec3)| {
        (a.x - 1.0).abs() < 1e-6
            && (b.x - 1.0).abs() < 1e-6
            && (a.z + 1.0).abs() < 1e-6
            && (b.z + 1.0).abs() < 1e-6
    };
    let on_near_right = |(a, b): &(DVec3, DVec3)| {
        (a.x - 1.0).abs() < 1e-6
            && (b.x - 1.0).abs() < 1e-6
            && (a.z - 1.0).abs() < 1e-6
            && (b.z - 1.0).abs() < 1e-6
    };

    let p = m.draw(&persp, &lines).unwrap();
    assert_eq!(p.camera.projection, "perspective");
    let far: f64 = segments(&p, true)
        .iter()
        .filter(|s| on_far_right(s))
        .map(|(a, b)| a.distance(*b))
        .sum();
    assert_close(far, 2.0, 1e-4, "perspective: far right edge on the outline");
    assert!(
        !segments(&p, true).iter().any(on_near_right),
        "perspective: near right edge is a crease, not outline"
    );
    // Two faces show, +Z and +X: the outline is a hexagon of six edges.
    assert_close(
        total3d(&p, None, true),
        12.0,
        1e-4,
        "perspective outline length",
    );

    let o = m.draw(&base, &lines).unwrap();
    assert_eq!(o.camera.projection, "orthographic");
    assert!(
        !segments(&o, true).iter().any(on_far_right),
        "orthographic: far edge is not outline"
    );
    let near: f64 = segments(&o, true)
        .iter()
        .filter(|s| on_near_right(s))
        .map(|(a, b)| a.distance(*b))
        .sum();
    assert_close(
        near,
        2.0,
        1e-4,
        "orthographic: near right edge on the outline",
    );
    assert_close(
        total3d(&o, None, true),
        8.0,
        1e-4,
        "orthographic outline = front square",
    );

    // Perspective splits are perspective-correct: image points are projections of 3D points.
    let cam = m.camera(&persp).unwrap();
    for poly in &p.polylines {
        for (p2, p3) in poly.points.iter().zip(&poly.points3d) {
            let (q, _) = cam.project(DVec3::from(*p3).as_vec3());
            assert!((q - glam::Vec2::from(*p2)).length() < 1e-3);
        }
    }
}

/// A model 1e5 units from the origin draws exactly like the same model at the origin.
#[test]
fn far_from_origin_draws_the_same() {
    let parts = linework::shapes::bracket(2, 20.0, 8.0, 7.0, 8.0, 64);
    let near = model(&parts);
    let shifted: Vec<Part> = parts
        .iter()
        .cloned()
        .map(|p| p.translated(DVec3::new(1e5, -2e5, 1e5)))
        .collect();
    let far = model(&shifted);
    for view in [ViewPreset::Iso, ViewPreset::Front, ViewPreset::Top] {
        let cam = CameraOptions {
            view,
            ..Default::default()
        };
        let (a, b) = (
            near.draw(&cam, &with_hidden()).unwrap(),
            far.draw(&cam, &with_hidden()).unwrap(),
        );
        assert_eq!(a.polylines.len(), b.polylines.len(), "{view:?}");
        for (pa, pb) in a.polylines.iter().zip(&b.polylines) {
            assert_eq!(pa.points.len(), pb.points.len());
            for (x, y) in pa.points.iter().zip(&pb.points) {
                assert!(
                    (x[0] - y[0]).abs() < 1e-3 && (x[1] - y[1]).abs() < 1e-3,
                    "{x:?} vs {y:?}"
                );
            }
        }
    }
}

/// Degenerate inputs give drawings or clear errors, never panics.
#[test]
fn degenerate_inputs() {
    use linework::Mesh;
    // One triangle: three boundary edges, drawn from any view, even edge-on.
    let tri = Mesh::from_triangles(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]);
    let m = Model::new(&tri, &Default::default()).unwrap();
    for view in [
        ViewPreset::Iso,
        ViewPreset::Front,
        ViewPreset::Top,
        ViewPreset::Right,
    ] {
        let d = m
            .draw(
                &CameraOptions {
                    view,
                    ..Default::default()
                },
                &LineOptions::default(),
            )
            .unwrap();
        assert!(d.polylines.iter().all(|p| p.kind == LineKind::Boundary
            && p.points
                .iter()
                .all(|q| q[0].is_finite() && q[1].is_finite())));
        if view != ViewPreset::Top {
            assert_eq!(d.polylines.len(), 1, "{view:?}");
        }
    }
    // Only zero-area triangles: an error from Model::new, not a panic.
    let flat = Mesh::from_triangles(vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0], vec![[0, 1, 2]]);
    assert!(Model::new(&flat, &Default::default()).is_err());
    // An open box and a non-manifold fan (three triangles on one edge).
    let mut open = cuboid("open", DVec3::ZERO, DVec3::ONE);
    open.triangles.truncate(10);
    let fan = Mesh::from_triangles(
        vec![
            DVec3::ZERO,
            DVec3::Y,
            DVec3::X,
            DVec3::Z,
            DVec3::new(-1.0, 0.0, -1.0),
        ],
        vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    );
    let om = model(&[open]);
    assert_eq!(om.stats.boundary_edges, 4);
    let fm = Model::new(&fan, &Default::default()).unwrap();
    assert_eq!(fm.stats.nonmanifold_edges, 1);
    fm.topology.validate().unwrap();
    for m in [om, fm] {
        for dir in GENERIC_VIEWS {
            let d = m.draw(&ortho_from(dir), &with_hidden()).unwrap();
            assert!(
                total3d(&d, Some(LineKind::Boundary), true)
                    + total3d(&d, Some(LineKind::Boundary), false)
                    > 0.0
            );
        }
    }
    // Bad camera options are errors.
    assert!(m_err(CameraOptions {
        size: (0, 10),
        ..Default::default()
    }));
    assert!(m_err(CameraOptions {
        margin: 600.0,
        ..Default::default()
    }));
    assert!(m_err(CameraOptions {
        perspective_fov_deg: Some(0.0),
        ..Default::default()
    }));
    assert!(m_err(CameraOptions {
        eye: Some(DVec3::ZERO),
        target: Some(DVec3::ZERO),
        ..Default::default()
    }));
}

fn m_err(cam: CameraOptions) -> bool {
    let m = model(&[cuboid("c", DVec3::ZERO, DVec3::ONE)]);
    m.draw(&cam, &LineOptions::default()).is_err()
}

/// Only `kind`, hidden lines kept.
fn only(kind: LineKind) -> LineOptions {
    LineOptions {
        kinds: KindSet::NONE.with(kind),
        ..with_hidden()
    }
}

#[test]
fn interpenetrating_boxes_meet_along_their_analytic_loop() {
    // B pokes out of A through A's faces x = 2 and y = 2: the loop where they meet is
    // 1 + 0.5 + 1 on each face, 5 in all. From any view in the positive octant only its
    // top (z = 1.5) shows; the rest is inside B.
    let m = model(&[
        cuboid("a", DVec3::ZERO, DVec3::splat(2.0)),
        cuboid("b", DVec3::new(1.0, 1.0, 1.0), DVec3::new(3.0, 2.5, 1.5)),
    ]);
    for dir in GENERIC_VIEWS {
        let d = m
            .draw(&ortho_from(dir), &only(LineKind::Intersection))
            .unwrap();
        assert_close(total3d(&d, None, true), 2.0, 1e-4, "visible intersection");
        assert_close(total3d(&d, None, false), 3.0, 1e-4, "hidden intersection");
        for p in &d.polylines {
            assert_eq!(p.kind, LineKind::Intersection);
            for q in &p.points3d {
                // On A's surface (x = 2 or y = 2) and on B's (y, x in [1, 2], z in [1, 1.5]).
                let on_a = (q[0] - 2.0).abs() < 1e-5 || (q[1] - 2.0).abs() < 1e-5;
                assert!(on_a && (1.0 - 1e-5..=1.5 + 1e-5).contains(&q[2]), "{q:?}");
            }
        }
    }
    // A box resting on another (touching along a face) has no intersection line.
    let m = model(&[
        cuboid("a", DVec3::ZERO, DVec3::splat(2.0)),
        cuboid("b", DVec3::new(0.5, 2.0, 0.5), DVec3::new(1.5, 3.0, 1.5)),
    ]);
    let d = m
        .draw(&ortho_from(GENERIC_VIEWS[0]), &only(LineKind::Intersection))
        .unwrap();
    assert!(d.polylines.is_empty(), "{:?}", d.polylines);
}

#[test]
fn cylinder_through_a_plate_meets_it_in_two_polygons() {
    let n = 24;
    let m = model(&[
        cuboid(
            "plate",
            DVec3::new(-2.0, 0.0, -2.0),
            DVec3::new(2.0, 0.5, 2.0),
        ),
        linework::shapes::cylinder("pin", DVec3::new(0.0, -1.0, 0.0), 1.0, 2.5, n, (true, true)),
    ]);
    let perimeter = 2.0 * n as f64 * (std::f64::consts::PI / n as f64).sin();
    for dir in GENERIC_VIEWS {
        let d = m
            .draw(&ortho_from(dir), &only(LineKind::Intersection))
            .unwrap();
        let total = total3d(&d, None, true) + total3d(&d, None, false);
        assert_close(total, 2.0 * perimeter, 1e-4, "intersection length");
        for p in &d.polylines {
            for q in &p.points3d {
                // On the plate's top or bottom, at the cylinder's corners' radius or inside
                // (on the facets' chords).
                let r = (q[0] * q[0] + q[2] * q[2]).sqrt();
                assert!(q[1].abs() < 1e-5 || (q[1] - 0.5).abs() < 1e-5, "{q:?}");
                let chord = (std::f64::consts::PI / n as f64).cos();
                assert!(r <= 1.0 + 1e-5 && r >= chord - 1e-5, "{q:?}: r = {r}");
            }
        }
        // The top polygon's near half shows, its far half is behind the pin; the bottom
        // one is under the plate.
        let visible = total3d(&d, None, true);
        assert!(
            visible > 0.3 * perimeter && visible < 0.7 * perimeter,
            "{visible}"
        );
    }
}

#[test]
fn borders_separate_objects_only() {
    // Two coplanar unit quads side by side, sharing the edge x = 1.
    let quad = |name: &str, x: f64| {
        let mut p = Part::new(name);
        let v: Vec<u32> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(a, b)| p.vertex(DVec3::new(x + a, b, 0.0)))
            .collect();
        p.quad(v[0], v[1], v[2], v[3]);
        p
    };
    let two = model(&[quad("left", 0.0), quad("right", 1.0)]);
    let view = ortho_from(DVec3::new(0.2, 0.3, 1.0));
    let d = two.draw(&view, &only(LineKind::Border)).unwrap();
    assert_close(
        total3d(&d, Some(LineKind::Border), true),
        1.0,
        1e-6,
        "border",
    );
    for p in &d.polylines {
        assert!(
            p.points3d.iter().all(|q| (q[0] - 1.0).abs() < 1e-9),
            "{p:?}"
        );
    }
    // Not asked for (the default), no border.
    let d = two.draw(&view, &with_hidden()).unwrap();
    assert!(d.polylines.iter().all(|p| p.kind != LineKind::Border));
    assert_close(
        total3d(&d, Some(LineKind::Boundary), true),
        6.0,
        1e-6,
        "outline",
    );
    // One object: no border even when asked for.
    let mut one = quad("both", 0.0);
    let right = quad("", 1.0);
    let base = one.positions.len() as u32;
    one.positions.extend_from_slice(&right.positions);
    one.triangles
        .extend(right.triangles.iter().map(|t| t.map(|i| i + base)));
    let d = model(&[one]).draw(&view, &only(LineKind::Border)).unwrap();
    assert!(d.polylines.is_empty(), "{:?}", d.polylines);
}

/// The occlusion buffer's work counters: a cube seen face on has one front face of two
/// triangles, and they write the cells of its square image: about all of them, give or
/// take a few per row (the cells along the diagonal that neither covers whole, and those
/// at the ends of each row's span).
#[test]
fn the_buffer_counts_the_faces_and_cells_it_rasterises() {
    let m = model(&[cuboid("a", DVec3::ZERO, DVec3::splat(2.0))]);
    let view = CameraOptions {
        view: ViewPreset::Front,
        ..Default::default()
    };
    let lines = LineOptions {
        occlusion: linework::Occlusion::On,
        ..Default::default()
    };
    let d = m.draw(&view, &lines).unwrap();
    let work = d.stats.occlusion_buffer;
    assert_eq!(work.faces_rasterised, 2, "{work:?}");
    // The square's image, in pixels (one cell each).
    let cam = m.camera(&view).unwrap();
    let corner = |p: DVec3| cam.project((p - m.mesh.center).as_vec3()).0;
    let (a, b) = (
        corner(DVec3::new(0.0, 0.0, 2.0)),
        corner(DVec3::new(2.0, 2.0, 2.0)),
    );
    let side = (b - a).abs();
    let whole = (side.x.floor() - 1.0).max(0.0) * (side.y.floor() - 1.0).max(0.0);
    let cells = work.cells_written as f32;
    assert!(side.x > 500.0, "{side}");
    assert!(
        cells <= (side.x + 8.0) * (side.y + 8.0),
        "{cells} cells written, {side} px"
    );
    assert!(
        cells >= whole - 8.0 * side.x,
        "{cells} cells written, {side} px"
    );
    // Without a buffer, nothing.
    let off = LineOptions {
        occlusion: linework::Occlusion::Off,
        ..Default::default()
    };
    let d = m.draw(&view, &off).unwrap();
    assert_eq!(d.stats.occlusion_buffer, Default::default());
}
