//! Pieces that share one answer. Two candidate edges that meet at a vertex are seen or
//! hidden alike right beside it, unless something happens at the vertex itself: a
//! contour passes through its image, a triangle touches it, or a face around it folds
//! over one of the edges in the image (a cusp of the silhouette). Where none of that can
//! be, the piece of each edge that ends there joins one group, and one ray (or one
//! shortcut) decides the whole group: a chain of edges with no split along it costs one
//! ray instead of one per edge. This is Appel's quantitative-invisibility walk reduced
//! to what the rays answer (seen or not), with every doubtful vertex left to its own
//! rays. The split pass ([`super::resolve`]) rules out the ends with a contour or a
//! split of their own nearby; [`joins`] tests the faces around the vertex.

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
/// ends whose edge no face around the vertex covers.
pub(super) fn joins(lines: &Lines, camera: &Camera, mut ends: Vec<End>) -> Vec<(u32, u32)> {
    ends.par_sort_unstable_by_key(|e| (e.vertex, e.part));
    let model = lines.model;
    let (positions, triangles) = (&model.mesh.positions, &model.topology.triangles);
    let faces = model.vertex_faces();
    ends.par_chunk_by(|a, b| a.vertex == b.vertex)
        .filter(|ends| ends.len() > 1)
        .flat_map_iter(|ends| {
            let v = ends[0].vertex;
            let pv = positions[v as usize];
            let fan = faces.of(v);
            let mut open = ends
                .iter()
                .filter(move |e| fan_clear(positions, triangles, camera, fan, v, pv, e.other))
                .map(|e| e.part);
            let head = open.next();
            open.map(move |p| (head.unwrap(), p))
        })
        .collect()
}

/// Whether no face around vertex `v` (at `pv`, its faces `fan`), other than the
/// edge's own, can hide the edge `v → w` right beside `pv`: the ray toward the eye from
/// `pv + δ·(pw − pv)`, for small δ, meets the plane of face (v, a, b) at `pv + δ·g`,
/// with `g = d + λ·r` (`d` the edge's direction, `r` toward the eye,
/// `λ = −n·d / n·r`); it hits the face when `λ > 0` (the plane is in front) and `g`
/// lies inside the face's corner at `v` (`g = α·(a − v) + β·(b − v)` with `α, β > 0`).
/// Doubtful cases (faces seen edge-on, an edge in a face's plane, `g` on the corner's
/// sides) count as covering. The edge's own faces are those with `w` as a vertex.
fn fan_clear(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    camera: &Camera,
    fan: &[u32],
    v: u32,
    pv: Vec3,
    w: u32,
) -> bool {
    let d = (positions[w as usize] - pv).normalize_or_zero();
    let r = camera.toward_eye(pv).0;
    if d == Vec3::ZERO || d.dot(r).abs() > 1.0 - 1e-6 {
        return false;
    }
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
            return false;
        }
        let lambda = -nd / nr;
        if lambda < -MARGIN {
            // The face's plane lies behind the edge there.
            continue;
        }
        let g = d + lambda * r;
        let gl = g.length();
        if gl < 1e-6 {
            return false;
        }
        let alpha = g.cross(eb).dot(n) / nn * ea.length() / gl;
        let beta = ea.cross(g).dot(n) / nn * eb.length() / gl;
        if alpha < -MARGIN || beta < -MARGIN {
            // Beside the face's corner.
            continue;
        }
        return false;
    }
    true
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adjacency::VertexFaces;
    use crate::camera::{CameraOptions, ViewPreset};
    use glam::DVec3;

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
}
