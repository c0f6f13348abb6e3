//! Coplanar neighbours merged into convex polygons, once per mesh.
//!
//! In: the edge table and the vertices. Out: [`CoplanarPolygons`]: faces grouped into
//! strictly convex polygons of up to [`MAX_CORNERS`] corners, each face in one at most.
//! A polygon grows from its lowest face, in face order: across a manifold edge of its
//! outline it takes the unclaimed neighbour facing the same way whose far vertex lies in
//! the seed's plane (within [`PLANAR_REL`] of the model's diagonal), where the outline
//! with that vertex stays strictly convex.
//!
//! The occlusion buffer rasterises a polygon as one: a cell cut by a diagonal between
//! two of its triangles is covered by the polygon but by neither alone, and on CAD and
//! LEGO models, whose faces are rectangles split in two and fans of studs' tops, those
//! cells are a large part of every face's image.

use glam::Vec3;

use super::adjacency::{EdgeTopology, Topology, NO_FACE};

/// How far (relative to the model's diagonal) a vertex may lie from a polygon's plane:
/// 1/20 of the occlusion buffer's margin (twice the rays' offset), so that the polygon's
/// plane stands for its triangles within a sliver of that margin.
pub const PLANAR_REL: f32 = 1e-6;

/// The most corners a polygon has.
pub const MAX_CORNERS: usize = 12;

/// A face in no polygon.
pub const NO_POLYGON: u32 = u32::MAX;

/// How nearly straight (the sine of the turn) a polygon's corner may be.
const MIN_TURN: f32 = 1e-6;

/// A mesh's faces merged into convex coplanar polygons (see the module's documentation).
#[derive(Clone, Debug, Default)]
pub struct CoplanarPolygons {
    /// Per face: its polygon, or [`NO_POLYGON`].
    of_face: Vec<u32>,
    /// Polygon `k`'s corners, counter-clockwise in its faces' winding:
    /// `corners[corner_start[k]..corner_start[k + 1]]`.
    corner_start: Vec<u32>,
    corners: Vec<u32>,
    /// Polygon `k`'s faces, the lowest first: `faces[face_start[k]..face_start[k + 1]]`.
    face_start: Vec<u32>,
    faces: Vec<u32>,
}

impl CoplanarPolygons {
    /// The polygons of the mesh `topo` over `positions`.
    pub fn new(topo: &Topology, positions: &[Vec3], diagonal: f32) -> CoplanarPolygons {
        let mut out = CoplanarPolygons {
            of_face: vec![NO_POLYGON; topo.triangles.len()],
            corner_start: vec![0],
            face_start: vec![0],
            ..CoplanarPolygons::default()
        };
        let mut grower = Grower {
            topo,
            positions,
            tol: PLANAR_REL * diagonal,
            outline: Vec::new(),
            members: Vec::new(),
        };
        for seed in 0..topo.triangles.len() as u32 {
            if out.of_face[seed as usize] != NO_POLYGON {
                continue;
            }
            let k = out.corner_start.len() as u32 - 1;
            if !grower.grow(seed, k, &mut out.of_face) {
                continue;
            }
            out.corners.extend(grower.outline.iter().map(|&(v, _)| v));
            out.corner_start.push(out.corners.len() as u32);
            out.faces.extend_from_slice(&grower.members);
            out.face_start.push(out.faces.len() as u32);
        }
        out
    }

    /// The polygon of face `f`, if it is in one.
    #[inline]
    pub fn of(&self, f: u32) -> Option<u32> {
        self.of_face
            .get(f as usize)
            .copied()
            .filter(|&k| k != NO_POLYGON)
    }

    /// Polygon `k`'s corners (vertex ids), counter-clockwise in its faces' winding.
    #[inline]
    pub fn corners(&self, k: u32) -> &[u32] {
        &self.corners
            [self.corner_start[k as usize] as usize..self.corner_start[k as usize + 1] as usize]
    }

    /// Polygon `k`'s faces, the lowest first.
    #[inline]
    pub fn faces(&self, k: u32) -> &[u32] {
        &self.faces[self.face_start[k as usize] as usize..self.face_start[k as usize + 1] as usize]
    }

    /// Polygons given as (corners, faces, the lowest first) over a mesh of `faces`
    /// faces, for tests of what reads them.
    #[cfg(test)]
    pub(crate) fn from_lists(faces: usize, polygons: &[([u32; 4], [u32; 2])]) -> CoplanarPolygons {
        let mut out = CoplanarPolygons {
            of_face: vec![NO_POLYGON; faces],
            corner_start: vec![0],
            face_start: vec![0],
            ..CoplanarPolygons::default()
        };
        for (k, (corners, members)) in polygons.iter().enumerate() {
            out.corners.extend_from_slice(corners);
            out.corner_start.push(out.corners.len() as u32);
            out.faces.extend_from_slice(members);
            out.face_start.push(out.faces.len() as u32);
            for &f in members {
                out.of_face[f as usize] = k as u32;
            }
        }
        out
    }

