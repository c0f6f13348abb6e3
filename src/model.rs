//! The reusable worker: a mesh preprocessed once (welded, edge table, BVH) and asked for
//! any number of views.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::adjacency::{EdgeTopology, Topology};
use crate::bvh::MeshBvh;
use crate::camera::{Camera, CameraOptions};
use crate::classify::{classify, BorderBy, Candidate, KindSet, LineKind};
use crate::contour::{smooth_contours, Contours, SmoothContours, Wedges};
use crate::drawing::{CameraInfo, Drawing, Stats, Timings};
use crate::error::Result;
use crate::intersect::Intersections;
use crate::load::{load_mesh_with_progress, Mesh};
use crate::output::HiddenLines;
use crate::visibility::{resolve, Occlusion, RAY_OFFSET_REL};
use crate::weld::{weld, WeldOptions, WeldedMesh};

/// Which lines a view draws. Defaults: crease angle 40°, hidden lines left out, all kinds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineOptions {
    /// Minimum dihedral angle (between face normals, degrees) of a crease. Default: 40.
    pub crease_angle_deg: f32,
    /// Hidden lines: left out, or kept (dashed or shown) in the drawing. Default: hide.
    pub hidden: HiddenLines,
    /// Kinds to draw. Default: all.
    pub kinds: KindSet,
    /// Polylines shorter than this in the image (pixels) are left out — the specks that
    /// scan noise makes (tiny, exact silhouette loops). Default: 0 (keep everything).
    pub min_length_px: f32,
    /// Prove pieces hidden with an occlusion buffer before casting rays (the same
    /// drawing, sooner). Default: [`Occlusion::Auto`].
    pub occlusion: Occlusion,
    /// What [`LineKind::Border`] lines separate. Default: objects.
    ///
    /// [`LineKind::Border`]: crate::LineKind::Border
    pub border_by: BorderBy,
    /// Silhouettes along mesh edges, or smooth across faces. Default: mesh.
    pub contours: Contours,
    /// Chains stop where one object (part) meets another and every polyline names its
    /// object, so that outputs can group lines by part. Default: false.
    pub group_by_object: bool,
    /// Pieces that meet at a vertex where nothing changes share one ray, and (without
    /// the occlusion buffer) one counting ray decides every piece its count can be
    /// carried to (see [`crate::visibility`]); off, every piece casts its own. The same
    /// drawing up to pieces whose own ray is numerically doubtful; off is for checking.
    /// Default: true.
    pub shared_rays: bool,
    /// Checking: every piece a shortcut decided (a shared ray, a carried count, a
    /// crossing, the occlusion buffer) also casts its own ray and counting ray, and
    /// [`Stats::shortcut_disagreements`](crate::Stats) counts those whose answer differs
    /// from their own ray where their own count is clear-cut. Slow; for tests. Default:
    /// false.
    pub check_shortcuts: bool,
}

impl Default for LineOptions {
    fn default() -> Self {
        LineOptions {
            crease_angle_deg: 40.0,
            hidden: HiddenLines::Hide,
            kinds: KindSet::default(),
            min_length_px: 0.0,
            occlusion: Occlusion::Auto,
            border_by: BorderBy::Object,
            contours: Contours::Mesh,
            group_by_object: false,
            shared_rays: true,
            check_shortcuts: false,
        }
    }
}

/// A mesh ready to be drawn from any view.
pub struct Model {
    /// The welded, centred mesh.
    pub mesh: WeldedMesh,
    /// Its edge table, repaired winding and dihedral angles.
    pub topology: Topology,
    /// BVH over `topology.triangles` (face ids are theirs).
    pub bvh: MeshBvh,
    /// Per component: bounds, for "is the eye outside?".
    component_bounds: Vec<(Vec3, Vec3)>,
    /// Where each edge pierces other triangles: view-independent, computed the first
    /// time a view asks for the edge and kept for all later views.
    piercings: PiercingCache,
    /// The intersection lines, computed the first time a view asks for them.
    intersections: std::sync::OnceLock<IntersectionLines>,
    /// The faces around each vertex, built the first time a view asks.
    vertex_faces: std::sync::OnceLock<crate::adjacency::VertexFaces>,
    /// Boxes around runs of vertices, for fitting views.
    point_bounds: crate::camera::PointBounds,
    /// Cones of normals over blocks of faces and edges, for classifying views.
    facing: crate::classify::FacingBlocks,
    /// Per-corner normals for the last crease angle smooth contours were drawn with.
    wedges: Mutex<Option<Arc<Wedges>>>,
    /// Unique in the process: what caches of this model's data (the GPU's fill
    /// buffers) are keyed by.
    id: u64,
    /// Mesh counts (the per-view ones are filled in by [`Model::draw`]).
    pub stats: Stats,
}

