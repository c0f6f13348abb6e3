//! The prepared mesh as a view's stages see it: plain arrays (the welded mesh, its edge
//! table, its BVH) and the answers kept from earlier views, with the questions the
//! stages ask of them.
//!
//! In: what [`Model`](crate::Model) prepared once. Out: rays toward the eye ([`Scene::is_visible_ignoring`],
//! [`Scene::clearly_seen`]), where a segment pierces the surface ([`Scene::with_piercings`],
//! found once per edge and kept in [`MeshCaches`]), and the model's [`IntersectionLines`].

use std::sync::OnceLock;
use std::time::Instant;

use glam::{Vec3, Vec3A};
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::camera::Camera;
use crate::mesh::adjacency::{Topology, VertexFaces};
use crate::mesh::bvh::{ray_direction, MeshBvh, RAY_OFFSET_REL};
use crate::mesh::coplanar::CoplanarPolygons;
use crate::mesh::intersect::Intersections;
use crate::mesh::weld::WeldedMesh;
use crate::util::ms;

/// The arrays a view reads, borrowed from the [`Model`](crate::Model) that prepared them.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// The welded, centred mesh.
    pub mesh: &'a WeldedMesh,
    /// Its edge table, repaired winding and dihedral angles.
    pub topology: &'a Topology,
    /// BVH over `topology.triangles` (face ids are theirs).
    pub bvh: &'a MeshBvh,
    /// What earlier views found that holds for every view.
    caches: &'a MeshCaches,
    /// Per face: whether it takes part in this view; `None`: every face does. A face
    /// out of play hides nothing (see [`Scene::with_faces_in_play`]).
    in_play: Option<&'a [bool]>,
    /// The faces in play around each vertex, where some are out of play.
    fans_in_play: Option<&'a VertexFaces>,
}

/// What views find about a mesh that holds for every later view: where each edge
/// pierces a triangle, the faces around each vertex, and the coplanar polygons of faces
/// the occlusion buffer rasterises as one. Each is found the first time a view asks.
pub struct MeshCaches {
    piercings: PiercingCache,
    vertex_faces: OnceLock<VertexFaces>,
    coplanar_polygons: OnceLock<CoplanarPolygons>,
}

impl MeshCaches {
    /// Empty caches for a mesh of `edges` edges.
    pub fn new(edges: usize) -> MeshCaches {
        MeshCaches {
            piercings: PiercingCache::new(edges),
            vertex_faces: OnceLock::new(),
            coplanar_polygons: OnceLock::new(),
        }
    }
}

