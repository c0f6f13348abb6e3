//! The BVH for ray tests and the intersection walk: obvhs' compressed wide BVH over
//! small clusters of triangles, neighbours in Morton order.
//!
//! Built over single triangles, obvhs' builder holds about 230 bytes a triangle at its
//! peak (a binary BVH of 2n nodes of 48 bytes, then seven cost decisions per node while
//! it collapses that into the wide one): on a scan that was most of the process's peak
//! memory. Over clusters of up to [`CLUSTER`] triangles (1.8 on average on the dragon and
//! the AT-ST) it holds about half of that. A cluster takes the next triangle in Morton order only while their bounds stay
//! compact ([`GROWTH`]), so that rays meet a cluster's box about as often as they met
//! its triangles' boxes.
//!
//! The clusters are stored in the BVH's own primitive order, so a leaf's triangles are
//! one contiguous run of [`MeshBvh::faces`] and of the triangles used for the ray tests.

use std::cell::Cell;

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::cwbvh::CwBvh;
use obvhs::ploc::PlocBuilder;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use rayon::prelude::*;

/// Ray origin offset, relative to the bounding-box diagonal.
pub const RAY_OFFSET_REL: f32 = 1e-5;

/// Barycentric slack of [`intersect`]: a ray through a shared edge or vertex hits at least
/// one of the triangles there.
pub const RAY_BARY_EPS: f32 = 1e-5;

/// Ray–triangle distance, `f32::INFINITY` for a miss; watertight. Each corner's weight
/// is the triple product of the ray's direction with the opposite side's two ends,
/// taken from the ray's origin: the two triangles that share a side compute it from the
/// same numbers in the same or the opposite order, so to the same or the exactly
/// opposite value, and a ray through a mesh edge meets one of them (both, right on the
/// edge) whatever the rounding. (Möller–Trumbore's coordinates come from each
/// triangle's own corner and sides: on the dragon's grid-aligned vertices, iso rays
/// through an edge missed both of its triangles by 1e-5–4e-5 of their size.) On top of
/// that, hits within a tiny barycentric slack of the sides count, so that rays through
/// T-junctions and seams between parts that share no vertex cannot slip through either.
#[inline]
pub fn intersect(tri: &Triangle, ray: &Ray) -> f32 {
    let (o, d) = (ray.origin, ray.direction);
    let (a, b, c) = (tri.v0 - o, tri.v1 - o, tri.v2 - o);
    let (wa, wb, wc) = (d.dot(b.cross(c)), d.dot(c.cross(a)), d.dot(a.cross(b)));
    let det = wa + wb + wc;
    if det == 0.0 || !det.is_finite() {
        return f32::INFINITY;
    }
    let inv = 1.0 / det;
    let (u, v, w) = (wa * inv, wb * inv, wc * inv);
    if u < -RAY_BARY_EPS || v < -RAY_BARY_EPS || w < -RAY_BARY_EPS {
        return f32::INFINITY;
    }
    let hit = a * u + b * v + c * w;
    let t = hit.dot(d) / d.length_squared();
    if t >= ray.tmin && t <= ray.tmax {
        t
    } else {
        f32::INFINITY
    }
}

/// `dir` for an obvhs ray, with every −0 made +0. An orthographic view's rays run along
/// `−forward`, and an axis view's forward has zero components, which the negation makes
/// −0: obvhs takes the ray's octant from `< 0` (+ for −0) but inverts −0 to −1/ε, and
/// the two disagreeing, its slab tests drop boxes the ray passes through — on the back,
/// left and bottom views, occluders the ray meets.
#[inline]
pub fn ray_direction(dir: Vec3) -> Vec3A {
    Vec3A::from(dir + Vec3::ZERO)
}

/// How many of the faces that hid a thread's latest occlusion rays [`MeshBvh::misses`]
/// tries before it walks the tree. On the AT-ST's view, where 107k of the 126k rays are
/// hidden, the last face alone answers 41 % of them, the last 4 58 %, the last 8 64 %;
/// each costs one triangle test, a walk about 7,000 instructions.
pub const RECENT_OCCLUDERS: usize = 8;

thread_local! {
    /// Per thread: positions in [`MeshBvh`]'s triangles of the faces that hid its
    /// latest occlusion rays, the latest first. Only a guess at where to look: whatever
    /// mesh a position came from, the face it names in another is tested like any other.
    static RECENT: Cell<[u32; RECENT_OCCLUDERS]> = const { Cell::new([u32::MAX; RECENT_OCCLUDERS]) };
}

