//! The one output-agnostic result: a [`Drawing`] of polylines. SVG, JSON and (later) the
//! raster outputs all consume it; none recomputes geometry.

use serde::Serialize;

use crate::camera::{Camera, Projection, Unit};
use crate::classify::LineKind;
use crate::weld::WeldedMesh;

/// A chained feature line.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Polyline {
    /// What kind of line it is.
    pub kind: LineKind,
    /// Seen from the eye.
    pub visible: bool,
    /// The last point joins the first (which is not repeated).
    pub closed: bool,
    /// Image points: SVG user units, y down.
    pub points: Vec<[f32; 2]>,
    /// The same vertices in the mesh file's own coordinates.
    pub points3d: Vec<[f64; 3]>,
    /// The object (part) it lies on, when lines are grouped by object
    /// ([`crate::LineOptions::group_by_object`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
}

/// The camera as reported in outputs, in the file's coordinates.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CameraInfo {
    /// `"orthographic"` or `"perspective"`.
    pub projection: &'static str,
    /// Eye point (orthographic: a point on the view axis outside the model).
    pub eye: [f64; 3],
    /// Point looked at.
    pub target: [f64; 3],
    /// Up vector as given.
    pub up: [f64; 3],
    /// Vertical field of view (perspective only).
    pub fov_deg: Option<f64>,
    /// Drawing units per model unit (orthographic only).
    pub scale: Option<f64>,
}

impl CameraInfo {
    /// Describes `camera` (centred frame of `mesh`) in file coordinates.
    pub fn new(camera: &Camera, mesh: &WeldedMesh) -> CameraInfo {
        let round = |v: glam::DVec3| v.to_array().map(|x| (x * 1e6).round() / 1e6);
        CameraInfo {
            projection: match camera.projection {
                Projection::Orthographic => "orthographic",
                Projection::Perspective { .. } => "perspective",
            },
            eye: round(mesh.to_file_coords(camera.eye)),
            target: round(mesh.to_file_coords(camera.target)),
            up: round(camera.up.as_dvec3()),
            fov_deg: match camera.projection {
                Projection::Orthographic => None,
                Projection::Perspective { fov_deg } => Some(fov_deg as f64),
            },
            scale: match camera.projection {
                // To f32's precision: the camera's scale is an f32.
                Projection::Orthographic => {
                    let s = camera.scale as f64 / camera.unit.px();
                    let m = 10f64.powi(6 - s.log10().floor() as i32);
                    Some((s * m).round() / m)
                }
                Projection::Perspective { .. } => None,
            },
        }
    }
}

/// Per-stage wall-clock times in milliseconds.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Timings {
    /// Reading and parsing the OBJ.
    pub load: f64,
    /// Welding.
    pub weld: f64,
    /// Edge table, winding repair, dihedral angles.
    pub adjacency: f64,
    /// BVH build.
    pub bvh: f64,
    /// Finding the intersection lines (once per model, on the first view that draws
    /// them; 0 when none asks).
    pub intersections: f64,
    /// Facing and edge classification.
    pub classify: f64,
    /// Splitting and ray tests.
    pub visibility: f64,
    /// Chaining.
    pub chain: f64,
    /// Writing the output.
    pub write: f64,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Counts describing the mesh and the work done for a drawing.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Stats {
    /// Vertices as stored in the file.
    pub input_vertices: usize,
    /// Vertices after welding.
    pub welded_vertices: usize,
    /// Triangles drawn from (after dropping degenerate ones).
    pub triangles: usize,
    /// Triangles dropped: zero area as stored, collapsed by welding, or copies of another.
    pub degenerate_triangles: usize,
    /// Edges of the welded mesh.
    pub edges: usize,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Edges with more than two faces (or two with inconsistent winding).
    pub nonmanifold_edges: usize,
    /// Triangles whose winding was repaired.
    pub reoriented_triangles: usize,
    /// Feature edges in this view (before visibility).
    pub candidate_edges: usize,
    /// Occlusion rays cast.
    pub rays: usize,
    /// Edges and pieces proven hidden by the occlusion buffer, without a ray.
    pub proven_hidden: usize,
    /// Pieces known hidden without a ray: they start where the edge crosses a contour
    /// in front into the side of the face beside it, or end where it crosses out of it.
    pub entered_hidden: usize,
    /// Pieces that took the answer of a piece they meet at a vertex where nothing
    /// changes, without a ray of their own.
    pub shared_rays: usize,
    /// With [`LineOptions::check_shortcuts`](crate::LineOptions): pieces whose shortcut
    /// answer differs from their own ray where their own count is clear-cut (0 when
    /// all is well, and always 0 without checking; not written to JSON then).
    #[serde(skip_serializing_if = "is_zero")]
    pub shortcut_disagreements: usize,
    /// Per-stage times.
    pub timings_ms: Timings,
}

/// A line drawing of one view.
#[derive(Clone, Debug, Serialize)]
pub struct Drawing {
    /// Image width in pixels (SVG user units).
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The unit the drawing is written in; its points stay in pixels (1/96 in).
    pub unit: Unit,
    /// The exact drawing size in `unit` (`width` × `height` px, or a sheet of paper).
    pub size: [f64; 2],
    /// The camera.
    pub camera: CameraInfo,
    /// The lines: visible ones, and hidden ones when they were asked for.
    pub polylines: Vec<Polyline>,
    /// Counts and timings.
    pub stats: Stats,
}

impl Drawing {
    /// Total image length of the polylines of `kind` with visibility `visible`.
    pub fn length(&self, kind: Option<LineKind>, visible: bool) -> f32 {
        self.polylines
            .iter()
            .filter(|p| p.visible == visible && kind.is_none_or(|k| p.kind == k))
            .map(|p| crate::chain::image_length(&p.points, p.closed))
            .sum()
    }
}
