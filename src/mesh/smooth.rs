//! A mesh smoothed at a scale: the surface `--feature-size` draws.
//!
//! In: a [`Topology`], its vertex positions, a scale σ (model units) and a crease angle.
//! Out: new positions for the same vertices ([`Smoothed`]), so every table built on the
//! connectivity stays valid. The filter is the non-shrinking Gaussian `x′ = (2G − G²)x`
//! (trimesh2's `smooth_mesh`), `G` one implicit heat step `(M − tL)u = Mx` with
//! `t = σ²/2`: a lumped mass `M` (a third of each face's area per corner) and the cotan
//! Laplacian `L` with negative weights clamped to 0, so the system is an M-matrix, solved
//! by conjugate gradients with a Jacobi preconditioner, the three coordinates at once.
//!
//! Sharp features are cuts. A *cut* is a boundary or non-manifold edge, or a crease (the
//! dihedral angle at least the crease angle) on a connected run of creases at least
//! [`MIN_CREASE_RUN`]·σ long per branch point (a vertex on three creases or more; the
//! whole run when it has none): a shorter run, or a network of creases that branches
//! every edge or two, is scan noise at this scale and is smoothed away with the rest. A
//! vertex on exactly two cuts slides along them, smoothed by the same filter in one
//! dimension (edge-length weights); a vertex where a run of cuts ends or branches stays
//! where it is; every other vertex is smoothed over the surface, the cut vertices
//! holding it in place. So a CAD part's edges and flat faces stay where they
//! are, while a scan loses its bumps below σ.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::mesh::adjacency::{EdgeTopology, Topology};
use crate::util::union_find::{find, union};

/// A run of creases shorter than this many σ per branch point is no cut (see the module
/// doc).
pub const MIN_CREASE_RUN: f64 = 4.0;

/// The conjugate gradient stops at this residual, relative to the right-hand side.
const TOLERANCE: f64 = 1e-6;

/// The largest cotan weight: a sliver's near-zero angle (about 5.7° for 10) couples its
/// two other corners no more than this, which keeps the system well conditioned.
const MAX_WEIGHT: f64 = 5.0;

/// At most this many conjugate-gradient steps per solve.
const MAX_STEPS: usize = 1000;

/// A smoothed copy of a mesh's vertex positions.
#[derive(Clone, Debug)]
pub struct Smoothed {
    /// The scale (model units).
    pub sigma: f32,
    /// New positions, one per vertex of the input.
    pub positions: Vec<Vec3>,
    /// The edges kept sharp.
    pub cut_edges: usize,
    /// Per edge: whether it was kept sharp.
    pub cuts: Vec<bool>,
    /// The vertices that did not move: where runs of cuts end or branch.
    pub fixed_vertices: usize,
    /// Conjugate-gradient steps, over all solves.
    pub steps: usize,
}

/// How each vertex moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// Smoothed over the surface.
    Surface,
    /// On two cuts: smoothed along them.
    Curve,
    /// On one cut, or on three or more: stays.
    Fixed,
}

/// `positions` smoothed at scale `sigma` with creases of `crease_deg` as cuts.
pub fn smooth(topo: &Topology, positions: &[Vec3], sigma: f32, crease_deg: f32) -> Smoothed {
    let x: Vec<DVec3> = positions.iter().map(|p| p.as_dvec3()).collect();
    let cuts = cut_edges(topo, &x, sigma as f64, crease_deg);
    let roles = roles(topo, &cuts, x.len());
    let t = 0.5 * (sigma as f64).powi(2);
    let mut steps = 0;

    let curve = Laplacian::along_cuts(topo, &x, &cuts, &roles);
    let (x, n) = curve.non_shrinking(&x, t);
    steps += n;
    let surface = Laplacian::over_surface(topo, &x, &roles);
    let (x, n) = surface.non_shrinking(&x, t);
    steps += n;

    Smoothed {
        sigma,
        positions: x.iter().map(|p| p.as_vec3()).collect(),
        cut_edges: cuts.iter().filter(|&&c| c).count(),
        cuts,
        fixed_vertices: roles.iter().filter(|&&r| r == Role::Fixed).count(),
        steps,
    }
}

