//! Stage 4 — **classify**, per view: which faces face the eye, and which edges are
//! feature lines ([`LineKind`]) in this view.
//!
//! * `silhouette`: one face front-facing, the other not;
//! * `boundary`: one face, more than two (non-manifold), or two with inconsistent winding;
//! * `crease`: the angle between the two face normals is at least the crease angle.
//!
//! An edge that is several of these is reported once, silhouette > boundary > crease.
//! Silhouette and boundary edges are also the *contours*: the only places where the
//! visibility of other lines can change (see [`crate::lines::visibility`]).

use rayon::prelude::*;

use crate::camera::{Camera, EDGE_ON_COS};
pub use crate::drawing::{KindSet, LineKind};
use crate::mesh::adjacency::{EdgeTopology, Topology};
use glam::{DVec3, Vec3};

/// What a [`LineKind::Border`] separates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BorderBy {
    /// Faces of different objects (OBJ `o`/`g`, one per LDraw part). The default.
    #[default]
    Object,
    /// Faces of different materials.
    Material,
}

/// An edge to draw in this view.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    /// Edge id in the [`Topology`].
    pub edge: u32,
    /// Its kind in this view.
    pub kind: LineKind,
    /// Hidden without a ray test: both faces turn away from the eye and belong to a
    /// closed component the eye is outside of, so the component itself covers the edge.
    pub self_hidden: bool,
}

/// The per-view classification.
#[derive(Clone, Debug)]
pub struct Classification {
    /// Per face: faces the eye.
    pub front: Vec<bool>,
    /// Edges to draw (filtered by the requested kinds).
    pub candidates: Vec<Candidate>,
    /// All silhouette and boundary edges of the view, whatever kinds are drawn.
    pub contours: Vec<u32>,
    /// Edges read one by one (the others lie in blocks whose faces' normal cone shows
    /// they hold no line in this view).
    pub edges_classified: usize,
}

/// Faces per block of [`FacingBlocks`].
const FACE_BLOCK: usize = 64;
/// Edges per block of [`FacingBlocks`].
const EDGE_BLOCK: usize = 64;

/// What a block of faces or edges can be decided by, for any view, without reading
/// each of them: built once per mesh. Faces and edges come in the welder's spatial
/// order, so a block of 64 is a small patch of the surface, and where a view's
/// silhouette does not pass through it, all its faces face the same way.
#[derive(Clone, Debug)]
pub struct FacingBlocks {
    faces: Vec<Cone>,
    edges: Vec<EdgeBlock>,
}

/// A block of edges: the cone of its faces, and what else could make one of them a line.
#[derive(Clone, Copy, Debug)]
struct EdgeBlock {
    cone: Cone,
    /// Some edge is a boundary, non-manifold or inconsistently wound.
    special: bool,
    /// The largest dihedral angle of its manifold edges.
    max_dihedral: f32,
}

/// The normals of some faces bound by a cone (unit `axis`, half-angle θ as its cosine
/// and sine), and the points the faces' facing is tested at bound by a sphere. No
/// bound where `axis` is zero (a degenerate face, or normals spread over a hemisphere).
#[derive(Clone, Copy, Debug)]
struct Cone {
    axis: Vec3,
    cos: f32,
    sin: f32,
    centre: Vec3,
    radius: f32,
}

/// How far inside [`EDGE_ON_COS`] a cone's bound must be to decide: far more than the
/// rounding of [`Camera::is_front_facing`]'s dot product of unit vectors.
const CONE_MARGIN: f32 = 1e-4;

impl Cone {
    const NONE: Cone = Cone {
        axis: Vec3::ZERO,
        cos: 0.0,
        sin: 1.0,
        centre: Vec3::ZERO,
        radius: 0.0,
    };

    /// The cone of `faces`' normals, with the sphere of the points
    /// [`Camera::is_front_facing`] is asked at (each face's first corner).
    fn of_faces(
        topo: &Topology,
        positions: &[Vec3],
        faces: impl Iterator<Item = usize> + Clone,
    ) -> Cone {
        Cone::of(faces.map(|f| (topo.normals[f], positions[topo.triangles[f][0] as usize])))
    }

