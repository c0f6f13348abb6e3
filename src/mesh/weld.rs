//! Stage 2 — **weld**: merge vertices that lie within a tolerance of each other, across
//! all objects, into a [`WeldedMesh`].
//!
//! Real meshes duplicate vertices at the seams between submeshes (every LDraw brick, every
//! CAD face, every Bézier patch has its own). Without welding every seam would be drawn as
//! a boundary line. Points are bucketed in a spatial hash, each point is compared with the
//! points of the cells within tolerance of it, and every pair closer than the tolerance is
//! joined (union–find), so a chain of close points becomes one vertex. The result is
//! centred on its bounding box (in `f64`) before it is converted to `f32`, so a model
//! 1e5 units from the origin draws exactly like the same model at the origin.

use std::hash::{Hash, Hasher};

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::mesh::load::Mesh;
use crate::util::union_find::{find, union};

/// How vertices are welded. Default: 1e-5 of the bounding-box diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeldOptions {
    /// Weld distance as a fraction of the bounding-box diagonal; `None` disables welding
    /// (vertices are then only shared where the file shares them). Default: `Some(1e-5)`.
    pub relative_tolerance: Option<f64>,
}

impl Default for WeldOptions {
    fn default() -> Self {
        WeldOptions {
            relative_tolerance: Some(1e-5),
        }
    }
}

/// An indexed triangle mesh whose coincident vertices are shared, centred on its bounds.
#[derive(Clone, Debug)]
pub struct WeldedMesh {
    /// The bounding-box centre in the file's coordinates; add it to `positions` to get
    /// back the file's coordinates.
    pub center: DVec3,
    /// Length of the bounding-box diagonal.
    pub diagonal: f64,
    /// Welded vertex positions relative to `center`.
    pub positions: Vec<Vec3>,
    /// Triangles over `positions`, in the file's winding.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: the object it came from (index into the source [`Mesh::objects`]).
    pub triangle_objects: Vec<u32>,
    /// Per triangle: its material, or [`crate::mesh::load::NO_MATERIAL`].
    pub triangle_materials: Vec<u32>,
    /// For every source vertex, its welded vertex (`u32::MAX` when no triangle used it).
    pub remap: Vec<u32>,
    /// Absolute weld distance used (0 when welding was disabled).
    pub tolerance: f64,
    /// Triangles dropped because welding collapsed them.
    pub collapsed_triangles: usize,
    /// Triangles dropped as copies of another over the same three welded vertices.
    pub duplicate_triangles: usize,
    /// Per triangle, whether its winding is certified ([`Mesh::certified`]); empty where
    /// none is.
    pub certified: Vec<bool>,
    /// The lines the file's authors drew ([`Mesh::authored_lines`]) between welded
    /// vertices, each as its two vertices, smaller first, sorted, without repeats; a line
    /// whose end lies on no triangle's corner, or whose ends weld together, is left out.
    pub authored: Vec<[u32; 2]>,
    /// Welded vertices used by triangles of more than one object: the seams that welding
    /// closed between submeshes.
    pub cross_object_welds: usize,
    /// The source's object names ([`Mesh::objects`]).
    pub objects: Vec<String>,
    /// The source's material names ([`Mesh::materials`]).
    pub materials: Vec<String>,
    /// The source's material colours ([`Mesh::material_colors`]).
    pub material_colors: Vec<Option<[f32; 3]>>,
    /// The source's warnings ([`Mesh::warnings`]).
    pub warnings: Vec<String>,
}

impl WeldedMesh {
    /// Converts a point in the mesh's centred frame back to the file's coordinates.
    pub fn to_file_coords(&self, p: Vec3) -> DVec3 {
        self.center + p.as_dvec3()
    }
}

