//! Pieces that share one answer. Two candidate edges that meet at a vertex are seen or
//! hidden alike right beside it, unless something happens at the vertex itself: a
//! contour passes through its image, a triangle touches it, or a face around it folds
//! over one of the edges in the image (a cusp of the silhouette). Where none of that can
//! be, the piece of each edge that ends there joins one group, and one clear-cut ray (or
//! one shortcut) decides the whole group: a chain of edges with no split along it costs
//! one ray instead of one per edge. The split pass ([`super::split`]) rules out the ends
//! with a contour or a split of their own nearby; [`joins`] tests the faces around the
//! vertex ([`super::fan`]).
//!
//! Beyond that, Appel's quantitative-invisibility walk: where the faces around a vertex
//! cover its edges by clear-cut counts, or an edge crosses a contour cleanly, the count
//! of faces in front changes by a known amount, and [`Groups::resolve_counted`] decides
//! the whole web of groups so linked with one ray, at the groups with the fewest faces in
//! front, every disagreement or doubtful ray left to the groups' own rays.

use rayon::prelude::*;

use super::fan::{Cover, Fan, Ring, FAN_GAP_OFFSETS};
use crate::camera::Camera;
use crate::drawing::RayCauses;
use crate::lines::ids::Lines;
use crate::mesh::bvh::RAY_OFFSET_REL;

/// The end of a candidate edge at a vertex, with the part that ends there.
#[derive(Clone, Copy, Debug)]
pub(super) struct End {
    pub vertex: u32,
    pub other: u32,
    pub part: u32,
    /// Where the part's ray starts: this fraction of the edge from `vertex`.
    pub along: f32,
}

/// `(part, previous part, change)`: the quantitative invisibility of `part` is that of
/// `previous part` plus `change` (see [`Groups::resolve_counted`]).
pub(super) type Step = (u32, u32, i8);

/// The pairs of parts to join: per vertex where two or more candidate ends meet, the
/// ends whose edge no face around the vertex covers. And, for the counts of
/// [`Groups::resolve_counted`], the steps between the other ends there whose covering
/// faces are clear-cut: `(part, reference part, change)`, the change being how many
/// more faces of the fan cover the part's edge beside the vertex than the reference's.
///
/// A count is kept only where it agrees with the part's own ray: where that ray starts
/// (the part's middle), the surface the covering faces belong to must still lie
/// [`FAN_GAP_OFFSETS`] ray offsets in front, either the covering face itself (whose
/// plane gives the gap exactly) or, failing that, a face around the vertex or its
/// neighbours ([`Ring::hides`]). A sheet that covers the edge only within the rays'
/// offset is one that ray cannot see. (On the dragon, a scan folded over itself by a
/// thousandth of a unit along edges a few thousandths long, counts hid silhouette edges
/// that their own rays see: four in the iso view, ten in the view from one side.)
pub(super) fn joins(
    lines: &Lines,
    camera: &Camera,
    mut ends: Vec<End>,
    with_steps: bool,
) -> (Vec<(u32, u32)>, Vec<Step>) {
    // (By vertex, then part: `ends` come in order of their parts.)
    crate::util::csr::sort_by_u32_key(&mut ends, |e| e.vertex);
    let scene = lines.scene;
    let positions = &scene.mesh.positions;
    let faces = scene.vertex_faces();
    let offset = RAY_OFFSET_REL * scene.mesh.diagonal as f32;
    ends.par_chunk_by(|a, b| a.vertex == b.vertex)
        .filter(|ends| ends.len() > 1)
        .fold(
            || (Vec::new(), Vec::new(), Vec::new()),
            |(mut pairs, mut steps, mut fan), ends| {
                let v = ends[0].vertex;
                let pv = positions[v as usize];
                let r = camera.toward_eye(pv).0;
                Fan::around(&mut fan, positions, faces.of(v), pv, r);
                let (mut head, mut reference) = (None, None);
                for e in ends {
                    let pw = positions[e.other as usize];
                    let reach = e.along * pv.distance(pw);
                    let gap = FAN_GAP_OFFSETS * offset;
                    let c = match Fan::cover(&mut fan, pv, r, (pw, e.other), reach, gap) {
                        Cover::Clear(c) => Some(c),
                        Cover::Doubt => None,
                        // (A count that is not 0 joins nothing: without steps, no
                        // need to confirm it.)
                        Cover::Confirm(c) if !with_steps => Some(c),
                        Cover::Confirm(c) => {
                            let at = pv.lerp(pw, e.along);
                            let ring = Ring {
                                faces,
                                positions,
                                v,
                                w: e.other,
                            };
                            ring.hides(camera, at, gap).then_some(c)
                        }
                    };
                    if c == Some(0) {
                        match head {
                            None => head = Some(e.part),
                            Some(h) => pairs.push((h, e.part)),
                        }
                    }
                    match (c, reference) {
                        (Some(c), None) if with_steps => reference = Some((e.part, c)),
                        (Some(c), Some((r, rc))) if !(c == 0 && rc == 0) => {
                            let d = (c as i64 - rc as i64).clamp(-100, 100) as i8;
                            steps.push((e.part, r, d))
                        }
                        _ => {}
                    }
                }
                (pairs, steps, fan)
            },
        )
        .map(|(pairs, steps, _)| (pairs, steps))
        .reduce(
            || (Vec::new(), Vec::new()),
            |(mut p, mut s), (p2, s2)| {
                p.extend(p2);
                s.extend(s2);
                (p, s)
            },
        )
}

