//! The view: where the eye is, how 3D points map to image pixels.
//!
//! Image coordinates are SVG user units: x right, y down, origin at the top-left corner.
//! Orthographic views are *fitted*: the projected bounding box of all vertices fills the
//! image minus the margin, centred. Perspective views use the given eye, or place it along
//! the view direction at the distance where the bounding sphere fits the field of view.

use glam::{DVec3, Vec2, Vec3};

use crate::error::{Error, Result};

/// Named orthographic viewing directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ViewPreset {
    /// From target + (1, 1, 1). The default.
    #[default]
    Iso,
    /// From +Z.
    Front,
    /// From −Z.
    Back,
    /// From −X.
    Left,
    /// From +X.
    Right,
    /// From +Y, up −Z.
    Top,
    /// From −Y, up +Z.
    Bottom,
}

impl ViewPreset {
    /// Every preset.
    pub const ALL: [ViewPreset; 7] = [
        ViewPreset::Iso,
        ViewPreset::Front,
        ViewPreset::Back,
        ViewPreset::Left,
        ViewPreset::Right,
        ViewPreset::Top,
        ViewPreset::Bottom,
    ];

    /// Lower-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ViewPreset::Iso => "iso",
            ViewPreset::Front => "front",
            ViewPreset::Back => "back",
            ViewPreset::Left => "left",
            ViewPreset::Right => "right",
            ViewPreset::Top => "top",
            ViewPreset::Bottom => "bottom",
        }
    }

    /// Direction from the target to the eye, and the up vector.
    pub fn direction_and_up(self) -> (DVec3, DVec3) {
        match self {
            ViewPreset::Iso => (DVec3::ONE, DVec3::Y),
            ViewPreset::Front => (DVec3::Z, DVec3::Y),
            ViewPreset::Back => (-DVec3::Z, DVec3::Y),
            ViewPreset::Left => (-DVec3::X, DVec3::Y),
            ViewPreset::Right => (DVec3::X, DVec3::Y),
            ViewPreset::Top => (DVec3::Y, -DVec3::Z),
            ViewPreset::Bottom => (-DVec3::Y, DVec3::Z),
        }
    }
}

/// The unit of a drawing's coordinates. Internally images are in pixels of 1/96 inch
/// (CSS pixels), so a millimetre is 96/25.4 px.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Unit {
    /// Pixels (the default): SVG user units with no unit.
    #[default]
    Px,
    /// Millimetres.
    Mm,
    /// Inches.
    In,
}

impl Unit {
    /// Pixels per unit.
    pub fn px(self) -> f64 {
        match self {
            Unit::Px => 1.0,
            Unit::Mm => 96.0 / 25.4,
            Unit::In => 96.0,
        }
    }

    /// The unit's name as in SVG lengths (`px`, `mm`, `in`).
    pub fn name(self) -> &'static str {
        match self {
            Unit::Px => "px",
            Unit::Mm => "mm",
            Unit::In => "in",
        }
    }
}

/// The standard drawing scales (ISO 5455, with 1:2.5 and its decades): 1:1, 1:2, 1:2.5,
/// 1:5, 1:10, … and 2:1, 5:1, 10:1, …, as drawing units per model unit, from the
/// largest down.
pub fn standard_scales() -> impl Iterator<Item = f64> {
    (-9..=9).rev().flat_map(|e: i32| {
        let d = 10f64.powi(e);
        let quarter = (e < 0).then_some(4.0 * d);
        [Some(5.0 * d), quarter, Some(2.0 * d), Some(d)]
            .into_iter()
            .flatten()
    })
}

