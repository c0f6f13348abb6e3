//! Sheets: the standard orthographic views of a model at one scale, arranged as first-
//! or third-angle projection requires, an isometric view in the free corner, each view
//! labelled, inside a frame with a title block (file name, scale, projection symbol,
//! date) — the drawing every CAD system prints (`linework sheet`).
//!
//! Each view is exactly what [`Model::draw`] gives for its preset at the sheet's scale
//! (the target, the bounding-box centre, at the centre of its cell), moved into place.
//! Views in one column share their x axis and views in one row their y axis, to the
//! pixel, because the target lies at the centre of every cell of a column and a row.

use std::fmt::Write as _;

use crate::camera::{scale_label, standard_scales, CameraOptions, Fit, Unit, ViewPreset};
use crate::drawing::Drawing;
use crate::error::{Error, Result};
use crate::model::{LineOptions, Model};
use crate::output::numbers::fmt_num;
use crate::output::style::SvgOptions;
use crate::output::svg::{camera_desc, escape, svg_open, write_view};

/// Where the views go around the front view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Angle {
    /// Third-angle projection (America, Japan): the top view above the front view, the
    /// right view to its right.
    #[default]
    Third,
    /// First-angle projection (Europe, ISO's default): the top view below the front
    /// view, the right view to its left.
    First,
}

impl Angle {
    /// `third` or `first`.
    pub fn name(self) -> &'static str {
        match self {
            Angle::Third => "third",
            Angle::First => "first",
        }
    }
}

/// What a sheet shows and on what paper.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetOptions {
    /// The views. Default: front, top, right, iso.
    pub views: Vec<ViewPreset>,
    /// First- or third-angle arrangement. Default: third.
    pub angle: Angle,
    /// The drawing's unit. Default: mm.
    pub unit: Unit,
    /// The paper size in `unit`; `None`: sized to the views (then `scale` is needed).
    /// Default: A3 landscape, 420 × 297 mm.
    pub paper: Option<(f64, f64)>,
    /// Drawing units per model unit; `None`: the largest standard scale at which the
    /// views fit the paper. Default: `None`.
    pub scale: Option<f64>,
    /// The empty border around the frame, in `unit`. Default: 10 mm.
    pub margin: f64,
    /// The drawing's title (the file name). Default: empty.
    pub title: String,
    /// The date in the title block. Default: empty (`linework sheet` writes today's).
    pub date: String,
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions {
            views: vec![
                ViewPreset::Front,
                ViewPreset::Top,
                ViewPreset::Right,
                ViewPreset::Iso,
            ],
            angle: Angle::Third,
            unit: Unit::Mm,
            paper: Some((420.0, 297.0)),
            scale: None,
            margin: 10.0,
            title: String::new(),
            date: String::new(),
        }
    }
}

/// One view placed on a sheet.
#[derive(Clone, Debug)]
pub struct SheetView {
    /// The preset.
    pub view: ViewPreset,
    /// Top-left corner of its cell on the sheet, in the sheet's unit.
    pub origin: [f64; 2],
    /// What `draw` gives for this view (its size is the cell's).
    pub drawing: Drawing,
}

/// A laid-out sheet.
#[derive(Clone, Debug)]
pub struct Sheet {
    /// Paper size in `unit`.
    pub size: [f64; 2],
    /// The unit.
    pub unit: Unit,
    /// Drawing units per model unit, shared by every view.
    pub scale: f64,
    /// The arrangement.
    pub angle: Angle,
    /// The views, in the order asked for.
    pub views: Vec<SheetView>,
    /// The frame: x, y, width, height in `unit`.
    pub frame: [f64; 4],
    /// The title block, at the frame's bottom-right corner: x, y, width, height.
    pub title_block: [f64; 4],
    /// Title and date, as given.
    pub title: String,
    /// The date.
    pub date: String,
}

