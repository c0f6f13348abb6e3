//! Real units, scales and paper for a view: what `--units`, `--scale`, `--paper`,
//! `--size` and `--margin` mean, as one [`Page`] that sets a [`CameraOptions`] (the CLI,
//! the sheet command and the Python package share it).

use crate::camera::{CameraOptions, Fit, Unit};
use crate::output::style::SvgOptions;

/// A sheet of paper: its name and size in millimetres, as it is to be laid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paper {
    /// `A4`, `letter`, ….
    pub name: &'static str,
    /// Width and height in millimetres.
    pub size_mm: (f64, f64),
}

/// The paper sizes known by name (portrait), in millimetres.
pub const PAPERS: [(&str, f64, f64); 8] = [
    ("A0", 841.0, 1189.0),
    ("A1", 594.0, 841.0),
    ("A2", 420.0, 594.0),
    ("A3", 297.0, 420.0),
    ("A4", 210.0, 297.0),
    ("A5", 148.0, 210.0),
    ("letter", 215.9, 279.4),
    ("legal", 215.9, 355.6),
];

impl Paper {
    /// Parses `A4`, `a3,landscape`, `letter,portrait`.
    pub fn parse(s: &str) -> Result<Paper, String> {
        let (name, orient) = match s.split_once(',') {
            Some((n, o)) => (n, Some(o)),
            None => (s, None),
        };
        let (name, w, h) = PAPERS
            .iter()
            .find(|p| p.0.eq_ignore_ascii_case(name.trim()))
            .copied()
            .ok_or_else(|| {
                format!("`{s}` is not a paper size: A0..A5, letter or legal, optionally with ,landscape or ,portrait")
            })?;
        let size_mm = match orient.map(|o| o.trim().to_ascii_lowercase()).as_deref() {
            None | Some("portrait") => (w, h),
            Some("landscape") => (h, w),
            Some(o) => return Err(format!("`{o}` is not landscape or portrait")),
        };
        Ok(Paper { name, size_mm })
    }

    /// US sizes are measured in inches.
    pub fn is_us(&self) -> bool {
        self.name == "letter" || self.name == "legal"
    }
}

/// The drawing's unit, scale and page. Default: pixels, fitted, the camera's own size.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Page {
    /// The unit; `None`: px, or mm with a paper (in for letter and legal).
    pub unit: Option<Unit>,
    /// Drawing units per model unit; `None`: fitted (to the paper at a standard scale).
    pub scale: Option<f64>,
    /// The paper.
    pub paper: Option<Paper>,
    /// The drawing's size in the unit (without a paper).
    pub size: Option<(f64, f64)>,
    /// The margin in the unit; `None`: 16 px, 5 mm in mm or in, 10 mm with a paper.
    pub margin: Option<f64>,
}

impl Page {
    /// The unit it resolves to.
    pub fn unit(&self) -> Unit {
        match (self.unit, self.paper) {
            (Some(u), _) => u,
            (None, Some(p)) if p.is_us() => Unit::In,
            (None, Some(_)) => Unit::Mm,
            (None, None) => Unit::Px,
        }
    }

    /// Stroke widths for the unit ([`SvgOptions::for_unit`]).
    pub fn svg_defaults(&self) -> SvgOptions {
        SvgOptions::for_unit(self.unit())
    }

    /// Sets `options` to this unit, scale and page: a paper or a size becomes the exact
    /// page, a scale the fit ([`Fit::Scale`], or [`Fit::ScaleToView`] without a page),
    /// a paper without a scale [`Fit::Standard`] (unless `options` fit the sphere), and
    /// the margin and pan are taken in the unit. An error for a scale on a perspective
    /// view or a scale that is not a positive number.
    pub fn apply(&self, options: &mut CameraOptions) -> Result<(), String> {
        let unit = self.unit();
        let px = unit.px();
        if let Some(s) = self.scale {
            if !(s.is_finite() && s > 0.0) {
                return Err(format!("scale {s} must be a positive number"));
            }
            if options.perspective_fov_deg.is_some() {
                return Err("a scale draws orthographic views: leave out perspective".into());
            }
        }
        options.unit = unit;
        options.margin = match self.margin {
            Some(m) => m * px,
            None if self.paper.is_some() => 10.0 * Unit::Mm.px(),
            None if unit != Unit::Px => 5.0 * Unit::Mm.px(),
            None => options.margin,
        };
        let page = match (self.paper, self.size) {
            (Some(p), _) => Some((p.size_mm.0 * Unit::Mm.px(), p.size_mm.1 * Unit::Mm.px())),
            (None, Some((w, h))) => Some((w * px, h * px)),
            (None, None) => None,
        };
        if let Some((w, h)) = page {
            options.page = Some((w, h));
            options.size = (w.ceil() as u32, h.ceil() as u32);
        }
        options.fit = match (self.scale, page) {
            (Some(s), Some(_)) => Fit::Scale(s * px),
            (Some(s), None) => Fit::ScaleToView(s * px),
            (None, _) if self.paper.is_some() && options.fit == Fit::Bounds => Fit::Standard(px),
            (None, _) => options.fit,
        };
        options.pan = (options.pan.0 * px, options.pan.1 * px);
        Ok(())
    }
}
