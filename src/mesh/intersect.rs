//! **Intersection lines**, once per model: where two triangles of the mesh pass through
//! each other (of two objects, or of one object with itself).
//!
//! The model's BVH walked against itself finds the pairs whose bounds overlap (cost ≈
//! overlapping node pairs, never all pairs of triangles); each pair that shares no vertex gets the
//! exact segment of the two triangles. The segment's ends are where an edge of one
//! triangle crosses the other triangle, so they are named by that (edge, triangle) pair:
//! the segment of the triangle across the edge ends at the same point, and the segments
//! chain through it. Touching faces — coplanar, or meeting at a vertex or an edge (bricks
//! stacked on bricks) — have no segment: each triangle must have corners strictly on both
//! sides of the other's plane.

use crate::mesh::bvh::MeshBvh;
use glam::{DVec3, Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

/// The intersection segments of a mesh.
#[derive(Clone, Debug, Default)]
pub struct Intersections {
    /// Segment ends, indices into `points`.
    pub ends: Vec<[u32; 2]>,
    /// The two triangles each segment lies on.
    pub faces: Vec<[u32; 2]>,
    /// The end points (centred frame, as the mesh).
    pub points: Vec<Vec3>,
}

/// Names an end point: the edge of one triangle (or, where a corner lies exactly in the
/// other's plane, the corner's vertex, with the top bit set) and the other triangle.
type Key = u64;

const VERTEX_KEY: u64 = 1 << 63;

/// Finds the intersection segments of `triangles` over `positions`, with `bvh` built
/// over them. `face_edges[t][i]` is the edge between corners `i` and `i + 1` of
/// triangle `t`.
///
/// `skip`, where given, names boxes (their least and greatest corners) whose segments
/// are not wanted (a view's occlusion buffer proving them hidden): the walk does not
/// search the BVH's nodes and triangles it names. The segments found are then those of
/// the full search that do not lie in a skipped box (the box of one of their triangles,
/// or of a node around it), in the same order, their points numbered in the same order
/// and placed bit for bit the same.
pub fn find(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    face_edges: &[[u32; 3]],
    bvh: &MeshBvh,
    skip: Option<&(dyn Fn(Vec3, Vec3) -> bool + Sync)>,
) -> Intersections {
    if triangles.len() < 2 || bvh.bvh.nodes.is_empty() {
        return Intersections::default();
    }
    // Every node's children decoded once, into one array: those of node `n` are
    // `kids[start[n]..start[n + 1]]`.
    let nodes = &bvh.bvh.nodes;
    let mut start = Vec::with_capacity(nodes.len() + 1);
    start.push(0u32);
    let mut kids = Vec::with_capacity(nodes.len() * 4);
    for n in nodes {
        kids.extend((0..8).filter(|&c| !n.is_child_empty(c)).map(|c| {
            let child = if n.is_leaf(c) {
                let (start, count) = n.child_primitives(c);
                Child::Leaf(start, count)
            } else {
                Child::Node(n.child_node_index(c))
            };
            Kid {
                child,
                bounds: n.child_aabb(c),
                skipped: false,
            }
        }));
        start.push(kids.len() as u32);
    }
    // Each node's and each triangle's box asked about once, up front: asking about the
    // overlap of every pair the walk meets instead (a smaller box, so more often
    // skipped) took more time than it saved, 5 million boxes on the AT-ST against
    // 0.7 million nodes and 1 million triangles.
    let skipped = match skip {
        Some(skip) => {
            let skips = |b: &Aabb| skip(b.min.into(), b.max.into());
            kids.par_iter_mut()
                .for_each(|k| k.skipped = skips(&k.bounds));
            (0..bvh.faces().len())
                .into_par_iter()
                .map(|i| skips(&bvh.bounds(i)))
                .collect()
        }
        None => Vec::new(),
    };
    // The corners' vertex ids in the BVH's order, beside its triangles: the walk meets
    // the pairs leaf by leaf, and most of them share a vertex (neighbours) or lie
    // clear of each other's plane, which these two decide without touching the mesh.
    let ids: Vec<[u32; 3]> = bvh
        .faces()
        .par_iter()
        .map(|&f| triangles[f as usize])
        .collect();
    let walk = Walk {
        bvh,
        kids,
        start,
        skipped,
        test: &|i: usize, j: usize, out: &mut Vec<Found>| {
            let (tria, trib) = (ids[i], ids[j]);
            if tria.iter().any(|v| trib.contains(v)) {
                return;
            }
            if clear_of_planes(bvh.triangle(i), bvh.triangle(j)) {
                return;
            }
            // The smaller face first, whichever the walk met first: the segment (its
            // direction, its rounding) is then the same for any BVH.
            let (ta, tb) = (bvh.faces()[i], bvh.faces()[j]);
            let ((ta, tria), (tb, trib)) = if ta < tb {
                ((ta, tria), (tb, trib))
            } else {
                ((tb, trib), (ta, tria))
            };
            if let Some(seg) = segment(positions, [ta, tb], [tria, trib], face_edges) {
                out.push((seg.0, seg.1, [ta, tb]));
            }
        },
    };
    let mut found = Vec::new();
    walk.node_with_itself(0, 0, &mut found);

    // Name the end points.
    let mut keys: Vec<(Key, u32)> = found
        .iter()
        .enumerate()
        .flat_map(|(i, f)| [(f.0[0], 2 * i as u32), (f.0[1], 2 * i as u32 + 1)])
        .collect();
    keys.par_sort_unstable();
    // One point per key, and one per position: where an edge crosses the other
    // triangle exactly on that triangle's edge, the segments on either side of it name
    // the same point by two keys. Points are numbered in the order of the keys that
    // name them first.
    let (point_of, points) = name_points(&keys, |j| {
        found[(j / 2) as usize].1[(j % 2) as usize].as_vec3()
    });
    // A segment whose ends are one point (a crossing exactly at a corner) is dropped.
    let keep: Vec<usize> = (0..found.len())
        .filter(|&i| point_of[2 * i] != point_of[2 * i + 1])
        .collect();
    Intersections {
        ends: keep
            .iter()
            .map(|&i| [point_of[2 * i], point_of[2 * i + 1]])
            .collect(),
        faces: keep.iter().map(|&i| found[i].2).collect(),
        points,
    }
}

/// The point of every key's group of `keys` (sorted), one per distinct position
/// (`at(j)` of a group's first entry `j`), numbered in the order of the groups that have
/// them first: per entry `j` (the second of its pair), its point's index; and the
/// points. On both cores: the groups' positions sorted, not hashed one by one.
fn name_points(keys: &[(Key, u32)], at: impl Fn(u32) -> Vec3 + Sync) -> (Vec<u32>, Vec<Vec3>) {
    // Where each group starts.
    let starts: Vec<u32> = (0..keys.len() as u32)
        .into_par_iter()
        .filter(|&i| i == 0 || keys[i as usize].0 != keys[i as usize - 1].0)
        .collect();
    let position = |g: usize| at(keys[starts[g] as usize].1);
    // The groups by position: in each run of one position, the first group names it.
    let mut by_position: Vec<([u32; 3], u32)> = (0..starts.len())
        .into_par_iter()
        .map(|g| (position(g).to_array().map(f32::to_bits), g as u32))
        .collect();
    by_position.par_sort_unstable();
    let mut first_of = vec![0u32; starts.len()];
    for run in by_position.chunk_by(|a, b| a.0 == b.0) {
        for &(_, g) in run {
            first_of[g as usize] = run[0].1;
        }
    }
    drop(by_position);
    // A point per group that names one, in group order.
    let mut id = vec![0u32; starts.len()];
    let mut points = Vec::new();
    for g in 0..starts.len() {
        if first_of[g] as usize == g {
            id[g] = points.len() as u32;
            points.push(position(g));
        }
    }
    let mut point_of = vec![0u32; keys.len()];
    for (g, group) in keys.chunk_by(|a, b| a.0 == b.0).enumerate() {
        for &(_, j) in group {
            point_of[j as usize] = id[first_of[g] as usize];
        }
    }
    (point_of, points)
}

/// A segment found: its ends' keys and points, its two triangles.
type Found = ([Key; 2], [DVec3; 2], [u32; 2]);

/// A child of a BVH node: an inner node, or a leaf's run of primitives.
#[derive(Clone, Copy)]
enum Child {
    Node(u32),
    Leaf(u32, u32),
}

/// A child with its box, and whether the walk skips it.
#[derive(Clone, Copy)]
struct Kid {
    child: Child,
    bounds: Aabb,
    skipped: bool,
}

/// The BVH walked against itself: every pair of triangles whose bounds overlap is
/// tested once, and only those (cost ≈ overlapping node pairs).
struct Walk<'a> {
    bvh: &'a MeshBvh,
    /// The children of every node, decoded once: those of node `n` are
    /// `kids[start[n]..start[n + 1]]`.
    kids: Vec<Kid>,
    start: Vec<u32>,
    /// Per triangle of the BVH's order, whether the walk skips it (empty where it
    /// skips none).
    skipped: Vec<bool>,
    /// Tests the pair of triangles `i`, `j` of the BVH's order.
    test: &'a (dyn Fn(usize, usize, &mut Vec<Found>) + Sync),
}

