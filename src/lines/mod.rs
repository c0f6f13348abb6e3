//! **Per view**: the line stages, analytically in mesh space.
//!
//! In: the prepared arrays of [`crate::mesh`] and a [`Camera`](crate::Camera). Out: the
//! view's polylines ([`Polyline`](crate::Polyline)), each of one kind and one visibility.
//! The stages run in this order:
//!
//! 1. [`classify`]: front and back faces, and the feature edges of this view
//!    (silhouette, boundary, crease, border); for a view of some objects only,
//!    [`subset`] cuts them down to the faces in play;
//! 2. [`contour`]: the smooth contour across faces, where it is asked for;
//! 3. [`visibility`]: every candidate line split where its visibility can change, then
//!    decided by BVH rays — or sooner by the [`occlusion`] buffer and the shortcuts that
//!    carry answers and counts from piece to piece;
//! 4. [`chain`]: pieces of one kind and visibility joined into long polylines; at a
//!    feature size, [`specks`] then leaves out the tiny loops that stand alone.
//!
//! The candidates of a view (mesh edges, intersection segments, smooth contour segments)
//! share one id space ([`ids`]); what a view asks of the mesh about them (rays, where an
//! edge pierces a triangle) goes through a [`Scene`](scene::Scene) of plain arrays, so no
//! stage here needs the [`Model`](crate::Model) that hands them out.

pub mod chain;
pub mod classify;
pub mod contour;
pub mod ids;
pub mod occlusion;
pub mod scene;
pub mod specks;
pub mod subset;
pub mod suggestive;
pub mod visibility;