impl ViewPreset {
    /// The cell of this view relative to the front view's (column right, row down) in
    /// `angle` projection; `None` for the isometric view, which takes a free corner.
    fn cell(self, angle: Angle) -> Option<(i32, i32)> {
        let third = match self {
            ViewPreset::Front => (0, 0),
            ViewPreset::Top => (0, -1),
            ViewPreset::Bottom => (0, 1),
            ViewPreset::Right => (1, 0),
            ViewPreset::Left => (-1, 0),
            ViewPreset::Back => (2, 0),
            ViewPreset::Iso => return None,
        };
        Some(match angle {
            Angle::Third => third,
            Angle::First => (-third.0, -third.1),
        })
    }

    /// The label under the view.
    pub fn label(self) -> &'static str {
        match self {
            ViewPreset::Iso => "ISOMETRIC",
            ViewPreset::Front => "FRONT",
            ViewPreset::Back => "BACK",
            ViewPreset::Left => "LEFT",
            ViewPreset::Right => "RIGHT",
            ViewPreset::Top => "TOP",
            ViewPreset::Bottom => "BOTTOM",
        }
    }
}

/// Millimetres in `unit`.
fn mm(unit: Unit) -> f64 {
    Unit::Mm.px() / unit.px()
}

/// Lays out the views of `model` on a sheet (see the module's documentation).
pub fn layout(model: &Model, options: &SheetOptions, lines: &LineOptions) -> Result<Sheet> {
    let unit = options.unit;
    let k = mm(unit);
    check_views(&options.views)?;
    let grid = Grid::new(options);
    let (col_half, row_half) = grid.half_extents(model)?;
    let model_w: f64 = col_half.iter().map(|h| 2.0 * h).sum();
    let model_h: f64 = row_half.iter().map(|h| 2.0 * h).sum();

    let sp = Spacing::new(k);
    let fixed_w = (grid.ncols - 1) as f64 * sp.gap + 2.0 * sp.pad;
    let fixed_h = (grid.nrows - 1) as f64 * sp.gap + 2.0 * sp.pad + sp.label + sp.tb_h;
    let (size, scale) = paper_and_scale(options, [model_w, model_h], [fixed_w, fixed_h], k)?;
    let m = options.margin;
    let frame = [m, m, size[0] - 2.0 * m, size[1] - 2.0 * m];
    let tb_w = (180.0 * k).min(frame[2]);
    let title_block = [
        frame[0] + frame[2] - tb_w,
        frame[1] + frame[3] - sp.tb_h,
        tb_w,
        sp.tb_h,
    ];

    let cells = Cells::new(&col_half, &row_half, scale, frame, &sp);
    let views = draw_views(model, lines, &grid, &cells, unit, scale)?;
    Ok(Sheet {
        size,
        unit,
        scale,
        angle: options.angle,
        views,
        frame,
        title_block,
        title: options.title.clone(),
        date: options.date.clone(),
    })
}

/// Refuses an empty list of views and a view listed twice.
fn check_views(views: &[ViewPreset]) -> Result<()> {
    if views.is_empty() {
        return Err(Error::Option("a sheet needs at least one view".into()));
    }
    for (i, v) in views.iter().enumerate() {
        if views[..i].contains(v) {
            return Err(Error::Option(format!(
                "the view {} is listed twice",
                v.name()
            )));
        }
    }
    Ok(())
}

/// The views in their cells (column right, row down, relative to the front view's), and
/// the grid of columns and rows they span.
struct Grid {
    /// Each view and its cell, in the order asked for.
    placed: Vec<(ViewPreset, (i32, i32))>,
    /// The leftmost column.
    c0: i32,
    /// The top row.
    r0: i32,
    /// Columns spanned.
    ncols: usize,
    /// Rows spanned.
    nrows: usize,
}

