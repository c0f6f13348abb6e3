//! The pages of building instructions: a cover with the finished model, then per step
//! the model built so far (the step's new parts to be drawn heavier) from one camera, and
//! a callout of the new parts, each drawn alone with its count and colour.
//!
//! In: a [`Model`], its [`StepPlan`] and [`PageOptions`]. Out: [`InstructionPage`]s in
//! page pixels (1/96 in), which [`crate::output::steps`] writes as SVG or PDF.

use std::collections::HashMap;

use glam::Vec3;

use super::{is_new_in, named_step, PartCount, StepId, StepPlan};
use crate::camera::{Camera, CameraOptions, Fit, PointBounds};
use crate::drawing::Drawing;
use crate::error::{Error, Result};
use crate::model::{LineOptions, Model};

/// What the instructions show and on what paper.
#[derive(Clone, Debug)]
pub struct PageOptions {
    /// Page width and height in px (1/96 in). Default: A4 landscape.
    pub size: (f64, f64),
    /// The view of the model (direction, projection, orbit); its framing and size are
    /// the page's. Default: iso.
    pub camera: CameraOptions,
    /// The lines drawn (hidden lines are never drawn on a step).
    pub lines: LineOptions,
    /// The steps to draw, first and last (inclusive); `None`: all.
    pub steps: Option<(u32, u32)>,
    /// A cover page with the finished model first. Default: true.
    pub cover: bool,
    /// The title on the cover (the file name).
    pub title: String,
}

impl Default for PageOptions {
    fn default() -> Self {
        PageOptions {
            size: (297.0 * 96.0 / 25.4, 210.0 * 96.0 / 25.4),
            camera: CameraOptions::default(),
            lines: LineOptions::default(),
            steps: None,
            cover: true,
            title: String::new(),
        }
    }
}

/// A drawing placed on a page, its top-left corner at `origin` (px).
#[derive(Clone, Debug)]
pub struct Placed {
    /// Top-left corner on the page.
    pub origin: [f64; 2],
    /// The drawing.
    pub drawing: Drawing,
}

/// A text on a page.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Start of its baseline (px).
    pub at: [f64; 2],
    /// Letter height (px).
    pub size: f64,
    /// Bold.
    pub bold: bool,
    /// The text.
    pub text: String,
}

/// One new part in a step's callout.
#[derive(Clone, Debug)]
pub struct Callout {
    /// The part drawn alone.
    pub placed: Placed,
    /// Its count and colour: `2x Red`.
    pub label: Label,
    /// A square of the part's colour before the label: x, y, side (px), colour.
    pub swatch: Option<([f64; 3], [f32; 3])>,
}

/// One page of instructions.
#[derive(Clone, Debug)]
pub struct InstructionPage {
    /// Width and height (px).
    pub size: [f64; 2],
    /// The step shown; `None` for the cover.
    pub step: Option<StepId>,
    /// Its number on the page (see [`super::Step::label`]); empty for the cover.
    pub label: String,
    /// The model (built so far).
    pub main: Placed,
    /// The camera it is seen with (for a tone fill beneath it).
    pub camera: Camera,
    /// The box around the callouts: x, y, width, height (px); `None` on the cover.
    pub callout_box: Option<[f64; 4]>,
    /// The new parts.
    pub callouts: Vec<Callout>,
    /// The step number, the cover's title.
    pub labels: Vec<Label>,
}

impl InstructionPage {
    /// Whether polyline object `name` is new on this page (added by the page's step).
    pub fn is_new(&self, name: Option<&str>) -> bool {
        match (&self.step, name.and_then(named_step)) {
            (Some(id), Some(s)) => is_new_in(&s, id),
            _ => false,
        }
    }
}

/// The margin around everything, as a fraction of the page's smaller side.
const MARGIN: f64 = 0.03;
/// The callout band's height, as a fraction of the page's height.
const BAND: f64 = 0.26;
/// Space around a part in its callout, and between callouts (px).
const PAD: f64 = 6.0;
/// The callout labels' letter height (px).
const LABEL_PX: f64 = 12.0;

