//! Stage 3 — **adjacency**: the edge table of a welded mesh, consistent winding, and
//! dihedral angles, computed once per mesh into a [`Topology`].
//!
//! The 3n half-edges are sorted by their (smaller, larger) vertex pair, so equal edges
//! become neighbours: O(n log n), no quadratic search. An edge with one face is a
//! *boundary*, with two faces *manifold*, with more *non-manifold* (kept, and drawn like a
//! boundary). Winding is then made consistent per connected component by a breadth-first
//! walk across manifold edges; closed components are turned outward (positive volume),
//! open ones keep the orientation most of their triangles already had. Faces whose file
//! certifies their winding ([`WeldedMesh::certified`], LDraw's BFC) stay as written: a
//! component holding some is turned as most of them are, and two of them wound alike
//! along an edge are not joined there (the edge is inconsistent).

use glam::Vec3;
use rayon::prelude::*;

use crate::mesh::weld::WeldedMesh;

/// Sentinel for "no face" in [`Edge::faces`].
pub const NO_FACE: u32 = u32::MAX;

/// What an edge is, topologically.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeTopology {
    /// One face.
    Boundary,
    /// Two faces with consistent winding.
    Manifold,
    /// Two faces whose winding could not be made consistent (non-orientable surface,
    /// or two faces glued back to back).
    Inconsistent,
    /// More than two faces.
    NonManifold,
}

/// One undirected edge of the welded mesh.
#[derive(Clone, Copy, Debug)]
pub struct Edge {
    /// Its vertices, smaller index first.
    pub v: [u32; 2],
    /// Its first two faces; `faces[1]` is [`NO_FACE`] for a boundary edge. Non-manifold
    /// edges list all their faces in [`Topology::edge_faces`].
    pub faces: [u32; 2],
    /// Topological kind.
    pub topology: EdgeTopology,
}

/// The edge table and everything derived from it once per mesh.
#[derive(Clone, Debug)]
pub struct Topology {
    /// Triangles with repaired winding.
    pub triangles: Vec<[u32; 3]>,
    /// Unit face normals (after repair).
    pub normals: Vec<Vec3>,
    /// All edges.
    pub edges: Vec<Edge>,
    /// For each triangle, its three edges: `face_edges[t][i]` joins corners `i` and `i+1`.
    pub face_edges: Vec<[u32; 3]>,
    /// Dihedral angle of each edge in degrees: the angle between the two face normals
    /// (0 = flat). `NaN` for edges that are not [`EdgeTopology::Manifold`].
    pub dihedral_deg: Vec<f32>,
    /// Connected component (across manifold edges) of each triangle.
    pub component: Vec<u32>,
    /// Per component: whether it is closed (every edge manifold).
    pub component_closed: Vec<bool>,
    /// Triangles whose winding was flipped by the repair.
    pub reoriented_triangles: usize,
    /// Components whose winding could not be made consistent everywhere.
    pub unorientable_components: usize,
    nonmanifold_faces: Vec<(u32, u32)>,
}