impl Grid {
    /// Cells: the orthographic views where the projection puts them, the isometric one
    /// in the first free corner (top right, bottom right, top left, bottom left).
    fn new(options: &SheetOptions) -> Grid {
        let mut cells: Vec<(i32, i32)> = Vec::new();
        for v in &options.views {
            if let Some(c) = v.cell(options.angle) {
                cells.push(c);
            }
        }
        if cells.is_empty() {
            cells.push((0, 0));
        }
        let (c0, c1) = (
            cells.iter().map(|c| c.0).min().unwrap(),
            cells.iter().map(|c| c.0).max().unwrap(),
        );
        let (r0, r1) = (
            cells.iter().map(|c| c.1).min().unwrap(),
            cells.iter().map(|c| c.1).max().unwrap(),
        );
        let has_ortho = options
            .views
            .iter()
            .any(|v| v.cell(options.angle).is_some());
        let iso_cell = [(c1, r0), (c1, r1), (c0, r0), (c0, r1)]
            .into_iter()
            .find(|c| !has_ortho || !cells.contains(c))
            .unwrap_or((c1 + 1, r0));
        let placed: Vec<(ViewPreset, (i32, i32))> = options
            .views
            .iter()
            .map(|&v| (v, v.cell(options.angle).unwrap_or(iso_cell)))
            .collect();
        let (c0, c1) = (
            placed.iter().map(|p| p.1 .0).min().unwrap(),
            placed.iter().map(|p| p.1 .0).max().unwrap(),
        );
        let (r0, r1) = (
            placed.iter().map(|p| p.1 .1).min().unwrap(),
            placed.iter().map(|p| p.1 .1).max().unwrap(),
        );
        let (ncols, nrows) = ((c1 - c0 + 1) as usize, (r1 - r0 + 1) as usize);
        Grid {
            placed,
            c0,
            r0,
            ncols,
            nrows,
        }
    }

    /// The column and row index of cell `(c, r)`.
    fn index(&self, (c, r): (i32, i32)) -> (usize, usize) {
        ((c - self.c0) as usize, (r - self.r0) as usize)
    }

    /// Half-extents of each view about the target (model units); a column is as wide
    /// and a row as tall as its largest view.
    fn half_extents(&self, model: &Model) -> Result<(Vec<f64>, Vec<f64>)> {
        let mut col_half = vec![0.0f64; self.ncols];
        let mut row_half = vec![0.0f64; self.nrows];
        let diag = model.mesh.diagonal.max(1e-30);
        for &(v, cell) in &self.placed {
            let cam = model.camera(&CameraOptions {
                view: v,
                ..CameraOptions::default()
            })?;
            let reach = |axis: glam::Vec3| {
                model
                    .mesh
                    .positions
                    .iter()
                    .map(|p| (*p - cam.target).dot(axis).abs() as f64)
                    .fold(diag * 1e-3, f64::max)
            };
            let (ci, ri) = self.index(cell);
            col_half[ci] = col_half[ci].max(reach(cam.right));
            row_half[ri] = row_half[ri].max(reach(cam.true_up));
        }
        Ok((col_half, row_half))
    }
}

/// The fixed spacing of a sheet, in its unit.
struct Spacing {
    /// Between cells: room for a label.
    gap: f64,
    /// Inside the frame.
    pad: f64,
    /// Below the lowest row.
    label: f64,
    /// The title block's height.
    tb_h: f64,
}

impl Spacing {
    /// The spacing for `k` units per millimetre.
    fn new(k: f64) -> Spacing {
        Spacing {
            gap: 15.0 * k,
            pad: 8.0 * k,
            label: 8.0 * k,
            tb_h: 24.0 * k,
        }
    }
}