/// A drawing scale as a ratio: `1:2.5`, `1:1`, `5:1`.
pub fn scale_label(scale: f64) -> String {
    let trim = |x: f64| {
        let s = format!("{:.4}", x);
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    if scale >= 1.0 {
        format!("{}:1", trim(scale))
    } else {
        format!("1:{}", trim(1.0 / scale))
    }
}

/// How an orthographic view is framed.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Fit {
    /// The projected bounding box of the vertices fills the image minus the margin,
    /// centred. The default: the tightest framing of one view.
    #[default]
    Bounds,
    /// The bounding sphere about the target fills the smaller image side minus the
    /// margin, the target at the image centre: every direction gets the same scale and
    /// centre, so the frames of a turntable neither jump nor breathe.
    Sphere,
    /// Not fitted: this many image pixels per model unit, the target at the image
    /// centre, so that views and models drawn at one scale line up.
    Scale(f64),
    /// [`Fit::Scale`], and the image sized to the view: the target at its centre, the
    /// margin kept beyond the farthest vertex on each side (`size` is ignored).
    ScaleToView(f64),
    /// Like [`Fit::Bounds`], with the scale rounded down to the largest of the
    /// [`standard_scales`] (1:2, 1:5, …) that fits; the value is the image pixels per
    /// drawing unit the ratio is counted in (e.g. [`Unit::px`] of millimetres).
    Standard(f64),
}

/// What the user asks for; [`Camera::new`] turns it into a concrete camera for a mesh.
/// All points are in the file's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraOptions {
    /// Viewing direction when `eye` is not given. Default: [`ViewPreset::Iso`].
    pub view: ViewPreset,
    /// Eye position; overrides `view`.
    pub eye: Option<DVec3>,
    /// Point looked at. Default: the bounding-box centre.
    pub target: Option<DVec3>,
    /// Up vector. Default: the preset's (+Y for all but top/bottom).
    pub up: Option<DVec3>,
    /// `Some(vertical fov in degrees)` for a perspective view. Default: `None` (orthographic).
    pub perspective_fov_deg: Option<f64>,
    /// Image width and height in pixels. Default: 1024 × 1024.
    pub size: (u32, u32),
    /// The exact image size in pixels where it is not a whole number of pixels (a
    /// sheet of paper); `size` is then ignored and the raster is this size rounded up.
    /// Default: `None`.
    pub page: Option<(f64, f64)>,
    /// The unit the drawing is written in (its coordinates, size and stroke widths).
    /// Default: [`Unit::Px`].
    pub unit: Unit,
    /// Empty border in pixels kept by fitted views. Default: 16.
    pub margin: f64,
    /// Turns the eye about the up vector through the target by this many degrees,
    /// right-handed (from the front view, 90° is the right view). Default: 0.
    pub orbit_deg: f64,
    /// Framing of orthographic views. Default: [`Fit::Bounds`]. (Perspective views
    /// without an eye always fit the bounding sphere.)
    pub fit: Fit,
    /// Magnification about the image centre, after framing. Default: 1.
    pub zoom: f64,
    /// Image shift in pixels (x right, y down), after framing and zoom. Default: 0, 0.
    pub pan: (f64, f64),
}

impl Default for CameraOptions {
    fn default() -> Self {
        CameraOptions {
            view: ViewPreset::Iso,
            eye: None,
            target: None,
            up: None,
            perspective_fov_deg: None,
            size: (1024, 1024),
            page: None,
            unit: Unit::Px,
            margin: 16.0,
            orbit_deg: 0.0,
            fit: Fit::Bounds,
            zoom: 1.0,
            pan: (0.0, 0.0),
        }
    }
}

impl CameraOptions {
    /// `n` views evenly around the up vector through the target, starting at this view
    /// (its eye or preset direction and elevation), all framed by the bounding sphere so
    /// that they share one scale and centre: frame `k` (from 0) is this view with
    /// `orbit_deg` increased by `360·k/n` and [`Fit::Sphere`].
    pub fn turntable(&self, n: usize) -> Vec<CameraOptions> {
        (0..n)
            .map(|k| CameraOptions {
                orbit_deg: self.orbit_deg + 360.0 * k as f64 / n as f64,
                fit: Fit::Sphere,
                ..self.clone()
            })
            .collect()
    }