impl Model {
    /// Loads and preprocesses an OBJ file.
    pub fn open(path: &Path, weld_options: &WeldOptions) -> Result<Model> {
        Model::open_with(path, weld_options, |_| {})
    }

    /// [`Model::open`], calling `on_welded` with the welded mesh as soon as it is there,
    /// before the edge table and the BVH are built (the viewer shows its fill then).
    pub fn open_with(
        path: &Path,
        weld_options: &WeldOptions,
        on_welded: impl FnOnce(&WeldedMesh),
    ) -> Result<Model> {
        Model::open_with_progress(path, weld_options, &Default::default(), on_welded)
    }

    /// [`Model::open_with`], adding to `progress` the bytes of the file parsed so far.
    pub fn open_with_progress(
        path: &Path,
        weld_options: &WeldOptions,
        progress: &std::sync::atomic::AtomicU64,
        on_welded: impl FnOnce(&WeldedMesh),
    ) -> Result<Model> {
        let t = Instant::now();
        let mesh = load_mesh_with_progress(path, progress)?;
        let load = ms(t.elapsed());
        let t = Instant::now();
        let welded = weld(&mesh, weld_options)?;
        let weld_ms = ms(t.elapsed());
        let input = (mesh.positions.len(), mesh.degenerate_triangles);
        // The file's own triangle soup is not needed past welding: free it before the
        // edge table and the BVH take their memory.
        drop(mesh);
        on_welded(&welded);
        let mut model = Model::from_welded(welded, input)?;
        model.stats.timings_ms.load = load;
        model.stats.timings_ms.weld = weld_ms;
        Ok(model)
    }

    /// Preprocesses a loaded mesh: weld, adjacency, BVH.
    pub fn new(mesh: &Mesh, weld_options: &WeldOptions) -> Result<Model> {
        let t = Instant::now();
        let welded = weld(mesh, weld_options)?;
        let weld_ms = ms(t.elapsed());
        let mut model =
            Model::from_welded(welded, (mesh.positions.len(), mesh.degenerate_triangles))?;
        model.stats.timings_ms.weld = weld_ms;
        Ok(model)
    }

    /// Edge table and BVH of a welded mesh; `input` is the (vertex, zero-area triangle)
    /// counts of the mesh it was welded from, for the stats.
    fn from_welded(welded: WeldedMesh, input: (usize, usize)) -> Result<Model> {
        let mut timings = Timings::default();

        // The BVH only needs the welded triangles (winding does not matter to it), so it
        // is built while the edge table is sorted and the winding repaired.
        // The edge table is the shorter of the two: the per-view blocks of facing and
        // of the points, and the components' bounds, are built after it, while the BVH
        // still is.
        let ((topology, adjacency_ms, facing, point_bounds, component_bounds), (bvh, bvh_ms)) =
            rayon::join(
                || {
                    let t = Instant::now();
                    let topology = Topology::new(&welded);
                    let adjacency_ms = ms(t.elapsed());
                    let facing = crate::classify::FacingBlocks::new(&topology, &welded.positions);
                    let points = crate::camera::PointBounds::new(&welded.positions);
                    let component_bounds = component_bounds(&topology, &welded.positions);
                    (topology, adjacency_ms, facing, points, component_bounds)
                },
                || {
                    let t = Instant::now();
                    let bvh = MeshBvh::new(&welded.positions, &welded.triangles);
                    (bvh, ms(t.elapsed()))
                },
            );
        timings.adjacency = adjacency_ms;
        timings.bvh = bvh_ms;

        let [boundary, _, inconsistent, nonmanifold] = topology.edge_counts();
        let stats = Stats {
            input_vertices: input.0,
            welded_vertices: welded.positions.len(),
            triangles: topology.triangles.len(),
            degenerate_triangles: input.1 + welded.collapsed_triangles + welded.duplicate_triangles,
            edges: topology.edges.len(),
            boundary_edges: boundary,
            nonmanifold_edges: nonmanifold + inconsistent,
            reoriented_triangles: topology.reoriented_triangles,
            timings_ms: timings,
            ..Stats::default()
        };
        let piercings = PiercingCache::new(topology.edges.len());
        Ok(Model {
            mesh: welded,
            topology,
            bvh,
            component_bounds,
            piercings,
            intersections: Default::default(),
            vertex_faces: Default::default(),
            facing,
            point_bounds,
            wedges: Default::default(),
            id: {
                static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
                NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            },
            stats,
        })
    }

