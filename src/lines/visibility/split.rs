//! The second step of a view's visibility: each candidate line split where its
//! visibility can change, into parts that each take one answer.
//!
//! In: a candidate line, the view's projected [`Contours`] and its occlusion buffer.
//! Out: its [`Split`]: the parts between the splits (where the image crosses a contour in
//! front, where the line pierces a triangle, the near plane), each marked hidden where a
//! shortcut proves it (the occlusion buffer, a crossing into a contour's covering face)
//! and carrying the change of quantitative invisibility from the part before; and per end,
//! whether it may share the answer of the lines it meets at its vertex.

use glam::{Vec2, Vec3, Vec4};

use super::grid::{crossings, Contours};
use super::pass::{clip_near, Pass, CLEAN_END_PX, MIN_PIECE_PX, SPLIT_EPS};
use super::segments::{perspective_t, Segment};
use crate::lines::classify::Candidate;
use crate::lines::ids::LineSource;
use crate::lines::occlusion::OcclusionBuffer;
use crate::lines::scene::TOUCH_REL;
use crate::mesh::adjacency::NO_FACE;

/// A piece before its visibility is known: `hidden` when a shortcut proved it so;
/// otherwise the ray from its point at `mid` decides, or that of a piece it joins.
#[derive(Clone, Copy, Debug)]
pub(super) struct Part {
    pub t0: f32,
    pub t1: f32,
    pub mid: f32,
    pub hidden: bool,
    /// How the quantitative invisibility at `mid` exceeds that at the previous part's
    /// `mid`: the sum of the changes at the splits between them, [`UNKNOWN`] when one
    /// of them is not a clean crossing of a contour in front (or for the first part).
    pub step: i8,
}

/// A change of quantitative invisibility that is not known.
pub(super) const UNKNOWN: i8 = i8::MIN;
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
pub(super) struct Split {
    /// Its index in the classification's candidates.
    pub candidate: u32,
    parts: Parts,
    /// Its end points (point ids; set where `open`).
    pub v: [u32; 2],
    /// Per end: may its piece share the answer of the pieces it meets there?
    pub joins: [bool; 2],
    /// Whether a part is left to decide, or an end may join: the candidate takes part
    /// in the joins and the rays.
    pub open: bool,
    pub proven: u16,
    pub entered: u16,
    /// Hidden whole because the occlusion buffer hides a BVH leaf holding one of its
    /// faces.
    pub culled: bool,
    /// Split where it crosses contours and pierces triangles (not hidden whole first).
    pub split: bool,
}

impl Split {
    pub fn parts(&self) -> &[Part] {
        match &self.parts {
            Parts::None => &[],
            Parts::One(p) => std::slice::from_ref(p),
            Parts::Many(v) => v,
        }
    }

    /// The whole part `[tl, th]` as one hidden piece (`proven`: by the occlusion buffer).
    fn hidden_whole(tl: f32, th: f32, proven: bool) -> Split {
        Split {
            parts: Parts::One(Part {
                t0: tl,
                t1: th,
                mid: 0.5 * (tl + th),
                hidden: true,
                step: UNKNOWN,
            }),
            proven: proven as u16,
            ..Split::default()
        }
    }
}