/// Per edge: whether it is a cut (see the module doc).
fn cut_edges(topo: &Topology, x: &[DVec3], sigma: f64, crease_deg: f32) -> Vec<bool> {
    let crease: Vec<bool> = topo
        .edges
        .iter()
        .zip(&topo.dihedral_deg)
        .map(|(e, &a)| e.topology == EdgeTopology::Manifold && a >= crease_deg)
        .collect();
    let per_branch = run_length_per_branch(topo, x, &crease);
    let min_run = MIN_CREASE_RUN * sigma;
    topo.edges
        .iter()
        .zip(&crease)
        .map(|(e, &is_crease)| match e.topology {
            EdgeTopology::Manifold => is_crease && per_branch[e.v[0] as usize] >= min_run,
            _ => true,
        })
        .collect()
}

/// For the runs of `crease` (connected creases, a union-find over their vertices): per
/// vertex on a run, the run's length over its branch points (its vertices on three
/// creases or more), or its whole length when it has none.
///
/// A part's creases meet at corners some way apart (a box: one and a half of its edges
/// per corner, a mechanical part a long chain per branch), while a scan's noise makes
/// networks of creases that branch every edge or two: long in all, short per branch.
fn run_length_per_branch(topo: &Topology, x: &[DVec3], crease: &[bool]) -> Vec<f64> {
    let creases = || topo.edges.iter().zip(crease).filter(|c| *c.1).map(|c| c.0);
    let mut parent: Vec<u32> = (0..x.len() as u32).collect();
    let mut on_creases = vec![0u32; x.len()];
    for e in creases() {
        union(&mut parent, e.v[0], e.v[1]);
        for v in e.v {
            on_creases[v as usize] += 1;
        }
    }
    let mut length = vec![0.0f64; x.len()];
    for e in creases() {
        let r = find(&mut parent, e.v[0]);
        length[r as usize] += x[e.v[0] as usize].distance(x[e.v[1] as usize]);
    }
    let mut branches = vec![0u32; x.len()];
    for v in 0..x.len() as u32 {
        if on_creases[v as usize] >= 3 {
            branches[find(&mut parent, v) as usize] += 1;
        }
    }
    (0..x.len() as u32)
        .map(|v| {
            let r = find(&mut parent, v) as usize;
            length[r] / branches[r].max(1) as f64
        })
        .collect()
}

/// Per vertex: how it moves, from the number of cuts it lies on.
fn roles(topo: &Topology, cuts: &[bool], vertices: usize) -> Vec<Role> {
    let mut on_cuts = vec![0u32; vertices];
    for (e, _) in topo.edges.iter().zip(cuts).filter(|c| *c.1) {
        on_cuts[e.v[0] as usize] += 1;
        on_cuts[e.v[1] as usize] += 1;
    }
    on_cuts
        .iter()
        .map(|&n| match n {
            0 => Role::Surface,
            2 => Role::Curve,
            _ => Role::Fixed,
        })
        .collect()
}

/// A weighted graph Laplacian over some vertices (the unknowns); the others hold their
/// values (the boundary conditions).
struct Laplacian {
    /// Per vertex: its unknown's index, or `u32::MAX` for a vertex that holds.
    unknown: Vec<u32>,
    /// Per unknown: its vertex.
    vertex: Vec<u32>,
    /// Per unknown: its mass.
    mass: Vec<f64>,
    /// Per unknown: `start[k]..start[k + 1]` indexes its neighbours.
    start: Vec<u32>,
    /// Neighbour vertices and the weights of the edges to them.
    neighbours: Vec<(u32, f64)>,
    /// Per unknown: `free_start[k]..free_start[k + 1]` indexes its unknown neighbours.
    free_start: Vec<u32>,
    /// Unknown neighbours (by unknown index), one entry per neighbour with the weights of
    /// its edges summed: what a conjugate-gradient step multiplies by.
    free: Vec<(u32, f64)>,
}

