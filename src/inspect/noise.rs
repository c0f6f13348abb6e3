//! How noisy a mesh is, and the feature size that would draw it clean.
//!
//! In: a prepared [`Model`] and the camera of the report's view. Out: a [`Noise`]: the
//! median edge length `h`, in model units and in pixels; the normals' angular noise,
//! the median dihedral angle that smoothing at one edge (σ = `h`) takes away (bending
//! that a smooth surface keeps and scan noise loses); and the feature size that brings
//! that noise under [`TARGET_NOISE_DEG`]. Smoothing at σ shrinks white noise's slopes by
//! about `(h/σ)²`, so σ = `h·√(noise/target)`, at least one edge, and at least
//! [`MIN_SUGGESTED_PX`] in the image. A mesh whose noise is under [`CLEAN_NOISE_FRACTION`]
//! of its bending (a CAD part, a clean subdivision surface) gets no suggestion. With a
//! feature size asked for, what drawing the view at it does ([`FeatureStats`]).

use serde::Serialize;

use crate::camera::Camera;
use crate::drawing::FeatureStats;
use crate::mesh::adjacency::{EdgeTopology, Topology};
use crate::mesh::smooth::smooth;
use crate::model::{FeatureSize, LineOptions, Model};

/// The angular noise a suggested feature size leaves (degrees).
pub const TARGET_NOISE_DEG: f64 = 1.0;

/// Below this share of the median dihedral angle, a mesh's noise is no noise and no
/// feature size is suggested.
pub const CLEAN_NOISE_FRACTION: f64 = 0.05;

/// No feature size under this is suggested (pixels): finer specks are below what a
/// drawing shows apart anyway.
pub const MIN_SUGGESTED_PX: f64 = 3.0;

/// A mesh's noise and the feature size suggested for it.
#[derive(Clone, Debug, Serialize)]
pub struct Noise {
    /// The median edge length (model units).
    pub median_edge: f64,
    /// The same in pixels, in the report's view.
    pub median_edge_px: f64,
    /// The median dihedral angle (degrees) of the interior edges.
    pub median_dihedral_deg: f64,
    /// The part of it one edge of smoothing takes away (degrees).
    pub noise_deg: f64,
    /// The feature size suggested, in pixels of the report's view (`None` for a clean
    /// mesh).
    pub suggested_px: Option<f64>,
    /// The same in model units.
    pub suggested: Option<f64>,
    /// With `--feature-size`: the report's view drawn at it.
    pub drawn: Option<FeatureStats>,
}

impl Noise {
    /// Measures `model`'s noise for the view from `cam`; `size`, where given, is drawn.
    pub fn new(model: &Model, cam: &Camera, crease_deg: f32, size: FeatureSize) -> Noise {
        let topo = &model.topology;
        let positions = &model.mesh.positions;
        let h = median(
            topo.edges
                .iter()
                .map(|e| positions[e.v[0] as usize].distance(positions[e.v[1] as usize]) as f64),
        );
        let per_unit = cam.scale as f64 * model_scale(model, cam);
        let before = median_dihedral(topo);
        let smoothed = smooth(topo, positions, h as f32, crease_deg);
        let after = median_dihedral(&topo.moved(&smoothed.positions));
        let noise = (before - after).max(0.0);
        let noisy = noise > CLEAN_NOISE_FRACTION * before;
        let suggested = noisy.then(|| {
            let sigma = h * (noise / TARGET_NOISE_DEG).sqrt().max(1.0);
            sigma.max(MIN_SUGGESTED_PX / per_unit)
        });
        let drawn = (size != FeatureSize::Off).then(|| {
            let lines = LineOptions {
                feature_size: size,
                crease_angle_deg: crease_deg,
                ..Default::default()
            };
            model.draw_with(cam, &lines).stats.feature_size
        });
        Noise {
            median_edge: h,
            median_edge_px: h * per_unit,
            median_dihedral_deg: before,
            noise_deg: noise,
            suggested_px: suggested.map(|s| s * per_unit),
            suggested,
            drawn: drawn.flatten(),
        }
    }
}

/// For a perspective view, 1 / the depth of the model's centre; 1 otherwise.
fn model_scale(model: &Model, cam: &Camera) -> f64 {
    match cam.is_perspective() {
        true => 1.0 / (cam.depth(glam::Vec3::ZERO) as f64).max(1e-6 * model.mesh.diagonal),
        false => 1.0,
    }
}

/// The median dihedral angle of the manifold edges (degrees).
fn median_dihedral(topo: &Topology) -> f64 {
    median(
        topo.edges
            .iter()
            .zip(&topo.dihedral_deg)
            .filter(|(e, _)| e.topology == EdgeTopology::Manifold)
            .map(|(_, &a)| a as f64),
    )
}

fn median(values: impl Iterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The noise as the text report's lines.
pub(super) fn write_text(n: &Noise, s: &mut String) {
    use std::fmt::Write;
    let _ = writeln!(s, "\nNoise (for --feature-size)");
    let _ = writeln!(
        s,
        "  median edge    {:.6} ({:.2} px in this view)",
        n.median_edge, n.median_edge_px
    );
    let _ = writeln!(
        s,
        "  normals        median dihedral {:.2}°, {:.2}° of it noise (gone at one edge of smoothing)",
        n.median_dihedral_deg, n.noise_deg
    );
    let _ = match (n.suggested_px, n.suggested) {
        (Some(px), Some(units)) => writeln!(
            s,
            "  suggested      --feature-size {px:.1}px (σ {units:.6})"
        ),
        _ => writeln!(
            s,
            "  suggested      none: the mesh is clean (noise under {} % of the bending)",
            100.0 * CLEAN_NOISE_FRACTION
        ),
    };
    if let Some(f) = &n.drawn {
        let _ = writeln!(
            s,
            "  drawn at       σ {:.6}: {} edges kept sharp, the drawing moved {:.2} px at most, {:.2} px at the 95th percentile, built in {:.0} ms",
            f.sigma, f.cut_edges, f.moved_max_px, f.moved_p95_px, f.build_ms
        );
    }
}
