//! Building steps: a view of the parts built so far ([`Model::draw_objects`]) against a
//! model prepared from those parts alone, the parts not yet built hiding nothing, the
//! pages and their callouts against the model file's own steps, and `linework steps`.

use glam::DVec3;
use linework::instructions::layout::{pages, PageOptions};
use linework::instructions::{part_of_name, step_of_name, StepPlan};
use linework::shapes::{cuboid, to_mesh};
use linework::{CameraOptions, Fit, HiddenLines, LineKind, LineOptions, Mesh, Model, WeldOptions};

use crate::util::*;

fn car() -> std::path::PathBuf {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/ldraw/car.mpd");
    assert!(
        p.exists(),
        "{} is missing: the tests need ../shared/ldraw",
        p.display()
    );
    p
}

/// The object of [`welded_objects`]' two specks.
const CORNER: &str = "corner";

/// The triangles of `model`'s objects that `keep` marks, as the model welded them (with
/// their repaired winding and their certification; every object kept in the list, so
/// that the names stay), and a
/// speck of a triangle (object [`CORNER`]) at two opposite corners of `bounds`, the
/// file's: welded no further, the model of it is centred and sized as `model`, so its
/// coordinates are the same `f32`s. (Else triangles that touch, bricks stacked on
/// bricks, could cross by a rounding in one model and not in the other; and vertices a
/// weld chains together through a part out of play would stay apart.)
fn welded_objects(model: &Model, keep: &[bool], bounds: (DVec3, DVec3)) -> Mesh {
    let m = &model.mesh;
    let (lo, hi) = bounds;
    let mut out = Mesh {
        // (Clamped: a corner rounded to `f32` may lie a hair outside the file's bounds.)
        positions: m
            .positions
            .iter()
            .map(|&p| (m.center + p.as_dvec3()).clamp(lo, hi))
            .collect(),
        objects: m.objects.clone(),
        materials: m.materials.clone(),
        material_colors: m.material_colors.clone(),
        ..Mesh::default()
    };
    for (t, tri) in model.topology.triangles.iter().enumerate() {
        let o = m.triangle_objects[t];
        if keep[o as usize] {
            let certified = m.certified.get(t).copied().unwrap_or(false);
            out.push_certified_triangle(*tri, o, m.triangle_materials[t], certified);
        }
    }
    let e = (hi - lo).length() * 1e-4;
    out.objects.push(CORNER.to_owned());
    let o = out.objects.len() as u32 - 1;
    for (c, s) in [(lo, 1.0), (hi, -1.0)] {
        let b = out.positions.len() as u32;
        out.positions
            .extend([c, c + DVec3::X * e * s, c + DVec3::Y * e * s]);
        out.push_triangle([b, b + 1, b + 2], o, u32::MAX);
    }
    out
}

/// Total 3D length of a kind and visibility, but for the corners' specks.
fn length_but_corners(d: &linework::Drawing, kind: LineKind, visible: bool) -> f64 {
    d.polylines
        .iter()
        .filter(|p| p.kind == kind && p.visible == visible && p.object.as_deref() != Some(CORNER))
        .map(length3d)
        .sum()
}

/// A camera fixed in the file's frame (the same image for any model of these points).
fn fixed_camera(target: DVec3, dir: DVec3) -> CameraOptions {
    CameraOptions {
        eye: Some(target + dir.normalize() * 1000.0),
        target: Some(target),
        fit: Fit::Scale(2.5),
        size: (900, 900),
        ..CameraOptions::default()
    }
}