impl Laplacian {
    /// Over the vertices that slide along cuts: the cuts' edges, weighted by 1/length,
    /// half of each cut's length to each end.
    fn along_cuts(topo: &Topology, x: &[DVec3], cuts: &[bool], roles: &[Role]) -> Laplacian {
        let is = |v: u32| roles[v as usize] == Role::Curve;
        let edges = topo.edges.iter().zip(cuts).filter(|c| *c.1).map(|(e, _)| {
            let len = x[e.v[0] as usize].distance(x[e.v[1] as usize]);
            (e.v, weight(1.0 / len), 0.5 * len)
        });
        Laplacian::new(x.len(), is, edges)
    }

    /// Over the surface's vertices: cotan weights (clamped to 0 below) across every
    /// edge, a third of each face's area to each corner.
    fn over_surface(topo: &Topology, x: &[DVec3], roles: &[Role]) -> Laplacian {
        let is = |v: u32| roles[v as usize] == Role::Surface;
        let edges = topo.triangles.iter().flat_map(move |t| {
            let p = t.map(|v| x[v as usize]);
            let area2 = (p[1] - p[0]).cross(p[2] - p[0]).length();
            (0..3).map(move |k| {
                let (a, b, o) = (k, (k + 1) % 3, (k + 2) % 3);
                let cot = (p[a] - p[o]).dot(p[b] - p[o]) / area2;
                ([t[a], t[b]], weight(0.5 * cot).min(MAX_WEIGHT), area2 / 6.0)
            })
        });
        Laplacian::new(x.len(), is, edges)
    }

