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

use glam::{Vec2, Vec3};
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::adjacency::EdgeTopology;
use crate::camera::{Camera, NEAR_REL};
use crate::classify::{Classification, LineKind};
use crate::model::{LineSource, Lines};
use crate::occlusion::OcclusionBuffer;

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

/// Per worker: contour ids near the edge, split parameters, and the splits where the
/// edge enters and leaves a contour's covering face.
type Scratch = (Vec<u32>, Vec<f32>, Vec<f32>, Vec<f32>);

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
}

/// A projected contour edge: its image a→b is the part `[tl, th]` of the 3D edge, with
/// homogeneous `w` at the two ends.
#[derive(Clone, Copy)]
struct Segment {
    a: Vec2,
    b: Vec2,
    v: [u32; 2],
    tl: f32,
    th: f32,
    wa: f32,
    wb: f32,
    /// The image of the third vertex of the face that lies beside this contour and
    /// covers what is behind it there (a silhouette's front face, a boundary's one
    /// face), where that is clear-cut: the side an edge enters when it is hidden.
    cover: Option<Vec2>,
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
    /// Never: one ray per piece.
    Off,
}

/// Splits and ray-tests every candidate of `cls`. `keep_hidden`: also return the hidden
/// pieces (otherwise only visible ones).
pub fn resolve(
    lines: &Lines,
    camera: &Camera,
    cls: &Classification,
    keep_hidden: bool,
    occlusion: Occlusion,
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

    // The occlusion buffer pays where there are many candidates for the triangles
    // (assemblies, where most creases are hidden inside the model); on scans its raster
    // costs more than the rays it saves. Back faces of closed components the eye is
    // outside of always lie behind a front face of their own: no need to draw them.
    let use_occlusion = match occlusion {
        Occlusion::Auto => cls.candidates.len() * OCCLUSION_MIN_RATIO >= topo.triangles.len(),
        Occlusion::On => true,
        Occlusion::Off => false,
    };
    let budget = match occlusion {
        Occlusion::On => f64::INFINITY,
        _ => cls.candidates.len() as f64 * OCCLUSION_CELLS_PER_CANDIDATE,
    };
    let occlusion = use_occlusion
        .then(|| {
            let eye_outside = model.eye_outside(camera);
            OcclusionBuffer::new(
                &mesh.positions,
                &topo.triangles,
                |f| {
                    let c = topo.component[f] as usize;
                    cls.front[f] || !(topo.component_closed[c] && eye_outside[c])
                },
                camera,
                diag,
                OCCLUSION_SIDE,
                budget,
            )
        })
        .flatten();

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
            let cover_face = match edge.topology {
                EdgeTopology::Boundary => Some(edge.faces[0]),
                EdgeTopology::Manifold => {
                    let [f0, f1] = edge.faces.map(|f| cls.front[f as usize]);
                    match (f0, f1) {
                        (true, false) => Some(edge.faces[0]),
                        (false, true) => Some(edge.faces[1]),
                        _ => None,
                    }
                }
                _ => None,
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
                tl,
                th,
                wa,
                wb,
                cover,
            })
        })
        .collect();
    let grid = Grid::new(&segments);
    let results: Vec<(Vec<Piece>, usize, usize, usize)> = cls
        .candidates
        .par_iter()
        .map_init(
            || (Vec::new(), Vec::new(), Vec::new(), Vec::new()),
            |(ids, splits, entering, leaving): &mut Scratch, cand| {
                let edge_v = lines.ends(cand.edge);
                let (p, q) = (lines.point(edge_v[0]), lines.point(edge_v[1]));
                // A smooth contour lies on faces that may be behind the surface near
                // it in the image: the occlusion buffer cannot vouch for it.
                let smooth = matches!(lines.source(cand.edge), LineSource::Smooth(_));
                let occlusion = occlusion.as_ref().filter(|_| !smooth);
                let Some((tl, th)) = clip_near(camera, p, q, near) else {
                    return (Vec::new(), 0, 0, 0);
                };
                let piece = |t0, t1, visible| Piece {
                    edge: cand.edge,
                    kind: cand.kind,
                    t0,
                    t1,
                    visible,
                };
                // The whole edge as one hidden piece (or nothing when hidden lines go).
                let hidden_whole = || {
                    if keep_hidden {
                        vec![piece(tl, th, false)]
                    } else {
                        Vec::new()
                    }
                };
                if cand.self_hidden {
                    return (hidden_whole(), 0, 0, 0);
                }
                let (pa, pb) = (p.lerp(q, tl), p.lerp(q, th));
                let (a, wa) = camera.project(pa);
                let (b, wb) = camera.project(pb);
                // Hidden along its whole image: no splits, no rays.
                if occlusion
                    .is_some_and(|o| o.hides_segment(a, b, camera.depth(pa), camera.depth(pb), 0.0))
                {
                    return (hidden_whole(), 0, 1, 0);
                }
                splits.clear();
                splits.push(tl);
                splits.push(th);
                entering.clear();
                leaving.clear();

                // 1. Image-space crossings with contours.
                ids.clear();
                grid.visit(a, b, |cell| ids.extend_from_slice(grid.cell(cell)));
                ids.sort_unstable();
                ids.dedup();
                for &s_id in ids.iter() {
                    let s = &segments[s_id as usize];
                    if s.v.contains(&edge_v[0]) || s.v.contains(&edge_v[1]) {
                        continue;
                    }
                    for (s_frac, u_frac) in crossings(a, b, s.a, s.b) {
                        // Perspective-correct: image fraction -> 3D fraction.
                        let t = tl + perspective_t(camera, s_frac, wa, wb) * (th - tl);
                        // Visibility only changes where the contour passes *in front of*
                        // the edge: a contour behind it bounds nothing that covers it.
                        let u = s.tl + perspective_t(camera, u_frac, s.wa, s.wb) * (s.th - s.tl);
                        let c = mesh.positions[s.v[0] as usize]
                            .lerp(mesh.positions[s.v[1] as usize], u);
                        let (dc, dp) = (camera.depth(c), camera.depth(p.lerp(q, t)));
                        if dc > dp + depth_eps {
                            continue;
                        }
                        splits.push(t);
                        // Crossing a contour in front into the side its covering face
                        // lies on: the edge goes behind that face, and stays behind the
                        // surface until the next split (the covered region ends only
                        // at a contour or where the edge pierces the surface). Crossing
                        // out of that side: the edge was behind the face up to here,
                        // so the piece before is hidden, for the same reason. A clean
                        // crossing only: inside both segments, not along them.
                        // (Not for a smooth contour: it lies up to a chord error
                        // behind the surface it was interpolated from.)
                        if let Some(cover) = s.cover.filter(|_| !smooth) {
                            let sd = s.b - s.a;
                            let (turn, side) = (sd.perp_dot(b - a), sd.perp_dot(cover - s.a));
                            // Clearly in front, not a face the edge touches.
                            let clean = dc < dp - cover_gap
                                && u_frac > 1e-3
                                && u_frac < 1.0 - 1e-3
                                && turn.abs() > 1e-3 * sd.length() * (b - a).length();
                            if clean && turn.signum() == side.signum() {
                                entering.push(t);
                            } else if clean {
                                leaving.push(t);
                            }
                        }
                    }
                }

                // 2. Piercings (view-independent, kept in the model), within the part
                // of the edge before the near plane.
                lines.with_piercings(cand.edge, |ts| {
                    splits.extend(ts.iter().filter(|&&t| t >= tl && t <= th));
                });

                splits.sort_unstable_by(f32::total_cmp);
                // An entering split decides the piece after it, a leaving split the
                // piece before it, only when no other split lies near it (the merge
                // below could move the piece's ends).
                let isolated = |t: f32| {
                    let k = splits.partition_point(|&x| x < t);
                    let near = 4.0 * SPLIT_EPS;
                    (k == 0 || t - splits[k - 1] > near)
                        && splits.get(k + 1).is_none_or(|&n| n - t > near)
                        && splits.get(k) == Some(&t)
                };
                entering.retain(|&t| isolated(t));
                leaving.retain(|&t| isolated(t));
                let mut pieces: Vec<Piece> = Vec::new();
                let (mut rays, mut proven, mut entered) = (0, 0, 0);
                let mut start = splits[0];
                let own = lines.own(cand.edge);
                // A piece this much shorter than a pixel in the image cannot be seen: it
                // takes its predecessor's answer instead of a ray of its own.
                let image_len = (b - a).length();
                let min_dt = MIN_PIECE_PX / image_len.max(1e-30) * (th - tl);
                for (k, &t) in splits[1..].iter().enumerate() {
                    if t - start <= SPLIT_EPS {
                        continue;
                    }
                    let last_split = k + 2 == splits.len();
                    if t - start < min_dt && !last_split {
                        if let Some(last) = pieces.last_mut() {
                            last.t1 = t;
                            start = t;
                            continue;
                        }
                    }
                    let mid = p.lerp(q, 0.5 * (start + t));
                    let visible = if entering.contains(&start) || leaving.contains(&t) {
                        entered += 1;
                        false
                    } else if occlusion
                        .is_some_and(|o| o.hides_point(camera.project(mid).0, camera.depth(mid)))
                    {
                        proven += 1;
                        false
                    } else {
                        rays += 1;
                        lines.is_visible(camera, &own, mid)
                    };
                    match pieces.last_mut() {
                        Some(last) if last.visible == visible => last.t1 = t,
                        _ => pieces.push(piece(start, t, visible)),
                    }
                    start = t;
                }
                if let Some(last) = pieces.last_mut() {
                    // Absorb a sliver left at the end by the epsilon merge.
                    last.t1 = th;
                }
                if !keep_hidden {
                    pieces.retain(|p| p.visible);
                }
                (pieces, rays, proven, entered)
            },
        )
        .collect();
    let rays = results.iter().map(|r| r.1).sum();
    let proven_hidden = results.iter().map(|r| r.2).sum();
    let entered_hidden = results.iter().map(|r| r.3).sum();
    let pieces = results.into_iter().flat_map(|r| r.0).collect();
    Visibility {
        pieces,
        rays,
        proven_hidden,
        entered_hidden,
    }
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