    /// A number no other model of this process has.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// The concrete camera for `options`.
    pub fn camera(&self, options: &CameraOptions) -> Result<Camera> {
        Camera::with_bounds(
            options,
            &self.mesh.positions,
            &self.point_bounds,
            self.mesh.center,
            self.mesh.diagonal,
        )
    }

    /// Draws one view: classify → visibility → chain.
    pub fn draw(&self, camera: &CameraOptions, lines: &LineOptions) -> Result<Drawing> {
        let cam = self.camera(camera)?;
        Ok(self.draw_with(&cam, lines))
    }

    /// Draws one view with a concrete camera.
    pub fn draw_with(&self, cam: &Camera, lines: &LineOptions) -> Drawing {
        self.draw_view(cam, lines, false)
    }

    /// [`Model::draw_with`] for a process that draws this one view of the model: the
    /// same drawing, sooner where the model's intersection lines are not found yet and
    /// hidden lines are left out. The walk for them then skips every box this view's
    /// occlusion buffer proves hidden (on an assembly, most of the model), and what it
    /// finds is not kept: a further view pays for the whole walk as usual.
    pub fn draw_single_view(&self, cam: &Camera, lines: &LineOptions) -> Drawing {
        self.draw_view(cam, lines, true)
    }

    fn draw_view(&self, cam: &Camera, lines: &LineOptions, single: bool) -> Drawing {
        let mut stats = self.stats;
        let want_intersections = lines.kinds.contains(LineKind::Intersection);
        let t = Instant::now();
        let smooth =
            lines.contours == Contours::Smooth && lines.kinds.contains(LineKind::Silhouette);
        let eye_outside = self.eye_outside(cam);
        let mut cls = classify(
            &self.topology,
            &self.mesh.positions,
            cam,
            lines.crease_angle_deg,
            lines.kinds,
            &eye_outside,
            match lines.border_by {
                BorderBy::Object => &self.mesh.triangle_objects,
                BorderBy::Material => &self.mesh.triangle_materials,
            },
            smooth,
            Some(&self.facing),
        );
        let contour = smooth.then(|| {
            let wedges = self.wedges(lines.crease_angle_deg);
            smooth_contours(&self.topology, &self.mesh.positions, &wedges, cam)
        });
        let classify_ms = ms(t.elapsed());
        // Only a view that draws no hidden lines can leave hidden intersection lines
        // unfound, and only one drawn alone gains by it. Smooth contours need them all:
        // the faces crossing theirs are where they are pierced, and the occlusion
        // buffer cannot vouch for them.
        let prune = single
            && want_intersections
            && lines.hidden == HiddenLines::Hide
            && !smooth
            && self.intersections.get().is_none();
        let t = Instant::now();
        // (Its candidates are the view's edges: no smooth contour, no intersection yet.)
        let buffer = prune
            .then(|| {
                let candidates = cls.candidates.len();
                crate::visibility::occlusion_buffer(self, cam, &cls, candidates, lines.occlusion)
            })
            .flatten();
        // (The buffer is visibility's work, done before the intersection lines here.)
        let buffer_ms = ms(t.elapsed());
        let own_intersections = buffer
            .as_ref()
            .map(|b| IntersectionLines::find(self, Some(&|lo, hi| b.hides_box(cam, lo, hi))));
        let intersections = match &own_intersections {
            Some(ix) => Some(ix),
            None => want_intersections.then(|| self.intersections()),
        };
        if let Some(ix) = intersections {
            stats.timings_ms.intersections = ix.ms;
        }
        let t = Instant::now();
        let view_lines = Lines::new(self, intersections, contour.as_ref());
        for (ids, kind) in [
            (view_lines.intersection_ids(), LineKind::Intersection),
            (view_lines.smooth_ids(), LineKind::Silhouette),
        ] {
            cls.candidates.extend(ids.map(|edge| Candidate {
                edge,
                kind,
                self_hidden: false,
            }));
        }
        stats.timings_ms.classify = classify_ms + ms(t.elapsed());
        stats.candidate_edges = cls.candidates.len();

        let t = Instant::now();
        let keep_hidden = lines.hidden != HiddenLines::Hide;
        let vis = resolve(
            &view_lines,
            cam,
            &cls,
            keep_hidden,
            lines.occlusion,
            buffer,
            lines.shared_rays,
            lines.check_shortcuts,
        );
        stats.timings_ms.visibility = buffer_ms + ms(t.elapsed());
        stats.rays = vis.rays;
        stats.proven_hidden = vis.proven_hidden;
        stats.entered_hidden = vis.entered_hidden;
        stats.shared_rays = vis.shared_rays;
        stats.shortcut_disagreements = vis.disagreements;

        let t = Instant::now();
        let mut polylines =
            crate::chain::chain(&view_lines, cam, &vis.pieces, lines.group_by_object);
        if lines.min_length_px > 0.0 {
            polylines
                .retain(|p| crate::chain::image_length(&p.points, p.closed) >= lines.min_length_px);
        }
        stats.timings_ms.chain = ms(t.elapsed());
        Drawing {
            width: cam.width,
            height: cam.height,
            unit: cam.unit,
            size: [cam.page.0 / cam.unit.px(), cam.page.1 / cam.unit.px()],
            camera: CameraInfo::new(cam, &self.mesh),
            polylines,
            stats,
        }
    }

