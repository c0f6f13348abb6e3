//! Per view — **suggestive contours** (DeCarlo, Finkelstein, Rusinkiewicz, Santella,
//! SIGGRAPH 2003), as rtsc's `compute_perview` and `compute_face_isoline2` find them.
//!
//! In: the mesh's [`Topology`] and positions, its [`Curvatures`] (once per mesh), a
//! [`Camera`] and a feature size. Out: [`SmoothContours`], segments across faces in the
//! layout of the smooth contour.
//!
//! Per vertex, with `v` the unit direction toward the eye (`−forward` for orthographic
//! views) and `u = v·dir1`, `w = v·dir2` (so `u² + w² = sin²θ`): the radial curvature
//! `kr = k1 u² + k2 w²` (κ_r sin²θ, same zeros), the stability numerator
//! `num = [u²(u C0 + 3w C1) + w²(3u C2 + w C3)]/(u² + w²) − 2 (n·v) τ_r²` with
//! `τ_r = (k2 − k1) u w/(u² + w²)`, and the denominator `den = n·v`: `num/den` is
//! `D_w κ_r · sinθ/cosθ` on the zero set. In each face where `kr` changes sign, the
//! segment between its two edge zeros (linear interpolation) is clipped to where
//! `num/den > threshold / fs²` *and* `den > 0` (front-facing by the interpolated normals;
//! rtsc culls only faces back-facing at all three corners and keeps `num < 0, den < 0`).
//! Then hysteresis (Canny): a connected chain of such pieces — pieces sharing end points —
//! is kept only if `num/den` exceeds `strong / fs²` somewhere on it.
//!
//! A zero on an edge is named by the edge, so neighbouring faces share it exactly and
//! chain; a clipping point inside a face is a point of that face only.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::lines::contour::{NumberedPoints, SmoothContours};
use crate::mesh::adjacency::Topology;
use crate::mesh::curvature::Curvatures;
use crate::util::union_find::{find, union};

/// How suggestive contours are selected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuggestiveOptions {
    /// The feature size `fs`, in model units: the thresholds scale as `1/fs²`. rtsc's
    /// is [`rtsc_feature_size`]. No lines when it is not positive.
    pub feature_size: f32,
    /// Pieces are drawn where `D_w κ_r sinθ/cosθ > threshold / fs²` (rtsc's
    /// `sug_thresh`). Default: 0.01.
    pub threshold: f32,
    /// A chain of pieces is kept only if it exceeds `strong / fs²` somewhere (rtsc's
    /// threshold plus its fade, where its alpha is ½). Default: 0.04.
    pub strong: f32,
}

impl SuggestiveOptions {
    /// The default thresholds for the feature size `feature_size` (model units).
    pub fn new(feature_size: f32) -> SuggestiveOptions {
        SuggestiveOptions {
            feature_size,
            threshold: 0.01,
            strong: 0.04,
        }
    }
}

/// rtsc's feature size (`compute_feature_size`): `0.01 / κ₁₀`, with `κ₁₀` the 10th
/// percentile of `|k1|` and `|k2|` over at most 500 vertices taken at a fixed stride,
/// but at most 0.05 × the bounding-sphere radius. 0 for an empty mesh.
pub fn rtsc_feature_size(positions: &[Vec3], curv: &Curvatures) -> f32 {
    let nv = curv.k1.len().min(positions.len());
    if nv == 0 {
        return 0.0;
    }
    let samples = nv.min(500);
    let stride = nv / samples;
    let mut k: Vec<f32> = (0..samples)
        .flat_map(|i| [curv.k1[i * stride].abs(), curv.k2[i * stride].abs()])
        .collect();
    let which = (0.1 * k.len() as f32) as usize;
    let (_, tenth, _) = k.select_nth_unstable_by(which, f32::total_cmp);
    (0.01 / *tenth).min(0.05 * bounding_sphere_radius(positions))
}