/// Welds `mesh` (see the module docs).
pub fn weld(mesh: &Mesh, options: &WeldOptions) -> Result<WeldedMesh> {
    let (lo, hi) = mesh
        .bounds()
        .ok_or_else(|| Error::Option("cannot weld a mesh without triangles".into()))?;
    let center = (lo + hi) * 0.5;
    let diagonal = (hi - lo).length();
    if let Some(problem) = crate::mesh::load::extent_problem(diagonal) {
        return Err(Error::Option(problem));
    }
    let tolerance = match options.relative_tolerance {
        Some(rel) if !(rel >= 0.0 && rel.is_finite()) => {
            return Err(Error::Option(format!(
                "weld tolerance must be a finite number >= 0, not {rel}"
            )))
        }
        Some(rel) => rel * diagonal,
        None => 0.0,
    };

    let n = mesh.positions.len();
    let mut used = vec![false; n];
    for &i in mesh.triangles.iter().flatten() {
        used[i as usize] = true;
    }
    // The authored lines' ends weld onto the corners they lie on (an end outside the
    // triangles' bounds lies on none, and stays out of the spatial hash).
    let (reach_lo, reach_hi) = (lo - DVec3::splat(tolerance), hi + DVec3::splat(tolerance));
    for &i in mesh.authored_lines.iter().flatten() {
        let p = mesh.positions[i as usize];
        if p.cmpge(reach_lo).all() && p.cmple(reach_hi).all() {
            used[i as usize] = true;
        }
    }
    let local: Vec<DVec3> = mesh.positions.par_iter().map(|&p| p - center).collect();

    // Union–find over source vertices.
    let mut parent: Vec<u32> = (0..n as u32).collect();
    if tolerance > 0.0 {
        for (a, b) in close_pairs(&local, &used, tolerance) {
            union(&mut parent, a, b);
        }
    }

    // Number the welded vertices in order of first use.
    let mut remap = vec![u32::MAX; n];
    let mut root_id = vec![u32::MAX; n];
    let mut positions = Vec::new();
    for &i in mesh.triangles.iter().flatten() {
        let i = i as usize;
        if remap[i] != u32::MAX {
            continue;
        }
        let r = find(&mut parent, i as u32) as usize;
        if root_id[r] == u32::MAX {
            root_id[r] = positions.len() as u32;
            positions.push(local[r]);
        }
        remap[i] = root_id[r];
    }
    // An authored line's end is the welded vertex of a corner it welded to, if any.
    for &i in mesh.authored_lines.iter().flatten() {
        if remap[i as usize] == u32::MAX && used[i as usize] {
            remap[i as usize] = root_id[find(&mut parent, i) as usize];
        }
    }

    let mut out = WeldedMesh {
        center,
        diagonal,
        positions: positions.iter().map(|p| p.as_vec3()).collect(),
        triangles: Vec::with_capacity(mesh.triangles.len()),
        triangle_objects: Vec::with_capacity(mesh.triangles.len()),
        triangle_materials: Vec::with_capacity(mesh.triangles.len()),
        remap,
        tolerance,
        collapsed_triangles: 0,
        duplicate_triangles: 0,
        cross_object_welds: 0,
        certified: Vec::new(),
        authored: Vec::new(),
        objects: mesh.objects.clone(),
        materials: mesh.materials.clone(),
        material_colors: mesh.material_colors.clone(),
        warnings: mesh.warnings.clone(),
    };
    morton_order(&mut out.positions, &mut out.remap);
    let mut first_object = vec![u32::MAX; positions.len()];
    let mut cross = vec![false; positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let w = tri.map(|i| out.remap[i as usize]);
        let object = mesh.triangle_objects[t];
        for &v in &w {
            let f = &mut first_object[v as usize];
            if *f == u32::MAX {
                *f = object;
            } else if *f != object {
                cross[v as usize] = true;
            }
        }
        // Zero area as the model holds it, in f32 (see `is_sliver`).
        let [a, b, c] = w.map(|i| out.positions[i as usize].as_dvec3());
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || is_sliver(a, b, c) {
            out.collapsed_triangles += 1;
            continue;
        }
        out.triangles.push(w);
        out.triangle_objects.push(object);
        out.triangle_materials.push(mesh.triangle_materials[t]);
        if !mesh.certified.is_empty() {
            out.certified
                .push(mesh.certified.get(t).copied().unwrap_or(false));
        }
    }
    out.cross_object_welds = cross.iter().filter(|&&c| c).count();
    drop_duplicate_triangles(&mut out);
    drop_orphan_vertices(&mut out);
    out.authored = welded_lines(&mesh.authored_lines, &out.remap);
    Ok(out)
}