    /// Per component: whether the eye of `cam` is certainly outside it (always, for
    /// orthographic views; outside its padded bounds, for perspective).
    pub fn eye_outside(&self, cam: &Camera) -> Vec<bool> {
        self.component_bounds
            .iter()
            .map(|&(lo, hi)| {
                !cam.is_perspective() || {
                    let pad = (hi - lo) * 1e-3;
                    cam.eye.cmplt(lo - pad).any() || cam.eye.cmpgt(hi + pad).any()
                }
            })
            .collect()
    }

    /// The first surface point along the ray from `origin` in direction `dir` (centred
    /// frame), if any.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3) -> Option<Vec3> {
        let dir = ray_direction(dir.normalize_or_zero());
        let ray = Ray::new(Vec3A::from(origin), dir, 0.0, f32::INFINITY);
        self.bvh
            .closest(ray)
            .map(|(t, _)| origin + Vec3::from(dir) * t)
    }

    /// Face `f`'s corners (centred frame) as a ray-test triangle.
    pub fn triangle(&self, f: u32) -> Triangle {
        let [v0, v1, v2] = self.topology.triangles[f as usize]
            .map(|i| Vec3A::from(self.mesh.positions[i as usize]));
        Triangle { v0, v1, v2 }
    }

    /// Whether point `p` (centred frame) is seen from the eye, ignoring the faces `own`
    /// (the faces of the edge `p` lies on).
    pub fn is_visible(&self, cam: &Camera, p: Vec3, own: &[u32]) -> bool {
        self.is_visible_ignoring(cam, p, 0.0, |f| own.contains(&f))
    }

    /// Whether point `p` (centred frame) is seen from the eye, ignoring the faces for
    /// which `ignore` is true and every hit nearer to `p` than `near` (or than the ray
    /// offset, [`RAY_OFFSET_REL`] of the model's size).
    pub fn is_visible_ignoring(
        &self,
        cam: &Camera,
        p: Vec3,
        near: f32,
        ignore: impl Fn(u32) -> bool,
    ) -> bool {
        let (dir, dist) = cam.toward_eye(p);
        let offset = (RAY_OFFSET_REL * self.mesh.diagonal as f32).max(near);
        if dist <= offset {
            return true;
        }
        let ray = Ray::new(Vec3A::from(p), ray_direction(dir), offset, dist - offset);
        self.bvh.misses(ray, ignore)
    }
}

impl Model {
    /// Whether point `p` (centred frame) is clearly seen from the eye, ignoring the
    /// faces `ignore` accepts: `Some(true)` when no face lies between it and the eye,
    /// `Some(false)` when one clearly does, `None` when that is in doubt (see
    /// [`MeshBvh::blocked`]): a face within a few ray offsets of `p` or of the eye, a
    /// ray through a mesh edge or along a face, and no face clearly in the way. Where
    /// it answers, [`Model::is_visible_ignoring`] (with no `near`) answers the same.
    pub fn clearly_seen(
        &self,
        cam: &Camera,
        p: Vec3,
        ignore: impl Fn(u32) -> bool,
    ) -> Option<bool> {
        let (dir, dist) = cam.toward_eye(p);
        let offset = RAY_OFFSET_REL * self.mesh.diagonal as f32;
        if dist <= 8.0 * offset {
            return None;
        }
        // From `p` itself: hits nearer than the offset are doubtful, not skipped.
        let ray = Ray::new(Vec3A::from(p), ray_direction(dir), 0.0, dist);
        self.bvh.blocked(ray, 2.0 * offset, ignore).map(|b| !b)
    }
}

