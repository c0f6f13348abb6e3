//! Building instructions as SVG pages or one PDF (`linework steps`).
//!
//! In: the [`InstructionPage`]s of [`crate::instructions::layout`]. Out: per page an SVG
//! with the layers `tone` (where a fill is given), `built` (the model so far, light), `new` (the step's new parts,
//! heavy), `callouts` (each new part alone), `frame` (the callout box and colour
//! swatches) and `text`; or one PDF with a page each, the same strokes and texts (and the
//! tone as an image beneath).
//! Everything is in px (1/96 in); the PDF's pages are the paper's size (0.75 pt per px).

use std::fmt::Write as _;

use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref, Str, TextStr};

use crate::drawing::Polyline;
use crate::instructions::layout::{InstructionPage, Label, Placed};
use crate::output::numbers::fmt_num;
use crate::output::pdf::PT_PER_PX;
use crate::output::style::hex;
use crate::output::svg::escape;

/// Stroke widths (px) and colours of the instructions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStyle {
    /// The parts a step adds.
    pub new_width: f32,
    /// The model built before the step.
    pub built_width: f32,
    /// Its colour.
    pub built_color: [f32; 3],
    /// The parts drawn alone, and the cover.
    pub part_width: f32,
}

impl Default for StepStyle {
    fn default() -> Self {
        StepStyle {
            new_width: 2.2,
            built_width: 1.0,
            built_color: [0.55; 3],
            part_width: 1.3,
        }
    }
}

/// A layer of strokes: its name, width, colour and polylines (each with its origin).
struct Layer<'a> {
    name: &'static str,
    width: f32,
    color: [f32; 3],
    lines: Vec<(&'a Polyline, [f64; 2])>,
}

/// The stroke layers of `page`, in drawing order.
fn layers<'a>(page: &'a InstructionPage, style: &StepStyle) -> Vec<Layer<'a>> {
    let visible = |p: &'a Placed| {
        p.drawing
            .polylines
            .iter()
            .filter(|l| l.visible)
            .map(move |l| (l, p.origin))
    };
    let (new, built): (Vec<_>, Vec<_>) =
        visible(&page.main).partition(|(l, _)| page.is_new(l.object.as_deref()));
    let black = [0.0; 3];
    let (built_width, built_color) = match &page.step {
        Some(_) => (style.built_width, style.built_color),
        None => (style.part_width, black),
    };
    vec![
        Layer {
            name: "built",
            width: built_width,
            color: built_color,
            lines: built,
        },
        Layer {
            name: "new",
            width: style.new_width,
            color: black,
            lines: new,
        },
        Layer {
            name: "callouts",
            width: style.part_width,
            color: black,
            lines: page
                .callouts
                .iter()
                .flat_map(|c| visible(&c.placed))
                .collect(),
        },
    ]
}

/// One page as an SVG document, with a raster `tone` beneath the model where given (a
/// `data:` URL of a PNG of the main drawing's size).
pub fn page_to_svg(
    page: &InstructionPage,
    style: &StepStyle,
    title: &str,
    tone: Option<&str>,
) -> String {
    let n = |x: f64| fmt_num(x, 3);
    let [w, h] = page.size;
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="{}" height="{}" viewBox="0 0 {} {}">"#,
        n(w),
        n(h),
        n(w),
        n(h)
    );
    let _ = writeln!(s, "<title>{}</title>", escape(title));
    let what = page
        .step
        .as_ref()
        .map_or("cover".to_owned(), |_| format!("step {}", page.label));
    let _ = writeln!(s, "<desc>linework building instructions, {what}</desc>");
    if let Some(url) = tone {
        let [x, y] = page.main.origin;
        let [dw, dh] = page.main.drawing.size;
        let _ = writeln!(
            s,
            r#"<g id="tone" inkscape:groupmode="layer" inkscape:label="tone"><image x="{}" y="{}" width="{}" height="{}" preserveAspectRatio="none" href="{url}" xlink:href="{url}"/></g>"#,
            n(x),
            n(y),
            n(dw),
            n(dh)
        );
    }
    for layer in layers(page, style) {
        let _ = writeln!(
            s,
            r#"<g id="{0}" inkscape:groupmode="layer" inkscape:label="{0}" fill="none" stroke="{1}" stroke-width="{2}" stroke-linecap="round" stroke-linejoin="round">"#,
            layer.name,
            hex(layer.color),
            layer.width
        );
        for (p, o) in &layer.lines {
            let _ = writeln!(s, r#"<path d="{}"/>"#, path_data(p, *o));
        }
        let _ = writeln!(s, "</g>");
    }
    let _ = writeln!(
        s,
        r##"<g id="frame" inkscape:groupmode="layer" inkscape:label="frame" fill="none" stroke="#000000" stroke-width="1">"##
    );
    if let Some([x, y, bw, bh]) = page.callout_box {
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" rx="6"/>"#,
            n(x),
            n(y),
            n(bw),
            n(bh)
        );
    }
    for c in &page.callouts {
        if let Some(([x, y, side], rgb)) = c.swatch {
            let _ = writeln!(
                s,
                r#"<rect x="{}" y="{}" width="{2}" height="{2}" fill="{3}" stroke-width="0.5"/>"#,
                n(x),
                n(y),
                n(side),
                hex(rgb)
            );
        }
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(
        s,
        r##"<g id="text" inkscape:groupmode="layer" inkscape:label="text" fill="#000000" font-family="Helvetica, Arial, DejaVu Sans, sans-serif">"##
    );
    for l in labels(page) {
        let weight = if l.bold { r#" font-weight="bold""# } else { "" };
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="{}"{weight}>{}</text>"#,
            n(l.at[0]),
            n(l.at[1]),
            n(l.size),
            escape(&l.text)
        );
    }
    let _ = writeln!(s, "</g>");
    s.push_str("</svg>\n");
    s
}

