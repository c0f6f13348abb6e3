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

use glam::Vec3;
use rayon::prelude::*;

use crate::camera::Camera;
use crate::drawing::{LineKind, RayCauses};
use crate::lines::classify::Classification;
use crate::lines::ids::{Lines, Own};
use crate::lines::occlusion::{BufferWork, OcclusionBuffer};
use grid::Contours;
use links::End;
use pass::Pass;
use split::{Part, Scratch, Split, UNKNOWN};

pub use pass::{occlusion_buffer, Occlusion, VisibilityOptions, MIN_PIECE_PX};

// Where these lived before the ray test moved to the BVH.
#[doc(hidden)]
pub use crate::mesh::bvh::{intersect, RAY_BARY_EPS, RAY_OFFSET_REL};

mod fan;
mod grid;
mod links;
mod pass;
mod segments;
mod split;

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
    /// For a hidden piece, when [`VisibilityOptions::levels`] asks: how many front-facing
    /// surfaces lie in front of it (at least 1; Appel's count; at most the levels asked
    /// for plus one, which stands for "deeper"). 0 otherwise.
    pub level: u32,
}

/// The result of the visibility stage.
#[derive(Clone, Debug, Default)]
pub struct Visibility {
    /// Pieces, per edge in order of `t`, consecutive pieces of one edge differing in
    /// visibility.
    pub pieces: Vec<Piece>,
    /// Occlusion rays cast, by what for.
    pub rays: RayCauses,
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
    /// What the view's occlusion buffer cost to build (zeros without one).
    pub buffer: BufferWork,
    /// Hidden parts whose front-facing surfaces in front were counted for hidden-line
    /// levels (one ray walk each).
    pub level_walks: usize,
    /// Candidates split at their crossings and piercings (the others were hidden whole
    /// first: by the occlusion buffer, or with both faces turned away).
    pub candidates_split: usize,
    /// Parts decided by a count carried from the ray of another part of their web,
    /// without a ray of their own.
    pub counted: usize,
    /// Webs where a check of a counted group (one in 32, `rays.checks`) disagreed with
    /// the count (each then decided by its own rays): 0 when counting is sound.
    pub count_check_failed: usize,
}

/// What the splits of a view's candidates proved without a ray: parts hidden by the
/// occlusion buffer, parts entered hidden across a contour's covering face, and
/// candidates hidden whole by a BVH leaf the buffer hides.
#[derive(Default)]
struct SplitCounts {
    proven: usize,
    entered: usize,
    culled: usize,
    split: usize,
}

/// Splits and ray-tests every candidate of `cls`, seen through `camera`; `eye_outside`
/// as for [`occlusion_buffer`]. `prebuilt`: the view's occlusion buffer, where the caller
/// built it (with [`occlusion_buffer`]); otherwise it is built here as
/// `options.occlusion` says.
///
/// The steps, in order: the contours projected (`segments`), every candidate split
/// where its visibility can change (`split`), the parts that meet where nothing changes
/// joined (`links`), one ray per group or per web of counted groups, and the pieces.
pub fn resolve(
    lines: &Lines,
    camera: &Camera,
    cls: &Classification,
    eye_outside: &[bool],
    options: &VisibilityOptions,
    prebuilt: Option<OcclusionBuffer>,
) -> Visibility {
    let pass = Pass::new(lines, camera, cls, eye_outside, options, prebuilt);
    let contours = Contours::new(&pass);
    let (splits, counts) = pass.split_candidates(&contours);
    let (nodes, ends) = Nodes::new(&splits);
    let answers = pass.decide(&splits, &nodes, ends);
    let disagreements = if options.check {
        pass.disagreements(&splits, &nodes, &answers)
    } else {
        0
    };
    let (pieces, level_walks) = pass.pieces(&splits, &nodes, &answers);
    Visibility {
        pieces,
        level_walks,
        rays: answers.rays,
        shared_rays: answers.shared,
        proven_hidden: counts.proven,
        entered_hidden: counts.entered,
        candidates_split: counts.split,
        counted: answers.counted,
        count_check_failed: answers.check_failed,
        disagreements,
        buffer: pass
            .occlusion
            .as_ref()
            .map_or_else(BufferWork::default, |b| {
                let mut work = b.work();
                work.candidates_culled = counts.culled as u64;
                work
            }),
    }
}