/// The radius of a sphere around all `positions`: trimesh2's approximate
/// `need_bsphere` (the farthest pair along 7 directions, grown to take in every point;
/// within a few percent of the smallest).
fn bounding_sphere_radius(positions: &[Vec3]) -> f32 {
    let dirs = [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(1.0, -1.0, 1.0),
        Vec3::new(1.0, -1.0, -1.0),
        Vec3::new(1.0, 1.0, -1.0),
    ];
    let farthest = |d: Vec3| {
        positions
            .iter()
            .copied()
            .max_by(|a, b| a.dot(d).total_cmp(&b.dot(d)))
            .unwrap_or(Vec3::ZERO)
    };
    let (mut lo, mut hi) = (Vec3::ZERO, Vec3::ZERO);
    for d in dirs {
        let (a, b) = (farthest(-d), farthest(d));
        if a.distance_squared(b) > lo.distance_squared(hi) {
            (lo, hi) = (a, b);
        }
    }
    let mut center = 0.5 * (lo + hi);
    let mut r = 0.5 * lo.distance(hi);
    for &p in positions {
        let d = p.distance(center);
        if d > r {
            r = 0.5 * (r + d);
            center = p + (center - p) * (r / d);
        }
    }
    r
}

/// Per vertex, for one view: `[kr, num, den]` (see the module doc).
fn view_terms(curv: &Curvatures, positions: &[Vec3], camera: &Camera) -> Vec<[f32; 3]> {
    let perspective = camera.is_perspective();
    (0..curv.len().min(positions.len()))
        .into_par_iter()
        .map(|i| {
            let to_eye = if perspective {
                (camera.eye - positions[i]).normalize_or_zero()
            } else {
                -camera.forward
            };
            let n = curv.normals[i];
            let (k1, k2, c) = (curv.k1[i], curv.k2[i], curv.dcurv[i]);
            let (u, w) = (to_eye.dot(curv.dir1[i]), to_eye.dot(curv.dir2[i]));
            let (u2, w2) = (u * u, w * w);
            let kr = k1 * u2 + k2 * w2;
            let den = n.dot(to_eye);
            let sin2 = u2 + w2;
            // Seen along the normal, D_w κ_r is undefined: no line.
            let num = if sin2 > 1e-12 {
                let dwkr =
                    (u2 * (u * c[0] + 3.0 * w * c[1]) + w2 * (3.0 * u * c[2] + w * c[3])) / sin2;
                let tr = (k2 - k1) * u * w / sin2;
                dwkr - 2.0 * den * tr * tr
            } else {
                0.0
            };
            [kr, num, den]
        })
        .collect()
}

/// Names a segment end: an edge's zero of `kr` (`EDGE | edge`), or the clipping point
/// `k` (0, 1) inside face `f` (`2f + k`).
type Key = u64;
const EDGE: Key = 1 << 32;

/// A point of a face's segment: its name, position, and `num`, `den` there.
#[derive(Clone, Copy, Debug)]
struct End {
    key: Key,
    p: DVec3,
    num: f64,
    den: f64,
}

/// One face's piece of suggestive contour: its ends and its largest `num/den`.
#[derive(Clone, Copy, Debug)]
struct Piece {
    face: u32,
    ends: [End; 2],
    strength: f64,
}

/// The suggestive contours of the surface of `topo` (with curvatures `curv`) seen by
/// `camera`.
pub fn suggestive_contours(
    topo: &Topology,
    positions: &[Vec3],
    curv: &Curvatures,
    camera: &Camera,
    options: &SuggestiveOptions,
) -> SmoothContours {
    debug_assert_eq!(curv.len(), positions.len(), "curvatures of other points");
    let fs2 = options.feature_size * options.feature_size;
    let usable = options.feature_size > 0.0 && fs2.is_finite() && fs2 > 0.0;
    if !usable || curv.len() < positions.len() {
        return SmoothContours::default();
    }
    let terms = view_terms(curv, positions, camera);
    let threshold = f64::from(options.threshold / fs2);
    let pieces: Vec<Piece> = (0..topo.triangles.len())
        .into_par_iter()
        .filter_map(|f| face_piece(topo, positions, &terms, f, threshold))
        .collect();
    let strong = f64::from(options.strong / fs2);
    number_points(&pieces, strong)
}