    /// The cone of some faces' normals and the sphere of their points, given as
    /// `(normal, point)`.
    fn of(faces: impl Iterator<Item = (Vec3, Vec3)> + Clone) -> Cone {
        let mut sum = DVec3::ZERO;
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (n, p) in faces.clone() {
            let unit = (n.length_squared() - 1.0).abs() < 1e-3;
            if !unit || !p.is_finite() {
                return Cone::NONE;
            }
            sum += n.as_dvec3();
            (lo, hi) = (lo.min(p), hi.max(p));
        }
        let axis = sum.normalize_or_zero();
        if axis == DVec3::ZERO {
            return Cone::NONE;
        }
        let cos = faces
            .clone()
            .map(|(n, _)| axis.dot(n.as_dvec3()))
            .fold(1.0f64, f64::min);
        // Over about 84° the bound decides too little to be worth testing.
        if cos < 0.1 {
            return Cone::NONE;
        }
        let centre = ((lo + hi) * 0.5).as_dvec3();
        let radius = faces
            .map(|(_, p)| centre.distance(p.as_dvec3()))
            .fold(0.0f64, f64::max);
        // Rounded outward: the cone a little wider, the sphere a little larger.
        let cos = cos - 1e-6;
        Cone {
            axis: axis.as_vec3(),
            cos: cos as f32,
            sin: ((1.0 - cos * cos).sqrt() + 1e-6) as f32,
            centre: centre.as_vec3(),
            radius: (radius * (1.0 + 1e-6) + 1e-6 * centre.length()) as f32,
        }
    }

    /// `Some(true)` where every face of the cone faces the eye of `camera` by
    /// [`Camera::is_front_facing`], `Some(false)` where none does, `None` where that
    /// takes looking at each.
    fn facing(&self, camera: &Camera) -> Option<bool> {
        if self.axis == Vec3::ZERO {
            return None;
        }
        // The direction to the eye, and how far it turns over the sphere (ψ).
        let (d, cos, sin) = if camera.is_perspective() {
            let v = camera.eye - self.centre;
            let dist = v.length();
            if dist <= 2.0 * self.radius || dist == 0.0 {
                return None;
            }
            let (sin_psi, cos_psi) = (
                self.radius / dist,
                (1.0 - (self.radius / dist).powi(2)).sqrt(),
            );
            // θ + ψ.
            let cos = self.cos * cos_psi - self.sin * sin_psi;
            let sin = self.sin * cos_psi + self.cos * sin_psi;
            (v / dist, cos, sin)
        } else {
            (-camera.forward, self.cos, self.sin)
        };
        if cos <= 0.0 {
            return None;
        }
        // φ, the angle between the axis and the direction to the eye: its cosine and
        // sine each computed directly (the sine from the cross product keeps its
        // precision near 0).
        let (cos_phi, sin_phi) = (self.axis.dot(d), self.axis.cross(d).length());
        // The least n·d over the cone, cos(φ + θ), and the most, cos(max(φ − θ, 0)).
        let least = cos_phi * cos - sin_phi * sin;
        if least > EDGE_ON_COS + CONE_MARGIN {
            return Some(true);
        }
        let most = if cos_phi >= cos {
            1.0
        } else {
            cos_phi * cos + sin_phi * sin
        };
        (most < EDGE_ON_COS - CONE_MARGIN).then_some(false)
    }
}

impl EdgeBlock {
    /// Whether the block holds no line in `camera`'s view (at crease angle
    /// `crease_deg`, no borders drawn): no boundary, no crease, and all its faces facing
    /// one way.
    fn holds_no_line(&self, camera: &Camera, crease_deg: f32) -> bool {
        !self.special && self.max_dihedral < crease_deg && self.cone.facing(camera).is_some()
    }
}

impl FacingBlocks {
    /// The blocks of `topo`'s faces and edges.
    pub fn new(topo: &Topology, positions: &[Vec3]) -> FacingBlocks {
        let nf = topo.triangles.len();
        let faces = (0..nf.div_ceil(FACE_BLOCK))
            .into_par_iter()
            .map(|b| {
                Cone::of_faces(
                    topo,
                    positions,
                    b * FACE_BLOCK..((b + 1) * FACE_BLOCK).min(nf),
                )
            })
            .collect();
        let edges = topo
            .edges
            .par_chunks(EDGE_BLOCK)
            .enumerate()
            .map(|(b, edges)| {
                let first = b * EDGE_BLOCK;
                let special = edges.iter().any(|e| e.topology != EdgeTopology::Manifold);
                let max_dihedral = (first..first + edges.len())
                    .map(|i| topo.dihedral_deg[i])
                    .fold(f32::NEG_INFINITY, f32::max);
                let cone = if special {
                    Cone::NONE
                } else {
                    Cone::of_faces(
                        topo,
                        positions,
                        edges.iter().flat_map(|e| e.faces.map(|f| f as usize)),
                    )
                };
                EdgeBlock {
                    cone,
                    special,
                    max_dihedral,
                }
            })
            .collect();
        FacingBlocks { faces, edges }
    }

