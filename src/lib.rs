//! # linework
//!
//! Exact vector line drawings — silhouettes, creases and open boundaries, with hidden
//! lines removed or dashed — of triangle meshes as people really have them: CAD exports,
//! LEGO/LDraw models and scans, made of many submeshes whose vertices are duplicated at
//! the seams, with flipped faces and non-manifold edges.
//!
//! Everything is decided analytically in mesh space, per view; nothing is detected in
//! pixels. The folders are the pipeline, in the order the data flows (each module imports
//! only from those before it):
//!
//! * [`mesh`] — **once per mesh**: [`load`](mesh::load) the OBJ, STL, PLY or glTF file
//!   into a [`Mesh`] triangle soup; [`weld`](mesh::weld) vertices within a tolerance
//!   (default 1e-5 of the bounding-box diagonal) across submeshes with a spatial hash into
//!   a centred [`WeldedMesh`]; build the edge table with repaired winding and dihedral
//!   angles ([`adjacency`](mesh::adjacency) → [`Topology`]) and, alongside, the BVH with
//!   the exact ray–triangle test ([`bvh`](mesh::bvh)); find the lines where triangles
//!   pass through each other ([`intersect`](mesh::intersect), once per model).
//! * [`model`] — the one place where the stages meet: a [`Model`] holds what `mesh`
//!   prepared, built once and drawn from any number of views.
//! * [`camera`] — a view: the eye, the projection and the image, fitted to the mesh.
//! * [`lines`] — **per view**: [`classify`](lines::classify) front and back faces and
//!   the feature edges (silhouette, boundary, crease ≥ 40° by default, border); the smooth
//!   [`contour`](lines::contour) across faces where asked; [`visibility`](lines::visibility):
//!   every candidate split where its image crosses a contour in front of it and where it
//!   pierces a triangle, then one BVH ray per piece — or sooner, and with the same answer,
//!   an [`occlusion`](lines::occlusion) buffer or a shortcut that carries an answer or a
//!   count from piece to piece; [`chain`](lines::chain) the pieces into long polylines.
//! * [`drawing`] — the one output-agnostic result: a [`Drawing`] of polylines with its
//!   kinds, camera and counts.
//! * [`output`] — the drawing as layered SVG, JSON or PDF at true scale, and sheets of
//!   standard views; `gpu` (feature `gpu`) draws it over a GPU Gooch tone fill as PNG.
//! * [`inspect`] reports a mesh's welding, topology and crease angles; `view` (feature
//!   `viewer`) is the interactive window: `gpu`'s frames with the lines recomputed on a
//!   worker thread as the camera moves.
//!
//! A view drawn alone ([`Model::draw_single_view`]) finds only the intersection lines its
//! occlusion buffer does not prove hidden.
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
// The crate docs link to each stage by its folder path (`mesh::load`) on purpose: the
// root's hidden re-exports of the old flat paths also resolve, and they are to go.
#![allow(rustdoc::redundant_explicit_links)]

// The stages in the order the data flows: each module imports only from those above it
// (`tests/architecture.rs` checks it).
pub mod camera;
pub mod drawing;
pub mod error;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod inspect;
pub mod instructions;
pub mod lines;
pub mod mesh;
pub mod model;
pub mod output;
pub mod util;
#[cfg(feature = "viewer")]
pub mod view;

pub use camera::{Camera, CameraOptions, Fit, PointBounds, Projection, ViewPreset};
pub use drawing::{
    CameraInfo, Drawing, HiddenLines, KindSet, LineKind, Polyline, RayCauses, Stats, Timings,
};
pub use error::{Error, Result};
pub use lines::classify::BorderBy;
pub use lines::contour::Contours;
pub use lines::visibility::Occlusion;
pub use mesh::adjacency::{Topology, NO_FACE};
pub use mesh::load::{load_mesh, load_obj, LoadOptions, Mesh, MeshArrays};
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
pub use mesh::{adjacency, bvh, coplanar, intersect, load, shapes, weld};
#[doc(hidden)]
pub use output::{page, pdf, sheet};
#[doc(hidden)]
pub use util::csr;
