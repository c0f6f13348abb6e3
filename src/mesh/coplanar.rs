//! Coplanar neighbours paired into convex quadrilaterals, once per mesh.
//!
//! In: the edge table and the vertices. Out: per face, the face it is paired with (or
//! [`NO_FACE`]): a neighbour across a manifold edge, facing the same way, whose far
//! vertex lies in the face's plane (within [`PLANAR_REL`] of the model's diagonal), the
//! two making a strictly convex quadrilateral. Each face is paired once at most, first
//! come first served in face order.
//!
//! The occlusion buffer rasterises a pair as one quadrilateral: a cell cut by the
//! diagonal between two triangles is covered by the pair but by neither alone, and on
//! CAD and LEGO models, whose faces are mostly rectangles split in two, those cells are
//! a large part of every face's image.

use glam::Vec3;
use rayon::prelude::*;

use super::adjacency::{EdgeTopology, Topology, NO_FACE};

/// How far (relative to the model's diagonal) the far vertex of a neighbour may lie
/// from a face's plane for the two to count as coplanar: 1/20 of the occlusion
/// buffer's margin (twice the rays' offset), so that the quadrilateral's plane stands for
/// both triangles within a sliver of that margin.
pub const PLANAR_REL: f32 = 1e-6;

/// Per face, its coplanar partner or [`NO_FACE`] (see the module's documentation).
pub fn coplanar_pairs(topo: &Topology, positions: &[Vec3], diagonal: f32) -> Vec<u32> {
    let tol = PLANAR_REL * diagonal;
    // Which edges could pair their faces (in parallel), then the pairs in edge order.
    let fits: Vec<bool> = (0..topo.edges.len())
        .into_par_iter()
        .map(|e| {
            let edge = &topo.edges[e];
            edge.topology == EdgeTopology::Manifold
                && edge.faces[1] != NO_FACE
                && quad(topo, positions, e as u32, tol).is_some()
        })
        .collect();
    let mut partner = vec![NO_FACE; topo.triangles.len()];
    for (edge, _) in topo.edges.iter().zip(&fits).filter(|(_, &fits)| fits) {
        let [f, g] = edge.faces;
        if partner[f as usize] == NO_FACE && partner[g as usize] == NO_FACE {
            partner[f as usize] = g;
            partner[g as usize] = f;
        }
    }
    partner
}

/// The outline of triangles `tf` and `tg` that share an edge, in `tf`'s winding: `tf`'s
/// three corners, from the shared edge's second end in that winding, then `tg`'s far
/// corner. `None` when they share no edge.
#[inline]
pub fn outline(tf: [u32; 3], tg: [u32; 3]) -> Option<[u32; 4]> {
    // tf's far corner at k: tf runs k → k+1 → k+2, over the shared edge k+1 → k+2, and
    // tg's far corner d lies across that edge.
    let k = (0..3).find(|&k| !tg.contains(&tf[k]))?;
    let d = *tg.iter().find(|v| !tf.contains(v))?;
    Some([tf[(k + 2) % 3], tf[k], tf[(k + 1) % 3], d])
}

