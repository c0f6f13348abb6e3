//! What the faces around a vertex say about the candidate edges that end there
//! ([`Fan::cover`]): how many of them hide each edge right beside the vertex, by a
//! clear-cut count, and whether they still do where the edge's piece casts its ray
//! from ([`Ring::hides`] where the covering face itself ends before). The joins and
//! counts of [`super::links`] are made of these.

use glam::Vec3;

use crate::camera::Camera;
use crate::mesh::adjacency::VertexFaces;

/// Faces seen this close to edge-on (cosine) make a vertex doubtful.
const EDGE_ON: f32 = 1e-4;
/// Relative margin of the tests in [`Fan::cover`]: an edge's image within about a
/// thousandth of a radian of a face's side counts as covered.
const MARGIN: f32 = 1e-3;
/// A face of a vertex's fan counts as covering an edge only where it lies at least this
/// many ray offsets ([`RAY_OFFSET_REL`](crate::mesh::bvh::RAY_OFFSET_REL)) in front of
/// the point the edge's piece casts its ray from: nearer, that ray would not see it.
pub(super) const FAN_GAP_OFFSETS: f32 = 2.0;

/// A face around a vertex `v`, (v, a, b), as [`Fan::cover`] tests it: its unit normal
/// and the normal's component toward the eye, and the dual vectors that give a
/// direction's coordinates along its sides (`s_a = g·ua`, `s_b = g·ub` for
/// `g = s_a·(a − v) + s_b·(b − v)`), with the sides' lengths.
#[derive(Clone, Copy)]
pub(super) struct Fan {
    a: u32,
    b: u32,
    normal: Vec3,
    toward_eye: f32,
    /// The sides `a − v`, `b − v`, their cross product and its squared length: what
    /// the duals are made of, the first time an edge needs them.
    sides: [Vec3; 3],
    nn: f32,
    duals: Option<Duals>,
}

/// See [`Fan`].
#[derive(Clone, Copy)]
struct Duals {
    ua: Vec3,
    ub: Vec3,
    lengths: [f32; 2],
}

impl Fan {
    /// The faces of `fan` around a vertex at `pv` (each as its corner's other two
    /// vertices, the eye along `r`) that have an area.
    pub(super) fn around(
        out: &mut Vec<Fan>,
        positions: &[Vec3],
        fan: &[[u32; 2]],
        pv: Vec3,
        r: Vec3,
    ) {
        out.clear();
        for &[a, b] in fan {
            let (ea, eb) = (positions[a as usize] - pv, positions[b as usize] - pv);
            let n = ea.cross(eb);
            let nn = n.length_squared();
            if nn == 0.0 {
                // No ray ever hits a face without area.
                continue;
            }
            let normal = n / nn.sqrt();
            out.push(Fan {
                a,
                b,
                normal,
                toward_eye: normal.dot(r),
                sides: [ea, eb, n],
                nn,
                duals: None,
            });
        }
    }

