//! The reusable worker: a mesh preprocessed once (welded, edge table, BVH) and asked for
//! any number of views.

use std::path::Path;
use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use rayon::prelude::*;

use crate::adjacency::Topology;
use crate::camera::{Camera, CameraOptions};
use crate::classify::{classify, BorderBy, Candidate, KindSet, LineKind};
use crate::drawing::{CameraInfo, Drawing, Stats, Timings};
use crate::error::Result;
use crate::intersect::Intersections;
use crate::load::{load_obj, Mesh};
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
        }
    }
}

/// A mesh ready to be drawn from any view.
pub struct Model {
    /// The welded, centred mesh.
    pub mesh: WeldedMesh,
    /// Its edge table, repaired winding and dihedral angles.
    pub topology: Topology,
    /// BVH over `topology.triangles`.
    pub bvh: CwBvh,
    /// The triangles as the BVH's primitives (same order as `topology.triangles`).
    pub tris: Vec<Triangle>,
    /// Per component: bounds, for "is the eye outside?".
    component_bounds: Vec<(Vec3, Vec3)>,
    /// Where each edge pierces other triangles: view-independent, computed the first
    /// time a view asks for the edge and kept for all later views.
    piercings: PiercingCache,
    /// The intersection lines, computed the first time a view asks for them.
    intersections: std::sync::OnceLock<IntersectionLines>,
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
        let t = Instant::now();
        let mesh = load_obj(path)?;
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
        let ((topology, adjacency_ms), (tris, bvh, bvh_ms)) = rayon::join(
            || {
                let t = Instant::now();
                let topology = Topology::new(&welded);
                (topology, ms(t.elapsed()))
            },
            || {
                let t = Instant::now();
                let tris: Vec<Triangle> = welded
                    .triangles
                    .par_iter()
                    .map(|t| {
                        let [v0, v1, v2] = t.map(|i| Vec3A::from(welded.positions[i as usize]));
                        Triangle { v0, v1, v2 }
                    })
                    .collect();
                // The fastest preset: on the dragon it builds in 2/3 of the time of
                // `very_fast_build` and the occlusion rays cost the same.
                let params = BvhBuildParams::fastest_build();
                let bvh = build_cwbvh_from_tris(&tris, params, &mut Duration::default());
                (tris, bvh, ms(t.elapsed()))
            },
        );
        timings.adjacency = adjacency_ms;
        timings.bvh = bvh_ms;

        let ncomp = topology.component_closed.len();
        let mut component_bounds = vec![(Vec3::INFINITY, Vec3::NEG_INFINITY); ncomp];
        for (f, tri) in topology.triangles.iter().enumerate() {
            let b = &mut component_bounds[topology.component[f] as usize];
            for &v in tri {
                let p = welded.positions[v as usize];
                b.0 = b.0.min(p);
                b.1 = b.1.max(p);
            }
        }