    /// Five views of a model (centre `center` in file coordinates, bounding-box
    /// `diagonal`) that cover the cases a check of the drawing should: iso, front, top
    /// (640 × 480, not square), perspective (50°), and an eye at (−3, 2, −1.5) diagonals
    /// from the centre. The equivalence tests and `examples/check_shortcuts` draw these.
    pub fn views_around(center: DVec3, diagonal: f64) -> Vec<CameraOptions> {
        vec![
            CameraOptions::default(),
            CameraOptions {
                view: ViewPreset::Front,
                ..Default::default()
            },
            CameraOptions {
                view: ViewPreset::Top,
                size: (640, 480),
                ..Default::default()
            },
            CameraOptions {
                perspective_fov_deg: Some(50.0),
                ..Default::default()
            },
            CameraOptions {
                eye: Some(center + DVec3::new(-3.0, 2.0, -1.5) * diagonal),
                ..Default::default()
            },
        ]
    }
}

/// Orthographic or perspective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Parallel projection along the view direction.
    Orthographic,
    /// Pinhole camera with the given vertical field of view (degrees).
    Perspective {
        /// Vertical field of view in degrees.
        fov_deg: f32,
    },
}

/// A concrete camera in the mesh's centred frame (see [`crate::WeldedMesh`]).
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    /// Projection kind.
    pub projection: Projection,
    /// Eye (for orthographic views: a point on the view axis outside the model).
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// The up vector as given.
    pub up: Vec3,
    /// Unit view direction (from the eye into the scene).
    pub forward: Vec3,
    /// Unit right axis of the image.
    pub right: Vec3,
    /// Unit up axis of the image (`right × forward`).
    pub true_up: Vec3,
    /// Image size in pixels.
    pub width: u32,
    /// Image size in pixels.
    pub height: u32,
    /// The exact image size in pixels (`width` and `height` round it up).
    pub page: (f64, f64),
    /// The unit the drawing is written in.
    pub unit: Unit,
    /// Pixels per unit (orthographic) or focal length in pixels (perspective).
    pub scale: f32,
    /// Image position of the view axis.
    pub center_px: Vec2,
}

/// Cosine between a face normal and the direction to the eye below which a face counts as
/// seen edge-on (about 0.006°).
pub const EDGE_ON_COS: f32 = 1e-4;

/// Smallest view depth (relative to the model diagonal) still drawn in perspective.
pub(crate) const NEAR_REL: f32 = 1e-4;

/// Boxes around runs of 256 consecutive points, so that fitting a view finds its extreme
/// points without reading every point: built once per mesh ([`PointBounds::new`]).
/// Where the points come in spatial order (the welder's), only the runs along the
/// model's outline in the view are read.
#[derive(Clone, Debug, Default)]
pub struct PointBounds {
    boxes: Vec<[Vec3; 2]>,
    /// The largest distance of a point from the origin.
    reach: f32,
}

/// Points per box of [`PointBounds`].
const POINT_BLOCK: usize = 256;