    /// How many faces, and how many edges, `camera`'s view decides by whole blocks
    /// (crease angle `crease_deg`, no borders): a measure of what the blocks save.
    pub fn decided(&self, camera: &Camera, crease_deg: f32) -> (usize, usize) {
        let faces = self
            .faces
            .iter()
            .filter(|c| c.facing(camera).is_some())
            .count();
        let edges = self
            .edges
            .iter()
            .filter(|e| e.holds_no_line(camera, crease_deg))
            .count();
        (faces * FACE_BLOCK, edges * EDGE_BLOCK)
    }
}

/// Classifies every edge for `camera`. `crease_deg` is the crease threshold, `kinds` the
/// kinds to draw. `eye_outside` tells, per component, whether the eye is certainly
/// outside it (for the self-hidden shortcut).
///
/// `parts` gives each face's part (object or material) for [`LineKind::Border`]: an edge
/// that is no other kind is a border where its two faces' parts differ.
///
/// `smooth`: the silhouette is drawn as a smooth contour ([`crate::lines::contour`]), so mesh
/// silhouette edges flatter than the crease angle are no candidates (they stay contours,
/// where other lines' visibility changes). Sharp ones — a cylinder's rim seen edge-on —
/// are still drawn.
///
/// `blocks`, built once for `topo` ([`FacingBlocks::new`]), lets whole blocks of faces
/// and edges be decided at once; the answer is the same with or without them.
#[allow(clippy::too_many_arguments)]
pub fn classify(
    topo: &Topology,
    positions: &[Vec3],
    camera: &Camera,
    crease_deg: f32,
    kinds: KindSet,
    eye_outside: &[bool],
    parts: &[u32],
    smooth: bool,
    blocks: Option<&FacingBlocks>,
) -> Classification {
    classify_impl(
        topo,
        positions,
        camera,
        crease_deg,
        kinds,
        eye_outside,
        false,
        parts,
        smooth,
        blocks,
    )
}

/// Like [`classify`], but *every* edge is a candidate (for pictures of the whole mesh,
/// such as the inspection view). Edges that are no feature line get the kind
/// [`LineKind::Crease`]; callers that need to tell them apart look at the dihedral angle.
pub fn classify_every_edge(
    topo: &Topology,
    positions: &[Vec3],
    camera: &Camera,
    crease_deg: f32,
    eye_outside: &[bool],
) -> Classification {
    classify_impl(
        topo,
        positions,
        camera,
        crease_deg,
        KindSet::ALL,
        eye_outside,
        true,
        &[],
        false,
        None,
    )
}

