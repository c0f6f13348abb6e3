//! Implicit heat steps on a mesh: the solver behind [`smooth`](crate::mesh::smooth).
//!
//! In: the edges of a graph with their weights, a mass per vertex, and which vertices are
//! unknowns (the others hold their positions: the boundary conditions). Out: positions
//! after the non-shrinking filter `(2G − G²)x`, `G` one implicit heat step
//! `(M − tL)u = Mx`, and the conjugate-gradient steps it took.
//!
//! A step solves for the unknowns' displacement `d = u − x`. Its right-hand side `t·Lx`
//! (the smoothing's pull) and the positions are double precision; the matrix and the
//! conjugate gradient's vectors are single precision, which halves the memory a step
//! reads (the solver is bound by it), while the displacement, a fraction of σ, keeps
//! seven digits. The conjugate gradient is preconditioned by an incomplete Cholesky
//! factor of each chunk's block of the matrix (`BlockCholesky`): the dragon at 3 px
//! takes 80 steps where the diagonal alone took 225. Every sum is taken over fixed
//! chunks in order, so the result does not depend on the number of threads.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::util::csr::Csr;

/// The conjugate gradient stops at this residual, relative to the right-hand side of
/// `(M − tL)u = Mx`.
const TOLERANCE: f64 = 1e-6;

/// At most this many conjugate-gradient steps per solve.
const MAX_STEPS: usize = 1000;

/// The unknowns a pass hands one thread at a time, and the chunks sums are taken over.
const CHUNK: usize = 4096;

/// A weighted graph Laplacian over some vertices (the unknowns); the others hold their
/// values.
pub struct Laplacian {
    /// Per vertex: its unknown's index, or `u32::MAX` for a vertex that holds.
    unknown: Vec<u32>,
    /// Per unknown: its vertex.
    vertex: Vec<u32>,
    /// Per unknown: its mass.
    mass: Vec<f64>,
    /// Per unknown: its neighbour vertices, unknown or held, and the weights of the
    /// edges to them (one entry per edge).
    neighbours: Csr<(u32, f64)>,
}

impl Laplacian {
    /// Over the vertices `is_unknown` names, from distinct `edges` (ends and weight, not
    /// negative) and a `mass` per vertex.
    pub fn new(
        is_unknown: impl Fn(u32) -> bool,
        edges: &[([u32; 2], f64)],
        mass: &[f64],
    ) -> Laplacian {
        let mut unknown = vec![u32::MAX; mass.len()];
        let mut vertex = Vec::new();
        for v in 0..mass.len() as u32 {
            if is_unknown(v) {
                unknown[v as usize] = vertex.len() as u32;
                vertex.push(v);
            }
        }
        let neighbours = Csr::build(vertex.len(), |emit| {
            for &([a, b], w) in edges {
                for (v, other) in [(a, b), (b, a)] {
                    let k = unknown[v as usize];
                    if k != u32::MAX {
                        emit(k as usize, (other, w));
                    }
                }
            }
        });
        Laplacian {
            mass: vertex.iter().map(|&v| mass[v as usize]).collect(),
            unknown,
            vertex,
            neighbours,
        }
    }

    /// `(2G − G²)x`, `G` the heat step of `t`, and the conjugate-gradient steps taken.
    pub fn non_shrinking(&self, x: &[DVec3], t: f64) -> (Vec<DVec3>, usize) {
        if self.vertex.is_empty() {
            return (x.to_vec(), 0);
        }
        let system = HeatMatrix::new(self, t);
        let factor = BlockCholesky::new(&system);
        let (y, n1) = self.heat_step(&system, &factor, x);
        let (z, n2) = self.heat_step(&system, &factor, &y);
        let mut out = x.to_vec();
        for &v in &self.vertex {
            out[v as usize] = 2.0 * y[v as usize] - z[v as usize];
        }
        (out, n1 + n2)
    }

    /// Unknown `k`'s neighbours, unknown or held, with the weights of the edges to them.
    fn row(&self, k: usize) -> &[(u32, f64)] {
        self.neighbours.row(k)
    }

    /// Whether unknown `k` has neither mass nor weights (on degenerate faces only): it
    /// holds.
    fn is_stuck(&self, k: usize) -> bool {
        self.mass[k] <= 0.0 && self.row(k).iter().all(|n| n.1 <= 0.0)
    }

