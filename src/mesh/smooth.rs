//! A mesh smoothed at a scale: the surface `--feature-size` draws.
//!
//! In: a [`Topology`], its vertex positions, a scale σ (model units) and a crease angle.
//! Out: new positions for the same vertices ([`Smoothed`]), so every table built on the
//! connectivity stays valid. The filter is the non-shrinking Gaussian `x′ = (2G − G²)x`
//! (trimesh2's `smooth_mesh`), `G` one implicit heat step `(M − tL)u = Mx` with
//! `t = σ²/2`: a lumped mass `M` (a third of each face's area per corner) and the cotan
//! Laplacian `L` with negative weights clamped to 0, so the system is an M-matrix, solved
//! by [`heat`](crate::mesh::heat)'s conjugate gradients, the three coordinates at once.
//! On a sphere the filter scales the radius by its analytic gain `2g − g²`,
//! `g = 1/(1 + 2t/R²)`, within 10 % of the shrinkage (a test checks it).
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
use crate::mesh::heat::Laplacian;
use crate::util::union_find::{find, union};

/// A run of creases shorter than this many σ per branch point is no cut (see the module
/// doc).
pub const MIN_CREASE_RUN: f64 = 4.0;

/// The largest cotan weight: a sliver's near-zero angle (about 5.7° for 10) couples its
/// two other corners no more than this, which keeps the system well conditioned.
const MAX_WEIGHT: f64 = 5.0;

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

    let curve = along_cuts(topo, &x, &cuts, &roles);
    let (x, n) = curve.non_shrinking(&x, t);
    steps += n;
    let surface = over_surface(topo, &x, &roles);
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

/// The Laplacian over the vertices that slide along cuts: the cuts' edges, weighted by
/// 1/length, half of each cut's length to each end.
fn along_cuts(topo: &Topology, x: &[DVec3], cuts: &[bool], roles: &[Role]) -> Laplacian {
    let mut mass = vec![0.0; x.len()];
    let edges: Vec<([u32; 2], f64)> = topo
        .edges
        .iter()
        .zip(cuts)
        .filter(|c| *c.1)
        .map(|(e, _)| {
            let len = x[e.v[0] as usize].distance(x[e.v[1] as usize]);
            for v in e.v {
                mass[v as usize] += 0.5 * len;
            }
            (e.v, weight(1.0 / len))
        })
        .collect();
    Laplacian::new(|v| roles[v as usize] == Role::Curve, &edges, &mass)
}

/// The Laplacian over the surface's vertices: cotan weights (each face's clamped to 0
/// below and to [`MAX_WEIGHT`] above) across every edge, a third of each face's area to
/// each corner.
fn over_surface(topo: &Topology, x: &[DVec3], roles: &[Role]) -> Laplacian {
    // Per face: the weight across each of its edges (`face_edges` order: corners k and
    // k + 1, the angle at k + 2), and a third of its area.
    let faces: Vec<([f64; 3], f64)> = topo
        .triangles
        .par_iter()
        .map(|t| {
            let p = t.map(|v| x[v as usize]);
            let area2 = (p[1] - p[0]).cross(p[2] - p[0]).length();
            let w = std::array::from_fn(|k| {
                let (a, b, o) = (k, (k + 1) % 3, (k + 2) % 3);
                let cot = (p[a] - p[o]).dot(p[b] - p[o]) / area2;
                weight(0.5 * cot).min(MAX_WEIGHT)
            });
            (w, area2 / 6.0)
        })
        .collect();
    let mut weights = vec![0.0; topo.edges.len()];
    let mut mass = vec![0.0; x.len()];
    for ((t, edges), (w, third)) in topo.triangles.iter().zip(&topo.face_edges).zip(&faces) {
        for k in 0..3 {
            weights[edges[k] as usize] += w[k];
            mass[t[k] as usize] += third;
        }
    }
    let edges: Vec<([u32; 2], f64)> = topo
        .edges
        .iter()
        .zip(weights)
        .map(|(e, w)| (e.v, w))
        .collect();
    Laplacian::new(|v| roles[v as usize] == Role::Surface, &edges, &mass)
}

/// An edge weight made safe: finite and not negative.
fn weight(w: f64) -> f64 {
    if w.is_finite() {
        w.max(0.0)
    } else {
        0.0
    }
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
    fn a_sphere_shrinks_by_the_filters_analytic_gain() {
        // On a sphere of radius R the position is a first spherical harmonic:
        // Δx = −(2/R²)x, so one heat step of t scales it by g = 1/(1 + 2t/R²) and the
        // filter by 2g − g². At σ = 0.5 (t = 0.125) on the unit sphere: g = 0.8 and the
        // radius becomes 0.96; a mass twice too large would give 0.988.
        let (topo, pos) = prepared(&[uv_sphere("s", DVec3::ZERO, 1.0, 96, 48)]);
        let s = smooth(&topo, &pos, 0.5, 90.0);
        let mean = s.positions.iter().map(|p| p.length()).sum::<f32>() / pos.len() as f32;
        let g = 1.0 / (1.0 + 2.0 * 0.125);
        let expected = 2.0 * g - g * g;
        assert!(
            (mean - expected).abs() < 0.1 * (1.0 - expected),
            "radius {mean}, the filter's gain {expected}"
        );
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