#[allow(clippy::too_many_arguments)]
fn classify_impl(
    topo: &Topology,
    positions: &[Vec3],
    camera: &Camera,
    crease_deg: f32,
    kinds: KindSet,
    eye_outside: &[bool],
    every_edge: bool,
    parts: &[u32],
    smooth: bool,
    blocks: Option<&FacingBlocks>,
) -> Classification {
    let borders = kinds.contains(LineKind::Border) && parts.len() == topo.triangles.len();
    let face_front = |f: usize| {
        // (An orthographic view needs only the normals.)
        let p = if camera.is_perspective() {
            positions[topo.triangles[f][0] as usize]
        } else {
            Vec3::ZERO
        };
        camera.is_front_facing(topo.normals[f], p)
    };
    let mut front = vec![false; topo.triangles.len()];
    front
        .par_chunks_mut(FACE_BLOCK)
        .enumerate()
        .for_each(|(b, out)| {
            let start = b * FACE_BLOCK;
            match blocks.and_then(|bl| bl.faces[b].facing(camera)) {
                Some(all) => out.fill(all),
                None => out
                    .iter_mut()
                    .enumerate()
                    .for_each(|(k, f)| *f = face_front(start + k)),
            }
        });
    // A block of edges with no boundary, no crease and no border among them, whose faces
    // all face the eye or all face away, holds no line.
    let skip = |b: usize| {
        let Some(bl) = blocks else { return false };
        !every_edge && !borders && bl.edges[b].holds_no_line(camera, crease_deg)
    };
    // Per block of edges, in parallel: its candidates and contours, in edge order.
    const BLOCK: usize = 1 << 14;
    const _: () = assert!(BLOCK.is_multiple_of(EDGE_BLOCK));
    let blocks: Vec<(Vec<Candidate>, Vec<u32>, usize)> = topo
        .edges
        .par_chunks(BLOCK)
        .enumerate()
        .map(|(b, edges)| {
            let mut candidates = Vec::new();
            let mut contours = Vec::new();
            let mut read = 0;
            for (s, edges) in edges.chunks(EDGE_BLOCK).enumerate() {
                let first = b * BLOCK + s * EDGE_BLOCK;
                if skip(first / EDGE_BLOCK) {
                    continue;
                }
                read += edges.len();
                for (k, e) in edges.iter().enumerate() {
                    let id = first + k;
                    let (kind, self_hidden) = match e.topology {
                        EdgeTopology::Boundary
                        | EdgeTopology::NonManifold
                        | EdgeTopology::Inconsistent => (LineKind::Boundary, false),
                        EdgeTopology::Manifold => {
                            let (f0, f1) = (e.faces[0] as usize, e.faces[1] as usize);
                            // Both faces turned away (they agree, or this would be a
                            // silhouette).
                            let self_hidden = || {
                                let comp = topo.component[f0] as usize;
                                !front[f0] && topo.component_closed[comp] && eye_outside[comp]
                            };
                            if front[f0] != front[f1] {
                                (LineKind::Silhouette, false)
                            } else if every_edge || topo.dihedral_deg[id] >= crease_deg {
                                (LineKind::Crease, self_hidden())
                            } else if borders && parts[f0] != parts[f1] {
                                (LineKind::Border, self_hidden())
                            } else {
                                continue;
                            }
                        }
                    };
                    if matches!(kind, LineKind::Silhouette | LineKind::Boundary) {
                        contours.push(id as u32);
                    }
                    // In smooth mode a smooth silhouette edge is a contour, not a line.
                    let drawn = kind != LineKind::Silhouette
                        || !smooth
                        || topo.dihedral_deg[id] >= crease_deg;
                    if kinds.contains(kind) && drawn {
                        candidates.push(Candidate {
                            edge: id as u32,
                            kind,
                            self_hidden,
                        });
                    }
                }
            }
            (candidates, contours, read)
        })
        .collect();
    let mut candidates = Vec::with_capacity(blocks.iter().map(|b| b.0.len()).sum());
    let mut contours = Vec::with_capacity(blocks.iter().map(|b| b.1.len()).sum());
    let mut edges_classified = 0;
    for (c, k, read) in blocks {
        candidates.extend(c);
        contours.extend(k);
        edges_classified += read;
    }
    Classification {
        front,
        candidates,
        contours,
        edges_classified,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::CameraOptions;
    use crate::util::test_rng::Lcg;
    use glam::DVec3;

    fn rng(seed: &mut Lcg) -> f32 {
        seed.f32()
    }

    fn unit(seed: &mut Lcg) -> Vec3 {
        loop {
            let v = Vec3::new(rng(seed), rng(seed), rng(seed)) * 2.0 - 1.0;
            if v.length_squared() > 0.01 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }

    /// Whatever a cone decides, every face in it agrees with, face by face: random
    /// cones of normals (the rim included) and spheres of points, against orthographic
    /// and perspective cameras, many of them looking along the cone's rim, where the
    /// facing flips. And clear cases are decided.
    #[test]
    fn a_cones_answer_is_each_faces_answer() {
        let mut seed = Lcg(7);
        let box_ = [Vec3::splat(-1.0), Vec3::splat(1.0)];
        let (mut decided, mut tried) = (0, 0);
        for round in 0..3000 {
            let axis = unit(&mut seed);
            let half = rng(&mut seed) * 1.4;
            // A frame around the axis.
            let side = axis.any_orthonormal_vector();
            let faces: Vec<(Vec3, Vec3)> = (0..40)
                .map(|k| {
                    // Half of them on the rim.
                    let a = if k % 2 == 0 {
                        half
                    } else {
                        half * rng(&mut seed)
                    };
                    let turn = glam::Quat::from_axis_angle(axis, rng(&mut seed) * 6.3);
                    let n = glam::Quat::from_axis_angle(turn * side, a) * axis;
                    let p = (unit(&mut seed) * rng(&mut seed) * 0.3) + Vec3::new(0.2, -0.1, 0.3);
                    (n.normalize(), p)
                })
                .collect();
            let cone = Cone::of(faces.iter().copied());
            // Eyes: most of them at right angles to the rim's normals.
            let rim = faces[(round % 20) * 2].0;
            let toward = if round % 3 == 0 {
                unit(&mut seed)
            } else {
                (rim.any_orthonormal_vector() + rim * (rng(&mut seed) - 0.5) * 1e-3).normalize()
            };
            let dist = [0.7, 1.5, 4.0, 50.0][round % 4];
            let options = CameraOptions {
                eye: Some((toward * dist).as_dvec3()),
                perspective_fov_deg: (round % 2 == 0).then_some(60.0),
                ..Default::default()
            };
            let Ok(cam) = Camera::new(&options, &box_, DVec3::ZERO, 3.5) else {
                continue;
            };
            tried += 1;
            if let Some(all) = cone.facing(&cam) {
                decided += 1;
                for &(n, p) in &faces {
                    assert_eq!(cam.is_front_facing(n, p), all, "round {round}");
                }
            }
        }
        // Most eyes look along a rim, where nothing can be decided; of the others,
        // those outside the cones' band are.
        assert!(decided * 12 > tried, "{decided} of {tried}");
    }
}