/// The least distance along a ray at which obvhs' traversal tests boxes (`EPSILON` of
/// its `cwbvh::node`): a hit nearer than that may never be reached.
const BOX_TMIN: f32 = 1e-4;

/// Most triangles in one BVH primitive.
pub const CLUSTER: usize = 4;

/// A cluster takes the next triangle only if the area of their joint bounds is at most
/// this many times the sum of the areas of its triangles' own bounds (a ray is about as
/// likely to meet the cluster's box as one of theirs).
pub const GROWTH: f32 = 1.0;

/// A BVH over a mesh's triangles.
pub struct MeshBvh {
    /// The wide BVH; primitive `k` (in the order of its leaves) is cluster `k`.
    pub bvh: CwBvh,
    /// The faces of cluster `k` are `faces[start[k]..start[k + 1]]`.
    faces: Vec<u32>,
    start: Vec<u32>,
    /// The triangles of `faces`, for the ray tests.
    tris: Vec<Triangle>,
}

impl MeshBvh {
    /// Builds the BVH of `triangles` over `positions`.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> MeshBvh {
        if triangles.is_empty() {
            return MeshBvh {
                bvh: CwBvh::default(),
                faces: Vec::new(),
                start: vec![0],
                tris: Vec::new(),
            };
        }
        let corners = |f: u32| triangles[f as usize].map(|i| Vec3A::from(positions[i as usize]));
        let bounds = |f: u32| corner_bounds(corners(f));
        let (lo, extent) = bounds_of(positions);
        // Morton order of the triangles' centroids, 21 bits an axis.
        let scale = Vec3::splat((1u32 << 21) as f32 - 1.0) / extent;
        let mut order: Vec<(u64, u32)> = (0..triangles.len() as u32)
            .into_par_iter()
            .map(|f| {
                let [a, b, c] = corners(f);
                let centre = Vec3::from((a + b + c) / 3.0);
                let q = ((centre - lo) * scale).clamp(Vec3::ZERO, scale * extent);
                (morton(q.x as u32, q.y as u32, q.z as u32), f)
            })
            .collect();
        order.par_sort_unstable();
        let order: Vec<u32> = order.into_iter().map(|(_, f)| f).collect();

        // Clusters: runs of the order, cut where the bounds would grow too much.
        let mut start = vec![0u32];
        let mut boxes = Vec::with_capacity(order.len() / 2);
        let mut cluster = bounds(order[0]);
        let mut parts = cluster.half_area();
        for (i, &f) in order.iter().enumerate().skip(1) {
            let b = bounds(f);
            let joint = cluster.union(&b);
            let full = i - *start.last().unwrap() as usize == CLUSTER;
            if full || joint.half_area() > GROWTH * (parts + b.half_area()) {
                start.push(i as u32);
                boxes.push(cluster);
                cluster = b;
                parts = b.half_area();
            } else {
                cluster = joint;
                parts += b.half_area();
            }
        }
        start.push(order.len() as u32);
        boxes.push(cluster);
        let margin = box_margin(extent);
        for b in &mut boxes {
            *b = Aabb::new(b.min - margin, b.max + margin);
        }