/// Levels of the walk that split into parallel tasks.
const PARALLEL_DEPTH: u32 = 3;

impl Walk<'_> {
    fn children(&self, node: u32) -> &[Kid] {
        let (s, e) = (self.start[node as usize], self.start[node as usize + 1]);
        &self.kids[s as usize..e as usize]
    }

    /// The triangles of a leaf that the walk does not skip.
    fn leaf(&self, start: u32, count: u32) -> impl Iterator<Item = usize> + Clone + '_ {
        self.bvh
            .leaf_range(start, count)
            .filter(|&i| self.skipped.get(i) != Some(&true))
    }

    /// The pairs within node `node` (at `depth`), added to `out`.
    fn node_with_itself(&self, node: u32, depth: u32, out: &mut Vec<Found>) {
        let kids = self.children(node);
        // A child with itself, or a pair of overlapping children.
        let run = |i: usize, j: usize, out: &mut Vec<Found>| {
            let (a, b) = (kids[i], kids[j]);
            if i == j {
                if a.skipped {
                    return;
                }
                match a.child {
                    Child::Node(n) => self.node_with_itself(n, depth + 1, out),
                    Child::Leaf(s, c) => self.leaf_with_itself(s, c, out),
                }
            } else if a.bounds.intersect_aabb(&b.bounds) {
                self.pair(a, b, out);
            }
        };
        let tasks = (0..kids.len()).flat_map(|i| (i..kids.len()).map(move |j| (i, j)));
        if depth < PARALLEL_DEPTH {
            let tasks: Vec<(usize, usize)> = tasks.collect();
            let found: Vec<Vec<Found>> = tasks
                .par_iter()
                .map(|&(i, j)| {
                    let mut out = Vec::new();
                    run(i, j, &mut out);
                    out
                })
                .collect();
            out.extend(found.into_iter().flatten());
        } else {
            for (i, j) in tasks {
                run(i, j, out);
            }
        }
    }

    fn leaf_with_itself(&self, start: u32, count: u32, out: &mut Vec<Found>) {
        let mut tris = self.leaf(start, count);
        while let Some(i) = tris.next() {
            let bi = self.bvh.bounds(i);
            for j in tris.clone() {
                if bi.intersect_aabb(&self.bvh.bounds(j)) {
                    (self.test)(i, j, out);
                }
            }
        }
    }

    fn open_b(&self, a: Kid, b: Kid, out: &mut Vec<Found>) {
        let Child::Node(nb) = b.child else { return };
        for &c in self.children(nb) {
            if a.bounds.intersect_aabb(&c.bounds) {
                self.pair(a, c, out);
            }
        }
    }

    fn pair(&self, a: Kid, b: Kid, out: &mut Vec<Found>) {
        // The segments of a pair lie in both boxes.
        if a.skipped || b.skipped {
            return;
        }
        match (a.child, b.child) {
            (Child::Leaf(sa, ca), Child::Leaf(sb, cb)) => {
                for i in self.leaf(sa, ca) {
                    let bi = self.bvh.bounds(i);
                    if !bi.intersect_aabb(&b.bounds) {
                        continue;
                    }
                    for j in self.leaf(sb, cb) {
                        if bi.intersect_aabb(&self.bvh.bounds(j)) {
                            (self.test)(i, j, out);
                        }
                    }
                }
            }
            // Open the inner node with the larger box (or the only inner one).
            (Child::Node(na), bk) => {
                let open_a = matches!(bk, Child::Leaf(..))
                    || a.bounds.diagonal().length_squared() >= b.bounds.diagonal().length_squared();
                if open_a {
                    for &c in self.children(na) {
                        if c.bounds.intersect_aabb(&b.bounds) {
                            self.pair(c, b, out);
                        }
                    }
                } else {
                    self.open_b(a, b, out);
                }
            }
            (Child::Leaf(..), Child::Node(_)) => self.open_b(a, b, out),
        }
    }
}

