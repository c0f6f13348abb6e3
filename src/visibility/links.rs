//! Pieces that share one answer. Two candidate edges that meet at a vertex are seen or
//! hidden alike right beside it, unless something happens at the vertex itself: a
//! contour passes through its image, a triangle touches it, or a face around it folds
//! over one of the edges in the image (a cusp of the silhouette). Where none of that can
//! be, the piece of each edge that ends there joins one group, and one ray (or one
//! shortcut) decides the whole group: a chain of edges with no split along it costs one
//! ray instead of one per edge. The split pass ([`super::resolve`]) rules out the ends
//! with a contour or a split of their own nearby; [`joins`] tests the faces around the
//! vertex.
//!
//! Beyond that, Appel's quantitative-invisibility walk: where the faces around a vertex
//! cover its edges by clear-cut counts, or an edge crosses a contour cleanly, the count
//! of faces in front changes by a known amount, and [`Groups::resolve_counted`] carries
//! one counting ray's answer across the whole web of groups so linked, with every
//! doubtful count or disagreement left to the groups' own rays.

use glam::Vec3;
use rayon::prelude::*;

use super::End;
use crate::camera::Camera;
use crate::model::Lines;

/// Faces seen this close to edge-on (cosine) make a vertex doubtful.
const EDGE_ON: f32 = 1e-4;
/// Relative margin of the tests in [`fan_clear`]: an edge's image within about a
/// thousandth of a radian of a face's side counts as covered.
const MARGIN: f32 = 1e-3;

/// The pairs of parts to join: per vertex where two or more candidate ends meet, the
/// ends whose edge no face around the vertex covers. And, for the counts of
/// [`Groups::resolve_counted`], the steps between the other ends there whose covering
/// faces are clear-cut: `(part, reference part, change)`, the change being how many
/// more faces of the fan cover the part's edge beside the vertex than the reference's.
pub(super) fn joins(
    lines: &Lines,
    camera: &Camera,
    mut ends: Vec<End>,
    with_steps: bool,
) -> (Vec<(u32, u32)>, Vec<(u32, u32, i8)>) {
    ends.par_sort_unstable_by_key(|e| (e.vertex, e.part));
    let model = lines.model;
    let (positions, triangles) = (&model.mesh.positions, &model.topology.triangles);
    let faces = model.vertex_faces();
    let per_vertex: Vec<(Vec<(u32, u32)>, Vec<(u32, u32, i8)>)> = ends
        .par_chunk_by(|a, b| a.vertex == b.vertex)
        .filter(|ends| ends.len() > 1)
        .map(|ends| {
            let v = ends[0].vertex;
            let pv = positions[v as usize];
            let fan = faces.of(v);
            let cover = |e: &End| fan_cover(positions, triangles, camera, fan, v, pv, e.other);
            let (mut pairs, mut steps) = (Vec::new(), Vec::new());
            let (mut head, mut reference) = (None, None);
            for e in ends {
                let c = cover(e);
                if c == Some(0) {
                    match head {
                        None => head = Some(e.part),
                        Some(h) => pairs.push((h, e.part)),
                    }
                }
                match (c, reference) {
                    (Some(c), None) if with_steps => reference = Some((e.part, c)),
                    (Some(c), Some((r, rc))) if !(c == 0 && rc == 0) => {
                        steps.push((e.part, r, (c as i64 - rc as i64).clamp(-100, 100) as i8))
                    }
                    _ => {}
                }
            }
            (pairs, steps)
        })
        .collect();
    let mut pairs = Vec::new();
    let mut steps = Vec::new();
    for (p, s) in per_vertex {
        pairs.extend(p);
        steps.extend(s);
    }
    (pairs, steps)
}

/// Whether no face around vertex `v` other than the edge `v → w`'s own can hide that
/// edge right beside `pv` ([`fan_cover`] finds none, and no doubt).
#[cfg(test)]
fn fan_clear(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    camera: &Camera,
    fan: &[u32],
    v: u32,
    pv: Vec3,
    w: u32,
) -> bool {
    fan_cover(positions, triangles, camera, fan, v, pv, w) == Some(0)
}