impl PointBounds {
    /// The boxes of `points`' runs.
    pub fn new(points: &[Vec3]) -> PointBounds {
        use rayon::prelude::*;
        let boxes: Vec<[Vec3; 2]> = points
            .par_chunks(POINT_BLOCK)
            .map(|run| {
                run.iter().fold(
                    [Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)],
                    |[lo, hi], &p| [lo.min(p), hi.max(p)],
                )
            })
            .collect();
        let reach = boxes
            .iter()
            .map(|[lo, hi]| lo.abs().max(hi.abs()).length())
            .fold(0.0f32, f32::max);
        PointBounds { boxes, reach }
    }

    /// The largest `f(p)` over `points` (those the bounds were built from), the same as
    /// a fold of `f32::max` over all of them: `bound(lo, hi)` bounds `f` over a box, up
    /// to a rounding within `slack`.
    fn max_of(
        &self,
        points: &[Vec3],
        slack: f32,
        f: impl Fn(Vec3) -> f32,
        bound: impl Fn(Vec3, Vec3) -> f32,
    ) -> f32 {
        let run = |i: usize| &points[i * POINT_BLOCK..((i + 1) * POINT_BLOCK).min(points.len())];
        if self.boxes.len() != points.len().div_ceil(POINT_BLOCK) {
            // Not these points' bounds: read them all.
            return points
                .iter()
                .map(|&p| f(p))
                .fold(f32::NEG_INFINITY, f32::max);
        }
        let bounds: Vec<f32> = self.boxes.iter().map(|&[lo, hi]| bound(lo, hi)).collect();
        // The run most likely to hold the largest first, then every run that might.
        let first = (0..bounds.len())
            .max_by(|&a, &b| bounds[a].total_cmp(&bounds[b]))
            .unwrap_or(0);
        let mut best = f32::NEG_INFINITY;
        for i in std::iter::once(first).chain((0..bounds.len()).filter(|&i| i != first)) {
            // (A box of no number is read.)
            let might = |b: f32| (b + slack).partial_cmp(&best) != Some(std::cmp::Ordering::Less);
            if i < bounds.len() && might(bounds[i]) {
                best = run(i).iter().map(|&p| f(p)).fold(best, f32::max);
            }
        }
        best
    }

    /// The largest `(p - target)·axis` over `points`.
    fn max_along(&self, points: &[Vec3], target: Vec3, axis: Vec3) -> f32 {
        self.max_of(
            points,
            self.slack(target),
            |p| (p - target).dot(axis),
            |lo, hi| ((lo + hi) * 0.5 - target).dot(axis) + ((hi - lo) * 0.5).dot(axis.abs()),
        )
    }

    /// The largest distance of a point of `points` from `target`.
    fn max_distance(&self, points: &[Vec3], target: Vec3) -> f32 {
        self.max_of(
            points,
            self.slack(target),
            |p| p.distance(target),
            |lo, hi| (lo - target).abs().max((hi - target).abs()).length(),
        )
    }

    /// Far more than the rounding of the distances and dot products above.
    fn slack(&self, target: Vec3) -> f32 {
        1e-5 * (self.reach + target.length())
    }
}

impl Camera {
    /// Builds the camera for a mesh whose vertices are `positions` (centred frame, centre
    /// `center` in file coordinates) with bounding-box diagonal `diagonal`.
    pub fn new(
        options: &CameraOptions,
        positions: &[Vec3],
        center: DVec3,
        diagonal: f64,
    ) -> Result<Camera> {
        let bounds = PointBounds::new(positions);
        Camera::with_bounds(options, positions, &bounds, center, diagonal)
    }

    /// [`Camera::new`] with the bounds of `positions` built beforehand (a model keeps
    /// them for all its views): the same camera, without reading every point.
    pub fn with_bounds(
        options: &CameraOptions,
        positions: &[Vec3],
        bounds: &PointBounds,
        center: DVec3,
        diagonal: f64,
    ) -> Result<Camera> {
        check_zoom_and_pan(options)?;
        let target = options
            .target
            .map(|p| (p - center).as_vec3())
            .unwrap_or(Vec3::ZERO);
        let (dir_to_eye, up) = eye_direction(options, center, target)?;
        let (forward, right, true_up) = image_axes(dir_to_eye, up);
        let diag = diagonal.max(1e-30) as f32;
        let (page_w, page_h) = image_size(options, positions, bounds, target, right, true_up)?;
        let (w, h) = (page_w.ceil() as u32, page_h.ceil() as u32);
        let page_centre = Vec2::new(page_w as f32, page_h as f32) * 0.5;

        let mut cam = Camera {
            projection: Projection::Orthographic,
            eye: target + dir_to_eye.normalize() * diag * 2.0,
            target,
            up,
            forward,
            right,
            true_up,
            width: w,
            height: h,
            page: (page_w, page_h),
            unit: options.unit,
            scale: 1.0,
            center_px: page_centre,
        };
        let framing = Framing {
            options,
            positions,
            bounds,
            diag,
        };
        match options.perspective_fov_deg {
            None => cam.fit_orthographic(&framing)?,
            Some(fov) => cam.aim_perspective(&framing, fov, dir_to_eye)?,
        }
        cam.zoom_and_pan(options);
        Ok(cam)
    }

    /// The image position of the page's centre.
    fn page_centre(&self) -> Vec2 {
        Vec2::new(self.page.0 as f32, self.page.1 as f32) * 0.5
    }

