//! The one output-agnostic result: a [`Drawing`] of polylines. SVG, JSON and (later) the
//! raster outputs all consume it; none recomputes geometry.

use serde::Serialize;

use glam::Vec2;

use crate::camera::{Camera, Projection, Unit};
use crate::mesh::weld::WeldedMesh;

/// The kind of a feature line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LineKind {
    /// Between a front-facing and a back-facing face: the outline.
    Silhouette,
    /// Open border of a surface, or a non-manifold edge.
    Boundary,
    /// A sharp edge: the dihedral angle is at least the crease angle.
    Crease,
    /// Between faces of different objects (or materials): each part's outline in an
    /// assembly, even where the surface is flat. Off by default.
    Border,
    /// Where two triangles of the mesh pass through each other (of two objects, or of one
    /// object with itself): computed once per model.
    Intersection,
    /// An edge the model's authors drew by hand (LDraw's type 2 lines) that is no line of
    /// another kind drawn. Off by default.
    Authored,
    /// A suggestive contour (DeCarlo et al. 2003): where the surface, seen from the eye,
    /// is about to fold away (the radial curvature is zero and growing toward the eye),
    /// the contours of nearby views; the shape cues of organic surfaces. Off by default.
    Suggestive,
}

impl LineKind {
    /// Whether a drawing writes this kind's layer even when it has no line of it (every
    /// kind but [`LineKind::Authored`] and [`LineKind::Suggestive`], so that drawings
    /// without such lines stay as they were).
    pub fn always_layered(self) -> bool {
        !matches!(self, LineKind::Authored | LineKind::Suggestive)
    }

    /// All kinds, in priority order (an edge that is several is reported as the first).
    pub const ALL: [LineKind; 7] = [
        LineKind::Silhouette,
        LineKind::Boundary,
        LineKind::Crease,
        LineKind::Border,
        LineKind::Intersection,
        LineKind::Authored,
        LineKind::Suggestive,
    ];

    /// The order layers are drawn in: thin lines first, the outline on top. (The
    /// `authored` and `suggestive` layers are written only where a drawing has such lines.)
    pub const DRAW_ORDER: [LineKind; 7] = [
        LineKind::Authored,
        LineKind::Suggestive,
        LineKind::Border,
        LineKind::Crease,
        LineKind::Intersection,
        LineKind::Boundary,
        LineKind::Silhouette,
    ];

    /// Lower-case name, as in the SVG ids and the JSON.
    pub fn name(self) -> &'static str {
        match self {
            LineKind::Silhouette => "silhouette",
            LineKind::Boundary => "boundary",
            LineKind::Crease => "crease",
            LineKind::Border => "border",
            LineKind::Intersection => "intersection",
            LineKind::Authored => "authored",
            LineKind::Suggestive => "suggestive",
        }
    }

    /// Parses a lower-case name.
    pub fn from_name(s: &str) -> Option<LineKind> {
        LineKind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// A set of line kinds. Default: all but [`LineKind::Border`], [`LineKind::Authored`] and
/// [`LineKind::Suggestive`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KindSet(u8);

impl KindSet {
    /// Every kind.
    pub const ALL: KindSet = KindSet(0b1111111);
    /// No kind.
    pub const NONE: KindSet = KindSet(0);

    /// The kinds named in `names` (`silhouette`, `crease`, …); an error names an unknown
    /// one, or says none was given.
    pub fn parse<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<KindSet, String> {
        let mut set = KindSet::NONE;
        for name in names.into_iter().map(str::trim).filter(|n| !n.is_empty()) {
            let k = LineKind::from_name(name).ok_or_else(|| {
                format!(
                    "unknown kind `{name}` (silhouette, crease, boundary, intersection, border, authored, suggestive)"
                )
            })?;
            set = set.with(k);
        }
        if set == KindSet::NONE {
            return Err("no kinds given".into());
        }
        Ok(set)
    }

    /// Whether `k` is in the set.
    pub fn contains(self, k: LineKind) -> bool {
        self.0 & (1 << k as u8) != 0
    }

    /// The set with `k` added.
    pub fn with(self, k: LineKind) -> KindSet {
        KindSet(self.0 | (1 << k as u8))
    }

    /// The set with `k` added if it was not in it, removed if it was.
    pub fn toggled(self, k: LineKind) -> KindSet {
        KindSet(self.0 ^ (1 << k as u8))
    }
}

impl Default for KindSet {
    fn default() -> Self {
        KindSet::ALL
            .toggled(LineKind::Border)
            .toggled(LineKind::Authored)
            .toggled(LineKind::Suggestive)
    }
}

/// How hidden lines are handled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum HiddenLines {
    /// Left out (the default).
    #[default]
    Hide,
    /// Drawn dashed, black.
    Dashed,
    /// Drawn solid, grey.
    Show,
}