/// `dir` for an obvhs ray, with every −0 made +0. An orthographic view's rays run along
/// `−forward`, and an axis view's forward has zero components, which the negation makes
/// −0: obvhs takes the ray's octant from `< 0` (+ for −0) but inverts −0 to −1/ε, and
/// the two disagreeing, its slab tests drop boxes the ray passes through — on the back,
/// left and bottom views, occluders the ray meets.
#[inline]
fn ray_direction(dir: Vec3) -> Vec3A {
    Vec3A::from(dir + Vec3::ZERO)
}

/// How near an edge's end a triangle must pass (relative to the model's size) to count
/// as touching it: the end then joins no other edge's visibility (see
/// [`crate::visibility`]).
pub const TOUCH_REL: f32 = 1e-4;

/// A model's intersection segments, with where each is pierced by a third triangle.
pub struct IntersectionLines {
    /// The segments.
    pub lines: Intersections,
    /// Time taken to find them (milliseconds).
    pub ms: f64,
    /// Per segment, found when a view first asks: where another triangle pierces it.
    piercings: PiercingCache,
    /// Every (face, face it crosses) pair of the segments, both ways round, sorted.
    crossing: Vec<(u32, u32)>,
}

impl IntersectionLines {
    /// The intersection lines of `model`, but for those in the boxes `skip` names (see
    /// [`crate::intersect::find`]).
    fn find(model: &Model, skip: Option<&(dyn Fn(Vec3, Vec3) -> bool + Sync)>) -> Self {
        let t = Instant::now();
        let topo = &model.topology;
        let lines = crate::intersect::find(
            &model.mesh.positions,
            &topo.triangles,
            &topo.face_edges,
            &model.bvh,
            skip,
        );
        let piercings = PiercingCache::new(lines.ends.len());
        let mut crossing: Vec<(u32, u32)> = lines
            .faces
            .iter()
            .flat_map(|&[a, b]| [(a, b), (b, a)])
            .collect();
        crossing.par_sort_unstable();
        crossing.dedup();
        IntersectionLines {
            lines,
            ms: ms(t.elapsed()),
            piercings,
            crossing,
        }
    }

    /// The faces that pass through face `f` (sharing no vertex with it).
    pub fn crossing(&self, f: u32) -> impl Iterator<Item = u32> + '_ {
        let lo = self.crossing.partition_point(|&(a, _)| a < f);
        let hi = self.crossing.partition_point(|&(a, _)| a <= f);
        self.crossing[lo..hi].iter().map(|&(_, g)| g)
    }
}

impl Model {
    /// The intersection lines, found on the first call (a walk of the BVH against
    /// itself) and kept.
    pub fn intersections(&self) -> &IntersectionLines {
        self.intersections
            .get_or_init(|| IntersectionLines::find(self, None))
    }

    /// The per-corner normals for `crease_deg` (see [`Wedges`]), built on the first call
    /// for that angle and kept until another angle asks.
    pub fn wedges(&self, crease_deg: f32) -> Arc<Wedges> {
        let mut slot = self.wedges.lock().unwrap_or_else(|e| e.into_inner());
        match &*slot {
            Some(w) if w.crease_deg == crease_deg => w.clone(),
            _ => {
                let w = Arc::new(Wedges::new(
                    &self.topology,
                    &self.mesh.positions,
                    crease_deg,
                ));
                *slot = Some(w.clone());
                w
            }
        }
    }
}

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

/// Where a line of a view comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineSource {
    /// A mesh edge (its id in the [`Topology`]).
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
    /// The model.
    pub model: &'a Model,
    intersections: Option<&'a IntersectionLines>,
    smooth: Option<&'a SmoothContours>,
    /// First intersection and first smooth line id.
    line_base: [u32; 2],
    /// First intersection and first smooth point id.
    point_base: [u32; 2],
}