impl Pass<'_> {
    /// Every candidate split ([`split::split_candidate`]); returns the splits the later
    /// steps read, with the counts of parts the occlusion buffer and the crossings proved
    /// hidden.
    ///
    /// Only the candidates that the later steps read keep their split: the open ones,
    /// and where hidden pieces are kept, every one with a part (on an assembly most
    /// candidates are neither, and a split per candidate would be most of the view's
    /// memory traffic). In candidate order, a chunk of candidates at a time.
    fn split_candidates(&self, contours: &Contours) -> (Vec<Split>, SplitCounts) {
        const CHUNK: usize = 1024;
        let keep_hidden = self.options.keep_hidden;
        let chunks: Vec<(Vec<Split>, SplitCounts)> = self
            .cls
            .candidates
            .par_chunks(CHUNK)
            .enumerate()
            .map_init(Scratch::default, |scratch: &mut Scratch, (i, chunk)| {
                let (mut kept, mut counts) = (Vec::new(), SplitCounts::default());
                for (j, cand) in chunk.iter().enumerate() {
                    let mut s = split::split_candidate(self, contours, scratch, cand);
                    counts.proven += s.proven as usize;
                    counts.entered += s.entered as usize;
                    counts.culled += s.culled as usize;
                    counts.split += s.split as usize;
                    if s.open || (keep_hidden && !s.parts().is_empty()) {
                        s.candidate = (i * CHUNK + j) as u32;
                        kept.push(s);
                    }
                }
                (kept, counts)
            })
            .collect();
        let mut counts = SplitCounts::default();
        let mut splits: Vec<Split> = Vec::with_capacity(chunks.iter().map(|c| c.0.len()).sum());
        for (kept, c) in chunks {
            splits.extend(kept);
            counts.proven += c.proven;
            counts.entered += c.entered;
            counts.culled += c.culled;
            counts.split += c.split;
        }
        (splits, counts)
    }

    /// The answer of every node: its group's, decided by one ray per group that no
    /// shortcut decided, or by one counting ray per web of groups linked by known
    /// changes of quantitative invisibility.
    ///
    /// Counts carry across splits and vertices only where the automatic choice built no
    /// occlusion buffer ([`Occlusion::Off`] is the plain reference; and with the buffer,
    /// a contour it proved hidden splits nothing, so the counts would miss its change
    /// where an edge passes behind it).
    fn decide(&self, splits: &[Split], nodes: &Nodes, ends: Vec<End>) -> links::Answers {
        let shared_rays = self.options.shared_rays;
        let hidden: Vec<bool> = (0..nodes.len())
            .map(|k| nodes.part(splits, k).1.hidden)
            .collect();
        let counted =
            shared_rays && self.options.occlusion == Occlusion::Auto && self.occlusion.is_none();
        let (pairs, vertex_steps) = if shared_rays {
            links::joins(self.lines, self.camera, ends, counted)
        } else {
            Default::default()
        };
        let groups = links::Groups::new(hidden, pairs);
        let mut steps = vertex_steps;
        if counted {
            steps.extend((0..nodes.len()).filter_map(|k| {
                let (i, part) = nodes.part(splits, k);
                (k > nodes.first[i] && part.step != UNKNOWN).then(|| (k, k - 1, part.step))
            }));
        }
        let view = view_hash(self.camera);
        groups.resolve_counted(
            &steps,
            |k| {
                let (i, _) = nodes.part(splits, k);
                let edge = self.cls.candidates[splits[i].candidate as usize].edge;
                let part = k - nodes.first[i];
                mix(view ^ ((edge as u64) << 20) ^ part as u64).is_multiple_of(COUNT_CHECK_EVERY)
            },
            |k| {
                let (own, p) = self.at_mid(splits, nodes, k);
                self.lines.clearly_seen(self.camera, &own, p)
            },
            |k| {
                let (own, p) = self.at_mid(splits, nodes, k);
                self.lines.is_visible(self.camera, &own, p)
            },
        )
    }

    /// What node `k`'s ray ignores, and the point it starts from.
    fn at_mid(&self, splits: &[Split], nodes: &Nodes, k: u32) -> (Own, Vec3) {
        let (i, part) = nodes.part(splits, k);
        let edge = self.cls.candidates[splits[i].candidate as usize].edge;
        let (p, q) = self.lines.points(edge);
        (self.lines.own(edge), p.lerp(q, part.mid))
    }

    /// Checking: the nodes whose answer differs from their own ray where their own count
    /// is clear-cut.
    fn disagreements(&self, splits: &[Split], nodes: &Nodes, answers: &links::Answers) -> usize {
        (0..nodes.len())
            .into_par_iter()
            .filter(|&k| {
                let (own, p) = self.at_mid(splits, nodes, k);
                let answer = answers.visible(k);
                answer != self.lines.is_visible(self.camera, &own, p)
                    && self.lines.clearly_seen(self.camera, &own, p).is_some()
            })
            .count()
    }

    /// The pieces, consecutive ones of an edge merged where their answers (and, with
    /// levels, their counts of surfaces in front) agree. (Only the open candidates can
    /// have a visible piece; without hidden pieces, every split kept is open.)
    ///
    /// Returns the pieces and the number of hidden parts whose levels were counted.
    ///
    /// Each hidden part is counted along its own ray. (Carrying a count from the part
    /// before across a clean crossing of a contour in front, ±1 for a silhouette and ±1
    /// or 0 for a boundary, was tried: on LEGO models, where parts touch and faces
    /// coincide, a few tenths of a percent of the carried counts differed from their own
    /// rays, and from a brute-force count.)
    fn pieces(
        &self,
        splits: &[Split],
        nodes: &Nodes,
        answers: &links::Answers,
    ) -> (Vec<Piece>, usize) {
        let keep_hidden = self.options.keep_hidden;
        // Every part as a piece, with its split and the parameter its ray starts from.
        let mut parts: Vec<(Piece, usize, f32)> = Vec::new();
        for (i, s) in splits.iter().enumerate() {
            let open = nodes.first[i] != u32::MAX;
            if !open && !keep_hidden {
                continue;
            }
            let cand = &self.cls.candidates[s.candidate as usize];
            for (k, part) in s.parts().iter().enumerate() {
                let piece = Piece {
                    edge: cand.edge,
                    kind: cand.kind,
                    t0: part.t0,
                    t1: part.t1,
                    visible: open && answers.visible(nodes.first[i] + k as u32),
                    level: 0,
                };
                parts.push((piece, i, part.mid));
            }
        }
        let mut level_walks = 0;
        if self.options.levels > 0 && keep_hidden {
            let limit = self.options.levels + 1;
            level_walks = parts.iter().filter(|(p, ..)| !p.visible).count();
            parts
                .par_iter_mut()
                .filter(|(p, ..)| !p.visible)
                .for_each(|(p, _, mid)| {
                    let (a, b) = self.lines.points(p.edge);
                    let own = self.lines.own(p.edge);
                    let at = a.lerp(b, *mid);
                    p.level = self
                        .lines
                        .front_surfaces(self.camera, &own, at, limit)
                        .max(1);
                });
        }
        let mut pieces: Vec<Piece> = Vec::with_capacity(parts.len());
        let mut last_split = usize::MAX;
        for (p, split, _) in parts {
            match pieces.last_mut() {
                Some(last)
                    if split == last_split
                        && last.visible == p.visible
                        && last.level == p.level =>
                {
                    last.t1 = p.t1
                }
                _ => pieces.push(p),
            }
            last_split = split;
        }
        if !keep_hidden {
            pieces.retain(|p| p.visible);
        }
        (pieces, level_walks)
    }
}