/// The most hidden-line levels a drawing may ask for
/// ([`LineOptions::hidden_levels`](crate::LineOptions)).
pub const MAX_HIDDEN_LEVELS: u32 = 9;

/// The layers of the hidden lines, in drawing order (the deepest first, so that
/// shallower ones lie on top): without levels, `hidden` with every hidden polyline
/// (`None`); with `levels` N, `hidden-N` … `hidden-1`, each with the polylines of that
/// level.
pub fn hidden_layers(levels: u32) -> Vec<(&'static str, Option<u32>)> {
    const NAMES: [&str; MAX_HIDDEN_LEVELS as usize] = [
        "hidden-1", "hidden-2", "hidden-3", "hidden-4", "hidden-5", "hidden-6", "hidden-7",
        "hidden-8", "hidden-9",
    ];
    match levels.min(MAX_HIDDEN_LEVELS) {
        0 => vec![("hidden", None)],
        n => (1..=n)
            .rev()
            .map(|k| (NAMES[k as usize - 1], Some(k)))
            .collect(),
    }
}

/// A chained feature line.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Polyline {
    /// What kind of line it is.
    pub kind: LineKind,
    /// Seen from the eye.
    pub visible: bool,
    /// For a hidden polyline of a drawing with hidden-line levels: how many front-facing
    /// surfaces lie in front of it (1 …; Appel's quantitative invisibility).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub qi: Option<u32>,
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

/// A view drawn at a feature size ([`LineOptions::feature_size`](crate::LineOptions)):
/// the smoothed surface it was drawn from, and how far that lies from the mesh.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct FeatureStats {
    /// The feature size asked for, in model units (pixels converted at the view's scale).
    pub size: f32,
    /// The scale σ of the smoothed surface drawn, in model units: the feature size, or
    /// for one given in pixels the nearest of the steps `2^(k/2)` (so nearby views share
    /// one surface).
    pub sigma: f32,
    /// The largest distance, in pixels, between a vertex's projection on the mesh and on
    /// the smoothed surface: how far the drawing moved.
    pub moved_max_px: f32,
    /// The 95th percentile of the same distances.
    pub moved_p95_px: f32,
    /// Edges kept sharp (creases on long runs, boundaries: see [`crate::mesh::smooth`]).
    pub cut_edges: usize,
    /// Closed visible loops smaller than the feature size that stood alone, left out
    /// ([`crate::lines::specks`]).
    pub specks_dropped: usize,
    /// Building the smoothed surface (its filter, edge table and BVH), in ms: 0 when an
    /// earlier view built it.
    pub build_ms: f64,
}

/// What building a view's occlusion buffer cost
/// ([`OcclusionBuffer`](crate::lines::occlusion::OcclusionBuffer)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct BufferWork {
    /// BVH nodes whose box was tested: against the cells written so far while the
    /// buffer was rasterised front to back (once per strip of rows walked on its own),
    /// then against the finished buffer for the faces it hides.
    pub nodes_tested: u64,
    /// Of those tested during the raster, the nodes found hidden: their subtrees were
    /// skipped.
    pub nodes_culled: u64,
    /// Occluder faces rasterised.
    pub faces_rasterised: u64,
    /// Cells written: per face, the cells of the spans its raster walks, which hold
    /// every cell it covers whole and a few at their ends.
    pub cells_written: u64,
    /// Candidate edges hidden whole because the finished buffer hides a BVH leaf that
    /// holds one of their faces: neither split nor tested on their own.
    pub candidates_culled: u64,
}

impl BufferWork {
    /// The sum of two counts.
    pub fn plus(&self, o: &BufferWork) -> BufferWork {
        BufferWork {
            nodes_tested: self.nodes_tested + o.nodes_tested,
            nodes_culled: self.nodes_culled + o.nodes_culled,
            faces_rasterised: self.faces_rasterised + o.faces_rasterised,
            cells_written: self.cells_written + o.cells_written,
            candidates_culled: self.candidates_culled + o.candidates_culled,
        }
    }
}

