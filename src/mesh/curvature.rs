//! Once per mesh — **curvatures**: per-vertex normals, principal curvatures and
//! directions, and the derivative of curvature, for the interior lines of a view
//! (suggestive contours, [`crate::lines::suggestive`]).
//!
//! In: vertex positions and triangles — pass [`Topology::triangles`](crate::mesh::adjacency::Topology),
//! whose winding is repaired, so that normals point out. Out: [`Curvatures`], per vertex.
//! The method is Rusinkiewicz's ("Estimating curvatures and their derivatives on
//! triangle meshes", 3DPVT 2004) as trimesh2's `TriMesh_curvature.cc` does it:
//!
//! 1. vertex normals: face normals weighted as Max (1999) proposes (trimesh2's default),
//!    across creases too; corner areas: the Voronoi area of each corner within its face
//!    (`TriMesh_pointareas.cc`), and a vertex's point area their sum;
//! 2. per face, the second fundamental form (3 unknowns) fitted by least squares to the
//!    differences of the vertex normals along its 3 edges, in a face frame;
//! 3. per vertex, the tensors of its faces turned into the vertex's tangent frame
//!    (`rot_coord_sys`, `proj_curv`), weighted by corner area / point area, summed, and
//!    diagonalised by a Jacobi rotation so that `|k1| ≥ |k2|`;
//! 4. the same again one order up: per face, the curvature-derivative tensor C
//!    (4 unknowns) fitted to the differences of the vertex tensors along the edges;
//!    per vertex, summed in its principal frame.
//!
//! Signs: curvature is positive where the surface bends away from its normal — a sphere
//! with outward normals has `k1 = k2 = 1/r`. Zero-area faces add nothing; a vertex of no
//! face with area keeps a zero normal, zero directions and zero curvatures, so no value
//! is ever NaN. Nothing here knows of cameras.

use glam::Vec3;
use rayon::prelude::*;

use crate::util::csr::Csr;

/// Per-vertex differential geometry of a triangle mesh (see the module doc).
#[derive(Clone, Debug, Default)]
pub struct Curvatures {
    /// Unit vertex normals (Max-weighted face normals; zero for a vertex of no face
    /// with area).
    pub normals: Vec<Vec3>,
    /// The principal curvature of larger magnitude (`|k1| ≥ |k2|`).
    pub k1: Vec<f32>,
    /// The principal curvature of smaller magnitude.
    pub k2: Vec<f32>,
    /// Unit principal direction of `k1`, perpendicular to the normal.
    pub dir1: Vec<Vec3>,
    /// Unit principal direction of `k2`: `normal × dir1`.
    pub dir2: Vec<Vec3>,
    /// The curvature-derivative tensor in the frame (`dir1`, `dir2`): `[C111, C112,
    /// C122, C222]`, so that `D_w κ_w = C0 u³ + 3 C1 u² v + 3 C2 u v² + C3 v³` for a
    /// tangent `w = u dir1 + v dir2`.
    pub dcurv: Vec<[f32; 4]>,
}

/// An orthonormal tangent frame (its normal is `u × v`).
#[derive(Clone, Copy, Debug, Default)]
struct Frame {
    u: Vec3,
    v: Vec3,
}

impl Curvatures {
    /// Estimates the curvatures of the mesh `triangles` over `positions`.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Curvatures {
        let geometry = Geometry::new(positions, triangles);
        let mut out = geometry.principal_curvatures();
        out.dcurv = geometry.curvature_derivatives(&out);
        out.normals = geometry.normals;
        out
    }

    /// The number of vertices.
    pub fn len(&self) -> usize {
        self.normals.len()
    }

    /// Whether there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.normals.is_empty()
    }
}