    /// Frames an orthographic view as `options.fit` asks: the bounding sphere, a fixed
    /// scale, or the projected bounds.
    fn fit_orthographic(&mut self, f: &Framing) -> Result<()> {
        let margin = f.options.margin as f32;
        match f.options.fit {
            Fit::Sphere => {
                let (page_w, page_h) = self.page;
                let avail = page_w.min(page_h) as f32 - 2.0 * margin;
                self.scale = avail / (2.0 * f.radius(self.target));
            }
            Fit::Scale(s) | Fit::ScaleToView(s) => {
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::Option(format!("scale {s} must be positive")));
                }
                self.scale = s as f32;
            }
            Fit::Bounds | Fit::Standard(_) => self.fit_projected_bounds(f)?,
        }
        Ok(())
    }

    /// Fits the projected bounds into the image minus the margin, centred; for
    /// [`Fit::Standard`], at the largest standard scale that fits.
    fn fit_projected_bounds(&mut self, f: &Framing) -> Result<()> {
        let margin = f.options.margin as f32;
        let page_centre = self.page_centre();
        let along = |axis: Vec3| f.bounds.max_along(f.positions, self.target, axis);
        let lo = -Vec2::new(along(-self.right), along(-self.true_up));
        let hi = Vec2::new(along(self.right), along(self.true_up));
        let extent = (hi - lo).max(Vec2::splat(f.diag * 1e-6));
        let avail = page_centre * 2.0 - 2.0 * margin;
        self.scale = (avail.x / extent.x).min(avail.y / extent.y);
        if let Fit::Standard(px_per_unit) = f.options.fit {
            // Drawing units per model unit, rounded down to a standard ratio.
            let fitted = self.scale as f64 / px_per_unit;
            let standard = standard_scales()
                .find(|&r| r <= fitted * (1.0 + 1e-9))
                .ok_or_else(|| {
                    Error::Option(format!(
                        "the model is too large for any standard scale (1:{:.3e} fits)",
                        1.0 / fitted
                    ))
                })?;
            self.scale = (standard * px_per_unit) as f32;
        }
        let mid = (lo + hi) * 0.5;
        self.center_px = Vec2::new(
            page_centre.x - mid.x * self.scale,
            page_centre.y + mid.y * self.scale,
        );
        Ok(())
    }

    /// Makes the view a perspective one of `fov` degrees: the eye as given
    /// (`dir_to_eye` from the target), or where the bounding sphere about the target
    /// fits the smaller image half-extent.
    fn aim_perspective(&mut self, f: &Framing, fov: f64, dir_to_eye: Vec3) -> Result<()> {
        if !(fov > 0.5 && fov < 179.0) {
            return Err(Error::Option(format!(
                "fov {fov} must be between 0.5 and 179 degrees"
            )));
        }
        let fov = fov as f32;
        self.projection = Projection::Perspective { fov_deg: fov };
        self.scale = (self.page.1 as f32 * 0.5) / (fov.to_radians() * 0.5).tan();
        if f.options.eye.is_some() {
            self.eye = self.target + dir_to_eye;
        } else {
            // Bounding sphere (about the target) fits the smaller image half-extent.
            let r = f.radius(self.target);
            let half_px = self.page_centre().min_element() - f.options.margin as f32;
            let alpha = (half_px / self.scale).atan();
            self.eye = self.target - self.forward * (r / alpha.sin());
        }
        Ok(())
    }

    /// Magnifies the framed view `options.zoom` times about the image centre, then
    /// shifts it by `options.pan`.
    fn zoom_and_pan(&mut self, options: &CameraOptions) {
        if options.zoom != 1.0 || options.pan != (0.0, 0.0) {
            let c = self.page_centre();
            let zoom = options.zoom as f32;
            self.scale *= zoom;
            self.center_px = c
                + (self.center_px - c) * zoom
                + Vec2::new(options.pan.0 as f32, options.pan.1 as f32);
        }
    }

    /// View depth of a point: distance along `forward` from the eye.
    #[inline]
    pub fn depth(&self, p: Vec3) -> f32 {
        (p - self.eye).dot(self.forward)
    }

    /// Projects a point to image pixels; returns the pixel and the homogeneous `w`
    /// (view depth for perspective, 1 for orthographic). Points at or behind the eye give
    /// non-finite pixels: clip first.
    #[inline]
    pub fn project(&self, p: Vec3) -> (Vec2, f32) {
        match self.projection {
            Projection::Orthographic => {
                let d = p - self.target;
                let q = Vec2::new(d.dot(self.right), -d.dot(self.true_up));
                (self.center_px + q * self.scale, 1.0)
            }
            Projection::Perspective { .. } => {
                let d = p - self.eye;
                let z = d.dot(self.forward);
                let q = Vec2::new(d.dot(self.right), -d.dot(self.true_up));
                (self.center_px + q * (self.scale / z), z)
            }
        }
    }

    /// Whether a face with unit normal `n` through point `p` faces the eye. Faces within
    /// [`EDGE_ON_COS`] of edge-on count as not facing it: coplanar faces seen edge-on
    /// (common in axis-aligned CAD and LEGO geometry) must not get silhouettes between
    /// them from rounding noise in their normals.
    #[inline]
    pub fn is_front_facing(&self, n: Vec3, p: Vec3) -> bool {
        match self.projection {
            Projection::Orthographic => n.dot(self.forward) < -EDGE_ON_COS,
            Projection::Perspective { .. } => {
                n.dot((self.eye - p).normalize_or_zero()) > EDGE_ON_COS
            }
        }
    }

    /// Unit direction from a point toward the eye, and the distance to it (infinite for
    /// orthographic views).
    #[inline]
    pub fn toward_eye(&self, p: Vec3) -> (Vec3, f32) {
        match self.projection {
            Projection::Orthographic => (-self.forward, f32::INFINITY),
            Projection::Perspective { .. } => {
                let d = self.eye - p;
                let len = d.length();
                (d / len, len)
            }
        }
    }

    /// Whether the projection is perspective.
    pub fn is_perspective(&self) -> bool {
        matches!(self.projection, Projection::Perspective { .. })
    }
}

