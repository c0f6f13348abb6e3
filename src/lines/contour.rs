//! Stage 4b — **smooth contours**, per view (`--contours smooth`).
//!
//! A mesh silhouette runs along triangle edges, so on a finely tessellated curved surface
//! it zigzags and breaks into dashes. The smooth contour is the zero set of
//! `g(p) = n(p)·(eye − p)` (orthographic: `n(p)·(−forward)`), with `n` interpolated
//! linearly across each face from per-corner normals (Hertzmann & Zorin 2000): in each
//! face where `g` changes sign, one segment between the two edge points where it is zero.
//!
//! Per-corner normals come from [`Wedges`], built once per model and crease angle: the
//! corners around a vertex are joined across every edge flatter than the crease angle
//! (a union-find over corners, one step per edge), and each group — a *wedge* — gets the
//! angle-weighted normal of its faces. So creases stay sharp: the contour stops at a
//! crease or a boundary, on the edge, where the crease (or boundary) line passes, and
//! the lines meet there.
//!
//! Segment ends on an edge that both faces share smoothly are one point (named by the
//! edge), so the segments of neighbouring faces chain into long curves; ends that fall
//! on the same position (a zero of `g` at a vertex) are merged too.

use glam::Vec3;
use rayon::prelude::*;

use crate::camera::Camera;
use crate::mesh::adjacency::{EdgeTopology, Topology, NO_FACE};
use crate::util::union_find::{find, union};

/// How silhouettes are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Contours {
    /// Along mesh edges between front and back faces: exact for the mesh as it is
    /// (CAD parts, LEGO). The default.
    #[default]
    Mesh,
    /// The smooth contour of the surface the mesh stands for, across faces (scans,
    /// finely tessellated curved surfaces).
    Smooth,
}

/// Per-corner normals for a crease angle: corners joined across smooth edges.
pub struct Wedges {
    /// The crease angle they were built for (degrees).
    pub crease_deg: f32,
    /// Per corner (`3 · face + k`): its wedge.
    pub corner: Vec<u32>,
    /// Per wedge: its vertex.
    pub vertex: Vec<u32>,
    /// Per wedge: the unit, angle-weighted normal of its faces (zero when they cancel).
    pub normal: Vec<Vec3>,
}

/// Whether the two faces of edge `e` share their corners' normals: a manifold edge
/// flatter than the crease angle.
#[inline]
pub fn is_smooth_edge(topo: &Topology, e: usize, crease_deg: f32) -> bool {
    topo.edges[e].topology == EdgeTopology::Manifold && topo.dihedral_deg[e] < crease_deg
}

impl Wedges {
    /// Joins the corners of `topo` across its smooth edges and averages their normals.
    pub fn new(topo: &Topology, positions: &[Vec3], crease_deg: f32) -> Wedges {
        let tris = &topo.triangles;
        let mut parent: Vec<u32> = (0..tris.len() as u32 * 3).collect();
        let corner_of = |f: u32, v: u32| {
            let k = tris[f as usize].iter().position(|&u| u == v).unwrap_or(0);
            f * 3 + k as u32
        };
        for (e, edge) in topo.edges.iter().enumerate() {
            if !is_smooth_edge(topo, e, crease_deg) {
                continue;
            }
            for v in edge.v {
                union(
                    &mut parent,
                    corner_of(edge.faces[0], v),
                    corner_of(edge.faces[1], v),
                );
            }
        }
        // Roots are the smallest corner of their group, so one pass in corner order
        // numbers the wedges.
        let mut corner = vec![0u32; parent.len()];
        let mut vertex = Vec::new();
        for c in 0..parent.len() as u32 {
            let r = find(&mut parent, c);
            corner[c as usize] = if r == c {
                vertex.push(tris[(c / 3) as usize][(c % 3) as usize]);
                vertex.len() as u32 - 1
            } else {
                corner[r as usize]
            };
        }
        drop(parent);
        // Per corner: its face's normal weighted by the corner's angle.
        let weighted: Vec<[Vec3; 3]> = tris
            .par_iter()
            .zip(&topo.normals)
            .map(|(t, &n)| {
                let p = t.map(|v| positions[v as usize]);
                [0, 1, 2].map(|k| {
                    let angle = (p[(k + 1) % 3] - p[k]).angle_between(p[(k + 2) % 3] - p[k]);
                    if angle.is_finite() {
                        n * angle
                    } else {
                        Vec3::ZERO
                    }
                })
            })
            .collect();
        let mut sum = vec![Vec3::ZERO; vertex.len()];
        for (c, w) in corner.iter().zip(weighted.iter().flatten()) {
            sum[*c as usize] += *w;
        }
        let normal = sum.par_iter().map(|s| s.normalize_or_zero()).collect();
        Wedges {
            crease_deg,
            corner,
            vertex,
            normal,
        }
    }
}