/// Each step, drawn as a view of the whole prepared model with only the parts built so
/// far in play, has the lines that a model prepared from those parts' welded triangles
/// alone has: the same length of every kind, seen and hidden, from two directions, to
/// 1e-6 of the total (the rays and the splits are the same, but for the pieces that
/// faces out of play split off). Returns how many steps were compared: a step is left
/// out where the model of its parts alone repairs their winding (uncertified parts that
/// meet along an edge, their faces wound alike there, one turned to agree with the
/// other), so that it no longer holds the same triangles.
fn steps_match_their_parts_alone(path: &std::path::Path) -> usize {
    let mesh = linework::load_mesh(path).unwrap();
    let bounds = mesh
        .positions
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    let whole = Model::new(&mesh, &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&whole.mesh).unwrap();
    let lines = LineOptions {
        hidden: HiddenLines::Dashed,
        // Every kind a view of some objects draws (suggestive contours read the whole
        // mesh's curvatures, so such views leave them out).
        kinds: linework::KindSet::ALL.toggled(linework::LineKind::Suggestive),
        group_by_object: true,
        ..LineOptions::default()
    };
    let unwelded = WeldOptions {
        relative_tolerance: None,
    };
    let mut compared = 0;
    for step in plan.steps.iter() {
        let (k, built) = (step.label.clone(), plan.built_by(&step.id));
        let alone = Model::new(&welded_objects(&whole, &built, bounds), &unwelded).unwrap();
        assert_eq!(alone.mesh.center, whole.mesh.center);
        if alone.stats.reoriented_triangles > 0 {
            continue;
        }
        compared += 1;
        for dir in [DVec3::new(1.0, 0.8, 1.3), DVec3::new(-0.7, 0.4, -1.0)] {
            let camera = fixed_camera(whole.mesh.center, dir);
            let got = whole.draw_objects(&whole.camera(&camera).unwrap(), &lines, &built);
            let want = alone.draw(&camera, &lines).unwrap();
            let total = total3d(&want, None, true) + total3d(&want, None, false);
            assert!(total > 0.0);
            for kind in LineKind::DRAW_ORDER {
                for visible in [true, false] {
                    assert_close(
                        length_but_corners(&got, kind, visible),
                        length_but_corners(&want, kind, visible),
                        1e-6 * total,
                        &format!(
                            "{}, step {k}, {dir}, {kind:?}, visible {visible}",
                            path.display()
                        ),
                    );
                }
            }
        }
    }
    compared
}

/// [`steps_match_their_parts_alone`] on every step of the car (8) and of the mini
/// construction set (29: its submodels' steps, built alone, among them). (Before BFC-certified faces kept their winding, three of the car's
/// steps could not be compared: prepared alone, a brick was turned over to agree with
/// the one it touches.)
#[test]
fn a_step_draws_as_a_model_of_its_parts_alone() {
    assert_eq!(steps_match_their_parts_alone(&car()), 8);
    let set = car().with_file_name("4915-1-miniconstruction.mpd");
    assert_eq!(steps_match_their_parts_alone(&set), 29);
}

/// With every object in play the view is the model's own view, and every shortcut it
/// takes agrees with its own ray.
#[test]
fn every_object_in_play_is_the_whole_view() {
    let model = Model::open(&car(), &WeldOptions::default()).unwrap();
    let all = vec![true; model.mesh.objects.len()];
    let lines = LineOptions {
        hidden: HiddenLines::Dashed,
        check_shortcuts: true,
        ..LineOptions::default()
    };
    for view in [linework::ViewPreset::Iso, linework::ViewPreset::Front] {
        let cam = model
            .camera(&CameraOptions {
                view,
                ..Default::default()
            })
            .unwrap();
        let got = model.draw_objects(&cam, &lines, &all);
        let want = model.draw_with(&cam, &lines);
        assert_eq!(got.stats.shortcut_disagreements, 0, "{view:?}");
        let total = total3d(&want, None, true) + total3d(&want, None, false);
        for kind in LineKind::DRAW_ORDER {
            for visible in [true, false] {
                assert_close(
                    total3d(&got, Some(kind), visible),
                    total3d(&want, Some(kind), visible),
                    1e-5 * total,
                    &format!("{view:?} {kind:?} visible {visible}"),
                );
            }
        }
    }
}

