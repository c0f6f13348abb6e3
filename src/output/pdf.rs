//! Drawings and sheets as PDF (`draw -o out.pdf`, `sheet -o sheet.pdf`): the SVG's
//! layers, widths, dashes, caps, joins and colours as vector paths, each layer an
//! optional content group (a layer in PDF viewers and Inkscape). One SVG px is 0.75 pt
//! (1/96 in), so the page has the size a browser gives the SVG; stroke widths are in the
//! drawing's unit.

use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Finish, Name, Pdf, Rect, Ref, Str, TextStr};

use crate::camera::Unit;
use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::drawing::{hidden_layers, Drawing, Polyline};
use crate::output::sheet::{Mark, Sheet};
use crate::output::style::SvgOptions;

/// Points per SVG px.
pub const PT_PER_PX: f32 = 0.75;

/// The PDF document for `drawing`.
pub fn to_pdf(drawing: &Drawing, options: &SvgOptions) -> Vec<u8> {
    let px = drawing.unit.px();
    document(
        [drawing.size[0] * px, drawing.size[1] * px],
        drawing.unit,
        &[(drawing, [0.0, 0.0])],
        &[],
        options,
    )
}

/// The PDF document for `sheet`: its views' layers, then the frame and the text.
pub fn sheet_to_pdf(sheet: &Sheet, options: &SvgOptions) -> Vec<u8> {
    let px = sheet.unit.px();
    let placed: Vec<(&Drawing, [f64; 2])> = sheet
        .views
        .iter()
        .map(|v| (&v.drawing, [v.origin[0] * px, v.origin[1] * px]))
        .collect();
    document(
        [sheet.size[0] * px, sheet.size[1] * px],
        sheet.unit,
        &placed,
        &sheet.marks(),
        options,
    )
}

/// One optional content group: a kind's lines in every placed drawing, or the marks.
struct Layer<'a> {
    name: &'static str,
    width: f32,
    color: [f32; 3],
    dash: Option<[f32; 2]>,
    /// Per placed drawing, its lines in this layer.
    lines: Vec<Vec<&'a Polyline>>,
}

/// A page of `size` px holding `placed` drawings (each at its origin, px) and `marks`
/// (in `unit`).
fn document(
    size: [f64; 2],
    unit: Unit,
    placed: &[(&Drawing, [f64; 2])],
    marks: &[Mark],
    options: &SvgOptions,
) -> Vec<u8> {
    let (w, h) = (size[0] as f32, size[1] as f32);
    let px = unit.px() as f32;
    let mut pdf = Pdf::new();
    let catalog = Ref::new(1);
    let pages = Ref::new(2);
    let page = Ref::new(3);
    let content_id = Ref::new(4);
    let info = Ref::new(5);
    let font = Ref::new(6);
    let first_layer = 7;

    // The layers, in drawing order (as in the SVG).
    let select = |f: &dyn Fn(&Polyline) -> bool| -> Vec<Vec<&Polyline>> {
        placed
            .iter()
            .map(|(d, _)| d.polylines.iter().filter(|p| f(p)).collect())
            .collect()
    };
    let hw = options.hidden_width;
    // The placed drawings of a sheet share one setting; a single drawing has its own.
    let levels = placed
        .iter()
        .map(|(d, _)| d.hidden_levels)
        .max()
        .unwrap_or(0);
    let mut layers: Vec<Layer> = hidden_layers(levels)
        .into_iter()
        .map(|(name, level)| Layer {
            name,
            width: hw,
            color: match options.hidden {
                HiddenLines::Show => [0.5019608; 3],
                _ => options.hidden_color,
            },
            dash: (options.hidden != HiddenLines::Show).then_some([hw * 4.0, hw * 3.0]),
            lines: select(&|p| !p.visible && (level.is_none() || p.qi == level)),
        })
        .collect();
    for kind in LineKind::DRAW_ORDER {
        let drawn = placed
            .iter()
            .any(|(d, _)| d.polylines.iter().any(|p| p.kind == kind));
        if !kind.always_layered() && !drawn {
            continue;
        }
        layers.push(Layer {
            name: kind.name(),
            width: options.width(kind),
            color: options.color(kind),
            dash: None,
            lines: select(&|p| p.visible && p.kind == kind),
        });
    }
    let mut names: Vec<&str> = layers.iter().map(|l| l.name).collect();
    if !marks.is_empty() {
        names.extend(["frame", "text"]);
    }
    let layer_ref = |k: usize| Ref::new(first_layer + k as i32);

    {
        let mut cat = pdf.catalog(catalog);
        cat.pages(pages);
        let mut oc = cat.insert(Name(b"OCProperties")).dict();
        oc.insert(Name(b"OCGs"))
            .array()
            .items((0..names.len()).map(layer_ref));
        let mut d = oc.insert(Name(b"D")).dict();
        d.insert(Name(b"Order"))
            .array()
            .items((0..names.len()).rev().map(layer_ref));
        d.insert(Name(b"ON"))
            .array()
            .items((0..names.len()).map(layer_ref));
    }
    pdf.pages(pages).kids([page]).count(1);
    {
        let mut p = pdf.page(page);
        p.media_box(Rect::new(0.0, 0.0, w * PT_PER_PX, h * PT_PER_PX));
        p.parent(pages);
        p.contents(content_id);
        let mut res = p.resources();
        res.fonts().pair(Name(b"F1"), font);
        let mut props = res.insert(Name(b"Properties")).dict();
        for k in 0..names.len() {
            props.pair(Name(format!("L{k}").as_bytes()), layer_ref(k));
        }
    }
    for (k, name) in names.iter().enumerate() {
        let mut ocg = pdf.indirect(layer_ref(k)).dict();
        ocg.pair(Name(b"Type"), Name(b"OCG"));
        ocg.pair(Name(b"Name"), TextStr(name));
        ocg.finish();
    }
    pdf.type1_font(font).base_font(Name(b"Helvetica"));
    pdf.document_info(info)
        .title(TextStr(&options.title))
        .creator(TextStr("linework"));

    let mut c = Content::new();
    // SVG px, y down.
    c.transform([PT_PER_PX, 0.0, 0.0, -PT_PER_PX, 0.0, h * PT_PER_PX]);
    c.set_line_cap(LineCapStyle::RoundCap);
    c.set_line_join(LineJoinStyle::RoundJoin);
    for (k, layer) in layers.iter().enumerate() {
        c.begin_marked_content_with_properties(Name(b"OC"))
            .properties_named(Name(format!("L{k}").as_bytes()));
        if layer.lines.iter().any(|l| !l.is_empty()) {
            c.save_state();
            c.set_line_width(layer.width * px);
            let [r, g, b] = layer.color;
            c.set_stroke_rgb(r, g, b);
            if let Some(dash) = layer.dash {
                c.set_dash_pattern(dash.map(|d| d * px), 0.0);
            }
            for (lines, (_, origin)) in layer.lines.iter().zip(placed) {
                let [ox, oy] = origin.map(|o| o as f32);
                for p in lines {
                    let mut pts = p.points.iter();
                    let Some(first) = pts.next() else { continue };
                    c.move_to(first[0] + ox, first[1] + oy);
                    for q in pts {
                        c.line_to(q[0] + ox, q[1] + oy);
                    }
                    if p.closed {
                        c.close_path();
                    }
                    c.stroke();
                }
            }
            c.restore_state();
        }
        c.end_marked_content();
    }
    if !marks.is_empty() {
        write_marks(&mut c, marks, px, layers.len());
    }
    pdf.stream(content_id, &c.finish());
    pdf.finish()
}