/// Every text of `page`: its own, then the callouts'.
fn labels(page: &InstructionPage) -> impl Iterator<Item = &Label> {
    page.labels
        .iter()
        .chain(page.callouts.iter().map(|c| &c.label))
}

/// The `d` of polyline `p` placed at `origin`.
fn path_data(p: &Polyline, origin: [f64; 2]) -> String {
    let mut d = String::with_capacity(p.points.len() * 14);
    for (i, q) in p.points.iter().enumerate() {
        let _ = write!(
            d,
            "{}{} {}",
            if i == 0 { 'M' } else { 'L' },
            fmt_num(q[0] as f64 + origin[0], 2),
            fmt_num(q[1] as f64 + origin[1], 2)
        );
    }
    if p.closed {
        d.push('Z');
    }
    d
}

/// A raster tone beneath a page's model: `width × height` RGBA8 pixels, the main
/// drawing's size.
pub struct ToneImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes, not premultiplied.
    pub rgba: Vec<u8>,
}

/// Every page in one PDF document, a page each; `tones[k]`, where given, beneath page
/// `k`'s model (an image with its alpha as a soft mask).
pub fn pages_to_pdf(
    pages: &[InstructionPage],
    style: &StepStyle,
    title: &str,
    tones: &[Option<ToneImage>],
) -> Vec<u8> {
    let mut pdf = Pdf::new();
    let (catalog, tree, info, regular, bold) = (
        Ref::new(1),
        Ref::new(2),
        Ref::new(3),
        Ref::new(4),
        Ref::new(5),
    );
    // Per page: the page, its content, its tone image and the image's mask.
    let page_ref = |k: usize| Ref::new(6 + 4 * k as i32);
    let content_ref = |k: usize| Ref::new(7 + 4 * k as i32);
    let image_ref = |k: usize| Ref::new(8 + 4 * k as i32);
    let mask_ref = |k: usize| Ref::new(9 + 4 * k as i32);
    pdf.catalog(catalog).pages(tree);
    pdf.pages(tree)
        .kids((0..pages.len()).map(page_ref))
        .count(pages.len() as i32);
    pdf.type1_font(regular).base_font(Name(b"Helvetica"));
    pdf.type1_font(bold).base_font(Name(b"Helvetica-Bold"));
    pdf.document_info(info)
        .title(TextStr(title))
        .creator(TextStr("linework"));
    for (k, page) in pages.iter().enumerate() {
        let [w, h] = page.size.map(|x| x as f32);
        let tone = tones.get(k).and_then(Option::as_ref);
        {
            let mut p = pdf.page(page_ref(k));
            p.media_box(Rect::new(0.0, 0.0, w * PT_PER_PX, h * PT_PER_PX));
            p.parent(tree);
            p.contents(content_ref(k));
            let mut res = p.resources();
            if tone.is_some() {
                res.x_objects().pair(Name(b"Im1"), image_ref(k));
            }
            let mut fonts = res.fonts();
            fonts.pair(Name(b"F1"), regular);
            fonts.pair(Name(b"F2"), bold);
        }
        if let Some(t) = tone {
            write_tone(&mut pdf, t, image_ref(k), mask_ref(k));
        }
        pdf.stream(content_ref(k), &page_content(page, style, tone.is_some()));
    }
    pdf.finish()
}