/// The paper size and the scale: the paper asked for and the scale given (checked to
/// fit) or the largest standard one that fits, or without paper, the paper the views
/// need at the scale given. `model` is the views' extent in model units, `fixed` the
/// spacing around them in the unit.
fn paper_and_scale(
    options: &SheetOptions,
    model: [f64; 2],
    fixed: [f64; 2],
    k: f64,
) -> Result<([f64; 2], f64)> {
    let ([model_w, model_h], [fixed_w, fixed_h]) = (model, fixed);
    let m = options.margin;
    if !(m.is_finite() && m >= 0.0) {
        return Err(Error::Option(format!("margin {m} must be 0 or more")));
    }
    let scale_ok = |s: f64| s.is_finite() && s > 0.0;
    Ok(match (options.paper, options.scale) {
        (Some((w, h)), scale) => {
            if !(w > 2.0 * m && h > 2.0 * m && w.is_finite() && h.is_finite()) {
                return Err(Error::Option(format!(
                    "paper {w}x{h} leaves no room inside a margin of {m}"
                )));
            }
            let room = ((w - 2.0 * m - fixed_w) / model_w).min((h - 2.0 * m - fixed_h) / model_h);
            let scale = match scale {
                Some(s) if scale_ok(s) => {
                    if s > room * (1.0 + 1e-9) {
                        return Err(Error::Option(format!(
                            "at {} the views do not fit the paper: the largest scale that fits is {}",
                            scale_label(s),
                            standard_scales()
                                .find(|&r| r <= room)
                                .map_or("none".into(), scale_label)
                        )));
                    }
                    s
                }
                Some(s) => return Err(Error::Option(format!("scale {s} must be positive"))),
                None => standard_scales()
                    .find(|&r| r <= room * (1.0 + 1e-9))
                    .ok_or_else(|| Error::Option("the paper is too small for the views".into()))?,
            };
            ([w, h], scale)
        }
        (None, Some(s)) if scale_ok(s) => {
            let w = (model_w * s + fixed_w).max(60.0 * k) + 2.0 * m;
            let h = model_h * s + fixed_h + 2.0 * m;
            ([w, h], s)
        }
        (None, s) => {
            return Err(Error::Option(format!(
                "a sheet without paper needs a positive scale, not {s:?}"
            )))
        }
    })
}

/// The cells' sizes and top-left corners on the sheet, in its unit: the grid centred in
/// the frame above the title block.
struct Cells {
    /// Width of each column.
    col_w: Vec<f64>,
    /// Height of each row.
    row_h: Vec<f64>,
    /// Left edge of each column.
    col_x: Vec<f64>,
    /// Top edge of each row.
    row_y: Vec<f64>,
}

impl Cells {
    /// The cells of columns and rows `col_half` and `row_half` (model units) wide and
    /// tall at `scale`, in `frame`.
    fn new(col_half: &[f64], row_half: &[f64], scale: f64, frame: [f64; 4], sp: &Spacing) -> Cells {
        let (ncols, nrows) = (col_half.len(), row_half.len());
        let Spacing {
            gap,
            pad,
            label,
            tb_h,
        } = *sp;
        let col_w: Vec<f64> = col_half.iter().map(|h| 2.0 * h * scale).collect();
        let row_h: Vec<f64> = row_half.iter().map(|h| 2.0 * h * scale).collect();
        let grid_w = col_w.iter().sum::<f64>() + (ncols - 1) as f64 * gap;
        let grid_h = row_h.iter().sum::<f64>() + (nrows - 1) as f64 * gap;
        let x0 = frame[0] + (frame[2] - grid_w) / 2.0;
        let y0 = frame[1] + pad + ((frame[3] - tb_h - 2.0 * pad - label) - grid_h).max(0.0) / 2.0;
        let col_x: Vec<f64> = (0..ncols)
            .map(|c| x0 + col_w[..c].iter().sum::<f64>() + c as f64 * gap)
            .collect();
        let row_y: Vec<f64> = (0..nrows)
            .map(|r| y0 + row_h[..r].iter().sum::<f64>() + r as f64 * gap)
            .collect();
        Cells {
            col_w,
            row_h,
            col_x,
            row_y,
        }
    }
}

/// Each view of `grid` drawn as [`Model::draw`] draws it at `scale`, in its cell.
fn draw_views(
    model: &Model,
    lines: &LineOptions,
    grid: &Grid,
    cells: &Cells,
    unit: Unit,
    scale: f64,
) -> Result<Vec<SheetView>> {
    let px = unit.px();
    grid.placed
        .iter()
        .map(|&(v, cell)| {
            let (ci, ri) = grid.index(cell);
            let camera = CameraOptions {
                view: v,
                unit,
                fit: Fit::Scale(scale * px),
                page: Some((cells.col_w[ci] * px, cells.row_h[ri] * px)),
                margin: 0.0,
                ..CameraOptions::default()
            };
            Ok(SheetView {
                view: v,
                origin: [cells.col_x[ci], cells.row_y[ri]],
                drawing: model.draw(&camera, lines)?,
            })
        })
        .collect::<Result<Vec<_>>>()
}