/// Parts in groups (a union–find whose roots are each group's smallest part), with
/// whether a shortcut proved some part of the group hidden.
pub(super) struct Groups {
    root: Vec<u32>,
    group_hidden: Vec<bool>,
    /// Per group (at its root): how many parts it has.
    size: Vec<u32>,
    /// Parts no shortcut decided.
    undecided: usize,
}

/// Every part's answer.
pub(super) struct Answers {
    visible: Vec<bool>,
    /// Rays cast, by what for: one per group or web no shortcut decided, and more
    /// where those were in doubt or checked.
    pub rays: RayCauses,
    /// Parts decided by another part's ray or shortcut.
    pub shared: usize,
    /// Parts decided by a count carried across the steps of their web from another
    /// group's ray (or from a group proven hidden), not by their own group's.
    pub counted: usize,
    /// Webs where a check of a counted group (`rays.checks`, a sample, see
    /// [`Groups::resolve_counted`]) disagreed with the count (each then decided group
    /// by group): 0 when counting is sound.
    pub check_failed: usize,
}

impl Answers {
    #[inline]
    pub fn visible(&self, part: u32) -> bool {
        self.visible[part as usize]
    }
}

impl Groups {
    pub fn new(hidden: Vec<bool>, pairs: Vec<(u32, u32)>) -> Groups {
        let mut root: Vec<u32> = (0..hidden.len() as u32).collect();
        for (a, b) in pairs {
            crate::util::union_find::union(&mut root, a, b);
        }
        // Every part's parent is smaller than it: in increasing order, the parent's
        // root is final by the time the part is reached.
        for k in 0..root.len() {
            root[k] = root[root[k] as usize];
        }
        let mut group_hidden = vec![false; hidden.len()];
        for (k, &h) in hidden.iter().enumerate() {
            if h {
                group_hidden[root[k] as usize] = true;
            }
        }
        let mut size = vec![0; hidden.len()];
        for &r in &root {
            size[r as usize] += 1;
        }
        Groups {
            root,
            group_hidden,
            size,
            undecided: hidden.iter().filter(|&&h| !h).count(),
        }
    }

    /// The first answer of group `k` (its root): a group of one part takes its part's
    /// `ray`; a larger one the `clear` ray of its root, `None` when that ray is in
    /// doubt, and then every part casts its own (the pieces are seen or hidden alike by
    /// the faces that are clearly there, but a ray that grazes a face, or passes within
    /// the rays' offset of one, may answer either way: each piece its own ray then gives
    /// what one ray per piece gives).
    fn first_answer(
        &self,
        k: u32,
        clear: impl Fn(u32) -> Option<bool>,
        ray: impl Fn(u32) -> bool,
    ) -> Option<bool> {
        if self.size[k as usize] == 1 {
            Some(ray(k))
        } else {
            clear(k)
        }
    }

    /// Every part's answer: its group's `seen`, or its own `ray` where its group is
    /// `split` (both per root). Returns the answers and the rays cast for the split
    /// groups.
    fn answers(
        &self,
        seen: &[bool],
        split: &[bool],
        ray: impl Fn(u32) -> bool + Sync,
    ) -> (Vec<bool>, usize) {
        let own: Vec<u32> = (0..self.root.len() as u32)
            .filter(|&k| split[self.root[k as usize] as usize])
            .collect();
        let answered: Vec<bool> = own.par_iter().with_min_len(64).map(|&k| ray(k)).collect();
        let mut visible: Vec<bool> = self.root.iter().map(|&r| seen[r as usize]).collect();
        for (&k, &a) in own.iter().zip(&answered) {
            visible[k as usize] = a;
        }
        (visible, own.len())
    }