impl Topology {
    /// Builds the edge table of `mesh` and repairs its winding.
    pub fn new(mesh: &WeldedMesh) -> Topology {
        let tris = &mesh.triangles;
        let nt = tris.len();

        // Half-edges grouped by vertex pair: bucketed by their smaller vertex (a
        // counting sort, 4 bytes a half-edge), then each bucket (a vertex's few edges)
        // sorted by the larger vertex. Each is `h << 1 | (a < b)`: the half-edge and
        // whether it runs from the smaller vertex to the larger.
        let ends = |h: u32| {
            let t = tris[(h / 3) as usize];
            (t[(h % 3) as usize], t[((h % 3 + 1) % 3) as usize])
        };
        let mut by_lo = crate::util::csr::Csr::build(mesh.positions.len(), |emit| {
            for h in 0..nt as u32 * 3 {
                let (a, b) = ends(h);
                emit(a.min(b) as usize, h << 1 | (a < b) as u32);
            }
        });
        let hi = |hd: u32| {
            let (a, b) = ends(hd >> 1);
            a.max(b)
        };
        by_lo.par_rows_mut().for_each(|row| {
            if row.len() > 1 {
                row.sort_unstable_by_key(|&hd| (hi(hd), hd));
            }
        });

        let mut edges = Vec::with_capacity(nt * 3 / 2 + 16);
        let mut face_edges = vec![[0u32; 3]; nt];
        let mut nonmanifold_faces = Vec::new();
        // Per edge with two faces: whether both run it the same way (inconsistent winding).
        let mut same_winding = Vec::with_capacity(nt * 3 / 2 + 16);
        for lo in 0..mesh.positions.len() {
            for group in by_lo.row(lo).chunk_by(|&a, &b| hi(a) == hi(b)) {
                let id = edges.len() as u32;
                for &hd in group {
                    let h = hd >> 1;
                    face_edges[(h / 3) as usize][(h % 3) as usize] = id;
                }
                same_winding.push(group.len() == 2 && (group[0] & 1) == (group[1] & 1));
                let topology = match group.len() {
                    1 => EdgeTopology::Boundary,
                    2 => EdgeTopology::Manifold,
                    _ => EdgeTopology::NonManifold,
                };
                if topology == EdgeTopology::NonManifold {
                    nonmanifold_faces.extend(group.iter().map(|&hd| (id, (hd >> 1) / 3)));
                }
                edges.push(Edge {
                    v: [lo as u32, hi(group[0])],
                    faces: [
                        (group[0] >> 1) / 3,
                        group.get(1).map_or(NO_FACE, |&g| (g >> 1) / 3),
                    ],
                    topology,
                });
            }
        }

        // Gone before the winding walk and the normals take their memory.
        drop(by_lo);
        let mut topo = Topology {
            triangles: tris.clone(),
            normals: Vec::new(),
            edges,
            face_edges,
            dihedral_deg: Vec::new(),
            component: Vec::new(),
            component_closed: Vec::new(),
            reoriented_triangles: 0,
            unorientable_components: 0,
            nonmanifold_faces,
        };
        topo.orient(&mesh.positions, &same_winding, &mesh.certified);
        topo.measure(&mesh.positions);
        topo
    }

    /// The same connectivity and winding over moved vertices (a smoothed copy of the
    /// mesh): face normals and dihedral angles measured again.
    pub fn moved(&self, positions: &[Vec3]) -> Topology {
        let mut topo = self.clone();
        topo.measure(positions);
        topo
    }

    /// The creases at `crease_deg` made exactly the manifold edges `cuts` marks: a cut's
    /// dihedral angle counts at least the crease angle, any other edge's just under it.
    /// For a copy smoothed with those cuts ([`crate::mesh::smooth`]), whose creases are
    /// the sharp edges kept, not the noise smoothed away or a kept edge that the
    /// smoothing of its neighbours flattened a little.
    pub fn keep_creases(&mut self, cuts: &[bool], crease_deg: f32) {
        let below = crease_deg.next_down().max(0.0);
        for ((e, a), &cut) in self.edges.iter().zip(&mut self.dihedral_deg).zip(cuts) {
            if e.topology == EdgeTopology::Manifold {
                *a = match cut {
                    true => a.max(crease_deg),
                    false => a.min(below),
                };
            }
        }
    }