/// The mesh and what its passes read: the corners around each vertex, each corner's
/// area, and per vertex its normal and point area.
struct Geometry<'a> {
    positions: &'a [Vec3],
    triangles: &'a [[u32; 3]],
    /// Per vertex: its corners, `3 · face + k`.
    corners: Csr<u32>,
    /// Per face: the Voronoi area of each corner.
    corner_areas: Vec<[f32; 3]>,
    /// Per vertex: the unit Max-weighted normal.
    normals: Vec<Vec3>,
    /// Per vertex: the sum of its corners' areas.
    point_areas: Vec<f32>,
}

impl<'a> Geometry<'a> {
    fn new(positions: &'a [Vec3], triangles: &'a [[u32; 3]]) -> Geometry<'a> {
        let corners = Csr::build(positions.len(), |emit| {
            for (f, t) in triangles.iter().enumerate() {
                for (k, &v) in t.iter().enumerate() {
                    emit(v as usize, (3 * f + k) as u32);
                }
            }
        });
        let corner_areas: Vec<[f32; 3]> = triangles
            .par_iter()
            .map(|t| corner_areas(&corners_of(positions, t)))
            .collect();
        let (normals, point_areas) = (0..positions.len())
            .into_par_iter()
            .map(|v| {
                let (mut n, mut area) = (Vec3::ZERO, 0.0);
                for &c in corners.row(v) {
                    let (f, k) = (c as usize / 3, c as usize % 3);
                    n += max_weighted_normal(&corners_of(positions, &triangles[f]), k);
                    area += corner_areas[f][k];
                }
                (n.normalize_or_zero(), area)
            })
            .unzip();
        Geometry {
            positions,
            triangles,
            corners,
            corner_areas,
            normals,
            point_areas,
        }
    }

    /// The second fundamental form fitted per face, summed per vertex and
    /// diagonalised: `k1`, `k2`, `dir1`, `dir2` (the rest left empty).
    fn principal_curvatures(&self) -> Curvatures {
        let face_forms: Vec<[f32; 3]> = self
            .triangles
            .par_iter()
            .map(|t| {
                let n = t.map(|v| self.normals[v as usize]);
                fit_second_form(&corners_of(self.positions, t), n)
            })
            .collect();
        let principal: Vec<(f32, f32, Vec3, Vec3)> = (0..self.positions.len())
            .into_par_iter()
            .map(|v| {
                let frame = initial_frame(self.normals[v]);
                let mut sum = [0.0f32; 3];
                for (f, face, weight) in self.weighted_faces(v) {
                    let k = proj_curv(face, face_forms[f], frame);
                    for i in 0..3 {
                        sum[i] += weight * k[i];
                    }
                }
                diagonalize(frame, sum, self.normals[v])
            })
            .collect();
        Curvatures {
            k1: principal.iter().map(|p| p.0).collect(),
            k2: principal.iter().map(|p| p.1).collect(),
            dir1: principal.iter().map(|p| p.2).collect(),
            dir2: principal.iter().map(|p| p.3).collect(),
            ..Default::default()
        }
    }

    /// The curvature-derivative tensor fitted per face to the principal curvatures
    /// `c`, summed per vertex in its principal frame.
    fn curvature_derivatives(&self, c: &Curvatures) -> Vec<[f32; 4]> {
        let frame = |v: usize| Frame {
            u: c.dir1[v],
            v: c.dir2[v],
        };
        let face_dcurv: Vec<[f32; 4]> = self
            .triangles
            .par_iter()
            .map(|t| {
                let vertex =
                    t.map(|v| (frame(v as usize), [c.k1[v as usize], 0.0, c.k2[v as usize]]));
                fit_dcurv(&corners_of(self.positions, t), vertex)
            })
            .collect();
        (0..self.positions.len())
            .into_par_iter()
            .map(|v| {
                let mut sum = [0.0f32; 4];
                for (f, face, weight) in self.weighted_faces(v) {
                    let d = proj_dcurv(face, face_dcurv[f], frame(v));
                    for i in 0..4 {
                        sum[i] += weight * d[i];
                    }
                }
                sum
            })
            .collect()
    }

    /// The faces around vertex `v` that have area, each as `(face, its face frame,
    /// corner area / point area)`.
    fn weighted_faces(&self, v: usize) -> impl Iterator<Item = (usize, Frame, f32)> + '_ {
        let point_area = self.point_areas[v];
        self.corners.row(v).iter().filter_map(move |&c| {
            let (f, k) = (c as usize / 3, c as usize % 3);
            let weight = self.corner_areas[f][k] / point_area;
            (weight > 0.0 && weight.is_finite()).then(|| {
                let e = edges(&corners_of(self.positions, &self.triangles[f]));
                (f, face_frame(&e), weight)
            })
        })
    }
}

