//! Stage 5 — **visibility**, exact and in vector form.
//!
//! Along a feature edge, whether a point is seen can only change where the edge's image
//! crosses the image of a contour (silhouette or boundary edge), where the edge pierces a
//! triangle, or at its ends (see `design/visibility.md`). So each candidate edge is split
//!
//! 1. at its image-space crossings with contour edges, found through a uniform grid over
//!    the projected contours (cost ≈ edges + crossings, never all pairs); in perspective a
//!    crossing at image fraction `s` lies at 3D fraction `t = s·w_a / ((1 − s)·w_b + s·w_a)`.
//!    Only crossings where the contour lies *in front of* the edge split it: a contour
//!    behind the edge bounds a surface that is behind it too, so nothing changes there;
//! 2. where it pierces another triangle (a BVH segment query);
//!
//! and then one ray per piece, from its 3D midpoint toward the eye, against the BVH of all
//! triangles (ignoring the edge's own faces, starting a small offset relative to the model
//! size away from the surface) decides the whole piece. No sampling, no depth buffer.
//!
//! Fewer rays, each shortcut exact where it is taken and the ray cast where it is not
//! sure: an occlusion buffer proves pieces hidden ([`Occlusion`]); crossing a contour
//! into the side of the face that covers what is behind it hides the piece after (and
//! crossing out of it, the piece before); pieces of different edges that meet at a
//! vertex where nothing changes share one ray (`visibility/links.rs`), so a chain of edges with no
//! split along it costs one ray, not one per edge; and without the occlusion buffer,
//! quantitative invisibility (Appel 1967: how many faces lie between a point and the eye)
//! is carried across every split and vertex where its change is clear-cut (a clean
//! crossing of a contour in front: ±2 for a silhouette, ±1 for a boundary; a vertex whose
//! fan covers each edge by a clear count of faces), so one counting ray decides a whole
//! web of pieces. Where a count is in doubt, or two paths disagree, every piece there
//! casts its own ray.

use glam::{Vec2, Vec3, Vec4};
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::adjacency::EdgeTopology;
use crate::camera::{Camera, NEAR_REL};
use crate::classify::{Classification, LineKind};
use crate::model::{LineSource, Lines, Model, TOUCH_REL};
use crate::occlusion::OcclusionBuffer;
use grid::{crossings, Grid};

mod grid;
mod links;

/// A part of an edge, between two parameters along it, with one visibility.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Edge id.
    pub edge: u32,
    /// Its kind in this view.
    pub kind: LineKind,
    /// Start parameter along the edge, from `v[0]` (0) to `v[1]` (1).
    pub t0: f32,
    /// End parameter, `t0 < t1`.
    pub t1: f32,
    /// Seen from the eye.
    pub visible: bool,
}

/// Ray origin offset, relative to the bounding-box diagonal.
pub const RAY_OFFSET_REL: f32 = 1e-5;
/// Pieces shorter than this in the image (pixels) take their neighbour's visibility
/// instead of a ray: 1/50 px is far below anything a renderer or plotter can show.
pub const MIN_PIECE_PX: f32 = 0.02;
/// Cells of the occlusion buffer along the longer image side (at most one per pixel).
const OCCLUSION_SIDE: u32 = 1024;
/// Raster work (cells of projected triangle area) the occlusion buffer may spend per
/// candidate edge.
const OCCLUSION_CELLS_PER_CANDIDATE: f64 = 64.0;
/// The occlusion buffer is built when candidates × this ≥ triangles.
const OCCLUSION_MIN_RATIO: usize = 4;
/// Split points closer than this (in edge parameter) are merged.
const SPLIT_EPS: f32 = 1e-6;
/// An end of an edge joins the pieces it meets at its vertex only when no contour, and
/// no split of its own, lies nearer than this (pixels) to the vertex in the image (or
/// than [`JOIN_TOL_ULPS`] of the image's size, in a large image). What it guards
/// against is rounding: a contour that crosses the edge right by the vertex must not
/// slip past both of the vertex's edges unseen. The image-space tests are off by a few
/// ulps of the coordinates (1.2e-4 px at 1024 px), so even a contour crossing at a
/// grazing angle, found on the wrong side of the vertex, passes within about 1e-3 px of
/// it. Ten times that (80 ulps at 1024 px): on a dense scan, whose edges are under a
/// pixel long, a contour passes within 0.05 px of a quarter of the vertices, and each
/// such end that cannot join costs rays.
const JOIN_TOL_PX: f32 = 0.01;
/// [`JOIN_TOL_PX`] in ulps of the image's larger side, where that is more.
const JOIN_TOL_ULPS: f32 = 80.0;
/// A crossing into (or out of) a contour's covering face decides the pieces beside it,
/// and carries a known change of the count of faces in front, only this far (pixels)
/// from the ends of the edge and of the contour. By the edge's ends, the faces around
/// the vertex lie within the rays' offset, and a piece between the crossing and the
/// vertex is a sliver whose own ray may see past the face. By the contour's ends, other
/// contours meet it (its chain goes on, or branches at a cusp), and the change there is
/// theirs as well: on a dense scan a cusp's contours can run within a thousandth of a
/// pixel of an edge, and those that share a vertex with the edge are never tested
/// against it.
const CLEAN_END_PX: f32 = 0.05;

