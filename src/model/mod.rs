//! The reusable worker: a mesh preprocessed once (welded, edge table, BVH) and asked for
//! any number of views.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::Vec3;
use obvhs::triangle::Triangle;

use crate::camera::{Camera, CameraOptions};
use crate::drawing::{
    image_length, CameraInfo, Drawing, FeatureStats, HiddenLines, KindSet, LineKind, Stats, Timings,
};
use crate::error::Result;
use crate::lines::classify::{classify, BorderBy, Candidate};
use crate::lines::contour::{smooth_contours, Contours, SmoothContours, Wedges};
use crate::lines::scene::{MeshCaches, Scene};
use crate::lines::specks::drop_isolated_specks;
use crate::lines::suggestive::{rtsc_feature_size, suggestive_contours, SuggestiveOptions};
use crate::lines::visibility::{occlusion_buffer, resolve, Occlusion, VisibilityOptions};
use crate::mesh::adjacency::{Topology, VertexFaces};
use crate::mesh::bvh::MeshBvh;
use crate::mesh::curvature::Curvatures;
use crate::mesh::load::{load_mesh_with, LoadOptions, Mesh, MeshArrays};
use crate::mesh::smooth::smooth;
use crate::mesh::weld::{weld, WeldOptions, WeldedMesh};
use crate::util::ms;

mod levels;
pub use levels::{FeatureSize, KEPT_LEVELS};

/// A model smoothed at a scale: what views at a feature size draw from.
pub type FeatureLevel = levels::FeatureLevel<Model>;

// Where these lived before the view's id space and scene moved to `lines`.
#[doc(hidden)]
pub use crate::lines::ids::{LineSource, Lines, Own, SMOOTH_NEAR_EDGES};
#[doc(hidden)]
pub use crate::lines::scene::{IntersectionLines, TOUCH_REL};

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
    /// With the occlusion buffer: rasterise it front to back over the BVH, skipping the
    /// subtrees it already hides, and take the candidate edges of the BVH leaves it
    /// hides as hidden whole. The same drawing, the same cells, from fewer faces (the
    /// AT-ST's four views: 1.66M faces rasterised instead of 3.95M, 1.58M candidates
    /// culled), but on two cores not sooner: the walk's reads across memory cost more
    /// than the faces it skips would have (see `examples/buffer_cost`). Default: false.
    pub cull: bool,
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
    /// carried to (see [`crate::lines::visibility`]); off, every piece casts its own. The same
    /// drawing up to pieces whose own ray is numerically doubtful; off is for checking.
    /// Default: true.
    pub shared_rays: bool,
    /// Checking: every piece a shortcut decided (a shared ray, a carried count, a
    /// crossing, the occlusion buffer) also casts its own ray and counting ray, and
    /// [`Stats::shortcut_disagreements`](crate::Stats) counts those whose answer differs
    /// from their own ray where their own count is clear-cut. Slow; for tests. Default:
    /// false.
    pub check_shortcuts: bool,
    /// Hidden-line levels: N > 0 keeps the hidden pieces with 1 … N front-facing surfaces
    /// in front of them (Appel's count: one closed box in front is level 1; a piece
    /// hidden by back faces alone counts 1), each polyline with its `qi`, and leaves
    /// out the deeper ones; at most [`MAX_HIDDEN_LEVELS`]. It costs a walk along one ray per
    /// hidden piece, and the view goes without the occlusion buffer, so that every
    /// contour in front splits the lines behind it. Default: 0 (hidden lines as
    /// `hidden` says).
    ///
    /// [`MAX_HIDDEN_LEVELS`]: crate::drawing::MAX_HIDDEN_LEVELS
    pub hidden_levels: u32,
    /// The smallest feature drawn: every kind is drawn, with exact visibility, from the
    /// mesh smoothed at this scale (a non-shrinking Gaussian with creases and boundaries
    /// kept sharp: see [`crate::mesh::smooth`]), so scan noise below it draws no lines.
    /// [`Stats::feature_size`](crate::Stats) says how far the drawing moved. Views of
    /// some objects ([`Model::draw_objects`]) draw the mesh as it is. Default:
    /// [`FeatureSize::Off`].
    pub feature_size: FeatureSize,
}