/// The pages for `model` under `plan`: the cover (where asked), then each step in range.
pub fn pages(
    model: &Model,
    plan: &StepPlan,
    options: &PageOptions,
) -> Result<Vec<InstructionPage>> {
    let (w, h) = options.size;
    let m = MARGIN * w.min(h);
    let band = BAND * h;
    let main_box = [m, m + band + m, w - 2.0 * m, h - band - 3.0 * m];
    let main_cam = model.camera(&framed(&options.camera, main_box))?;
    let lines = LineOptions {
        hidden: crate::drawing::HiddenLines::Hide,
        hidden_levels: 0,
        group_by_object: true,
        ..options.lines
    };
    let mut callouts = CalloutCache::new(model, &main_cam, &lines, band - 2.0 * PAD);
    let mut out = Vec::new();
    if options.cover {
        out.push(cover(model, plan, options, &lines)?);
    }
    let (first, last) = options.steps.unwrap_or((1, u32::MAX));
    let steps: Vec<_> = plan
        .steps
        .iter()
        .filter(|s| (first..=last).contains(&s.id.number))
        .collect();
    if steps.is_empty() {
        return Err(Error::Option(format!(
            "no step between {first} and {last}: the model has steps {}",
            step_range(plan)
        )));
    }
    // A submodel's steps are seen by a camera that fits the submodel.
    let mut cameras: HashMap<String, Camera> = HashMap::new();
    for step in steps {
        let cam = match &step.id.sub {
            None => main_cam,
            Some((name, _)) => match cameras.get(name) {
                Some(c) => *c,
                None => {
                    let c = camera_of(
                        model,
                        &framed(&options.camera, main_box),
                        &plan.finished(&step.id),
                    )?;
                    cameras.insert(name.clone(), c);
                    c
                }
            },
        };
        let drawing = model.draw_objects(&cam, &lines, &plan.built_by(&step.id));
        let band_box = [m, m, w - 2.0 * m, band];
        let mut labels = vec![Label {
            at: [m + PAD * 2.0, m + band * 0.5 + band * 0.12],
            size: band * 0.32,
            bold: true,
            text: step.label.clone(),
        }];
        let left = m + PAD * 4.0 + digits_width(&labels[0].text) * labels[0].size;
        if let Some((name, _)) = &step.id.sub {
            labels.push(Label {
                at: [m + PAD * 2.0, m + band - PAD * 2.0],
                size: LABEL_PX,
                bold: false,
                text: format!("{name}, for step {}", step.id.number),
            });
        }
        let row = [left, m + PAD, w - m - PAD - left, band - 2.0 * PAD];
        out.push(InstructionPage {
            size: [w, h],
            step: Some(step.id.clone()),
            label: step.label.clone(),
            camera: cam,
            main: Placed {
                origin: [main_box[0], main_box[1]],
                drawing,
            },
            callout_box: Some(band_box),
            callouts: callouts.lay_out(&step.parts, row)?,
            labels,
        });
    }
    Ok(out)
}

/// The camera of `options` framing only the objects `objects` marks.
fn camera_of(model: &Model, options: &CameraOptions, objects: &[bool]) -> Result<Camera> {
    let mesh = &model.mesh;
    let points = object_points(model, objects);
    let (lo, hi) = points
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &q| {
            (lo.min(q), hi.max(q))
        });
    let options = CameraOptions {
        target: Some(mesh.center + ((lo + hi) * 0.5).as_dvec3()),
        ..options.clone()
    };
    Camera::with_bounds(
        &options,
        &points,
        &PointBounds::new(&points),
        mesh.center,
        mesh.diagonal,
    )
}

/// The steps `plan` has, as `1..8`.
fn step_range(plan: &StepPlan) -> String {
    match (plan.steps.first(), plan.steps.last()) {
        (Some(a), Some(b)) => format!("{}..{}", a.id.number, b.id.number),
        _ => "none".to_owned(),
    }
}

/// `camera` framing the model in the page box `[x, y, w, h]`.
fn framed(camera: &CameraOptions, area: [f64; 4]) -> CameraOptions {
    CameraOptions {
        page: Some((area[2], area[3])),
        fit: Fit::Bounds,
        margin: 0.0,
        zoom: 1.0,
        pan: (0.0, 0.0),
        ..camera.clone()
    }
}

/// The cover: the title, the counts, and the finished model filling the page below.
fn cover(
    model: &Model,
    plan: &StepPlan,
    options: &PageOptions,
    lines: &LineOptions,
) -> Result<InstructionPage> {
    let (w, h) = options.size;
    let m = MARGIN * w.min(h);
    let title = 0.06 * h;
    let area = [m, m + title * 2.2, w - 2.0 * m, h - title * 2.2 - 2.0 * m];
    let cam = model.camera(&framed(&options.camera, area))?;
    let parts: usize = plan.steps.iter().map(|s| s.objects.len()).sum();
    Ok(InstructionPage {
        size: [w, h],
        step: None,
        label: String::new(),
        camera: cam,
        main: Placed {
            origin: [area[0], area[1]],
            drawing: model.draw_with(&cam, lines),
        },
        callout_box: None,
        callouts: Vec::new(),
        labels: vec![
            Label {
                at: [m, m + title],
                size: title,
                bold: true,
                text: options.title.clone(),
            },
            Label {
                at: [m, m + title * 1.9],
                size: title * 0.45,
                bold: false,
                text: format!("{} steps, {parts} parts", plan.steps.len()),
            },
        ],
    })
}