impl<'a> Lines<'a> {
    /// The lines of `model`, with its intersection segments and a view's smooth contour
    /// where given.
    pub fn new(
        model: &'a Model,
        intersections: Option<&'a IntersectionLines>,
        smooth: Option<&'a SmoothContours>,
    ) -> Lines<'a> {
        let (ne, nv) = (
            model.topology.edges.len() as u32,
            model.mesh.positions.len() as u32,
        );
        let (ni, nip) = intersections.map_or((0, 0), |ix| {
            (ix.lines.ends.len() as u32, ix.lines.points.len() as u32)
        });
        Lines {
            model,
            intersections,
            smooth,
            line_base: [ne, ne + ni],
            point_base: [nv, nv + nip],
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
            LineSource::Edge(e) => self.model.topology.edges[e as usize].v,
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
            self.model.mesh.positions[id as usize]
        } else if id < self.point_base[1] {
            self.ix().lines.points[(id - self.point_base[0]) as usize]
        } else {
            self.sm().points[(id - self.point_base[1]) as usize]
        }
    }

    /// A face line `id` lies on (for an edge, its first; for an intersection segment,
    /// the first of its two triangles; for a smooth segment, the face it crosses).
    #[inline]
    pub fn face(&self, id: u32) -> u32 {
        match self.source(id) {
            LineSource::Edge(e) => {
                let f = self.model.topology.edges[e as usize].faces;
                if f[0] != crate::adjacency::NO_FACE {
                    f[0]
                } else {
                    f[1]
                }
            }
            LineSource::Intersection(k) => self.ix().lines.faces[k as usize][0],
            LineSource::Smooth(k) => self.sm().faces[k as usize],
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
        let model = self.model;
        match self.source(id) {
            LineSource::Edge(e) => model.with_piercings(e, f),
            LineSource::Intersection(k) => {
                let ix = self.ix();
                ix.piercings.with(
                    k,
                    || {
                        let (p, q) = self.points(id);
                        let faces = ix.lines.faces[k as usize];
                        let mut ts = model.segment_piercings(p, q, 0.0, |f| faces.contains(&f));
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
                            .map(|g| crate::visibility::intersect(&model.triangle(g), &ray))
                            .filter(|t| t.is_finite())
                            .collect()
                    }
                    None => model.segment_piercings(p, q, 0.0, |g| self.in_ring(g, ring)),
                };
                ts.retain(|&t| t > 0.0 && t < 1.0);
                f(&ts)
            }
        }
    }

    /// The vertices of the face smooth segment `k` crosses.
    fn ring(&self, k: u32) -> [u32; 3] {
        self.model.topology.triangles[self.sm().faces[k as usize] as usize]
    }

    /// Whether face `f` touches one of the vertices `ring`.
    #[inline]
    fn in_ring(&self, f: u32, ring: [u32; 3]) -> bool {
        let t = self.model.topology.triangles[f as usize];
        t.iter().any(|v| ring.contains(v))
    }

    /// What the rays from line `id` ignore: the faces the line lies on — an edge's
    /// faces, an intersection segment's two triangles — and for a smooth contour segment
    /// every face touching the face it crosses and the surface within
    /// [`SMOOTH_NEAR_EDGES`] edge lengths (the surface the curve was interpolated across
    /// must not hide it).
    pub fn own(&self, id: u32) -> Own {
        let topo = &self.model.topology;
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
                let [a, b, c] = vertices.map(|v| self.model.mesh.positions[v as usize]);
                let longest = a.distance(b).max(b.distance(c)).max(c.distance(a));
                Own::Ring {
                    vertices,
                    near: SMOOTH_NEAR_EDGES * longest,
                }
            }
        }
    }

    /// Whether point `p` on a line whose rays ignore `own` is clearly seen
    /// ([`Model::clearly_seen`]); `None` when in doubt, and for smooth contours (whose
    /// rays skip the surface near them).
    pub fn clearly_seen(&self, cam: &Camera, own: &Own, p: Vec3) -> Option<bool> {
        let model = self.model;
        match own {
            Own::Two(two) => model.clearly_seen(cam, p, |f| two.contains(&f)),
            Own::Faces(faces) => model.clearly_seen(cam, p, |f| faces.contains(&f)),
            Own::Ring { .. } => None,
        }
    }

    /// Whether point `p` on a line whose rays ignore `own` is seen from the eye.
    pub fn is_visible(&self, cam: &Camera, own: &Own, p: Vec3) -> bool {
        let model = self.model;
        match own {
            Own::Two(two) => model.is_visible_ignoring(cam, p, 0.0, |f| two.contains(&f)),
            Own::Faces(faces) => model.is_visible_ignoring(cam, p, 0.0, |f| faces.contains(&f)),
            Own::Ring { vertices, near } => {
                model.is_visible_ignoring(cam, p, *near, |f| self.in_ring(f, *vertices))
            }
        }
    }
}