    /// From edges `(ends, weight, mass)`, the mass going to each end that is unknown.
    fn new(
        vertices: usize,
        is_unknown: impl Fn(u32) -> bool,
        edges: impl Iterator<Item = ([u32; 2], f64, f64)> + Clone,
    ) -> Laplacian {
        let mut unknown = vec![u32::MAX; vertices];
        let mut vertex = Vec::new();
        for v in 0..vertices as u32 {
            if is_unknown(v) {
                unknown[v as usize] = vertex.len() as u32;
                vertex.push(v);
            }
        }
        let mut mass = vec![0.0; vertex.len()];
        let mut start = vec![0u32; vertex.len() + 1];
        for ([a, b], _, m) in edges.clone() {
            for v in [a, b] {
                if let Some(k) = unknown.get(v as usize).filter(|&&k| k != u32::MAX) {
                    start[*k as usize + 1] += 1;
                    mass[*k as usize] += m;
                }
            }
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut fill = start.clone();
        let mut neighbours = vec![(0u32, 0.0); start[vertex.len()] as usize];
        for ([a, b], w, _) in edges {
            for (v, other) in [(a, b), (b, a)] {
                let k = unknown[v as usize];
                if k != u32::MAX {
                    neighbours[fill[k as usize] as usize] = (other, w);
                    fill[k as usize] += 1;
                }
            }
        }
        let (free_start, free) = unknown_neighbours(&unknown, &start, &neighbours);

        Laplacian {
            unknown,
            vertex,
            mass,
            start,
            neighbours,
            free_start,
            free,
        }
    }

    /// The unknown neighbours of unknown `k`, with their weights.
    #[inline]
    fn free_row(&self, k: usize) -> &[(u32, f64)] {
        &self.free[self.free_start[k] as usize..self.free_start[k + 1] as usize]
    }

    /// `(2G − G²)x`: two heat steps, and the conjugate-gradient steps they took.
    fn non_shrinking(&self, x: &[DVec3], t: f64) -> (Vec<DVec3>, usize) {
        if self.vertex.is_empty() {
            return (x.to_vec(), 0);
        }
        let diagonal = self.diagonal(t);
        let (y, n1) = self.heat_step(x, t, &diagonal);
        let (z, n2) = self.heat_step(&y, t, &diagonal);
        let mut out = x.to_vec();
        for &v in &self.vertex {
            out[v as usize] = 2.0 * y[v as usize] - z[v as usize];
        }
        (out, n1 + n2)
    }

    /// Unknown `k`'s neighbours, unknown or held, with the weights of the edges to them.
    fn row(&self, k: usize) -> &[(u32, f64)] {
        &self.neighbours[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// Whether unknown `k` has neither mass nor weights (on degenerate faces only): it
    /// holds.
    fn is_stuck(&self, k: usize) -> bool {
        self.mass[k] <= 0.0 && self.row(k).iter().all(|n| n.1 <= 0.0)
    }

    /// The diagonal of `M − tL` (1 for a vertex that holds), the same for both heat
    /// steps of the filter.
    fn diagonal(&self, t: f64) -> Vec<f64> {
        (0..self.vertex.len())
            .into_par_iter()
            .map(|k| match self.is_stuck(k) {
                true => 1.0,
                false => self.mass[k] + t * self.row(k).iter().map(|n| n.1).sum::<f64>(),
            })
            .collect()
    }

    /// One implicit heat step `(M − tL)u = Mx` over the unknowns, the others holding
    /// `x`; returns `x` with the unknowns replaced by `u`.
    fn heat_step(&self, x: &[DVec3], t: f64, diagonal: &[f64]) -> (Vec<DVec3>, usize) {
        // The right-hand side: the mass, and the held neighbours' pull.
        let rhs: Vec<DVec3> = (0..self.vertex.len())
            .into_par_iter()
            .map(|k| {
                if self.is_stuck(k) {
                    return x[self.vertex[k] as usize];
                }
                let held = self
                    .row(k)
                    .iter()
                    .filter(|n| self.unknown[n.0 as usize] == u32::MAX)
                    .map(|&(j, w)| w * x[j as usize])
                    .sum::<DVec3>();
                self.mass[k] * x[self.vertex[k] as usize] + t * held
            })
            .collect();
        let row_times = |u: &[DVec3], k: usize| {
            let pull: DVec3 = self
                .free_row(k)
                .iter()
                .map(|&(j, w)| w * u[j as usize])
                .sum();
            diagonal[k] * u[k] - t * pull
        };
        let start: Vec<DVec3> = self.vertex.iter().map(|&v| x[v as usize]).collect();
        let (u, steps) = conjugate_gradient(row_times, diagonal, &rhs, start);
        let mut out = x.to_vec();
        for (&v, p) in self.vertex.iter().zip(u) {
            out[v as usize] = p;
        }
        (out, steps)
    }
}

/// An edge weight made safe: finite and not negative.
fn weight(w: f64) -> f64 {
    if w.is_finite() {
        w.max(0.0)
    } else {
        0.0
    }
}

/// Solves `A u = b` for the three coordinates at once (each its own scalars), `A`
/// symmetric positive definite given row by row by `row_times` (row `k` of `A` times a
/// vector), preconditioned by its diagonal.
///
/// Each step makes three passes over the unknowns (`A p` with `p·Ap`; `u`, `r` and `z`
/// with `r·z` and `r·r`; then `p`), and every sum is taken over fixed chunks of
/// [`CHUNK`] in order, so the result does not depend on the number of threads.
fn conjugate_gradient(
    row_times: impl Fn(&[DVec3], usize) -> DVec3 + Sync,
    diagonal: &[f64],
    b: &[DVec3],
    mut u: Vec<DVec3>,
) -> (Vec<DVec3>, usize) {
    let n = u.len();
    let mut r: Vec<DVec3> = (0..n)
        .into_par_iter()
        .map(|k| b[k] - row_times(&u, k))
        .collect();
    let mut z: Vec<DVec3> = r.iter().zip(diagonal).map(|(r, d)| *r / *d).collect();
    let mut p = z.clone();
    let [mut rz, mut rr] = chunked_sums(n, |k| [r[k] * z[k], r[k] * r[k]]);
    let [bb] = chunked_sums(n, |k| [b[k] * b[k]]);
    let limit = bb * TOLERANCE * TOLERANCE;
    let mut ap = vec![DVec3::ZERO; n];
    for step in 0..MAX_STEPS {
        if rr.cmple(limit).all() {
            return (u, step);
        }
        let partial: Vec<[DVec3; 1]> = ap
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, ap)| {
                let mut pap = DVec3::ZERO;
                for (i, o) in ap.iter_mut().enumerate() {
                    let k = c * CHUNK + i;
                    *o = row_times(&p, k);
                    pap += p[k] * *o;
                }
                [pap]
            })
            .collect();
        let [pap] = sum_in_order(&partial);
        let alpha = safe_ratio(rz, pap);
        let partial: Vec<[DVec3; 2]> = u
            .par_chunks_mut(CHUNK)
            .zip(r.par_chunks_mut(CHUNK))
            .zip(z.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, ((u, r), z))| {
                let mut sums = [DVec3::ZERO; 2];
                for i in 0..u.len() {
                    let k = c * CHUNK + i;
                    u[i] += alpha * p[k];
                    r[i] -= alpha * ap[k];
                    z[i] = r[i] / diagonal[k];
                    sums[0] += r[i] * z[i];
                    sums[1] += r[i] * r[i];
                }
                sums
            })
            .collect();
        let [rz_next, rr_next] = sum_in_order(&partial);
        let beta = safe_ratio(rz_next, rz);
        (rz, rr) = (rz_next, rr_next);
        p.par_iter_mut()
            .zip(&z)
            .for_each(|(p, z)| *p = *z + beta * *p);
    }
    (u, MAX_STEPS)
}