/// Where a→b meets segment c→d: a proper crossing, an end of c→d touching a→b
/// (T-junction), or the ends of an overlap when the two are collinear. Yields the fraction
/// along a→b and the fraction along c→d.
fn crossings(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> impl Iterator<Item = (f32, f32)> {
    let r = b - a;
    let s = d - c;
    let denom = r.perp_dot(s);
    let qp = c - a;
    let rr = r.length_squared();
    let scale = rr.sqrt() * s.length();
    let mut out = [(f32::NAN, f32::NAN); 2];
    if rr > 0.0 && denom.abs() > 1e-7 * scale {
        let t = qp.perp_dot(s) / denom;
        let u = qp.perp_dot(r) / denom;
        if (0.0..=1.0).contains(&u) && t > 0.0 && t < 1.0 {
            out[0] = (t, u);
        }
    } else if rr > 0.0 && qp.perp_dot(r).abs() <= 1e-6 * rr {
        // Collinear: split where the other segment's ends fall on this one.
        for (k, e) in [c, d].into_iter().enumerate() {
            let t = (e - a).dot(r) / rr;
            if t > 0.0 && t < 1.0 {
                out[k] = (t, k as f32);
            }
        }
    }
    out.into_iter().filter(|t| !t.0.is_nan())
}

/// A uniform grid over projected segments (compressed rows: `start[c]..start[c+1]`).
struct Grid {
    origin: Vec2,
    inv_cell: f32,
    nx: i32,
    ny: i32,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(segments: &[Segment]) -> Grid {
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for s in segments {
            lo = lo.min(s.a.min(s.b));
            hi = hi.max(s.a.max(s.b));
        }
        if segments.is_empty() {
            lo = Vec2::ZERO;
            hi = Vec2::ONE;
        }
        // Cell ≈ median segment length, with at most ~4 cells per segment overall.
        let mut lengths: Vec<f32> = segments.iter().map(|s| (s.b - s.a).length()).collect();
        let median = if lengths.is_empty() {
            1.0
        } else {
            let m = lengths.len() / 2;
            *lengths.select_nth_unstable_by(m, f32::total_cmp).1
        };
        let extent = (hi - lo).max(Vec2::splat(1e-3));
        let max_cells = (segments.len() as f32 * 4.0).max(16.0);
        let min_cell = (extent.x * extent.y / max_cells).sqrt();
        let cell = median.max(min_cell).max(1e-3);
        let nx = ((extent.x / cell).ceil() as i32).clamp(1, 1 << 14);
        let ny = ((extent.y / cell).ceil() as i32).clamp(1, 1 << 14);
        let mut grid = Grid {
            origin: lo,
            inv_cell: 1.0 / cell,
            nx,
            ny,
            start: vec![0; (nx * ny) as usize + 1],
            items: Vec::new(),
        };
        // Two passes: count, then fill.
        let mut counts = vec![0u32; (nx * ny) as usize + 1];
        for s in segments {
            grid.visit(s.a, s.b, |c| counts[c + 1] += 1);
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; *counts.last().unwrap() as usize];
        for (id, s) in segments.iter().enumerate() {
            grid.visit(s.a, s.b, |c| {
                items[fill[c] as usize] = id as u32;
                fill[c] += 1;
            });
        }
        grid.start = counts;
        grid.items = items;
        grid
    }

    fn cell(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Calls `f` for every cell the segment a→b passes through (a conservative
    /// supercover: column by column, the rows the segment spans there, padded a little).
    fn visit(&self, a: Vec2, b: Vec2, mut f: impl FnMut(usize)) {
        let pa = (a - self.origin) * self.inv_cell;
        let pb = (b - self.origin) * self.inv_cell;
        if !(pa.is_finite() && pb.is_finite()) {
            return;
        }
        let (p, q) = if pa.x <= pb.x { (pa, pb) } else { (pb, pa) };
        const PAD: f32 = 1e-3;
        let clampx = |x: f32| (x.floor() as i32).clamp(0, self.nx - 1);
        let clampy = |y: f32| (y.floor() as i32).clamp(0, self.ny - 1);
        let (cx0, cx1) = (clampx(p.x - PAD), clampx(q.x + PAD));
        let dx = q.x - p.x;
        for cx in cx0..=cx1 {
            let (y0, y1) = if dx <= 1e-6 {
                (p.y, q.y)
            } else {
                let xa = (cx as f32).max(p.x);
                let xb = ((cx + 1) as f32).min(q.x);
                let ya = p.y + (q.y - p.y) * ((xa - p.x) / dx);
                let yb = p.y + (q.y - p.y) * ((xb - p.x) / dx);
                (ya, yb)
            };
            let (ylo, yhi) = (y0.min(y1), y0.max(y1));
            for cy in clampy(ylo - PAD)..=clampy(yhi + PAD) {
                f((cy * self.nx + cx) as usize);
            }
        }
    }
}