/// The smooth contour of one view: segments across faces, in the same layout as
/// [`crate::mesh::intersect::Intersections`].
#[derive(Clone, Debug, Default)]
pub struct SmoothContours {
    /// Per segment: its two end points (indices into `points`).
    pub ends: Vec<[u32; 2]>,
    /// Per segment: the face it crosses.
    pub faces: Vec<u32>,
    /// End points (centred frame).
    pub points: Vec<Vec3>,
}

/// Names a zero of `g` on an edge: the edge, and the face when the edge is not smooth
/// (each side then has its own normals, and its own zero).
type Key = (u32, u32);

/// The smooth contour of `topo` seen by `camera`.
pub fn smooth_contours(
    topo: &Topology,
    positions: &[Vec3],
    wedges: &Wedges,
    camera: &Camera,
) -> SmoothContours {
    let perspective = camera.is_perspective();
    let (eye, toward) = (camera.eye.as_dvec3(), -camera.forward.as_dvec3());
    let g: Vec<f64> = wedges
        .normal
        .par_iter()
        .zip(&wedges.vertex)
        .map(|(n, &v)| {
            let to_eye = if perspective {
                eye - positions[v as usize].as_dvec3()
            } else {
                toward
            };
            n.as_dvec3().dot(to_eye)
        })
        .collect();

    // Per face: the two zeros of g on its edges.
    let crease = wedges.crease_deg;
    let zeros: Vec<(u32, [(Key, Vec3); 2])> = topo
        .triangles
        .par_iter()
        .enumerate()
        .filter_map(|(f, t)| {
            let gc = [0, 1, 2].map(|k| g[wedges.corner[f * 3 + k] as usize]);
            let pos = gc.map(|x| x > 0.0);
            if pos[0] == pos[1] && pos[1] == pos[2] {
                return None;
            }
            let mut out = [((0, 0), Vec3::ZERO); 2];
            let mut n = 0;
            for k in 0..3 {
                let k1 = (k + 1) % 3;
                if pos[k] == pos[k1] {
                    continue;
                }
                let e = topo.face_edges[f][k];
                let edge = &topo.edges[e as usize];
                // From the edge's first vertex, so both faces find the same point.
                let (ga, gb) = if t[k] == edge.v[0] {
                    (gc[k], gc[k1])
                } else {
                    (gc[k1], gc[k])
                };
                let s = ga / (ga - gb);
                let (pa, pb) = (
                    positions[edge.v[0] as usize].as_dvec3(),
                    positions[edge.v[1] as usize].as_dvec3(),
                );
                let side = if is_smooth_edge(topo, e as usize, crease) {
                    NO_FACE
                } else {
                    f as u32
                };
                out[n] = ((e, side), pa.lerp(pb, s).as_vec3());
                n += 1;
            }
            (n == 2).then_some((f as u32, out))
        })
        .collect();

    let numbered = NumberedPoints::new(zeros.iter().flat_map(|z| z.1).collect());
    let mut out = SmoothContours::default();
    for (f, z) in &zeros {
        let ends = [numbered.id(z[0].0), numbered.id(z[1].0)];
        if ends[0] != ends[1] {
            out.ends.push(ends);
            out.faces.push(*f);
        }
    }
    out.points = numbered.points;
    out
}