    /// One implicit heat step `(M − tL)u = Mx` over the unknowns, the others holding
    /// `x`; returns `x` with the unknowns replaced by `u`.
    fn heat_step(
        &self,
        system: &HeatMatrix,
        factor: &BlockCholesky,
        x: &[DVec3],
    ) -> (Vec<DVec3>, usize) {
        let t = system.t;
        // For `d = u − x`: `(M − tL)d = tLx`, the held neighbours' pull included.
        let pull: Vec<Vec3> = (0..self.vertex.len())
            .into_par_iter()
            .map(|k| {
                let at = x[self.vertex[k] as usize];
                let lx: DVec3 = self
                    .row(k)
                    .iter()
                    .map(|&(j, w)| w * (x[j as usize] - at))
                    .sum();
                match self.is_stuck(k) {
                    true => Vec3::ZERO,
                    false => (t * lx).as_vec3(),
                }
            })
            .collect();
        // The stopping residual is measured against `Mx` and the held pull, as if `u`
        // were solved for: relative to the model's size, not to the displacement.
        let [bb] = chunked_sums(self.vertex.len(), |k| {
            let held: DVec3 = self
                .row(k)
                .iter()
                .filter(|n| self.unknown[n.0 as usize] == u32::MAX)
                .map(|&(j, w)| w * x[j as usize])
                .sum();
            let b = self.mass[k] * x[self.vertex[k] as usize] + t * held;
            [b * b]
        });
        let (d, steps) = conjugate_gradient(system, factor, &pull, bb * TOLERANCE * TOLERANCE);
        let mut out = x.to_vec();
        for (&v, d) in self.vertex.iter().zip(d) {
            out[v as usize] += d.as_dvec3();
        }
        (out, steps)
    }
}

/// The matrix `M − tL` over a [`Laplacian`]'s unknowns, single precision: what a
/// conjugate-gradient step multiplies by.
struct HeatMatrix {
    t: f64,
    /// `m + t·Σw` (1 for an unknown that holds).
    diagonal: Vec<f32>,
    /// Per unknown: its unknown neighbours and `t·w`, the entries off the diagonal
    /// negated.
    coupling: SparseRows,
}

impl HeatMatrix {
    fn new(laplacian: &Laplacian, t: f64) -> HeatMatrix {
        let n = laplacian.vertex.len();
        let diagonal = (0..n)
            .into_par_iter()
            .map(|k| match laplacian.is_stuck(k) {
                true => 1.0,
                false => {
                    (laplacian.mass[k] + t * laplacian.row(k).iter().map(|e| e.1).sum::<f64>())
                        as f32
                }
            })
            .collect();
        // Rows chunk by chunk in parallel, then joined in order.
        let chunks = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut rows = ChunkRows::default();
                for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    for &(v, w) in laplacian.row(k) {
                        let j = laplacian.unknown[v as usize];
                        if j != u32::MAX {
                            rows.column.push(j);
                            rows.value.push((t * w) as f32);
                        }
                    }
                    rows.ends.push(rows.column.len() as u32);
                }
                rows
            })
            .collect();
        HeatMatrix {
            t,
            diagonal,
            coupling: SparseRows::joined(chunks),
        }
    }

    /// Row `k` of the matrix times `u`.
    #[inline]
    fn row_times(&self, u: &[Vec3], k: usize) -> Vec3 {
        let pull: Vec3 = self.coupling.row(k).map(|(j, w)| w * u[j as usize]).sum();
        self.diagonal[k] * u[k] - pull
    }
}

/// The preconditioner: an incomplete Cholesky factor (no fill) of each chunk's block of
/// the matrix, `A ≈ LLᵀ` within chunks of [`CHUNK`] unknowns, the couplings between
/// chunks left to the iteration. A mesh's vertices come mostly in spatial order (95 % of
/// the dragon's couplings lie within a chunk), so it nearly matches a factor of the
/// whole matrix, while the chunks factor and solve in parallel. The matrix is an
/// M-matrix, so the factor exists (Meijerink & van der Vorst 1977); a chunk whose pivot
/// is not positive all the same keeps only its diagonal.
struct BlockCholesky {
    /// Per unknown: the factor's entries left of the diagonal, in its chunk, by column.
    lower: SparseRows,
    /// One over the factor's diagonal.
    inverse: Vec<f32>,
}

