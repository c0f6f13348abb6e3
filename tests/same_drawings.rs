//! Every shortcut of the visibility stage only saves rays: each mode (the occlusion
//! buffer where it pays or everywhere, rasterised front to back or not, rays shared at
//! vertices, counts carried across crossings and vertices) draws what one ray per piece
//! draws, with the buffer, the sharing and the counts all off. Piece for piece, on
//! scans, CAD parts and LEGO, from the five views of `views_around` (orthographic and
//! perspective, axis views included), hidden lines dashed and left out.
//!
//! Except where the reference itself is ambiguous: a piece's ray counts a face nearer
//! than the rays' offset as the piece's own surface, and a hit within a barycentric
//! slack of a triangle's side as a hit. Where an independent brute-force caster (double
//! precision, every triangle of the file) finds that the answer at the piece's middle
//! changes when that offset is halved or doubled, or the slack widened or narrowed, the
//! piece may differ; nowhere else. (The dragon has such pieces: scan folds a thousandth
//! of a unit in front of an edge. So does the TIE fighter: silhouettes whose rays graze
//! another part's outline by a millionth of its size.)

use std::collections::HashSet;

use glam::DVec3;
use linework::{CameraOptions, Drawing, HiddenLines, LineOptions, Model, Occlusion, WeldOptions};
use rayon::prelude::*;

use crate::real::ray_hits;
use crate::util::*;

/// A segment of a drawing: its ends in the file's coordinates (the lesser first, as
/// bits) and whether it is seen.
type Segment = ([u64; 3], [u64; 3], bool);

fn bits(p: DVec3) -> [u64; 3] {
    p.to_array().map(f64::to_bits)
}

fn point(b: [u64; 3]) -> DVec3 {
    DVec3::from_array(b.map(f64::from_bits))
}

fn segment(a: DVec3, b: DVec3, visible: bool) -> Segment {
    let (a, b) = (bits(a), bits(b));
    let (a, b) = if a.map(f64::from_bits) < b.map(f64::from_bits) {
        (a, b)
    } else {
        (b, a)
    };
    (a, b, visible)
}

fn segments_of(d: &Drawing) -> HashSet<Segment> {
    [true, false]
        .into_iter()
        .flat_map(|visible| {
            segments(d, visible)
                .into_iter()
                .map(move |(a, b)| segment(a, b, visible))
        })
        .collect()
}

/// `s` cut at the points of `cuts` that lie inside it (on its line, strictly between
/// its ends).
fn cut(s: &Segment, cuts: &[DVec3], scale: f64) -> Vec<Segment> {
    let (a, b) = (point(s.0), point(s.1));
    let ab = b - a;
    let mut ts: Vec<(f64, DVec3)> = cuts
        .iter()
        .filter_map(|&p| {
            let t = (p - a).dot(ab) / ab.length_squared();
            let on_line = p.distance(a + ab * t) < 1e-9 * scale;
            (on_line && t > 1e-9 && t < 1.0 - 1e-9).then_some((t, p))
        })
        .collect();
    ts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut points = vec![a];
    points.extend(ts.into_iter().map(|(_, p)| p));
    points.push(b);
    points
        .windows(2)
        .map(|w| segment(w[0], w[1], s.2))
        .collect()
}

/// The pieces (their two ends) where `got` and `want` differ: the segments either has
/// and the other lacks, cut at each other's ends (a piece that changed sides merges
/// with its neighbours in one drawing and not in the other), seen in one and hidden or
/// missing in the other.
fn differing_pieces(got: &Drawing, want: &Drawing, scale: f64) -> Vec<(DVec3, DVec3)> {
    let (g, w) = (segments_of(got), segments_of(want));
    let only_g: Vec<Segment> = g.difference(&w).copied().collect();
    let only_w: Vec<Segment> = w.difference(&g).copied().collect();
    let ends: Vec<DVec3> = only_g
        .iter()
        .chain(&only_w)
        .flat_map(|s| [point(s.0), point(s.1)])
        .collect();
    let refine = |only: &[Segment]| -> HashSet<Segment> {
        only.iter().flat_map(|s| cut(s, &ends, scale)).collect()
    };
    let (rg, rw) = (refine(&only_g), refine(&only_w));
    let mut pieces: Vec<([u64; 3], [u64; 3])> =
        rg.symmetric_difference(&rw).map(|s| (s.0, s.1)).collect();
    pieces.sort();
    pieces.dedup();
    pieces
        .into_iter()
        .map(|(a, b)| (point(a), point(b)))
        .collect()
}

/// Whether a brute-force ray from `p` toward the eye of drawing `d` meets a triangle of
/// `tris` or not depending on the tolerances the library's rays use: the offset
/// (`offset`, taken at half and twice) and the barycentric slack (taken at ±2×).
fn ambiguous(d: &Drawing, tris: &[[DVec3; 3]], p: DVec3, offset: f64) -> bool {
    let eye = DVec3::from(d.camera.eye);
    let to_eye = if d.camera.projection == "perspective" {
        (eye - p).normalize()
    } else {
        (eye - DVec3::from(d.camera.target)).normalize()
    };
    let slack = 2.0 * linework::mesh::bvh::RAY_BARY_EPS as f64;
    let blocked = |tmin: f64, slack: f64| {
        tris.par_iter()
            .any(|t| ray_hits(p, to_eye, t[0], t[1], t[2], tmin, slack))
    };
    blocked(0.5 * offset, slack) != blocked(2.0 * offset, -slack)
}