#[inline]
fn corners_of(positions: &[Vec3], t: &[u32; 3]) -> [Vec3; 3] {
    t.map(|v| positions[v as usize])
}

/// The edges opposite each corner, as trimesh2 numbers them: `e[j] = p[j−1] − p[j+1]`.
#[inline]
fn edges(p: &[Vec3; 3]) -> [Vec3; 3] {
    [p[2] - p[1], p[0] - p[2], p[1] - p[0]]
}

/// A face's frame: `u` along its edge 0, `v` across it in its plane.
#[inline]
fn face_frame(e: &[Vec3; 3]) -> Frame {
    let u = e[0].normalize_or_zero();
    let v = e[0].cross(e[1]).cross(u).normalize_or_zero();
    Frame { u, v }
}

/// Any tangent frame at a vertex with normal `n` (zero for a zero normal): the result
/// does not depend on it.
fn initial_frame(n: Vec3) -> Frame {
    if n == Vec3::ZERO {
        return Frame::default();
    }
    let (u, v) = n.any_orthonormal_pair();
    Frame { u, v }
}

/// The face normal at corner `k` weighted as Max (1999): `(p1 − p0) × (p2 − p0)` over
/// the squared lengths of the corner's two edges; zero when one of them is zero.
fn max_weighted_normal(p: &[Vec3; 3], k: usize) -> Vec3 {
    let a = p[(k + 1) % 3] - p[k];
    let b = p[(k + 2) % 3] - p[k];
    let w = a.length_squared() * b.length_squared();
    if w > 0.0 {
        (p[1] - p[0]).cross(p[2] - p[0]) / w
    } else {
        Vec3::ZERO
    }
}

/// The part of the face's area nearest each corner (Voronoi regions clipped to the
/// face; an obtuse face gives its obtuse corner half and the others a quarter-ish, as
/// trimesh2 does). Zero for a face with no area.
fn corner_areas(p: &[Vec3; 3]) -> [f32; 3] {
    let e = edges(p);
    let area = 0.5 * e[0].cross(e[1]).length();
    if area.is_nan() || area <= 0.0 {
        return [0.0; 3];
    }
    let l2 = e.map(|x| x.length_squared());
    // Barycentric weights of the circumcentre; one ≤ 0 where its corner is obtuse.
    let bcw = [0, 1, 2].map(|j| l2[j] * (l2[(j + 1) % 3] + l2[(j + 2) % 3] - l2[j]));
    let areas = match (0..3).find(|&j| bcw[j] <= 0.0) {
        Some(j) => {
            let (n, p) = ((j + 1) % 3, (j + 2) % 3);
            let mut c = [0.0; 3];
            c[n] = -0.25 * l2[p] * area / e[j].dot(e[p]);
            c[p] = -0.25 * l2[n] * area / e[j].dot(e[n]);
            c[j] = area - c[n] - c[p];
            c
        }
        None => {
            let scale = 0.5 * area / (bcw[0] + bcw[1] + bcw[2]);
            [0, 1, 2].map(|j| scale * (bcw[(j + 1) % 3] + bcw[(j + 2) % 3]))
        }
    };
    if areas.iter().all(|a| a.is_finite() && *a >= 0.0) {
        areas
    } else {
        [0.0; 3]
    }
}

