//! The styling of a drawing's lines — stroke widths and colours per kind, and how
//! hidden lines look — shared by the SVG, PDF and raster outputs.

use crate::camera::Unit;
use crate::drawing::{HiddenLines, LineKind};

/// SVG styling. Defaults: silhouette 2.0, boundary 1.5, intersection 1.25, crease,
/// authored and suggestive 1.0, border 0.75, hidden 0.75 px.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// Stroke width of silhouette lines. Default: 2.0.
    pub silhouette_width: f32,
    /// Stroke width of boundary lines. Default: 1.5.
    pub boundary_width: f32,
    /// Stroke width of crease lines. Default: 1.0.
    pub crease_width: f32,
    /// Stroke width of border lines (between parts). Default: 0.75.
    pub border_width: f32,
    /// Stroke width of intersection lines. Default: 1.25.
    pub intersection_width: f32,
    /// Stroke width of authored lines (LDraw's type 2). Default: 1.0.
    pub authored_width: f32,
    /// Stroke width of suggestive contours. Default: 1.0.
    pub suggestive_width: f32,
    /// Stroke width of hidden lines. Default: 0.75.
    pub hidden_width: f32,
    /// Stroke colour per kind (indexed by `LineKind as usize`), 0–1 per channel.
    /// Default: black.
    pub colors: [[f32; 3]; 7],
    /// Stroke colour of dashed hidden lines (shown ones are grey). Default: black.
    pub hidden_color: [f32; 3],
    /// Hidden-line style (only matters when the drawing holds hidden lines).
    pub hidden: HiddenLines,
    /// Source file named in the `<title>`.
    pub title: String,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions {
            silhouette_width: 2.0,
            boundary_width: 1.5,
            crease_width: 1.0,
            border_width: 0.75,
            intersection_width: 1.25,
            authored_width: 1.0,
            suggestive_width: 1.0,
            hidden_width: 0.75,
            colors: [[0.0; 3]; 7],
            hidden_color: [0.0; 3],
            hidden: HiddenLines::Dashed,
            title: String::new(),
        }
    }
}

impl SvgOptions {
    /// The default styling with stroke widths for `unit`: the pixel defaults, or ISO 128's
    /// pen widths (0.7 mm silhouette, 0.5 mm boundary and intersection, 0.35 mm crease,
    /// 0.25 mm border and hidden) for millimetres and inches.
    pub fn for_unit(unit: Unit) -> SvgOptions {
        let mm = match unit {
            Unit::Px => return SvgOptions::default(),
            Unit::Mm => 1.0,
            Unit::In => 1.0 / 25.4,
        };
        SvgOptions {
            silhouette_width: 0.7 * mm,
            boundary_width: 0.5 * mm,
            intersection_width: 0.5 * mm,
            crease_width: 0.35 * mm,
            authored_width: 0.35 * mm,
            suggestive_width: 0.35 * mm,
            border_width: 0.25 * mm,
            hidden_width: 0.25 * mm,
            ..SvgOptions::default()
        }
    }

    /// Stroke width for `kind`.
    pub fn width(&self, kind: LineKind) -> f32 {
        match kind {
            LineKind::Silhouette => self.silhouette_width,
            LineKind::Boundary => self.boundary_width,
            LineKind::Crease => self.crease_width,
            LineKind::Border => self.border_width,
            LineKind::Intersection => self.intersection_width,
            LineKind::Authored => self.authored_width,
            LineKind::Suggestive => self.suggestive_width,
        }
    }

    /// Stroke colour for `kind`.
    pub fn color(&self, kind: LineKind) -> [f32; 3] {
        self.colors[kind as usize]
    }

    /// Every kind's colour, and the hidden lines', set to `c`.
    pub fn set_all_colors(&mut self, c: [f32; 3]) {
        self.colors = [c; 7];
        self.hidden_color = c;
    }
}

/// Parses `#RRGGBB` (or `RRGGBB`) into 0–1 per channel.
pub fn parse_color(s: &str) -> std::result::Result<[f32; 3], String> {
    let hex = s.strip_prefix('#').unwrap_or(s);
    let bad = || format!("`{s}` is not a colour #RRGGBB");
    if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let c = |i: usize| {
        u8::from_str_radix(&hex[i..i + 2], 16)
            .map(|v| v as f32 / 255.0)
            .map_err(|_| bad())
    };
    Ok([c(0)?, c(2)?, c(4)?])
}

/// A colour (0–1 per channel) as `#rrggbb`.
pub fn hex(c: [f32; 3]) -> String {
    let b = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
    format!("#{:02x}{:02x}{:02x}", b[0], b[1], b[2])
}