/// What a view's occlusion rays were cast for: they add up to [`Stats::rays`]. Rays
/// decide groups of pieces that meet where nothing changes, and webs of groups whose
/// counts of faces in front are linked (`docs/how-it-works.md`, "Deciding a piece").
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct RayCauses {
    /// One per web of counted groups: the ray that decides the whole web.
    pub webs: usize,
    /// One per group in no web (every group, where nothing is counted).
    pub groups: usize,
    /// The sample of counted groups checked against their own ray.
    pub checks: usize,
    /// Groups of a web decided on their own after all: the web's ray was in doubt, or
    /// a check disagreed.
    pub fallbacks: usize,
    /// Pieces of a group whose shared ray was in doubt, each with its own.
    pub parts: usize,
}

impl RayCauses {
    /// All the rays.
    pub fn total(&self) -> usize {
        self.webs + self.groups + self.checks + self.fallbacks + self.parts
    }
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
    /// Edges the view's classification read one by one (the others lie in blocks of
    /// edges whose faces' normals show they hold no line in this view).
    pub edges_classified: usize,
    /// Feature edges in this view (before visibility).
    pub candidate_edges: usize,
    /// Candidate edges split where they cross contours and pierce triangles (the others
    /// were hidden whole first: by the occlusion buffer, or with both faces turned away
    /// on a closed part).
    pub candidates_split: usize,
    /// Occlusion rays cast.
    pub rays: usize,
    /// What they were cast for (they add up to `rays`).
    pub rays_by: RayCauses,
    /// Edges and pieces proven hidden by the occlusion buffer, without a ray.
    pub proven_hidden: usize,
    /// Pieces known hidden without a ray: they start where the edge crosses a contour
    /// in front into the side of the face beside it, or end where it crosses out of it.
    pub entered_hidden: usize,
    /// Pieces that took the answer of a piece they meet at a vertex where nothing
    /// changes, without a ray of their own.
    pub shared_rays: usize,
    /// Pieces decided by a count of faces in front carried across clean crossings and
    /// vertices from another piece's ray (without the occlusion buffer), not by a ray
    /// of their own group.
    pub counted_pieces: usize,
    /// Counted groups of pieces whose answer was also checked by a ray of their own: a
    /// sample of one in 32, picked by a hash of the edge and the view.
    pub counts_checked: usize,
    /// Webs of counted pieces where that check disagreed with the count, each then
    /// decided by its own rays: 0 when counting is sound.
    pub count_check_failed: usize,
    /// With [`LineOptions::check_shortcuts`](crate::LineOptions): pieces whose shortcut
    /// answer differs from their own ray where their own count is clear-cut (0 when
    /// all is well, and always 0 without checking; not written to JSON then).
    #[serde(skip_serializing_if = "is_zero")]
    pub shortcut_disagreements: usize,
    /// With hidden-line levels: hidden parts whose front-facing surfaces in front were
    /// counted along their own ray, nearest first (not written to JSON without levels).
    #[serde(skip_serializing_if = "is_zero")]
    pub level_walks: usize,
    /// What the view's occlusion buffer cost: faces rasterised, cells written (zeros
    /// without a buffer).
    pub occlusion_buffer: BufferWork,
    /// With a feature size: the smoothed surface the view was drawn from (not written
    /// to JSON without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feature_size: Option<FeatureStats>,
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
    /// Hidden-line levels drawn (their polylines carry `qi`; 0: none, one `hidden` layer).
    #[serde(skip)]
    pub hidden_levels: u32,
    /// Counts and timings.
    pub stats: Stats,
}

impl Drawing {
    /// Total image length of the polylines of `kind` with visibility `visible`.
    pub fn length(&self, kind: Option<LineKind>, visible: bool) -> f32 {
        self.polylines
            .iter()
            .filter(|p| p.visible == visible && kind.is_none_or(|k| p.kind == k))
            .map(|p| image_length(&p.points, p.closed))
            .sum()
    }
}

/// Total length of a polyline in the image (including the closing segment).
pub fn image_length(points: &[[f32; 2]], closed: bool) -> f32 {
    let mut len: f32 = points
        .windows(2)
        .map(|w| Vec2::from(w[0]).distance(Vec2::from(w[1])))
        .sum();
    if closed && points.len() > 2 {
        len += Vec2::from(points[0]).distance(Vec2::from(*points.last().unwrap()));
    }
    len
}