impl BlockCholesky {
    fn new(a: &HeatMatrix) -> BlockCholesky {
        let n = a.diagonal.len();
        let chunks: Vec<(ChunkRows, Vec<f32>)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| factor_chunk(a, c * CHUNK..((c + 1) * CHUNK).min(n)))
            .collect();
        let mut inverse = Vec::with_capacity(n);
        let mut rows = Vec::with_capacity(chunks.len());
        for (lower, pivot) in chunks {
            inverse.extend(pivot.iter().map(|p| 1.0 / p));
            rows.push(lower);
        }
        BlockCholesky {
            lower: SparseRows::joined(rows),
            inverse,
        }
    }

    /// `z = (LLᵀ)⁻¹ r` over the chunk of unknowns starting at `first` (`r` and `z` that
    /// chunk's): forward, then backward substitution.
    fn solve_chunk(&self, first: usize, r: &[Vec3], z: &mut [Vec3]) {
        let row = |i: usize| self.lower.row(first + i);
        for i in 0..r.len() {
            let known: Vec3 = row(i).map(|(j, l)| l * z[j as usize - first]).sum();
            z[i] = (r[i] - known) * self.inverse[first + i];
        }
        for i in (0..r.len()).rev() {
            z[i] *= self.inverse[first + i];
            let zi = z[i];
            for (j, l) in row(i) {
                z[j as usize - first] -= l * zi;
            }
        }
    }
}

/// Sparse rows of single-precision entries by column, in three flat arrays: the matrix's
/// couplings and the factor's entries.
struct SparseRows {
    /// Row `k` is `start[k]..start[k + 1]` of the entries.
    start: Vec<u32>,
    column: Vec<u32>,
    value: Vec<f32>,
}

/// The rows of one chunk, built in parallel with the others' and then joined.
#[derive(Default)]
struct ChunkRows {
    /// Per row: the end of its entries in the chunk's.
    ends: Vec<u32>,
    column: Vec<u32>,
    value: Vec<f32>,
}

impl SparseRows {
    /// The rows of `chunks`, in order.
    fn joined(chunks: Vec<ChunkRows>) -> SparseRows {
        let rows = chunks.iter().map(|c| c.ends.len()).sum::<usize>();
        let mut start = Vec::with_capacity(rows + 1);
        start.push(0);
        let (mut column, mut value) = (Vec::new(), Vec::new());
        for chunk in chunks {
            let offset = column.len() as u32;
            start.extend(chunk.ends.iter().map(|e| e + offset));
            column.extend(chunk.column);
            value.extend(chunk.value);
        }
        SparseRows {
            start,
            column,
            value,
        }
    }

    /// Row `k`'s columns and values.
    #[inline]
    fn row(&self, k: usize) -> impl Iterator<Item = (u32, f32)> + '_ {
        let range = self.start[k] as usize..self.start[k + 1] as usize;
        self.column[range.clone()]
            .iter()
            .copied()
            .zip(self.value[range].iter().copied())
    }
}

/// The incomplete Cholesky factor of the block of `a` over `rows`.
/// Returns its rows and its pivots.
fn factor_chunk(a: &HeatMatrix, rows: std::ops::Range<usize>) -> (ChunkRows, Vec<f32>) {
    let first = rows.start;
    let mut start = vec![0usize];
    let mut lower: Vec<(u32, f64)> = Vec::new();
    let mut pivot = Vec::with_capacity(rows.len());
    let mut row = Vec::new();
    for i in rows.clone() {
        row.clear();
        for (j, w) in a.coupling.row(i) {
            if (first..i).contains(&(j as usize)) {
                row.push((j, -(w as f64)));
            }
        }
        row.sort_unstable_by_key(|e| e.0);
        let row_start = lower.len();
        for &(j, aij) in &row {
            let local = j as usize - first;
            let theirs = &lower[start[local]..start[local + 1]];
            let overlap = sorted_dot(&lower[row_start..], theirs);
            lower.push((j, (aij - overlap) / pivot[local]));
        }
        let squares: f64 = lower[row_start..].iter().map(|l| l.1 * l.1).sum();
        let d = a.diagonal[i] as f64 - squares;
        if d.is_nan() || d <= 0.0 {
            return diagonal_only(a, rows);
        }
        pivot.push(d.sqrt());
        start.push(lower.len());
    }
    let rows = ChunkRows {
        ends: start[1..].iter().map(|&e| e as u32).collect(),
        column: lower.iter().map(|l| l.0).collect(),
        value: lower.iter().map(|l| l.1 as f32).collect(),
    };
    (rows, pivot.iter().map(|&p| p as f32).collect())
}