/// The quadrilateral of the two faces of manifold edge `e`, in the first face's winding:
/// that face's three corners, then the second face's far vertex (between the first face's
/// last corner and its first), where the faces are coplanar within `tol` and it is
/// strictly convex.
pub fn quad(topo: &Topology, positions: &[Vec3], e: u32, tol: f32) -> Option<[u32; 4]> {
    let edge = &topo.edges[e as usize];
    let [f, g] = edge.faces;
    let tf = topo.triangles[f as usize];
    let tg = topo.triangles[g as usize];
    let outline = outline(tf, tg)?;
    let corners = outline.map(|v| positions[v as usize]);
    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    let len = n.length();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    let n = n / len;
    if (n.dot(corners[3] - corners[0])).abs() > tol || n.dot(topo.normals[g as usize]) <= 0.0 {
        return None;
    }
    // Strictly convex: every turn the same way about the normal, none nearly straight.
    let convex = (0..4).all(|i| {
        let (p, q, r) = (corners[i], corners[(i + 1) % 4], corners[(i + 2) % 4]);
        (q - p).cross(r - q).dot(n) > 1e-6 * (q - p).length() * (r - q).length()
    });
    convex.then_some(outline)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{cuboid, cylinder, to_mesh, uv_sphere, Part};
    use crate::mesh::weld::{weld, WeldOptions};
    use glam::DVec3;

    fn pairs_of(parts: &[Part]) -> (Topology, Vec<Vec3>, Vec<u32>) {
        let welded = weld(&to_mesh(parts), &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        let pairs = coplanar_pairs(&topo, &welded.positions, welded.diagonal as f32);
        (topo, welded.positions, pairs)
    }

    /// Each pair is mutual, shares an edge, lies in one plane and makes a convex
    /// quadrilateral whose corners are the two faces' vertices.
    fn check(topo: &Topology, positions: &[Vec3], pairs: &[u32]) {
        for (f, &g) in pairs.iter().enumerate() {
            if g == NO_FACE {
                continue;
            }
            assert_eq!(pairs[g as usize], f as u32);
            let (tf, tg) = (topo.triangles[f], topo.triangles[g as usize]);
            let o = outline(tf, tg).expect("they share an edge");
            let p = o.map(|v| positions[v as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            assert!(n.dot(p[3] - p[0]).abs() < 1e-5, "face {f}: not planar");
            for i in 0..4 {
                let turn = (p[(i + 1) % 4] - p[i]).cross(p[(i + 2) % 4] - p[(i + 1) % 4]);
                assert!(turn.dot(n) > 0.0, "face {f}: not convex at corner {i}");
            }
        }
    }

    /// A box's twelve triangles make its six rectangles, a sphere's rings their
    /// trapezoids, a closed cylinder's sides their rectangles and its caps neighbouring
    /// triangles of their fans; a bumpy sphere has no pair.
    #[test]
    fn rectangles_and_fans_pair_up_and_curved_faces_do_not() {
        let (topo, pos, pairs) = pairs_of(&[cuboid("box", DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0))]);
        check(&topo, &pos, &pairs);
        assert!(pairs.iter().all(|&g| g != NO_FACE), "{pairs:?}");

        // A sphere's rings make planar trapezoids; with its vertices moved in and out,
        // nothing is planar.
        let ball = uv_sphere("ball", DVec3::ZERO, 1.0, 24, 12);
        let (topo, pos, pairs) = pairs_of(std::slice::from_ref(&ball));
        check(&topo, &pos, &pairs);
        assert!(pairs.iter().filter(|&&g| g != NO_FACE).count() >= 24 * 10);
        let mut bumpy = ball;
        let n = bumpy.positions.len();
        for (k, p) in bumpy.positions.iter_mut().enumerate().take(n - 1).skip(1) {
            // Ring i, segment j: every other vertex of a ring out by 2 %, the next ring
            // the other way round.
            let (i, j) = ((k - 1) / 24, (k - 1) % 24);
            *p *= 1.0 + 0.02 * ((i + j) % 2) as f64;
        }
        let (_, _, pairs) = pairs_of(&[bumpy]);
        assert!(pairs.iter().all(|&g| g == NO_FACE));

        let (topo, pos, pairs) =
            pairs_of(&[cylinder("can", DVec3::ZERO, 1.0, 2.0, 16, (true, true))]);
        check(&topo, &pos, &pairs);
        let paired = pairs.iter().filter(|&&g| g != NO_FACE).count();
        // 32 side triangles, and 14 + 14 cap triangles, of which 7 pairs a cap.
        assert!(
            paired >= 32 + 2 * 12,
            "{paired} of {} faces paired",
            pairs.len()
        );
    }

    /// Two coplanar triangles that make a concave quadrilateral (a dart), or that are
    /// folded by a little more than the tolerance, stay apart.
    #[test]
    fn darts_and_folds_stay_apart() {
        let tri = |name: &str, pts: [[f64; 3]; 4], d: f64| {
            let mut p = Part::new(name);
            let v: Vec<u32> = pts
                .iter()
                .map(|q| {
                    p.vertex(DVec3::new(
                        q[0],
                        q[1],
                        q[2] + d * (q == &pts[3]) as u8 as f64,
                    ))
                })
                .collect();
            p.quad(v[0], v[1], v[2], v[3]);
            p
        };
        // A dart: the fourth corner inside the triangle's hull side.
        let dart = tri(
            "dart",
            [
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [1.0, 0.3, 0.0],
                [1.0, 2.0, 0.0],
            ],
            0.0,
        );
        let (_, _, pairs) = pairs_of(&[dart]);
        assert!(pairs.iter().all(|&g| g == NO_FACE), "{pairs:?}");
        let square = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let (_, _, pairs) = pairs_of(&[tri("flat", square, 0.0)]);
        assert!(pairs.iter().all(|&g| g != NO_FACE));
        let (_, _, pairs) = pairs_of(&[tri("fold", square, 1e-4)]);
        assert!(pairs.iter().all(|&g| g == NO_FACE));
    }
}