/// Renumbers the welded vertices in Morton order of their positions (cells of 1/1024 of
/// the extent an axis, first use first within a cell). Everything after welding walks
/// the mesh by neighbourhoods (the faces around a vertex, the edges of a silhouette, the
/// triangles near a ray): in file order a scan's neighbours lie megabytes apart, and on
/// the dragon a view took a fifth longer. The triangles follow their smallest vertex
/// (see [`drop_duplicate_triangles`]).
fn morton_order(positions: &mut Vec<Vec3>, remap: &mut [u32]) {
    let (lo, hi) = positions
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let scale = Vec3::splat((1u32 << 21) as f32 - 1.0) / (hi - lo).max(Vec3::splat(1e-30));
    // The top 10 bits an axis of the code, then the old id.
    let mut order: Vec<u64> = positions
        .par_iter()
        .enumerate()
        .map(|(v, &p)| crate::mesh::bvh::morton_of(p, lo, scale) >> 33 << 32 | v as u64)
        .collect();
    order.par_sort_unstable();
    let old = |o: u64| (o & 0xffff_ffff) as usize;
    let mut new_id = vec![0u32; order.len()];
    for (k, &o) in order.iter().enumerate() {
        new_id[old(o)] = k as u32;
    }
    *positions = order.par_iter().map(|&o| positions[old(o)]).collect();
    remap.par_iter_mut().for_each(|r| {
        if *r != u32::MAX {
            *r = new_id[*r as usize];
        }
    });
}

/// Whether a welded triangle has no area that its `f32` corners can resolve: twice its
/// area under a millionth of the square of its longer side from its first corner (the
/// sine of that corner, for sides alike; `f32` holds a coordinate to about 6e-8 of the
/// model's size). A thinner sliver's winding and normal are rounding
/// noise, and whether it keeps any area at all would depend on the rounding: it would
/// survive one weld and vanish in the next, when the model's centre moved by a hair.
fn is_sliver(a: DVec3, b: DVec3, c: DVec3) -> bool {
    crate::mesh::load::area_below(a, b, c, 1e-6)
}