/// The factor of a chunk that keeps only the diagonal: Jacobi.
fn diagonal_only(a: &HeatMatrix, rows: std::ops::Range<usize>) -> (ChunkRows, Vec<f32>) {
    let empty = ChunkRows {
        ends: vec![0; rows.len()],
        ..ChunkRows::default()
    };
    (empty, a.diagonal[rows].iter().map(|d| d.sqrt()).collect())
}

/// The dot product of two sparse rows, sorted by column.
fn sorted_dot(a: &[(u32, f64)], b: &[(u32, f64)]) -> f64 {
    let (mut i, mut j, mut sum) = (0, 0, 0.0);
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                sum += a[i].1 * b[j].1;
                i += 1;
                j += 1;
            }
        }
    }
    sum
}

/// Solves `A d = b` from `d = 0` for the three coordinates at once (each its own
/// scalars), preconditioned by `factor`, until the squared residual is at most `limit`
/// in every coordinate.
///
/// Each step makes three passes over the unknowns (`A p` with `p·Ap`; `r` and the
/// preconditioned residual `z`, chunk by chunk, with `r·z` and `r·r`; then `d` and `p`), every
/// sum over the chunks of [`CHUNK`] in order and in double precision.
fn conjugate_gradient(
    a: &HeatMatrix,
    factor: &BlockCholesky,
    b: &[Vec3],
    limit: DVec3,
) -> (Vec<Vec3>, usize) {
    let n = b.len();
    let mut d = vec![Vec3::ZERO; n];
    let mut r = b.to_vec();
    let mut z = vec![Vec3::ZERO; n];
    let [mut rz, mut rr] = precondition(factor, &mut r, &mut z, |_, _| {});
    let mut p = z.clone();
    let mut ap = vec![Vec3::ZERO; n];
    for step in 0..MAX_STEPS {
        if rr.cmple(limit).all() {
            return (d, step);
        }
        let partial: Vec<[DVec3; 1]> = ap
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, ap)| {
                let mut pap = DVec3::ZERO;
                for (i, o) in ap.iter_mut().enumerate() {
                    let k = c * CHUNK + i;
                    *o = a.row_times(&p, k);
                    pap += p[k].as_dvec3() * o.as_dvec3();
                }
                [pap]
            })
            .collect();
        let [pap] = sum_in_order(&partial);
        let alpha = safe_ratio(rz, pap).as_vec3();
        let [rz_next, rr_next] = precondition(factor, &mut r, &mut z, |k, r| *r -= alpha * ap[k]);
        let beta = safe_ratio(rz_next, rz).as_vec3();
        (rz, rr) = (rz_next, rr_next);
        // `d` moves along the old direction in the same pass that makes the new one.
        d.par_iter_mut()
            .zip(&mut p)
            .zip(&z)
            .for_each(|((d, p), z)| {
                *d += alpha * *p;
                *p = *z + beta * *p;
            });
    }
    (d, MAX_STEPS)
}

/// Chunk by chunk: `update(k, r_k)` to the residual, then `z = (LLᵀ)⁻¹r`; returns the
/// sums `r·z` and `r·r`.
fn precondition(
    factor: &BlockCholesky,
    r: &mut [Vec3],
    z: &mut [Vec3],
    update: impl Fn(usize, &mut Vec3) + Sync,
) -> [DVec3; 2] {
    let partial: Vec<[DVec3; 2]> = r
        .par_chunks_mut(CHUNK)
        .zip(z.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, (r, z))| {
            for (i, r) in r.iter_mut().enumerate() {
                update(c * CHUNK + i, r);
            }
            factor.solve_chunk(c * CHUNK, r, z);
            let mut sums = [DVec3::ZERO; 2];
            for (r, z) in r.iter().zip(z.iter()) {
                let r = r.as_dvec3();
                sums[0] += r * z.as_dvec3();
                sums[1] += r * r;
            }
            sums
        })
        .collect();
    sum_in_order(&partial)
}

/// The sums over `0..n` of the `N` terms `term(k)`: per chunk of [`CHUNK`] in parallel,
/// then over the chunks in order (as the passes of [`conjugate_gradient`] sum theirs).
fn chunked_sums<const N: usize>(n: usize, term: impl Fn(usize) -> [DVec3; N] + Sync) -> [DVec3; N] {
    let partial: Vec<[DVec3; N]> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut sum = [DVec3::ZERO; N];
            for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                for (s, t) in sum.iter_mut().zip(term(k)) {
                    *s += t;
                }
            }
            sum
        })
        .collect();
    sum_in_order(&partial)
}