/// The piece of suggestive contour in face `f`, if any: its `kr` zero segment clipped to
/// where `num − threshold · den > 0` and `den > 0`.
fn face_piece(
    topo: &Topology,
    positions: &[Vec3],
    terms: &[[f32; 3]],
    f: usize,
    threshold: f64,
) -> Option<Piece> {
    let t = topo.triangles[f];
    let at = t.map(|v| terms[v as usize]);
    if at.iter().all(|a| a[2] <= 0.0) {
        return None;
    }
    let pos = at.map(|a| a[0] > 0.0);
    if pos[0] == pos[1] && pos[1] == pos[2] {
        return None;
    }
    let mut zeros = [None; 2];
    let mut n = 0;
    for k in 0..3 {
        if pos[k] != pos[(k + 1) % 3] && n < 2 {
            zeros[n] = Some(edge_zero(topo, positions, terms, topo.face_edges[f][k]));
            n += 1;
        }
    }
    let [Some(a), Some(b)] = zeros else {
        return None;
    };
    // Both tests are linear along the segment: each holds on one interval of it.
    let test = |e: &End| e.num - threshold * e.den;
    let (lo1, hi1) = positive_interval(test(&a), test(&b))?;
    let (lo2, hi2) = positive_interval(a.den, b.den)?;
    let (lo, hi) = (lo1.max(lo2), hi1.min(hi2));
    if (hi - lo).is_nan() || hi <= lo {
        return None;
    }
    // An end at 0 or 1 is the edge's zero; one inside is this face's own point.
    let end_at = |s: f64, k: u64| {
        if s <= 0.0 {
            a
        } else if s >= 1.0 {
            b
        } else {
            End {
                key: 2 * f as u64 + k,
                p: a.p.lerp(b.p, s),
                num: a.num + (b.num - a.num) * s,
                den: a.den + (b.den - a.den) * s,
            }
        }
    };
    let ends = [end_at(lo, 0), end_at(hi, 1)];
    // num/den is monotone between the ends (den > 0 there): its largest value is at
    // one of them, and unbounded where den reaches 0 (the contour).
    let ratio = |e: &End| {
        if e.den > 0.0 {
            e.num / e.den
        } else {
            f64::INFINITY
        }
    };
    let strength = ratio(&ends[0]).max(ratio(&ends[1]));
    Some(Piece {
        face: f as u32,
        ends,
        strength,
    })
}

/// The zero of `kr` on edge `e`, from its first vertex so that both faces find the same.
fn edge_zero(topo: &Topology, positions: &[Vec3], terms: &[[f32; 3]], e: u32) -> End {
    let v = topo.edges[e as usize].v.map(|v| v as usize);
    let [ta, tb] = v.map(|v| terms[v].map(f64::from));
    let s = ta[0] / (ta[0] - tb[0]);
    let lerp = |x: f64, y: f64| x + (y - x) * s;
    End {
        key: EDGE | Key::from(e),
        p: positions[v[0]]
            .as_dvec3()
            .lerp(positions[v[1]].as_dvec3(), s),
        num: lerp(ta[1], tb[1]),
        den: lerp(ta[2], tb[2]),
    }
}

/// The part of `[0, 1]` where the linear function from `f0` to `f1` is positive.
fn positive_interval(f0: f64, f1: f64) -> Option<(f64, f64)> {
    match (f0 > 0.0, f1 > 0.0) {
        (true, true) => Some((0.0, 1.0)),
        (false, false) => None,
        (true, false) => Some((0.0, f0 / (f0 - f1))),
        (false, true) => Some((f0 / (f0 - f1), 1.0)),
    }
}