/// The sheet's frame (layer `first`) and text (layer `first + 1`); `px` pixels per unit.
fn write_marks(c: &mut Content, marks: &[Mark], px: f32, first: usize) {
    let at = |p: [f64; 2]| (p[0] as f32 * px, p[1] as f32 * px);
    c.begin_marked_content_with_properties(Name(b"OC"))
        .properties_named(Name(format!("L{first}").as_bytes()));
    c.save_state();
    c.set_stroke_rgb(0.0, 0.0, 0.0);
    for m in marks {
        match m {
            Mark::Lines {
                points,
                closed,
                width,
            } => {
                c.set_line_width(*width as f32 * px);
                let (x, y) = at(points[0]);
                c.move_to(x, y);
                for &q in &points[1..] {
                    let (x, y) = at(q);
                    c.line_to(x, y);
                }
                if *closed {
                    c.close_path();
                }
                c.stroke();
            }
            Mark::Circle {
                centre,
                radius,
                width,
            } => {
                // Four cubic Béziers.
                c.set_line_width(*width as f32 * px);
                let (x, y) = at(*centre);
                let r = *radius as f32 * px;
                let k = 0.552_284_8 * r;
                c.move_to(x + r, y);
                c.cubic_to(x + r, y + k, x + k, y + r, x, y + r);
                c.cubic_to(x - k, y + r, x - r, y + k, x - r, y);
                c.cubic_to(x - r, y - k, x - k, y - r, x, y - r);
                c.cubic_to(x + k, y - r, x + r, y - k, x + r, y);
                c.close_path();
                c.stroke();
            }
            Mark::Text { .. } => {}
        }
    }
    c.restore_state();
    c.end_marked_content();
    c.begin_marked_content_with_properties(Name(b"OC"))
        .properties_named(Name(format!("L{}", first + 1).as_bytes()));
    for m in marks {
        if let Mark::Text {
            at: p,
            size,
            centred,
            text,
        } = m
        {
            let size = *size as f32 * px;
            let (mut x, y) = at(*p);
            if *centred {
                x -= helvetica_width(text) * size / 2.0;
            }
            c.begin_text();
            c.set_font(Name(b"F1"), size);
            // Text is drawn y up: flip it back in the y-down page.
            c.set_text_matrix([1.0, 0.0, 0.0, -1.0, x, y]);
            let latin1: Vec<u8> = text
                .chars()
                .map(|ch| u8::try_from(ch as u32).unwrap_or(b'?'))
                .collect();
            c.show(Str(&latin1));
            c.end_text();
        }
    }
    c.end_marked_content();
}

/// The width of `text` in Helvetica, in ems (its AFM widths for capitals, digits and
/// common marks; 0.556 for the rest).
fn helvetica_width(text: &str) -> f32 {
    text.chars()
        .map(|ch| match ch {
            'I' => 0.278,
            'J' => 0.5,
            'M' => 0.833,
            'W' => 0.944,
            'A' | 'B' | 'E' | 'K' | 'P' | 'S' | 'V' | 'X' | 'Y' => 0.667,
            'C' | 'D' | 'H' | 'N' | 'R' | 'U' => 0.722,
            'F' | 'T' | 'Z' => 0.611,
            'G' | 'O' | 'Q' => 0.778,
            'L' => 0.556,
            ' ' | '.' | ',' | ':' => 0.278,
            '-' => 0.333,
            _ => 0.556,
        })
        .sum()
}