    /// Decides each group that no shortcut decided by its smallest part (see
    /// [`Groups::first_answer`]), and hands every part its group's answer.
    pub fn resolve(
        &self,
        clear: impl Fn(u32) -> Option<bool> + Sync,
        ray: impl Fn(u32) -> bool + Sync,
    ) -> Answers {
        let n = self.root.len();
        let asks = |k: usize| self.root[k] == k as u32 && !self.group_hidden[k];
        let first: Vec<Option<bool>> = (0..n)
            .into_par_iter()
            .with_min_len(64)
            .map(|k| match asks(k) {
                true => self.first_answer(k as u32, &clear, &ray),
                false => Some(false),
            })
            .collect();
        let seen: Vec<bool> = first.iter().map(|&a| a == Some(true)).collect();
        let split: Vec<bool> = first.iter().map(Option::is_none).collect();
        let (visible, own) = self.answers(&seen, &split, ray);
        let rays = RayCauses {
            groups: (0..n).filter(|&k| asks(k)).count(),
            parts: own,
            ..RayCauses::default()
        };
        Answers {
            visible,
            rays,
            shared: self.undecided.saturating_sub(rays.total()),
            counted: 0,
            check_failed: 0,
        }
    }

    /// [`Groups::resolve`], with quantitative invisibility (QI: how many faces lie
    /// between a part and the eye) carried across the splits and vertices where its
    /// change is known: `steps` holds `(part, previous part, change)`, QI(part) =
    /// QI(previous) + change. Groups linked by steps form a component, and the steps
    /// give each group its QI relative to the component's least. Only the groups at
    /// that least level can be seen, and only if nothing lies in front of them: one
    /// `clear` ray at one of them (`Some(true)` nothing in front, `Some(false)` a face
    /// clearly in front, `None` in doubt) decides the whole component, and a group at
    /// that level that a shortcut proved hidden decides it with no ray at all. A
    /// component whose steps disagree (two paths giving a group different levels), or
    /// whose ray is in doubt, falls back to deciding each group as [`Groups::resolve`]
    /// decides it, as is every group in no component.
    ///
    /// The counted groups that `sampled` picks are checked against their own clear ray;
    /// a component where one disagrees is decided group by group too (and counted in
    /// [`Answers::check_failed`]).
    pub fn resolve_counted(
        &self,
        steps: &[Step],
        sampled: impl Fn(u32) -> bool,
        clear: impl Fn(u32) -> Option<bool> + Sync,
        ray: impl Fn(u32) -> bool + Sync,
    ) -> Answers {
        if steps.is_empty() {
            return self.resolve(clear, ray);
        }
        let n = self.root.len();
        let is_group = |k: usize| self.root[k] == k as u32;
        let asks = |k: usize| is_group(k) && !self.group_hidden[k];
        // 1. The webs.
        let Webs {
            level,
            members,
            components,
        } = self.webs(steps);

        // 2. One clear ray per component that needs one, the first answer of each lone
        // group (in one parallel pass).
        let lone: Vec<u32> = (0..n)
            .filter(|&k| asks(k) && level[k] == NONE_LEVEL)
            .map(|k| k as u32)
            .collect();
        let asked: Vec<(u32, bool)> = components
            .iter()
            .filter_map(|c| match c.2 {
                Decide::Ray(seed, _) => Some((seed, true)),
                _ => None,
            })
            .chain(lone.iter().map(|&k| (k, false)))
            .collect();
        let answered: Vec<Option<bool>> = asked
            .par_iter()
            .with_min_len(64)
            .map(|&(k, component)| {
                if component {
                    clear(k)
                } else {
                    self.first_answer(k, &clear, &ray)
                }
            })
            .collect();
        let (mut seen, mut split) = (vec![false; n], vec![false; n]);
        for (&(k, component), &a) in asked.iter().zip(&answered) {
            if !component {
                seen[k as usize] = a == Some(true);
                split[k as usize] = a.is_none();
            }
        }
        // 3. The components: their least level seen or not, or every group on its own.
        let mut own_rays: Vec<u32> = Vec::new();
        let mut answers = answered.iter();
        // Per group: decided by its web's count.
        let mut counted = vec![false; n];
        for &(start, end, decide) in &components {
            let group = &members[start..end];
            match decide {
                Decide::Hidden => {
                    for &h in group.iter().filter(|&&h| asks(h as usize)) {
                        counted[h as usize] = true;
                    }
                }
                Decide::Ray(seed, least) => match answers.next().unwrap() {
                    Some(nothing_in_front) => {
                        for &h in group.iter().filter(|&&h| asks(h as usize) && h != seed) {
                            counted[h as usize] = true;
                        }
                        if *nothing_in_front {
                            for &h in group.iter().filter(|&&h| level[h as usize] == least) {
                                seen[h as usize] = true;
                            }
                        }
                    }
                    None => {
                        for &h in group.iter().filter(|&&h| asks(h as usize)) {
                            if h == seed && self.size[h as usize] > 1 {
                                // (Its clear ray is the one in doubt.)
                                split[h as usize] = true;
                            } else {
                                own_rays.push(h);
                            }
                        }
                    }
                },
                Decide::OwnRays => own_rays.extend(group.iter().filter(|&&h| asks(h as usize))),
            }
        }
        // 4. The sample of the counted answers.
        let (checked, failed) =
            self.check_sample(&components, &members, &counted, &seen, sampled, &clear);
        for &c in &failed {
            let (start, end, _) = components[c];
            for &h in &members[start..end] {
                if counted[h as usize] {
                    counted[h as usize] = false;
                    own_rays.push(h);
                }
            }
        }
        let own: Vec<Option<bool>> = own_rays
            .par_iter()
            .with_min_len(64)
            .map(|&k| self.first_answer(k, &clear, &ray))
            .collect();
        for (&k, &a) in own_rays.iter().zip(&own) {
            seen[k as usize] = a == Some(true);
            split[k as usize] = a.is_none();
        }
        let (visible, parts) = self.answers(&seen, &split, ray);
        let webs = asked.iter().filter(|a| a.1).count();
        let rays = RayCauses {
            webs,
            groups: asked.len() - webs,
            checks: checked,
            fallbacks: own_rays.len(),
            parts,
        };
        Answers {
            visible,
            rays,
            shared: self.undecided.saturating_sub(rays.total()),
            counted: self.root.iter().filter(|&&r| counted[r as usize]).count(),
            check_failed: failed.len(),
        }
    }