/// The second fundamental form `[ku, kuv, kv]` of a face in its [`face_frame`], fitted
/// to the change of the vertex normals `n` along its edges; zero when the fit is
/// singular (a face with no area).
fn fit_second_form(p: &[Vec3; 3], n: [Vec3; 3]) -> [f32; 3] {
    let e = edges(p);
    let frame = face_frame(&e);
    let (mut uu, mut uv, mut vv) = (0.0, 0.0, 0.0);
    let mut m = [0.0; 3];
    for j in 0..3 {
        let (u, v) = (e[j].dot(frame.u), e[j].dot(frame.v));
        uu += u * u;
        uv += u * v;
        vv += v * v;
        let dn = n[(j + 2) % 3] - n[(j + 1) % 3];
        let (dnu, dnv) = (dn.dot(frame.u), dn.dot(frame.v));
        m[0] += dnu * u;
        m[1] += dnu * v + dnv * u;
        m[2] += dnv * v;
    }
    let w = [[uu, uv, 0.0], [uv, uu + vv, uv], [0.0, uv, vv]];
    solve_symmetric(w, m).unwrap_or([0.0; 3])
}

/// The curvature-derivative tensor of a face in its [`face_frame`], fitted to the change
/// along its edges of its vertices' tensors (`(frame, [ku, kuv, kv])` each); zero when
/// the fit is singular.
fn fit_dcurv(p: &[Vec3; 3], vertex: [(Frame, [f32; 3]); 3]) -> [f32; 4] {
    let e = edges(p);
    let frame = face_frame(&e);
    let fcurv = vertex.map(|(from, k)| proj_curv(from, k, frame));
    let (mut uu, mut uv, mut vv) = (0.0, 0.0, 0.0);
    let mut m = [0.0; 4];
    for j in 0..3 {
        let d = [0, 1, 2].map(|i| fcurv[(j + 2) % 3][i] - fcurv[(j + 1) % 3][i]);
        let (u, v) = (e[j].dot(frame.u), e[j].dot(frame.v));
        uu += u * u;
        uv += u * v;
        vv += v * v;
        m[0] += u * d[0];
        m[1] += v * d[0] + 2.0 * u * d[1];
        m[2] += 2.0 * v * d[1] + u * d[2];
        m[3] += v * d[2];
    }
    let w = [
        [uu, uv, 0.0, 0.0],
        [uv, 2.0 * uu + vv, 2.0 * uv, 0.0],
        [0.0, 2.0 * uv, uu + 2.0 * vv, uv],
        [0.0, 0.0, uv, vv],
    ];
    solve_symmetric(w, m).unwrap_or([0.0; 4])
}