/// The reference: no buffer, no shared rays, no counts (one ray per piece).
fn reference(hidden: HiddenLines) -> LineOptions {
    LineOptions {
        hidden,
        occlusion: Occlusion::Off,
        shared_rays: false,
        ..Default::default()
    }
}

/// The modes compared with the reference on each model (`Occlusion::Off` without shared
/// rays is the reference itself).
fn modes(all: bool) -> Vec<(&'static str, LineOptions)> {
    let with = |occlusion, cull, shared_rays| LineOptions {
        occlusion,
        cull,
        shared_rays,
        ..Default::default()
    };
    let mut modes = vec![("default", with(Occlusion::Auto, false, true))];
    if all {
        modes.extend([
            ("culling", with(Occlusion::Auto, true, true)),
            ("buffer everywhere", with(Occlusion::On, false, true)),
            ("shared rays alone", with(Occlusion::Off, false, true)),
        ]);
    }
    modes
}

/// Draws `name` in each mode and compares with one ray per piece; returns (differing
/// pieces, all ambiguous; segments compared).
fn compare(name: &str, all_modes: bool, hidden_modes: &[HiddenLines]) -> (usize, usize) {
    let mesh = linework::mesh::load::load_obj(&shared_mesh(name)).unwrap();
    let model = Model::new(&mesh, &WeldOptions::default()).unwrap();
    let tris: Vec<[DVec3; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect();
    let scale = model.mesh.diagonal;
    let offset = linework::mesh::bvh::RAY_OFFSET_REL as f64 * scale;
    let (mut differing, mut compared) = (0, 0);
    let views = CameraOptions::views_around(model.mesh.center, model.mesh.diagonal);
    for (k, view) in views.iter().enumerate() {
        for &hidden in hidden_modes {
            let want = model.draw(view, &reference(hidden)).unwrap();
            compared += segments_of(&want).len();
            for (mode, options) in modes(all_modes) {
                let got = model
                    .draw(view, &LineOptions { hidden, ..options })
                    .unwrap();
                assert_eq!(got.stats.count_check_failed, 0, "{name}, view {k}, {mode}");
                let pieces = differing_pieces(&got, &want, scale);
                for &(a, b) in &pieces {
                    let mid = a.lerp(b, 0.5);
                    assert!(
                        ambiguous(&want, &tris, mid, offset),
                        "{name}, view {k}, {hidden:?}, {mode}: the piece {a} – {b} differs \
                         from its own ray, which is clear-cut"
                    );
                }
                differing += pieces.len();
            }
        }
    }
    eprintln!("{name}: {differing} ambiguous pieces differ, of {compared} segments");
    (differing, compared)
}

/// That every mode (with `check_shortcuts` on, so that each shortcut is also checked
/// against its own ray) draws `model` from `view` exactly as one ray per piece does, with
/// hidden lines dashed and left out: for scenes built so that no piece's ray is
/// ambiguous.
pub fn assert_every_mode_draws_the_same(model: &Model, view: &CameraOptions, what: &str) {
    for hidden in [HiddenLines::Dashed, HiddenLines::Hide] {
        let want = model.draw(view, &reference(hidden)).unwrap();
        for (mode, options) in modes(true) {
            let options = LineOptions {
                hidden,
                check_shortcuts: true,
                ..options
            };
            let got = model.draw(view, &options).unwrap();
            assert_eq!(got.stats.shortcut_disagreements, 0, "{what}, {mode}");
            assert_eq!(got.stats.count_check_failed, 0, "{what}, {mode}");
            assert_same_polylines(&got, &want, &format!("{what}, {hidden:?}, {mode}"));
        }
    }
}

#[test]
fn every_mode_draws_what_one_ray_per_piece_draws() {
    let both = [HiddenLines::Dashed, HiddenLines::Hide];
    for name in [
        "stanford-bunny.obj",
        "stanford-dragon.obj",
        "fandisk.obj",
        "ldraw-car.obj",
        "ldraw-6965-tie-interceptor.obj",
    ] {
        let (differing, compared) = compare(name, true, &both);
        // A handful at most: the exceptions are rare.
        assert!(
            differing * 10_000 <= compared,
            "{name}: {differing} of {compared}"
        );
    }
}

/// The AT-ST (a million triangles): the default mode, hidden lines dashed (every piece
/// drawn, seen or not).
#[test]
fn the_at_st_draws_what_one_ray_per_piece_draws() {
    let (differing, compared) = compare("ldraw-10174-at-st.obj", false, &[HiddenLines::Dashed]);
    assert!(differing * 10_000 <= compared, "{differing} of {compared}");
}
