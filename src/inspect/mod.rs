//! Mesh inspection: welding, topology and crease angles of a mesh before drawing it —
//! "which crease angle?" and "why are there lines all over my smooth surface?".
//!
//! A loaded [`Mesh`](crate::mesh::load::Mesh) and the [`Model`](crate::model::Model)
//! prepared from it come in; a [`Report`] goes out — as JSON, as text
//! ([`Report::to_text`]) — and, for a view, a picture ([`picture_svg`]). It runs after
//! the pipeline rather than as a stage of it, reusing stages 1–5:
//!
//! - `report`: [`Report::new`] reads the load, weld and adjacency stages' outputs;
//! - `histogram`: the dihedral-angle histogram and the crease angle it suggests;
//! - `authored`: how the creases cover the lines a model's authors drew (LDraw), and the
//!   crease angle that matches them best;
//! - `noise`: the median edge and the normals' angular noise, and the feature size that
//!   draws the mesh clean;
//! - `text`: the report as readable text;
//! - `picture`: every visible edge coloured by its dihedral angle, over a legend,
//!   reusing the classify and visibility stages.

mod authored;
mod histogram;
mod noise;
mod picture;
mod report;
mod text;

pub use authored::AuthoredCoverage;
pub use histogram::{
    count_creases, dihedral_histogram, suggest_crease_angle, MIN_CREASE_DEG, MIN_CREASE_FRACTION,
    MIN_PEAK_RATIO, MIN_VALLEY_DEG, VALLEY_FRACTION,
};
pub use noise::{Noise, CLEAN_NOISE_FRACTION, MIN_SUGGESTED_PX, TARGET_NOISE_DEG};
pub use picture::{angle_color, picture_svg, BOUNDARY_COLOR, NONMANIFOLD_COLOR, PANEL_HEIGHT};
pub use report::{
    Bounds, Components, CreaseCounts, Edges, LineCounts, ObjectInfo, Report, Vertices,
    REPORTED_ANGLES,
};