/// Solves `a x = b` for a symmetric positive semi-definite `a` by an LDLᵀ
/// decomposition; `None` when a pivot is (relatively) zero or the result not finite.
fn solve_symmetric<const N: usize>(a: [[f32; N]; N], b: [f32; N]) -> Option<[f32; N]> {
    let scale = (0..N).map(|i| a[i][i].abs()).fold(0.0f32, f32::max);
    let mut l = [[0.0f32; N]; N];
    let mut d = [0.0f32; N];
    for i in 0..N {
        for j in 0..=i {
            let mut sum = a[i][j];
            for k in 0..j {
                sum -= l[i][k] * l[j][k] * d[k];
            }
            if i == j {
                if sum.is_nan() || sum <= 1e-6 * scale {
                    return None;
                }
                d[i] = sum;
            } else {
                l[i][j] = sum / d[j];
            }
        }
    }
    let mut x = b;
    for i in 0..N {
        for k in 0..i {
            x[i] -= l[i][k] * x[k];
        }
    }
    for i in 0..N {
        x[i] /= d[i];
    }
    for i in (0..N).rev() {
        for k in i + 1..N {
            x[i] -= l[k][i] * x[k];
        }
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Turns the frame `old` about the axis `old normal × new_norm` until its normal is
/// `new_norm` (trimesh2's `rot_coord_sys`).
fn rot_coord_sys(old: Frame, new_norm: Vec3) -> Frame {
    let old_norm = old.u.cross(old.v);
    let ndot = old_norm.dot(new_norm);
    if ndot <= -1.0 + 1e-6 {
        return Frame {
            u: -old.u,
            v: -old.v,
        };
    }
    // Perpendicular to the old normal, in the plane of both normals.
    let perp_old = new_norm - ndot * old_norm;
    // The difference of the two perpendiculars, normalisations folded in.
    let dperp = (old_norm + new_norm) / (1.0 + ndot);
    Frame {
        u: old.u - dperp * old.u.dot(perp_old),
        v: old.v - dperp * old.v.dot(perp_old),
    }
}

/// The tensor `[ku, kuv, kv]` given in frame `old`, expressed in frame `new`
/// (trimesh2's `proj_curv`).
fn proj_curv(old: Frame, k: [f32; 3], new: Frame) -> [f32; 3] {
    let r = rot_coord_sys(new, old.u.cross(old.v));
    let (u1, v1) = (r.u.dot(old.u), r.u.dot(old.v));
    let (u2, v2) = (r.v.dot(old.u), r.v.dot(old.v));
    let [ku, kuv, kv] = k;
    [
        ku * u1 * u1 + kuv * (2.0 * u1 * v1) + kv * v1 * v1,
        ku * u1 * u2 + kuv * (u1 * v2 + u2 * v1) + kv * v1 * v2,
        ku * u2 * u2 + kuv * (2.0 * u2 * v2) + kv * v2 * v2,
    ]
}

/// The curvature-derivative tensor given in frame `old`, expressed in frame `new`
/// (trimesh2's `proj_dcurv`).
fn proj_dcurv(old: Frame, c: [f32; 4], new: Frame) -> [f32; 4] {
    let r = rot_coord_sys(new, old.u.cross(old.v));
    let (u1, v1) = (r.u.dot(old.u), r.u.dot(old.v));
    let (u2, v2) = (r.v.dot(old.u), r.v.dot(old.v));
    [
        c[0] * u1 * u1 * u1
            + c[1] * 3.0 * u1 * u1 * v1
            + c[2] * 3.0 * u1 * v1 * v1
            + c[3] * v1 * v1 * v1,
        c[0] * u1 * u1 * u2
            + c[1] * (u1 * u1 * v2 + 2.0 * u2 * u1 * v1)
            + c[2] * (u2 * v1 * v1 + 2.0 * u1 * v1 * v2)
            + c[3] * v1 * v1 * v2,
        c[0] * u1 * u2 * u2
            + c[1] * (u2 * u2 * v1 + 2.0 * u1 * u2 * v2)
            + c[2] * (u1 * v2 * v2 + 2.0 * u2 * v2 * v1)
            + c[3] * v1 * v2 * v2,
        c[0] * u2 * u2 * u2
            + c[1] * 3.0 * u2 * u2 * v2
            + c[2] * 3.0 * u2 * v2 * v2
            + c[3] * v2 * v2 * v2,
    ]
}

/// The principal curvatures and directions `(k1, k2, dir1, dir2)` of the tensor `k`
/// given in `frame`, at a vertex of normal `n`, with `|k1| ≥ |k2|` (trimesh2's
/// `diagonalize_curv`). All zero for a zero normal.
fn diagonalize(frame: Frame, k: [f32; 3], n: Vec3) -> (f32, f32, Vec3, Vec3) {
    if n == Vec3::ZERO {
        return (0.0, 0.0, Vec3::ZERO, Vec3::ZERO);
    }
    let r = rot_coord_sys(frame, n);
    let [ku, kuv, kv] = k;
    let (mut c, mut s, mut tt) = (1.0, 0.0, 0.0);
    if kuv != 0.0 {
        // The Jacobi rotation that zeroes kuv.
        let h = 0.5 * (kv - ku) / kuv;
        let root = (1.0 + h * h).sqrt();
        tt = if h < 0.0 {
            1.0 / (h - root)
        } else {
            1.0 / (h + root)
        };
        c = 1.0 / (1.0 + tt * tt).sqrt();
        s = tt * c;
    }
    let (k1, k2) = (ku - tt * kuv, kv + tt * kuv);
    let (k1, k2, dir1) = if k1.abs() >= k2.abs() {
        (k1, k2, c * r.u - s * r.v)
    } else {
        (k2, k1, s * r.u + c * r.v)
    };
    let dir1 = dir1.normalize_or_zero();
    (k1, k2, dir1, n.cross(dir1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::adjacency::Topology;
    use crate::mesh::shapes::{to_mesh, torus, uv_sphere, Part};
    use crate::mesh::weld::{weld, WeldOptions};
    use glam::DVec3;

    /// A welded part's positions and repaired triangles.
    fn welded(part: Part) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mesh = to_mesh(&[part]);
        let welded = weld(&mesh, &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        (welded.positions, topo.triangles)
    }

    /// Torus (tube centre radius `R`, tube radius `r`, axis Y) at `p`: the angle `φ`
    /// around the tube (0 outside), and the unit tangents around the tube and along the
    /// ring.
    fn torus_frame(p: Vec3, big_r: f32) -> (f32, Vec3, Vec3) {
        let radial = Vec3::new(p.x, 0.0, p.z).normalize();
        let rho = Vec3::new(p.x, 0.0, p.z).length();
        let phi = p.y.atan2(rho - big_r);
        let around_tube = -phi.sin() * radial + phi.cos() * Vec3::Y;
        let along_ring = Vec3::Y.cross(radial);
        (phi, around_tube, along_ring)
    }

    #[test]
    fn a_sphere_has_both_curvatures_one_over_r_and_no_derivative() {
        let r = 2.0;
        let (pos, tris) = welded(uv_sphere("s", DVec3::ZERO, r as f64, 96, 48));
        let c = Curvatures::new(&pos, &tris);
        assert_eq!(c.len(), pos.len());
        let (mut worst_k, mut worst_c, mut mean_c) = (0.0f32, 0.0f32, 0.0f32);
        for v in 0..pos.len() {
            assert!(c.normals[v].dot(pos[v].normalize()) > 0.999);
            assert!(c.dir1[v].dot(c.normals[v]).abs() < 1e-4);
            assert!((c.dir1[v].cross(c.dir2[v]) - c.normals[v]).length() < 1e-4);
            assert!(c.k1[v].abs() >= c.k2[v].abs());
            for k in [c.k1[v], c.k2[v]] {
                worst_k = worst_k.max((k * r - 1.0).abs());
            }
            let cv = c.dcurv[v].iter().fold(0.0f32, |m, x| m.max(x.abs())) * r * r;
            worst_c = worst_c.max(cv);
            mean_c += cv / pos.len() as f32;
        }
        eprintln!("sphere: |k r − 1| ≤ {worst_k}, |C| r² ≤ {worst_c} (mean {mean_c})");
        // Max's weights give exact normals on a mesh inscribed in a sphere, so the
        // fit is all but exact (measured: 1e-5 and 2e-3).
        assert!(worst_k < 1e-3, "{worst_k}");
        assert!(worst_c < 0.01 && mean_c < 1e-3, "{worst_c} {mean_c}");
    }

    #[test]
    fn a_torus_has_its_analytic_curvatures_and_derivative() {
        let (big_r, r) = (1.0f32, 0.35f32);
        let (pos, tris) = welded(torus("t", DVec3::ZERO, big_r as f64, r as f64, 96, 48));
        let c = Curvatures::new(&pos, &tris);
        let (mut worst_tube, mut worst_ring, mut worst_dir) = (0.0f32, 0.0f32, 0.0f32);
        let (mut err_c, mut max_c) = (0.0f32, 0.0f32);
        for (v, &p) in pos.iter().enumerate() {
            let (phi, around_tube, along_ring) = torus_frame(p, big_r);
            let ring = phi.cos() / (big_r + r * phi.cos());
            // |1/r| > |ring| everywhere for r < R/2: k1 is the tube's.
            worst_tube = worst_tube.max((c.k1[v] * r - 1.0).abs());
            worst_ring = worst_ring.max((c.k2[v] - ring).abs() * (big_r - r));
            worst_dir = worst_dir.max(1.0 - c.dir1[v].dot(around_tube).abs());
            assert!(c.dir2[v].dot(along_ring).abs() > 0.99);
            // C122 = D_e1 k2 = −R sin φ / (r (R + r cos φ)²); the others are 0.
            let sign = c.dir1[v].dot(around_tube).signum();
            let c122 = -big_r * phi.sin() / (r * (big_r + r * phi.cos()).powi(2));
            let want = [0.0, 0.0, sign * c122, 0.0];
            for (got, want) in c.dcurv[v].iter().zip(want) {
                err_c = err_c.max((got - want).abs());
            }
            max_c = max_c.max(c122.abs());
        }
        eprintln!(
            "torus: |k1 r − 1| ≤ {worst_tube}, |k2 − ring|·(R−r) ≤ {worst_ring}, \
             1 − |dir1·e_φ| ≤ {worst_dir}, |C − C_exact| ≤ {err_c} of max |C122| {max_c}"
        );
        // Measured: 0.1 %, 0.4 % of the largest |k2|, 2e-7, 0.8 % of the largest |C|.
        assert!(worst_tube < 0.005, "{worst_tube}");
        assert!(worst_ring < 0.01, "{worst_ring}");
        assert!(worst_dir < 1e-4, "{worst_dir}");
        assert!(err_c < 0.02 * max_c, "{err_c} vs {max_c}");
    }

    #[test]
    fn degenerate_faces_and_lone_vertices_give_no_nan() {
        let (mut pos, mut tris) = welded(uv_sphere("s", DVec3::ZERO, 1.0, 16, 8));
        let n = pos.len() as u32;
        // A face with a repeated vertex, a face of three collinear points (one of them
        // new) and a vertex of no face.
        pos.push(0.5 * (pos[0] + pos[1]));
        pos.push(Vec3::splat(5.0));
        tris.push([0, 0, 1]);
        tris.push([0, 1, n]);
        let c = Curvatures::new(&pos, &tris);
        let all =
            c.k1.iter()
                .chain(&c.k2)
                .chain(c.dcurv.iter().flatten())
                .copied()
                .chain(
                    c.normals
                        .iter()
                        .chain(&c.dir1)
                        .chain(&c.dir2)
                        .flat_map(|v| v.to_array()),
                );
        assert!(all.into_iter().all(f32::is_finite));
        assert_eq!(c.normals[n as usize + 1], Vec3::ZERO);
        assert_eq!(c.k1[n as usize + 1], 0.0);
        // The sphere's vertices are still about right.
        assert!((c.k1[5] - 1.0).abs() < 0.1 && (c.k2[5] - 1.0).abs() < 0.1);
        assert!(Curvatures::new(&[], &[]).is_empty());
    }

    /// Times the estimate on the dragon (`cargo test --release --lib -- --ignored
    /// dragon_timing --nocapture`).
    #[test]
    #[ignore]
    fn dragon_timing() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/meshes/stanford-dragon.obj");
        let mesh = crate::mesh::load::load_mesh(&path).unwrap();
        let welded = weld(&mesh, &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        for _ in 0..3 {
            let start = std::time::Instant::now();
            let c = Curvatures::new(&welded.positions, &topo.triangles);
            eprintln!(
                "Curvatures::new on {} triangles, {} vertices: {:?}",
                topo.triangles.len(),
                c.len(),
                start.elapsed()
            );
            let finite = |x: &f32| x.is_finite();
            assert!(c
                .k1
                .iter()
                .chain(&c.k2)
                .chain(c.dcurv.iter().flatten())
                .all(finite));
        }
    }
}