        let [boundary, _, inconsistent, nonmanifold] = topology.edge_counts();
        let stats = Stats {
            input_vertices: input.0,
            welded_vertices: welded.positions.len(),
            triangles: topology.triangles.len(),
            degenerate_triangles: input.1 + welded.collapsed_triangles,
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
            tris,
            component_bounds,
            piercings,
            intersections: Default::default(),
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
        Camera::new(
            options,
            &self.mesh.positions,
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
        let mut stats = self.stats;
        if lines.kinds.contains(LineKind::Intersection) {
            stats.timings_ms.intersections = self.intersections().ms;
        }
        let t = Instant::now();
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
        );
        if lines.kinds.contains(LineKind::Intersection) {
            let ne = self.topology.edges.len() as u32;
            let n = self.intersections().lines.ends.len() as u32;
            cls.candidates.extend((ne..ne + n).map(|edge| Candidate {
                edge,
                kind: LineKind::Intersection,
                self_hidden: false,
            }));
        }
        stats.timings_ms.classify = ms(t.elapsed());
        stats.candidate_edges = cls.candidates.len();

        let t = Instant::now();
        let keep_hidden = lines.hidden != HiddenLines::Hide;
        let vis = resolve(self, cam, &cls, keep_hidden, lines.occlusion);
        stats.timings_ms.visibility = ms(t.elapsed());
        stats.rays = vis.rays;
        stats.proven_hidden = vis.proven_hidden;

        let t = Instant::now();
        let mut polylines = crate::chain::chain(self, cam, &vis.pieces);
        if lines.min_length_px > 0.0 {
            polylines
                .retain(|p| crate::chain::image_length(&p.points, p.closed) >= lines.min_length_px);
        }
        stats.timings_ms.chain = ms(t.elapsed());
        Drawing {
            width: cam.width,
            height: cam.height,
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
        // + 0 turns −0 into +0: obvhs takes the ray's octant from the sign bits, and a
        // −0 component sends the traversal the wrong way.
        let dir = dir.normalize_or_zero() + Vec3::ZERO;
        let ray = Ray::new(Vec3A::from(origin), Vec3A::from(dir), 0.0, f32::INFINITY);
        let mut hit = obvhs::ray::RayHit::none();
        self.bvh
            .ray_traverse(ray, &mut hit, |ray, id| {
                let f = self.bvh.primitive_indices[id];
                crate::visibility::intersect(&self.tris[f as usize], ray)
            })
            .then(|| origin + dir * hit.t)
    }

    /// Whether point `p` (centred frame) is seen from the eye, ignoring the faces `own`
    /// (the faces of the edge `p` lies on).
    pub fn is_visible(&self, cam: &Camera, p: Vec3, own: &[u32]) -> bool {
        let (dir, dist) = cam.toward_eye(p);
        let offset = RAY_OFFSET_REL * self.mesh.diagonal as f32;
        if dist <= offset {
            return true;
        }
        let ray = Ray::new(Vec3A::from(p), Vec3A::from(dir), offset, dist - offset);
        self.bvh.ray_traverse_miss(ray, |ray, id| {
            let f = self.bvh.primitive_indices[id];
            if own.contains(&f) {
                f32::INFINITY
            } else {
                crate::visibility::intersect(&self.tris[f as usize], ray)
            }
        })
    }
}

/// A model's intersection segments, with where each is pierced by a third triangle.
pub struct IntersectionLines {
    /// The segments.
    pub lines: Intersections,
    /// Time taken to find them (milliseconds).
    pub ms: f64,
    /// Per segment, found when a view first asks: where another triangle pierces it.
    piercings: PiercingCache,
}

/// Lines and their end points have one id space: ids below the edge (vertex) count are
/// mesh edges (vertices), the ones above are intersection segments (their end points).
impl Model {
    /// The intersection lines, found on the first call (a walk of the BVH against
    /// itself) and kept.
    pub fn intersections(&self) -> &IntersectionLines {
        self.intersections.get_or_init(|| {
            let t = Instant::now();
            let topo = &self.topology;
            let lines = crate::intersect::find(
                &self.mesh.positions,
                &topo.triangles,
                &topo.face_edges,
                &self.bvh,
            );
            let piercings = PiercingCache::new(lines.ends.len());
            IntersectionLines {
                lines,
                ms: ms(t.elapsed()),
                piercings,
            }
        })
    }

    /// The end points of line `id` (point ids).
    #[inline]
    pub fn line_ends(&self, id: u32) -> [u32; 2] {
        let ne = self.topology.edges.len() as u32;
        if id < ne {
            self.topology.edges[id as usize].v
        } else {
            let nv = self.mesh.positions.len() as u32;
            self.intersections().lines.ends[(id - ne) as usize].map(|p| p + nv)
        }
    }

    /// The position of point `id` (centred frame).
    #[inline]
    pub fn point(&self, id: u32) -> Vec3 {
        let nv = self.mesh.positions.len() as u32;
        if id < nv {
            self.mesh.positions[id as usize]
        } else {
            self.intersections().lines.points[(id - nv) as usize]
        }
    }

    /// The end positions of line `id`.
    #[inline]
    pub fn line_points(&self, id: u32) -> (Vec3, Vec3) {
        let [a, b] = self.line_ends(id);
        (self.point(a), self.point(b))
    }

    /// The faces line `id` lies on: the faces of an edge, the two triangles of an
    /// intersection segment.
    pub fn line_faces(&self, id: u32) -> impl Iterator<Item = u32> + '_ {
        let ne = self.topology.edges.len() as u32;
        let (edge, extra) = if id < ne {
            (Some(self.topology.edge_faces(id)), None)
        } else {
            (
                None,
                Some(self.intersections().lines.faces[(id - ne) as usize]),
            )
        };
        edge.into_iter()
            .flatten()
            .chain(extra.into_iter().flatten())
    }

