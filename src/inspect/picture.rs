//! The inspection picture: every visible edge of a view coloured by its dihedral angle,
//! over a legend panel with the histogram, the threshold, the suggestion and swatches —
//! reusing the classify and visibility stages for the view.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::report::{angle_key, Report};
use crate::camera::Camera;
use crate::lines::classify::classify_every_edge;
use crate::lines::ids::Lines;
use crate::lines::visibility::{resolve, VisibilityOptions};
use crate::mesh::adjacency::EdgeTopology;
use crate::model::Model;

/// Colour of a dihedral angle on the perceptual viridis map (0° dark, 180° yellow).
pub fn angle_color(deg: f32) -> String {
    let c = colorous::VIRIDIS.eval_continuous((deg as f64 / 180.0).clamp(0.0, 1.0));
    format!("#{:02x}{:02x}{:02x}", c.r, c.g, c.b)
}

/// Colour of boundary edges in the picture.
pub const BOUNDARY_COLOR: &str = "#e41a1c";
/// Colour of non-manifold (and inconsistently wound) edges in the picture.
pub const NONMANIFOLD_COLOR: &str = "#ff7f00";
/// Height of the legend panel under the drawing, in pixels.
pub const PANEL_HEIGHT: u32 = 230;

/// The inspection picture: every visible edge of `model` seen by `camera`, coloured by
/// its dihedral angle; creases over the threshold thicker; boundary and non-manifold edges
/// in their own colours; hidden edges left out. Below the drawing, a panel with the
/// histogram (log scale, in the same colours), the threshold and the suggestion, and the
/// legend. The SVG is `camera.width` × (`camera.height` + [`PANEL_HEIGHT`]).
pub fn picture_svg(model: &Model, camera: &Camera, report: &Report) -> String {
    let groups = edge_paths(model, camera, report.crease_angle_deg);
    let (w, h) = (camera.width, camera.height);
    let total_h = h + PANEL_HEIGHT;
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{total_h}" viewBox="0 0 {w} {total_h}" font-family="DejaVu Sans, Verdana, sans-serif">"#
    );
    let _ = writeln!(s, "<title>linework inspect: {}</title>", xml(&report.file));
    let _ = writeln!(s, r#"<rect width="{w}" height="{total_h}" fill="white"/>"#);
    write_edges(&mut s, &groups);
    panel(&mut s, report, w, h);
    s.push_str("</svg>\n");
    s
}

/// Path data per (class, dihedral bin): class 0 a smooth edge, 1 a boundary, 2 a
/// non-manifold or inconsistent edge, 3 a crease; the bin is the whole degrees of the
/// dihedral angle (0 for classes 1 and 2).
type EdgeGroups = BTreeMap<(u8, u32), String>;

/// The visible pieces of every edge of `model` seen by `camera`, grouped by colour and
/// width (one `<path>` per group); creases at `threshold` degrees and above.
fn edge_paths(model: &Model, camera: &Camera, threshold: f32) -> EdgeGroups {
    let topo = &model.topology;
    let eye_outside = model.eye_outside(camera);
    let cls = classify_every_edge(topo, &model.mesh.positions, camera, threshold, &eye_outside);
    let options = VisibilityOptions::default();
    let lines = Lines::new(model.scene(), None, None);
    let vis = resolve(&lines, camera, &cls, &eye_outside, &options, None);

    let mut groups: EdgeGroups = Default::default();
    for piece in &vis.pieces {
        let e = topo.edges[piece.edge as usize];
        let (class, bin) = match e.topology {
            EdgeTopology::Boundary => (1u8, 0u32),
            EdgeTopology::NonManifold | EdgeTopology::Inconsistent => (2, 0),
            EdgeTopology::Manifold => {
                let a = topo.dihedral_deg[piece.edge as usize];
                (
                    if a >= threshold { 3 } else { 0 },
                    (a.floor() as u32).min(180),
                )
            }
        };
        let (p, q) = (
            model.mesh.positions[e.v[0] as usize],
            model.mesh.positions[e.v[1] as usize],
        );
        let a = camera.project(p.lerp(q, piece.t0)).0;
        let b = camera.project(p.lerp(q, piece.t1)).0;
        let d = groups.entry((class, bin)).or_default();
        let _ = write!(d, "M{:.1} {:.1}L{:.1} {:.1}", a.x, a.y, b.x, b.y);
    }
    groups
}