/// Barycentric slack of [`intersect`]: a ray through a shared edge or vertex hits at least
/// one of the triangles there.
pub const RAY_BARY_EPS: f32 = 1e-5;

/// Ray–triangle distance (Möller–Trumbore), `f32::INFINITY` for a miss. Unlike obvhs'
/// test it accepts hits within a tiny barycentric slack of the edges, so rays that pass
/// exactly through a mesh edge — common in axis-aligned CAD and LEGO geometry — cannot
/// slip between the two triangles there.
#[inline]
pub fn intersect(tri: &Triangle, ray: &Ray) -> f32 {
    let e1 = tri.v1 - tri.v0;
    let e2 = tri.v2 - tri.v0;
    let p = ray.direction.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return f32::INFINITY;
    }
    let inv = 1.0 / det;
    let s = ray.origin - tri.v0;
    let u = s.dot(p) * inv;
    let q = s.cross(e1);
    let v = ray.direction.dot(q) * inv;
    if u < -RAY_BARY_EPS || v < -RAY_BARY_EPS || u + v > 1.0 + RAY_BARY_EPS {
        return f32::INFINITY;
    }
    let t = e2.dot(q) * inv;
    if t >= ray.tmin && t <= ray.tmax {
        t
    } else {
        f32::INFINITY
    }
}

/// Per worker: contour ids near the edge, split parameters, the splits where the edge
/// enters and leaves a contour's covering face, and its parts.
#[derive(Default)]
struct Scratch {
    ids: Vec<u32>,
    splits: Vec<(f32, i8)>,
    entering: Vec<f32>,
    leaving: Vec<f32>,
    parts: Vec<Part>,
    /// Per contour segment: the `stamp` of the last edge that took it from the grid
    /// (a segment in several of an edge's cells is tested once, with no sort).
    seen: Vec<u32>,
    stamp: u32,
}

/// The next edge's stamp for `seen`, sized for `segments` segments (see [`Scratch`]).
fn next_stamp(seen: &mut Vec<u32>, stamp: &mut u32, segments: usize) -> u32 {
    if seen.len() != segments || *stamp == u32::MAX {
        seen.clear();
        seen.resize(segments, 0);
        *stamp = 0;
    }
    *stamp += 1;
    *stamp
}

/// The result of the visibility stage.
#[derive(Clone, Debug, Default)]
pub struct Visibility {
    /// Pieces, per edge in order of `t`, consecutive pieces of one edge differing in
    /// visibility.
    pub pieces: Vec<Piece>,
    /// Occlusion rays cast.
    pub rays: usize,
    /// Edges and pieces the occlusion buffer proved hidden without a ray.
    pub proven_hidden: usize,
    /// Pieces known hidden without a ray because the edge crossed a contour in front
    /// into (or out of) the side of the face that lies beside it.
    pub entered_hidden: usize,
    /// Pieces that took the answer of a piece they meet at a vertex where nothing
    /// changes, without a ray of their own.
    pub shared_rays: usize,
    /// When checking: parts whose answer differs from their own ray where their own
    /// count is clear-cut.
    pub disagreements: usize,
}