/// The width of a number in Helvetica Bold, in ems.
fn digits_width(text: &str) -> f64 {
    0.556 * text.chars().count() as f64
}

/// The width of a label in Helvetica, in ems (a generous average).
fn text_width(text: &str) -> f64 {
    0.56 * text.chars().count() as f64
}

/// The parts drawn alone, each once per part and colour: at one scale for the document,
/// at which three parts in four (by height in the view) are at most half as tall as a
/// callout may be, and a taller part at the scale that makes it as tall as that.
struct CalloutCache<'a> {
    model: &'a Model,
    main: &'a Camera,
    lines: &'a LineOptions,
    /// The document's scale (px per model unit).
    scale: f64,
    /// The tallest a drawing of a part may be (px).
    max_h: f64,
    drawn: HashMap<(String, String), Drawing>,
}

impl<'a> CalloutCache<'a> {
    fn new(model: &'a Model, main: &'a Camera, lines: &'a LineOptions, band: f64) -> Self {
        let extents = object_extents(model, main);
        let mut heights: Vec<f64> = extents.iter().map(|e| e[1]).filter(|&h| h > 0.0).collect();
        heights.sort_by(f64::total_cmp);
        let typical = heights.get(heights.len() * 3 / 4).copied().unwrap_or(1.0);
        let max_h = band - LABEL_PX * 1.6 - 2.0 * PAD;
        CalloutCache {
            model,
            main,
            lines,
            scale: 0.5 * (max_h - 2.0 * PAD) / typical.max(1e-30),
            max_h,
            drawn: HashMap::new(),
        }
    }

    /// Part `p` drawn alone, seen as the main view sees it (drawn once per part and
    /// colour).
    fn draw(&mut self, p: &PartCount) -> Result<Drawing> {
        let key = (p.part.clone(), p.colour.clone());
        if let Some(d) = self.drawn.get(&key) {
            return Ok(d.clone());
        }
        let model = self.model;
        let mut only = vec![false; model.mesh.objects.len()];
        for &o in &p.shown {
            only[o as usize] = true;
        }
        let points = object_points(model, &only);
        let height = points
            .iter()
            .map(|q| q.dot(self.main.true_up))
            .fold(f32::NEG_INFINITY, f32::max)
            - points
                .iter()
                .map(|q| q.dot(self.main.true_up))
                .fold(f32::INFINITY, f32::min);
        let scale = self
            .scale
            .min((self.max_h - 2.0 * PAD) / (height as f64).max(1e-30));
        let (lo, hi) = points
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &q| {
                (lo.min(q), hi.max(q))
            });
        let centre = model.mesh.center + ((lo + hi) * 0.5).as_dvec3();
        let reach = model.mesh.diagonal.max(1e-30) * 2.0;
        let options = CameraOptions {
            eye: Some(centre - self.main.forward.as_dvec3() * reach),
            target: Some(centre),
            up: Some(self.main.true_up.as_dvec3()),
            perspective_fov_deg: None,
            fit: Fit::ScaleToView(scale),
            margin: PAD,
            ..CameraOptions::default()
        };
        // Framed by the part's own points.
        let cam = Camera::with_bounds(
            &options,
            &points,
            &PointBounds::new(&points),
            model.mesh.center,
            model.mesh.diagonal,
        )?;
        let d = model.draw_objects(&cam, self.lines, &only);
        self.drawn.insert(key, d.clone());
        Ok(d)
    }

    /// The callouts of `parts` in rows inside `[x, y, w, h]`, smaller where they would
    /// not fit at the document's scale (an orthographic drawing scaled about its corner
    /// is the drawing at the smaller scale).
    fn lay_out(&mut self, parts: &[PartCount], area: [f64; 4]) -> Result<Vec<Callout>> {
        let drawings = parts
            .iter()
            .map(|p| self.draw(p))
            .collect::<Result<Vec<_>>>()?;
        let mut factor = 1.0;
        for _ in 0..16 {
            let scaled = drawings.iter().map(|d| scaled(d, factor)).collect();
            if let Some(out) = place(parts, scaled, area) {
                return Ok(out);
            }
            factor *= 0.85;
        }
        // Still too many: the last try, overflowing the band.
        let scaled = drawings.iter().map(|d| scaled(d, factor)).collect();
        Ok(place(parts, scaled, [area[0], area[1], area[2], f64::INFINITY]).unwrap_or_default())
    }
}