/// Segment ends numbered: by their names (an edge's zero is named by the edge, so the
/// faces on either side share it), then ends at one position merged into one point
/// (a zero at a vertex).
pub(crate) struct NumberedPoints<K> {
    /// The names, sorted, without repeats.
    keys: Vec<K>,
    /// Per name: its point.
    remap: Vec<u32>,
    /// The points' positions.
    pub points: Vec<Vec3>,
}

impl<K: Ord + Copy + Send> NumberedPoints<K> {
    /// Numbers the named positions `named` (a name given twice names one position).
    pub fn new(mut named: Vec<(K, Vec3)>) -> NumberedPoints<K> {
        named.par_sort_unstable_by_key(|k| k.0);
        named.dedup_by_key(|k| k.0);
        let mut points = Vec::with_capacity(named.len());
        let mut remap = Vec::with_capacity(named.len());
        let mut by_position = std::collections::HashMap::with_capacity(named.len());
        for &(_, p) in &named {
            let id = *by_position
                .entry(p.to_array().map(f32::to_bits))
                .or_insert_with(|| {
                    points.push(p);
                    points.len() as u32 - 1
                });
            remap.push(id);
        }
        NumberedPoints {
            keys: named.into_iter().map(|k| k.0).collect(),
            remap,
            points,
        }
    }

    /// The point of name `k` (one of those numbered).
    pub fn id(&self, k: K) -> u32 {
        self.remap[self.keys.binary_search(&k).unwrap_or(0)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{to_mesh, uv_sphere};
    use crate::mesh::weld::{weld, WeldOptions};
    use glam::DVec3;

    fn sphere() -> (Topology, Vec<Vec3>) {
        let mesh = to_mesh(&[uv_sphere("s", DVec3::ZERO, 1.0, 16, 8)]);
        let welded = weld(&mesh, &WeldOptions::default()).unwrap();
        (Topology::new(&welded), welded.positions)
    }

    #[test]
    fn a_smooth_sphere_has_one_wedge_per_vertex_pointing_out() {
        let (topo, pos) = sphere();
        let w = Wedges::new(&topo, &pos, 40.0);
        assert_eq!(w.vertex.len(), pos.len());
        for (n, &v) in w.normal.iter().zip(&w.vertex) {
            let radial = pos[v as usize].normalize();
            assert!(n.dot(radial) > 0.99, "{n} at {radial}");
        }
        // A crease angle of 0: every edge is sharp, each corner is its own wedge.
        let sharp = Wedges::new(&topo, &pos, 0.0);
        assert_eq!(sharp.vertex.len(), topo.triangles.len() * 3);
    }

    #[test]
    fn sphere_contour_is_one_closed_chain_on_the_equator() {
        let (topo, pos) = sphere();
        let w = Wedges::new(&topo, &pos, 40.0);
        let cam = Camera::new(
            &crate::camera::CameraOptions {
                eye: Some(DVec3::new(0.3, 0.2, 10.0)),
                target: Some(DVec3::ZERO),
                ..Default::default()
            },
            &pos,
            DVec3::ZERO,
            2.0,
        )
        .unwrap();
        let c = smooth_contours(&topo, &pos, &w, &cam);
        // Every point is used by exactly two segments: closed curves.
        let mut degree = vec![0; c.points.len()];
        for e in &c.ends {
            degree[e[0] as usize] += 1;
            degree[e[1] as usize] += 1;
        }
        assert!(degree.iter().all(|&d| d == 2), "{degree:?}");
        assert_eq!(c.points.len(), c.ends.len());
        let axis = cam.forward;
        for p in &c.points {
            assert!(p.normalize().dot(axis).abs() < 0.2, "{p}");
        }
    }
}
