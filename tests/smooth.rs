//! Smooth contours (`--contours smooth`) on shapes whose true outline is known: a sphere,
//! a torus, a capped cylinder.

use glam::{DVec3, Vec2};
use linework::shapes::{cylinder, torus, uv_sphere, Part};
use linework::{Contours, Drawing, KindSet, LineKind, LineOptions, Polyline};

use crate::util::*;

const GENERIC_VIEWS: [DVec3; 4] = [
    DVec3::new(1.0, 0.8, 0.6),
    DVec3::new(0.3, 1.0, 0.7),
    DVec3::new(0.9, 0.4, 1.0),
    DVec3::new(0.55, 0.65, 0.75),
];

fn smooth() -> LineOptions {
    LineOptions {
        contours: Contours::Smooth,
        ..with_hidden()
    }
}

/// Sum of the absolute turning angles of a closed image polyline.
fn total_turning(p: &Polyline) -> f64 {
    let pts: Vec<Vec2> = p.points.iter().map(|&q| Vec2::from(q)).collect();
    let n = pts.len();
    let dirs: Vec<glam::DVec2> = (0..n)
        .map(|i| (pts[(i + 1) % n] - pts[i]).as_dvec2())
        .filter(|d| d.length() > 1e-9)
        .collect();
    (0..dirs.len())
        .map(|i| dirs[i].angle_to(dirs[(i + 1) % dirs.len()]).abs())
        .sum()
}

/// The longest edge of a part.
fn longest_edge(part: &Part) -> f64 {
    part.triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| part.positions[a as usize].distance(part.positions[b as usize]))
        .fold(0.0, f64::max)
}

#[test]
fn smooth_sphere_outline_is_one_round_loop_where_the_mesh_one_zigzags() {
    let r = 2.0;
    let sphere = uv_sphere("ball", DVec3::ZERO, r, 24, 12);
    // Points on an edge lie at most the chord error inside the sphere.
    let half_angle = (longest_edge(&sphere) / (2.0 * r)).asin();
    let chord_error = r * (1.0 - half_angle.cos());
    let m = model(std::slice::from_ref(&sphere));
    for dir in GENERIC_VIEWS {
        let cam = m.camera(&ortho_from(dir)).unwrap();
        let d = m.draw_with(&cam, &smooth());
        assert_eq!(d.polylines.len(), 1, "{:?}", kinds(&d));
        let outline = &d.polylines[0];
        assert!(outline.visible && outline.closed && outline.kind == LineKind::Silhouette);
        let turning = total_turning(outline);
        // Within 5 % of 2π: the loop turns once, without zigzags.
        let tau = std::f64::consts::TAU;
        assert_close(turning, tau, 0.05 * tau, "smooth turning");
        let (c2, _) = cam.project(glam::Vec3::ZERO);
        let scale = cam.scale as f64;
        for p in &outline.points {
            let radius = (Vec2::from(*p) - c2).length() as f64 / scale;
            assert!(
                radius <= r + 1e-4 && radius >= r - chord_error - 1e-4,
                "image radius {radius}, chord error {chord_error}"
            );
        }

        // In 3D the smooth loop stays near the great circle facing the eye; the mesh's
        // silhouette zigzags between the sphere's rings (its image is still convex).
        let f = dir.normalize();
        let off_plane = |d: &Drawing| {
            d.polylines
                .iter()
                .flat_map(|p| &p.points3d)
                .map(|&q| DVec3::from(q).normalize().dot(f).abs())
                .fold(0.0, f64::max)
        };
        let mesh = m.draw_with(&cam, &with_hidden());
        let (s, m3) = (off_plane(&d), off_plane(&mesh));
        assert!(s < 0.03 && m3 > 0.1, "off the plane: smooth {s}, mesh {m3}");
        let circle = std::f64::consts::TAU * r;
        // The chords make it a little shorter than the circle.
        assert_close(
            length3d(outline),
            circle,
            0.02 * circle,
            "smooth loop length",
        );
        let mesh_length: f64 = mesh.polylines.iter().map(length3d).sum();
        assert!(mesh_length > 1.2 * circle, "mesh loop length {mesh_length}");
    }
}

fn kinds(d: &Drawing) -> Vec<(LineKind, bool, usize)> {
    d.polylines
        .iter()
        .map(|p| (p.kind, p.visible, p.points.len()))
        .collect()
}

/// The ends of the open polylines of `kind`, in file coordinates.
fn open_ends(d: &Drawing, kind: LineKind) -> Vec<DVec3> {
    d.polylines
        .iter()
        .filter(|p| p.kind == kind && !p.closed)
        .flat_map(|p| [p.points3d[0], *p.points3d.last().unwrap()])
        .map(DVec3::from)
        .collect()
}