        // obvhs' `build_cwbvh` with its fastest preset (on the dragon it builds in 2/3 of
        // the time of `very_fast_build` and the occlusion rays cost the same), but
        // without sorting each node's children by direction: that sort is a quarter of
        // the collapse into the wide BVH, and our rays, which mostly start on the
        // surface and run to the eye, traverse the unsorted tree in 0.55-0.65 of the
        // time (a visibility ray from every seventh vertex of the dragon and the AT-ST,
        // both trees in one process, the same answers).
        let params = BvhBuildParams::fastest_build();
        let bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
            params.ploc_search_distance,
            &boxes,
            (0..boxes.len() as u32).collect::<Vec<_>>(),
            params.sort_precision,
            params.search_depth_threshold,
        );
        drop(boxes);
        let mut bvh = bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf, false, false);
        drop(bvh2);

        // Clusters in the order of the BVH's leaves: then primitive k is cluster k.
        let mut faces = Vec::with_capacity(order.len());
        let mut new_start = Vec::with_capacity(start.len());
        new_start.push(0u32);
        for &c in &bvh.primitive_indices {
            let (s, e) = (start[c as usize] as usize, start[c as usize + 1] as usize);
            faces.extend_from_slice(&order[s..e]);
            new_start.push(faces.len() as u32);
        }
        drop(order);
        bvh.primitive_indices = (0..bvh.primitive_indices.len() as u32).collect();
        MeshBvh {
            bvh,
            tris: triangles_of(&faces, positions, triangles),
            faces,
            start: new_start,
        }
    }

    /// The BVH of the same triangles with their corners at `positions` (a smoothed copy
    /// of the mesh: the same connectivity, vertices moved by about a feature size): the
    /// tree of `self` kept, its clusters, leaves and nodes, and every box recomputed
    /// from the leaves up. The boxes hold what [`MeshBvh::new`]'s would (each cluster's
    /// triangles, widened by the same margin), so rays and the intersection walk find
    /// the same faces, in about a tenth of the time of a fresh build (on the dragon).
    pub fn moved(&self, positions: &[Vec3], triangles: &[[u32; 3]]) -> MeshBvh {
        if self.faces.is_empty() {
            return MeshBvh::new(positions, triangles);
        }
        let tris = triangles_of(&self.faces, positions, triangles);
        let margin = box_margin(bounds_of(positions).1);
        let clusters: Vec<Aabb> = (0..self.start.len() - 1)
            .into_par_iter()
            .map(|k| {
                let faces = self.leaf_range(k as u32, 1);
                let b = tris[faces].iter().fold(Aabb::empty(), |b, t| {
                    b.union(&corner_bounds([t.v0, t.v1, t.v2]))
                });
                Aabb::new(b.min - margin, b.max + margin)
            })
            .collect();
        let mut bvh = self.bvh.clone();
        // A node's children come after it: from the last node back, every child's box
        // is known when its parent is encoded.
        let mut boxes = vec![Aabb::empty(); bvh.nodes.len()];
        for n in (0..bvh.nodes.len()).rev() {
            let node = &mut bvh.nodes[n];
            let children = std::array::from_fn(|c| {
                if node.is_child_empty(c) {
                    None
                } else if node.is_leaf(c) {
                    let (first, count) = node.child_primitives(c);
                    let own = &clusters[first as usize..(first + count) as usize];
                    Some(own.iter().fold(Aabb::empty(), |b, c| b.union(c)))
                } else {
                    Some(boxes[node.child_node_index(c) as usize])
                }
            });
            boxes[n] = encode_children(node, &children);
        }
        bvh.total_aabb = boxes[0];
        MeshBvh {
            bvh,
            faces: self.faces.clone(),
            start: self.start.clone(),
            tris,
        }
    }

    /// Every face once, in the BVH's order.
    pub fn faces(&self) -> &[u32] {
        &self.faces
    }

    /// Where in [`MeshBvh::faces`] primitives `first..first + count` (a leaf's) have
    /// their faces.
    #[inline]
    pub fn leaf_range(&self, first: u32, count: u32) -> std::ops::Range<usize> {
        self.start[first as usize] as usize..self.start[(first + count) as usize] as usize
    }

    /// The `i`-th triangle of [`MeshBvh::faces`].
    #[inline]
    pub fn triangle(&self, i: usize) -> &Triangle {
        &self.tris[i]
    }

    /// The bounds of the `i`-th triangle of [`MeshBvh::faces`].
    #[inline]
    pub fn bounds(&self, i: usize) -> Aabb {
        let t = &self.tris[i];
        corner_bounds([t.v0, t.v1, t.v2])
    }

    /// Whether nothing but the faces `ignore` accepts lies on `ray` within its
    /// `[tmin, tmax]`.
    ///
    /// The triangles that hid this thread's latest rays are tried first (see
    /// [`RECENT_OCCLUDERS`]): a hidden piece's neighbours are mostly hidden by the same
    /// few faces. They only decide sooner, never differently: one of them answers only
    /// for a hit the traversal would reach too, one inside the triangle's own box (its
    /// cluster's box is wider by the margin of [`MeshBvh::new`]) and past the
    /// traversal's least distance. (The barycentric slack of [`intersect`] accepts hits
    /// just outside a triangle, and on a large triangle outside its cluster's box too,
    /// where the traversal never looks: a hint that answered for those would make a
    /// view's drawing depend on the views drawn before it.)
    #[inline]
    pub fn misses(&self, ray: Ray, ignore: impl Fn(u32) -> bool) -> bool {
        let mut recent = RECENT.with(Cell::get);
        if let Some(k) = recent
            .iter()
            .position(|&i| self.hint_hides(i, &ray, &ignore))
        {
            if k > 0 {
                recent[..=k].rotate_right(1);
                RECENT.with(|r| r.set(recent));
            }
            return false;
        }
        match self.first_occluder(ray, ignore) {
            Some(i) => {
                recent.rotate_right(1);
                recent[0] = i;
                RECENT.with(|r| r.set(recent));
                false
            }
            None => true,
        }
    }

    /// Whether the triangle at position `i` of the BVH's triangles (any number: a hint)
    /// blocks `ray` where the traversal would find it too (see [`MeshBvh::misses`]).
    #[inline]
    fn hint_hides(&self, i: u32, ray: &Ray, ignore: impl Fn(u32) -> bool) -> bool {
        let Some(tri) = self.tris.get(i as usize) else {
            return false;
        };
        let t = intersect(tri, ray);
        t.is_finite()
            && t >= BOX_TMIN
            && corner_bounds([tri.v0, tri.v1, tri.v2])
                .contains_point(ray.origin + t * ray.direction)
            && !ignore(self.faces[i as usize])
    }

    /// The position in the BVH's triangles of the first face (but those `ignore`
    /// accepts) that the traversal meets on `ray` within its `[tmin, tmax]`.
    #[inline]
    fn first_occluder(&self, ray: Ray, ignore: impl Fn(u32) -> bool) -> Option<u32> {
        let mut occluder = None;
        self.bvh.ray_traverse_miss(ray, |ray, k| {
            for i in self.leaf_range(k as u32, 1) {
                let t = intersect(&self.tris[i], ray);
                if t.is_finite() && !ignore(self.faces[i]) {
                    occluder = Some(i as u32);
                    return t;
                }
            }
            f32::INFINITY
        });
        occluder
    }

    /// Whether a face (but those `ignore` accepts) clearly lies on `ray` within its
    /// `[tmin, tmax]`: `Some(true)` for one clearly inside its triangle and clearly
    /// between the ray's ends, `Some(false)` for none and no doubt, `None` for none but
    /// a doubtful one: a hit within `margin` of either end of the ray, within twice
    /// [`RAY_BARY_EPS`] of a triangle's sides (where a ray through a shared edge meets
    /// both triangles, or slips between them), or a face the ray grazes (seen within
    /// 1e-4 of edge-on) near it. `Some(false)`: the ray of [`MeshBvh::misses`] from
    /// `tmin + margin` misses too; `Some(true)`: it hits.
    pub fn blocked(&self, ray: Ray, margin: f32, ignore: impl Fn(u32) -> bool) -> Option<bool> {
        let mut doubt = false;
        let missed = self.bvh.ray_traverse_miss(ray, |ray, k| {
            for i in self.leaf_range(k as u32, 1) {
                if ignore(self.faces[i]) {
                    continue;
                }
                match crossing(&self.tris[i], ray, margin) {
                    Crossing::Miss => {}
                    // Any distance below `tmax` ends the traversal.
                    Crossing::Hit => return ray.tmin,
                    Crossing::Doubt => doubt = true,
                }
            }
            f32::INFINITY
        });
        match (missed, doubt) {
            (false, _) => Some(true),
            (true, false) => Some(false),
            (true, true) => None,
        }
    }

    /// The nearest hit on `ray`: its distance and face.
    pub fn closest(&self, ray: Ray) -> Option<(f32, u32)> {
        self.closest_ignoring(ray, |_| false)
    }

    /// The nearest hit on `ray` of a face that `ignore` does not rule out: its distance
    /// and face.
    pub fn closest_ignoring(&self, ray: Ray, ignore: impl Fn(u32) -> bool) -> Option<(f32, u32)> {
        let mut hit = obvhs::ray::RayHit::none();
        let mut face = u32::MAX;
        let found = self.bvh.ray_traverse(ray, &mut hit, |ray, k| {
            let mut best = f32::INFINITY;
            for i in self.leaf_range(k as u32, 1) {
                let t = intersect(&self.tris[i], ray);
                // `ray.tmax` is the nearest hit so far: what the traversal keeps.
                if t < best && t < ray.tmax && !ignore(self.faces[i]) {
                    best = t;
                    face = self.faces[i];
                }
            }
            best
        });
        found.then_some((hit.t, face))
    }

    /// Calls `f(face, t)` for every hit on `ray` within its `[tmin, tmax]`.
    pub fn each_hit(&self, ray: Ray, mut f: impl FnMut(u32, f32)) {
        self.bvh.ray_traverse_anyhit(ray, |ray, k| {
            for i in self.leaf_range(k as u32, 1) {
                let t = intersect(&self.tris[i], ray);
                if t.is_finite() {
                    f(self.faces[i], t);
                }
            }
        });
    }

    /// Number of BVH primitives (clusters).
    pub fn clusters(&self) -> usize {
        self.start.len() - 1
    }
}