impl Default for LineOptions {
    fn default() -> Self {
        LineOptions {
            crease_angle_deg: 40.0,
            hidden: HiddenLines::Hide,
            kinds: KindSet::default(),
            min_length_px: 0.0,
            occlusion: Occlusion::Auto,
            cull: false,
            border_by: BorderBy::Object,
            contours: Contours::Mesh,
            group_by_object: false,
            shared_rays: true,
            check_shortcuts: false,
            hidden_levels: 0,
            feature_size: FeatureSize::Off,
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
    /// Where each edge pierces other triangles and the faces around each vertex:
    /// view-independent, computed the first time a view asks and kept for all later
    /// views.
    caches: MeshCaches,
    /// The intersection lines, computed the first time a view asks for them.
    intersections: std::sync::OnceLock<IntersectionLines>,
    /// Boxes around runs of vertices, for fitting views.
    point_bounds: crate::camera::PointBounds,
    /// Cones of normals over blocks of faces and edges, for classifying views.
    facing: crate::lines::classify::FacingBlocks,
    /// The edges the file's authors drew ([`WeldedMesh::authored`] that are edges of the
    /// mesh), sorted.
    pub authored_edges: Vec<u32>,
    /// The edges whose faces belong to more than one object, for views of some objects
    /// ([`Model::draw_objects`]); found the first time one asks.
    shared_edges: std::sync::OnceLock<Vec<u32>>,
    /// The curvatures at the vertices, for suggestive contours: found the first time a
    /// view asks.
    curvatures: std::sync::OnceLock<Curvatures>,
    /// The feature size the suggestive contours' thresholds scale with (rtsc's), set
    /// with the curvatures.
    suggestive_scale: std::sync::OnceLock<f32>,
    /// Per-corner normals for the last crease angle smooth contours were drawn with.
    wedges: Mutex<Option<Arc<Wedges>>>,
    /// Smoothed copies of the model, for views at a feature size.
    levels: levels::Levels<Model>,
    /// How many edge lengths of surface a smooth contour's rays ignore
    /// ([`SMOOTH_NEAR_EDGES`], or [`crate::lines::ids::SMOOTHED_NEAR_EDGES`] for a
    /// smoothed copy).
    near_edges: f32,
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
        let load = LoadOptions::default();
        Model::load_with_progress(path, &load, weld_options, progress, on_welded)
    }

    /// Loads and preprocesses a mesh file under the rules of `load_options` (what files it
    /// may refer to, how many triangles it may hold: see [`LoadOptions`]).
    pub fn load(
        path: &Path,
        load_options: &LoadOptions,
        weld_options: &WeldOptions,
    ) -> Result<Model> {
        Model::load_with_progress(
            path,
            load_options,
            weld_options,
            &Default::default(),
            |_| {},
        )
    }

    /// [`Model::load`], adding to `progress` the bytes of the file parsed so far and
    /// calling `on_welded` with the welded mesh before the edge table and the BVH are
    /// built.
    pub fn load_with_progress(
        path: &Path,
        load_options: &LoadOptions,
        weld_options: &WeldOptions,
        progress: &std::sync::atomic::AtomicU64,
        on_welded: impl FnOnce(&WeldedMesh),
    ) -> Result<Model> {
        let t = Instant::now();
        let mesh = load_mesh_with(path, load_options, progress)?;
        let load = ms(t.elapsed());
        let t = Instant::now();
        let welded = weld(&mesh, weld_options)?;
        let weld_ms = ms(t.elapsed());
        // (An authored line's two ends are no vertices of the file's faces.)
        let input = (
            mesh.positions.len() - 2 * mesh.authored_lines.len(),
            mesh.degenerate_triangles,
        );
        // The file's own triangle soup is not needed past welding: free it before the
        // edge table and the BVH take their memory.
        drop(mesh);
        on_welded(&welded);
        let mut model = Model::from_welded(welded, input)?;
        model.stats.timings_ms.load = load;
        model.stats.timings_ms.weld = weld_ms;
        Ok(model)
    }

    /// Prepares a model from arrays a caller holds (positions, triangles, and optional
    /// object and material ids): the model that a file of the same triangles loads as,
    /// welded as `weld_options` says. Malformed arrays are an [`Error::Arrays`](crate::Error::Arrays).
    pub fn from_arrays(arrays: &MeshArrays, weld_options: &WeldOptions) -> Result<Model> {
        Model::new(&arrays.to_mesh()?, weld_options)
    }

    /// Preprocesses a loaded mesh: weld, adjacency, BVH.
    pub fn new(mesh: &Mesh, weld_options: &WeldOptions) -> Result<Model> {
        let t = Instant::now();
        let welded = weld(mesh, weld_options)?;
        let weld_ms = ms(t.elapsed());
        let input = mesh.positions.len() - 2 * mesh.authored_lines.len();
        let mut model = Model::from_welded(welded, (input, mesh.degenerate_triangles))?;
        model.stats.timings_ms.weld = weld_ms;
        Ok(model)
    }

    /// Edge table and BVH of a welded mesh; `input` is the (vertex, zero-area triangle)
    /// counts of the mesh it was welded from, for the stats.
    fn from_welded(welded: WeldedMesh, input: (usize, usize)) -> Result<Model> {
        let bvh = |w: &WeldedMesh| MeshBvh::new(&w.positions, &w.triangles);
        Ok(Model::prepare(welded, input, Topology::new, bvh))
    }

    /// A model of `welded` whose edge table is `topology` and whose BVH is `self`'s
    /// refitted (both for the same triangles, moved): a smoothed copy of `self`.
    fn moved(&self, welded: WeldedMesh, topology: Topology) -> Model {
        let bvh = |w: &WeldedMesh| self.bvh.moved(&w.positions, &w.triangles);
        Model::prepare(welded, (0, 0), move |_| topology, bvh)
    }

    fn prepare(
        welded: WeldedMesh,
        input: (usize, usize),
        edge_table: impl FnOnce(&WeldedMesh) -> Topology + Send,
        bvh: impl FnOnce(&WeldedMesh) -> MeshBvh + Send,
    ) -> Model {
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
                    let topology = edge_table(&welded);
                    let adjacency_ms = ms(t.elapsed());
                    let facing =
                        crate::lines::classify::FacingBlocks::new(&topology, &welded.positions);
                    let points = crate::camera::PointBounds::new(&welded.positions);
                    let component_bounds = component_bounds(&topology, &welded.positions);
                    (topology, adjacency_ms, facing, points, component_bounds)
                },
                || {
                    let t = Instant::now();
                    let bvh = bvh(&welded);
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
        let caches = MeshCaches::new(topology.edges.len());
        let authored_edges = topology.edges_between(&welded.authored);
        Model {
            authored_edges,
            mesh: welded,
            topology,
            bvh,
            component_bounds,
            caches,
            intersections: Default::default(),
            shared_edges: Default::default(),
            facing,
            point_bounds,
            wedges: Default::default(),
            curvatures: Default::default(),
            suggestive_scale: Default::default(),
            levels: Default::default(),
            near_edges: SMOOTH_NEAR_EDGES,
            id: {
                static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
                NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            },
            stats,
        }
    }

    /// How many edge lengths of surface around a smooth contour its rays ignore:
    /// [`SMOOTH_NEAR_EDGES`], or for a smoothed copy at half an edge or more
    /// [`crate::lines::ids::SMOOTHED_NEAR_EDGES`].
    pub fn near_edges(&self) -> f32 {
        self.near_edges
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
        self.draw_view(cam, lines, false, None, 0.0)
    }

    /// Draws one view of only the objects `objects` marks (one flag per object of
    /// [`WeldedMesh::objects`]), as if the mesh held nothing else: the other objects
    /// hide nothing and draw nothing, the edges they share with drawn ones are
    /// classified from the drawn faces alone, and the preparation (edge table, BVH,
    /// intersection lines) is the whole model's, shared by every such view. A building
    /// step, a part drawn alone. No crossing of a contour decides a piece (the covering
    /// face it reads from the whole mesh's edge table may be out of play); smooth
    /// contours, suggestive contours and feature sizes are not drawn (their curvatures
    /// and smoothing are the whole mesh's).
    pub fn draw_objects(&self, cam: &Camera, lines: &LineOptions, objects: &[bool]) -> Drawing {
        let in_play: Vec<bool> = self
            .mesh
            .triangle_objects
            .iter()
            .map(|&o| objects.get(o as usize).copied().unwrap_or(false))
            .collect();
        let suggestive = lines.kinds.contains(LineKind::Suggestive);
        let lines = LineOptions {
            contours: Contours::Mesh,
            kinds: match suggestive {
                true => lines.kinds.toggled(LineKind::Suggestive),
                false => lines.kinds,
            },
            ..*lines
        };
        self.draw_view(cam, &lines, false, Some(&in_play), 0.0)
    }

    /// [`Model::draw_with`] for a process that draws this one view of the model: the
    /// same drawing, sooner where the model's intersection lines are not found yet and
    /// hidden lines are left out. The walk for them then skips every box this view's
    /// occlusion buffer proves hidden (on an assembly, most of the model), and what it
    /// finds is not kept: a further view pays for the whole walk as usual.
    pub fn draw_single_view(&self, cam: &Camera, lines: &LineOptions) -> Drawing {
        self.draw_view(cam, lines, true, None, 0.0)
    }

    /// The edges whose faces belong to more than one object.
    fn shared_edges(&self) -> &[u32] {
        self.shared_edges.get_or_init(|| {
            crate::lines::subset::shared_edges(&self.topology, &self.mesh.triangle_objects)
        })
    }

    fn draw_view(
        &self,
        cam: &Camera,
        lines: &LineOptions,
        single: bool,
        in_play: Option<&[bool]>,
        specks_px: f32,
    ) -> Drawing {
        if in_play.is_none() {
            if let Some(sigma) = self.feature_sigma(cam, lines.feature_size) {
                return self.draw_smoothed(cam, lines, single, sigma);
            }
        }
        let mut stats = self.stats;
        let want_intersections = lines.kinds.contains(LineKind::Intersection);
        let t = Instant::now();
        let smooth =
            lines.contours == Contours::Smooth && lines.kinds.contains(LineKind::Silhouette);
        let eye_outside = self.eye_outside(cam);
        let mut cls = self.classify_view(cam, lines, &eye_outside, smooth, in_play);
        let contour = smooth.then(|| {
            let wedges = self.wedges(lines.crease_angle_deg);
            smooth_contours(&self.topology, &self.mesh.positions, &wedges, cam)
        });
        let suggestive = lines
            .kinds
            .contains(LineKind::Suggestive)
            .then(|| self.suggestive(cam));
        // Smooth contour segments first, then the suggestive ones: one id space.
        let (contour, first_suggestive) = across_faces(contour, suggestive);
        let classify_ms = ms(t.elapsed());
        // Only a view that draws no hidden lines can leave hidden intersection lines
        // unfound, and only one drawn alone gains by it. Smooth contours need them all:
        // the faces crossing theirs are where they are pierced, and the occlusion
        // buffer cannot vouch for them.
        let levels = lines.hidden_levels.min(crate::drawing::MAX_HIDDEN_LEVELS);
        let prune = single
            && in_play.is_none()
            && want_intersections
            && lines.hidden == HiddenLines::Hide
            && levels == 0
            && !smooth
            && self.intersections.get().is_none();
        let t = Instant::now();
        // (Its candidates are the view's edges: no smooth contour, no intersection yet.)
        let buffer = prune
            .then(|| {
                let candidates = cls.candidates.len();
                occlusion_buffer(
                    self.scene(),
                    &eye_outside,
                    cam,
                    &cls,
                    candidates,
                    lines.occlusion,
                    lines.cull,
                )
            })
            .flatten();
        // (The buffer is visibility's work, done before the intersection lines here.)
        let buffer_ms = ms(t.elapsed());
        let own_intersections = buffer.as_ref().map(|b| {
            IntersectionLines::find(self.scene(), Some(&|lo, hi| b.hides_box(cam, lo, hi)))
        });
        let intersections = match &own_intersections {
            Some(ix) => Some(ix),
            None => want_intersections.then(|| self.intersections()),
        };
        if let Some(ix) = intersections {
            stats.timings_ms.intersections = ix.ms;
        }
        let t = Instant::now();
        let fans = in_play.map(|mask| self.scene().fans_in_play(mask));
        let scene = match (in_play, &fans) {
            (Some(mask), Some(fans)) => self.scene().with_faces_in_play(mask, fans),
            _ => self.scene(),
        };
        let view_lines =
            Lines::new(scene, intersections, contour.as_ref()).with_near_edges(self.near_edges);
        let smooth_ids = view_lines.smooth_ids();
        let split = smooth_ids.start + first_suggestive;
        for (ids, kind) in [
            (view_lines.intersection_ids(), LineKind::Intersection),
            (smooth_ids.start..split, LineKind::Silhouette),
            (split..smooth_ids.end, LineKind::Suggestive),
        ] {
            cls.candidates
                .extend(
                    ids.filter(|&id| view_lines.lies_in_play(id))
                        .map(|edge| Candidate {
                            edge,
                            kind,
                            self_hidden: false,
                        }),
                );
        }
        stats.timings_ms.classify = classify_ms + ms(t.elapsed());
        stats.candidate_edges = cls.candidates.len();
        stats.edges_classified = cls.edges_classified;

        let t = Instant::now();
        let options = VisibilityOptions {
            keep_hidden: lines.hidden != HiddenLines::Hide || levels > 0,
            occlusion: match levels {
                0 => lines.occlusion,
                _ => Occlusion::Off,
            },
            shared_rays: lines.shared_rays,
            check: lines.check_shortcuts,
            cull: lines.cull,
            levels,
            subset: in_play.is_some(),
        };
        let mut vis = resolve(&view_lines, cam, &cls, &eye_outside, &options, buffer);
        if levels > 0 {
            vis.pieces.retain(|p| p.visible || p.level <= levels);
        }
        stats.timings_ms.visibility = buffer_ms + ms(t.elapsed());
        count_visibility_work(&mut stats, &vis);

        let t = Instant::now();
        let mut polylines =
            crate::lines::chain::chain(&view_lines, cam, &vis.pieces, lines.group_by_object);
        if lines.min_length_px > 0.0 {
            polylines.retain(|p| image_length(&p.points, p.closed) >= lines.min_length_px);
        }
        if specks_px > 0.0 {
            let dropped = drop_isolated_specks(&mut polylines, specks_px);
            stats.feature_size = Some(FeatureStats {
                specks_dropped: dropped,
                ..Default::default()
            });
        }
        stats.timings_ms.chain = ms(t.elapsed());
        Drawing {
            width: cam.width,
            height: cam.height,
            unit: cam.unit,
            size: [cam.page.0 / cam.unit.px(), cam.page.1 / cam.unit.px()],
            camera: CameraInfo::new(cam, &self.mesh),
            polylines,
            hidden_levels: levels,
            stats,
        }
    }

    /// [`Model::draw_view`] from the model smoothed at `sigma`.
    fn draw_smoothed(
        &self,
        cam: &Camera,
        lines: &LineOptions,
        single: bool,
        sigma: f32,
    ) -> Drawing {
        let (level, build_ms) = self.feature_level(sigma, lines.crease_angle_deg);
        let plain = LineOptions {
            feature_size: FeatureSize::Off,
            ..*lines
        };
        let size = self.feature_units(cam, lines.feature_size).unwrap_or(sigma);
        let size_px = size * self.pixels_per_unit(cam);
        let mut drawing = level.model.draw_view(cam, &plain, single, None, size_px);
        let dropped = drawing.stats.feature_size.map_or(0, |f| f.specks_dropped);
        drawing.stats.feature_size = Some(FeatureStats {
            specks_dropped: dropped,
            ..self.feature_stats(cam, size, &level, build_ms)
        });
        drawing
    }

    /// The view's classification: every edge's kind for `cam`, cut down to the faces
    /// `in_play` marks where given ([`crate::lines::subset`]).
    fn classify_view(
        &self,
        cam: &Camera,
        lines: &LineOptions,
        eye_outside: &[bool],
        smooth: bool,
        in_play: Option<&[bool]>,
    ) -> crate::lines::classify::Classification {
        let mut cls = classify(
            &self.topology,
            &self.mesh.positions,
            cam,
            lines.crease_angle_deg,
            lines.kinds,
            eye_outside,
            match lines.border_by {
                BorderBy::Object => &self.mesh.triangle_objects,
                BorderBy::Material => &self.mesh.triangle_materials,
            },
            smooth,
            Some(&self.facing),
        );
        if let Some(in_play) = in_play {
            let restriction = crate::lines::subset::Restriction {
                in_play,
                shared_edges: self.shared_edges(),
                crease_deg: lines.crease_angle_deg,
                kinds: lines.kinds,
                parts: match lines.kinds.contains(LineKind::Border) {
                    true => match lines.border_by {
                        BorderBy::Object => &self.mesh.triangle_objects,
                        BorderBy::Material => &self.mesh.triangle_materials,
                    },
                    false => &[],
                },
                smooth,
            };
            restriction.apply(&self.topology, &mut cls);
        }
        if lines.kinds.contains(LineKind::Authored) {
            self.add_authored(&mut cls, in_play);
        }
        cls
    }

    /// Adds to `cls` the authored edges that are no candidate of another kind (and lie
    /// on a face in play, where `in_play` is given).
    fn add_authored(
        &self,
        cls: &mut crate::lines::classify::Classification,
        in_play: Option<&[bool]>,
    ) {
        let n = cls.candidates.len();
        for &e in &self.authored_edges {
            let drawn = cls.candidates[..n]
                .binary_search_by_key(&e, |c| c.edge)
                .is_ok();
            let in_view =
                in_play.is_none_or(|m| self.topology.edge_faces(e).any(|f| m[f as usize]));
            if !drawn && in_view {
                cls.candidates.push(Candidate {
                    edge: e,
                    kind: LineKind::Authored,
                    self_hidden: false,
                });
            }
        }
        cls.candidates.sort_unstable_by_key(|c| c.edge);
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

    /// The arrays a view reads (see [`Scene`]).
    pub fn scene(&self) -> Scene<'_> {
        Scene::new(&self.mesh, &self.topology, &self.bvh, &self.caches)
    }

    /// The first surface point along the ray from `origin` in direction `dir` (centred
    /// frame), if any ([`Scene::first_hit`]).
    pub fn first_hit(&self, origin: Vec3, dir: Vec3) -> Option<Vec3> {
        self.scene().first_hit(origin, dir)
    }

    /// Face `f`'s corners (centred frame) as a ray-test triangle.
    pub fn triangle(&self, f: u32) -> Triangle {
        self.scene().triangle(f)
    }

    /// Whether point `p` (centred frame) is seen from the eye, ignoring the faces `own`
    /// ([`Scene::is_visible`]).
    pub fn is_visible(&self, cam: &Camera, p: Vec3, own: &[u32]) -> bool {
        self.scene().is_visible(cam, p, own)
    }

    /// [`Scene::is_visible_ignoring`].
    pub fn is_visible_ignoring(
        &self,
        cam: &Camera,
        p: Vec3,
        near: f32,
        ignore: impl Fn(u32) -> bool,
    ) -> bool {
        self.scene().is_visible_ignoring(cam, p, near, ignore)
    }

    /// [`Scene::clearly_seen`].
    pub fn clearly_seen(
        &self,
        cam: &Camera,
        p: Vec3,
        ignore: impl Fn(u32) -> bool,
    ) -> Option<bool> {
        self.scene().clearly_seen(cam, p, ignore)
    }

    /// The faces around each vertex, built on the first call and kept.
    pub fn vertex_faces(&self) -> &VertexFaces {
        self.scene().vertex_faces()
    }

    /// [`Scene::with_piercings`].
    pub fn with_piercings<R>(&self, edge: u32, f: impl FnOnce(&[f32]) -> R) -> R {
        self.scene().with_piercings(edge, f)
    }

    /// Forgets the piercings kept from earlier views (their memory, and the work they
    /// save the next view): the next view draws as a fresh model's first one.
    pub fn forget_piercings(&mut self) {
        self.caches = MeshCaches::new(self.topology.edges.len());
    }
}

impl Model {
    /// The intersection lines, found on the first call (a walk of the BVH against
    /// itself) and kept.
    pub fn intersections(&self) -> &IntersectionLines {
        self.intersections
            .get_or_init(|| IntersectionLines::find(self.scene(), None))
    }