/// Numbers the pieces' ends (by name, then equal positions merged), keeps the chains
/// that reach `strong` somewhere, and drops the points they do not use.
fn number_points(pieces: &[Piece], strong: f64) -> SmoothContours {
    let numbered = NumberedPoints::new(
        pieces
            .iter()
            .flat_map(|p| p.ends.map(|e| (e.key, e.p.as_vec3())))
            .collect(),
    );
    let points = numbered.points.as_slice();
    let segments: Vec<([u32; 2], &Piece)> = pieces
        .iter()
        .map(|p| (p.ends.map(|e| numbered.id(e.key)), p))
        .filter(|(ends, _)| ends[0] != ends[1])
        .collect();

    // Hysteresis: chains are the components of the points under the segments.
    let mut parent: Vec<u32> = (0..points.len() as u32).collect();
    for (ends, _) in &segments {
        union(&mut parent, ends[0], ends[1]);
    }
    let mut strong_root = vec![false; points.len()];
    for (ends, piece) in &segments {
        if piece.strength > strong {
            strong_root[find(&mut parent, ends[0]) as usize] = true;
        }
    }
    let mut new_id = vec![u32::MAX; points.len()];
    let mut out = SmoothContours::default();
    for (ends, piece) in &segments {
        if !strong_root[find(&mut parent, ends[0]) as usize] {
            continue;
        }
        let ends = ends.map(|p| {
            if new_id[p as usize] == u32::MAX {
                new_id[p as usize] = out.points.len() as u32;
                out.points.push(points[p as usize]);
            }
            new_id[p as usize]
        });
        out.ends.push(ends);
        out.faces.push(piece.face);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::CameraOptions;
    use crate::mesh::shapes::{to_mesh, torus, uv_sphere, Part};
    use crate::mesh::weld::{weld, WeldOptions};

    struct Shape {
        topo: Topology,
        positions: Vec<Vec3>,
        curv: Curvatures,
        diagonal: f64,
    }

    fn shape(part: Part) -> Shape {
        let welded = weld(&to_mesh(&[part]), &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        let curv = Curvatures::new(&welded.positions, &topo.triangles);
        Shape {
            topo,
            positions: welded.positions,
            curv,
            diagonal: welded.diagonal,
        }
    }

    /// Generic views: orthographic and perspective, from off-axis directions.
    fn cameras(s: &Shape) -> Vec<Camera> {
        let eyes = [
            DVec3::new(0.3, 1.1, 2.0),
            DVec3::new(-2.0, 0.7, 0.9),
            DVec3::new(1.2, -1.5, -1.7),
        ];
        let mut out = Vec::new();
        for eye in eyes {
            for fov in [None, Some(40.0)] {
                let options = CameraOptions {
                    eye: Some(eye * 1.5),
                    target: Some(DVec3::ZERO),
                    perspective_fov_deg: fov,
                    ..Default::default()
                };
                out.push(Camera::new(&options, &s.positions, DVec3::ZERO, s.diagonal).unwrap());
            }
        }
        out
    }

    /// Per point: how many segments end there.
    fn degrees(c: &SmoothContours) -> Vec<u32> {
        let mut degree = vec![0; c.points.len()];
        for e in c.ends.iter().flatten() {
            degree[*e as usize] += 1;
        }
        degree
    }

    #[test]
    fn a_sphere_has_no_suggestive_contours() {
        let s = shape(uv_sphere("s", DVec3::ZERO, 1.0, 64, 32));
        let fs = rtsc_feature_size(&s.positions, &s.curv);
        // 0.01 / (1/r), below 0.05 r.
        assert!((fs - 0.01).abs() < 1e-4, "{fs}");
        for cam in cameras(&s) {
            let c = suggestive_contours(
                &s.topo,
                &s.positions,
                &s.curv,
                &cam,
                &SuggestiveOptions::new(fs),
            );
            assert!(c.ends.is_empty() && c.points.is_empty(), "{cam:?}");
        }
    }

    /// On the exact torus (tube centre radius `big_r`, tube radius `r`, axis Y) at the
    /// point nearest `p`, seen by `cam`: the angle `φ` around the tube (0 outside), the
    /// distance to the zero set of κ_r estimated as |κ_r sin²θ| / |∇(κ_r sin²θ)|, and
    /// `D_ŵ κ_r · sinθ` and `cosθ` (rtsc's `num` and `den` where κ_r = 0).
    fn exact_torus(p: Vec3, big_r: f32, r: f32, cam: &Camera) -> (f32, f32, [f32; 2]) {
        // κ_r sin²θ at (θ, φ), and the view's unit vector there.
        let kr_at = |theta: f32, phi: f32| {
            let radial = Vec3::new(theta.cos(), 0.0, -theta.sin());
            let on = radial * (big_r + r * phi.cos()) + Vec3::Y * (r * phi.sin());
            let around_tube = -phi.sin() * radial + phi.cos() * Vec3::Y;
            let along_ring = Vec3::Y.cross(radial);
            let (to_eye, _) = cam.toward_eye(on);
            let (a, b) = (to_eye.dot(around_tube), to_eye.dot(along_ring));
            let ring = phi.cos() / (big_r + r * phi.cos());
            let normal = along_ring.cross(around_tube);
            (a * a / r + ring * b * b, [a, b, to_eye.dot(normal)])
        };
        let theta = (-p.z).atan2(p.x);
        let phi = p.y.atan2(Vec3::new(p.x, 0.0, p.z).length() - big_r);
        let h = 1e-3;
        let (kr, [a, b, cos]) = kr_at(theta, phi);
        // Derivatives per unit length around the tube and along the ring.
        let d_tube = (kr_at(theta, phi + h).0 - kr_at(theta, phi - h).0) / (2.0 * h * r);
        let d_ring = (kr_at(theta + h, phi).0 - kr_at(theta - h, phi).0)
            / (2.0 * h * (big_r + r * phi.cos()));
        let sin2 = a * a + b * b;
        // D_w(κ_r sin²θ) = sin²θ D_w κ_r where κ_r = 0, w = (a, b) = sinθ ŵ.
        let dw = (a * d_tube + b * d_ring) / sin2.sqrt();
        let num = dw / sin2.sqrt();
        (phi, kr.abs() / d_tube.hypot(d_ring), [num, cos])
    }

    fn torus_shape() -> (Shape, f32, f32) {
        let (big_r, r) = (1.0f32, 0.35f32);
        let s = shape(torus("t", DVec3::ZERO, big_r as f64, r as f64, 96, 48));
        (s, big_r, r)
    }

    #[test]
    fn the_torus_feature_size_is_set_by_its_flattest_ring_curvatures() {
        let (s, _, _) = torus_shape();
        // Half the samples are |k1| = 1/r, half |k2| = |cos φ|/(R + r cos φ), uniform
        // in φ: the 10th percentile of all is the 20th of |k2|, |cos φ| = cos 72°,
        // so |k2| is between 0.309/1.108 and 0.309/0.892.
        let fs = rtsc_feature_size(&s.positions, &s.curv);
        assert!(fs > 0.01 / 0.35 && fs < 0.01 / 0.27, "{fs}");
    }

    #[test]
    fn torus_suggestive_contours_lie_on_the_exact_zeros_of_radial_curvature() {
        let (s, big_r, r) = torus_shape();
        let fs = rtsc_feature_size(&s.positions, &s.curv);
        let edge = std::f32::consts::TAU * r / 48.0;
        let mut drawn = 0;
        for cam in cameras(&s) {
            // With no threshold: every zero of κ_r where D_w κ_r > 0; then rtsc's.
            let all = SuggestiveOptions {
                feature_size: fs,
                threshold: 0.0,
                strong: 0.0,
            };
            for options in [all, SuggestiveOptions::new(fs)] {
                let c = suggestive_contours(&s.topo, &s.positions, &s.curv, &cam, &options);
                let threshold = options.threshold / (fs * fs);
                let (mut far, mut weakest) = (0.0f32, f32::MAX);
                for &p in &c.points {
                    let (phi, distance, [num, den]) = exact_torus(p, big_r, r, &cam);
                    assert!(phi.cos() < 0.0, "{p} is not in the saddle region");
                    far = far.max(distance / edge);
                    weakest = weakest.min((num - threshold * den) * fs * fs);
                }
                // Measured: at most 0.35 edges from the exact zeros; the exact test
                // fails by at most 2e-5 (at clipping points, where it is 0).
                assert!(far < 0.5, "{far} edges");
                assert!(weakest > -1e-4, "{weakest}");
                // Curves: every point ends one or two segments, and a view sees the
                // inner κ_r = 0 loop as at most two arcs (measured: 4 ends or none).
                let degree = degrees(&c);
                assert!(degree.iter().all(|&d| d == 1 || d == 2), "{degree:?}");
                assert!(degree.iter().filter(|&&d| d == 1).count() <= 4);
                if options == all {
                    assert!(c.ends.len() >= 20, "{} segments", c.ends.len());
                } else {
                    drawn += c.ends.len();
                }
            }
        }
        // Measured: 9 to 23 segments in 5 of the 6 views.
        assert!(drawn >= 50, "{drawn}");
    }

    #[test]
    fn hysteresis_keeps_the_chains_that_are_strong_somewhere() {
        let (s, _, _) = torus_shape();
        let fs = rtsc_feature_size(&s.positions, &s.curv);
        // A view whose pieces stay weaker than 0.04 / fs² and do not reach the contour.
        let cam = cameras(&s)[5];
        let with = |strong: f32| {
            let options = SuggestiveOptions {
                strong,
                ..SuggestiveOptions::new(fs)
            };
            suggestive_contours(&s.topo, &s.positions, &s.curv, &cam, &options)
        };
        let (weak, default) = (with(0.01), with(0.04));
        assert!(weak.ends.len() >= 10, "{}", weak.ends.len());
        assert!(default.ends.is_empty());
        // Hysteresis only removes whole chains: a bar no higher than the largest
        // strength keeps everything.
        assert_eq!(with(0.011).ends.len(), weak.ends.len());
        assert!(with(f32::INFINITY).ends.is_empty());
    }

    #[test]
    fn nothing_for_no_feature_size_or_an_empty_mesh() {
        let (s, _, _) = torus_shape();
        let cam = cameras(&s)[0];
        let fs = rtsc_feature_size(&s.positions, &s.curv);
        let with = |fs: f32| {
            let options = SuggestiveOptions::new(fs);
            suggestive_contours(&s.topo, &s.positions, &s.curv, &cam, &options)
        };
        assert!(!with(fs).ends.is_empty());
        for fs in [0.0, -fs, f32::NAN, f32::INFINITY] {
            assert!(with(fs).ends.is_empty(), "{fs}");
        }
        let empty = Curvatures::new(&[], &[]);
        assert_eq!(rtsc_feature_size(&[], &empty), 0.0);
    }

    /// Times one view on the dragon (`cargo test --release --lib -- --ignored
    /// suggestive_dragon_timing --nocapture`).
    #[test]
    #[ignore]
    fn suggestive_dragon_timing() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/meshes/stanford-dragon.obj");
        let mesh = crate::mesh::load::load_mesh(&path).unwrap();
        let welded = weld(&mesh, &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        let curv = Curvatures::new(&welded.positions, &topo.triangles);
        let fs = rtsc_feature_size(&welded.positions, &curv);
        let options = CameraOptions::default();
        let cam = Camera::new(&options, &welded.positions, welded.center, welded.diagonal).unwrap();
        for _ in 0..3 {
            let start = std::time::Instant::now();
            let c = suggestive_contours(
                &topo,
                &welded.positions,
                &curv,
                &cam,
                &SuggestiveOptions::new(fs),
            );
            assert!(c.points.iter().all(|p| p.is_finite()));
            let ends = degrees(&c).iter().filter(|&&d| d == 1).count();
            eprintln!(
                "fs {fs}: {} segments, {} points, {ends} chain ends in {:?}",
                c.ends.len(),
                c.points.len(),
                start.elapsed()
            );
        }
    }
}