    /// How many faces around vertex `v` (at `pv`; its faces as [`Fan::around`] found
    /// them), other than the edge's own, hide the edge `v → w` (to `pw`) right beside
    /// `pv`, and whether each still does, by at least `gap`, at `reach` along the edge
    /// (where the ray that decides the edge's piece starts).
    ///
    /// The ray toward the eye from `pv + δ·d` (`d` the edge's direction) meets the plane
    /// of face (v, a, b) at `pv + δ·g`, `δ·λ` in front, with `g = d + λ·r` (`r` toward
    /// the eye, `λ = −n·d / n·r`); it hits the face when `λ > 0` (the plane is in front)
    /// and `δ·g` lies inside the face (`g = s_a·(a − v) + s_b·(b − v)` with `s_a, s_b >
    /// 0`, and `δ·(s_a + s_b) < 1`). Doubtful: faces seen edge-on, an edge along the view
    /// ray or in a face's plane (λ near 0), `g` on the corner's sides. To confirm: a face
    /// that covers the edge beside `pv` but not as far as `reach` (beyond it, the surface
    /// may bend back toward the edge) or by less than `gap` there. The edge's own faces
    /// are those with `w` as a vertex.
    pub(super) fn cover(
        fan: &mut [Fan],
        pv: Vec3,
        r: Vec3,
        (pw, w): (Vec3, u32),
        reach: f32,
        gap: f32,
    ) -> Cover {
        let d = (pw - pv).normalize_or_zero();
        if d == Vec3::ZERO || d.dot(r).abs() > 1.0 - 1e-6 {
            return Cover::Doubt;
        }
        let (mut covering, mut confirm) = (0, false);
        for face in fan.iter_mut() {
            if face.a == w || face.b == w {
                continue;
            }
            let nr = face.toward_eye;
            if nr.abs() < EDGE_ON {
                return Cover::Doubt;
            }
            let lambda = -face.normal.dot(d) / nr;
            if lambda < -MARGIN {
                // The face's plane lies behind the edge there.
                continue;
            }
            let g = d + lambda * r;
            let gl = g.length();
            if gl < 1e-6 {
                return Cover::Doubt;
            }
            let duals = *face.duals.get_or_insert_with(|| {
                let [ea, eb, n] = face.sides;
                Duals {
                    ua: eb.cross(n) / face.nn,
                    ub: n.cross(ea) / face.nn,
                    lengths: [ea.length(), eb.length()],
                }
            });
            let (sa, sb) = (g.dot(duals.ua), g.dot(duals.ub));
            // The angles (about) between `g` and the corner's sides.
            let (alpha, beta) = (sa * duals.lengths[0] / gl, sb * duals.lengths[1] / gl);
            if alpha < -MARGIN || beta < -MARGIN {
                // Beside the face's corner.
                continue;
            }
            if lambda <= MARGIN || alpha <= MARGIN || beta <= MARGIN {
                return Cover::Doubt;
            }
            // Not this face, `gap` in front, where the piece's ray starts.
            confirm |= lambda * reach < gap || reach * (sa + sb) > 1.0 - MARGIN;
            covering += 1;
        }
        if confirm {
            Cover::Confirm(covering)
        } else {
            Cover::Clear(covering)
        }
    }
}

/// What [`Fan::cover`] finds.
pub(super) enum Cover {
    /// This many faces cover the edge, as far as the piece's ray.
    Clear(u32),
    /// This many cover it beside the vertex, but not all of them as far as the piece's
    /// ray, or by less than the gap there: counted only if [`Ring::hides`] finds the
    /// ray blocked.
    Confirm(u32),
    Doubt,
}

/// The faces around vertex `v` and around its neighbours, without those of the edge
/// `v → w`: the surface a face of `v`'s fan that covers the edge beside `v` runs on
/// into along it.
pub(super) struct Ring<'a> {
    pub faces: &'a VertexFaces,
    pub positions: &'a [Vec3],
    pub v: u32,
    pub w: u32,
}

impl Ring<'_> {
    /// Whether the ray toward the eye from `at` clearly meets one of the ring's faces
    /// at least `gap` away (inside it, not by its sides): a face the ray of the piece
    /// that starts there meets too.
    pub(super) fn hides(&self, camera: &Camera, at: Vec3, gap: f32) -> bool {
        let (dir, dist) = camera.toward_eye(at);
        if dist <= 2.0 * gap {
            return false;
        }
        let hits = |u: u32, [a, b]: [u32; 2]| {
            let own = [u, a, b].contains(&self.v) && [u, a, b].contains(&self.w);
            let p = |i: u32| self.positions[i as usize];
            !own && clear_hit([p(u), p(a), p(b)], at, dir, (gap, dist - gap))
        };
        let fan = self.faces.of(self.v);
        if fan.iter().any(|&ab| hits(self.v, ab)) {
            return true;
        }
        // Each neighbour once (as the first other corner of a face, or as the second
        // where it is no face's first: the fan's open end), its faces but those around
        // `v`, tested above.
        let once = |&[a, b]: &[u32; 2]| {
            let last = !fan.iter().any(|f| f[0] == b);
            std::iter::once(a).chain(last.then_some(b))
        };
        fan.iter().flat_map(once).any(|u| {
            let faces = self.faces.of(u).iter();
            faces
                .filter(|ab| !ab.contains(&self.v))
                .any(|&ab| hits(u, ab))
        })
    }
}