impl Model {
    /// Forgets the piercings kept from earlier views (their memory, and the work they
    /// save the next view): the next view draws as a fresh model's first one.
    pub fn forget_piercings(&mut self) {
        self.piercings = PiercingCache::new(self.piercings.slots.len());
    }

    /// The faces around each vertex, built on the first call and kept.
    pub fn vertex_faces(&self) -> &crate::adjacency::VertexFaces {
        self.vertex_faces.get_or_init(|| {
            crate::adjacency::VertexFaces::new(&self.topology.triangles, self.mesh.positions.len())
        })
    }

    /// Calls `f` with the parameters `t` along edge `edge` where it pierces a triangle
    /// that shares no vertex with it (a BVH segment query, made once per edge and kept):
    /// those in `[0, 1]`, and those up to [`TOUCH_REL`] of the model's size beyond either
    /// end (a triangle the end vertex touches).
    pub fn with_piercings<R>(&self, edge: u32, f: impl FnOnce(&[f32]) -> R) -> R {
        self.piercings.with(
            edge,
            || {
                let e = self.topology.edges[edge as usize];
                let (p, q) = (
                    self.mesh.positions[e.v[0] as usize],
                    self.mesh.positions[e.v[1] as usize],
                );
                let beyond = TOUCH_REL * self.mesh.diagonal as f32 / p.distance(q).max(1e-30);
                self.segment_piercings(p, q, beyond.min(0.5), |f| {
                    let tri = self.topology.triangles[f as usize];
                    tri.contains(&e.v[0]) || tri.contains(&e.v[1])
                })
            },
            f,
        )
    }

    /// The parameters `t ∈ [−beyond, 1 + beyond]` along p→q where it passes through a
    /// triangle that `skip` does not rule out (a BVH segment query).
    pub(crate) fn segment_piercings(
        &self,
        p: Vec3,
        q: Vec3,
        beyond: f32,
        skip: impl Fn(u32) -> bool,
    ) -> Vec<f32> {
        let mut ts = Vec::new();
        // obvhs' box test starts at t = 1e-4 whatever the ray's own start: begin the
        // ray that much before the part wanted.
        let lead = if beyond > 0.0 { beyond + 2e-4 } else { 0.0 };
        let ray = Ray::new(
            Vec3A::from(p - lead * (q - p)),
            Vec3A::from(q - p),
            lead - beyond,
            1.0 + lead + beyond,
        );
        self.bvh.each_hit(ray, |f, t| {
            if !skip(f) {
                ts.push(t - lead);
            }
        });
        ts
    }
}

/// Per edge: [`PiercingCache::UNKNOWN`], [`PiercingCache::NONE`] (most edges), or
/// `2 + k` for the `k`-th list of parameters.
///
/// Read without a lock: the lists lie in chunks that never move once made (chunk `j`
/// holds `CHUNK_BASE · 2^j` lists), each list is set once, before its number is
/// published in its slot, and the slot's acquire load makes both visible to the
/// reader. Every view reads the list of every candidate it splits, from both cores.
struct PiercingCache {
    slots: Vec<std::sync::atomic::AtomicU32>,
    chunks: [std::sync::OnceLock<Box<[PiercingList]>>; CHUNKS],
    /// Lists handed out so far.
    next: std::sync::atomic::AtomicU32,
}

/// One edge's piercing parameters, set once.
type PiercingList = std::sync::OnceLock<Box<[f32]>>;

/// Lists in the first chunk, and chunks: enough for every `u32` slot.
const CHUNK_BASE: u32 = 1024;
const CHUNKS: usize = 23;

impl PiercingCache {
    const UNKNOWN: u32 = 0;
    const NONE: u32 = 1;

    fn new(edges: usize) -> PiercingCache {
        PiercingCache {
            slots: (0..edges).map(|_| Default::default()).collect(),
            chunks: Default::default(),
            next: Default::default(),
        }
    }