/// A drawn item of a sheet other than the views: a stroked line or circle, or text.
#[derive(Clone, Debug, PartialEq)]
pub enum Mark {
    /// A polyline (closed where asked) of stroke width `width`.
    Lines {
        /// Points in the sheet's unit.
        points: Vec<[f64; 2]>,
        /// Joined back to the first point.
        closed: bool,
        /// Stroke width in the unit.
        width: f64,
    },
    /// A circle.
    Circle {
        /// Centre.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
        /// Stroke width.
        width: f64,
    },
    /// Text on a baseline.
    Text {
        /// Anchor point on the baseline.
        at: [f64; 2],
        /// Letter height (font size) in the unit.
        size: f64,
        /// Centred on `at` (else starting there).
        centred: bool,
        /// The text.
        text: String,
    },
}

impl Sheet {
    /// The frame, the title block, the projection symbol and every text: what the sheet
    /// draws besides the views.
    pub fn marks(&self) -> Vec<Mark> {
        let k = mm(self.unit);
        let rect = |[x, y, w, h]: [f64; 4], width: f64| Mark::Lines {
            points: vec![[x, y], [x + w, y], [x + w, y + h], [x, y + h]],
            closed: true,
            width,
        };
        let line = |a: [f64; 2], b: [f64; 2], width: f64| Mark::Lines {
            points: vec![a, b],
            closed: false,
            width,
        };
        let text = |at: [f64; 2], size: f64, centred: bool, text: String| Mark::Text {
            at,
            size,
            centred,
            text,
        };
        let mut out = vec![rect(self.frame, 0.7 * k)];
        // Labels under the views.
        for v in &self.views {
            let [x, y] = v.origin;
            let at = [x + v.drawing.size[0] / 2.0, y + v.drawing.size[1] + 7.0 * k];
            out.push(text(at, 3.5 * k, true, v.view.label().to_owned()));
        }
        // Title block: the title across the top half, scale | projection | date below.
        let [x, y, w, h] = self.title_block;
        out.push(rect(self.title_block, 0.5 * k));
        out.push(line([x, y + h / 2.0], [x + w, y + h / 2.0], 0.35 * k));
        let third = w / 3.0;
        for i in 1..3 {
            let xi = x + third * i as f64;
            out.push(line([xi, y + h / 2.0], [xi, y + h], 0.35 * k));
        }
        out.push(text(
            [x + 3.0 * k, y + h / 2.0 - 3.5 * k],
            5.0 * k,
            false,
            self.title.clone(),
        ));
        let small = 2.5 * k;
        let caption_y = y + h / 2.0 + 3.5 * k;
        let value_y = y + h - 2.5 * k;
        for (i, (caption, value)) in [
            ("SCALE", scale_label(self.scale)),
            ("PROJECTION", String::new()),
            ("DATE", self.date.clone()),
        ]
        .into_iter()
        .enumerate()
        {
            let cx = x + third * i as f64 + 2.0 * k;
            out.push(text([cx, caption_y], small, false, caption.to_owned()));
            if !value.is_empty() {
                out.push(text([cx, value_y], 3.5 * k, false, value));
            }
        }
        out.push(text(
            [x + w - 2.0 * k - 8.0 * k, caption_y],
            small,
            false,
            self.unit.name().to_owned(),
        ));
        // The projection symbol (ISO 5456-2): a truncated cone's elevation and its end
        // view, the end view on the side the projection puts it.
        let cy = y + h * 0.75 + 0.5 * k;
        let (big, small_r, len) = (3.0 * k, 1.5 * k, 6.0 * k);
        let mid = x + third * 1.5 + 3.0 * k;
        let (circles_x, cone_x) = match self.angle {
            Angle::Third => (mid - 5.0 * k, mid),
            Angle::First => (mid + len + 5.0 * k, mid - 2.0 * k),
        };
        out.push(Mark::Circle {
            centre: [circles_x, cy],
            radius: big,
            width: 0.35 * k,
        });
        out.push(Mark::Circle {
            centre: [circles_x, cy],
            radius: small_r,
            width: 0.35 * k,
        });
        // The elevation: narrow end at the left, as seen from the end view's side.
        out.push(Mark::Lines {
            points: vec![
                [cone_x, cy - small_r],
                [cone_x + len, cy - big],
                [cone_x + len, cy + big],
                [cone_x, cy + small_r],
            ],
            closed: true,
            width: 0.35 * k,
        });
        out
    }
}