/// What framing a view reads besides the camera: the options, the points and their
/// bounds, and the model's size.
struct Framing<'a> {
    options: &'a CameraOptions,
    positions: &'a [Vec3],
    bounds: &'a PointBounds,
    /// The bounding-box diagonal (at least 1e-30).
    diag: f32,
}

impl Framing<'_> {
    /// The radius of the bounding sphere about `target`.
    fn radius(&self, target: Vec3) -> f32 {
        self.bounds
            .max_distance(self.positions, target)
            .max(0.0)
            .max(self.diag * 1e-6)
    }
}

/// Refuses a zoom that is not positive and a pan that is not finite.
fn check_zoom_and_pan(options: &CameraOptions) -> Result<()> {
    let zoom_ok = options.zoom.is_finite() && options.zoom > 0.0;
    if !(zoom_ok && options.pan.0.is_finite() && options.pan.1.is_finite()) {
        return Err(Error::Option(format!(
            "zoom {} must be positive and pan {:?} finite",
            options.zoom, options.pan
        )));
    }
    Ok(())
}

/// The direction from `target` to the eye (given, or the preset's, turned by the
/// orbit) and the up vector, in the frame centred on `center`.
fn eye_direction(options: &CameraOptions, center: DVec3, target: Vec3) -> Result<(Vec3, Vec3)> {
    let (preset_dir, preset_up) = options.view.direction_and_up();
    let dir_to_eye = match options.eye {
        Some(eye) => (eye - center).as_vec3() - target,
        None => preset_dir.as_vec3(),
    };
    if dir_to_eye.length() <= 0.0 || !dir_to_eye.is_finite() {
        return Err(Error::Option("the eye must differ from the target".into()));
    }
    let up = options
        .up
        .map(|u| u.as_vec3())
        .unwrap_or(preset_up.as_vec3());
    if !options.orbit_deg.is_finite() {
        return Err(Error::Option(format!(
            "orbit {} is not an angle",
            options.orbit_deg
        )));
    }
    let dir_to_eye = if options.orbit_deg != 0.0 && up.length() > 0.0 {
        let turn =
            glam::DQuat::from_axis_angle(up.as_dvec3().normalize(), options.orbit_deg.to_radians());
        (turn * dir_to_eye.as_dvec3()).as_vec3()
    } else {
        dir_to_eye
    };
    Ok((dir_to_eye, up))
}