    /// The counted groups `sampled` picks, each checked against its own `clear` ray:
    /// how many were checked, and the components (indices of `components`) where one
    /// answered otherwise than its count (`seen`). A check in doubt says nothing.
    fn check_sample(
        &self,
        components: &[(usize, usize, Decide)],
        members: &[u32],
        counted: &[bool],
        seen: &[bool],
        sampled: impl Fn(u32) -> bool,
        clear: impl Fn(u32) -> Option<bool> + Sync,
    ) -> (usize, Vec<usize>) {
        let checks: Vec<(usize, u32)> = components
            .iter()
            .enumerate()
            .flat_map(|(c, &(start, end, _))| {
                members[start..end]
                    .iter()
                    .filter(|&&h| counted[h as usize] && sampled(h))
                    .map(move |&h| (c, h))
            })
            .collect();
        let wrong: Vec<bool> = checks
            .par_iter()
            .with_min_len(16)
            .map(|&(_, h)| clear(h).is_some_and(|s| s != seen[h as usize]))
            .collect();
        let mut failed: Vec<usize> = checks
            .iter()
            .zip(&wrong)
            .filter(|(_, &w)| w)
            .map(|(&(c, _), _)| c)
            .collect();
        failed.dedup();
        (checks.len(), failed)
    }

