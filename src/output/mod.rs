//! Stage 7 — **output**: a [`Drawing`](crate::drawing::Drawing) — or a [`sheet`] of
//! them — in, documents out: layered SVG ([`to_svg`]), JSON ([`to_json`]) or PDF
//! ([`pdf`]), written to a file or stdout without ever leaving a half-written one
//! ([`write_output`]). Every output formats the same polylines; none recomputes
//! geometry.
//!
//! - `style`: the stroke widths and colours ([`SvgOptions`]) every output shares;
//! - `numbers`: pixels in the drawing's unit, formatted with the decimals it keeps;
//! - `svg`, `json`: the drawing as SVG or JSON; [`page`]: how a drawing fills a sheet
//!   of paper; [`sheet`]: several views at one scale with a title block; [`pdf`]: a
//!   drawing or a sheet as PDF; [`steps`]: building instructions' pages as SVG or PDF;
//! - `write`: writing the bytes safely.

mod json;
mod numbers;
pub mod page;
pub mod pdf;
pub mod sheet;
pub mod steps;
mod style;
mod svg;
mod write;

pub use crate::drawing::HiddenLines;
pub use json::{to_json, to_json_timed};
pub use style::{hex, parse_color, SvgOptions};
#[cfg(feature = "png")]
pub use svg::svg_to_png;
pub use svg::{png_data_url, to_svg, to_svg_with_underlay};
pub use write::{interrupted, write_output};