/// Whether the corners of one triangle lie all on one side of the other's plane, by a
/// margin that no rounding of [`segment`]'s exact (f64) test can cross: then that test
/// finds no crossing either. A cheap f32 filter; `false` means "test it".
#[inline]
fn clear_of_planes(a: &Triangle, b: &Triangle) -> bool {
    let side = |q: &Triangle, p: &Triangle| {
        let (e1, e2) = (q.v1 - q.v0, q.v2 - q.v0);
        let n = e1.cross(e2);
        let s = [p.v0, p.v1, p.v2].map(|c| n.dot(c - q.v0));
        // |n|·|p − q0| bounds |s|, and the f32 rounding of each step is a few ulps of
        // that (L1 norms bound the L2 ones from above).
        let l1 = |v: Vec3A| v.abs().element_sum();
        let reach = [p.v0, p.v1, p.v2].map(|c| l1(c - q.v0));
        let tol = 1e-5 * l1(e1) * l1(e2) * reach[0].max(reach[1]).max(reach[2]);
        s.iter().all(|&x| x > tol) || s.iter().all(|&x| x < -tol)
    };
    side(a, b) || side(b, a)
}

/// Where the triangle `tri` (corners `p`) crosses the plane `(n, d)`: the end points of
/// the crossing, each with its key against the other triangle `other`. `None` unless
/// the triangle has corners strictly on both sides of the plane.
fn crossing(
    p: [DVec3; 3],
    tri: [u32; 3],
    edges: [u32; 3],
    n: DVec3,
    d: f64,
    other: u32,
) -> Option<[(Key, DVec3); 2]> {
    let s = p.map(|q| n.dot(q) - d);
    if !(s.iter().any(|&x| x > 0.0) && s.iter().any(|&x| x < 0.0)) {
        return None;
    }
    let mut out = [(0, DVec3::ZERO); 2];
    let mut k = 0;
    for i in 0..3 {
        let j = (i + 1) % 3;
        if s[i] == 0.0 {
            out[k.min(1)] = (VERTEX_KEY | (tri[i] as u64) << 32 | other as u64, p[i]);
            k += 1;
        } else if (s[i] > 0.0) != (s[j] > 0.0) && s[j] != 0.0 {
            // The same point, bit for bit, whichever triangle of the edge asks.
            let (a, b, sa, sb) = if tri[i] < tri[j] {
                (p[i], p[j], s[i], s[j])
            } else {
                (p[j], p[i], s[j], s[i])
            };
            out[k.min(1)] = (
                (edges[i] as u64) << 32 | other as u64,
                a + (b - a) * (sa / (sa - sb)),
            );
            k += 1;
        }
    }
    (k == 2).then_some(out)
}