    /// The components of groups that `steps` link (see [`Groups::resolve_counted`]):
    /// each group's level relative to its component's first group, and how each
    /// component is decided.
    fn webs(&self, steps: &[Step]) -> Webs {
        let n = self.root.len();
        let links: Vec<Step> = steps
            .iter()
            .map(|&(a, b, d)| (self.root[a as usize], self.root[b as usize], d))
            .collect();
        let adjacent = crate::util::csr::Csr::build(n, |emit| {
            for (i, &(a, b, _)) in links.iter().enumerate() {
                emit(a as usize, i as u32);
                emit(b as usize, i as u32);
            }
        });
        let is_group = |k: usize| self.root[k] == k as u32;
        // Per component (walked from its smallest group): each group's level, and
        // whether the steps agree.
        let mut level = vec![NONE_LEVEL; n];
        // Per component: its groups (a run of `members`), and how it is decided.
        let mut members: Vec<u32> = Vec::new();
        let mut components: Vec<(usize, usize, Decide)> = Vec::new();
        let mut stack = Vec::new();
        for g in 0..n {
            if !is_group(g) || level[g] != NONE_LEVEL || adjacent.row(g).is_empty() {
                continue;
            }
            let start = members.len();
            let mut sound = true;
            level[g] = 0;
            stack.push(g as u32);
            while let Some(h) = stack.pop() {
                members.push(h);
                for &i in adjacent.row(h as usize) {
                    let (a, b, d) = links[i as usize];
                    // QI(a) = QI(b) + d.
                    let (other, want) = if a == h {
                        (b, level[h as usize] - d as i32)
                    } else {
                        (a, level[h as usize] + d as i32)
                    };
                    let known = level[other as usize];
                    if known == NONE_LEVEL {
                        level[other as usize] = want;
                        stack.push(other);
                    } else if known != want {
                        sound = false;
                    }
                }
            }
            let group = &members[start..];
            let decide = if !sound {
                Decide::OwnRays
            } else {
                let least = group.iter().map(|&h| level[h as usize]).min().unwrap();
                let mut at_least = group.iter().filter(|&&h| level[h as usize] == least);
                if at_least.clone().any(|&h| self.group_hidden[h as usize]) {
                    // Proven hidden at the least level: every group is.
                    Decide::Hidden
                } else {
                    Decide::Ray(*at_least.next().unwrap(), least)
                }
            };
            components.push((start, members.len(), decide));
        }
        Webs {
            level,
            members,
            components,
        }
    }
}

/// A group's level where it is in no component.
const NONE_LEVEL: i32 = i32::MIN;

/// The components of linked groups: per group its level ([`NONE_LEVEL`] outside them);
/// per component its run of `members` and how it is decided.
struct Webs {
    level: Vec<i32>,
    members: Vec<u32>,
    components: Vec<(usize, usize, Decide)>,
}

/// How a component of linked groups is decided.
#[derive(Clone, Copy)]
enum Decide {
    /// A group at the least level is proven hidden: all are.
    Hidden,
    /// One clear ray at this group, at this least level.
    Ray(u32, i32),
    /// The steps disagree: each group's own ray.
    OwnRays,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// A counted answer that its own ray contradicts (a sample picks it) undoes the
    /// counts of its whole web: every group there is decided on its own, and the web is
    /// counted as failed.
    #[test]
    fn a_sampled_check_that_disagrees_undoes_its_web() {
        // 0, 1, 2 and 3 alone; steps (wrongly) QI(1) = QI(0), QI(2) = QI(1); 3 apart.
        // The truth: 0 and 1 seen, 2 hidden.
        let groups = Groups::new(vec![false; 4], vec![]);
        let steps = [(1, 0, 0), (2, 1, 0)];
        let truth = |k: u32| k != 2;
        let run = |sample: u32| {
            let answers =
                groups.resolve_counted(&steps, |k| k == sample, |k| Some(truth(k)), truth);
            let seen: Vec<bool> = (0..4).map(|k| answers.visible(k)).collect();
            (
                seen,
                answers.rays.checks,
                answers.check_failed,
                answers.counted,
            )
        };
        // The sample at 1 agrees: 2 keeps its (wrong) count.
        assert_eq!(run(1), (vec![true, true, true, true], 1, 0, 2));
        // At 2 it disagrees: 1 and 2 their own rays.
        assert_eq!(run(2), (vec![true, true, false, true], 1, 1, 0));
    }

    /// A group of several parts takes the clear ray of its smallest; where that ray is in
    /// doubt, every part of it casts its own. A group of one casts its plain ray.
    #[test]
    fn a_group_takes_one_ray_or_its_shortcut() {
        // Parts 0–1–2 joined, 3–4 joined with 3 known hidden, 5 alone.
        let hidden = vec![false, false, false, true, false, false];
        let groups = Groups::new(hidden, vec![(1, 2), (0, 1), (4, 3)]);
        let run = |clear: Option<bool>| {
            let (cleared, rayed) = (Mutex::new(Vec::new()), Mutex::new(Vec::new()));
            let answers = groups.resolve(
                |k| {
                    cleared.lock().unwrap().push(k);
                    clear
                },
                |k| {
                    rayed.lock().unwrap().push(k);
                    k == 1 || k == 5
                },
            );
            let mut rayed = rayed.into_inner().unwrap();
            rayed.sort();
            let seen: Vec<bool> = (0..6).map(|k| answers.visible(k)).collect();
            (cleared.into_inner().unwrap(), rayed, seen, answers.rays)
        };
        let (cleared, rayed, seen, rays) = run(Some(true));
        assert_eq!((cleared, rayed, rays.total()), (vec![0], vec![5], 2));
        assert_eq!((rays.groups, rays.parts), (2, 0));
        assert_eq!(seen, [true, true, true, false, false, true]);
        let (_, _, seen, _) = run(Some(false));
        assert_eq!(seen, [false, false, false, false, false, true]);
        // In doubt: 0, 1 and 2 each their own ray.
        let (cleared, rayed, seen, rays) = run(None);
        assert_eq!(
            (cleared, rayed, rays.total()),
            (vec![0], vec![0, 1, 2, 5], 5)
        );
        assert_eq!((rays.groups, rays.parts), (2, 3));
        assert_eq!(seen, [false, true, false, false, false, true]);
    }