    /// The curvatures and their derivatives at the vertices, found on the first call and
    /// kept.
    pub fn curvatures(&self) -> &Curvatures {
        self.curvatures.get_or_init(|| {
            let curvatures = Curvatures::new(&self.mesh.positions, &self.topology.triangles);
            let fs = rtsc_feature_size(&self.mesh.positions, &curvatures);
            let _ = self.suggestive_scale.set(fs);
            curvatures
        })
    }

    /// The view's suggestive contours, at rtsc's thresholds for the model's feature size
    /// ([`rtsc_feature_size`]).
    fn suggestive(&self, cam: &Camera) -> SmoothContours {
        let curvatures = self.curvatures();
        let fs = self.suggestive_scale.get().copied().unwrap_or(0.0);
        let options = SuggestiveOptions::new(fs);
        suggestive_contours(
            &self.topology,
            &self.mesh.positions,
            curvatures,
            cam,
            &options,
        )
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

/// Views at a feature size (the `levels` module).
impl Model {
    /// The scale σ (model units) a view at feature size `size` is drawn with, or `None`
    /// where it draws the mesh as it is.
    pub fn feature_sigma(&self, cam: &Camera, size: FeatureSize) -> Option<f32> {
        let units = self.feature_units(cam, size)?;
        let sigma = match size {
            FeatureSize::Pixels(_) => levels::sigma_step(units),
            _ => units,
        };
        Some(sigma).filter(|s| s.is_finite() && *s > 0.0)
    }

    /// A feature size in model units for the view from `cam` (`None` when off).
    fn feature_units(&self, cam: &Camera, size: FeatureSize) -> Option<f32> {
        match size {
            FeatureSize::Off => None,
            FeatureSize::Units(f) => Some(f),
            FeatureSize::Pixels(px) => Some(px / self.pixels_per_unit(cam)),
        }
    }

    /// Image pixels per model unit at the model's centre.
    fn pixels_per_unit(&self, cam: &Camera) -> f32 {
        levels::pixels_per_unit(cam, self.mesh.diagonal)
    }

    /// The model smoothed at `sigma` with creases of `crease_deg` as cuts (what a view
    /// at that feature size draws from), built on the first call and kept for later
    /// ones (the last [`KEPT_LEVELS`]), and how long building it took (0 when kept).
    pub fn feature_level(&self, sigma: f32, crease_deg: f32) -> (Arc<FeatureLevel>, f64) {
        self.levels
            .get_or_build(sigma, crease_deg, || self.build_level(sigma, crease_deg))
    }

    /// The smoothed copy a view from `cam` with `lines` is drawn from, or `None` where
    /// it draws the mesh as it is: what a tone fill beneath its lines should show.
    pub fn feature_surface(&self, cam: &Camera, lines: &LineOptions) -> Option<Arc<FeatureLevel>> {
        let sigma = self.feature_sigma(cam, lines.feature_size)?;
        Some(self.feature_level(sigma, lines.crease_angle_deg).0)
    }

    fn build_level(&self, sigma: f32, crease_deg: f32) -> FeatureLevel {
        let smoothed = smooth(&self.topology, &self.mesh.positions, sigma, crease_deg);
        let mut mesh = self.mesh.clone();
        mesh.positions = smoothed.positions;
        let mut topology = self.topology.moved(&mesh.positions);
        topology.keep_creases(&smoothed.cuts, crease_deg);
        let mut model = self.moved(mesh, topology);
        model.stats = self.stats;
        // Smoothed at half an edge or more, the interpolated normals agree with the
        // faces' (measured on the bunny and the dragon against a brute-force caster).
        let edge = levels::median_edge(&model.topology, &model.mesh.positions);
        if sigma as f64 >= 0.5 * edge {
            model.near_edges = crate::lines::ids::SMOOTHED_NEAR_EDGES;
        }
        FeatureLevel {
            sigma,
            crease_deg,
            model,
            cut_edges: smoothed.cut_edges,
        }
    }

    /// What a view from `cam` at a feature size of `size` (model units) drew from
    /// `level`, which took `build_ms` to build.
    fn feature_stats(
        &self,
        cam: &Camera,
        size: f32,
        level: &FeatureLevel,
        build_ms: f64,
    ) -> FeatureStats {
        let (max, p95) = levels::moved_px(cam, &self.mesh.positions, &level.model.mesh.positions);
        FeatureStats {
            size,
            sigma: level.sigma,
            moved_max_px: max,
            moved_p95_px: p95,
            cut_edges: level.cut_edges,
            specks_dropped: 0,
            build_ms,
        }
    }
}

/// The segments across faces of a view: the smooth contour's, then the suggestive
/// contours' (their points after the contour's); and the index of the first suggestive
/// segment.
fn across_faces(
    contour: Option<SmoothContours>,
    suggestive: Option<SmoothContours>,
) -> (Option<SmoothContours>, u32) {
    match (contour, suggestive) {
        (c, None) => {
            let n = c.as_ref().map_or(0, |c| c.ends.len() as u32);
            (c, n)
        }
        (None, Some(s)) => (Some(s), 0),
        (Some(mut c), Some(s)) => {
            let (first, base) = (c.ends.len() as u32, c.points.len() as u32);
            c.ends.extend(s.ends.iter().map(|e| e.map(|p| p + base)));
            c.faces.extend(s.faces);
            c.points.extend(s.points);
            (Some(c), first)
        }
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

/// The visibility stage's work counts into a view's `stats`.
fn count_visibility_work(stats: &mut Stats, vis: &crate::lines::visibility::Visibility) {
    stats.rays = vis.rays.total();
    stats.rays_by = vis.rays;
    stats.proven_hidden = vis.proven_hidden;
    stats.entered_hidden = vis.entered_hidden;
    stats.shared_rays = vis.shared_rays;
    stats.counted_pieces = vis.counted;
    stats.counts_checked = vis.rays.checks;
    stats.count_check_failed = vis.count_check_failed;
    stats.candidates_split = vis.candidates_split;
    stats.shortcut_disagreements = vis.disagreements;
    stats.level_walks = vis.level_walks;
    stats.occlusion_buffer = vis.buffer;
}
