//! Real units, scales and paper (`--units`, `--scale`, `--paper`), and sheets of views.

use std::path::Path;

use glam::DVec3;
use linework::shapes::{cuboid, to_obj};

use crate::util::*;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A cube of side `side` at the origin's corner, as an OBJ file in `dir`.
fn cube_file(dir: &Path, side: f64) -> std::path::PathBuf {
    let path = dir.join("cube.obj");
    let obj = to_obj(
        &[cuboid("cube", DVec3::ZERO, DVec3::splat(side))],
        "# test cube",
    );
    std::fs::write(&path, obj).unwrap();
    path
}

/// The attribute `name="…"` of the first element that has it.
fn attr<'a>(svg: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let at = svg.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
    &svg[at..at + svg[at..].find('"').unwrap()]
}

/// Every coordinate pair of the SVG's paths in `layer`.
fn layer_points(svg: &str, layer: &str) -> Vec<[f64; 2]> {
    let start = svg
        .find(&format!("<g id=\"{layer}\""))
        .unwrap_or_else(|| panic!("no layer {layer}"));
    let body = &svg[start..start + svg[start..].find("</g>").unwrap()];
    let mut out = Vec::new();
    for d in body.split("<path d=\"").skip(1) {
        let d = &d[..d.find('"').unwrap()];
        let nums: Vec<f64> = d
            .split(['M', 'L', 'Z', ' '])
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().unwrap())
            .collect();
        out.extend(nums.chunks(2).map(|c| [c[0], c[1]]));
    }
    out
}

