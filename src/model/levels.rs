//! Views at a feature size: the pieces a model needs to be drawn from a copy of itself
//! smoothed at a scale ([`crate::Model::feature_level`] puts them together).
//!
//! In: a view's camera and its [`FeatureSize`]. Out: the scale σ (a feature size in
//! pixels becomes model units at the view's scale, rounded to a step `2^(k/2)`, so nearby
//! views share one surface); the smoothed copies kept for later views ([`Levels`]); and
//! how far a drawing moved between a mesh and its smoothed copy ([`moved_px`]). The
//! smoothed copy has the same connectivity ([`crate::mesh::smooth`]), so the same edge
//! ids, objects and materials, with its own normals, dihedral angles and BVH; every kind
//! is drawn from it alone, its lines against its own faces.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use crate::camera::Camera;
use crate::mesh::adjacency::Topology;
use crate::util::ms;

/// How large the smallest feature a view draws is. Default: [`FeatureSize::Off`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum FeatureSize {
    /// The mesh as it is.
    #[default]
    Off,
    /// In image pixels: the smoothing scale follows the view (σ = pixels ÷ pixels per
    /// unit, rounded to a step of √2).
    Pixels(f32),
    /// In model units: σ itself.
    Units(f32),
}

impl std::str::FromStr for FeatureSize {
    type Err = String;

    /// `3px` (pixels), `0.5` (model units), `0` (off).
    fn from_str(s: &str) -> Result<FeatureSize, String> {
        let (number, pixels) = match s.trim().strip_suffix("px") {
            Some(n) => (n, true),
            None => (s.trim(), false),
        };
        match number.trim().parse::<f32>() {
            Ok(0.0) => Ok(FeatureSize::Off),
            Ok(f) if f > 0.0 && f.is_finite() && pixels => Ok(FeatureSize::Pixels(f)),
            Ok(f) if f > 0.0 && f.is_finite() => Ok(FeatureSize::Units(f)),
            _ => Err(format!(
                "`{s}` is no feature size: a length >= 0 in model units (0.5) or pixels (3px)"
            )),
        }
    }
}

/// Smoothed models kept: a slider or a turntable moves between neighbouring steps.
pub const KEPT_LEVELS: usize = 2;

/// A smoothed copy of a model (`M`) for one scale and crease angle: what views at a
/// feature size are drawn from.
pub struct FeatureLevel<M> {
    /// The scale σ (model units).
    pub sigma: f32,
    /// The crease angle whose creases were kept sharp.
    pub crease_deg: f32,
    /// The smoothed model: the same vertices, triangles, objects and materials, moved.
    pub model: M,
    /// Edges kept sharp.
    pub cut_edges: usize,
}

/// The smoothed copies of a model, most recently used first.
pub(crate) struct Levels<M>(Mutex<Vec<Arc<FeatureLevel<M>>>>);

impl<M> Default for Levels<M> {
    fn default() -> Self {
        Levels(Mutex::new(Vec::new()))
    }
}

impl<M> Levels<M> {
    /// The copy for `sigma` and `crease_deg`, built by `build` where none is kept, and
    /// how long building it took (0 when kept). Keeps the last [`KEPT_LEVELS`].
    pub fn get_or_build(
        &self,
        sigma: f32,
        crease_deg: f32,
        build: impl FnOnce() -> FeatureLevel<M>,
    ) -> (Arc<FeatureLevel<M>>, f64) {
        let mut kept = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = kept
            .iter()
            .position(|l| l.sigma == sigma && l.crease_deg == crease_deg)
        {
            let level = kept.remove(i);
            kept.insert(0, level.clone());
            return (level, 0.0);
        }
        let t = Instant::now();
        let level = Arc::new(build());
        kept.insert(0, level.clone());
        kept.truncate(KEPT_LEVELS);
        (level, ms(t.elapsed()))
    }
}

/// The scale a feature size of `units` (model units) given in pixels is drawn at: the
/// nearest step `2^(k/2)`.
pub fn sigma_step(units: f32) -> f32 {
    ((2.0 * units.log2()).round() / 2.0).exp2()
}

/// Image pixels per model unit at the model's centre (the centred frame's origin), for a
/// model of bounding-box diagonal `diagonal`.
pub fn pixels_per_unit(cam: &Camera, diagonal: f64) -> f32 {
    let near = 1e-6 * diagonal as f32;
    match cam.is_perspective() {
        true => cam.scale / cam.depth(Vec3::ZERO).max(near),
        false => cam.scale,
    }
}

/// How far each vertex's image moves from `before` to `after` (pixels): the largest and
/// the 95th-percentile distance.
pub fn moved_px(cam: &Camera, before: &[Vec3], after: &[Vec3]) -> (f32, f32) {
    let mut moved: Vec<f32> = before
        .par_iter()
        .zip(after)
        .map(|(&p, &q)| {
            let d = cam.project(p).0.distance(cam.project(q).0);
            if d.is_finite() {
                d
            } else {
                0.0
            }
        })
        .collect();
    let max = moved.iter().copied().fold(0.0, f32::max);
    let p95 = match moved.len() {
        0 => 0.0,
        n => {
            *moved
                .select_nth_unstable_by((n - 1) * 95 / 100, f32::total_cmp)
                .1
        }
    };
    (max, p95)
}

/// The median length of the edges of `topo` over `positions`.
pub fn median_edge(topo: &Topology, positions: &[Vec3]) -> f64 {
    let mut lengths: Vec<f32> = topo
        .edges
        .par_iter()
        .map(|e| positions[e.v[0] as usize].distance(positions[e.v[1] as usize]))
        .collect();
    match lengths.len() {
        0 => 0.0,
        n => *lengths.select_nth_unstable_by(n / 2, f32::total_cmp).1 as f64,
    }
}