/// What a counting ray makes of one triangle.
enum Crossing {
    Miss,
    Hit,
    Doubt,
}

/// [`intersect`] for [`MeshBvh::blocked`]: a hit clearly inside the triangle
/// and clearly between the ray's ends, a clear miss, or neither.
#[inline]
fn crossing(tri: &Triangle, ray: &Ray, margin: f32) -> Crossing {
    const GRAZE: f32 = 1e-4;
    let e1 = tri.v1 - tri.v0;
    let e2 = tri.v2 - tri.v0;
    let p = ray.direction.cross(e2);
    let det = e1.dot(p);
    let n = e1.cross(e2);
    // (A NaN determinant counts as grazing too.)
    if det.abs() <= GRAZE * n.length() || det.is_nan() {
        // Seen (almost) edge-on: in doubt wherever the ray passes the triangle's box.
        let b = corner_bounds([tri.v0, tri.v1, tri.v2]);
        let b = Aabb::new(b.min - margin, b.max + margin);
        return if b.intersect_ray(ray) < f32::INFINITY {
            Crossing::Doubt
        } else {
            Crossing::Miss
        };
    }
    let inv = 1.0 / det;
    let s = ray.origin - tri.v0;
    let u = s.dot(p) * inv;
    let q = s.cross(e1);
    let v = ray.direction.dot(q) * inv;
    let w = 1.0 - u - v;
    let t = e2.dot(q) * inv;
    let eps = 2.0 * RAY_BARY_EPS;
    let (inside, outside) = (u.min(v).min(w) > eps, u.min(v).min(w) < -eps);
    let (between, beyond) = (
        t > ray.tmin + margin && t < ray.tmax - margin,
        t < ray.tmin - margin || t > ray.tmax + margin,
    );
    if outside || beyond {
        Crossing::Miss
    } else if inside && between {
        Crossing::Hit
    } else {
        Crossing::Doubt
    }
}

