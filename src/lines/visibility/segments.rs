//! The first step of a view's visibility: its contours projected to the image.
//!
//! In: the view's contour edges (silhouettes and boundaries) and its occlusion buffer.
//! Out: one [`Segment`] per contour edge that can change what is seen (the part in front
//! of the near plane, with its depths and the side its covering face lies on).

use glam::Vec2;

use super::pass::{clip_near, Pass};
use crate::camera::Camera;
use crate::mesh::adjacency::EdgeTopology;

/// A projected contour edge: its image a→b is the part `[tl, th]` of the 3D edge, with
/// homogeneous `w` at the two ends.
#[derive(Clone, Copy)]
pub(super) struct Segment {
    pub a: Vec2,
    pub b: Vec2,
    pub v: [u32; 2],
    /// The view depths of the vertices `v` (depth is affine: at fraction `u` of the
    /// edge it is `d[0] + u·(d[1] − d[0])`).
    pub d: [f32; 2],
    pub tl: f32,
    pub th: f32,
    pub wa: f32,
    pub wb: f32,
    /// The image of the third vertex of the face that lies beside this contour and
    /// covers what is behind it there (a silhouette's front face, a boundary's one
    /// face), where that is clear-cut: the side an edge enters when it is hidden.
    pub cover: Option<Vec2>,
    /// The faces on the covering side: 2 for a silhouette, 1 for a boundary. Crossing
    /// into that side adds them to the quantitative invisibility, crossing out of it
    /// takes them away.
    pub weight: i8,
}

impl Segment {
    /// The view depth at fraction `u` of the (unclipped) 3D edge.
    #[inline]
    pub fn depth_at(&self, u: f32) -> f32 {
        self.d[0] + u * (self.d[1] - self.d[0])
    }

    /// Whether the segment passes within `tol` of image point `p`.
    #[inline]
    pub fn passes_near(&self, p: Vec2, tol: f32) -> bool {
        let ab = self.b - self.a;
        let h = ((p - self.a).dot(ab) / ab.length_squared().max(1e-30)).clamp(0.0, 1.0);
        p.distance_squared(self.a + h * ab) <= tol * tol
    }
}

/// 3D fraction along a projected segment for image fraction `s`, with homogeneous `w`
/// at its ends: `t = s·w_a / ((1 − s)·w_b + s·w_a)` (the identity for orthographic views).
#[inline]
pub(super) fn perspective_t(camera: &Camera, s: f32, wa: f32, wb: f32) -> f32 {
    if camera.is_perspective() {
        s * wa / ((1.0 - s) * wb + s * wa)
    } else {
        s
    }
}

/// Contour edge `e` projected, or `None` where it is behind the near plane or hidden all
/// along.
pub(super) fn project_contour(pass: &Pass, e: u32) -> Option<Segment> {
    let (camera, near) = (pass.camera, pass.tol.near);
    let (mesh, topo) = (pass.scene.mesh, pass.scene.topology);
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
    if pass.occlusion.as_ref().is_some_and(|o| {
        o.hides_segment(a, b, camera.depth(pa), camera.depth(pb), pass.tol.depth_eps)
    }) {
        return None;
    }
    // The covering face: a manifold silhouette's front face, a boundary's face.
    let (cover_face, weight) = match edge.topology {
        _ if pass.options.subset => (None, 0),
        EdgeTopology::Boundary => (Some(edge.faces[0]), 1),
        EdgeTopology::Manifold => {
            let [f0, f1] = edge.faces.map(|f| pass.cls.front[f as usize]);
            match (f0, f1) {
                (true, false) => (Some(edge.faces[0]), 2),
                (false, true) => (Some(edge.faces[1]), 2),
                _ => (None, 0),
            }
        }
        _ => (None, 0),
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
        d: [camera.depth(p), camera.depth(q)],
        tl,
        th,
        wa,
        wb,
        cover,
        weight,
    })
}