/// The sum of per-chunk sums, in chunk order.
fn sum_in_order<const N: usize>(partial: &[[DVec3; N]]) -> [DVec3; N] {
    partial.iter().fold([DVec3::ZERO; N], |mut acc, s| {
        for (a, b) in acc.iter_mut().zip(s) {
            *a += *b;
        }
        acc
    })
}

/// `a / b` per coordinate, 0 where `b` is 0 (a coordinate already solved).
fn safe_ratio(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::select(b.cmpeq(DVec3::ZERO), DVec3::ZERO, a / b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of `n × n` vertices joined to their four neighbours (weight 1, mass 0.1),
    /// its outer ring held: a screened Poisson problem with a known structure.
    fn grid(n: u32) -> (Laplacian, Vec<DVec3>) {
        let id = |i: u32, j: u32| i * n + j;
        let mut edges = Vec::new();
        for i in 0..n {
            for j in 0..n {
                if i + 1 < n {
                    edges.push(([id(i, j), id(i + 1, j)], 1.0));
                }
                if j + 1 < n {
                    edges.push(([id(i, j), id(i, j + 1)], 1.0));
                }
            }
        }
        let inner = |v: u32| (1..n - 1).contains(&(v / n)) && (1..n - 1).contains(&(v % n));
        let x = (0..n * n)
            .map(|v| {
                DVec3::new(
                    (v % n) as f64,
                    (v / n) as f64,
                    ((v * 7919) % 13) as f64 * 0.1,
                )
            })
            .collect();
        (
            Laplacian::new(inner, &edges, &vec![0.1; (n * n) as usize]),
            x,
        )
    }

    #[test]
    fn the_factor_matches_the_matrix_on_its_pattern() {
        // 100 × 100 has 9,604 unknowns: three chunks, the factor's blocks.
        let (laplacian, _) = grid(100);
        let a = HeatMatrix::new(&laplacian, 2.0);
        let f = BlockCholesky::new(&a);
        let n = a.diagonal.len();
        assert!(n > 2 * CHUNK);
        let lower = |i: usize| f.lower.row(i).map(|(j, l)| (j as usize, l as f64));
        let product = |i: usize, j: usize| {
            // (LLᵀ)_ij = Σ_k L_ik L_jk, the diagonal entries 1/inverse.
            let entry = |r: usize, k: usize| match r == k {
                true => 1.0 / f.inverse[r] as f64,
                false => lower(r).find(|e| e.0 == k).map_or(0.0, |e| e.1),
            };
            (0..=j.min(i))
                .filter(|&k| k / CHUNK == i / CHUNK)
                .map(|k| entry(i, k) * entry(j, k))
                .sum::<f64>()
        };
        for i in (0..n).step_by(97) {
            assert!((product(i, i) - a.diagonal[i] as f64).abs() < 1e-4 * a.diagonal[i] as f64);
            for (j, w) in a.coupling.row(i) {
                let j = j as usize;
                if j < i && j / CHUNK == i / CHUNK {
                    assert!((product(i, j) + w as f64).abs() < 1e-4, "({i}, {j})");
                }
            }
        }
        // Couplings across chunks are left out of the factor.
        assert!((0..n).all(|i| lower(i).all(|(j, _)| j / CHUNK == i / CHUNK && j < i)));
    }

    #[test]
    fn a_heat_step_solves_its_system() {
        let (laplacian, x) = grid(100);
        let t = 2.0;
        let a = HeatMatrix::new(&laplacian, t);
        let f = BlockCholesky::new(&a);
        let (u, steps) = laplacian.heat_step(&a, &f, &x);
        assert!(steps > 0 && steps < 100, "{steps}");
        // (M − tL)u = Mx at every unknown, in double precision, the held ring included.
        let mut worst: f64 = 0.0;
        for (k, &v) in laplacian.vertex.iter().enumerate() {
            let lu: DVec3 = laplacian
                .row(k)
                .iter()
                .map(|&(j, w)| w * (u[j as usize] - u[v as usize]))
                .sum();
            let residual = laplacian.mass[k] * (u[v as usize] - x[v as usize]) - t * lu;
            worst = worst.max(residual.abs().max_element());
        }
        assert!(worst < 1e-4, "worst residual {worst}");
        // The held ring does not move.
        for v in 0..x.len() {
            if laplacian.unknown[v] == u32::MAX {
                assert_eq!(u[v], x[v]);
            }
        }
    }
}