/// `d` with its points and size scaled by `factor` about its top-left corner.
fn scaled(d: &Drawing, factor: f64) -> Drawing {
    let f = factor as f32;
    let mut out = d.clone();
    out.size = d.size.map(|x| x * factor);
    out.width = (d.width as f64 * factor).ceil() as u32;
    out.height = (d.height as f64 * factor).ceil() as u32;
    for p in &mut out.polylines {
        for q in &mut p.points {
            *q = q.map(|x| x * f);
        }
    }
    out
}

/// The callouts placed left to right in rows within `area`, each row's drawings standing
/// on one line and its labels on one baseline below; `None` where they do not fit.
fn place(parts: &[PartCount], drawings: Vec<Drawing>, area: [f64; 4]) -> Option<Vec<Callout>> {
    let [x0, y0, w, h] = area;
    let label_h = LABEL_PX * 1.6;
    let labels: Vec<String> = parts
        .iter()
        .map(|p| match p.colour.is_empty() {
            true => format!("{}x {}", p.count, p.part),
            false => format!("{}x {}", p.count, p.colour.replace('_', " ")),
        })
        .collect();
    let widths: Vec<f64> = (0..parts.len())
        .map(|k| drawings[k].size[0].max(LABEL_PX * 1.5 + text_width(&labels[k]) * LABEL_PX))
        .collect();
    // Rows: runs of callouts that fit the width.
    let mut rows: Vec<std::ops::Range<usize>> = Vec::new();
    let (mut start, mut x) = (0, 0.0);
    for (k, &cw) in widths.iter().enumerate() {
        if cw > w {
            return None;
        }
        if x + cw > w && k > start {
            rows.push(start..k);
            (start, x) = (k, 0.0);
        }
        x += cw + 2.0 * PAD;
    }
    rows.push(start..parts.len());
    let mut out = Vec::with_capacity(parts.len());
    let mut drawings: Vec<Option<Drawing>> = drawings.into_iter().map(Some).collect();
    let mut y = y0;
    for row in rows {
        let tallest = row
            .clone()
            .map(|k| drawings[k].as_ref().map_or(0.0, |d| d.size[1]))
            .fold(0.0, f64::max);
        if y + tallest + label_h > y0 + h {
            return None;
        }
        let base = y + tallest + LABEL_PX;
        let mut x = x0;
        for k in row {
            let cw = widths[k];
            let d = drawings[k].take()?;
            let swatch = LABEL_PX * 0.85;
            out.push(Callout {
                label: Label {
                    at: [x + parts[k].rgb.map_or(0.0, |_| LABEL_PX * 1.5), base],
                    size: LABEL_PX,
                    bold: false,
                    text: labels[k].clone(),
                },
                swatch: parts[k].rgb.map(|c| ([x, base - swatch, swatch], c)),
                placed: Placed {
                    // Standing on the row's line, centred in its cell.
                    origin: [x + (cw - d.size[0]) / 2.0, y + tallest - d.size[1]],
                    drawing: d,
                },
            });
            x += cw + 2.0 * PAD;
        }
        y = base + LABEL_PX * 0.6 + PAD;
    }
    Some(out)
}

/// The corners of the triangles of the objects `objects` marks (centred frame).
fn object_points(model: &Model, objects: &[bool]) -> Vec<Vec3> {
    let mesh = &model.mesh;
    mesh.triangles
        .iter()
        .zip(&mesh.triangle_objects)
        .filter(|&(_, &o)| objects[o as usize])
        .flat_map(|(t, _)| t.map(|v| mesh.positions[v as usize]))
        .collect()
}

/// Per object: its extent across and up the image of `cam` (model units).
fn object_extents(model: &Model, cam: &Camera) -> Vec<[f64; 2]> {
    let mesh = &model.mesh;
    let mut b = vec![
        [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY
        ];
        mesh.objects.len()
    ];
    for (t, &o) in mesh.triangles.iter().zip(&mesh.triangle_objects) {
        let e = &mut b[o as usize];
        for &v in t {
            let p = mesh.positions[v as usize];
            let (x, y) = (p.dot(cam.right), p.dot(cam.true_up));
            *e = [e[0].min(x), e[1].max(x), e[2].min(y), e[3].max(y)];
        }
    }
    b.iter()
        .map(|e| {
            if e[0] > e[1] {
                [0.0, 0.0]
            } else {
                [(e[1] - e[0]) as f64, (e[3] - e[2]) as f64]
            }
        })
        .collect()
}