    /// How many polygons there are.
    pub fn len(&self) -> usize {
        self.corner_start.len() - 1
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Grows one polygon: its outline (each corner with the edge to the next) and faces.
struct Grower<'a> {
    topo: &'a Topology,
    positions: &'a [Vec3],
    tol: f32,
    outline: Vec<(u32, u32)>,
    members: Vec<u32>,
}

impl Grower<'_> {
    /// Grows polygon `k` from face `seed`, claiming its faces in `of_face`; `false` (and
    /// nothing claimed) where no neighbour joins the seed.
    fn grow(&mut self, seed: u32, k: u32, of_face: &mut [u32]) -> bool {
        let t = self.topo.triangles[seed as usize];
        let p = t.map(|v| self.positions[v as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if n == Vec3::ZERO {
            return false;
        }
        self.outline.clear();
        self.members.clear();
        for i in 0..3 {
            let Some(e) = self.edge_of(seed, t[i], t[(i + 1) % 3]) else {
                return false;
            };
            self.outline.push((t[i], e));
        }
        self.members.push(seed);
        of_face[seed as usize] = k;
        // Round the outline, each edge in turn, until a whole round takes nothing in (an
        // edge taken in is tried again: it is the new side toward the corner it added).
        let (mut i, mut failed) = (0, 0);
        while self.outline.len() < MAX_CORNERS && failed < self.outline.len() {
            if self.take_across(i, n, p[0], k, of_face) {
                failed = 0;
            } else {
                failed += 1;
                i = (i + 1) % self.outline.len();
            }
        }
        if self.members.len() == 1 {
            of_face[seed as usize] = NO_POLYGON;
            return false;
        }
        true
    }

    /// Takes in the neighbour across the outline's edge `i` (from corner `i` to the
    /// next), if it fits; whether it did.
    fn take_across(
        &mut self,
        i: usize,
        n: Vec3,
        origin: Vec3,
        k: u32,
        of_face: &mut [u32],
    ) -> bool {
        let len = self.outline.len();
        let ((u, e), v) = (self.outline[i], self.outline[(i + 1) % len].0);
        let edge = &self.topo.edges[e as usize];
        if edge.topology != EdgeTopology::Manifold || edge.faces[1] == NO_FACE {
            return false;
        }
        let g = if of_face[edge.faces[0] as usize] == k {
            edge.faces[1]
        } else {
            edge.faces[0]
        };
        if of_face[g as usize] != NO_POLYGON || self.topo.normals[g as usize].dot(n) <= 0.0 {
            return false;
        }
        let Some(&w) = self.topo.triangles[g as usize]
            .iter()
            .find(|&&x| x != u && x != v)
        else {
            return false;
        };
        let at = |x: u32| self.positions[x as usize];
        if n.dot(at(w) - origin).abs() > self.tol {
            return false;
        }
        let (prev, next) = (
            self.outline[(i + len - 1) % len].0,
            self.outline[(i + 2) % len].0,
        );
        let convex = [(prev, u, w), (u, w, v), (w, v, next)]
            .iter()
            .all(|&(a, b, c)| turns_left(at(a), at(b), at(c), n));
        if !convex {
            return false;
        }
        let (Some(uw), Some(wv)) = (self.edge_of(g, u, w), self.edge_of(g, w, v)) else {
            return false;
        };
        self.outline[i].1 = uw;
        self.outline.insert(i + 1, (w, wv));
        self.members.push(g);
        of_face[g as usize] = k;
        true
    }

    /// The edge of face `f` between vertices `a` and `b`.
    fn edge_of(&self, f: u32, a: u32, b: u32) -> Option<u32> {
        let key = [a.min(b), a.max(b)];
        self.topo.face_edges[f as usize]
            .iter()
            .copied()
            .find(|&e| self.topo.edges[e as usize].v == key)
    }
}

/// Whether the path a → b → c turns left about `n`, and not nearly straight.
fn turns_left(a: Vec3, b: Vec3, c: Vec3, n: Vec3) -> bool {
    let (ab, bc) = (b - a, c - b);
    ab.cross(bc).dot(n) > MIN_TURN * ab.length() * bc.length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{cuboid, cylinder, to_mesh, uv_sphere, Part};
    use crate::mesh::weld::{weld, WeldOptions};
    use glam::DVec3;

    fn polygons_of(parts: &[Part]) -> (Topology, Vec<Vec3>, CoplanarPolygons) {
        let welded = weld(&to_mesh(parts), &WeldOptions::default()).unwrap();
        let topo = Topology::new(&welded);
        let polygons = CoplanarPolygons::new(&topo, &welded.positions, welded.diagonal as f32);
        (topo, welded.positions, polygons)
    }

    /// Each polygon is planar and strictly convex, its faces are claimed by it alone
    /// and their area is its own, and its first face is its lowest.
    fn check(topo: &Topology, positions: &[Vec3], polygons: &CoplanarPolygons) {
        for k in 0..polygons.len() as u32 {
            let p: Vec<Vec3> = polygons
                .corners(k)
                .iter()
                .map(|&v| positions[v as usize])
                .collect();
            let faces = polygons.faces(k);
            assert!(p.len() >= 4 && p.len() <= MAX_CORNERS && faces.len() == p.len() - 2);
            assert!(faces
                .iter()
                .all(|&f| polygons.of(f) == Some(k) && f >= faces[0]));
            let n = topo.normals[faces[0] as usize];
            for i in 0..p.len() {
                assert!(n.dot(p[i] - p[0]).abs() < 1e-5, "polygon {k}: not planar");
                let (a, b, c) = (p[i], p[(i + 1) % p.len()], p[(i + 2) % p.len()]);
                assert!(
                    turns_left(a, b, c, n),
                    "polygon {k}: not convex at corner {i}"
                );
            }
            let fan: f32 = (1..p.len() - 1)
                .map(|i| (p[i] - p[0]).cross(p[i + 1] - p[0]).length())
                .sum();
            let own: f32 = faces
                .iter()
                .map(|&f| {
                    let t = topo.triangles[f as usize].map(|v| positions[v as usize]);
                    (t[1] - t[0]).cross(t[2] - t[0]).length()
                })
                .sum();
            assert!(
                (fan - own).abs() <= 1e-4 * own,
                "polygon {k}: area {fan} against {own}"
            );
        }
    }

    /// A box's twelve triangles make its six rectangles; a sphere's rings their
    /// trapezoids; a closed cylinder's sides their rectangles and each cap's fan three
    /// convex polygons; a bumpy sphere has none.
    #[test]
    fn rectangles_fans_and_rings_merge_and_curved_faces_do_not() {
        let (topo, pos, polys) =
            polygons_of(&[cuboid("box", DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0))]);
        check(&topo, &pos, &polys);
        assert_eq!(polys.len(), 6);

        let ball = uv_sphere("ball", DVec3::ZERO, 1.0, 24, 12);
        let (topo, pos, polys) = polygons_of(std::slice::from_ref(&ball));
        check(&topo, &pos, &polys);
        assert!(polys.len() >= 24 * 10, "{}", polys.len());
        let mut bumpy = ball;
        let n = bumpy.positions.len();
        for (k, p) in bumpy.positions.iter_mut().enumerate().take(n - 1).skip(1) {
            // Ring i, segment j: every other vertex of a ring out by 2 %, the next ring
            // the other way round.
            let (i, j) = ((k - 1) / 24, (k - 1) % 24);
            *p *= 1.0 + 0.02 * ((i + j) % 2) as f64;
        }
        let (_, _, polys) = polygons_of(&[bumpy]);
        assert!(polys.is_empty());

        let (topo, pos, polys) =
            polygons_of(&[cylinder("can", DVec3::ZERO, 1.0, 2.0, 16, (true, true))]);
        check(&topo, &pos, &polys);
        let corners: Vec<usize> = (0..polys.len() as u32)
            .map(|k| polys.corners(k).len())
            .collect();
        // Each cap is a fan of 16 about its centre: two polygons of 7 triangles (their
        // turn at the centre 157.5°; one more would pass 180°) and one of the last 2.
        assert_eq!(
            corners.iter().filter(|&&c| c == 9).count(),
            4,
            "{corners:?}"
        );
        assert_eq!(
            corners.iter().filter(|&&c| c == 4).count(),
            16 + 2,
            "{corners:?}"
        );
        assert!((0..topo.triangles.len() as u32).all(|f| polys.of(f).is_some()));
    }

    /// Two coplanar triangles that make a concave quadrilateral (a dart), or that are
    /// folded by a little more than the tolerance, stay apart; flat, they merge.
    #[test]
    fn darts_and_folds_stay_apart() {
        let two = |name: &str, pts: [[f64; 3]; 4], lift: f64| {
            let mut p = Part::new(name);
            let v: Vec<u32> = pts
                .iter()
                .enumerate()
                .map(|(k, q)| {
                    p.vertex(DVec3::new(
                        q[0],
                        q[1],
                        q[2] + if k == 3 { lift } else { 0.0 },
                    ))
                })
                .collect();
            p.quad(v[0], v[1], v[2], v[3]);
            p
        };
        let dart = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 0.3, 0.0],
            [1.0, 2.0, 0.0],
        ];
        assert!(polygons_of(&[two("dart", dart, 0.0)]).2.is_empty());
        let square = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        assert_eq!(polygons_of(&[two("flat", square, 0.0)]).2.len(), 1);
        assert!(polygons_of(&[two("fold", square, 1e-4)]).2.is_empty());
    }
}