/// How many faces around vertex `v` (at `pv`, its faces `fan`), other than the edge's
/// own, hide the edge `v → w` right beside `pv`; `None` when one of them is in doubt.
/// The ray toward the eye from `pv + δ·(pw − pv)`, for small δ, meets the plane of face
/// (v, a, b) at `pv + δ·g`, with `g = d + λ·r` (`d` the edge's direction, `r` toward
/// the eye, `λ = −n·d / n·r`); it hits the face when `λ > 0` (the plane is in front)
/// and `g` lies inside the face's corner at `v` (`g = α·(a − v) + β·(b − v)` with
/// `α, β > 0`). Doubtful: faces seen edge-on, an edge along the view ray or in a face's
/// plane (λ near 0), `g` on the corner's sides. The edge's own faces are those with `w`
/// as a vertex.
fn fan_cover(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    camera: &Camera,
    fan: &[u32],
    v: u32,
    pv: Vec3,
    w: u32,
) -> Option<u32> {
    let d = (positions[w as usize] - pv).normalize_or_zero();
    let r = camera.toward_eye(pv).0;
    if d == Vec3::ZERO || d.dot(r).abs() > 1.0 - 1e-6 {
        return None;
    }
    let mut covering = 0;
    for &f in fan {
        let t = triangles[f as usize];
        let i = (t[1] == v) as usize + 2 * (t[2] == v) as usize;
        let (a, b) = (t[(i + 1) % 3], t[(i + 2) % 3]);
        if a == w || b == w {
            continue;
        }
        let (ea, eb) = (positions[a as usize] - pv, positions[b as usize] - pv);
        let n = ea.cross(eb);
        let nn = n.length_squared();
        if nn == 0.0 {
            // No ray ever hits a face without area.
            continue;
        }
        let nh = n / nn.sqrt();
        let (nr, nd) = (nh.dot(r), nh.dot(d));
        if nr.abs() < EDGE_ON {
            return None;
        }
        let lambda = -nd / nr;
        if lambda < -MARGIN {
            // The face's plane lies behind the edge there.
            continue;
        }
        let g = d + lambda * r;
        let gl = g.length();
        if gl < 1e-6 {
            return None;
        }
        let alpha = g.cross(eb).dot(n) / nn * ea.length() / gl;
        let beta = ea.cross(g).dot(n) / nn * eb.length() / gl;
        if alpha < -MARGIN || beta < -MARGIN {
            // Beside the face's corner.
            continue;
        }
        if lambda <= MARGIN || alpha <= MARGIN || beta <= MARGIN {
            return None;
        }
        covering += 1;
    }
    Some(covering)
}

/// Parts in groups (a union–find whose roots are each group's smallest part), with
/// whether a shortcut proved some part of the group hidden.
pub(super) struct Groups {
    root: Vec<u32>,
    group_hidden: Vec<bool>,
    /// Parts no shortcut decided.
    undecided: usize,
}

/// Every part's answer.
pub(super) struct Answers {
    visible: Vec<bool>,
    /// Rays cast: one per group no shortcut decided.
    pub rays: usize,
    /// Parts decided by another part's ray or shortcut.
    pub shared: usize,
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
        fn find(root: &mut [u32], mut k: u32) -> u32 {
            while root[k as usize] != k {
                let up = root[root[k as usize] as usize];
                root[k as usize] = up;
                k = up;
            }
            k
        }
        for (a, b) in pairs {
            let (ra, rb) = (find(&mut root, a), find(&mut root, b));
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            root[hi as usize] = lo;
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
        Groups {
            root,
            group_hidden,
            undecided: hidden.iter().filter(|&&h| !h).count(),
        }
    }

    /// Casts `ray(part)` for each group's smallest part where no shortcut decided the
    /// group, and hands every part its group's answer.
    pub fn resolve(&self, ray: impl Fn(u32) -> bool + Sync) -> Answers {
        let n = self.root.len();
        let asks = |k: usize| self.root[k] == k as u32 && !self.group_hidden[k];
        let seen: Vec<bool> = (0..n)
            .into_par_iter()
            .with_min_len(64)
            .map(|k| asks(k) && ray(k as u32))
            .collect();
        let rays = (0..n).filter(|&k| asks(k)).count();
        let visible = self.root.iter().map(|&r| seen[r as usize]).collect();
        Answers {
            visible,
            rays,
            shared: self.undecided - rays,
        }
    }
}