/// The `edges` group: one `<path>` per group of `groups`, in its colour and width.
fn write_edges(s: &mut String, groups: &EdgeGroups) {
    let _ = writeln!(s, r#"<g id="edges" fill="none" stroke-linecap="round">"#);
    // Thin smooth edges first, then creases, boundaries and non-manifold edges on top.
    for class in [0u8, 3, 1, 2] {
        for ((c, bin), d) in groups.iter().filter(|((c, _), _)| *c == class) {
            let (color, width) = match c {
                1 => (BOUNDARY_COLOR.to_owned(), 1.6),
                2 => (NONMANIFOLD_COLOR.to_owned(), 2.0),
                3 => (angle_color(*bin as f32), 1.6),
                _ => (angle_color(*bin as f32), 0.5),
            };
            let _ = writeln!(
                s,
                r#"<path stroke="{color}" stroke-width="{width}" d="{d}"/>"#
            );
        }
    }
    let _ = writeln!(s, "</g>");
}

/// `s` with `&`, `<` and `>` escaped for XML text.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The panel's histogram area: the x range of 0°–181° and the bars' top and bottom.
#[derive(Clone, Copy)]
struct PanelFrame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl PanelFrame {
    /// The frame in a panel `w` wide whose top edge is at `top`.
    fn new(w: u32, top: u32) -> PanelFrame {
        let (x0, x1) = (50.0, w as f64 - 30.0);
        let (y0, y1) = (top as f64 + 30.0, top as f64 + 150.0); // bar area
        PanelFrame { x0, x1, y0, y1 }
    }

    /// The x of the angle `deg`.
    fn x(&self, deg: f64) -> f64 {
        self.x0 + (self.x1 - self.x0) * deg / 181.0
    }

    /// The width of a one-degree bin.
    fn bin_width(&self) -> f64 {
        (self.x1 - self.x0) / 181.0
    }
}

/// The legend panel: histogram bars (log scale) coloured like the edges, the threshold,
/// the suggestion, and swatches.
fn panel(s: &mut String, r: &Report, w: u32, top: u32) {
    let f = PanelFrame::new(w, top);
    let x0 = f.x0;
    let _ = writeln!(s, r##"<g id="legend" font-size="12" fill="#222">"##);
    let _ = writeln!(
        s,
        r##"<line x1="0" y1="{top}" x2="{w}" y2="{top}" stroke="#888"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="{x0}" y="{}">dihedral angle histogram ({} interior edges, log scale)</text>"#,
        top + 18,
        r.edges.interior
    );
    histogram_bars(s, r, f);
    colour_axis(s, f);
    angle_marks(s, r, f);
    swatches(s, r, f);
    let _ = writeln!(s, "</g>");
}

/// One bar per non-empty degree of the histogram, its height on a log scale.
fn histogram_bars(s: &mut String, r: &Report, f: PanelFrame) {
    let PanelFrame { y0, y1, .. } = f;
    let max = r
        .dihedral_histogram_deg
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let bw = f.bin_width();
    for (i, &n) in r.dihedral_histogram_deg.iter().enumerate() {
        if n == 0 {
            continue;
        }
        let frac = (1.0 + (n as f64).ln()) / (1.0 + max.ln());
        let hgt = (y1 - y0) * frac;
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
            f.x(i as f64),
            y1 - hgt,
            bw.max(0.5),
            hgt,
            angle_color(i as f32)
        );
    }
}

/// The colour bar as the x axis, with ticks every 30°.
fn colour_axis(s: &mut String, f: PanelFrame) {
    let y1 = f.y1;
    let bw = f.bin_width();
    for i in 0..181 {
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="8" fill="{}"/>"#,
            f.x(i as f64),
            y1 + 2.0,
            bw + 0.3,
            angle_color(i as f32)
        );
    }
    for deg in (0..=180).step_by(30) {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{deg}°</text>"#,
            f.x(deg as f64),
            y1 + 24.0
        );
    }
}

/// The threshold (solid) and suggestion (dashed) markers with their crease counts, or
/// the note that nothing is suggested.
fn angle_marks(s: &mut String, r: &Report, f: PanelFrame) {
    let PanelFrame { x0, y0, y1, .. } = f;
    // Threshold (solid) and suggestion (dashed) markers; the lower one's label goes to
    // the left of its line, the higher one's to the right, so they never cross.
    let mut marks = vec![(r.crease_angle_deg, "threshold", "")];
    match r.suggested_crease_angle_deg {
        Some(a) => marks.push((a, "suggested", r#" stroke-dasharray="4 3""#)),
        None => {
            let _ = writeln!(
                s,
                r#"<text x="{x0}" y="{:.1}">no suggested crease angle: no clear valley in the histogram</text>"#,
                y1 + 44.0
            );
        }
    }
    let lowest = marks.iter().map(|m| m.0).fold(f32::INFINITY, f32::min);
    for (k, (a, label, dash)) in marks.iter().enumerate() {
        let left = marks.len() > 1
            && *a == lowest
            && k == marks.iter().position(|m| m.0 == lowest).unwrap();
        let (tx, anchor) = if left {
            (f.x(*a as f64) - 4.0, "end")
        } else {
            (f.x(*a as f64) + 4.0, "start")
        };
        let _ = writeln!(
            s,
            r#"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="black" stroke-width="1.5"{dash}/><text x="{3:.1}" y="{4:.1}" text-anchor="{anchor}">{label} {5}° ({6} creases)</text>"#,
            f.x(*a as f64),
            y0 - 6.0,
            y1 + 10.0,
            tx,
            y0 + 4.0 + 14.0 * k as f64,
            angle_key(*a),
            r.creases_at(*a).unwrap_or(0)
        );
    }
}

/// The swatches: a smooth edge, a crease, a boundary and a non-manifold edge, with
/// their counts.
fn swatches(s: &mut String, r: &Report, f: PanelFrame) {
    let PanelFrame { x0, y1, .. } = f;
    let ly = y1
        + if r.suggested_crease_angle_deg.is_some() {
            44.0
        } else {
            62.0
        };
    let sw = |s: &mut String, x: f64, color: &str, width: f64, label: &str| {
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="{color}" stroke-width="{width}"/><text x="{2:.1}" y="{3:.1}">{label}</text>"#,
            ly - 4.0,
            x + 24.0,
            x + 30.0,
            ly
        );
    };
    sw(
        s,
        x0,
        &angle_color(20.0),
        0.8,
        "edge (colour: dihedral angle)",
    );
    sw(
        s,
        x0 + 230.0,
        &angle_color(90.0),
        2.0,
        &format!("≥ {}°: crease", angle_key(r.crease_angle_deg)),
    );
    sw(
        s,
        x0 + 390.0,
        BOUNDARY_COLOR,
        2.0,
        &format!("boundary ({})", r.edges.boundary),
    );
    sw(
        s,
        x0 + 540.0,
        NONMANIFOLD_COLOR,
        2.0,
        &format!(
            "non-manifold ({})",
            r.edges.nonmanifold + r.edges.inconsistent
        ),
    );
}