/// The view direction and the image's right and up axes (unit vectors) for an eye in
/// `dir_to_eye` from the target and the up vector `up`.
fn image_axes(dir_to_eye: Vec3, up: Vec3) -> (Vec3, Vec3, Vec3) {
    let forward = (-dir_to_eye).normalize();
    let mut right = forward.cross(up);
    if right.length() < 1e-6 * up.length().max(1e-30) {
        // Up is parallel to the view direction: pick the nearest axis that is not.
        let alt = if forward.y.abs() < 0.9 {
            Vec3::Y
        } else {
            -Vec3::Z
        };
        right = forward.cross(alt);
    }
    let right = right.normalize();
    let true_up = right.cross(forward);
    (forward, right, true_up)
}

/// The image size in pixels — given, a page, or the view's at a fixed scale — checked,
/// with the margin, to leave room for a drawing.
fn image_size(
    options: &CameraOptions,
    positions: &[Vec3],
    bounds: &PointBounds,
    target: Vec3,
    right: Vec3,
    true_up: Vec3,
) -> Result<(f64, f64)> {
    let (page_w, page_h) = match (options.fit, options.page) {
        (Fit::ScaleToView(s), _) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::Option(format!("scale {s} must be positive")));
            }
            let reach = |axis: Vec3| {
                bounds
                    .max_along(positions, target, axis)
                    .max(bounds.max_along(positions, target, -axis))
                    .max(0.0) as f64
            };
            let m = 2.0 * options.margin.max(0.0);
            (
                (2.0 * reach(right) * s + m).max(1.0),
                (2.0 * reach(true_up) * s + m).max(1.0),
            )
        }
        (_, Some(page)) => page,
        (_, None) => (options.size.0 as f64, options.size.1 as f64),
    };
    let in_range = |x: f64| (1.0..=32768.0).contains(&x);
    if !(in_range(page_w) && in_range(page_h)) {
        return Err(Error::Option(format!(
            "image size {page_w}x{page_h} px must be 1..=32768 on each side"
        )));
    }
    if options.margin.is_nan() || options.margin < 0.0 || 2.0 * options.margin >= page_w.min(page_h)
    {
        return Err(Error::Option(format!(
            "margin {} px leaves no room in a {page_w}x{page_h} px image",
            options.margin
        )));
    }
    Ok((page_w, page_h))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_cube() -> Vec<Vec3> {
        (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) - 0.5)
            .collect()
    }

    /// The bounds find the same extremes as reading every point, bit for bit: points in
    /// spatial runs (a bumpy sphere, as the welder orders a mesh) and in random order,
    /// along random axes about targets inside and outside them.
    #[test]
    fn point_bounds_find_the_extremes_of_every_point() {
        let mut lcg = crate::util::test_rng::Lcg(3);
        let mut rng = || lcg.f32();
        let sphere: Vec<Vec3> = (0..20_000)
            .map(|i| {
                let (a, z) = (i as f32 * 0.01, (i as f32 / 10_000.0) - 1.0);
                let r = (1.0 - z * z).max(0.0).sqrt();
                Vec3::new(r * a.cos(), z, r * a.sin()) * (1.0 + 0.01 * (i as f32 * 1.7).sin())
            })
            .collect();
        let mut shuffled = sphere.clone();
        for i in (1..shuffled.len()).rev() {
            let j = (rng() * i as f32) as usize;
            shuffled.swap(i, j);
        }
        for points in [sphere, shuffled] {
            let bounds = PointBounds::new(&points);
            let every = PointBounds::default();
            for _ in 0..200 {
                let axis = (Vec3::new(rng(), rng(), rng()) * 2.0 - 1.0).normalize();
                let target = (Vec3::new(rng(), rng(), rng()) * 2.0 - 1.0) * 3.0 * rng();
                let by_bounds = bounds.max_along(&points, target, axis);
                let by_all = every.max_along(&points, target, axis);
                assert_eq!(by_bounds.to_bits(), by_all.to_bits());
                let direct = points
                    .iter()
                    .map(|&p| (p - target).dot(axis))
                    .fold(f32::NEG_INFINITY, f32::max);
                assert_eq!(by_bounds.to_bits(), direct.to_bits());
                assert_eq!(
                    bounds.max_distance(&points, target).to_bits(),
                    every.max_distance(&points, target).to_bits()
                );
            }
        }
    }

    #[test]
    fn front_view_is_fitted_and_centred() {
        let opts = CameraOptions {
            view: ViewPreset::Front,
            size: (200, 100),
            margin: 10.0,
            ..Default::default()
        };
        let cam = Camera::new(&opts, &unit_cube(), DVec3::ZERO, 3f64.sqrt()).unwrap();
        let (a, _) = cam.project(Vec3::new(-0.5, 0.5, 0.0));
        let (b, _) = cam.project(Vec3::new(0.5, -0.5, 0.0));
        assert!((a - Vec2::new(60.0, 10.0)).length() < 1e-4, "{a}");
        assert!((b - Vec2::new(140.0, 90.0)).length() < 1e-4, "{b}");
    }

    #[test]
    fn top_view_has_minus_z_up_and_degenerate_up_is_repaired() {
        let opts = CameraOptions {
            view: ViewPreset::Top,
            ..Default::default()
        };
        let cam = Camera::new(&opts, &unit_cube(), DVec3::ZERO, 1.0).unwrap();
        assert!((cam.true_up - -Vec3::Z).length() < 1e-6);
        let opts = CameraOptions {
            eye: Some(DVec3::new(0.0, 5.0, 0.0)),
            ..Default::default()
        };
        let cam = Camera::new(&opts, &unit_cube(), DVec3::ZERO, 1.0).unwrap();
        assert!(cam.right.is_finite() && cam.true_up.is_finite());
    }

    #[test]
    fn orbit_turns_front_into_right_and_sphere_fit_keeps_scale_and_centre() {
        let front = CameraOptions {
            view: ViewPreset::Front,
            ..Default::default()
        };
        let right = CameraOptions {
            view: ViewPreset::Right,
            ..Default::default()
        };
        let cube = unit_cube();
        let make = |o: &CameraOptions| Camera::new(o, &cube, DVec3::ZERO, 3f64.sqrt()).unwrap();
        let turned = make(&CameraOptions {
            orbit_deg: 90.0,
            ..front.clone()
        });
        let r = make(&right);
        assert!((turned.forward - r.forward).length() < 1e-6);
        assert!((turned.right - r.right).length() < 1e-6);
        assert!((turned.true_up - r.true_up).length() < 1e-6);
        // Every frame of a turntable has one scale, and the target at the image centre.
        let frames: Vec<Camera> = CameraOptions::default()
            .turntable(7)
            .iter()
            .map(make)
            .collect();
        let radius = 0.75f32.sqrt();
        for c in &frames {
            assert!((c.scale - (1024.0 - 32.0) / (2.0 * radius)).abs() < 1e-3);
            assert!((c.project(Vec3::ZERO).0 - Vec2::splat(512.0)).length() < 1e-3);
            // The elevation of the iso view is kept.
            assert!((c.forward.y + 3f32.sqrt().recip()).abs() < 1e-5);
        }
    }

    #[test]
    fn perspective_sphere_fits() {
        let opts = CameraOptions {
            perspective_fov_deg: Some(35.0),
            margin: 0.0,
            ..Default::default()
        };
        let cam = Camera::new(&opts, &unit_cube(), DVec3::ZERO, 3f64.sqrt()).unwrap();
        // The silhouette of the bounding sphere touches the image edge: the tangent ray at
        // angle alpha projects to 512 px from the centre.
        let r = 0.75f32.sqrt();
        let d = cam.eye.length();
        let alpha = (r / d).asin();
        assert!((alpha.tan() * cam.scale - 512.0).abs() < 0.05);
    }
}