    /// The chunk and the place in it of list `k`.
    fn locate(k: u32) -> (usize, usize) {
        let j = (k / CHUNK_BASE + 1).ilog2();
        (j as usize, (k - CHUNK_BASE * ((1 << j) - 1)) as usize)
    }

    /// List `k`, once set.
    fn list(&self, k: u32) -> Option<&[f32]> {
        let (j, at) = PiercingCache::locate(k);
        Some(self.chunks.get(j)?.get()?.get(at)?.get()?)
    }

    /// Calls `f` with the list of `k`, computing it with `compute` the first time.
    /// Computed without a lock: two threads may compute the same list, harmlessly
    /// (each keeps its own copy; the slot names the last).
    fn with<R>(
        &self,
        k: u32,
        compute: impl FnOnce() -> Vec<f32>,
        f: impl FnOnce(&[f32]) -> R,
    ) -> R {
        use std::sync::atomic::Ordering::{Acquire, Relaxed, Release};
        let slot = &self.slots[k as usize];
        match slot.load(Acquire) {
            PiercingCache::UNKNOWN => {}
            PiercingCache::NONE => return f(&[]),
            n => {
                if let Some(list) = self.list(n - 2) {
                    return f(list);
                }
            }
        }
        let ts = compute();
        if ts.is_empty() {
            slot.store(PiercingCache::NONE, Release);
            return f(&[]);
        }
        let r = f(&ts);
        let n = self.next.fetch_add(1, Relaxed);
        let (j, at) = PiercingCache::locate(n);
        if j < CHUNKS && n < u32::MAX - 2 {
            let chunk = self.chunks[j].get_or_init(|| {
                (0..(CHUNK_BASE as usize) << j)
                    .map(|_| std::sync::OnceLock::new())
                    .collect()
            });
            if chunk[at].set(ts.into_boxed_slice()).is_ok() {
                slot.store(n + 2, Release);
            }
        }
        r
    }
}

/// The bounds of each connected component of `topology`.
fn component_bounds(topology: &Topology, positions: &[Vec3]) -> Vec<(Vec3, Vec3)> {
    let mut bounds = vec![(Vec3::INFINITY, Vec3::NEG_INFINITY); topology.component_closed.len()];
    for (f, tri) in topology.triangles.iter().enumerate() {
        let b = &mut bounds[topology.component[f] as usize];
        for &v in tri {
            let p = positions[v as usize];
            b.0 = b.0.min(p);
            b.1 = b.1.max(p);
        }
    }
    bounds
}

pub(crate) fn ms(d: Duration) -> f64 {
    (d.as_secs_f64() * 1e6).round() / 1e3
}

#[cfg(test)]
mod tests {
    use super::PiercingCache;

    #[test]
    fn piercing_lists_lie_in_chunks_that_double() {
        assert_eq!(PiercingCache::locate(0), (0, 0));
        assert_eq!(PiercingCache::locate(1023), (0, 1023));
        assert_eq!(PiercingCache::locate(1024), (1, 0));
        assert_eq!(PiercingCache::locate(3071), (1, 2047));
        assert_eq!(PiercingCache::locate(3072), (2, 0));
        // The last list a slot can name still has a chunk.
        let (j, at) = PiercingCache::locate(u32::MAX - 3);
        assert!(j < super::CHUNKS && at < (super::CHUNK_BASE as usize) << j);
    }

    #[test]
    fn piercing_lists_are_computed_once_and_read_back_from_any_thread() {
        // Edges across several chunks, every third with no piercings; four threads ask
        // for all of them, twice.
        let n = 5000u32;
        let cache = PiercingCache::new(n as usize);
        let computed = std::sync::atomic::AtomicU32::new(0);
        let want = |k: u32| (0..k % 3).map(|i| (k * 3 + i) as f32).collect::<Vec<f32>>();
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    for _ in 0..2 {
                        for k in 0..n {
                            let got = cache.with(
                                k,
                                || {
                                    computed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                                    want(k)
                                },
                                |ts| ts.to_vec(),
                            );
                            assert_eq!(got, want(k), "edge {k}");
                        }
                    }
                });
            }
        });
        // Two threads may compute one list at once, but not many more than once each.
        let c = computed.into_inner();
        assert!(c >= n && c <= 4 * n, "{c} computations");
        for k in 0..n {
            assert_eq!(
                cache.with(k, || panic!("edge {k} again"), |ts| ts.to_vec()),
                want(k)
            );
        }
    }
}