    /// One ray at the least level decides every group its steps reach; where the
    /// steps disagree, or that ray is in doubt, each group is decided on its own.
    #[test]
    fn a_count_carries_across_steps_unless_they_disagree() {
        // Parts 0–1 joined; 2, 3, 5 alone; 4 known hidden. Steps: QI(2) = QI(1) + 2,
        // QI(3) = QI(2) − 2, QI(4) = QI(3) + 1; 5 is linked to nothing. Levels: 0 and
        // 3 at 0, 4 at 1, 2 at 2.
        let hidden = vec![false, false, false, false, true, false];
        let groups = Groups::new(hidden, vec![(0, 1)]);
        let steps = [(2, 1, 2), (3, 2, -2), (4, 3, 1)];
        let run = |steps: &[(u32, u32, i8)], clear: Option<bool>| {
            let (cleared, rayed) = (Mutex::new(Vec::new()), Mutex::new(Vec::new()));
            let answers = groups.resolve_counted(
                steps,
                |_| false,
                |k| {
                    cleared.lock().unwrap().push(k);
                    clear
                },
                |k| {
                    rayed.lock().unwrap().push(k);
                    k == 3 || k == 5
                },
            );
            let seen: Vec<bool> = (0..6).map(|k| answers.visible(k)).collect();
            let mut rayed = rayed.into_inner().unwrap();
            rayed.sort();
            (seen, cleared.into_inner().unwrap(), rayed, answers.rays)
        };
        // Nothing in front of group 0: 3 is seen too, 2 and 4 behind faces.
        let (seen, cleared, rayed, rays) = run(&steps, Some(true));
        assert_eq!(seen, [true, true, false, true, false, true]);
        assert_eq!((cleared, rayed, rays.total()), (vec![0], vec![5], 2));
        // (The web's ray at 0, and 5's own: a group in no web.)
        assert_eq!((rays.webs, rays.groups), (1, 1));
        // A face in front of group 0: all four hidden.
        let (seen, ..) = run(&steps, Some(false));
        assert_eq!(seen, [false, false, false, false, false, true]);
        // A step that contradicts the others (QI(3) = QI(0) + 1): every group on its
        // own, 0–1 by the clear ray of 0.
        let bad = [(2, 1, 2), (3, 2, -2), (4, 3, 1), (3, 0, 1)];
        let (seen, cleared, rayed, rays) = run(&bad, Some(true));
        assert_eq!((cleared, rayed, rays.total()), (vec![0], vec![2, 3, 5], 4));
        // (0, 2 and 3 fall back to their own rays; 5 is in no web.)
        assert_eq!((rays.webs, rays.groups, rays.fallbacks), (0, 1, 3));
        assert_eq!(seen, [true, true, false, true, false, true]);
        // 4 proven hidden at group 0's level: 0 (and 1) are hidden too, with no ray.
        let (seen, cleared, rayed, _) = run(&[(4, 1, 0)], Some(true));
        assert!(cleared.is_empty());
        assert_eq!(rayed, [2, 3, 5]);
        assert_eq!(seen, [false, false, false, true, false, true]);
        // The clear ray in doubt: every group its own ray, each part of the seed's.
        let (seen, cleared, rayed, rays) = run(&steps, None);
        assert_eq!(
            (cleared, rayed, rays.total()),
            (vec![0], vec![0, 1, 2, 3, 5], 6)
        );
        // (The web's ray in doubt: 0 and 1 each their own, 2 and 3 on their own.)
        assert_eq!(
            rays,
            RayCauses {
                webs: 1,
                groups: 1,
                checks: 0,
                fallbacks: 2,
                parts: 2
            }
        );
        assert_eq!(seen, [false, false, false, true, false, true]);
    }
}
