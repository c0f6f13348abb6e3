//! The id space of a view's candidate lines: mesh edges, then intersection segments,
//! then the view's smooth contour segments, and their end points likewise.
//!
//! In: the [`Scene`], the model's [`IntersectionLines`] and the view's
//! [`SmoothContours`]. Out: [`Lines`], which answers for any line id where it comes
//! from, its end points, the faces its rays ignore ([`Own`]), where it pierces the
//! surface, and whether a point on it is seen. Visibility and chaining see only ids.

use glam::{Vec3, Vec3A};
use obvhs::ray::Ray;

use crate::camera::Camera;
use crate::lines::contour::SmoothContours;
use crate::lines::scene::{IntersectionLines, Scene};
use crate::mesh::adjacency::EdgeTopology;
use crate::mesh::bvh::intersect;

/// The faces a line's own rays ignore (see [`Lines::own`]).
#[derive(Clone, Debug)]
pub enum Own {
    /// Two faces ([`NO_FACE`](crate::NO_FACE) for none).
    Two([u32; 2]),
    /// The faces of a non-manifold edge.
    Faces(Vec<u32>),
    /// Every face touching one of these vertices, and every hit nearer than `near`.
    Ring {
        /// The vertices of the face a smooth contour segment crosses.
        vertices: [u32; 3],
        /// The radius of the surface around it that the rays ignore.
        near: f32,
    },
}

/// The rays of a smooth contour segment ignore the surface within this many times the
/// longest edge of its face: near the contour the ray grazes the surface it was
/// interpolated from, which lies up to a chord error in front of the curve, and leaves
/// it within about an edge length on a smooth surface (two on the noisy ones).
pub const SMOOTH_NEAR_EDGES: f32 = 4.0;

/// [`SMOOTH_NEAR_EDGES`] for a surface smoothed at a feature size of at least half its
/// median edge ([`crate::mesh::smooth`]): there the interpolated normals agree with the faces' up
/// to the chord error, so the curve leaves the surface it was interpolated from within
/// an edge.
pub const SMOOTHED_NEAR_EDGES: f32 = 1.0;

/// Where a line of a view comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineSource {
    /// A mesh edge (its id in the [`Topology`](crate::mesh::adjacency::Topology)).
    Edge(u32),
    /// An intersection segment (its index in [`IntersectionLines::lines`]).
    Intersection(u32),
    /// A smooth contour segment of this view (its index in [`SmoothContours`]).
    Smooth(u32),
}

/// The lines one view can draw and their end points, in one id space: line ids count
/// the mesh's edges, then the intersection segments, then this view's smooth contour
/// segments; point ids the mesh's vertices, then the intersection points, then the
/// smooth contour's points. Visibility and chaining see only ids.
pub struct Lines<'a> {
    /// The prepared mesh the lines lie on.
    pub scene: Scene<'a>,
    intersections: Option<&'a IntersectionLines>,
    smooth: Option<&'a SmoothContours>,
    /// First intersection and first smooth line id.
    line_base: [u32; 2],
    /// First intersection and first smooth point id.
    point_base: [u32; 2],
    /// How many edge lengths of surface around a smooth contour segment its rays
    /// ignore.
    near_edges: f32,
}