/// A projected contour edge: its image a→b is the part `[tl, th]` of the 3D edge, with
/// homogeneous `w` at the two ends.
#[derive(Clone, Copy)]
struct Segment {
    a: Vec2,
    b: Vec2,
    v: [u32; 2],
    /// The view depths of the vertices `v` (depth is affine: at fraction `u` of the
    /// edge it is `d[0] + u·(d[1] − d[0])`).
    d: [f32; 2],
    tl: f32,
    th: f32,
    wa: f32,
    wb: f32,
    /// The image of the third vertex of the face that lies beside this contour and
    /// covers what is behind it there (a silhouette's front face, a boundary's one
    /// face), where that is clear-cut: the side an edge enters when it is hidden.
    cover: Option<Vec2>,
    /// The faces on the covering side: 2 for a silhouette, 1 for a boundary. Crossing
    /// into that side adds them to the quantitative invisibility, crossing out of it
    /// takes them away.
    weight: i8,
}

impl Segment {
    /// The view depth at fraction `u` of the (unclipped) 3D edge.
    #[inline]
    fn depth_at(&self, u: f32) -> f32 {
        self.d[0] + u * (self.d[1] - self.d[0])
    }

    /// Whether the segment passes within `tol` of image point `p`.
    #[inline]
    fn passes_near(&self, p: Vec2, tol: f32) -> bool {
        let ab = self.b - self.a;
        let h = ((p - self.a).dot(ab) / ab.length_squared().max(1e-30)).clamp(0.0, 1.0);
        p.distance_squared(self.a + h * ab) <= tol * tol
    }
}

/// 3D fraction along a projected segment for image fraction `s`, with homogeneous `w`
/// at its ends: `t = s·w_a / ((1 − s)·w_b + s·w_a)` (the identity for orthographic views).
#[inline]
fn perspective_t(camera: &Camera, s: f32, wa: f32, wb: f32) -> f32 {
    if camera.is_perspective() {
        s * wa / ((1.0 - s) * wb + s * wa)
    } else {
        s
    }
}

/// Whether [`resolve`] proves pieces hidden with an [`OcclusionBuffer`] before casting
/// rays. The drawing is the same either way; only the time differs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Occlusion {
    /// When there are many candidate edges for the triangles (at least one for every
    /// four): assemblies, CAD parts. Not on scans, where the buffer proves little. The
    /// default.
    #[default]
    Auto,
    /// Always.
    On,
    /// Never, and no counting rays either: one ray per piece (or per group of pieces
    /// that share one), the plain reference the others are checked against.
    Off,
}

/// The occlusion buffer [`resolve`] uses for a view classified as `cls` with
/// `candidates` candidate lines under policy `occlusion` (`None`: no buffer).
///
/// The buffer pays where there are many candidates for the triangles (assemblies, where
/// most creases are hidden inside the model); on scans its raster costs more than the
/// rays it saves. Back faces of closed components the eye is outside of always lie
/// behind a front face of their own: no need to draw them.
pub fn occlusion_buffer(
    model: &Model,
    camera: &Camera,
    cls: &Classification,
    candidates: usize,
    occlusion: Occlusion,
) -> Option<OcclusionBuffer> {
    let topo = &model.topology;
    let budget = match occlusion {
        Occlusion::Auto if candidates * OCCLUSION_MIN_RATIO < topo.triangles.len() => return None,
        Occlusion::Auto => candidates as f64 * OCCLUSION_CELLS_PER_CANDIDATE,
        Occlusion::On => f64::INFINITY,
        Occlusion::Off => return None,
    };
    let eye_outside = model.eye_outside(camera);
    OcclusionBuffer::new(
        &model.mesh.positions,
        &topo.triangles,
        |f| {
            let c = topo.component[f] as usize;
            cls.front[f] || !(topo.component_closed[c] && eye_outside[c])
        },
        camera,
        model.mesh.diagonal as f32,
        OCCLUSION_SIDE,
        budget,
    )
}

