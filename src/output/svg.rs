//! A [`Drawing`] as a layered SVG document, and PNG bytes in and out of SVG.
//!
//! The SVG has one Inkscape layer (`<g>`) per kind — `silhouette`, `boundary`, `crease` —
//! plus `hidden` (or, with hidden-line levels, `hidden-N` … `hidden-1`), drawn first so
//! visible lines lie on top; one `<path>` per polyline with
//! coordinates rounded to 2 decimals; round caps and joins.

use std::fmt::Write as _;

use super::numbers::{fmt_num, num_with, UnitScale};
use super::style::{hex, SvgOptions};
use crate::camera::Unit;
use crate::drawing::{hidden_layers, Drawing, HiddenLines, LineKind, Polyline};

/// The `d` attribute of `p`'s `<path>`, its points in the unit `u`.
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

/// `s` with the characters XML gives a meaning (`&`, `<`, `>`, `"`) escaped.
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
    for (name, level) in hidden_layers(drawing.hidden_levels) {
        let in_layer = |p: &Polyline| !p.visible && (level.is_none() || p.qi == level);
        match options.hidden {
            HiddenLines::Show => layer(name, hw, "#808080", None, &in_layer),
            _ => layer(
                name,
                hw,
                &hex(options.hidden_color),
                Some(format!("{} {}", hw * 4.0, hw * 3.0)),
                &in_layer,
            ),
        }
    }
    for kind in LineKind::DRAW_ORDER {
        if !kind.always_layered() && !drawing.polylines.iter().any(|p| p.kind == kind) {
            continue;
        }
        layer(
            kind.name(),
            options.width(kind),
            &hex(options.color(kind)),
            None,
            &|p| p.visible && p.kind == kind,
        );
    }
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
}