impl<'a> Scene<'a> {
    /// The scene of these arrays.
    pub fn new(
        mesh: &'a WeldedMesh,
        topology: &'a Topology,
        bvh: &'a MeshBvh,
        caches: &'a MeshCaches,
    ) -> Scene<'a> {
        Scene {
            mesh,
            topology,
            bvh,
            caches,
            in_play: None,
            fans_in_play: None,
        }
    }

    /// The same scene with only the faces `in_play` marks (one flag per face) in it:
    /// every ray passes through the others, and `fans` (the faces in play around each
    /// vertex, [`Scene::fans_in_play`]) stand for the mesh's. The piercings kept in the
    /// caches stay those of the whole mesh (a piercing by a face out of play only splits
    /// a line where its visibility does not change).
    pub fn with_faces_in_play(self, in_play: &'a [bool], fans: &'a VertexFaces) -> Scene<'a> {
        debug_assert_eq!(in_play.len(), self.topology.triangles.len());
        Scene {
            in_play: Some(in_play),
            fans_in_play: Some(fans),
            ..self
        }
    }

    /// The faces that `in_play` marks around each vertex, for
    /// [`Scene::with_faces_in_play`].
    pub fn fans_in_play(&self, in_play: &[bool]) -> VertexFaces {
        let faces: Vec<[u32; 3]> = self
            .topology
            .triangles
            .iter()
            .zip(in_play)
            .filter(|&(_, &p)| p)
            .map(|(t, _)| *t)
            .collect();
        VertexFaces::new(&faces, self.mesh.positions.len())
    }

    /// Whether face `f` takes part in this view.
    #[inline]
    pub fn in_play(&self, f: u32) -> bool {
        self.in_play.is_none_or(|m| m[f as usize])
    }

    /// How many faces take part in this view.
    pub fn faces_in_play(&self) -> usize {
        self.in_play.map_or(self.topology.triangles.len(), |m| {
            m.iter().filter(|&&p| p).count()
        })
    }

    /// Whether some faces are out of play.
    pub fn is_subset(&self) -> bool {
        self.in_play.is_some()
    }

    /// The first surface point along the ray from `origin` in direction `dir` (centred
    /// frame), if any.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3) -> Option<Vec3> {
        let dir = ray_direction(dir.normalize_or_zero());
        let ray = Ray::new(Vec3A::from(origin), dir, 0.0, f32::INFINITY);
        self.bvh
            .closest_ignoring(ray, |f| !self.in_play(f))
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
        self.bvh.misses(ray, |f| !self.in_play(f) || ignore(f))
    }

    /// Whether point `p` (centred frame) is clearly seen from the eye, ignoring the
    /// faces `ignore` accepts: `Some(true)` when no face lies between it and the eye,
    /// `Some(false)` when one clearly does, `None` when that is in doubt (see
    /// [`MeshBvh::blocked`]): a face within a few ray offsets of `p` or of the eye, a
    /// ray through a mesh edge or along a face, and no face clearly in the way. Where
    /// it answers, [`Scene::is_visible_ignoring`] (with no `near`) answers the same.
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
        self.bvh
            .blocked(ray, 2.0 * offset, |f| !self.in_play(f) || ignore(f))
            .map(|b| !b)
    }

    /// Appel's quantitative invisibility of point `p` (centred frame), counted on front
    /// faces, up to `limit`: how many front-facing surfaces lie between it and the eye
    /// (`limit` where that many or more do), ignoring the faces `ignore` accepts and every
    /// hit nearer to `p` than `near` (or than the ray offset) or to the eye than the
    /// offset. Hits within twice the offset of the nearest one are one surface (a ray
    /// through the edge two faces share, a face stored twice, a sticker on a face),
    /// front-facing where any of them is. One closed box in front counts 1: the ray
    /// leaves it through a front face. The surfaces are found nearest first, so the
    /// count stops at `limit`.
    pub fn front_surfaces_between(
        &self,
        cam: &Camera,
        p: Vec3,
        near: f32,
        ignore: impl Fn(u32) -> bool,
        limit: u32,
    ) -> u32 {
        let (dir, dist) = cam.toward_eye(p);
        let offset = RAY_OFFSET_REL * self.mesh.diagonal as f32;
        let (origin, dir) = (Vec3A::from(p), ray_direction(dir));
        let end = dist - offset;
        let ignore = |f: u32| !self.in_play(f) || ignore(f);
        let front = |f: u32, t: f32| {
            cam.is_front_facing(self.topology.normals[f as usize], p + Vec3::from(dir) * t)
        };
        let (mut from, mut surfaces) = (offset.max(near), 0);
        while surfaces < limit && from < end {
            let Some((t, face)) = self
                .bvh
                .closest_ignoring(Ray::new(origin, dir, from, end), ignore)
            else {
                break;
            };
            let last = (t + 2.0 * offset).min(end);
            let mut is_front = front(face, t);
            self.bvh.each_hit(Ray::new(origin, dir, t, last), |f, u| {
                is_front |= !ignore(f) && front(f, u);
            });
            surfaces += is_front as u32;
            from = last.next_up();
        }
        surfaces
    }

    /// The faces around each vertex (of those in play), built on the first call and kept.
    pub fn vertex_faces(&self) -> &'a VertexFaces {
        if let Some(fans) = self.fans_in_play {
            return fans;
        }
        self.caches
            .vertex_faces
            .get_or_init(|| VertexFaces::new(&self.topology.triangles, self.mesh.positions.len()))
    }

    /// The mesh's faces merged into convex coplanar polygons ([`CoplanarPolygons`]),
    /// built on the first call and kept.
    pub fn coplanar_polygons(&self) -> &'a CoplanarPolygons {
        self.caches.coplanar_polygons.get_or_init(|| {
            CoplanarPolygons::new(
                self.topology,
                &self.mesh.positions,
                self.mesh.diagonal as f32,
            )
        })
    }

    /// Calls `f` with the parameters `t` along edge `edge` where it pierces a triangle
    /// that shares no vertex with it (a BVH segment query, made once per edge and kept):
    /// those in `[0, 1]`, and those up to [`TOUCH_REL`] of the model's size beyond either
    /// end (a triangle the end vertex touches).
    pub fn with_piercings<R>(&self, edge: u32, f: impl FnOnce(&[f32]) -> R) -> R {
        self.caches.piercings.with(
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
    pub fn segment_piercings(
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

/// How near an edge's end a triangle must pass (relative to the model's size) to count
/// as touching it: the end then joins no other edge's visibility (see
/// [`crate::lines::visibility`]).
pub const TOUCH_REL: f32 = 1e-4;

/// A model's intersection segments, with where each is pierced by a third triangle.
pub struct IntersectionLines {
    /// The segments.
    pub lines: Intersections,
    /// Time taken to find them (milliseconds).
    pub ms: f64,
    /// Per segment, found when a view first asks: where another triangle pierces it.
    pub(crate) piercings: PiercingCache,
    /// Every (face, face it crosses) pair of the segments, both ways round, sorted.
    crossing: Vec<(u32, u32)>,
}

impl IntersectionLines {
    /// The intersection lines of `scene`, but for those in the boxes `skip` names (see
    /// [`crate::mesh::intersect::find`]).
    pub fn find(scene: Scene, skip: Option<&(dyn Fn(Vec3, Vec3) -> bool + Sync)>) -> Self {
        let t = Instant::now();
        let topo = scene.topology;
        let lines = crate::mesh::intersect::find(
            &scene.mesh.positions,
            &topo.triangles,
            &topo.face_edges,
            scene.bvh,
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

/// Per edge: [`PiercingCache::UNKNOWN`], [`PiercingCache::NONE`] (most edges), or
/// `2 + k` for the `k`-th list of parameters.
///
/// Read without a lock: the lists lie in chunks that never move once made (chunk `j`
/// holds `CHUNK_BASE · 2^j` lists), each list is set once, before its number is
/// published in its slot, and the slot's acquire load makes both visible to the
/// reader. Every view reads the list of every candidate it splits, from both cores.
pub(crate) struct PiercingCache {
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

    pub(crate) fn new(edges: usize) -> PiercingCache {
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
    pub(crate) fn with<R>(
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