/// The sheet as SVG: a `frame` layer (frame, title block, symbol), a `text` layer, and
/// one layer `view-NAME` per view holding that view's layers (ids `NAME-silhouette`, …),
/// with its cell's size and the scale as `data-width`, `data-height`, `data-scale`.
pub fn to_svg(sheet: &Sheet, options: &SvgOptions) -> String {
    let mut s = String::new();
    svg_open(&mut s, sheet.size, sheet.unit, &options.title);
    let _ = writeln!(
        s,
        "<desc>linework sheet, {} angle projection, scale {}</desc>",
        sheet.angle.name(),
        scale_label(sheet.scale)
    );
    let n = |x: f64| fmt_num(x, 4);
    let marks = sheet.marks();
    let _ = writeln!(
        s,
        r##"<g id="frame" inkscape:groupmode="layer" inkscape:label="frame" fill="none" stroke="#000000" stroke-linecap="round" stroke-linejoin="round">"##
    );
    for m in &marks {
        match m {
            Mark::Lines {
                points,
                closed,
                width,
            } => {
                let mut d = String::new();
                for (i, p) in points.iter().enumerate() {
                    let _ = write!(
                        d,
                        "{}{} {}",
                        if i == 0 { 'M' } else { 'L' },
                        n(p[0]),
                        n(p[1])
                    );
                }
                if *closed {
                    d.push('Z');
                }
                let _ = writeln!(s, r#"<path d="{d}" stroke-width="{}"/>"#, n(*width));
            }
            Mark::Circle {
                centre,
                radius,
                width,
            } => {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{}" cy="{}" r="{}" stroke-width="{}"/>"#,
                    n(centre[0]),
                    n(centre[1]),
                    n(*radius),
                    n(*width)
                );
            }
            Mark::Text { .. } => {}
        }
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(
        s,
        r##"<g id="text" inkscape:groupmode="layer" inkscape:label="text" fill="#000000" font-family="DejaVu Sans, Helvetica, Arial, sans-serif">"##
    );
    for m in &marks {
        if let Mark::Text {
            at,
            size,
            centred,
            text,
        } = m
        {
            let anchor = if *centred {
                r#" text-anchor="middle""#
            } else {
                ""
            };
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" font-size="{}"{anchor}>{}</text>"#,
                n(at[0]),
                n(at[1]),
                n(*size),
                escape(text)
            );
        }
    }
    let _ = writeln!(s, "</g>");
    for v in &sheet.views {
        let name = v.view.name();
        let _ = writeln!(
            s,
            r#"<g id="view-{name}" inkscape:groupmode="layer" inkscape:label="{name}" transform="translate({} {})" data-width="{}" data-height="{}" data-scale="{}">"#,
            n(v.origin[0]),
            n(v.origin[1]),
            fmt_num(v.drawing.size[0], 9),
            fmt_num(v.drawing.size[1], 9),
            fmt_num(sheet.scale, 9),
        );
        let _ = writeln!(s, "{}", camera_desc(&v.drawing));
        write_view(&mut s, &v.drawing, options, None, &format!("{name}-"));
        let _ = writeln!(s, "</g>");
    }
    s.push_str("</svg>\n");
    s
}

/// Today's date (UTC) as `YYYY-MM-DD`, or the date of `SOURCE_DATE_EPOCH` where it is
/// set (reproducible output).
pub fn today() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    // Howard Hinnant's days-to-civil.
    let z = secs.div_euclid(86400) + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    #[test]
    fn dates_are_civil() {
        for (secs, date) in [
            ("0", "1970-01-01"),
            ("951782400", "2000-02-29"),
            ("1797292800", "2026-12-15"),
        ] {
            std::env::set_var("SOURCE_DATE_EPOCH", secs);
            assert_eq!(super::today(), date);
        }
        std::env::remove_var("SOURCE_DATE_EPOCH");
    }
}