/// Splits and ray-tests every candidate of `cls`. `keep_hidden`: also return the hidden
/// pieces (otherwise only visible ones). `prebuilt`: the view's occlusion buffer, where
/// the caller built it (with [`occlusion_buffer`]); otherwise it is built here as
/// `occlusion` says.
#[allow(clippy::too_many_arguments)]
pub fn resolve(
    lines: &Lines,
    camera: &Camera,
    cls: &Classification,
    keep_hidden: bool,
    occlusion: Occlusion,
    prebuilt: Option<OcclusionBuffer>,
    shared_rays: bool,
    check: bool,
) -> Visibility {
    let model = lines.model;
    let mesh = &model.mesh;
    let topo = &model.topology;
    let diag = mesh.diagonal as f32;
    let near = NEAR_REL * diag;
    let depth_eps = 1e-6 * diag;
    // How far in front a contour must pass for the face beside it to be taken as
    // covering the edge (far beyond the rays' own offsets).
    let cover_gap = 1e-3 * diag;
    let join_tol =
        JOIN_TOL_PX.max(JOIN_TOL_ULPS * f32::EPSILON * camera.width.max(camera.height) as f32);

    let auto = occlusion == Occlusion::Auto;
    let occlusion =
        prebuilt.or_else(|| occlusion_buffer(model, camera, cls, cls.candidates.len(), occlusion));

    let segments: Vec<Segment> = cls
        .contours
        .par_iter()
        .filter_map(|&e| {
            let edge = topo.edges[e as usize];
            let (p, q) = (
                mesh.positions[edge.v[0] as usize],
                mesh.positions[edge.v[1] as usize],
            );
            let (tl, th) = clip_near(camera, p, q, near)?;
            let (pa, pb) = (p.lerp(q, tl), p.lerp(q, th));
            let (a, wa) = camera.project(pa);
            let (b, wb) = camera.project(pb);
            // A contour hidden all along (by more than the depth tolerance of the
            // in-front test below) changes nothing: where it passes in front of an edge,
            // whatever hides it hides the edge on both sides too.
            if occlusion.as_ref().is_some_and(|o| {
                o.hides_segment(a, b, camera.depth(pa), camera.depth(pb), depth_eps)
            }) {
                return None;
            }
            // The covering face: a manifold silhouette's front face, a boundary's face.
            let (cover_face, weight) = match edge.topology {
                EdgeTopology::Boundary => (Some(edge.faces[0]), 1),
                EdgeTopology::Manifold => {
                    let [f0, f1] = edge.faces.map(|f| cls.front[f as usize]);
                    match (f0, f1) {
                        (true, false) => (Some(edge.faces[0]), 2),
                        (false, true) => (Some(edge.faces[1]), 2),
                        _ => (None, 0),
                    }
                }
                _ => (None, 0),
            };
            let cover = cover_face.and_then(|f| {
                let t = topo.triangles[f as usize];
                let o = *t.iter().find(|v| !edge.v.contains(v))?;
                let po = mesh.positions[o as usize];
                if camera.is_perspective() && camera.depth(po) <= near {
                    return None;
                }
                let c = camera.project(po).0;
                // Clearly off the contour's line (not a face seen edge-on).
                let d = b - a;
                (d.perp_dot(c - a).abs() > 1e-3 * d.length_squared()).then_some(c)
            });
            Some(Segment {
                a,
                b,
                v: edge.v,
                d: [camera.depth(p), camera.depth(q)],
                tl,
                th,
                wa,
                wb,
                cover,
                weight,
            })
        })
        .collect();
    let grid = Grid::new(&segments);
    // Each segment's image box, packed for the test that drops most of a cell's
    // segments: (max x, max y, −min x, −min y), against an edge's (min x, min y, −max x,
    // −max y); any lane less means the boxes are apart.
    let boxes: Vec<Vec4> = segments
        .par_iter()
        .map(|s| {
            let (lo, hi) = (s.a.min(s.b), s.a.max(s.b));
            Vec4::new(hi.x, hi.y, -lo.x, -lo.y)
        })
        .collect();
    let split_one = |scratch: &mut Scratch, cand: &crate::classify::Candidate| {
        let Scratch {
            ids,
            splits,
            entering,
            leaving,
            parts,
            seen,
            stamp,
        } = scratch;
        let edge_v = lines.ends(cand.edge);
        let (p, q) = (lines.point(edge_v[0]), lines.point(edge_v[1]));
        // A smooth contour lies on faces that may be behind the surface near
        // it in the image: the occlusion buffer cannot vouch for it.
        let source = lines.source(cand.edge);
        let smooth = matches!(source, LineSource::Smooth(_));
        let occlusion = occlusion.as_ref().filter(|_| !smooth);
        let Some((tl, th)) = clip_near(camera, p, q, near) else {
            return Split::default();
        };
        // The whole edge as one hidden piece.
        let hidden_whole = |proven: bool| Split {
            parts: Parts::One(Part {
                t0: tl,
                t1: th,
                mid: 0.5 * (tl + th),
                hidden: true,
                step: UNKNOWN,
            }),
            proven: proven as u16,
            ..Split::default()
        };
        if cand.self_hidden {
            return hidden_whole(false);
        }
        let (pa, pb) = (p.lerp(q, tl), p.lerp(q, th));
        let (a, wa) = camera.project(pa);
        let (b, wb) = camera.project(pb);
        // Hidden along its whole image: no splits, no rays.
        if occlusion.is_some_and(|o| o.hides_segment(a, b, camera.depth(pa), camera.depth(pb), 0.0))
        {
            return hidden_whole(true);
        }
        splits.clear();
        splits.push((tl, UNKNOWN));
        splits.push((th, UNKNOWN));
        entering.clear();
        leaving.clear();
        let image_len = (b - a).length();
        // Only a mesh edge's unclipped end can share its visibility with the
        // edges it meets there, and only when nothing happens right at it.
        let mut joins = [
            matches!(source, LineSource::Edge(_)) && tl == 0.0,
            matches!(source, LineSource::Edge(_)) && th == 1.0,
        ];
        let px_dt = |px: f32| (4.0 * SPLIT_EPS).max(px / image_len.max(1e-30) * (th - tl));
        let (end_dt, clean_dt) = (px_dt(join_tol), px_dt(CLEAN_END_PX.max(join_tol)));
        let near_end = |joins: &mut [bool; 2], t: f32, dt: f32| {
            if t <= tl + dt {
                joins[0] = false;
            }
            if t >= th - dt {
                joins[1] = false;
            }
        };

        // 1. Image-space crossings with contours: each segment in the (padded) cells
        // once, and only if its box meets the edge's. (Nothing of a contour whose box
        // misses this edge's padded box can cross it or pass near its ends.)
        let stamp = next_stamp(seen, stamp, segments.len());
        ids.clear();
        let (lo, hi) = (a.min(b) - join_tol, a.max(b) + join_tol);
        let apart = Vec4::new(lo.x, lo.y, -hi.x, -hi.y);
        // (Padded to find the contours near the ends as well.)
        grid.visit_padded(a, b, join_tol, |cell| {
            for &id in grid.cell(cell) {
                let last = &mut seen[id as usize];
                if *last != stamp {
                    *last = stamp;
                    if !boxes[id as usize].cmplt(apart).any() {
                        ids.push(id);
                    }
                }
            }
        });
        let depths = [camera.depth(pa), camera.depth(pb)];
        // (At the unclipped ends, for depths along the edge.)
        let (dp0, dq0) = (camera.depth(p), camera.depth(q));
        for &s_id in ids.iter() {
            let s = &segments[s_id as usize];
            // A contour that passes right by an end (not one of that vertex's
            // own edges), and not behind it, keeps the end from joining.
            for (k, end) in [a, b].into_iter().enumerate() {
                if joins[k] && !s.v.contains(&edge_v[k]) && s.passes_near(end, join_tol) {
                    let behind = |t: f32| s.depth_at(t) > depths[k] + depth_eps;
                    joins[k] = behind(s.tl) && behind(s.th);
                }
            }
            if s.v.contains(&edge_v[0]) || s.v.contains(&edge_v[1]) {
                continue;
            }
            for (s_frac, u_frac) in crossings(a, b, s.a, s.b) {
                // Perspective-correct: image fraction -> 3D fraction.
                let t = tl + perspective_t(camera, s_frac, wa, wb) * (th - tl);
                // Visibility only changes where the contour passes *in front of*
                // the edge: a contour behind it bounds nothing that covers it.
                let u = s.tl + perspective_t(camera, u_frac, s.wa, s.wb) * (s.th - s.tl);
                let (dc, dp) = (s.depth_at(u), dp0 + t * (dq0 - dp0));
                if dc > dp + depth_eps {
                    continue;
                }
                near_end(&mut joins, t, end_dt);
                // Crossing a contour in front into the side its covering face
                // lies on: the edge goes behind that face, and stays behind the
                // surface until the next split (the covered region ends only
                // at a contour or where the edge pierces the surface). Crossing
                // out of that side: the edge was behind the face up to here,
                // so the piece before is hidden, for the same reason. A clean
                // crossing only: inside both segments, not along them.
                // (Not for a smooth contour: it lies up to a chord error
                // behind the surface it was interpolated from.)
                let mut delta = UNKNOWN;
                if let Some(cover) = s.cover.filter(|_| !smooth) {
                    let sd = s.b - s.a;
                    let (turn, side) = (sd.perp_dot(b - a), sd.perp_dot(cover - s.a));
                    // Clearly in front, not a face the edge touches.
                    let clean = dc < dp - cover_gap
                        && u_frac > 1e-3
                        && u_frac < 1.0 - 1e-3
                        && turn.abs() > 1e-3 * sd.length() * (b - a).length();
                    // Only away from the ends of both (see [`CLEAN_END_PX`]).
                    let s_len = sd.length();
                    let clean = clean
                        && t > tl + clean_dt
                        && t < th - clean_dt
                        && u_frac * s_len > CLEAN_END_PX
                        && (1.0 - u_frac) * s_len > CLEAN_END_PX;
                    if clean && turn.signum() == side.signum() {
                        entering.push(t);
                        delta = s.weight;
                    } else if clean {
                        leaving.push(t);
                        delta = -s.weight;
                    }
                }
                splits.push((t, delta));
            }
        }

        // 2. Piercings (view-independent, kept in the model), within the part
        // of the edge before the near plane. A mesh edge's list also holds the
        // triangles its ends touch, just beyond them; a triangle that touches
        // an end, or passes within [`TOUCH_REL`] of it, splits nothing there
        // (the piece it would cut off is far below a pixel).
        let touch_dt = TOUCH_REL * diag / p.distance(q).max(1e-30);
        lines.with_piercings(cand.edge, |ts| {
            for &t in ts {
                near_end(&mut joins, t, end_dt.max(touch_dt));
            }
            let (lo, hi) = (tl.max(touch_dt), th.min(1.0 - touch_dt));
            splits.extend(
                ts.iter()
                    .filter(|&&t| t > lo && t < hi)
                    .map(|&t| (t, UNKNOWN)),
            );
        });

        splits.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        // An entering split decides the piece after it, a leaving split the
        // piece before it, only when no other split lies near it (the merge
        // below could move the piece's ends).
        let isolated = |t: f32| {
            let k = splits.partition_point(|x| x.0 < t);
            let near = 4.0 * SPLIT_EPS;
            (k == 0 || t - splits[k - 1].0 > near)
                && splits.get(k + 1).is_none_or(|n| n.0 - t > near)
                && splits.get(k).map(|x| x.0) == Some(t)
        };
        entering.retain(|&t| isolated(t));
        leaving.retain(|&t| isolated(t));
        parts.clear();
        let (mut proven, mut entered) = (0, 0);
        let mut start = splits[0].0;
        // The change of quantitative invisibility over the splits since the last
        // part's middle (see `Part::step`).
        let mut step = 0i8;
        let add = |step: &mut i8, d: i8| {
            *step = match (*step, d) {
                (UNKNOWN, _) | (_, UNKNOWN) => UNKNOWN,
                (a, b) if (a as i16 + b as i16).abs() > MAX_STEP as i16 => UNKNOWN,
                (a, b) => a + b,
            }
        };
        // A piece this much shorter than a pixel in the image cannot be seen: it
        // takes its predecessor's answer instead of a ray of its own.
        let min_dt = MIN_PIECE_PX / image_len.max(1e-30) * (th - tl);
        for (k, &(t, delta)) in splits[1..].iter().enumerate() {
            if t - start <= SPLIT_EPS {
                add(&mut step, delta);
                continue;
            }
            let last_split = k + 2 == splits.len();
            if t - start < min_dt && !last_split {
                if let Some(last) = parts.last_mut() {
                    last.t1 = t;
                    start = t;
                    add(&mut step, delta);
                    continue;
                }
            }
            let mid_t = 0.5 * (start + t);
            let mid = p.lerp(q, mid_t);
            let hidden = if entering.contains(&start) || leaving.contains(&t) {
                entered += 1;
                true
            } else if occlusion
                .is_some_and(|o| o.hides_point(camera.project(mid).0, camera.depth(mid)))
            {
                proven += 1;
                true
            } else {
                false
            };
            parts.push(Part {
                t0: start,
                t1: t,
                mid: mid_t,
                hidden,
                step: if parts.is_empty() { UNKNOWN } else { step },
            });
            start = t;
            step = 0;
            add(&mut step, delta);
        }
        if let Some(last) = parts.last_mut() {
            // Absorb a sliver left at the end by the epsilon merge.
            last.t1 = th;
        }
        let open = !parts.is_empty() && (joins[0] || joins[1] || parts.iter().any(|p| !p.hidden));
        Split {
            parts: match parts.as_slice() {
                [one] => Parts::One(*one),
                many => Parts::Many(many.into()),
            },
            v: edge_v,
            joins,
            open,
            proven: proven.min(u16::MAX as usize) as u16,
            entered: entered.min(u16::MAX as usize) as u16,
            ..Split::default()
        }
    };
    // Only the candidates that the later steps read keep their split: the open ones,
    // and where hidden pieces are kept, every one with a part (on an assembly most
    // candidates are neither, and a split per candidate would be most of the view's
    // memory traffic). In candidate order, a chunk of candidates at a time.
    const CHUNK: usize = 1024;
    let chunks: Vec<(Vec<Split>, usize, usize)> = cls
        .candidates
        .par_chunks(CHUNK)
        .enumerate()
        .map_init(Scratch::default, |scratch: &mut Scratch, (i, chunk)| {
            let (mut kept, mut proven, mut entered) = (Vec::new(), 0, 0);
            for (j, cand) in chunk.iter().enumerate() {
                let mut s = split_one(scratch, cand);
                proven += s.proven as usize;
                entered += s.entered as usize;
                if s.open || (keep_hidden && !s.parts().is_empty()) {
                    s.candidate = (i * CHUNK + j) as u32;
                    kept.push(s);
                }
            }
            (kept, proven, entered)
        })
        .collect();
    let (proven_hidden, entered_hidden) = chunks.iter().fold((0, 0), |a, c| (a.0 + c.1, a.1 + c.2));
    let mut splits: Vec<Split> = Vec::with_capacity(chunks.iter().map(|c| c.0.len()).sum());
    for (kept, ..) in chunks {
        splits.extend(kept);
    }

    // 3. Pieces that meet at a vertex where nothing changes share one answer. Only
    // candidates with a part still to decide, or an end that may join, take part (not
    // the many an occlusion buffer proves hidden whole): their parts are the nodes.
    // `first[i]`: the node of split `i`'s first part (`u32::MAX` where it is not open);
    // `owner[k]`: the split of node `k`.
    let open: Vec<u32> = (0..splits.len() as u32)
        .filter(|&i| splits[i as usize].open)
        .collect();
    let mut first = vec![u32::MAX; splits.len()];
    let mut owner: Vec<u32> = Vec::new();
    let mut ends: Vec<End> = Vec::new();
    for &i in &open {
        let s = &splits[i as usize];
        let (parts, v) = (s.parts(), s.v);
        let base = owner.len() as u32;
        first[i as usize] = base;
        owner.extend(std::iter::repeat_n(i, parts.len()));
        for (k, node) in [(0, base), (1, owner.len() as u32 - 1)] {
            if s.joins[k] {
                ends.push(End {
                    vertex: v[k],
                    other: v[1 - k],
                    part: node,
                });
            }
        }
    }
    let part_at = |k: u32| {
        let i = owner[k as usize] as usize;
        (i, &splits[i].parts()[(k - first[i]) as usize])
    };
    let hidden: Vec<bool> = (0..owner.len() as u32)
        .map(|k| part_at(k).1.hidden)
        .collect();
    // Counts carry across splits and vertices (step 4) only where the automatic choice
    // built no occlusion buffer: [`Occlusion::Off`] is the plain reference.
    let counted = shared_rays && auto && occlusion.is_none();
    let (pairs, vertex_steps) = if shared_rays {
        links::joins(lines, camera, ends, counted)
    } else {
        Default::default()
    };
    let groups = links::Groups::new(hidden, pairs);

    // 4. One ray per group that no shortcut decided, or one counting ray per web of
    // groups linked by known changes of quantitative invisibility. (Not with the
    // occlusion buffer: a contour it proved hidden splits nothing, so the counts would
    // miss its change where an edge passes behind it.)
    let mut steps = vertex_steps;
    if counted {
        steps.extend((0..owner.len() as u32).filter_map(|k| {
            let (i, part) = part_at(k);
            (k > first[i] && part.step != UNKNOWN).then(|| (k, k - 1, part.step))
        }));
    }
    let at_mid = |k: u32| {
        let (i, part) = part_at(k);
        let edge = cls.candidates[splits[i].candidate as usize].edge;
        let (p, q) = lines.points(edge);
        (lines.own(edge), p.lerp(q, part.mid))
    };
    let answers = groups.resolve_counted(
        &steps,
        |k| {
            let (own, p) = at_mid(k);
            lines.clearly_seen(camera, &own, p)
        },
        |k| {
            let (own, p) = at_mid(k);
            lines.is_visible(camera, &own, p)
        },
    );

    let disagreements = if check {
        (0..owner.len() as u32)
            .into_par_iter()
            .filter(|&k| {
                let (own, p) = at_mid(k);
                let answer = answers.visible(k);
                answer != lines.is_visible(camera, &own, p)
                    && lines.clearly_seen(camera, &own, p).is_some()
            })
            .count()
    } else {
        0
    };

    // 5. The pieces, consecutive ones of an edge merged where their answers agree. (Only
    // the open candidates can have a visible piece.)
    let mut pieces: Vec<Piece> = Vec::new();
    let add_pieces = |i: usize| {
        let s = &splits[i];
        let (cand, parts) = (&cls.candidates[s.candidate as usize], s.parts());
        let at = pieces.len();
        if first[i] == u32::MAX {
            // Hidden all along.
            if keep_hidden && !parts.is_empty() {
                pieces.push(Piece {
                    edge: cand.edge,
                    kind: cand.kind,
                    t0: parts[0].t0,
                    t1: parts[parts.len() - 1].t1,
                    visible: false,
                });
            }
            return;
        }
        for (k, part) in parts.iter().enumerate() {
            let visible = answers.visible(first[i] + k as u32);
            if pieces.len() > at && pieces[pieces.len() - 1].visible == visible {
                pieces.last_mut().unwrap().t1 = part.t1;
            } else {
                pieces.push(Piece {
                    edge: cand.edge,
                    kind: cand.kind,
                    t0: part.t0,
                    t1: part.t1,
                    visible,
                });
            }
        }
    };
    // (Without hidden pieces, every split kept is open.)
    (0..splits.len()).for_each(add_pieces);
    if !keep_hidden {
        pieces.retain(|p| p.visible);
    }
    Visibility {
        pieces,
        rays: answers.rays,
        shared_rays: answers.shared,
        proven_hidden,
        entered_hidden,
        disagreements,
    }
}