/// A unit cube behind a cube of side 5, seen from a general direction: at step 1 the
/// unit cube is alone and its 9 edges toward the eye are seen (length 9); at step 2 the
/// big cube hides it all, and every line seen is the big cube's 9 edges (45).
#[test]
fn parts_not_yet_built_hide_nothing() {
    let back = cuboid("back (step 1)", DVec3::ZERO, DVec3::ONE);
    let front = cuboid(
        "front (step 2)",
        DVec3::new(-2.0, -2.0, 3.0),
        DVec3::new(3.0, 3.0, 8.0),
    );
    let model = Model::new(&to_mesh(&[back, front]), &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&model.mesh).unwrap();
    let camera = fixed_camera(DVec3::new(0.5, 0.5, 2.0), DVec3::new(0.3, 0.2, 1.0));
    let cam = model.camera(&camera).unwrap();
    let lines = LineOptions {
        group_by_object: true,
        ..LineOptions::default()
    };
    let step1 = model.draw_objects(&cam, &lines, &plan.built_by(&plan.steps[0].id));
    assert_close(
        total3d(&step1, None, true),
        9.0,
        1e-4,
        "step 1 sees the small cube",
    );
    assert!(step1
        .polylines
        .iter()
        .all(|p| p.object.as_deref() == Some("back (step 1)")));
    let step2 = model.draw_objects(&cam, &lines, &plan.built_by(&plan.steps[1].id));
    assert_close(
        total3d(&step2, None, true),
        45.0,
        1e-4,
        "step 2 sees the big cube",
    );
    assert!(step2
        .polylines
        .iter()
        .all(|p| p.object.as_deref() == Some("front (step 2)")));
}