/// The tone image `t` as an RGB image XObject with its alpha as a soft mask, both
/// deflated.
fn write_tone(pdf: &mut Pdf, t: &ToneImage, image: Ref, mask: Ref) {
    let rgb: Vec<u8> = t.rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let alpha: Vec<u8> = t.rgba.chunks(4).map(|p| p[3]).collect();
    let deflate = |data: &[u8]| miniz_oxide::deflate::compress_to_vec_zlib(data, 6);
    let (rgb, alpha) = (deflate(&rgb), deflate(&alpha));
    let mut x = deflated_image(pdf, image, t, &rgb);
    x.color_space().device_rgb();
    x.s_mask(mask);
    x.finish();
    deflated_image(pdf, mask, t, &alpha)
        .color_space()
        .device_gray();
}

/// An 8-bit image XObject `id` of `t`'s size over the deflated `data`; its colour space
/// is the caller's to set.
fn deflated_image<'a>(
    pdf: &'a mut Pdf,
    id: Ref,
    t: &ToneImage,
    data: &'a [u8],
) -> pdf_writer::writers::ImageXObject<'a> {
    let mut x = pdf.image_xobject(id, data);
    x.filter(Filter::FlateDecode);
    x.width(t.width as i32);
    x.height(t.height as i32);
    x.bits_per_component(8);
    x
}

/// The content stream of one page (`tone`: its image `Im1` beneath the model).
fn page_content(page: &InstructionPage, style: &StepStyle, tone: bool) -> Vec<u8> {
    let h = page.size[1] as f32;
    let mut c = Content::new();
    c.transform([PT_PER_PX, 0.0, 0.0, -PT_PER_PX, 0.0, h * PT_PER_PX]);
    if tone {
        // The image's unit square, its top row at the drawing's top (y down here).
        let ([x, y], [dw, dh]) = (page.main.origin, page.main.drawing.size);
        c.save_state();
        c.transform([dw as f32, 0.0, 0.0, -dh as f32, x as f32, (y + dh) as f32]);
        c.x_object(Name(b"Im1"));
        c.restore_state();
    }
    c.set_line_cap(LineCapStyle::RoundCap);
    c.set_line_join(LineJoinStyle::RoundJoin);
    for layer in layers(page, style) {
        c.set_line_width(layer.width);
        let [r, g, b] = layer.color;
        c.set_stroke_rgb(r, g, b);
        for (p, o) in &layer.lines {
            let at = |q: &[f32; 2]| (q[0] + o[0] as f32, q[1] + o[1] as f32);
            let Some(first) = p.points.first() else {
                continue;
            };
            let (x, y) = at(first);
            c.move_to(x, y);
            for q in &p.points[1..] {
                let (x, y) = at(q);
                c.line_to(x, y);
            }
            if p.closed {
                c.close_path();
            }
            c.stroke();
        }
    }
    c.set_stroke_rgb(0.0, 0.0, 0.0);
    c.set_line_width(1.0);
    if let Some([x, y, w, h]) = page.callout_box {
        c.rect(x as f32, y as f32, w as f32, h as f32);
        c.stroke();
    }
    c.set_line_width(0.5);
    for cl in &page.callouts {
        if let Some(([x, y, side], [r, g, b])) = cl.swatch {
            c.set_fill_rgb(r, g, b);
            c.rect(x as f32, y as f32, side as f32, side as f32);
            c.fill_nonzero_and_stroke();
        }
    }
    c.set_fill_rgb(0.0, 0.0, 0.0);
    for l in labels(page) {
        c.begin_text();
        c.set_font(Name(if l.bold { b"F2" } else { b"F1" }), l.size as f32);
        // Text is drawn y up: flipped back in the y-down page.
        c.set_text_matrix([1.0, 0.0, 0.0, -1.0, l.at[0] as f32, l.at[1] as f32]);
        let latin1: Vec<u8> = l
            .text
            .chars()
            .map(|ch| if ch.is_ascii() { ch as u8 } else { b'?' })
            .collect();
        c.show(Str(&latin1));
        c.end_text();
    }
    c.finish().to_vec()
}