impl Groups {
    /// [`Groups::resolve`], with quantitative invisibility (QI: how many faces lie
    /// between a part and the eye) carried across the splits whose change is known:
    /// `steps` holds `(part, previous part, change)`, QI(part) = QI(previous) + change.
    /// Groups linked by steps form a component; one counting ray (`count`, `None` when
    /// in doubt) at one of its groups gives every group its QI, seen exactly when 0. A
    /// component whose count is in doubt, or whose steps disagree (two paths giving one
    /// group different counts, a count below 0, a group a shortcut proved hidden given
    /// 0), falls back to one `ray` per group.
    pub fn resolve_counted(
        &self,
        steps: &[(u32, u32, i8)],
        count: impl Fn(u32) -> Option<u32> + Sync,
        ray: impl Fn(u32) -> bool + Sync,
    ) -> Answers {
        if steps.is_empty() {
            return self.resolve(ray);
        }
        let n = self.root.len();
        let links: Vec<(u32, u32, i8)> = steps
            .iter()
            .map(|&(a, b, d)| (self.root[a as usize], self.root[b as usize], d))
            .collect();
        // Components of the groups (each named by its smallest group).
        let mut comp: Vec<u32> = (0..n as u32).collect();
        fn find(comp: &mut [u32], mut k: u32) -> u32 {
            while comp[k as usize] != k {
                let up = comp[comp[k as usize] as usize];
                comp[k as usize] = up;
                k = up;
            }
            k
        }
        for &(a, b, _) in &links {
            let (ra, rb) = (find(&mut comp, a), find(&mut comp, b));
            comp[ra.max(rb) as usize] = ra.min(rb);
        }
        for k in 0..n {
            comp[k] = comp[comp[k] as usize];
        }
        // Per component: its seed (the first group a ray must decide), and whether it
        // links more than one group.
        let is_group = |k: usize| self.root[k] == k as u32;
        let asks = |k: usize| is_group(k) && !self.group_hidden[k];
        let mut seed = vec![u32::MAX; n];
        let mut linked = vec![false; n];
        for &(a, b, _) in &links {
            if a != b {
                linked[comp[a as usize] as usize] = true;
            }
        }
        for k in (0..n).filter(|&k| asks(k)) {
            let c = comp[k] as usize;
            if seed[c] == u32::MAX {
                seed[c] = k as u32;
            }
        }
        // 1. A counting ray per linked component's seed, a plain ray per lone group.
        #[derive(Clone, Copy)]
        enum First {
            None,
            Seen(bool),
            Count(Option<u32>),
        }
        let first: Vec<First> = (0..n)
            .into_par_iter()
            .with_min_len(64)
            .map(|k| {
                let c = comp[k] as usize;
                if !asks(k) {
                    First::None
                } else if !linked[c] {
                    First::Seen(ray(k as u32))
                } else if seed[c] == k as u32 {
                    First::Count(count(k as u32))
                } else {
                    First::None
                }
            })
            .collect();
        // 2. The counts carried along the steps, component by component.
        let adjacent = crate::csr::Csr::build(n, |emit| {
            for (i, &(a, b, _)) in links.iter().enumerate() {
                emit(a as usize, i as u32);
                emit(b as usize, i as u32);
            }
        });
        let mut qi = vec![u32::MAX; n];
        let mut sound = vec![true; n];
        let mut stack = Vec::new();
        for (k, f) in first.iter().enumerate() {
            let First::Count(counted) = *f else { continue };
            let c = comp[k] as usize;
            let Some(q) = counted else {
                sound[c] = false;
                continue;
            };
            qi[k] = q;
            stack.push(k as u32);
            while let Some(g) = stack.pop() {
                for &i in adjacent.row(g as usize) {
                    let (a, b, d) = links[i as usize];
                    // QI(a) = QI(b) + d.
                    let (other, want) = if a == g {
                        (b, qi[g as usize] as i64 - d as i64)
                    } else {
                        (a, qi[g as usize] as i64 + d as i64)
                    };
                    let known = qi[other as usize];
                    if want < 0
                        || (want == 0 && self.group_hidden[other as usize])
                        || (known != u32::MAX && known as i64 != want)
                    {
                        sound[c] = false;
                    } else if known == u32::MAX {
                        qi[other as usize] = want as u32;
                        stack.push(other);
                    }
                }
                if !sound[c] {
                    break;
                }
            }
            stack.clear();
        }
        // 3. Every other group: its carried count, or its own ray where there is none.
        let seen: Vec<(bool, bool)> = (0..n)
            .into_par_iter()
            .with_min_len(64)
            .map(|k| {
                let c = comp[k] as usize;
                match first[k] {
                    First::Seen(s) => (s, true),
                    First::Count(Some(q)) => (q == 0, true),
                    First::Count(None) => (ray(k as u32), true),
                    First::None if !asks(k) => (false, false),
                    First::None if sound[c] && qi[k] != u32::MAX => (qi[k] == 0, false),
                    First::None => (ray(k as u32), true),
                }
            })
            .collect();
        let rays = seen.iter().filter(|s| s.1).count()
            + first
                .iter()
                .filter(|f| matches!(f, First::Count(None)))
                .count();
        let visible = self.root.iter().map(|&r| seen[r as usize].0).collect();
        Answers {
            visible,
            rays,
            shared: self.undecided - rays.min(self.undecided),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adjacency::VertexFaces;
    use crate::camera::{CameraOptions, ViewPreset};
    use glam::DVec3;
    use std::sync::Mutex;

    /// Seen from the top (+y toward the eye), orthographic or perspective, the edge
    /// from the origin to (1, 0, 0) amid a flat fan in y = 0, with one more face through
    /// the origin above it (covering it) or below it (not).
    fn clear_with(extra_y: f32, perspective: bool) -> bool {
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Z,
            -Vec3::X,
            -Vec3::Z,
            Vec3::new(1.0, extra_y, -1.0),
            Vec3::new(1.0, extra_y, 1.0),
        ];
        let mut triangles = vec![[0, 1, 4], [0, 2, 1], [0, 3, 2], [0, 4, 3]];
        if extra_y != 0.0 {
            triangles.push([0, 5, 6]);
        }
        let camera = crate::Camera::new(
            &CameraOptions {
                view: ViewPreset::Top,
                perspective_fov_deg: perspective.then_some(40.0),
                ..Default::default()
            },
            &positions,
            DVec3::ZERO,
            4.0,
        )
        .unwrap();
        let faces = VertexFaces::new(&triangles, positions.len());
        fan_clear(
            &positions,
            &triangles,
            &camera,
            faces.of(0),
            0,
            Vec3::ZERO,
            1,
        )
    }

    #[test]
    fn a_face_over_the_edge_beside_its_vertex_covers_it() {
        for perspective in [false, true] {
            assert!(clear_with(0.0, perspective), "flat fan");
            assert!(!clear_with(1.0, perspective), "a face above the edge");
            assert!(clear_with(-1.0, perspective), "a face below the edge");
        }
    }

    #[test]
    fn a_group_takes_one_ray_or_its_shortcut() {
        // Parts 0–1–2 joined, 3–4 joined with 3 known hidden, 5 alone.
        let hidden = vec![false, false, false, true, false, false];
        let groups = Groups::new(hidden, vec![(1, 2), (0, 1), (4, 3)]);
        let asked = std::sync::Mutex::new(Vec::new());
        let answers = groups.resolve(|k| {
            asked.lock().unwrap().push(k);
            k == 0
        });
        let mut asked = asked.into_inner().unwrap();
        asked.sort();
        assert_eq!(asked, [0, 5]);
        assert_eq!((answers.rays, answers.shared), (2, 3));
        let seen: Vec<bool> = (0..6).map(|k| answers.visible(k)).collect();
        assert_eq!(seen, [true, true, true, false, false, false]);
    }

    /// One counting ray decides every group its count reaches through the steps;
    /// where steps disagree, or the count is in doubt, each group casts its own ray.
    #[test]
    fn a_count_carries_across_steps_unless_they_disagree() {
        // Parts 0–1 joined; 2, 3, 5 alone; 4 known hidden. Steps: QI(2) = QI(1) + 2,
        // QI(3) = QI(2) − 2, QI(4) = QI(3) + 1; 5 is linked to nothing.
        let hidden = vec![false, false, false, false, true, false];
        let groups = Groups::new(hidden, vec![(0, 1)]);
        let steps = [(2, 1, 2), (3, 2, -2), (4, 3, 1)];
        let run = |steps: &[(u32, u32, i8)], count: Option<u32>| {
            let (counted, rayed) = (Mutex::new(Vec::new()), Mutex::new(Vec::new()));
            let answers = groups.resolve_counted(
                steps,
                |k| {
                    counted.lock().unwrap().push(k);
                    count
                },
                |k| {
                    rayed.lock().unwrap().push(k);
                    k == 3 || k == 5
                },
            );
            let seen: Vec<bool> = (0..6).map(|k| answers.visible(k)).collect();
            let mut rayed = rayed.into_inner().unwrap();
            rayed.sort();
            (seen, counted.into_inner().unwrap(), rayed, answers.rays)
        };
        // Counted 0 at group 0: 2 is behind two faces, 3 in front again.
        let (seen, counted, rayed, rays) = run(&steps, Some(0));
        assert_eq!(seen, [true, true, false, true, false, true]);
        assert_eq!((counted, rayed, rays), (vec![0], vec![5], 2));
        // Counted 1 at group 0: 3 would be behind one face, 2 behind three.
        let (seen, ..) = run(&steps, Some(1));
        assert_eq!(seen, [false, false, false, false, false, true]);
        // A step that contradicts the others (QI(3) = QI(0) + 1): every group its own ray.
        let bad = [(2, 1, 2), (3, 2, -2), (4, 3, 1), (3, 0, 1)];
        let (seen, _, rayed, rays) = run(&bad, Some(0));
        assert_eq!(rayed, [2, 3, 5]);
        assert_eq!(rays, 4);
        assert_eq!(seen, [true, true, false, true, false, true]);
        // 4 proven hidden but counted 0: the steps cannot be right.
        let (_, _, rayed, _) = run(&[(4, 1, 0)], Some(0));
        assert_eq!(rayed, [2, 3, 5]);
        // The count in doubt: rays for all, the seed's too.
        let (seen, _, rayed, rays) = run(&steps, None);
        assert_eq!(rayed, [0, 2, 3, 5]);
        assert_eq!(rays, 5);
        assert_eq!(seen, [false, false, false, true, false, true]);
    }
}