impl<'a> Lines<'a> {
    /// The lines of `scene`, with its intersection segments and a view's smooth contour
    /// where given.
    pub fn new(
        scene: Scene<'a>,
        intersections: Option<&'a IntersectionLines>,
        smooth: Option<&'a SmoothContours>,
    ) -> Lines<'a> {
        let (ne, nv) = (
            scene.topology.edges.len() as u32,
            scene.mesh.positions.len() as u32,
        );
        let (ni, nip) = intersections.map_or((0, 0), |ix| {
            (ix.lines.ends.len() as u32, ix.lines.points.len() as u32)
        });
        Lines {
            scene,
            intersections,
            smooth,
            line_base: [ne, ne + ni],
            point_base: [nv, nv + nip],
            near_edges: SMOOTH_NEAR_EDGES,
        }
    }

    /// The same lines, the rays of smooth contour segments ignoring the surface within
    /// `edges` edge lengths instead of [`SMOOTH_NEAR_EDGES`].
    pub fn with_near_edges(self, edges: f32) -> Lines<'a> {
        Lines {
            near_edges: edges,
            ..self
        }
    }

    /// The ids of the intersection segments.
    pub fn intersection_ids(&self) -> std::ops::Range<u32> {
        self.line_base[0]..self.line_base[1]
    }

    /// The ids of the smooth contour segments.
    pub fn smooth_ids(&self) -> std::ops::Range<u32> {
        let n = self.smooth.map_or(0, |s| s.ends.len() as u32);
        self.line_base[1]..self.line_base[1] + n
    }

    /// Where line `id` comes from.
    #[inline]
    pub fn source(&self, id: u32) -> LineSource {
        if id < self.line_base[0] {
            LineSource::Edge(id)
        } else if id < self.line_base[1] {
            LineSource::Intersection(id - self.line_base[0])
        } else {
            LineSource::Smooth(id - self.line_base[1])
        }
    }

    fn ix(&self) -> &'a IntersectionLines {
        self.intersections
            .expect("an intersection id without intersections")
    }

    fn sm(&self) -> &'a SmoothContours {
        self.smooth
            .expect("a smooth contour id without a smooth contour")
    }

    /// The end points of line `id` (point ids).
    #[inline]
    pub fn ends(&self, id: u32) -> [u32; 2] {
        match self.source(id) {
            LineSource::Edge(e) => self.scene.topology.edges[e as usize].v,
            LineSource::Intersection(k) => {
                self.ix().lines.ends[k as usize].map(|p| p + self.point_base[0])
            }
            LineSource::Smooth(k) => self.sm().ends[k as usize].map(|p| p + self.point_base[1]),
        }
    }

    /// The position of point `id` (centred frame).
    #[inline]
    pub fn point(&self, id: u32) -> Vec3 {
        if id < self.point_base[0] {
            self.scene.mesh.positions[id as usize]
        } else if id < self.point_base[1] {
            self.ix().lines.points[(id - self.point_base[0]) as usize]
        } else {
            self.sm().points[(id - self.point_base[1]) as usize]
        }
    }

    /// A face line `id` lies on (for an edge, its first, or its first in play where some
    /// faces are out of play; for an intersection segment,
    /// the first of its two triangles; for a smooth segment, the face it crosses).
    #[inline]
    pub fn face(&self, id: u32) -> u32 {
        match self.source(id) {
            LineSource::Edge(e) if self.scene.is_subset() => {
                let scene = &self.scene;
                let mut faces = scene.topology.edge_faces(e);
                let first = faces.next().unwrap_or(crate::mesh::adjacency::NO_FACE);
                std::iter::once(first)
                    .chain(faces)
                    .find(|&f| scene.in_play(f))
                    .unwrap_or(first)
            }
            LineSource::Edge(e) => {
                let f = self.scene.topology.edges[e as usize].faces;
                if f[0] != crate::mesh::adjacency::NO_FACE {
                    f[0]
                } else {
                    f[1]
                }
            }
            LineSource::Intersection(k) => self.ix().lines.faces[k as usize][0],
            LineSource::Smooth(k) => self.sm().faces[k as usize],
        }
    }

    /// Whether line `id` lies on faces in play only (see
    /// [`Scene::with_faces_in_play`]): an intersection segment's two triangles, a smooth
    /// segment's face, an edge's faces.
    pub fn lies_in_play(&self, id: u32) -> bool {
        let scene = &self.scene;
        match self.source(id) {
            LineSource::Edge(e) => scene.topology.edge_faces(e).all(|f| scene.in_play(f)),
            LineSource::Intersection(k) => self.ix().lines.faces[k as usize]
                .iter()
                .all(|&f| scene.in_play(f)),
            LineSource::Smooth(k) => scene.in_play(self.sm().faces[k as usize]),
        }
    }

    /// The end positions of line `id`.
    #[inline]
    pub fn points(&self, id: u32) -> (Vec3, Vec3) {
        let [a, b] = self.ends(id);
        (self.point(a), self.point(b))
    }

    /// Calls `f` with the parameters along line `id` where it pierces a triangle it does
    /// not lie on (mesh edges and intersection segments: found once and kept; smooth
    /// contour segments: per view, ignoring the faces around their own).
    pub fn with_piercings<R>(&self, id: u32, f: impl FnOnce(&[f32]) -> R) -> R {
        let scene = self.scene;
        match self.source(id) {
            LineSource::Edge(e) => scene.with_piercings(e, f),
            LineSource::Intersection(k) => {
                let ix = self.ix();
                ix.piercings.with(
                    k,
                    || {
                        let (p, q) = self.points(id);
                        let faces = ix.lines.faces[k as usize];
                        let mut ts = scene.segment_piercings(p, q, 0.0, |f| faces.contains(&f));
                        ts.retain(|&t| t > 0.0 && t < 1.0);
                        ts
                    },
                    f,
                )
            }
            LineSource::Smooth(k) => {
                let (p, q) = self.points(id);
                let ring = self.ring(k);
                let mut ts = match self.intersections {
                    // Only a triangle that passes through the segment's face can pierce
                    // it: the intersection lines list them (all of them: a view with
                    // smooth contours finds every intersection line).
                    Some(ix) => {
                        let ray = Ray::new(Vec3A::from(p), Vec3A::from(q - p), 0.0, 1.0);
                        ix.crossing(self.sm().faces[k as usize])
                            .filter(|&g| !self.in_ring(g, ring))
                            .map(|g| intersect(&scene.triangle(g), &ray))
                            .filter(|t| t.is_finite())
                            .collect()
                    }
                    None => scene.segment_piercings(p, q, 0.0, |g| self.in_ring(g, ring)),
                };
                ts.retain(|&t| t > 0.0 && t < 1.0);
                f(&ts)
            }
        }
    }

    /// The vertices of the face smooth segment `k` crosses.
    fn ring(&self, k: u32) -> [u32; 3] {
        self.scene.topology.triangles[self.sm().faces[k as usize] as usize]
    }

    /// Whether face `f` touches one of the vertices `ring`.
    #[inline]
    fn in_ring(&self, f: u32, ring: [u32; 3]) -> bool {
        let t = self.scene.topology.triangles[f as usize];
        t.iter().any(|v| ring.contains(v))
    }

    /// What the rays from line `id` ignore: the faces the line lies on — an edge's
    /// faces, an intersection segment's two triangles — and for a smooth contour segment
    /// every face touching the face it crosses and the surface within
    /// [`SMOOTH_NEAR_EDGES`] edge lengths, or as [`Lines::with_near_edges`] says (the
    /// surface the curve was interpolated across must not hide it).
    pub fn own(&self, id: u32) -> Own {
        let topo = &self.scene.topology;
        match self.source(id) {
            LineSource::Edge(e) => {
                let edge = &topo.edges[e as usize];
                if edge.topology == EdgeTopology::NonManifold {
                    Own::Faces(topo.edge_faces(e).collect())
                } else {
                    Own::Two(edge.faces)
                }
            }
            LineSource::Intersection(k) => Own::Two(self.ix().lines.faces[k as usize]),
            LineSource::Smooth(k) => {
                let vertices = self.ring(k);
                let [a, b, c] = vertices.map(|v| self.scene.mesh.positions[v as usize]);
                let longest = a.distance(b).max(b.distance(c)).max(c.distance(a));
                Own::Ring {
                    vertices,
                    near: self.near_edges * longest,
                }
            }
        }
    }

    /// Whether point `p` on a line whose rays ignore `own` is clearly seen
    /// ([`Scene::clearly_seen`]); `None` when in doubt, and for smooth contours (whose
    /// rays skip the surface near them).
    pub fn clearly_seen(&self, cam: &Camera, own: &Own, p: Vec3) -> Option<bool> {
        let scene = self.scene;
        match own {
            Own::Two(two) => scene.clearly_seen(cam, p, |f| two.contains(&f)),
            Own::Faces(faces) => scene.clearly_seen(cam, p, |f| faces.contains(&f)),
            Own::Ring { .. } => None,
        }
    }

    /// How many front-facing surfaces lie between point `p`, on a line whose rays ignore
    /// `own`, and the eye, up to `limit` ([`Scene::front_surfaces_between`]).
    pub fn front_surfaces(&self, cam: &Camera, own: &Own, p: Vec3, limit: u32) -> u32 {
        let scene = self.scene;
        match own {
            Own::Two(two) => scene.front_surfaces_between(cam, p, 0.0, |f| two.contains(&f), limit),
            Own::Faces(faces) => {
                scene.front_surfaces_between(cam, p, 0.0, |f| faces.contains(&f), limit)
            }
            Own::Ring { vertices, near } => {
                scene.front_surfaces_between(cam, p, *near, |f| self.in_ring(f, *vertices), limit)
            }
        }
    }

    /// Whether point `p` on a line whose rays ignore `own` is seen from the eye.
    pub fn is_visible(&self, cam: &Camera, own: &Own, p: Vec3) -> bool {
        let scene = self.scene;
        match own {
            Own::Two(two) => scene.is_visible_ignoring(cam, p, 0.0, |f| two.contains(&f)),
            Own::Faces(faces) => scene.is_visible_ignoring(cam, p, 0.0, |f| faces.contains(&f)),
            Own::Ring { vertices, near } => {
                scene.is_visible_ignoring(cam, p, *near, |f| self.in_ring(f, *vertices))
            }
        }
    }
}