/// The exact segment where triangles `t[0]` and `t[1]` (vertex ids `tri`) meet, with
/// its end points' keys; `None` where they do not cross (or only touch).
fn segment(
    positions: &[Vec3],
    t: [u32; 2],
    tri: [[u32; 3]; 2],
    face_edges: &[[u32; 3]],
) -> Option<([Key; 2], [DVec3; 2])> {
    let p = tri.map(|tr| tr.map(|v| positions[v as usize].as_dvec3()));
    let plane = |q: [DVec3; 3]| {
        let n = (q[1] - q[0]).cross(q[2] - q[0]);
        (n, n.dot(q[0]))
    };
    let (na, da) = plane(p[0]);
    let (nb, db) = plane(p[1]);
    if na == DVec3::ZERO || nb == DVec3::ZERO {
        return None;
    }
    let ca = crossing(p[0], tri[0], face_edges[t[0] as usize], nb, db, t[1])?;
    let cb = crossing(p[1], tri[1], face_edges[t[1] as usize], na, da, t[0])?;
    // Both crossings lie on the line where the planes meet: overlap them along it.
    let dir = na.cross(nb);
    if dir.length_squared() == 0.0 {
        return None;
    }
    let along = |q: DVec3| dir.dot(q);
    let order = |c: [(Key, DVec3); 2]| {
        if along(c[0].1) <= along(c[1].1) {
            c
        } else {
            [c[1], c[0]]
        }
    };
    let (ca, cb) = (order(ca), order(cb));
    let start = if along(ca[0].1) >= along(cb[0].1) {
        ca[0]
    } else {
        cb[0]
    };
    let end = if along(ca[1].1) <= along(cb[1].1) {
        ca[1]
    } else {
        cb[1]
    };
    if along(end.1) - along(start.1) <= 1e-12 * dir.length() * (p[0][1] - p[0][0]).length() {
        return None;
    }
    Some(([start.0, end.0], [start.1, end.1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`super::find`] with each triangle's edges numbered on their own (3t, 3t + 1, 3t + 2).
    fn find(positions: &[Vec3], triangles: &[[u32; 3]]) -> Intersections {
        find_skipping(positions, triangles, None)
    }

    fn find_skipping(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        skip: Option<&(dyn Fn(Vec3, Vec3) -> bool + Sync)>,
    ) -> Intersections {
        let face_edges: Vec<[u32; 3]> = (0..triangles.len() as u32)
            .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
            .collect();
        let bvh = MeshBvh::new(positions, triangles);
        super::find(positions, triangles, &face_edges, &bvh, skip)
    }

    /// A walk that skips boxes finds the full walk's segments in the same order, their
    /// points bit for bit and numbered in the same order, leaving out only segments
    /// inside a skipped box: in a soup of small random triangles, with every box that
    /// lies wholly at x > 0 skipped, every segment reaching x < 0 is found, and some of
    /// those at x > 0 are not.
    #[test]
    fn skipped_boxes_leave_out_only_their_own_segments() {
        let mut lcg = crate::util::test_rng::Lcg(5);
        let mut next = || lcg.f32() * 2.0 - 1.0;
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for t in 0..3000u32 {
            let c = Vec3::new(next(), next(), next());
            for _ in 0..3 {
                positions.push(c + 0.15 * Vec3::new(next(), next(), next()));
            }
            triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        let full = find(&positions, &triangles);
        let part = find_skipping(&positions, &triangles, Some(&|lo: Vec3, _| lo.x > 0.0));
        let segment =
            |ix: &Intersections, k: usize| (ix.faces[k], ix.ends[k].map(|p| ix.points[p as usize]));
        // The part's segments, matched in order to the full walk's.
        let mut at = 0;
        let mut point_of = vec![None; part.points.len()];
        for k in 0..part.ends.len() {
            let s = segment(&part, k);
            while segment(&full, at) != s {
                let (_, ends) = segment(&full, at);
                assert!(
                    ends.iter().all(|p| p.x > 0.0),
                    "segment {at} of the full walk reaches x < 0 and is missing"
                );
                at += 1;
            }
            for (p, q) in part.ends[k].into_iter().zip(full.ends[at]) {
                assert!(point_of[p as usize].is_none_or(|f| f == q));
                point_of[p as usize] = Some(q);
            }
            at += 1;
        }
        for k in at..full.ends.len() {
            assert!(segment(&full, k).1.iter().all(|p| p.x > 0.0));
        }
        // Points numbered in the same order (those of a segment dropped for ending
        // where it starts have none).
        let point_of: Vec<u32> = point_of.into_iter().flatten().collect();
        assert!(point_of.windows(2).all(|w| w[0] < w[1]));
        let left_out = full.ends.len() - part.ends.len();
        assert!(
            full.ends.len() > 1000 && left_out > 100 && part.ends.len() > 500,
            "{} segments, {left_out} left out",
            full.ends.len()
        );
    }

    /// Two unit squares (two triangles each) crossing at right angles: one in z = 0,
    /// one in x = 0.5 spanning z = −0.5..0.5; they meet along x = 0.5, z = 0, y ∈ [0, 1].
    #[test]
    fn crossing_squares_meet_along_one_line() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.5, -0.2, -0.5),
            Vec3::new(0.5, 1.2, -0.5),
            Vec3::new(0.5, 1.2, 0.5),
            Vec3::new(0.5, -0.2, 0.5),
        ];
        let triangles = vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
        let ix = find(&positions, &triangles);
        let total: f32 = ix
            .ends
            .iter()
            .map(|e| ix.points[e[0] as usize].distance(ix.points[e[1] as usize]))
            .sum();
        assert!((total - 1.0).abs() < 1e-5, "length {total}");
        for p in &ix.points {
            assert!((p.x - 0.5).abs() < 1e-6 && p.z.abs() < 1e-6, "{p}");
        }
    }

    /// The f32 filter only rules out pairs the exact test finds no segment for: random
    /// pairs of triangles, many of them nearly coplanar or just touching.
    #[test]
    fn plane_filter_rejects_only_pairs_without_a_segment() {
        let mut lcg = crate::util::test_rng::Lcg(11);
        let mut next = || lcg.f32() - 0.5;
        let (mut rejected, mut crossing) = (0, 0);
        for k in 0..20000 {
            let mut p: Vec<Vec3> = (0..6).map(|_| Vec3::new(next(), next(), next())).collect();
            if k % 3 == 0 {
                // Flatten the second triangle onto the first's plane, give or take a hair.
                let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                let p0 = p[0];
                for q in &mut p[3..6] {
                    *q -= n * (n.dot(*q - p0) + next() * 1e-6);
                }
            }
            let tris = [[0, 1, 2], [3, 4, 5]];
            let face_edges = [[0, 1, 2], [3, 4, 5]];
            let t = |i: usize| Triangle {
                v0: p[tris[i][0] as usize].into(),
                v1: p[tris[i][1] as usize].into(),
                v2: p[tris[i][2] as usize].into(),
            };
            let exact = segment(&p, [0, 1], tris, &face_edges);
            crossing += exact.is_some() as usize;
            if clear_of_planes(&t(0), &t(1)) {
                rejected += 1;
                assert!(exact.is_none(), "pair {k}: {p:?}");
            }
        }
        assert!(
            rejected > 5000 && crossing > 1000,
            "{rejected} rejected, {crossing} crossing"
        );
    }

    /// The points named on both cores are those of a plain pass over the sorted keys
    /// with a map of positions: one per key, one per position, numbered in the order of
    /// the keys that first name them. Random keys, many naming a shared position.
    #[test]
    fn points_are_named_as_one_pass_with_a_map_names_them() {
        let mut lcg = crate::util::test_rng::Lcg(5);
        for n in [1usize, 2, 7, 300, 5000] {
            // Entry j (0..2n) has a key from a small range (so keys repeat) and a
            // position from a smaller one (so positions repeat across keys).
            let mut keys: Vec<(Key, u32)> = (0..2 * n as u32)
                .map(|j| ((lcg.f32() * n as f32) as u64, j))
                .collect();
            keys.sort_unstable();
            let key_of: std::collections::HashMap<u32, Key> =
                keys.iter().map(|&(k, j)| (j, k)).collect();
            let at = |j: u32| {
                let k = key_of[&j];
                Vec3::new((k % 7) as f32, (k % 3) as f32, 0.5)
            };
            let (point_of, points) = name_points(&keys, at);
            let mut want_of = vec![u32::MAX; keys.len()];
            let mut want = Vec::new();
            let mut ids: std::collections::HashMap<[u32; 3], u32> = Default::default();
            for group in keys.chunk_by(|a, b| a.0 == b.0) {
                let p = at(group[0].1);
                let id = *ids
                    .entry(p.to_array().map(f32::to_bits))
                    .or_insert_with(|| {
                        want.push(p);
                        want.len() as u32 - 1
                    });
                for &(_, j) in group {
                    want_of[j as usize] = id;
                }
            }
            assert_eq!(points, want, "{n} keys");
            assert_eq!(point_of, want_of, "{n} keys");
        }
    }

    /// A square resting on another (touching along a face) has no intersection.
    #[test]
    fn touching_faces_do_not_intersect() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.2, 0.2, 0.0),
            Vec3::new(0.8, 0.2, 0.0),
            Vec3::new(0.8, 0.8, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(0.5, 0.5, 1.0),
            Vec3::new(0.9, 0.1, 1.0),
        ];
        // Coplanar overlap, and a triangle standing on the plane at one corner.
        let triangles = vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]];
        let ix = find(&positions, &triangles);
        assert!(ix.ends.is_empty(), "{:?}", ix.ends);
    }
}