/// The least corner of the box around `positions`, and its extent (at least 1e-30 an
/// axis).
fn bounds_of(positions: &[Vec3]) -> (Vec3, Vec3) {
    let (lo, hi) = positions
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    (lo, (hi - lo).max(Vec3::splat(1e-30)))
}

/// How much every cluster's box is widened, for a model of `extent`. A ray along an
/// axis-aligned face (everywhere in CAD and LEGO models) lies in the plane of the
/// face's flat box, where the slab test is 0 · ∞ and drops the box whatever the
/// triangle test would say: a margin puts such rays inside.
fn box_margin(extent: Vec3) -> Vec3A {
    Vec3A::splat(1e-6 * extent.max_element())
}

/// The ray-test triangles of `faces`, in their order.
fn triangles_of(faces: &[u32], positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Triangle> {
    faces
        .par_iter()
        .map(|&f| {
            let [v0, v1, v2] = triangles[f as usize].map(|i| Vec3A::from(positions[i as usize]));
            Triangle { v0, v1, v2 }
        })
        .collect()
}

/// Sets `node`'s origin, scale and quantized child boxes for the boxes of its children
/// (`None` for an empty slot) as obvhs' `bvh2_to_cwbvh` does, and returns the node's
/// box. Its children, leaves and counts are left as they are.
fn encode_children(node: &mut CwBvhNode, children: &[Option<Aabb>; 8]) -> Aabb {
    let aabb = children
        .iter()
        .flatten()
        .fold(Aabb::empty(), |b, c| b.union(c));
    node.p = aabb.min.into();
    let e = ((aabb.max - aabb.min).max(Vec3A::splat(1e-20)) * (1.0 / 255.0))
        .log2()
        .ceil()
        .exp2();
    let rcp_e = 1.0 / e;
    let e = e.to_array().map(|c| (c.to_bits() >> 23) as u8);
    node.e = e;
    for (i, child) in children.iter().enumerate() {
        let Some(child) = child else { continue };
        let lo = ((child.min - aabb.min) * rcp_e)
            .floor()
            .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
        let hi = ((child.max - aabb.min) * rcp_e)
            .ceil()
            .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
        node.child_min_x[i] = lo.x as u8;
        node.child_min_y[i] = lo.y as u8;
        node.child_min_z[i] = lo.z as u8;
        node.child_max_x[i] = hi.x as u8;
        node.child_max_y[i] = hi.y as u8;
        node.child_max_z[i] = hi.z as u8;
    }
    aabb
}

/// The box of a triangle's corners.
#[inline]
fn corner_bounds([a, b, c]: [Vec3A; 3]) -> Aabb {
    Aabb::new(a.min(b).min(c), a.max(b).max(c))
}

/// The Morton code of `p` in a grid of 2²¹ cells an axis over the box from `lo`, with
/// `scale` = (2²¹ − 1) / the box's extent.
#[inline]
pub(crate) fn morton_of(p: Vec3, lo: Vec3, scale: Vec3) -> u64 {
    let q = ((p - lo) * scale).clamp(Vec3::ZERO, Vec3::splat((1u32 << 21) as f32 - 1.0));
    morton(q.x as u32, q.y as u32, q.z as u32)
}

/// Interleaves the low 21 bits of `x`, `y`, `z`.
fn morton(x: u32, y: u32, z: u32) -> u64 {
    fn spread(v: u32) -> u64 {
        let mut v = v as u64 & 0x1f_ffff;
        v = (v | v << 32) & 0x1f_0000_0000_ffff;
        v = (v | v << 16) & 0x1f_0000_ff00_00ff;
        v = (v | v << 8) & 0x100f_00f0_0f00_f00f;
        v = (v | v << 4) & 0x10c3_0c30_c30c_30c3;
        v = (v | v << 2) & 0x1249_2492_4924_9249;
        v
    }
    spread(x) | spread(y) << 1 | spread(z) << 2
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Trying the recent occluders first changes no answer: random rays through a
    /// soup of random triangles, each ignoring one face, answered with the hints warm
    /// (also from another mesh) and by the traversal alone; and the hints answer many.
    #[test]
    fn recent_occluders_change_no_answer() {
        let mut lcg = crate::util::test_rng::Lcg(11);
        let mut soup = |n: u32, size: f32| {
            let mut next = || lcg.f32() * 2.0 - 1.0;
            let mut positions = Vec::new();
            for _ in 0..n {
                let c = Vec3::new(next(), next(), next()) * 10.0;
                for _ in 0..3 {
                    positions.push(c + size * Vec3::new(next(), next(), next()));
                }
            }
            let triangles: Vec<[u32; 3]> = (0..n).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
            (positions, triangles)
        };
        let (positions, triangles) = soup(4000, 1.5);
        let bvh = MeshBvh::new(&positions, &triangles);
        // Hints from another mesh first: positions that name other faces here.
        let (other_p, other_t) = soup(300, 3.0);
        let other = MeshBvh::new(&other_p, &other_t);
        let mut rng = crate::util::test_rng::Lcg(3);
        let mut next = || rng.f32() * 2.0 - 1.0;
        for _ in 0..200 {
            let o = Vec3A::new(next(), next(), next()) * 10.0;
            other.misses(Ray::new(o, Vec3A::Z, 0.0, 30.0), |_| false);
        }
        let (mut hidden, mut before) = (0, 0);
        let mut o = Vec3A::ZERO;
        for r in 0..3000 {
            // Rays along one of a few directions, from origins that wander in small
            // steps and jump now and then, as a view's pieces do.
            let step = if r % 50 == 0 { 10.0 } else { 0.1 };
            o = (o + step * Vec3A::new(next(), next(), next()))
                .clamp(Vec3A::splat(-10.0), Vec3A::splat(10.0));
            let dir = [
                Vec3A::Z,
                Vec3A::new(0.6, 0.0, 0.8),
                Vec3A::new(-0.48, 0.6, 0.64),
            ][r / 500 % 3];
            let ray = Ray::new(o, dir, 1e-3, 10.0 + 10.0 * next().abs());
            let skip = (r * 7 % 4000) as u32;
            let walk = bvh.first_occluder(ray, |f| f == skip).is_none();
            // (The hints as they stand before this ray: one of them may answer it.)
            let warm = RECENT.with(Cell::get);
            let answered_by_hint = warm.iter().any(|&i| bvh.hint_hides(i, &ray, |f| f == skip));
            assert_eq!(bvh.misses(ray, |f| f == skip), walk, "ray {r}");
            hidden += !walk as usize;
            before += answered_by_hint as usize;
        }
        assert!(
            hidden > 600 && before > hidden / 2,
            "{hidden} hidden, {before} by a hint"
        );
    }

    /// A BVH refitted to moved corners answers rays as one built for them, and every
    /// decoded box holds what lies under it.
    #[test]
    fn a_moved_bvh_answers_as_a_fresh_one() {
        let mut lcg = crate::util::test_rng::Lcg(5);
        let mut next = || lcg.f32() * 2.0 - 1.0;
        let mut positions = Vec::new();
        for _ in 0..3000 {
            let c = Vec3::new(next(), next(), next()) * 10.0;
            for _ in 0..3 {
                positions.push(c + Vec3::new(next(), next(), next()));
            }
        }
        let triangles: Vec<[u32; 3]> = (0..3000).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        let old = MeshBvh::new(&positions, &triangles);
        // Moved by up to half a triangle, the box grown on one side.
        let moved: Vec<Vec3> = positions
            .iter()
            .map(|&p| p + 0.5 * Vec3::new(next(), next(), next()) + Vec3::X * p.x.max(0.0) * 0.2)
            .collect();
        let refit = old.moved(&moved, &triangles);
        let fresh = MeshBvh::new(&moved, &triangles);
        let (mut hits, mut hidden) = (0, 0);
        for r in 0..2000 {
            let o = Vec3A::new(next(), next(), next()) * 12.0;
            let dir = Vec3A::new(next(), next(), next()).normalize_or(Vec3A::Z);
            let ray = Ray::new(o, dir, 1e-3, 5.0 + 20.0 * next().abs());
            let skip = (r * 7 % 3000) as u32;
            let closest = refit.closest(ray).map(|(t, _)| t);
            assert_eq!(closest, fresh.closest(ray).map(|(t, _)| t), "ray {r}");
            let misses = refit.misses(ray, |f| f == skip);
            assert_eq!(misses, fresh.misses(ray, |f| f == skip), "ray {r}");
            hits += closest.is_some() as usize;
            hidden += !misses as usize;
        }
        assert!(hits > 300 && hidden > 300, "{hits} hits, {hidden} hidden");
        // Each node's decoded child boxes hold the child's triangles.
        fn holds(outer: &Aabb, inner: &Aabb) -> bool {
            outer.min.cmple(inner.min).all() && outer.max.cmpge(inner.max).all()
        }
        let mut under = vec![Aabb::empty(); refit.bvh.nodes.len()];
        for n in (0..refit.bvh.nodes.len()).rev() {
            let node = refit.bvh.nodes[n];
            for c in (0..8).filter(|&c| !node.is_child_empty(c)) {
                let inner = if node.is_leaf(c) {
                    let (first, count) = node.child_primitives(c);
                    refit
                        .leaf_range(first, count)
                        .fold(Aabb::empty(), |b, i| b.union(&refit.bounds(i)))
                } else {
                    under[node.child_node_index(c) as usize]
                };
                assert!(holds(&node.child_aabb(c), &inner), "node {n} child {c}");
                under[n] = under[n].union(&inner);
            }
        }
        assert!(holds(&refit.bvh.total_aabb, &under[0]));
    }

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(morton(1, 0, 0), 1);
        assert_eq!(morton(0, 1, 0), 2);
        assert_eq!(morton(0, 0, 1), 4);
        assert_eq!(morton(3, 0, 0), 0b1001);
        assert_eq!(morton(1 << 20, 0, 0), 1 << 60);
        assert_eq!(morton(0x1f_ffff, 0x1f_ffff, 0x1f_ffff), (1 << 63) - 1);
    }

    /// Every triangle is in exactly one cluster, and a ray down onto each triangle's
    /// centroid finds that triangle (or one at the same height) as the closest hit.
    #[test]
    fn every_face_once_and_found_by_rays() {
        // A 13 × 11 grid of squares (286 triangles), z = x·y/100.
        let (nx, ny) = (13u32, 11u32);
        let mut positions = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let (x, y) = (i as f32, j as f32);
                positions.push(Vec3::new(x, y, x * y / 100.0));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let v = j * (nx + 1) + i;
                triangles.push([v, v + 1, v + nx + 2]);
                triangles.push([v, v + nx + 2, v + nx + 1]);
            }
        }
        let bvh = MeshBvh::new(&positions, &triangles);
        assert!(bvh.clusters() * CLUSTER >= triangles.len());
        assert!(
            bvh.clusters() < triangles.len() / 2,
            "{} clusters",
            bvh.clusters()
        );
        let mut seen = bvh.faces().to_vec();
        seen.sort_unstable();
        assert_eq!(seen, (0..triangles.len() as u32).collect::<Vec<_>>());
        for (f, t) in triangles.iter().enumerate() {
            let c = t.iter().map(|&i| positions[i as usize]).sum::<Vec3>() / 3.0;
            let ray = Ray::new(
                Vec3A::new(c.x, c.y, 10.0),
                Vec3A::new(0.0, 0.0, -1.0),
                0.0,
                f32::INFINITY,
            );
            let (t, hit) = bvh.closest(ray).expect("a hit");
            assert_eq!(hit, f as u32);
            assert!((10.0 - t - c.z).abs() < 1e-4);
            // The same ray misses once that face is ignored only if it was the only one.
            assert!(bvh.misses(ray, |g| g == f as u32));
            assert!(!bvh.misses(ray, |_| false));
            let mut all = Vec::new();
            bvh.each_hit(ray, |g, _| all.push(g));
            assert_eq!(all, vec![f as u32]);
        }
    }

    /// A clear ray finds a stack of squares in its way, ignores the faces it is told
    /// to, and is in doubt through a square's diagonal (the edge its two triangles
    /// share), near a face at either end, and along a face seen edge-on — unless a face
    /// clearly lies in its way anyway.
    #[test]
    fn clear_rays_find_faces_in_the_way_or_doubt() {
        let (mut positions, mut triangles) = (Vec::new(), Vec::new());
        for z in 0..5u32 {
            let base = positions.len() as u32;
            for (x, y) in [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)] {
                positions.push(Vec3::new(x, y, z as f32));
            }
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base, base + 2, base + 3]);
        }
        // A wall at x = 6, edge-on to rays along z.
        let base = positions.len() as u32;
        for (y, z) in [(0.0, -1.0), (4.0, -1.0), (4.0, 5.0), (0.0, 5.0)] {
            positions.push(Vec3::new(6.0, y, z));
        }
        triangles.push([base, base + 1, base + 2]);
        triangles.push([base, base + 2, base + 3]);
        let bvh = MeshBvh::new(&positions, &triangles);
        let up =
            |x: f32, y: f32, z: f32, len: f32| Ray::new(Vec3A::new(x, y, z), Vec3A::Z, 0.0, len);
        let margin = 1e-3;
        let blocked = |ray: Ray, ignore: &dyn Fn(u32) -> bool| bvh.blocked(ray, margin, ignore);
        // From below the stack, past it; between two squares; above it.
        assert_eq!(blocked(up(1.0, 3.0, -0.5, 10.0), &|_| false), Some(true));
        assert_eq!(blocked(up(1.0, 3.0, 1.5, 1.0), &|_| false), Some(true));
        assert_eq!(blocked(up(1.0, 3.0, 1.5, 0.4), &|_| false), Some(false));
        assert_eq!(blocked(up(1.0, 3.0, 4.5, 10.0), &|_| false), Some(false));
        // Ignoring the faces of the square at z = 2 (faces 4 and 5).
        assert_eq!(
            blocked(up(1.0, 3.0, 1.5, 1.0), &|f| f / 2 == 2),
            Some(false)
        );
        // Through the top square's diagonal, from a face, to a face: in doubt; but
        // through the diagonals of the whole stack, its squares' diagonals all doubtful.
        assert_eq!(blocked(up(2.0, 2.0, 3.5, 1.0), &|_| false), None);
        assert_eq!(blocked(up(2.0, 2.0, -0.5, 10.0), &|_| false), None);
        assert_eq!(blocked(up(1.0, 3.0, 4.0, 10.0), &|_| false), None);
        assert_eq!(blocked(up(1.0, 3.0, 3.5, 0.5), &|_| false), None);
        // From a face, but with another square clearly in the way.
        assert_eq!(blocked(up(1.0, 3.0, 3.0, 10.0), &|_| false), Some(true));
        // Along the wall, and beside it.
        assert_eq!(blocked(up(6.0, 2.0, -0.5, 10.0), &|_| false), None);
        assert_eq!(blocked(up(7.0, 2.0, -0.5, 10.0), &|_| false), Some(false));
    }
}