/// Whether the ray from `origin` along `dir` meets triangle `tri` with its distance in
/// `range` and its barycentric coordinates clear of the sides (Möller–Trumbore).
fn clear_hit(tri: [Vec3; 3], origin: Vec3, dir: Vec3, range: (f32, f32)) -> bool {
    const INSIDE: f32 = 1e-4;
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < f32::MIN_POSITIVE || !det.is_finite() {
        return false;
    }
    let s = origin - tri[0];
    let (u, q) = (s.dot(p) / det, s.cross(e1));
    let v = dir.dot(q) / det;
    let t = e2.dot(q) / det;
    u > INSIDE && v > INSIDE && u + v < 1.0 - INSIDE && t > range.0 && t < range.1
}

/// [`Fan::cover`] of the faces `fan` around a vertex at `pv`.
#[cfg(test)]
fn fan_cover(
    positions: &[Vec3],
    camera: &Camera,
    fan: &[[u32; 2]],
    pv: Vec3,
    w: u32,
) -> Option<u32> {
    let r = camera.toward_eye(pv).0;
    let mut faces = Vec::new();
    Fan::around(&mut faces, positions, fan, pv, r);
    match Fan::cover(&mut faces, pv, r, (positions[w as usize], w), 0.0, 0.0) {
        Cover::Clear(c) | Cover::Confirm(c) => Some(c),
        Cover::Doubt => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
        // No face around the vertex other than the edge's own hides it beside the
        // vertex, and no doubt.
        fan_cover(&positions, &camera, faces.of(0), Vec3::ZERO, 1) == Some(0)
    }

    #[test]
    fn a_face_over_the_edge_beside_its_vertex_covers_it() {
        for perspective in [false, true] {
            assert!(clear_with(0.0, perspective), "flat fan");
            assert!(!clear_with(1.0, perspective), "a face above the edge");
            assert!(clear_with(-1.0, perspective), "a face below the edge");
        }
    }

    /// Seen from the top, a small face of the fan covers the edge from the origin to
    /// (1, 0, 0) only as far as x = 0.1, 0.1·x above it. Where the edge's piece casts its
    /// ray from inside that face, the face's plane gives the gap; beyond it, the count
    /// stands only if a face the covering face runs on into still covers the edge there
    /// by the gap.
    #[test]
    fn a_fan_face_counts_only_where_the_pieces_ray_sees_it() {
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.1, 0.01, -0.05),
            Vec3::new(0.1, 0.01, 0.05),
            Vec3::new(1.2, 0.02, 0.0),
            -Vec3::Z,
            Vec3::Z,
        ];
        let camera = crate::Camera::new(
            &CameraOptions {
                view: ViewPreset::Top,
                ..Default::default()
            },
            &positions,
            DVec3::ZERO,
            4.0,
        )
        .unwrap();
        let r = camera.toward_eye(Vec3::ZERO).0;
        let cover = |reach: f32, gap: f32| {
            let triangles = [[0, 5, 1], [0, 1, 6], [0, 2, 3]];
            let faces = VertexFaces::new(&triangles, positions.len());
            let mut fan = Vec::new();
            Fan::around(&mut fan, &positions, faces.of(0), Vec3::ZERO, r);
            Fan::cover(&mut fan, Vec3::ZERO, r, (Vec3::X, 1), reach, gap)
        };
        // Inside the small face, 0.005 in front at x = 0.05.
        assert!(matches!(cover(0.05, 1e-3), Cover::Clear(1)));
        assert!(matches!(cover(0.05, 1e-2), Cover::Confirm(1)));
        // Beyond it.
        assert!(matches!(cover(0.5, 1e-3), Cover::Confirm(1)));
        // The face beyond, (a, c, b), lies 0.0136 above the edge at x = 0.5.
        let hides = |beyond: bool, gap: f32| {
            let mut triangles = vec![[0, 5, 1], [0, 1, 6], [0, 2, 3]];
            if beyond {
                triangles.push([2, 4, 3]);
            }
            let faces = VertexFaces::new(&triangles, positions.len());
            let ring = Ring {
                faces: &faces,
                positions: &positions,
                v: 0,
                w: 1,
            };
            ring.hides(&camera, Vec3::new(0.5, 0.0, 0.0), gap)
        };
        assert!(hides(true, 1e-3));
        assert!(!hides(true, 0.02), "nearer than the gap");
        assert!(!hides(false, 1e-3), "nothing beyond the small face");
    }
}