/// The unknowns a conjugate-gradient pass hands one thread at a time.
const CHUNK: usize = 4096;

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

/// Per unknown row of the CSR `start`/`neighbours`: its unknown neighbours, by unknown
/// index, each once with its weights summed (a cotan edge comes once from each face).
fn unknown_neighbours(
    unknown: &[u32],
    start: &[u32],
    neighbours: &[(u32, f64)],
) -> (Vec<u32>, Vec<(u32, f64)>) {
    let mut free_start = Vec::with_capacity(start.len());
    let mut free: Vec<(u32, f64)> = Vec::with_capacity(neighbours.len() / 2);
    let mut row = Vec::new();
    free_start.push(0);
    for k in 0..start.len() - 1 {
        row.clear();
        row.extend(
            neighbours[start[k] as usize..start[k + 1] as usize]
                .iter()
                .filter(|n| unknown[n.0 as usize] != u32::MAX)
                .map(|&(j, w)| (unknown[j as usize], w)),
        );
        row.sort_unstable_by_key(|n| n.0);
        let row_start = free.len();
        for &(j, w) in &row {
            let repeated = free.len() > row_start && free[free.len() - 1].0 == j;
            match free.last_mut() {
                Some((_, sum)) if repeated => *sum += w,
                _ => free.push((j, w)),
            }
        }
        free_start.push(free.len() as u32);
    }
    (free_start, free)
}