/// Per worker: contour ids near the edge, split parameters, the splits where the edge
/// enters and leaves a contour's covering face, and its parts.
#[derive(Default)]
pub(super) struct Scratch {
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

/// A candidate as the split sees it: its part in front of the near plane, `[tl, th]`,
/// and that part's image a→b (homogeneous `w` at the ends).
struct EdgeImage {
    /// End points (point ids) and positions.
    v: [u32; 2],
    p: Vec3,
    q: Vec3,
    tl: f32,
    th: f32,
    a: Vec2,
    b: Vec2,
    wa: f32,
    wb: f32,
    /// View depths at `tl` and `th`, and at the unclipped ends (for depths along the
    /// edge).
    depths: [f32; 2],
    d0: [f32; 2],
    image_len: f32,
    /// A smooth contour segment (it lies on faces that may be behind the surface near
    /// it in the image: no shortcut vouches for it).
    smooth: bool,
    /// Splits within these of an end (edge parameter) keep it from joining: the join
    /// tolerance, and the clean-crossing margin [`CLEAN_END_PX`].
    end_dt: f32,
    clean_dt: f32,
}

impl EdgeImage {
    /// Rules out joining at an end that split `t` lies within `dt` of.
    #[inline]
    fn near_end(&self, joins: &mut [bool; 2], t: f32, dt: f32) {
        if t <= self.tl + dt {
            joins[0] = false;
        }
        if t >= self.th - dt {
            joins[1] = false;
        }
    }
}

/// Splits candidate `cand` (see the module's documentation).
pub(super) fn split_candidate(
    pass: &Pass,
    contours: &Contours,
    scratch: &mut Scratch,
    cand: &Candidate,
) -> Split {
    let (lines, camera) = (pass.lines, pass.camera);
    let v = lines.ends(cand.edge);
    let (p, q) = (lines.point(v[0]), lines.point(v[1]));
    let source = lines.source(cand.edge);
    let smooth = matches!(source, LineSource::Smooth(_));
    let occlusion = pass.occlusion.as_ref().filter(|_| !smooth);
    let Some((tl, th)) = clip_near(camera, p, q, pass.tol.near) else {
        return Split::default();
    };
    if cand.self_hidden {
        return Split::hidden_whole(tl, th, false);
    }
    // In a BVH leaf the buffer hides whole, so hidden along its whole image: what the
    // segment test below would find, without the edge's image.
    if let (Some(o), LineSource::Edge(e)) = (occlusion, source) {
        let [f0, f1] = lines.scene.topology.edges[e as usize].faces;
        if o.hides_face(f0) || (f1 != NO_FACE && o.hides_face(f1)) {
            return Split {
                culled: true,
                ..Split::hidden_whole(tl, th, true)
            };
        }
    }
    let (pa, pb) = (p.lerp(q, tl), p.lerp(q, th));
    let (a, wa) = camera.project(pa);
    let (b, wb) = camera.project(pb);
    // Hidden along its whole image: no splits, no rays.
    if occlusion.is_some_and(|o| o.hides_segment(a, b, camera.depth(pa), camera.depth(pb), 0.0)) {
        return Split::hidden_whole(tl, th, true);
    }
    let image_len = (b - a).length();
    let px_dt = |px: f32| (4.0 * SPLIT_EPS).max(px / image_len.max(1e-30) * (th - tl));
    let join_tol = pass.tol.join_tol;
    let edge = EdgeImage {
        v,
        p,
        q,
        tl,
        th,
        a,
        b,
        wa,
        wb,
        depths: [camera.depth(pa), camera.depth(pb)],
        d0: [camera.depth(p), camera.depth(q)],
        image_len,
        smooth,
        end_dt: px_dt(join_tol),
        clean_dt: px_dt(CLEAN_END_PX.max(join_tol)),
    };
    let Scratch {
        ids,
        splits,
        entering,
        leaving,
        parts,
        seen,
        stamp,
    } = scratch;
    splits.clear();
    splits.push((tl, UNKNOWN));
    splits.push((th, UNKNOWN));
    entering.clear();
    leaving.clear();
    // Only a mesh edge's unclipped end can share its visibility with the
    // edges it meets there, and only when nothing happens right at it.
    let mut joins = [
        matches!(source, LineSource::Edge(_)) && tl == 0.0,
        matches!(source, LineSource::Edge(_)) && th == 1.0,
    ];
    let stamp = next_stamp(seen, stamp, contours.segments.len());
    near_contours(contours, &edge, join_tol, seen, stamp, ids);
    for &s_id in ids.iter() {
        let s = &contours.segments[s_id as usize];
        crossing_splits(pass, &edge, s, &mut joins, splits, entering, leaving);
    }
    piercing_splits(pass, cand.edge, &edge, &mut joins, splits);
    splits.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    keep_isolated(splits, entering, leaving);
    parts.clear();
    let (proven, entered) = make_parts(pass, occlusion, &edge, splits, entering, leaving, parts);
    let open = !parts.is_empty() && (joins[0] || joins[1] || parts.iter().any(|p| !p.hidden));
    Split {
        parts: match parts.as_slice() {
            [one] => Parts::One(*one),
            many => Parts::Many(many.into()),
        },
        v,
        joins,
        open,
        proven: proven.min(u16::MAX as usize) as u16,
        entered: entered.min(u16::MAX as usize) as u16,
        split: true,
        ..Split::default()
    }
}

/// The ids of the contour segments that may cross the edge's image or pass near its ends:
/// each segment in the (padded) cells once, and only if its box meets the edge's.
/// (Nothing of a contour whose box misses this edge's padded box can cross it or pass
/// near its ends.)
fn near_contours(
    contours: &Contours,
    edge: &EdgeImage,
    join_tol: f32,
    seen: &mut [u32],
    stamp: u32,
    ids: &mut Vec<u32>,
) {
    let (a, b) = (edge.a, edge.b);
    ids.clear();
    let (lo, hi) = (a.min(b) - join_tol, a.max(b) + join_tol);
    let apart = Vec4::new(lo.x, lo.y, -hi.x, -hi.y);
    // (Padded to find the contours near the ends as well.)
    contours.grid.visit_padded(a, b, join_tol, |cell| {
        for &id in contours.grid.cell(cell) {
            let last = &mut seen[id as usize];
            if *last != stamp {
                *last = stamp;
                if !contours.boxes[id as usize].cmplt(apart).any() {
                    ids.push(id);
                }
            }
        }
    });
}

/// Step 1: the splits where contour `s` crosses the edge's image in front of it, with the
/// change of quantitative invisibility each carries; the ends `s` passes right by stop
/// joining.
fn crossing_splits(
    pass: &Pass,
    edge: &EdgeImage,
    s: &Segment,
    joins: &mut [bool; 2],
    splits: &mut Vec<(f32, i8)>,
    entering: &mut Vec<f32>,
    leaving: &mut Vec<f32>,
) {
    let (camera, tol) = (pass.camera, &pass.tol);
    let (v, tl, th) = (edge.v, edge.tl, edge.th);
    // A contour that passes right by an end (not one of that vertex's
    // own edges), and not behind it, keeps the end from joining.
    for (k, end) in [edge.a, edge.b].into_iter().enumerate() {
        if joins[k] && !s.v.contains(&v[k]) && s.passes_near(end, tol.join_tol) {
            let behind = |t: f32| s.depth_at(t) > edge.depths[k] + tol.depth_eps;
            joins[k] = behind(s.tl) && behind(s.th);
        }
    }
    if s.v.contains(&v[0]) || s.v.contains(&v[1]) {
        return;
    }
    let [dp0, dq0] = edge.d0;
    for (s_frac, u_frac) in crossings(edge.a, edge.b, s.a, s.b) {
        // Perspective-correct: image fraction -> 3D fraction.
        let t = tl + perspective_t(camera, s_frac, edge.wa, edge.wb) * (th - tl);
        // Visibility only changes where the contour passes *in front of*
        // the edge: a contour behind it bounds nothing that covers it.
        let u = s.tl + perspective_t(camera, u_frac, s.wa, s.wb) * (s.th - s.tl);
        let (dc, dp) = (s.depth_at(u), dp0 + t * (dq0 - dp0));
        if dc > dp + tol.depth_eps {
            continue;
        }
        edge.near_end(joins, t, edge.end_dt);
        let delta = match covering_crossing(pass, edge, s, t, u_frac, dc, dp) {
            Some(true) => {
                entering.push(t);
                s.weight
            }
            Some(false) => {
                leaving.push(t);
                -s.weight
            }
            None => UNKNOWN,
        };
        splits.push((t, delta));
    }
}

/// Whether the edge, crossing contour `s` in front at `t` (fraction `u_frac` along the
/// contour, depths `dc` of the contour and `dp` of the edge there), enters the side the
/// contour's covering face lies on (`Some(true)`) or leaves it (`Some(false)`); `None`
/// unless the crossing is clean.
///
/// Entering, the edge goes behind that face, and stays behind the surface until the next
/// split (the covered region ends only at a contour or where the edge pierces the
/// surface). Leaving, the edge was behind the face up to here, so the piece before is
/// hidden, for the same reason. A clean crossing only: inside both segments, not along
/// them. (Not for a smooth contour: it lies up to a chord error behind the surface it was
/// interpolated from.)
fn covering_crossing(
    pass: &Pass,
    edge: &EdgeImage,
    s: &Segment,
    t: f32,
    u_frac: f32,
    dc: f32,
    dp: f32,
) -> Option<bool> {
    let cover = s.cover.filter(|_| !edge.smooth)?;
    let (a, b) = (edge.a, edge.b);
    let sd = s.b - s.a;
    let (turn, side) = (sd.perp_dot(b - a), sd.perp_dot(cover - s.a));
    // Clearly in front, not a face the edge touches.
    let clean = dc < dp - pass.tol.cover_gap
        && u_frac > 1e-3
        && u_frac < 1.0 - 1e-3
        && turn.abs() > 1e-3 * sd.length() * (b - a).length();
    // Only away from the ends of both (see [`CLEAN_END_PX`]).
    let s_len = sd.length();
    let clean = clean
        && t > edge.tl + edge.clean_dt
        && t < edge.th - edge.clean_dt
        && u_frac * s_len > CLEAN_END_PX
        && (1.0 - u_frac) * s_len > CLEAN_END_PX;
    clean.then(|| turn.signum() == side.signum())
}

/// Step 2: the splits where line `id` pierces a triangle (view-independent, kept in the
/// scene), within the part of the edge before the near plane. A mesh edge's list also
/// holds the triangles its ends touch, just beyond them; a triangle that touches an end,
/// or passes within [`TOUCH_REL`] of it, splits nothing there (the piece it would cut
/// off is far below a pixel).
fn piercing_splits(
    pass: &Pass,
    id: u32,
    edge: &EdgeImage,
    joins: &mut [bool; 2],
    splits: &mut Vec<(f32, i8)>,
) {
    let (tl, th) = (edge.tl, edge.th);
    let touch_dt = TOUCH_REL * pass.tol.diag / edge.p.distance(edge.q).max(1e-30);
    pass.lines.with_piercings(id, |ts| {
        for &t in ts {
            edge.near_end(joins, t, edge.end_dt.max(touch_dt));
        }
        let (lo, hi) = (tl.max(touch_dt), th.min(1.0 - touch_dt));
        splits.extend(
            ts.iter()
                .filter(|&&t| t > lo && t < hi)
                .map(|&t| (t, UNKNOWN)),
        );
    });
}

/// Keeps the entering and leaving splits that no other split lies near: an entering
/// split decides the piece after it, a leaving split the piece before it, only then (the
/// merge of close splits could move the piece's ends). `splits` is sorted.
fn keep_isolated(splits: &[(f32, i8)], entering: &mut Vec<f32>, leaving: &mut Vec<f32>) {
    let isolated = |t: f32| {
        let k = splits.partition_point(|x| x.0 < t);
        let near = 4.0 * SPLIT_EPS;
        (k == 0 || t - splits[k - 1].0 > near)
            && splits.get(k + 1).is_none_or(|n| n.0 - t > near)
            && splits.get(k).map(|x| x.0) == Some(t)
    };
    entering.retain(|&t| isolated(t));
    leaving.retain(|&t| isolated(t));
}

/// Adds `step`'s known change `d` of quantitative invisibility (see [`Part::step`]).
#[inline]
fn add_step(step: &mut i8, d: i8) {
    *step = match (*step, d) {
        (UNKNOWN, _) | (_, UNKNOWN) => UNKNOWN,
        (a, b) if (a as i16 + b as i16).abs() > MAX_STEP as i16 => UNKNOWN,
        (a, b) => a + b,
    }
}

/// The parts between the sorted `splits`, closer ones merged, each hidden where an
/// entering or leaving split or the occlusion buffer proves it. Returns how many the
/// buffer proved hidden and how many the crossings did.
fn make_parts(
    pass: &Pass,
    occlusion: Option<&OcclusionBuffer>,
    edge: &EdgeImage,
    splits: &[(f32, i8)],
    entering: &[f32],
    leaving: &[f32],
    parts: &mut Vec<Part>,
) -> (usize, usize) {
    let camera = pass.camera;
    let (mut proven, mut entered) = (0, 0);
    let mut start = splits[0].0;
    // The change of quantitative invisibility over the splits since the last
    // part's middle (see `Part::step`).
    let mut step = 0i8;
    // A piece this much shorter than a pixel in the image cannot be seen: it
    // takes its predecessor's answer instead of a ray of its own.
    let min_dt = MIN_PIECE_PX / edge.image_len.max(1e-30) * (edge.th - edge.tl);
    for (k, &(t, delta)) in splits[1..].iter().enumerate() {
        if t - start <= SPLIT_EPS {
            add_step(&mut step, delta);
            continue;
        }
        let last_split = k + 2 == splits.len();
        if t - start < min_dt && !last_split {
            if let Some(last) = parts.last_mut() {
                last.t1 = t;
                start = t;
                add_step(&mut step, delta);
                continue;
            }
        }
        let mid_t = 0.5 * (start + t);
        let mid = edge.p.lerp(edge.q, mid_t);
        let hidden = if entering.contains(&start) || leaving.contains(&t) {
            entered += 1;
            true
        } else if occlusion.is_some_and(|o| o.hides_point(camera.project(mid).0, camera.depth(mid)))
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
        add_step(&mut step, delta);
    }
    if let Some(last) = parts.last_mut() {
        // Absorb a sliver left at the end by the epsilon merge.
        last.t1 = edge.th;
    }
    (proven, entered)
}