    /// Face normals and dihedral angles of the (oriented) triangles over `positions`.
    fn measure(&mut self, positions: &[Vec3]) {
        self.normals = self
            .triangles
            .par_iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                (b - a).cross(c - a).normalize_or_zero()
            })
            .collect();
        let normals = &self.normals;
        self.dihedral_deg = self
            .edges
            .par_iter()
            .map(|e| match e.topology {
                EdgeTopology::Manifold => {
                    let d = normals[e.faces[0] as usize].dot(normals[e.faces[1] as usize]);
                    d.clamp(-1.0, 1.0).acos().to_degrees()
                }
                _ => f32::NAN,
            })
            .collect();
    }

    /// The ids of the edges between the vertex pairs `pairs` (each smaller first, sorted),
    /// sorted; a pair that is no edge is left out.
    pub fn edges_between(&self, pairs: &[[u32; 2]]) -> Vec<u32> {
        if pairs.is_empty() {
            return Vec::new();
        }
        let mut out: Vec<u32> = (0..self.edges.len() as u32)
            .filter(|&e| pairs.binary_search(&self.edges[e as usize].v).is_ok())
            .collect();
        out.sort_unstable();
        out
    }

    /// All faces of edge `e` (one, two, or more for a non-manifold edge).
    pub fn edge_faces(&self, e: u32) -> impl Iterator<Item = u32> + '_ {
        let edge = &self.edges[e as usize];
        let (two, many): (&[u32], &[(u32, u32)]) = if edge.topology == EdgeTopology::NonManifold {
            let lo = self.nonmanifold_faces.partition_point(|&(id, _)| id < e);
            let hi = self.nonmanifold_faces.partition_point(|&(id, _)| id <= e);
            (&[], &self.nonmanifold_faces[lo..hi])
        } else {
            let n = if edge.faces[1] == NO_FACE { 1 } else { 2 };
            (&edge.faces[..n], &[])
        };
        two.iter().copied().chain(many.iter().map(|&(_, f)| f))
    }

    /// Number of edges of each topological kind: (boundary, manifold, inconsistent, non-manifold).
    pub fn edge_counts(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for e in &self.edges {
            c[e.topology as usize] += 1;
        }
        c
    }

    /// Number of connected components and how many of them are closed.
    pub fn component_counts(&self) -> (usize, usize) {
        let closed = self.component_closed.iter().filter(|&&c| c).count();
        (self.component_closed.len(), closed)
    }

    /// Checks the table's invariants; returns a description of the first one broken.
    /// Used by the tests.
    pub fn validate(&self) -> Result<(), String> {
        for (t, fe) in self.face_edges.iter().enumerate() {
            let tri = self.triangles[t];
            for i in 0..3 {
                let e = &self.edges[fe[i] as usize];
                let (a, b) = (tri[i], tri[(i + 1) % 3]);
                if e.v != [a.min(b), a.max(b)] {
                    return Err(format!("triangle {t} side {i} maps to edge {:?}", e.v));
                }
                if !self.edge_faces(fe[i]).any(|f| f as usize == t) {
                    return Err(format!("edge {} does not list its face {t}", fe[i]));
                }
            }
        }
        for (id, e) in self.edges.iter().enumerate() {
            let faces: Vec<u32> = self.edge_faces(id as u32).collect();
            let expected = match e.topology {
                EdgeTopology::Boundary => faces.len() == 1,
                EdgeTopology::Manifold | EdgeTopology::Inconsistent => faces.len() == 2,
                EdgeTopology::NonManifold => faces.len() > 2,
            };
            if !expected {
                return Err(format!(
                    "edge {id} is {:?} with {} faces",
                    e.topology,
                    faces.len()
                ));
            }
            for &f in &faces {
                if !self.face_edges[f as usize].contains(&(id as u32)) {
                    return Err(format!("face {f} does not list its edge {id}"));
                }
            }
            if e.topology == EdgeTopology::Manifold {
                // Consistent winding: the two faces traverse the edge in opposite directions.
                let dir = |f: u32| self.direction(f, e.v[0], e.v[1]);
                if dir(faces[0]) == dir(faces[1]) {
                    return Err(format!("manifold edge {id} has inconsistent winding"));
                }
            }
        }
        Ok(())
    }

    /// Whether triangle `f` traverses the edge a→b (true) or b→a (false).
    fn direction(&self, f: u32, a: u32, b: u32) -> bool {
        let t = self.triangles[f as usize];
        (0..3).any(|i| t[i] == a && t[(i + 1) % 3] == b)
    }

    /// Makes the winding consistent per component (see the module docs). Two `certified`
    /// faces wound alike along an edge are not joined (two parts meeting there, each
    /// right as the file says): the edge is inconsistent; and a component with certified
    /// faces is turned as most of them are written.
    fn orient(&mut self, positions: &[Vec3], same_winding: &[bool], certified: &[bool]) {
        let (mut parent, conflicting, certified_conflicts) =
            self.join_faces(same_winding, certified);
        for &e in &certified_conflicts {
            self.edges[e as usize].topology = EdgeTopology::Inconsistent;
        }
        let (mut flip, component, mut closed) = self.label_components(&mut parent);
        drop(parent);
        // A component with a winding conflict (a Möbius strip, faces glued the wrong
        // way round) has no consistent winding: the walk from its smallest face
        // decides it and names the edges where it fails, as it always has.
        let mut unorientable = vec![false; closed.len()];
        for f in conflicting {
            unorientable[component[f as usize] as usize] = true;
        }
        let conflict_edges = self.walk_unorientable(
            same_winding,
            &component,
            &unorientable,
            &mut flip,
            &mut closed,
        );
        let turn = self.turns(positions, &component, &closed, &flip, certified);
        for (f, fl) in flip.iter_mut().enumerate() {
            *fl ^= turn[component[f] as usize];
        }
        self.apply_flips(&flip);
        for e in conflict_edges {
            self.edges[e as usize].topology = EdgeTopology::Inconsistent;
        }
        self.reoriented_triangles = flip.iter().filter(|&&f| f).count();
        self.unorientable_components = unorientable.iter().filter(|&&u| u).count();
        self.component = component;
        self.component_closed = closed;
    }

    /// Components and relative windings from a union–find over the manifold edges, in
    /// edge order: each face keeps its parent and whether its winding differs from the
    /// parent's (the top bit, [`FLIP`]). The root of a component is its smallest face,
    /// the seed a walk from face 0 up would start it from. Also a face of each manifold
    /// edge whose two faces' windings, already related, disagree with it.
    /// And the manifold edges between two certified faces wound alike, left unjoined.
    fn join_faces(
        &self,
        same_winding: &[bool],
        certified: &[bool],
    ) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
        let nt = self.triangles.len();
        let mut parent: Vec<u32> = (0..nt as u32).collect();
        let mut conflicting = Vec::new();
        let mut certified_conflicts = Vec::new();
        let fixed = |f: u32| certified.get(f as usize).copied().unwrap_or(false);
        for (e, edge) in self.edges.iter().enumerate() {
            if edge.topology != EdgeTopology::Manifold {
                continue;
            }
            let [f, g] = edge.faces;
            // g's winding differs from f's (in the file) unless they run the edge the
            // same way: the flip g needs relative to f.
            let want = same_winding[e];
            if want && fixed(f) && fixed(g) {
                certified_conflicts.push(e as u32);
                continue;
            }
            let ((rf, pf), (rg, pg)) = (find(&mut parent, f), find(&mut parent, g));
            if rf == rg {
                if pf ^ pg != want {
                    conflicting.push(f);
                }
            } else {
                let (lo, hi) = if rf < rg { (rf, rg) } else { (rg, rf) };
                parent[hi as usize] = lo | if pf ^ pg ^ want { FLIP } else { 0 };
            }
        }
        (parent, conflicting, certified_conflicts)
    }

    /// Per face, from the union–find `parent`: whether its winding differs from its
    /// component's root's, and its component (numbered in the order of their roots);
    /// per component, whether it is closed (no face has a non-manifold edge).
    fn label_components(&self, parent: &mut [u32]) -> (Vec<bool>, Vec<u32>, Vec<bool>) {
        let nt = self.triangles.len();
        let mut flip = vec![false; nt];
        let mut component = vec![u32::MAX; nt];
        let mut closed: Vec<bool> = Vec::new();
        for f in 0..nt as u32 {
            let (root, p) = find(parent, f);
            flip[f as usize] = p;
            if root == f {
                component[f as usize] = closed.len() as u32;
                closed.push(true);
            } else {
                component[f as usize] = component[root as usize];
            }
            let c = component[f as usize] as usize;
            if self.face_edges[f as usize]
                .iter()
                .any(|&e| self.edges[e as usize].topology != EdgeTopology::Manifold)
            {
                closed[c] = false;
            }
        }
        (flip, component, closed)
    }

    /// Re-decides the windings of the `unorientable` components by a walk across
    /// manifold edges from each one's smallest face, marks them open, and returns the
    /// edges where the walk meets a face wound the other way.
    fn walk_unorientable(
        &self,
        same_winding: &[bool],
        component: &[u32],
        unorientable: &[bool],
        flip: &mut [bool],
        closed: &mut [bool],
    ) -> Vec<u32> {
        let nt = self.triangles.len();
        let mut conflict_edges = Vec::new();
        let mut queue = Vec::new();
        let mut visited = vec![false; nt];
        for seed in 0..nt {
            let c = component[seed] as usize;
            if !unorientable[c] || visited[seed] {
                continue;
            }
            visited[seed] = true;
            flip[seed] = false;
            queue.clear();
            queue.push(seed as u32);
            while let Some(f) = queue.pop() {
                for side in 0..3 {
                    let e = self.face_edges[f as usize][side];
                    let edge = self.edges[e as usize];
                    if edge.topology != EdgeTopology::Manifold {
                        continue;
                    }
                    let g = if edge.faces[0] == f {
                        edge.faces[1]
                    } else {
                        edge.faces[0]
                    };
                    let want = flip[f as usize] ^ same_winding[e as usize];
                    if !visited[g as usize] {
                        visited[g as usize] = true;
                        flip[g as usize] = want;
                        queue.push(g);
                    } else if flip[g as usize] != want {
                        conflict_edges.push(e);
                    }
                }
            }
            closed[c] = false;
        }
        conflict_edges
    }

    /// Whether each component must be turned over as a whole: outward for a closed one
    /// (its signed volume positive), the majority's winding for an open one. The walk
    /// summed the volume in the order it met the faces; face order differs from it
    /// only in rounding.
    fn turns(
        &self,
        positions: &[Vec3],
        component: &[u32],
        closed: &[bool],
        flip: &[bool],
        certified: &[bool],
    ) -> Vec<bool> {
        let nt = self.triangles.len();
        let mut volume = vec![0.0f64; closed.len()];
        let mut flipped = vec![0usize; closed.len()];
        let mut size = vec![0usize; closed.len()];
        // Per component: its certified faces, and how many of them the walk flipped.
        let mut fixed = vec![(0usize, 0usize); closed.len()];
        for f in 0..nt {
            let c = component[f] as usize;
            size[c] += 1;
            flipped[c] += flip[f] as usize;
            if certified.get(f).copied().unwrap_or(false) {
                fixed[c].0 += 1;
                fixed[c].1 += flip[f] as usize;
            }
            if closed[c] {
                let [a, b, d] = self.triangles[f].map(|i| positions[i as usize].as_dvec3());
                let v = a.dot(b.cross(d));
                volume[c] += if flip[f] { -v } else { v };
            }
        }
        (0..closed.len())
            .map(|c| {
                if fixed[c].0 > 0 {
                    fixed[c].1 * 2 > fixed[c].0
                } else if closed[c] {
                    volume[c] < 0.0
                } else {
                    flipped[c] * 2 > size[c]
                }
            })
            .collect()
    }

    /// Reverses the triangles marked in `flip`, and their edge lists with them.
    fn apply_flips(&mut self, flip: &[bool]) {
        for (t, tri) in self.triangles.iter_mut().enumerate() {
            if flip[t] {
                tri.swap(1, 2);
                // Corner order changed: side 0 (0→1) is now (0→2) = old side 2, etc.
                let fe = &mut self.face_edges[t];
                *fe = [fe[2], fe[1], fe[0]];
            }
        }
    }
}