/// `a / b` per coordinate, 0 where `b` is 0 (a coordinate already solved).
fn safe_ratio(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::select(b.cmpeq(DVec3::ZERO), DVec3::ZERO, a / b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{cuboid, to_mesh, uv_sphere};
    use crate::mesh::weld::{weld, WeldOptions};

    /// A well-mixed integer hash (lowbias32), for noise without pattern.
    fn hash(mut x: u32) -> u32 {
        x ^= x >> 16;
        x = x.wrapping_mul(0x7feb352d);
        x ^= x >> 15;
        x = x.wrapping_mul(0x846ca68b);
        x ^ (x >> 16)
    }

    fn prepared(parts: &[crate::mesh::shapes::Part]) -> (Topology, Vec<Vec3>) {
        let welded = weld(&to_mesh(parts), &WeldOptions::default()).unwrap();
        (Topology::new(&welded), welded.positions)
    }

    #[test]
    fn a_box_keeps_every_corner_and_its_faces_stay_flat() {
        let (topo, pos) = prepared(&[cuboid("b", DVec3::ZERO, DVec3::new(2.0, 1.0, 3.0))]);
        let s = smooth(&topo, &pos, 0.5, 40.0);
        assert_eq!(s.cut_edges, 12, "the box's 12 edges are cuts");
        for (p, q) in pos.iter().zip(&s.positions) {
            assert!(p.distance(*q) < 1e-5, "{p} moved to {q}");
        }
    }

    #[test]
    fn a_sphere_keeps_its_radius_and_loses_its_noise() {
        let sphere = uv_sphere("s", DVec3::ZERO, 1.0, 64, 32);
        let (topo, clean) = prepared(&[sphere]);
        // Radial noise of ±2 % from a fixed hash of the vertex index.
        let noisy: Vec<Vec3> = clean
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let h = hash(i as u32) as f32 / u32::MAX as f32;
                *p * (1.0 + 0.04 * (h - 0.5))
            })
            .collect();
        let spread = |ps: &[Vec3]| {
            let r: Vec<f32> = ps.iter().map(|p| p.length()).collect();
            let mean = r.iter().sum::<f32>() / r.len() as f32;
            let rms = r.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / r.len() as f32;
            (mean, rms.sqrt())
        };
        let (_, noise) = spread(&noisy);
        // σ of about two edges (an edge is 2π/64 ≈ 0.1).
        let s = smooth(&topo, &noisy, 0.2, 90.0);
        let (mean, dev) = spread(&s.positions);
        assert!(
            (mean - 1.0).abs() < 0.005,
            "the non-shrinking filter: {mean}"
        );
        assert!(dev < noise / 2.0, "noise {noise} → {dev}");
        // (A perfect low-pass at this σ would leave 0.23 of white noise's spread.)
        assert!(s.steps > 0);
    }

    #[test]
    fn a_spike_of_creases_is_smoothed_away() {
        // A sphere with one vertex pulled out into a spike: its creases branch at every
        // vertex (the spike and its ring), a run short per branch point, so they are no
        // cuts at a σ of an edge or so, and the spike goes.
        let (topo, mut pos) = prepared(&[uv_sphere("s", DVec3::ZERO, 1.0, 48, 24)]);
        let spike = (0..pos.len()).find(|&v| pos[v].y.abs() < 0.1).unwrap();
        pos[spike] *= 1.15;
        let topo = topo.moved(&pos);
        assert!(topo.dihedral_deg.iter().any(|&a| a >= 30.0));
        let run: f32 = (0..topo.edges.len())
            .filter(|&e| topo.dihedral_deg[e] >= 30.0)
            .map(|e| {
                let [a, b] = topo.edges[e].v;
                pos[a as usize].distance(pos[b as usize])
            })
            .sum();
        assert!((2.0..2.4).contains(&run), "{run}");
        // Its 12 creases (6 spokes, 6 around) meet at 7 branch points: 0.31 per branch.
        // At σ = 0.07 that is longer than 4σ: they stay sharp, and the spike with them.
        let kept = smooth(&topo, &pos, 0.07, 30.0);
        assert_eq!(kept.cut_edges, 12);
        assert!(kept.positions[spike].distance(pos[spike]) < 1e-6);
        // At σ = 0.08 it is not, though the run (2.2) is longer than 4σ in all.
        assert_eq!(smooth(&topo, &pos, 0.08, 30.0).cut_edges, 0);
        let s = smooth(&topo, &pos, 0.6, 30.0);
        assert_eq!(s.cut_edges, 0);
        assert!(s.positions[spike].length() < 1.05, "{}", s.positions[spike]);
    }

    #[test]
    fn a_long_crease_with_few_branches_stays_sharp_where_a_network_does_not() {
        // A box 2 × 1 × 3: its 12 edges (24 long) meet at 8 corners, 3 per corner, so at
        // σ = 0.7 (4σ = 2.8) they are cuts; at σ = 0.8 (3.2) they are not.
        let (topo, pos) = prepared(&[cuboid("b", DVec3::ZERO, DVec3::new(2.0, 1.0, 3.0))]);
        assert_eq!(smooth(&topo, &pos, 0.7, 40.0).cut_edges, 12);
        assert_eq!(smooth(&topo, &pos, 0.8, 40.0).cut_edges, 0);
    }
}
