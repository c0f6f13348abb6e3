//! How well the crease angle matches the lines a model's authors drew (LDraw's type 2
//! edge lines): the mesh edges they lie on, those a view draws at the chosen angle
//! (creases, and the boundary and non-manifold edges every view draws), and the crease
//! angle that draws the authors' lines best: a crease-angle suggestion made for LEGO.

use serde::Serialize;

use crate::mesh::adjacency::EdgeTopology;
use crate::model::Model;

/// The authors' lines against the mesh's edges.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct AuthoredCoverage {
    /// The authors' lines between welded corners (distinct).
    pub lines: usize,
    /// Of those, the lines along one mesh edge.
    pub along_edges: usize,
    /// Of those, the ones drawn at the chosen crease angle (creases, boundaries,
    /// non-manifold and inconsistent edges).
    pub covered: usize,
    /// Creases at the chosen angle that are no authored line.
    pub extra_creases: usize,
    /// The crease angle (whole degrees) whose creases match the authors' lines best (the
    /// most F1 score of covered lines against extra creases; the smallest angle of
    /// equals).
    pub best_angle_deg: f32,
    /// The authors' lines drawn at that angle.
    pub best_covered: usize,
    /// The creases at that angle that are no authored line.
    pub best_extra_creases: usize,
}

impl AuthoredCoverage {
    /// The coverage of `model`'s authored lines at `crease_deg`; `None` where the model
    /// has none.
    pub fn new(model: &Model, crease_deg: f32) -> Option<AuthoredCoverage> {
        let lines = model.mesh.authored.len();
        if lines == 0 {
            return None;
        }
        let topo = &model.topology;
        // Per whole degree: manifold edges authored or not; and the other edges, drawn
        // at any angle.
        let (mut authored, mut other) = (vec![0usize; 182], vec![0usize; 182]);
        let mut always_authored = 0;
        let mut is_authored = vec![false; topo.edges.len()];
        for &e in &model.authored_edges {
            is_authored[e as usize] = true;
        }
        for (e, edge) in topo.edges.iter().enumerate() {
            let bin = (topo.dihedral_deg[e].floor().max(0.0) as usize).min(180);
            match (edge.topology, is_authored[e]) {
                (EdgeTopology::Manifold, true) => authored[bin] += 1,
                (EdgeTopology::Manifold, false) => other[bin] += 1,
                (_, true) => always_authored += 1,
                (_, false) => {}
            }
        }
        // At angle a (a whole degree), the creases are the bins from a up.
        let at = |a: usize| {
            let covered = always_authored + authored[a..].iter().sum::<usize>();
            (covered, other[a..].iter().sum::<usize>())
        };
        let along = model.authored_edges.len();
        let score = |a: usize| {
            let (tp, fp) = at(a);
            let fn_ = along - tp;
            2.0 * tp as f64 / (2 * tp + fp + fn_).max(1) as f64
        };
        let best = (1..=180)
            .max_by(|&a, &b| score(a).total_cmp(&score(b)).then(b.cmp(&a)))
            .unwrap_or(1);
        let chosen = (crease_deg.ceil().max(0.0) as usize).min(181);
        let (covered, extra) = at(chosen);
        let (best_covered, best_extra) = at(best);
        Some(AuthoredCoverage {
            lines,
            along_edges: along,
            covered,
            extra_creases: extra,
            best_angle_deg: best as f32,
            best_covered,
            best_extra_creases: best_extra,
        })
    }
}
