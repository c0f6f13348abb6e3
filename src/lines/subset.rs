//! Stage 4, for a view of some of the objects only: the whole mesh's classification cut
//! down to the faces in play, as a mesh of those faces alone would classify its edges.
//!
//! In: a view's [`Classification`] of the whole mesh, a flag per face (the same for every
//! face of an object), and the edges whose faces belong to more than one object. Out: the
//! same classification with every edge out of play dropped, and each edge that keeps only
//! some of its faces classified again from those: one face left is a boundary, two are a
//! silhouette, crease or border by the rules of [`classify`](super::classify), three or
//! more are a boundary. No edge is self-hidden: the closed component that would hide it
//! may be closed only with faces out of play.

use crate::drawing::{KindSet, LineKind};
use crate::lines::classify::{Candidate, Classification};
use crate::mesh::adjacency::Topology;

/// What a view of some objects draws, beyond the faces in play.
pub struct Restriction<'a> {
    /// Per face: whether it takes part.
    pub in_play: &'a [bool],
    /// The edges whose faces belong to more than one object (sorted).
    pub shared_edges: &'a [u32],
    /// The crease angle (degrees).
    pub crease_deg: f32,
    /// The kinds drawn.
    pub kinds: KindSet,
    /// Per face, its part for borders (empty: no borders drawn).
    pub parts: &'a [u32],
    /// Silhouettes are drawn as a smooth contour (flat mesh silhouettes are no lines).
    pub smooth: bool,
}

impl Restriction<'_> {
    /// `cls` as a mesh of the faces in play alone would have it.
    pub fn apply(&self, topo: &Topology, cls: &mut Classification) {
        let whole = |e: u32| topo.edge_faces(e).all(|f| self.in_play[f as usize]);
        cls.candidates.retain(|c| whole(c.edge));
        for c in &mut cls.candidates {
            c.self_hidden = false;
        }
        cls.contours.retain(|&e| whole(e));
        for &e in self.shared_edges {
            let faces: Vec<u32> = topo
                .edge_faces(e)
                .filter(|&f| self.in_play[f as usize])
                .collect();
            if faces.is_empty() || faces.len() == topo.edge_faces(e).count() {
                continue;
            }
            let Some((kind, angle)) = self.kind_of(topo, &cls.front, e, &faces) else {
                continue;
            };
            if matches!(kind, LineKind::Silhouette | LineKind::Boundary) {
                cls.contours.push(e);
            }
            let drawn = kind != LineKind::Silhouette || !self.smooth || angle >= self.crease_deg;
            if self.kinds.contains(kind) && drawn {
                cls.candidates.push(Candidate {
                    edge: e,
                    kind,
                    self_hidden: false,
                });
            }
        }
        cls.candidates.sort_unstable_by_key(|c| c.edge);
        cls.contours.sort_unstable();
    }

    /// The kind of edge `e` with only `faces` left, and the angle between their normals
    /// (degrees; 0 but for two faces); `None` where it is no line.
    fn kind_of(
        &self,
        topo: &Topology,
        front: &[bool],
        e: u32,
        faces: &[u32],
    ) -> Option<(LineKind, f32)> {
        let &[f0, f1] = faces else {
            return Some((LineKind::Boundary, 0.0));
        };
        let v = topo.edges[e as usize].v;
        // Two faces wound the same way along the edge cannot be oriented together.
        if runs_forward(topo.triangles[f0 as usize], v)
            == runs_forward(topo.triangles[f1 as usize], v)
        {
            return Some((LineKind::Boundary, 0.0));
        }
        let (n0, n1) = (topo.normals[f0 as usize], topo.normals[f1 as usize]);
        let angle = n0.dot(n1).clamp(-1.0, 1.0).acos().to_degrees();
        let kind = if front[f0 as usize] != front[f1 as usize] {
            LineKind::Silhouette
        } else if angle >= self.crease_deg {
            LineKind::Crease
        } else if !self.parts.is_empty() && self.parts[f0 as usize] != self.parts[f1 as usize] {
            LineKind::Border
        } else {
            return None;
        };
        Some((kind, angle))
    }
}

/// Whether triangle `t` runs from `v[0]` to `v[1]` along its edge between them.
fn runs_forward(t: [u32; 3], v: [u32; 2]) -> bool {
    (0..3).any(|k| t[k] == v[0] && t[(k + 1) % 3] == v[1])
}

/// The edges of `topo` whose faces belong to more than one object (`objects`: per face).
pub fn shared_edges(topo: &Topology, objects: &[u32]) -> Vec<u32> {
    (0..topo.edges.len() as u32)
        .filter(|&e| {
            let mut faces = topo.edge_faces(e).map(|f| objects[f as usize]);
            let first = faces.next();
            faces.any(|o| Some(o) != first)
        })
        .collect()
}
