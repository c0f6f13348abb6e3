//! Stage 7 — **output**: a [`Drawing`] as layered SVG or as JSON, and safe file writing.
//!
//! The SVG has one Inkscape layer (`<g>`) per kind — `silhouette`, `boundary`, `crease` —
//! plus `hidden`, drawn first so visible lines lie on top; one `<path>` per polyline with
//! coordinates rounded to 2 decimals; round caps and joins.

pub mod page;
pub mod pdf;
pub mod sheet;

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use crate::camera::Unit;
pub use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::drawing::{Drawing, Polyline};
use crate::error::{Error, Result};

/// SVG styling. Defaults: silhouette 2.0, boundary 1.5, intersection 1.25, crease 1.0,
/// border 0.75, hidden 0.75 px.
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
    /// Stroke width of hidden lines. Default: 0.75.
    pub hidden_width: f32,
    /// Stroke colour per kind (indexed by `LineKind as usize`), 0–1 per channel.
    /// Default: black.
    pub colors: [[f32; 3]; 5],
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
            hidden_width: 0.75,
            colors: [[0.0; 3]; 5],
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
        }
    }

    /// Stroke colour for `kind`.
    pub fn color(&self, kind: LineKind) -> [f32; 3] {
        self.colors[kind as usize]
    }

    /// Every kind's colour, and the hidden lines', set to `c`.
    pub fn set_all_colors(&mut self, c: [f32; 3]) {
        self.colors = [c; 5];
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

/// Formats a number with at most `decimals` decimals and no trailing zeros.
fn num_with(out: &mut String, x: f64, decimals: usize) {
    let m = 10f64.powi(decimals as i32);
    let r = (x * m).round() / m;
    let r = if r == 0.0 { 0.0 } else { r };
    let s = format!("{r:.decimals$}");
    let s = if decimals > 0 {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    out.push_str(s);
}

/// Formats a pixel coordinate with at most two decimals and no trailing zeros.
#[cfg(test)]
fn num(out: &mut String, x: f32) {
    num_with(out, x as f64, 2);
}

/// A number as [`num_with`] writes it.
pub(crate) fn fmt_num(x: f64, decimals: usize) -> String {
    let mut s = String::new();
    num_with(&mut s, x, decimals);
    s
}

/// How image pixels become the drawing's unit: a factor and the decimals kept
/// (1/100 px, 1/1000 mm, 1/10000 in).
#[derive(Clone, Copy, Debug)]
pub(crate) struct UnitScale {
    pub per_px: f64,
    pub decimals: usize,
}

impl UnitScale {
    pub fn new(unit: Unit) -> UnitScale {
        UnitScale {
            per_px: 1.0 / unit.px(),
            decimals: match unit {
                Unit::Px => 2,
                Unit::Mm => 3,
                Unit::In => 4,
            },
        }
    }
}

fn path_data(p: &Polyline, u: UnitScale) -> String {
    let mut d = String::with_capacity(p.points.len() * 14);
    for (i, pt) in p.points.iter().enumerate() {
        d.push(if i == 0 { 'M' } else { 'L' });
        num_with(&mut d, pt[0] as f64 * u.per_px, u.decimals);
        d.push(' ');
        num_with(&mut d, pt[1] as f64 * u.per_px, u.decimals);
    }
    if p.closed {
        d.push('Z');
    }
    d
}

/// An SVG length: a bare number for pixels, else with its unit (`210mm`).
pub(crate) fn svg_length(x: f64, unit: Unit) -> String {
    let n = fmt_num(x, 6);
    match unit {
        Unit::Px => n,
        u => format!("{n}{}", u.name()),
    }
}

pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG document for `drawing`.
pub fn to_svg(drawing: &Drawing, options: &SvgOptions) -> String {
    to_svg_with_underlay(drawing, options, None)
}

/// The SVG document, with an optional raster underlay (a `data:` URL of a PNG of the
/// drawing's size) placed beneath the lines.
pub fn to_svg_with_underlay(
    drawing: &Drawing,
    options: &SvgOptions,
    underlay: Option<&str>,
) -> String {
    let mut s = String::new();
    svg_open(&mut s, drawing.size, drawing.unit, &options.title);
    let _ = writeln!(s, "{}", camera_desc(drawing));
    write_view(&mut s, drawing, options, underlay, "");
    s.push_str("</svg>\n");
    s
}

/// The document's start: the XML declaration, `<svg>` of `size` in `unit` (its
/// `viewBox` in the unit too), and the `<title>`.
pub(crate) fn svg_open(s: &mut String, size: [f64; 2], unit: Unit, title: &str) {
    let (w, h) = (svg_length(size[0], unit), svg_length(size[1], unit));
    let (vw, vh) = (fmt_num(size[0], 6), fmt_num(size[1], 6));
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="{w}" height="{h}" viewBox="0 0 {vw} {vh}">"#
    );
    let _ = writeln!(s, "<title>{}</title>", escape(title));
}

/// The `<desc>` naming the drawing's camera.
pub(crate) fn camera_desc(drawing: &Drawing) -> String {
    let c = &drawing.camera;
    let v = |a: [f64; 3]| format!("{},{},{}", a[0], a[1], a[2]);
    format!(
        "<desc>linework {} camera: eye {} target {} up {}{}</desc>",
        c.projection,
        v(c.eye),
        v(c.target),
        v(c.up),
        c.fov_deg.map(|f| format!(" fov {f}°")).unwrap_or_default()
    )
}

/// The drawing's layers (and its underlay) in its own coordinates, the drawing's unit.
/// Layer ids are `prefix` + the kind's name, so that several views can share a sheet.
pub(crate) fn write_view(
    s: &mut String,
    drawing: &Drawing,
    options: &SvgOptions,
    underlay: Option<&str>,
    prefix: &str,
) {
    let u = UnitScale::new(drawing.unit);
    let (w, h) = (fmt_num(drawing.size[0], 6), fmt_num(drawing.size[1], 6));
    if let Some(url) = underlay {
        let _ = writeln!(
            s,
            r#"<g id="{prefix}tone" inkscape:groupmode="layer" inkscape:label="tone"><image x="0" y="0" width="{w}" height="{h}" preserveAspectRatio="none" href="{url}" xlink:href="{url}"/></g>"#
        );
    }
    // Objects numbered in order of first appearance in the drawing, for group ids that
    // are the same in every layer.
    let mut object_ids: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for p in &drawing.polylines {
        if let Some(name) = p.object.as_deref() {
            let n = object_ids.len();
            object_ids.entry(name).or_insert(n);
        }
    }
    let mut layer = |id: &str,
                     width: f32,
                     stroke: &str,
                     dash: Option<String>,
                     filter: &dyn Fn(&Polyline) -> bool| {
        let paths: Vec<&Polyline> = drawing.polylines.iter().filter(|p| filter(p)).collect();
        let dash = dash
            .map(|d| format!(r#" stroke-dasharray="{d}""#))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            r#"<g id="{prefix}{id}" inkscape:groupmode="layer" inkscape:label="{id}" fill="none" stroke="{stroke}" stroke-width="{width}" stroke-linecap="round" stroke-linejoin="round"{dash}>"#
        );
        if paths.iter().any(|p| p.object.is_some()) {
            // One group per object, in order of first appearance, labelled by its name.
            let mut order: Vec<&str> = Vec::new();
            let mut by_name: std::collections::HashMap<&str, Vec<&Polyline>> =
                std::collections::HashMap::new();
            for p in paths {
                let name = p.object.as_deref().unwrap_or("");
                by_name
                    .entry(name)
                    .or_insert_with(|| {
                        order.push(name);
                        Vec::new()
                    })
                    .push(p);
            }
            for name in order {
                let k = object_ids.get(name).copied().unwrap_or(0);
                let _ = writeln!(
                    s,
                    r#"<g id="{prefix}{id}-part{k}" inkscape:label="{}">"#,
                    escape(name)
                );
                for p in &by_name[name] {
                    let _ = writeln!(s, r#"<path d="{}"/>"#, path_data(p, u));
                }
                let _ = writeln!(s, "</g>");
            }
        } else {
            for p in paths {
                let _ = writeln!(s, r#"<path d="{}"/>"#, path_data(p, u));
            }
        }
        let _ = writeln!(s, "</g>");
    };
    let hw = options.hidden_width;
    match options.hidden {
        HiddenLines::Show => layer("hidden", hw, "#808080", None, &|p| !p.visible),
        _ => layer(
            "hidden",
            hw,
            &hex(options.hidden_color),
            Some(format!("{} {}", hw * 4.0, hw * 3.0)),
            &|p| !p.visible,
        ),
    }
    for kind in LineKind::DRAW_ORDER {
        layer(
            kind.name(),
            options.width(kind),
            &hex(options.color(kind)),
            None,
            &|p| p.visible && p.kind == kind,
        );
    }
}

/// The JSON document for `drawing` (see the README for its schema).
pub fn to_json(drawing: &Drawing) -> String {
    json_document(drawing, &json_polylines(drawing))
}

/// The JSON document with `stats.timings_ms.write` set to the time spent formatting it:
/// the polylines, which are nearly all of it, are formatted once, timed, and the rest
/// is put around them.
pub fn to_json_timed(drawing: &mut Drawing) -> String {
    let t = std::time::Instant::now();
    let polylines = json_polylines(drawing);
    drawing.stats.timings_ms.write = crate::util::ms(t.elapsed());
    json_document(drawing, &polylines)
}

/// The polylines as JSON, their image points in the drawing's unit.
fn json_polylines(drawing: &Drawing) -> String {
    if drawing.unit == Unit::Px {
        return serde_json::to_string(&drawing.polylines).expect("polylines always serialise");
    }
    let u = UnitScale::new(drawing.unit);
    let m = 10f64.powi(u.decimals as i32);
    let scaled: Vec<Polyline> = drawing
        .polylines
        .iter()
        .map(|p| Polyline {
            points: p
                .points
                .iter()
                .map(|q| q.map(|x| ((x as f64 * u.per_px * m).round() / m) as f32))
                .collect(),
            ..p.clone()
        })
        .collect();
    serde_json::to_string(&scaled).expect("polylines always serialise")
}

/// `drawing` as JSON, its polylines already formatted. Same keys, same order as the
/// derived `Serialize` of [`Drawing`].
fn json_document(drawing: &Drawing, polylines: &str) -> String {
    let camera = serde_json::to_string(&drawing.camera).expect("the camera always serialises");
    let stats = serde_json::to_string(&drawing.stats).expect("stats always serialise");
    let unit = serde_json::to_string(&drawing.unit).expect("the unit always serialises");
    let size = serde_json::to_string(&drawing.size).expect("the size always serialises");
    format!(
        "{{\"width\":{},\"height\":{},\"unit\":{unit},\"size\":{size},\"camera\":{camera},\"polylines\":{polylines},\"stats\":{stats}}}\n",
        drawing.width, drawing.height
    )
}

/// Held while a temporary output file exists (from its creation to its rename or
/// removal): [`interrupted`] takes it before the process ends, so an interrupt never
/// leaves a temporary file behind.
static WRITING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Ends the process for an interrupt (SIGINT, SIGTERM, Ctrl+C) with exit code 130,
/// once no output file is half written: a write under way finishes and is renamed into
/// place first (it takes milliseconds), and no new one starts. An existing output that
/// was not yet replaced stays as it was.
pub fn interrupted() -> ! {
    let _writing = WRITING.lock().unwrap_or_else(|e| e.into_inner());
    eprintln!("linework: interrupted");
    std::process::exit(130)
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed,
/// so a failed or interrupted write never leaves a partial or clobbered file. `-`
/// writes to stdout.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |source| Error::Write {
        path: path.to_owned(),
        source,
    };
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        return match out.write_all(bytes).and_then(|_| out.flush()) {
            // The reader closed the pipe (`| head`): it wants no more, which is not a
            // failure (as ripgrep ends).
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            r => r.map_err(err),
        };
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| err(std::io::Error::other("not a file name")))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let _writing = WRITING.lock().unwrap_or_else(|e| e.into_inner());
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// A `data:image/png;base64,…` URL for embedding PNG bytes in an SVG.
pub fn png_data_url(png: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(22 + png.len().div_ceil(3) * 4);
    s.push_str("data:image/png;base64,");
    for chunk in png.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Rasterises an SVG document (with system fonts for its text) to PNG bytes.
#[cfg(feature = "png")]
pub fn svg_to_png(svg: &str) -> std::result::Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    let mut options = usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("empty image")?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_document_equals_the_derived_serialisation() {
        let mesh = crate::mesh::shapes::to_mesh(&crate::mesh::shapes::unwelded_cuboid(
            glam::DVec3::ZERO,
            glam::DVec3::ONE,
        ));
        let model = crate::Model::new(&mesh, &Default::default()).unwrap();
        let mut d = model
            .draw(&Default::default(), &Default::default())
            .unwrap();
        // Byte for byte what serde derives for the whole Drawing.
        assert_eq!(to_json(&d), serde_json::to_string(&d).unwrap() + "\n");
        let timed = to_json_timed(&mut d);
        assert_eq!(timed, serde_json::to_string(&d).unwrap() + "\n");
    }

    #[test]
    fn base64_matches_the_rfc_examples() {
        for (input, out) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(
                png_data_url(input.as_bytes()),
                format!("data:image/png;base64,{out}")
            );
        }
    }

    #[test]
    fn numbers_have_at_most_two_decimals() {
        let mut s = String::new();
        for x in [1.0f32, 1.5, 1.005, -0.001, 123.456, 7.1] {
            num(&mut s, x);
            s.push(' ');
        }
        assert_eq!(s, "1 1.5 1 0 123.46 7.1 ");
    }
}