/// The type 1 lines of section `name` of a packed document (`""`: the lines before the
/// first `0 FILE`), split at its `0 STEP`s, each as the file it places; empty steps left
/// out. Read here on its own, apart from the reader.
fn file_steps(text: &str, name: &str) -> Vec<Vec<String>> {
    let mut section = String::new();
    let mut out: Vec<Vec<String>> = vec![Vec::new()];
    for line in text.lines().map(str::trim) {
        if let Some(file) = line.strip_prefix("0 FILE ") {
            section = file.trim().to_ascii_lowercase();
        } else if section != name {
            continue;
        } else if line == "0 STEP" {
            out.push(Vec::new());
        } else if let Some(rest) = line.strip_prefix("1 ") {
            let f: Vec<&str> = rest.split_whitespace().collect();
            let placed = f[13..].join(" ").to_ascii_lowercase().replace('\\', "/");
            out.last_mut().unwrap().push(placed);
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// The parts (and submodels) step `step` counts, each as often as it counts it, sorted.
fn counted(step: &linework::instructions::Step) -> Vec<String> {
    let mut got: Vec<String> = step
        .parts
        .iter()
        .flat_map(|p| std::iter::repeat_n(p.part.clone(), p.count))
        .collect();
    got.sort();
    got
}

/// That page `page` of step `step` has a callout per counted part, each drawing only its
/// part's lines, and heavy lines all of the step's new parts.
fn assert_page_shows_its_step(
    page: &linework::instructions::layout::InstructionPage,
    step: &linework::instructions::Step,
) {
    let id = page.step.clone().unwrap();
    assert_eq!(id, step.id);
    assert_eq!(page.callouts.len(), step.parts.len());
    for (c, p) in page.callouts.iter().zip(&step.parts) {
        assert!(c.label.text.starts_with(&format!("{}x ", p.count)));
        assert!(
            !c.placed.drawing.polylines.is_empty(),
            "{}: {}",
            page.label,
            p.part
        );
        for l in &c.placed.drawing.polylines {
            let name = l.object.as_deref().unwrap();
            let sub = linework::instructions::named_step(name).and_then(|s| s.sub);
            let part = sub.map_or(part_of_name(name).to_owned(), |(m, _, _)| m);
            assert!(
                part == p.part || part_of_name(name) == p.part,
                "{}: {name}",
                page.label
            );
        }
    }
    let heavy: Vec<_> = page
        .main
        .drawing
        .polylines
        .iter()
        .filter(|l| page.is_new(l.object.as_deref()))
        .collect();
    assert!(!heavy.is_empty(), "{}", page.label);
    for l in heavy {
        let s = linework::instructions::named_step(l.object.as_deref().unwrap()).unwrap();
        assert!(linework::instructions::is_new_in(&s, &id), "{}", page.label);
    }
}

/// The car's pages: a cover and one per step, each step's callouts counting the parts
/// that the file's main model places in that step (its type 1 lines between `0 STEP`s,
/// read here on their own), by part and colour; every line drawn in a callout is its
/// part's own, and the step's heavy lines are the new parts'.
#[test]
fn the_callouts_count_the_files_own_steps() {
    let model = Model::open(&car(), &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&model.mesh).unwrap();
    let laid = pages(&model, &plan, &PageOptions::default()).unwrap();
    assert_eq!(laid.len(), 9);
    assert_eq!(laid[0].step, None);
    let want = file_steps(&std::fs::read_to_string(car()).unwrap(), "");
    assert_eq!(want.len(), 8);
    for ((page, step), want) in laid[1..].iter().zip(&plan.steps).zip(&want) {
        let mut want = want.clone();
        want.sort();
        assert_eq!(counted(step), want, "step {}", page.label);
        assert_page_shows_its_step(page, step);
        for l in page
            .main
            .drawing
            .polylines
            .iter()
            .filter(|l| page.is_new(l.object.as_deref()))
        {
            assert_eq!(
                step_of_name(l.object.as_deref().unwrap()),
                Some(step.id.number)
            );
        }
    }
}

/// The TIE interceptor's main model places a body and two wings, submodels, in its one
/// step: first come the body's steps and the wing's (its first placement, built alone,
/// each step counting the parts the submodel's own lines place in it), numbered 1.1 …,
/// then step 1, whose callouts are the submodels: 1 body, 2 wings.
#[test]
fn submodels_are_built_in_their_own_steps_first() {
    let path = car().with_file_name("6965-1-tieintercep_4h4mxk5.mpd");
    let text = std::fs::read_to_string(&path).unwrap();
    let model = Model::open(&path, &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&model.mesh).unwrap();
    let (body, wing) = (
        file_steps(&text, "6965 - 1.ldr"),
        file_steps(&text, "6965 - 2.ldr"),
    );
    let main = file_steps(&text, "");
    assert_eq!(main.len(), 1);
    let subs = body.len() + wing.len();
    assert_eq!(plan.steps.len(), subs + 1);
    for (k, (step, want)) in plan.steps.iter().zip(body.iter().chain(&wing)).enumerate() {
        let model_name = if k < body.len() {
            "6965 - 1.ldr"
        } else {
            "6965 - 2.ldr"
        };
        let j = if k < body.len() {
            k + 1
        } else {
            k + 1 - body.len()
        };
        assert_eq!(step.id.sub, Some((model_name.to_owned(), j as u32)));
        assert_eq!(step.label, format!("1.{}", k + 1));
        let mut want = want.clone();
        want.sort();
        assert_eq!(counted(step), want, "step {}", step.label);
    }
    let last = plan.steps.last().unwrap();
    assert_eq!((last.label.as_str(), &last.id.sub), ("1", &None));
    let mut want = main[0].clone();
    want.sort();
    assert_eq!(counted(last), want);
    let laid = pages(&model, &plan, &PageOptions::default()).unwrap();
    assert_eq!(laid.len(), plan.steps.len() + 1);
    for (page, step) in laid[1..].iter().zip(&plan.steps) {
        assert_page_shows_its_step(page, step);
        // A submodel's page draws its first placement alone.
        if let Some((m, _)) = &step.id.sub {
            for l in &page.main.drawing.polylines {
                let s = linework::instructions::named_step(l.object.as_deref().unwrap()).unwrap();
                assert_eq!(s.sub.map(|(mm, k, _)| (mm, k)), Some((m.clone(), 1)));
            }
        }
    }
}

/// `linework steps`: one PDF with a page each, SVG pages named by `{n}`, a range of
/// steps, and one-line errors that leave nothing behind.
#[test]
fn the_steps_command_writes_pages() {
    let dir = tempfile::tempdir().unwrap();
    let car = car();
    let car = car.to_str().unwrap();
    let pdf = dir.path().join("car.pdf");
    let out = linework(&["steps", car, "-o", pdf.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert_eq!(text.matches("/MediaBox").count(), 9, "a cover and 8 steps");

    let svg = dir.path().join("s-{n}.svg");
    let out = linework(&[
        "steps",
        car,
        "-o",
        svg.to_str().unwrap(),
        "--steps",
        "2..3",
        "--no-cover",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    names.sort();
    assert_eq!(names, ["s-2.svg", "s-3.svg"]);
    let page = std::fs::read_to_string(dir.path().join("s-3.svg")).unwrap();
    for layer in ["built", "new", "callouts", "frame", "text"] {
        assert!(page.contains(&format!(r#"<g id="{layer}""#)), "{layer}");
    }

    for (args, code, says) in [
        (vec!["-o", "one.svg"], 2, "{n}"),
        (vec!["-o", "x.png"], 2, ".pdf"),
        (
            vec!["-o", "late.pdf", "--steps", "20..30"],
            1,
            "no step between 20 and 30",
        ),
        (
            vec!["-o", "bad.pdf", "--steps", "3..2"],
            2,
            "not a step or a range",
        ),
    ] {
        let mut full = vec!["steps", car];
        let named: Vec<String> = args
            .iter()
            .map(
                |a| match a.ends_with(".svg") || a.ends_with(".pdf") || a.ends_with(".png") {
                    true => dir.path().join(a).to_string_lossy().into_owned(),
                    false => a.to_string(),
                },
            )
            .collect();
        full.extend(named.iter().map(String::as_str));
        let out = linework(&full);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(
            err.lines().next().unwrap().contains(says),
            "{args:?}: {err}"
        );
    }
    assert!(!dir.path().join("late.pdf").exists());

    let obj = dir.path().join("cube.obj");
    std::fs::write(
        &obj,
        linework::shapes::to_obj(&[cuboid("box", DVec3::ZERO, DVec3::ONE)], ""),
    )
    .unwrap();
    let out = linework(&[
        "steps",
        obj.to_str().unwrap(),
        "-o",
        dir.path().join("c.pdf").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cube.obj") && err.contains("no building steps"),
        "{err}"
    );
}

/// The car's pages against the model: each step's new parts are the set difference of the
/// parts built by it and by the step before, and its heavy lines are theirs; the last
/// step's drawing is the whole model's view from its camera (every kind's length, to
/// 1e-6); the PDF parses back (lopdf) with a page each, A4 landscape; and rasterised, a
/// page differs from the same page with every line drawn light only within 3 px of the
/// new parts' lines.
#[test]
fn step_pages_show_the_new_parts_heavy() {
    let model = Model::open(&car(), &WeldOptions::default()).unwrap();
    let plan = StepPlan::of(&model.mesh).unwrap();
    let laid = pages(&model, &plan, &PageOptions::default()).unwrap();
    let mut before = vec![false; model.mesh.objects.len()];
    for (page, step) in laid[1..].iter().zip(&plan.steps) {
        let built = plan.built_by(&step.id);
        let new: Vec<u32> = (0..built.len() as u32)
            .filter(|&o| built[o as usize] && !before[o as usize])
            .collect();
        assert_eq!(new, step.objects, "step {}", page.label);
        for l in page
            .main
            .drawing
            .polylines
            .iter()
            .filter(|l| page.is_new(l.object.as_deref()))
        {
            let name = l.object.as_deref().unwrap();
            assert!(step
                .objects
                .iter()
                .any(|&o| model.mesh.objects[o as usize] == name));
        }
        before = built;
    }
    let last = laid.last().unwrap();
    let lines = LineOptions {
        group_by_object: true,
        ..LineOptions::default()
    };
    let whole = model.draw_with(&last.camera, &lines);
    let total = total3d(&whole, None, true);
    for kind in LineKind::DRAW_ORDER {
        assert_close(
            total3d(&last.main.drawing, Some(kind), true),
            total3d(&whole, Some(kind), true),
            1e-6 * total,
            &format!("{kind:?}"),
        );
    }

    let style = linework::output::steps::StepStyle::default();
    let pdf = linework::output::steps::pages_to_pdf(&laid, &style, "car.mpd", &[]);
    let doc = lopdf::Document::load_mem(&pdf).unwrap();
    let pdf_pages = doc.get_pages();
    assert_eq!(pdf_pages.len(), 9);
    for (_, &id) in pdf_pages.iter() {
        let media = doc
            .get_dictionary(id)
            .unwrap()
            .get(b"MediaBox")
            .unwrap()
            .as_array()
            .unwrap()
            .clone();
        let size: Vec<f64> = media
            .iter()
            .map(|x| {
                x.as_float()
                    .map(f64::from)
                    .or_else(|_| x.as_i64().map(|i| i as f64))
                    .unwrap()
            })
            .collect();
        assert_close(size[2], 297.0 * 72.0 / 25.4, 0.01, "width in pt");
        assert_close(size[3], 210.0 * 72.0 / 25.4, 0.01, "height in pt");
        assert!(!doc.get_page_content(id).is_empty());
    }

    let page = &laid[5];
    let raster = |style: &linework::output::steps::StepStyle| {
        let svg = linework::output::steps::page_to_svg(page, style, "car", None);
        let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
        let size = tree.size().to_int_size();
        let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
        pixmap.fill(resvg::tiny_skia::Color::WHITE);
        resvg::render(&tree, Default::default(), &mut pixmap.as_mut());
        pixmap
    };
    let light = linework::output::steps::StepStyle {
        new_width: style.built_width,
        ..style
    };
    let (heavy_px, light_px) = (raster(&style), raster(&light));
    // The new parts' segments, on the page.
    let [ox, oy] = page.main.origin.map(|o| o as f32);
    let segments: Vec<([f32; 2], [f32; 2])> = page
        .main
        .drawing
        .polylines
        .iter()
        .filter(|l| page.is_new(l.object.as_deref()))
        .flat_map(|l| {
            let pts: Vec<[f32; 2]> = l.points.iter().map(|p| [p[0] + ox, p[1] + oy]).collect();
            let close = l.closed.then(|| (*pts.last().unwrap(), pts[0]));
            pts.windows(2)
                .map(|w| (w[0], w[1]))
                .chain(close)
                .collect::<Vec<_>>()
        })
        .collect();
    let near = |x: f32, y: f32| {
        segments.iter().any(|&(a, b)| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t = (((x - a[0]) * dx + (y - a[1]) * dy) / (dx * dx + dy * dy).max(1e-12))
                .clamp(0.0, 1.0);
            let (px, py) = (a[0] + t * dx - x, a[1] + t * dy - y);
            px * px + py * py <= 9.0
        })
    };
    let w = heavy_px.width();
    let (mut differ, mut far) = (0, 0);
    for (i, (p, q)) in heavy_px.pixels().iter().zip(light_px.pixels()).enumerate() {
        if (p.red() as i32 - q.red() as i32).abs() > 24 {
            differ += 1;
            let (x, y) = ((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
            far += !near(x, y) as usize;
        }
    }
    assert!(
        differ > 1000 && far * 100 <= differ,
        "{differ} pixels differ, {far} far from the new parts"
    );
}
