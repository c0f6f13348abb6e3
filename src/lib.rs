//! # linework
//!
//! Exact vector line drawings — silhouettes, creases and open boundaries, with hidden
//! lines removed or dashed — of triangle meshes as people really have them: CAD exports,
//! LEGO/LDraw models and scans, made of many submeshes whose vertices are duplicated at
//! the seams, with flipped faces and non-manifold edges.
//!
//! Everything is decided analytically in mesh space, per view; nothing is detected in
//! pixels. The pipeline, one module per stage:
//!
//! 1. [`load`]: the OBJ, STL, PLY or glTF file → a [`Mesh`] triangle soup (`f64`, objects and materials
//!    kept, zero-area triangles dropped), parsed in parallel chunks of lines.
//! 2. [`weld`]: vertices within a tolerance (default 1e-5 of the bounding-box diagonal)
//!    are merged across submeshes with a spatial hash → a centred [`WeldedMesh`].
//! 3. [`adjacency`]: half-edges sorted by vertex pair → the edge table, winding repaired
//!    per component, closed components turned outward, dihedral angles → [`Topology`].
//!    A BVH (obvhs) over all triangles is built alongside; together they form a [`Model`],
//!    built once and drawn from any number of views.
//! 4. [`classify`]: per view, front/back faces and the feature edges: silhouette, boundary,
//!    crease (dihedral angle ≥ 40° by default).
//! 5. [`visibility`]: each feature edge is split where its image crosses a silhouette or
//!    boundary edge and where it pierces a triangle (kept per edge in the model, for
//!    every later view); one BVH ray per piece decides it — unless an [`occlusion`]
//!    buffer, built per view where there are many candidate edges, proves the piece or
//!    the whole edge hidden without one (the same answer, sooner). Intersection lines
//!    ([`intersect`]) are found once per model; a view drawn alone
//!    ([`Model::draw_single_view`]) finds only those its occlusion buffer does not prove
//!    hidden.
//! 6. [`chain`]: pieces of the same kind and visibility join into long polylines → a
//!    [`Drawing`].
//! 7. [`output`]: the drawing as layered SVG or JSON; `render` (feature `gpu`) draws it
//!    over a GPU Gooch tone fill as PNG.
//!
//! [`inspect`] reports a mesh's welding, topology and crease angles, reusing stages 1–5.
//! `view` (feature `viewer`) is the interactive window: `render`'s frames with the lines of
//! stages 4–6 recomputed on a worker thread as the camera moves.
//!
//! ```no_run
//! use linework::{CameraOptions, LineOptions, Model, WeldOptions, ViewPreset};
//! let model = Model::open("part.obj".as_ref(), &WeldOptions::default())?;
//! let camera = CameraOptions { view: ViewPreset::Front, ..Default::default() };
//! let drawing = model.draw(&camera, &LineOptions::default())?;
//! let svg = linework::output::to_svg(&drawing, &Default::default());
//! # Ok::<(), linework::Error>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

// The stages in the order the data flows: each module imports only from those above it
// (`tests/architecture.rs` checks it).
pub mod camera;
pub mod drawing;
pub mod error;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod inspect;
pub mod lines;
pub mod mesh;
pub mod model;
pub mod output;
pub mod util;
#[cfg(feature = "viewer")]
pub mod view;

pub use camera::{Camera, CameraOptions, Fit, PointBounds, Projection, ViewPreset};
pub use drawing::{CameraInfo, Drawing, HiddenLines, KindSet, LineKind, Polyline, Stats, Timings};
pub use error::{Error, Result};
pub use lines::classify::BorderBy;
pub use lines::contour::Contours;
pub use lines::visibility::Occlusion;
pub use mesh::adjacency::{Topology, NO_FACE};
pub use mesh::load::{load_mesh, load_obj, Mesh};
pub use mesh::weld::{WeldOptions, WeldedMesh};
pub use model::{LineOptions, Model};
pub use output::SvgOptions;

// The modules' paths before they moved into the stage folders, for code written against
// them.
#[doc(hidden)]
#[cfg(feature = "gpu")]
pub use gpu as render;
#[doc(hidden)]
pub use lines::{chain, classify, contour, occlusion, visibility};
#[doc(hidden)]
pub use mesh::{adjacency, bvh, intersect, load, shapes, weld};
#[doc(hidden)]
pub use output::{page, pdf, sheet};
#[doc(hidden)]
pub use util::csr;