    /// Calls `f` with the parameters along line `id` where it pierces a triangle it does
    /// not lie on (see [`Model::with_piercings`]).
    pub fn with_line_piercings<R>(&self, id: u32, f: impl FnOnce(&[f32]) -> R) -> R {
        let ne = self.topology.edges.len() as u32;
        if id < ne {
            self.with_piercings(id, f)
        } else {
            let ix = self.intersections();
            let k = id - ne;
            ix.piercings.with(
                k,
                || {
                    let [a, b] = ix.lines.ends[k as usize];
                    let faces = ix.lines.faces[k as usize];
                    let (p, q) = (ix.lines.points[a as usize], ix.lines.points[b as usize]);
                    let mut ts = self.segment_piercings(p, q, |f| faces.contains(&f));
                    ts.retain(|&t| t > 0.0 && t < 1.0);
                    ts
                },
                f,
            )
        }
    }
}

impl Model {
    /// Forgets the piercings kept from earlier views (their memory, and the work they
    /// save the next view): the next view draws as a fresh model's first one.
    pub fn forget_piercings(&self) {
        use std::sync::atomic::Ordering::Relaxed;
        let mut lists = self.piercings.lists();
        for slot in &self.piercings.slots {
            slot.store(PiercingCache::UNKNOWN, Relaxed);
        }
        lists.clear();
    }

    /// Calls `f` with the parameters `t ∈ [0, 1]` along edge `edge` where it pierces a
    /// triangle that shares no vertex with it (a BVH segment query, made once per edge
    /// and kept).
    pub fn with_piercings<R>(&self, edge: u32, f: impl FnOnce(&[f32]) -> R) -> R {
        self.piercings.with(
            edge,
            || {
                let e = self.topology.edges[edge as usize];
                let (p, q) = (
                    self.mesh.positions[e.v[0] as usize],
                    self.mesh.positions[e.v[1] as usize],
                );
                self.segment_piercings(p, q, |f| {
                    let tri = self.topology.triangles[f as usize];
                    tri.contains(&e.v[0]) || tri.contains(&e.v[1])
                })
            },
            f,
        )
    }

    /// The parameters `t` along p→q where it passes through a triangle that `skip` does
    /// not rule out (a BVH segment query).
    fn segment_piercings(&self, p: Vec3, q: Vec3, skip: impl Fn(u32) -> bool) -> Vec<f32> {
        let mut ts = Vec::new();
        let ray = Ray::new(Vec3A::from(p), Vec3A::from(q - p), 0.0, 1.0);
        self.bvh.ray_traverse_anyhit(ray, |ray, id| {
            let f = self.bvh.primitive_indices[id];
            if skip(f) {
                return;
            }
            let t = crate::visibility::intersect(&self.tris[f as usize], ray);
            if t.is_finite() {
                ts.push(t);
            }
        });
        ts
    }
}

/// Per edge: [`PiercingCache::UNKNOWN`], [`PiercingCache::NONE`] (most edges), or
/// `2 + k` for the `k`-th list of parameters.
struct PiercingCache {
    slots: Vec<std::sync::atomic::AtomicU32>,
    lists: std::sync::Mutex<Vec<Box<[f32]>>>,
}

impl PiercingCache {
    const UNKNOWN: u32 = 0;
    const NONE: u32 = 1;

    fn new(edges: usize) -> PiercingCache {
        PiercingCache {
            slots: (0..edges).map(|_| Default::default()).collect(),
            lists: Default::default(),
        }
    }

    fn lists(&self) -> std::sync::MutexGuard<'_, Vec<Box<[f32]>>> {
        self.lists.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Calls `f` with the list of `k`, computing it with `compute` the first time.
    /// Computed without a lock: two threads may compute the same list, harmlessly.
    fn with<R>(
        &self,
        k: u32,
        compute: impl FnOnce() -> Vec<f32>,
        f: impl FnOnce(&[f32]) -> R,
    ) -> R {
        use std::sync::atomic::Ordering::{Acquire, Release};
        let slot = &self.slots[k as usize];
        match slot.load(Acquire) {
            PiercingCache::UNKNOWN => {}
            PiercingCache::NONE => return f(&[]),
            k => return f(&self.lists()[(k - 2) as usize]),
        }
        let ts = compute();
        if ts.is_empty() {
            slot.store(PiercingCache::NONE, Release);
            return f(&[]);
        }
        let r = f(&ts);
        let mut lists = self.lists();
        lists.push(ts.into_boxed_slice());
        slot.store(lists.len() as u32 + 1, Release);
        r
    }
}

pub(crate) fn ms(d: Duration) -> f64 {
    (d.as_secs_f64() * 1e6).round() / 1e3
}