fn bounds(points: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

#[test]
fn a_ten_unit_cube_at_scale_two_is_a_twenty_millimetre_square() {
    let dir = tempfile::tempdir().unwrap();
    let cube = cube_file(dir.path(), 10.0);
    let svg_path = dir.path().join("c.svg");
    let args = |out: &Path| {
        linework(&[
            "draw",
            s(&cube),
            "--view",
            "front",
            "--units",
            "mm",
            "--scale",
            "2",
            "-o",
            s(out),
        ])
    };
    let o = args(&svg_path);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    // Sized to the view: 20 mm and the default 5 mm margin on each side.
    assert_eq!(attr(&svg, "width"), "30mm");
    assert_eq!(attr(&svg, "height"), "30mm");
    assert_eq!(attr(&svg, "viewBox"), "0 0 30 30");
    let (lo, hi) = bounds(&layer_points(&svg, "silhouette"));
    for k in 0..2 {
        assert_close(hi[k] - lo[k], 20.0, 1e-3, "side in mm");
        assert_close((hi[k] + lo[k]) / 2.0, 15.0, 1e-3, "centred on the target");
    }
    // ISO 128 pen widths.
    let silhouette = &svg[svg.find(r#"<g id="silhouette""#).unwrap()..];
    assert_eq!(attr(silhouette, "stroke-width"), "0.7");

    // The JSON says the same in the same unit.
    let json_path = dir.path().join("c.json");
    assert!(args(&json_path).status.success());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(j["unit"], "mm");
    assert_eq!(j["size"], serde_json::json!([30.0, 30.0]));
    assert_eq!(j["camera"]["scale"], 2.0);
    let pts: Vec<[f64; 2]> = j["polylines"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["points"].as_array().unwrap().clone())
        .map(|q| [q[0].as_f64().unwrap(), q[1].as_f64().unwrap()])
        .collect();
    let (lo, hi) = bounds(&pts);
    assert_close(hi[0] - lo[0], 20.0, 1e-3, "JSON side in mm");

    // The PDF page is 30 mm = 85.04 pt, the square 20 mm = 56.69 pt.
    let pdf_path = dir.path().join("c.pdf");
    assert!(args(&pdf_path).status.success());
    let pdf = std::fs::read(&pdf_path).unwrap();
    let text = String::from_utf8_lossy(&pdf);
    let media = &text[text.find("/MediaBox [").unwrap() + 11..];
    let media: Vec<f64> = media[..media.find(']').unwrap()]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_close(media[2], 30.0 * 72.0 / 25.4, 1e-2, "page width in pt");
    if require_program(
        "a_ten_unit_cube_at_scale_two_is_a_twenty_millimetre_square",
        "pdftoppm",
        "poppler-utils",
    ) {
        // Rasterised at 254 dpi (10 px per mm): the ink spans 20 mm = 200 px plus the
        // 0.7 mm stroke.
        let png = dir.path().join("c");
        let st = std::process::Command::new("pdftoppm")
            .args(["-png", "-r", "254", "-singlefile", s(&pdf_path), s(&png)])
            .status()
            .unwrap();
        assert!(st.success());
        let pix = decode_png(&dir.path().join("c.png"));
        let (w, h) = (pix.width() as usize, pix.height() as usize);
        let dark = |x: usize, y: usize| pix.pixel(x as u32, y as u32).unwrap().red() < 128;
        let cols: Vec<usize> = (0..w).filter(|&x| (0..h).any(|y| dark(x, y))).collect();
        let span = (cols[cols.len() - 1] - cols[0] + 1) as f64;
        assert!(
            (span - 207.0).abs() <= 3.0,
            "ink spans {span} px at 10 px/mm"
        );
    }
}

#[test]
fn paper_picks_the_largest_standard_scale_that_fits() {
    let dir = tempfile::tempdir().unwrap();
    // A 30-unit cube. A4 landscape leaves 277 × 190 mm within its 10 mm margins: 6.3
    // mm per unit fit, so 5:1. A5 portrait leaves 128 mm across: 4.3, so 2:1. Letter is
    // in inches: 7.71 in across, 0.257 in per unit, so 1:5.
    let cube = cube_file(dir.path(), 30.0);
    for (paper, scale, size) in [
        ("A4,landscape", 5.0, [297.0, 210.0]),
        ("A5", 2.0, [148.0, 210.0]),
        ("letter", 0.2, [8.5, 11.0]),
    ] {
        let out = dir.path().join("p.json");
        let o = linework(&[
            "draw",
            s(&cube),
            "--view",
            "front",
            "--paper",
            paper,
            "-o",
            s(&out),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let got = j["camera"]["scale"].as_f64().unwrap();
        assert_close(got, scale, scale * 1e-5, paper);
        assert_close(j["size"][0].as_f64().unwrap(), size[0], 1e-9, paper);
        assert_close(j["size"][1].as_f64().unwrap(), size[1], 1e-9, paper);
    }
}

#[test]
fn standard_scales_are_ordered_and_labelled() {
    let all: Vec<f64> = linework::camera::standard_scales().collect();
    assert!(all.windows(2).all(|w| w[0] > w[1]));
    let near = |x: f64| all.iter().any(|&s| (s - x).abs() < x * 1e-12);
    for x in [1.0, 0.5, 0.4, 0.2, 0.1, 0.04, 2.0, 5.0, 10.0, 0.001] {
        assert!(near(x), "{x}");
    }
    assert!(!near(2.5) && !near(0.3));
    use linework::camera::scale_label;
    assert_eq!(scale_label(1.0), "1:1");
    assert_eq!(scale_label(0.4), "1:2.5");
    assert_eq!(scale_label(5.0), "5:1");
    assert_eq!(scale_label(0.02), "1:50");
}

/// The `<g id="view-NAME" …>` element of a sheet: its attributes and its body.
fn view_group<'a>(svg: &'a str, name: &str) -> (&'a str, &'a str) {
    let start = svg
        .find(&format!("<g id=\"view-{name}\""))
        .unwrap_or_else(|| panic!("no view {name}"));
    let tag_end = start + svg[start..].find('>').unwrap();
    // The view's own layers end with the last kind's `</g>`, then its own `</g>`.
    let body_end = tag_end + svg[tag_end..].find("</g>\n</g>").unwrap() + 5;
    (&svg[start..tag_end], &svg[tag_end..body_end])
}

/// The ink bounds of a view on its sheet (visible and hidden lines), in sheet units.
fn view_bounds(svg: &str, name: &str) -> ([f64; 2], [f64; 2]) {
    let (tag, body) = view_group(svg, name);
    let t = attr(tag, "transform");
    let xy: Vec<f64> = t["translate(".len()..t.len() - 1]
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    let mut pts = Vec::new();
    for kind in ["hidden", "silhouette", "crease", "boundary"] {
        pts.extend(layer_points(body, &format!("{name}-{kind}")));
    }
    let (lo, hi) = bounds(&pts);
    (
        [lo[0] + xy[0], lo[1] + xy[1]],
        [hi[0] + xy[0], hi[1] + xy[1]],
    )
}

#[test]
fn sheet_views_line_up_at_one_scale_in_either_projection() {
    let dir = tempfile::tempdir().unwrap();
    let bracket = asset("bracket.obj");
    for projection in ["third", "first"] {
        let out = dir.path().join(format!("{projection}.svg"));
        let o = linework(&[
            "sheet",
            s(&bracket),
            "-o",
            s(&out),
            "--projection",
            projection,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let svg = std::fs::read_to_string(&out).unwrap();
        assert_eq!(attr(&svg, "width"), "420mm", "A3 landscape by default");
        let [front, top, right, iso] =
            ["front", "top", "right", "iso"].map(|v| view_bounds(&svg, v));
        let tol = 2e-3; // the SVG's 1/1000 mm
                        // Front and top share the model's x axis, front and right its y axis.
        for k in [0, 1] {
            let (a, b) = ([front.0[0], front.1[0]][k], [top.0[0], top.1[0]][k]);
            assert_close(a, b, tol, "front and top line up across");
            let (a, b) = ([front.0[1], front.1[1]][k], [right.0[1], right.1[1]][k]);
            assert_close(a, b, tol, "front and right line up down");
        }
        // One scale: the bracket's width is the same in the front and the top view,
        // its depth in the top and the right view.
        assert_close(top.1[1] - top.0[1], right.1[0] - right.0[0], tol, "depth");
        let (third, first) = (projection == "third", projection == "first");
        let above = |a: &([f64; 2], [f64; 2]), b: &([f64; 2], [f64; 2])| a.1[1] < b.0[1];
        let left_of = |a: &([f64; 2], [f64; 2]), b: &([f64; 2], [f64; 2])| a.1[0] < b.0[0];
        assert_eq!(above(&top, &front), third, "{projection}: top above front");
        assert_eq!(above(&front, &top), first, "{projection}: top below front");
        assert_eq!(
            left_of(&front, &right),
            third,
            "{projection}: right of front"
        );
        assert_eq!(
            left_of(&right, &front),
            first,
            "{projection}: right left of front"
        );
        // The isometric view takes the free corner: above the right view and right of
        // the top view (third), below the right view and left of the top view (first).
        if third {
            assert!(
                above(&iso, &right) && left_of(&top, &iso),
                "third: iso corner"
            );
        } else {
            assert!(
                above(&right, &iso) && left_of(&iso, &top),
                "first: iso corner"
            );
        }
        // Inside the frame.
        for b in [front, top, right, iso] {
            assert!(b.0[0] > 10.0 && b.0[1] > 10.0 && b.1[0] < 410.0 && b.1[1] < 287.0);
        }
    }
}

#[test]
fn each_sheet_view_is_what_draw_gives() {
    let dir = tempfile::tempdir().unwrap();
    let car = shared_mesh("ldraw-car.obj");
    let sheet = dir.path().join("s.svg");
    let o = linework(&["sheet", s(&car), "-o", s(&sheet), "--paper", "A4,landscape"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&sheet).unwrap();
    assert!(
        svg.contains("scale 1:5"),
        "the largest standard scale that fits A4"
    );
    for view in ["front", "top", "right", "iso"] {
        let (tag, body) = view_group(&svg, view);
        let size = format!("{}x{}", attr(tag, "data-width"), attr(tag, "data-height"));
        let out = dir.path().join(format!("{view}.svg"));
        let o = linework(&[
            "draw",
            s(&car),
            "-o",
            s(&out),
            "--view",
            view,
            "--units",
            "mm",
            "--scale",
            attr(tag, "data-scale"),
            "--size",
            &size,
            "--margin",
            "0",
            "--hidden",
            "dashed",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let drawn = std::fs::read_to_string(&out).unwrap();
        // Not an empty view. (In the exact front, top and right views most creases lie
        // behind a coincident line in front and are hidden: count every kind.)
        let points: usize = ["hidden", "silhouette", "crease", "boundary"]
            .iter()
            .map(|k| layer_points(body, &format!("{view}-{k}")).len())
            .sum();
        assert!(points > 300, "{view}: {points} points");
        for kind in ["hidden", "silhouette", "crease", "boundary", "intersection"] {
            let sheet_paths = layer_points(body, &format!("{view}-{kind}"));
            let draw_paths = layer_points(&drawn, kind);
            assert!(
                sheet_paths == draw_paths,
                "{view} {kind}: {} points on the sheet, {} drawn",
                sheet_paths.len(),
                draw_paths.len()
            );
        }
    }
}

#[test]
fn sheet_pdf_draws_what_the_sheet_svg_draws() {
    let dir = tempfile::tempdir().unwrap();
    let bracket = asset("bracket.obj");
    let (svg, pdf) = (dir.path().join("s.svg"), dir.path().join("s.pdf"));
    for out in [&svg, &pdf] {
        let o = linework(&[
            "sheet",
            s(&bracket),
            "-o",
            s(out),
            "--paper",
            "A5,landscape",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let bytes = std::fs::read(&pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.contains("/Helvetica"));
    for layer in ["frame", "text", "silhouette", "hidden"] {
        assert!(text.contains(&format!("/Name ({layer})")), "{layer}");
    }
    if !require_program(
        "sheet_pdf_draws_what_the_sheet_svg_draws",
        "pdftoppm",
        "poppler-utils",
    ) {
        return;
    }
    // A5 landscape at 96 dpi: 794 × 559 px. Compare the lines only: letters differ
    // between fonts, so the text layer is left out of the SVG's raster and the PDF's
    // ink inside the title block is not counted.
    let st = std::process::Command::new("pdftoppm")
        .args([
            "-png",
            "-r",
            "96",
            "-singlefile",
            s(&pdf),
            s(&dir.path().join("p")),
        ])
        .status()
        .unwrap();
    assert!(st.success());
    let theirs = decode_png(&dir.path().join("p.png"));
    let source = std::fs::read_to_string(&svg).unwrap();
    let start = source.find("<g id=\"text\"").unwrap();
    let end = start + source[start..].find("</g>").unwrap() + 4;
    let lines_only = format!("{}{}", &source[..start], &source[end..]);
    let tree = usvg::Tree::from_str(&lines_only, &usvg::Options::default()).unwrap();
    let (w, h) = (theirs.width(), theirs.height());
    let mut ours = resvg::tiny_skia::Pixmap::new(w, h).unwrap();
    ours.fill(resvg::tiny_skia::Color::WHITE);
    let sx = w as f32 / tree.size().width();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(sx, sx),
        &mut ours.as_mut(),
    );
    let dark = |p: &resvg::tiny_skia::PremultipliedColorU8| {
        let c = p.demultiply();
        c.alpha() > 128 && (c.red() as u32 + c.green() as u32 + c.blue() as u32) < 3 * 160
    };
    // The text rows of the title block (its lower half and title line) are skipped.
    let text_free = |i: usize| {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let mm = 96.0 / 25.4;
        !(y as f32 > (148.0 - 10.0 - 24.0) * mm && x as f32 > (210.0 - 10.0 - 180.0) * mm)
    };
    let a: Vec<bool> = theirs.pixels().iter().map(dark).collect();
    let b: Vec<bool> = ours.pixels().iter().map(dark).collect();
    let idx = (0..a.len()).filter(|&i| text_free(i));
    let (mut inter, mut union) = (0, 0);
    for i in idx {
        inter += (a[i] && b[i]) as usize;
        union += (a[i] || b[i]) as usize;
    }
    assert!(union > 2000, "{union} dark pixels");
    let iou = inter as f64 / union as f64;
    assert!(iou > 0.85, "IoU {iou:.3}");
}

#[test]
fn sheet_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let bracket = asset("bracket.obj");
    let out = dir.path().join("x.svg");
    for (args, code, says) in [
        (
            vec!["--scale", "100", "--paper", "A4"],
            1,
            "do not fit the paper",
        ),
        (vec!["--paper", "none"], 2, "give --scale"),
        (vec!["--paper", "B7"], 2, "not a paper size"),
        (vec!["--views", "front,front"], 1, "listed twice"),
    ] {
        let mut all = vec!["sheet", s(&bracket), "-o", s(&out)];
        all.extend(args);
        let o = linework(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{err}");
        assert!(err.contains(says) && err.lines().count() == 1, "{err}");
        assert!(!out.exists());
    }
    let json = dir.path().join("x.json");
    let o = linework(&["sheet", s(&bracket), "-o", s(&json)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!json.exists());
}

#[test]
fn pdf_parses_back_with_its_page_layers_and_paths() {
    let dir = tempfile::tempdir().unwrap();
    let bracket = asset("bracket.obj");
    let pdf = dir.path().join("s.pdf");
    let o = linework(&["sheet", s(&bracket), "-o", s(&pdf), "--paper", "A4"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc = lopdf::Document::load(&pdf).unwrap();
    let pages = doc.get_pages();
    assert_eq!(pages.len(), 1);
    let page = doc.get_dictionary(pages[&1]).unwrap();
    let media: Vec<f64> = page
        .get(b"MediaBox")
        .unwrap()
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            x.as_float()
                .map(f64::from)
                .or_else(|_| x.as_i64().map(|i| i as f64))
                .unwrap()
        })
        .collect();
    // A4 portrait: 210 × 297 mm = 595.28 × 841.89 pt.
    assert_close(media[2], 210.0 * 72.0 / 25.4, 0.01, "width in pt");
    assert_close(media[3], 297.0 * 72.0 / 25.4, 0.01, "height in pt");
    // The optional content groups, by name.
    let catalog = doc.catalog().unwrap();
    let oc = catalog.get(b"OCProperties").unwrap().as_dict().unwrap();
    let names: Vec<String> = oc
        .get(b"OCGs")
        .unwrap()
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let d = doc.get_dictionary(r.as_reference().unwrap()).unwrap();
            String::from_utf8_lossy(d.get(b"Name").unwrap().as_str().unwrap()).into_owned()
        })
        .collect();
    for layer in ["hidden", "crease", "silhouette", "frame", "text"] {
        assert!(names.iter().any(|n| n == layer), "{layer} in {names:?}");
    }
    // The content: strokes, and the labels as text.
    let content = doc.get_and_decode_page_content(pages[&1]).unwrap();
    let ops: Vec<&str> = content
        .operations
        .iter()
        .map(|op| op.operator.as_str())
        .collect();
    assert!(ops.iter().filter(|&&o| o == "S").count() > 20, "strokes");
    assert!(
        ops.iter().filter(|&&o| o == "Tj").count() >= 5,
        "labels and title block"
    );
    let shown: Vec<String> = content
        .operations
        .iter()
        .filter(|op| op.operator == "Tj")
        .map(|op| String::from_utf8_lossy(op.operands[0].as_str().unwrap()).into_owned())
        .collect();
    for label in ["FRONT", "TOP", "RIGHT", "ISOMETRIC", "bracket.obj", "SCALE"] {
        assert!(shown.iter().any(|t| t == label), "{label} in {shown:?}");
    }
}