/// `lines` (pairs of source vertices) as pairs of welded ones (see
/// [`WeldedMesh::authored`]).
fn welded_lines(lines: &[[u32; 2]], remap: &[u32]) -> Vec<[u32; 2]> {
    let mut out: Vec<[u32; 2]> = lines
        .iter()
        .map(|l| l.map(|v| remap[v as usize]))
        .filter(|&[a, b]| a != u32::MAX && b != u32::MAX && a != b)
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Drops the welded vertices that only dropped triangles used, so that every vertex
/// belongs to a triangle (and welding the result again changes nothing).
fn drop_orphan_vertices(mesh: &mut WeldedMesh) {
    let mut new_id = vec![u32::MAX; mesh.positions.len()];
    for &v in mesh.triangles.iter().flatten() {
        new_id[v as usize] = 0;
    }
    if new_id.iter().all(|&u| u == 0) {
        return;
    }
    let mut positions = Vec::with_capacity(mesh.positions.len());
    for (v, id) in new_id.iter_mut().enumerate() {
        if *id == 0 {
            *id = positions.len() as u32;
            positions.push(mesh.positions[v]);
        }
    }
    mesh.positions = positions;
    for t in &mut mesh.triangles {
        *t = t.map(|v| new_id[v as usize]);
    }
    for r in &mut mesh.remap {
        if *r != u32::MAX {
            *r = new_id[*r as usize];
        }
    }
}

/// Drops every triangle over the same three welded vertices as an earlier one (in
/// either winding): a face stored twice, as LDraw parts and exported assemblies do, is
/// one face. Kept, each copy would make its edges non-manifold, and a million copies
/// would put a million faces on one edge.
fn drop_duplicate_triangles(mesh: &mut WeldedMesh) {
    // Copies share their smallest vertex: the triangles are bucketed by it (a counting
    // sort, each bucket in triangle order), and only a bucket's triangles are compared.
    let key = |t: usize| {
        let mut k = mesh.triangles[t];
        k.sort_unstable();
        k
    };
    let by_min = crate::util::csr::Csr::build(mesh.positions.len(), |emit| {
        for (t, tri) in mesh.triangles.iter().enumerate() {
            emit(tri[0].min(tri[1]).min(tri[2]) as usize, t as u32);
        }
    });
    let copies: Vec<u32> = (0..mesh.positions.len())
        .into_par_iter()
        .flat_map_iter(|v| {
            let row = by_min.row(v);
            let mut out = Vec::new();
            if row.len() <= 32 {
                for (k, &t) in row.iter().enumerate() {
                    let kt = key(t as usize);
                    if row[..k].iter().any(|&u| key(u as usize) == kt) {
                        out.push(t);
                    }
                }
            } else {
                // A vertex with a big fan (a cone's apex, a million copies of one face).
                let mut keys: Vec<([u32; 3], u32)> =
                    row.iter().map(|&t| (key(t as usize), t)).collect();
                keys.sort_unstable();
                for run in keys.chunk_by(|a, b| a.0 == b.0) {
                    out.extend(run[1..].iter().map(|&(_, t)| t));
                }
            }
            out
        })
        .collect();
    let mut duplicate = vec![false; mesh.triangles.len()];
    for &t in &copies {
        duplicate[t as usize] = true;
    }
    // The triangles in bucket order: by smallest vertex, which is Morton order.
    let order: Vec<u32> = by_min
        .items()
        .iter()
        .copied()
        .filter(|&t| !duplicate[t as usize])
        .collect();
    drop(by_min);
    fn take<T: Copy + Send + Sync>(xs: &[T], order: &[u32]) -> Vec<T> {
        order.par_iter().map(|&t| xs[t as usize]).collect()
    }
    mesh.triangle_objects = take(&mesh.triangle_objects, &order);
    mesh.triangle_materials = take(&mesh.triangle_materials, &order);
    if !mesh.certified.is_empty() {
        mesh.certified = take(&mesh.certified, &order);
    }
    mesh.triangles = take(&mesh.triangles, &order);
    mesh.duplicate_triangles = copies.len();
}

/// Pairs of used points to join: all pairs closer than `tol` (identical points in
/// crowded cells joined to one of them instead), from a spatial hash with cells of
/// `4 × tol`: a point only looks into the neighbour cells that lie within `tol` of it
/// (on average 3.4 cells instead of 27).
fn close_pairs(points: &[DVec3], used: &[bool], tol: f64) -> Vec<(u32, u32)> {
    let cell = 4.0 * tol;
    let key = |p: DVec3| {
        let c = (p / cell).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    };
    // Points sorted by cell, and each cell's range in that order: one allocation for
    // the whole grid instead of one per cell.
    let mut order: Vec<((i64, i64, i64), u32)> = (0..points.len())
        .into_par_iter()
        .filter(|&i| used[i])
        .map(|i| (key(points[i]), i as u32))
        .collect();
    order.par_sort_unstable();
    // Points stored many times over at one position (a triangle repeated, each copy with
    // its own corners) would make a cell's pairs quadratic: in crowded cells, runs of
    // identical points are joined to their first point and leave the grid.
    let bits = |i: u32| points[i as usize].to_array().map(f64::to_bits);
    let mut pairs = Vec::new();
    let mut duplicate = Vec::new();
    for cell in order.chunk_by_mut(|a, b| a.0 == b.0) {
        if cell.len() <= CROWDED_CELL {
            continue;
        }
        cell.sort_unstable_by_key(|&(_, i)| bits(i));
        for run in cell.chunk_by(|a, b| bits(a.1) == bits(b.1)) {
            for &(_, j) in &run[1..] {
                pairs.push((run[0].1, j));
                if duplicate.is_empty() {
                    duplicate = vec![false; points.len()];
                }
                duplicate[j as usize] = true;
            }
        }
    }
    if !duplicate.is_empty() {
        order.retain(|&(_, i)| !duplicate[i as usize]);
    }
    // The occupied cells in key order, and a bitmap of them by hash: most neighbour
    // cells a point looks into are empty (on a scan almost every point has a cell of
    // its own), and the bitmap (two to four bits a cell, a few hundred kilobytes) says so
    // without a search of the cell table.
    let mut cells: Vec<((i64, i64, i64), u32)> = Vec::with_capacity(order.len());
    for (k, (key, _)) in order.iter().enumerate() {
        if cells.last().is_none_or(|c| c.0 != *key) {
            cells.push((*key, k as u32));
        }
    }
    let ncells = cells.len();
    cells.push(((i64::MAX, i64::MAX, i64::MAX), order.len() as u32));
    let bits_log = (usize::BITS - (2 * ncells).leading_zeros()).max(6);
    let slot = |key: (i64, i64, i64)| {
        let mut h = FxHasher::default();
        key.hash(&mut h);
        h.finish() >> (64 - bits_log)
    };
    let mut occupied = vec![0u64; (1usize << bits_log) / 64];
    for c in &cells[..ncells] {
        let b = slot(c.0);
        occupied[(b / 64) as usize] |= 1 << (b % 64);
    }
    let range_of = |key: (i64, i64, i64)| {
        let b = slot(key);
        if occupied[(b / 64) as usize] & (1 << (b % 64)) == 0 {
            return None;
        }
        let c = cells[..ncells].binary_search_by(|c| c.0.cmp(&key)).ok()?;
        Some(cells[c].1 as usize..cells[c + 1].1 as usize)
    };
    let tol2 = tol * tol;
    let close: Vec<(u32, u32)> = (0..ncells)
        .into_par_iter()
        .flat_map_iter(|c| {
            let (key, own) = (cells[c].0, cells[c].1 as usize..cells[c + 1].1 as usize);
            let (kx, ky, kz) = key;
            let base = DVec3::new(kx as f64, ky as f64, kz as f64) * cell;
            let mut out = Vec::new();
            for &(_, i) in &order[own.clone()] {
                let p = points[i as usize];
                let near = |out: &mut Vec<(u32, u32)>, r: std::ops::Range<usize>| {
                    for &(_, j) in &order[r] {
                        if j > i && points[j as usize].distance_squared(p) <= tol2 {
                            out.push((i, j));
                        }
                    }
                };
                near(&mut out, own.clone());
                // Per axis: which neighbour offsets can hold a point within tol.
                let range = |x: f64, b: f64| {
                    let lo = if x - b <= tol { -1 } else { 0 };
                    let hi = if b + cell - x <= tol { 1 } else { 0 };
                    lo..=hi
                };
                for dx in range(p.x, base.x) {
                    for dy in range(p.y, base.y) {
                        for dz in range(p.z, base.z) {
                            if (dx, dy, dz) == (0, 0, 0) {
                                continue;
                            }
                            if let Some(r) = range_of((kx + dx, ky + dy, kz + dz)) {
                                near(&mut out, r);
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    pairs.extend(close);
    pairs
}

/// A cell of the weld grid holding more points than this is checked for points stored
/// several times at one position.
const CROWDED_CELL: usize = 16;

/// FxHash (as in rustc): much faster than SipHash for small integer keys.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher(u64);

impl Hasher for FxHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_i64(&mut self, i: i64) {
        self.write_u64(i as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing an edge but with their own vertices, one of them nudged.
    fn split_quad(nudge: f64) -> Mesh {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(1.0 + nudge, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0 - nudge, 0.0),
        ];
        Mesh::from_triangles(p, vec![[0, 1, 2], [3, 4, 5]])
    }

    #[test]
    fn welds_within_tolerance_only() {
        let m = split_quad(1e-7);
        let w = weld(&m, &WeldOptions::default()).unwrap();
        assert_eq!(w.positions.len(), 4);
        let w = weld(&split_quad(1e-3), &WeldOptions::default()).unwrap();
        assert_eq!(w.positions.len(), 6);
        let w = weld(
            &m,
            &WeldOptions {
                relative_tolerance: None,
            },
        )
        .unwrap();
        assert_eq!(w.positions.len(), 6);
    }

    #[test]
    fn far_from_origin_is_centred() {
        let mut m = split_quad(0.0);
        for p in &mut m.positions {
            *p += DVec3::splat(1e5);
        }
        let w = weld(&m, &WeldOptions::default()).unwrap();
        assert_eq!(w.positions.len(), 4);
        assert!((w.center - DVec3::new(1e5 + 0.5, 1e5 + 0.5, 1e5)).length() < 1e-9);
        assert!(w.positions.iter().all(|p| p.abs().max_element() <= 0.5));
    }

    /// The grid finds exactly the pairs within tolerance that trying all pairs finds:
    /// points in clumps straddling cell sides and corners, identical copies (crowded
    /// cells), and lone points.
    #[test]
    fn close_pairs_are_all_pairs_within_tolerance() {
        let tol = 0.01;
        let mut lcg = crate::util::test_rng::Lcg(7);
        let mut next = || lcg.f64();
        let mut points = Vec::new();
        for _ in 0..300 {
            // Clump centres on the cell lattice (4 × tol) and off it.
            let on_lattice = next() < 0.5;
            let c = DVec3::new(next(), next(), next());
            let c = if on_lattice {
                (c / (4.0 * tol)).round() * (4.0 * tol)
            } else {
                c
            };
            for _ in 0..(1 + (next() * 4.0) as usize) {
                let d = DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * (1.5 * tol);
                points.push(c + d);
            }
        }
        for _ in 0..40 {
            points.push(points[5]);
        }
        let used = vec![true; points.len()];
        let components = |pairs: &[(u32, u32)]| {
            let mut parent: Vec<u32> = (0..points.len() as u32).collect();
            for &(a, b) in pairs {
                union(&mut parent, a, b);
            }
            (0..points.len() as u32)
                .map(|i| find(&mut parent, i))
                .collect::<Vec<_>>()
        };
        let mut brute = Vec::new();
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                if points[i].distance_squared(points[j]) <= tol * tol {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        assert!(brute.len() > 300, "{} pairs: too few to test", brute.len());
        assert_eq!(
            components(&close_pairs(&points, &used, tol)),
            components(&brute)
        );
    }

    /// Copies of a face are dropped whatever their winding and wherever they are, in
    /// small fans and in a fan too big to compare pair by pair.
    #[test]
    fn duplicate_triangles_drop_but_the_first() {
        let mut p = vec![DVec3::ZERO];
        let mut tris = Vec::new();
        for k in 0..50 {
            let a = k as f64 * 0.1;
            p.push(DVec3::new(a.cos(), a.sin(), 0.0));
        }
        for k in 1..50u32 {
            tris.push([0, k, k + 1]);
        }
        // Copies: one in the big fan around vertex 0, two of a triangle away from it.
        tris.push([7, 0, 6]);
        tris.push([3, 4, 5]);
        tris.push([5, 4, 3]);
        tris.push([4, 5, 3]);
        let m = Mesh::from_triangles(p, tris);
        let w = weld(
            &m,
            &WeldOptions {
                relative_tolerance: None,
            },
        )
        .unwrap();
        assert_eq!(w.duplicate_triangles, 3);
        assert_eq!(w.triangles.len(), 49 + 1);
        // The first copy kept, in its own winding (over the renumbered vertices).
        let at = |v: usize| w.remap[v];
        assert!(w.triangles.contains(&[at(3), at(4), at(5)]));
        assert!(!w.triangles.contains(&[at(5), at(4), at(3)]));
        assert!(!w.triangles.contains(&[at(4), at(5), at(3)]));
    }

    #[test]
    fn welded_vertices_come_in_morton_order_and_triangles_by_smallest_vertex() {
        // A 20 × 20 grid of quads, its vertices and triangles in a scrambled order.
        let n = 21u32;
        let scramble = |i: u32, m: u32| (i * 7919 + 13) % m;
        let mut p = vec![DVec3::ZERO; (n * n) as usize];
        for i in 0..n * n {
            p[scramble(i, n * n) as usize] = DVec3::new((i % n) as f64, (i / n) as f64, 0.0);
        }
        let v = |x: u32, y: u32| scramble(y * n + x, n * n);
        let mut tris = vec![[0; 3]; (2 * (n - 1) * (n - 1)) as usize];
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let q = 2 * (y * (n - 1) + x);
                let m = tris.len() as u32;
                tris[scramble(q, m) as usize] = [v(x, y), v(x + 1, y), v(x + 1, y + 1)];
                tris[scramble(q + 1, m) as usize] = [v(x, y), v(x + 1, y + 1), v(x, y + 1)];
            }
        }
        let w = weld(&Mesh::from_triangles(p, tris), &WeldOptions::default()).unwrap();
        assert_eq!(w.positions.len(), (n * n) as usize);
        // Morton order, cell by cell: cells of 1/1024 of the extent hold one point each.
        let scale = Vec3::splat((1u32 << 21) as f32 - 1.0) / 20.0;
        let code = |q: Vec3| crate::mesh::bvh::morton_of(q, Vec3::splat(-10.0), scale) >> 33;
        assert!(w.positions.windows(2).all(|p| code(p[0]) < code(p[1])));
        let smallest = |t: &[u32; 3]| t[0].min(t[1]).min(t[2]);
        assert!(w
            .triangles
            .windows(2)
            .all(|t| smallest(&t[0]) <= smallest(&t[1])));
        // Still the grid: each source vertex maps to the welded vertex at its position.
        for i in 0..n * n {
            let q = w.to_file_coords(w.positions[w.remap[scramble(i, n * n) as usize] as usize]);
            assert_eq!(q, DVec3::new((i % n) as f64, (i / n) as f64, 0.0));
        }
    }

    #[test]
    fn chains_of_close_points_join_and_collapsed_triangles_drop() {
        // A sliver whose short edge is below tolerance collapses.
        let p = vec![
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1e-8, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let m = Mesh::from_triangles(p, vec![[0, 1, 2], [0, 1, 3]]);
        let w = weld(&m, &WeldOptions::default()).unwrap();
        assert_eq!(w.collapsed_triangles, 1);
        assert_eq!(w.triangles.len(), 1);
    }
}