/// Distance from `q` to the nearest segment of the polylines of `d` that `keep` selects.
fn distance_to_lines(d: &Drawing, q: DVec3, keep: impl Fn(&Polyline) -> bool) -> f64 {
    let mut best = f64::INFINITY;
    for p in d.polylines.iter().filter(|p| keep(p)) {
        let pts: Vec<DVec3> = p.points3d.iter().map(|&a| DVec3::from(a)).collect();
        let n = pts.len();
        let segs = if p.closed { n } else { n - 1 };
        for i in 0..segs {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let t = ((q - a).dot(b - a) / (b - a).length_squared().max(1e-300)).clamp(0.0, 1.0);
            best = best.min(q.distance(a.lerp(b, t)));
        }
    }
    best
}

#[test]
fn smooth_torus_contour_is_gap_free_and_on_the_true_contour() {
    let (big_r, r) = (2.0, 0.7);
    let sides = 24;
    let m = model(&[torus("ring", DVec3::ZERO, big_r, r, 64, sides)]);
    for dir in GENERIC_VIEWS
        .into_iter()
        .chain([DVec3::new(1.0, 0.25, 0.6)])
    {
        let f = dir.normalize();
        let d = m.draw(&ortho_from(dir), &smooth()).unwrap();
        assert!(d.polylines.iter().all(|p| p.kind == LineKind::Silhouette));
        // Gap-free: an open polyline ends where another (of the other visibility) begins.
        let ends = open_ends(&d, LineKind::Silhouette);
        for (i, &q) in ends.iter().enumerate() {
            let partner = ends
                .iter()
                .enumerate()
                .any(|(j, &o)| j != i && o.distance(q) < 1e-6);
            assert!(partner, "a loose end at {q}");
        }
        // On the true contour: the torus normal at each point is (nearly) perpendicular to
        // the view, within the angle the tube's facets turn by.
        let tolerance = (std::f64::consts::PI / sides as f64).sin();
        for p in &d.polylines {
            for &q in &p.points3d {
                let q = DVec3::from(q);
                let radial = DVec3::new(q.x, 0.0, q.z).normalize();
                let n = (q - radial * big_r).normalize();
                assert!(n.dot(f).abs() <= tolerance, "n·v = {} at {q}", n.dot(f));
            }
        }
    }
}

#[test]
fn smooth_contour_meets_the_rims_of_a_capped_cylinder() {
    let (r, h) = (1.0, 2.0);
    let m = model(&[cylinder(
        "can",
        DVec3::new(0.0, -1.0, 0.0),
        r,
        h,
        32,
        (true, true),
    )]);
    for dir in GENERIC_VIEWS {
        let d = m.draw(&ortho_from(dir), &smooth()).unwrap();
        let sides: Vec<&Polyline> = d
            .polylines
            .iter()
            .filter(|p| {
                p.kind == LineKind::Silhouette && p.points3d.iter().any(|q| q[1].abs() < 1.0 - 1e-6)
            })
            .collect();
        assert!(!sides.is_empty(), "{:?}", kinds(&d));
        // The two side lines run from rim to rim: straight, vertical, at the radius.
        for p in &sides {
            for q in &p.points3d {
                let radius = (q[0] * q[0] + q[2] * q[2]).sqrt();
                assert!(radius <= r + 1e-6 && radius > 0.99 * r, "radius {radius}");
            }
        }
        for q in open_ends(&d, LineKind::Silhouette) {
            if q.y.abs() < 1.0 - 1e-6 {
                continue; // a visibility change half way: checked by its partner
            }
            // It ends on a rim, where the rim is drawn (as a crease or an outline).
            let gap = distance_to_lines(&d, q, |p| {
                p.points3d.iter().all(|a| (a[1].abs() - 1.0).abs() < 1e-6)
            });
            assert!(gap < 1e-5, "a gap of {gap} at {q}");
        }
        // No smooth contour crosses the flat caps.
        let on_caps = d
            .polylines
            .iter()
            .filter(|p| p.kind == LineKind::Silhouette)
            .flat_map(|p| &p.points3d)
            .filter(|q| (q[0] * q[0] + q[2] * q[2]).sqrt() < 0.9 * r)
            .count();
        assert_eq!(on_caps, 0);
    }
}

#[test]
fn mesh_mode_is_unchanged_by_the_smooth_code() {
    // Smooth silhouettes replace only the silhouette: the other kinds are the same lines.
    let m = model(&[cylinder("can", DVec3::ZERO, 1.0, 2.0, 32, (true, true))]);
    let cam = m.camera(&ortho_from(GENERIC_VIEWS[0])).unwrap();
    let no_silhouette = LineOptions {
        kinds: KindSet::NONE.with(LineKind::Crease),
        ..with_hidden()
    };
    let a = m.draw_with(&cam, &no_silhouette);
    let b = m.draw_with(
        &cam,
        &LineOptions {
            contours: Contours::Smooth,
            ..no_silhouette
        },
    );
    assert_eq!(a.polylines, b.polylines);
}
