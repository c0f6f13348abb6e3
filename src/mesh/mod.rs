//! **Once per mesh**: everything before the first view.
//!
//! In: a file (OBJ, STL, PLY, glTF) or a triangle soup. Out: the prepared arrays every
//! view reads — a centred [`WeldedMesh`](weld::WeldedMesh), its edge table with repaired
//! winding ([`Topology`](adjacency::Topology)), a BVH with the exact ray–triangle test
//! ([`MeshBvh`](bvh::MeshBvh)) and the segments where triangles pass through each other
//! ([`intersect`]). The stages run in this order:
//!
//! 1. [`load`]: the file → a [`Mesh`](load::Mesh) (`f64`, objects and materials kept,
//!    zero-area triangles dropped), parsed in parallel chunks of lines;
//! 2. [`weld`]: vertices within a tolerance merged across submeshes with a spatial hash;
//! 3. [`adjacency`]: half-edges sorted by vertex pair → edges, winding repaired per
//!    component, closed components turned outward, dihedral angles;
//! 4. [`bvh`]: obvhs' BVH over the welded triangles (built beside the edge table);
//! 5. [`intersect`]: the BVH walked against itself for the intersection lines (once per
//!    model, when a view first asks).
//!
//! [`smooth`] makes the smoothed copy `--feature-size` draws (its solver in [`heat`]),
//! [`curvature`] the per-vertex curvatures suggestive contours need.
//!
//! [`shapes`] generates meshes with known answers for tests, benchmarks and `assets/`.
//! Nothing here knows of cameras or views.

pub mod adjacency;
pub mod bvh;
pub mod coplanar;
pub mod curvature;
pub mod heat;
pub mod intersect;
pub mod load;
pub mod shapes;
pub mod smooth;
pub mod weld;