/// One counted answer in this many is also checked against its own ray (see
/// [`links::Groups::resolve_counted`]); a hash of the edge, the part and the view picks
/// which, so the same view draws the same, whatever the thread timing.
const COUNT_CHECK_EVERY: u64 = 32;

/// The bits of the camera's eye and axes, mixed.
fn view_hash(camera: &Camera) -> u64 {
    [camera.eye, camera.forward, camera.right]
        .iter()
        .flat_map(|v| v.to_array())
        .fold(0, |h, x| mix(h ^ x.to_bits() as u64))
}

/// SplitMix64's finaliser: every bit of `x` moves every bit of the result.
fn mix(mut x: u64) -> u64 {
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The parts still to decide, as the nodes the joins and rays work on: the parts of
/// every open split, in order. (Not the many an occlusion buffer proves hidden whole.)
struct Nodes {
    /// Per split: the node of its first part (`u32::MAX` where it is not open).
    first: Vec<u32>,
    /// Per node: its split.
    owner: Vec<u32>,
}

impl Nodes {
    /// The nodes of `splits`, and the ends of the open splits that may join the pieces
    /// they meet at their vertex.
    fn new(splits: &[Split]) -> (Nodes, Vec<End>) {
        let mut first = vec![u32::MAX; splits.len()];
        let mut owner: Vec<u32> = Vec::new();
        let mut ends: Vec<End> = Vec::new();
        for (i, s) in splits.iter().enumerate().filter(|(_, s)| s.open) {
            let (parts, v) = (s.parts(), s.v);
            let base = owner.len() as u32;
            first[i] = base;
            owner.extend(std::iter::repeat_n(i as u32, parts.len()));
            let last = parts.len() - 1;
            for (k, node, along) in [
                (0, base, parts[0].mid),
                (1, base + last as u32, 1.0 - parts[last].mid),
            ] {
                if s.joins[k] {
                    ends.push(End {
                        vertex: v[k],
                        other: v[1 - k],
                        part: node,
                        along,
                    });
                }
            }
        }
        (Nodes { first, owner }, ends)
    }

    fn len(&self) -> u32 {
        self.owner.len() as u32
    }

    /// Node `k`'s split (its index) and part.
    #[inline]
    fn part<'s>(&self, splits: &'s [Split], k: u32) -> (usize, &'s Part) {
        let i = self.owner[k as usize] as usize;
        (i, &splits[i].parts()[(k - self.first[i]) as usize])
    }
}