/// The top bit of a face's union–find parent in [`Topology::join_faces`]: its winding
/// differs from its parent's.
const FLIP: u32 = 1 << 31;

/// The root of `f` and whether `f`'s winding differs from the root's.
fn find(parent: &mut [u32], f: u32) -> (u32, bool) {
    let mut x = f;
    let mut flip = false;
    while parent[x as usize] & !FLIP != x {
        flip ^= parent[x as usize] & FLIP != 0;
        x = parent[x as usize] & !FLIP;
    }
    let root = x;
    // Point the path straight at the root, each with its own parity.
    let (mut x, mut rest) = (f, flip);
    while x != root {
        let p = parent[x as usize];
        parent[x as usize] = root | if rest { FLIP } else { 0 };
        rest ^= p & FLIP != 0;
        x = p & !FLIP;
    }
    (root, flip)
}

/// Number of edges with exactly one face, counted over `triangles` as given (vertices
/// shared only where the indices are shared). Cheaper than a full [`Topology`]: used for
/// the "boundary edges before welding" of an inspection report.
pub fn count_boundary_edges(triangles: &[[u32; 3]]) -> usize {
    let mut keys: Vec<u64> = triangles
        .par_iter()
        .flat_map_iter(|t| {
            (0..3).map(move |i| {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                ((a.min(b) as u64) << 32) | a.max(b) as u64
            })
        })
        .collect();
    keys.par_sort_unstable();
    keys.chunk_by(|a, b| a == b)
        .filter(|g| g.len() == 1)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::load::Mesh;
    use crate::mesh::weld::{weld, WeldOptions};
    use glam::DVec3;

    fn cube(flip: &[usize]) -> (WeldedMesh, Topology) {
        let p: Vec<DVec3> = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut tris = Vec::new();
        for q in quads {
            tris.push([q[0], q[1], q[2]]);
            tris.push([q[0], q[2], q[3]]);
        }
        for &f in flip {
            tris[f].swap(1, 2);
        }
        let w = weld(&Mesh::from_triangles(p, tris), &WeldOptions::default()).unwrap();
        let t = Topology::new(&w);
        (w, t)
    }

    #[test]
    fn cube_edges_and_angles() {
        let (_, t) = cube(&[]);
        t.validate().unwrap();
        assert_eq!(t.edges.len(), 18);
        let right = t
            .dihedral_deg
            .iter()
            .filter(|&&a| (a - 90.0).abs() < 1e-3)
            .count();
        let flat = t.dihedral_deg.iter().filter(|&&a| a.abs() < 1e-3).count();
        assert_eq!((right, flat), (12, 6));
        assert_eq!(t.component_counts(), (1, 1));
        assert_eq!(t.reoriented_triangles, 0);
    }

    #[test]
    fn flipped_faces_are_repaired_and_turned_outward() {
        for flip in [vec![1, 4, 7], (0..12).collect(), vec![0]] {
            let (w, t) = cube(&flip);
            t.validate().unwrap();
            assert_eq!(t.reoriented_triangles, flip.len(), "{flip:?}");
            // The cube is centred on the origin: outward normals point away from it.
            for (f, n) in t.normals.iter().enumerate() {
                let c: Vec3 = t.triangles[f]
                    .iter()
                    .map(|&i| w.positions[i as usize])
                    .sum();
                assert!(n.dot(c) > 0.0, "face {f} points inward ({flip:?})");
            }
        }
    }

    /// A band of `n` quads around the z axis, its ends glued with a half twist when
    /// `twist` (a Möbius strip), each quad's second triangle wound the other way when
    /// its index is in `flip`.
    fn band(n: usize, twist: bool, flip: &[usize], offset: f64) -> Mesh {
        let mut p = Vec::new();
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            // The band's cross-section turns by half a turn over the loop.
            let turn = if twist { a / 2.0 } else { 0.0 };
            let (r, z) = (0.3 * turn.cos(), 0.3 * turn.sin());
            for s in [-1.0, 1.0] {
                let rr = 1.0 + s * r;
                p.push(DVec3::new(rr * a.cos() + offset, rr * a.sin(), s * z));
            }
        }
        let mut tris = Vec::new();
        for k in 0..n {
            let (a0, a1) = (2 * k as u32, 2 * k as u32 + 1);
            let next = (k + 1) % n;
            // With the twist, the last quad meets the first one's sides swapped.
            let (b0, b1) = if twist && next == 0 {
                (1, 0)
            } else {
                (2 * next as u32, 2 * next as u32 + 1)
            };
            tris.push([a0, b0, b1]);
            if flip.contains(&k) {
                tris.push([a0, a1, b1]);
            } else {
                tris.push([a0, b1, a1]);
            }
        }
        Mesh::from_triangles(p, tris)
    }

    /// A Möbius strip has no consistent winding: its component is found unorientable,
    /// the edge where the walk around it fails is marked inconsistent, and the
    /// orientable band beside it keeps the winding most of its faces have.
    #[test]
    fn a_moebius_strip_is_unorientable_and_its_neighbour_still_repaired() {
        let mut mesh = band(12, true, &[], 0.0);
        let ring = band(12, false, &[2, 5, 9], 5.0);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(ring.positions);
        mesh.triangles
            .extend(ring.triangles.iter().map(|t| t.map(|v| v + base)));
        mesh.triangle_objects.extend(ring.triangle_objects);
        mesh.triangle_materials.extend(ring.triangle_materials);
        let w = weld(&mesh, &WeldOptions::default()).unwrap();
        let t = Topology::new(&w);
        t.validate().unwrap();
        assert_eq!(t.component_counts(), (2, 0));
        assert_eq!(t.unorientable_components, 1);
        let [boundary, manifold, inconsistent, nonmanifold] = t.edge_counts();
        assert_eq!((inconsistent, nonmanifold), (1, 0));
        // The strip's one boundary loop (2 × 12 edges) and the ring's two (12 each).
        assert_eq!(boundary, 48);
        assert_eq!(manifold + inconsistent + boundary, t.edges.len());
        // The ring: its 3 odd faces turned to match the other 21, every inner edge then
        // run both ways.
        // (Welding sorts the faces: the ring's are those beyond x = 3.)
        let in_ring = |f: usize| w.to_file_coords(w.positions[w.triangles[f][0] as usize]).x > 3.0;
        assert_eq!((0..w.triangles.len()).filter(|&f| in_ring(f)).count(), 24);
        let turned = (0..w.triangles.len())
            .filter(|&f| in_ring(f) && t.triangles[f] != w.triangles[f])
            .count();
        assert_eq!(turned, 3);
        for e in t
            .edges
            .iter()
            .filter(|e| e.topology == EdgeTopology::Manifold)
        {
            if !in_ring(e.faces[0] as usize) {
                continue;
            }
            let runs = |f: u32| {
                let tr = t.triangles[f as usize];
                (0..3).any(|i| [tr[i], tr[(i + 1) % 3]] == e.v)
            };
            assert_ne!(runs(e.faces[0]), runs(e.faces[1]), "edge {:?}", e.v);
        }
    }
}

/// The faces around each vertex, in increasing order, each as the corner's two other
/// vertices in the face's winding order (`[a, b]` for the face `(v, a, b)`): what a
/// per-view test of the fan reads, with no load of the face itself.
#[derive(Clone, Debug, Default)]
pub struct VertexFaces(crate::util::csr::Csr<[u32; 2]>);

impl VertexFaces {
    /// A counting sort of the 3n corners.
    pub fn new(triangles: &[[u32; 3]], vertices: usize) -> VertexFaces {
        VertexFaces(crate::util::csr::Csr::build(vertices, |emit| {
            for t in triangles {
                for i in 0..3 {
                    emit(t[i] as usize, [t[(i + 1) % 3], t[(i + 2) % 3]]);
                }
            }
        }))
    }

    /// The faces around vertex `v`, as their corners' other vertices.
    #[inline]
    pub fn of(&self, v: u32) -> &[[u32; 2]] {
        self.0.row(v as usize)
    }
}