/// A piece before its visibility is known: `hidden` when a shortcut proved it so;
/// otherwise the ray from its point at `mid` decides, or that of a piece it joins.
#[derive(Clone, Copy, Debug)]
struct Part {
    t0: f32,
    t1: f32,
    mid: f32,
    hidden: bool,
    /// How the quantitative invisibility at `mid` exceeds that at the previous part's
    /// `mid`: the sum of the changes at the splits between them, [`UNKNOWN`] when one
    /// of them is not a clean crossing of a contour in front (or for the first part).
    step: i8,
}

/// A change of quantitative invisibility that is not known.
const UNKNOWN: i8 = i8::MIN;
/// Known changes beyond ±this count as unknown (far beyond any real one between two
/// parts).
const MAX_STEP: i8 = 100;

/// A candidate's parts: most have one, many none (no allocation for either).
#[derive(Default)]
enum Parts {
    #[default]
    None,
    One(Part),
    Many(Box<[Part]>),
}

/// One candidate, split.
#[derive(Default)]
struct Split {
    /// Its index in the classification's candidates.
    candidate: u32,
    parts: Parts,
    /// Its end points (point ids; set where `open`).
    v: [u32; 2],
    /// Per end: may its piece share the answer of the pieces it meets there?
    joins: [bool; 2],
    /// Whether a part is left to decide, or an end may join: the candidate takes part
    /// in the joins and the rays.
    open: bool,
    proven: u16,
    entered: u16,
}

impl Split {
    fn parts(&self) -> &[Part] {
        match &self.parts {
            Parts::None => &[],
            Parts::One(p) => std::slice::from_ref(p),
            Parts::Many(v) => v,
        }
    }
}

/// The end of a candidate edge at a vertex, with the part that ends there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct End {
    vertex: u32,
    other: u32,
    part: u32,
}

/// The part `[t0, t1]` of the edge p→q in front of the near plane (perspective), or the
/// whole edge (orthographic); `None` when all of it is behind.
pub(crate) fn clip_near(camera: &Camera, p: Vec3, q: Vec3, near: f32) -> Option<(f32, f32)> {
    if !camera.is_perspective() {
        return Some((0.0, 1.0));
    }
    let (wp, wq) = (camera.depth(p), camera.depth(q));
    match (wp >= near, wq >= near) {
        (true, true) => Some((0.0, 1.0)),
        (false, false) => None,
        (true, false) => Some((0.0, (wp - near) / (wp - wq))),
        (false, true) => Some(((near - wp) / (wq - wp), 1.0)),
    }
}
