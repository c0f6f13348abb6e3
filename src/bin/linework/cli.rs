//! Flag groups shared by the subcommands (camera, lines, weld, page, tone, raster), parsed
//! with clap's derive API: in come command-line strings, out go the library's option
//! structs (`CameraOptions`, `LineOptions`, `WeldOptions`, `SvgOptions`, `ToneOptions`,
//! `RenderOptions`). The help texts the man page and completions print are these.

use std::path::{Path, PathBuf};

use clap::builder::{StyledStr, Styles};
use clap::{Arg, Args, ValueEnum};
use glam::DVec3;

use linework::camera::{CameraOptions, Fit, Unit, ViewPreset};
use linework::drawing::{HiddenLines, KindSet, LineKind};
use linework::lines::classify::BorderBy;
use linework::lines::contour::Contours;
use linework::mesh::load::LoadOptions;
use linework::mesh::weld::WeldOptions;
use linework::model::{FeatureSize, LineOptions};
use linework::output::page::{Page, Paper};
use linework::output::SvgOptions;

/// Help text that shows the output-name placeholders `{view}` and `{n}` as written.
/// Clap turns `{n}` in help text into a line break and has no escape for it, so each
/// placeholder is set in the literal style (bold, as flag names are) with a style
/// boundary after its `{`: printed without styles (into a pipe, the man page, the
/// completions) it is the plain text.
pub fn placeholders(text: &str) -> StyledStr {
    let lit = *Styles::default().get_literal();
    let mark = |name: &str| format!("{lit}{{{lit:#}{lit}{name}}}{lit:#}");
    text.replace("{view}", &mark("view"))
        .replace("{n}", &mark("n"))
        .into()
}

/// `--format`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Format {
    Svg,
    Json,
    Pdf,
}

impl Format {
    /// The format an output name says: `.json`, `.pdf` (any case), else SVG.
    pub fn of(output: &Path) -> Format {
        match output
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
        {
            Some(e) if e == "json" => Format::Json,
            Some(e) if e == "pdf" => Format::Pdf,
            _ => Format::Svg,
        }
    }
}

/// `--view`. (The binary mirrors the library's enums so that the library needs no clap.)
#[derive(Clone, Copy, Debug, ValueEnum)]
#[allow(missing_docs)]
pub enum ViewArg {
    Iso,
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
}

/// `--hidden`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum HiddenArg {
    /// Leave hidden lines out.
    Hide,
    /// Draw them dashed.
    Dashed,
    /// Draw them solid grey.
    Show,
}

/// `--border-by`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum BorderByArg {
    /// Faces of different objects.
    Object,
    /// Faces of different materials.
    Material,
}

/// `--group-by`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum GroupByArg {
    /// One group per kind.
    None,
    /// Within each kind, one group per object.
    Object,
}

/// `--contours`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ContoursArg {
    /// Along mesh edges (exact for the mesh as it is: CAD, LEGO).
    Mesh,
    /// Smooth across faces, from normals interpolated within the crease angle (scans,
    /// curved surfaces).
    Smooth,
}

/// `--fit`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum FitArg {
    /// The projected bounding box fills the image (the tightest framing).
    Bounds,
    /// The bounding sphere fills the image, the target at its centre: the same scale
    /// from every direction.
    Sphere,
}

/// `--view`'s help.
const VIEW_HELP: &str = "Viewing direction (orthographic unless --perspective); several, comma \
    separated, draw several views of one prepared model (then -o needs {view} or {n})";

/// `--turntable`'s help.
const TURNTABLE_HELP: &str = "N views evenly around the up vector through the target, from the \
    elevation of --eye or --view, all at one scale and centre (-o needs {view} or {n})";

/// Camera flags.
#[derive(Clone, Debug, Args)]
pub struct CameraArgs {
    // The help texts of --view and --turntable name `{n}`: see `placeholders`.
    #[arg(
        long,
        value_enum,
        default_value = "iso",
        value_delimiter = ',',
        help_heading = "Camera",
        help = placeholders(VIEW_HELP)
    )]
    pub view: Vec<ViewArg>,
    #[arg(
        long,
        value_name = "N",
        value_parser = clap::value_parser!(u32).range(1..=100000),
        help_heading = "Camera",
        help = placeholders(TURNTABLE_HELP)
    )]
    pub turntable: Option<u32>,
    /// Turn the eye about the up vector through the target by DEG degrees (from the
    /// front view, 90 is the right view).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true,
        help_heading = "Camera"
    )]
    pub orbit: f64,
    /// Framing of orthographic views.
    #[arg(long, value_enum, default_value = "bounds", help_heading = "Camera")]
    pub fit: FitArg,
    /// Magnify the framed view Z times about the image centre.
    #[arg(long, value_name = "Z", default_value_t = 1.0, value_parser = parse_zoom, help_heading = "Camera")]
    pub zoom: f64,
    /// Shift the image by X,Y pixels (y down), after --zoom.
    #[arg(long, value_name = "X,Y", value_parser = parse_pan, allow_hyphen_values = true, help_heading = "Camera")]
    pub pan: Option<(f64, f64)>,
    /// Eye position X,Y,Z (overrides --view).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Camera")]
    pub eye: Option<DVec3>,
    /// Point looked at X,Y,Z [default: bounding-box centre].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Camera")]
    pub target: Option<DVec3>,
    /// Up vector X,Y,Z [default: +Y; top: -Z; bottom: +Z].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Camera")]
    pub up: Option<DVec3>,
    /// Perspective projection.
    #[arg(long, help_heading = "Camera")]
    pub perspective: bool,
    /// Vertical field of view in degrees (with --perspective).
    #[arg(
        long,
        default_value_t = 35.0,
        allow_hyphen_values = true,
        help_heading = "Camera"
    )]
    pub fov: f64,
    /// Image size WxH in pixels [default: 1024x1024].
    #[arg(long, value_parser = parse_size, help_heading = "Camera")]
    pub size: Option<(f64, f64)>,
    /// Empty border around fitted views, in pixels [default: 16].
    #[arg(long, allow_hyphen_values = true, help_heading = "Camera")]
    pub margin: Option<f64>,
}

impl CameraArgs {
    /// The views asked for, each with its name for `{view}` in output names: the
    /// preset's (`front`, …), `eye` for an explicit eye, `turntable-K` (from 1) for the
    /// frames of a turntable. An error (a usage error) for lists that contradict
    /// themselves.
    pub fn views(&self) -> Result<Vec<(String, CameraOptions)>, String> {
        if self.eye.is_some() && self.view.len() > 1 {
            return Err(
                "--eye gives one view: leave out either --eye or the list of --view".into(),
            );
        }
        if let Some(n) = self.turntable {
            if self.view.len() > 1 {
                return Err(
                    "--turntable starts from one view: give --view at most one preset".into(),
                );
            }
            let base = self.options(self.view[0]);
            return Ok(base
                .turntable(n as usize)
                .into_iter()
                .enumerate()
                .map(|(k, o)| (format!("turntable-{}", k + 1), o))
                .collect());
        }
        Ok(self
            .view
            .iter()
            .map(|&v| {
                let o = self.options(v);
                let name = if self.eye.is_some() {
                    "eye"
                } else {
                    o.view.name()
                };
                (name.to_owned(), o)
            })
            .collect())
    }

    /// The one view asked for (for commands that draw a single view).
    pub fn single(&self) -> Result<CameraOptions, String> {
        let mut views = self.views()?;
        if views.len() != 1 {
            return Err("this command draws one view: give one --view and no --turntable".into());
        }
        Ok(views.remove(0).1)
    }

    /// The library's camera options for `view`.
    fn options(&self, view: ViewArg) -> CameraOptions {
        CameraOptions {
            view: preset(view),
            eye: self.eye,
            target: self.target,
            up: self.up,
            perspective_fov_deg: self.perspective.then_some(self.fov),
            size: self
                .size
                .map_or((1024, 1024), |(w, h)| (w.ceil() as u32, h.ceil() as u32)),
            page: self
                .size
                .filter(|&(w, h)| w.fract() != 0.0 || h.fract() != 0.0),
            unit: Unit::Px,
            margin: self.margin.unwrap_or(16.0),
            orbit_deg: self.orbit,
            fit: match self.fit {
                FitArg::Bounds => Fit::Bounds,
                FitArg::Sphere => Fit::Sphere,
            },
            zoom: self.zoom,
            pan: self.pan.unwrap_or((0.0, 0.0)),
        }
    }
}

/// The library's preset for `view`.
pub fn preset(view: ViewArg) -> ViewPreset {
    match view {
        ViewArg::Iso => ViewPreset::Iso,
        ViewArg::Front => ViewPreset::Front,
        ViewArg::Back => ViewPreset::Back,
        ViewArg::Left => ViewPreset::Left,
        ViewArg::Right => ViewPreset::Right,
        ViewArg::Top => ViewPreset::Top,
        ViewArg::Bottom => ViewPreset::Bottom,
    }
}

/// Welding flags.
#[derive(Clone, Debug, Args)]
pub struct WeldArgs {
    /// Weld vertices closer than REL × bounding-box diagonal.
    #[arg(
        long,
        value_name = "REL",
        default_value_t = 1e-5,
        allow_hyphen_values = true,
        help_heading = "Mesh"
    )]
    pub weld_tolerance: f64,
    /// Do not weld (vertices are shared only where the file shares them).
    #[arg(long, conflicts_with = "weld_tolerance", help_heading = "Mesh")]
    pub no_weld: bool,
}

impl WeldArgs {
    /// The library's weld options.
    pub fn options(&self) -> WeldOptions {
        WeldOptions {
            relative_tolerance: (!self.no_weld).then_some(self.weld_tolerance),
        }
    }
}

/// What a model file may make linework read and cost (see the README, Untrusted files).
#[derive(Clone, Debug, Args)]
pub struct LoadArgs {
    /// Follow references (glTF buffers, OBJ mtllib) that are absolute paths, file: URLs or
    /// lead out of the model's folder; by default they are refused, as files from
    /// strangers may point anywhere.
    #[arg(long, help_heading = "Mesh")]
    pub allow_outside_refs: bool,
    /// Refuse a model of more than N triangles, as soon as its header or first pass
    /// shows the count (before the memory of the later stages is taken).
    #[arg(long, value_name = "N", help_heading = "Mesh")]
    pub max_triangles: Option<u64>,
    /// An LDraw parts library (the folder with parts/ and p/): where an LDraw model's
    /// subfiles that it does not carry itself are looked for.
    #[arg(long, value_name = "DIR", env = "LDRAWDIR", help_heading = "Mesh")]
    pub ldraw_library: Option<PathBuf>,
    /// Which way up an LDraw model is turned: y (+Y up, as the other formats), z (+Z up)
    /// or native (the file's own axes, -Y up).
    #[arg(long, value_enum, default_value = "y", help_heading = "Mesh")]
    pub ldraw_up: LdrawUpArg,
}

/// `--ldraw-up`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum LdrawUpArg {
    /// +Y up.
    Y,
    /// +Z up.
    Z,
    /// The file's own axes (-Y up).
    Native,
}

impl LoadArgs {
    /// The library's load options for a command that draws `kinds`: the authored lines
    /// are read where they are drawn.
    pub fn options_for(&self, kinds: KindSet) -> LoadOptions {
        LoadOptions {
            authored_lines: kinds.contains(linework::LineKind::Authored),
            ..self.options()
        }
    }

    /// The library's load options.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            allow_outside_refs: self.allow_outside_refs,
            max_triangles: self.max_triangles,
            ldraw_library: self.ldraw_library.clone(),
            // (Commands that draw the authored kind, and inspect, ask for them.)
            authored_lines: false,
            ldraw_up: match self.ldraw_up {
                LdrawUpArg::Y => linework::mesh::load::LdrawUp::Y,
                LdrawUpArg::Z => linework::mesh::load::LdrawUp::Z,
                LdrawUpArg::Native => linework::mesh::load::LdrawUp::Native,
            },
        }
    }
}

/// The crease threshold.
#[derive(Clone, Debug, Args)]
pub struct CreaseArg {
    /// Minimum angle between face normals of a crease, in degrees.
    #[arg(long, default_value_t = 40.0, value_parser = parse_angle, allow_hyphen_values = true, help_heading = "Lines")]
    pub crease_angle: f32,
}

/// Line flags.
#[derive(Clone, Debug, Args)]
pub struct LineArgs {
    #[command(flatten)]
    pub crease: CreaseArg,
    /// Hidden lines.
    #[arg(long, value_enum, default_value = "hide", help_heading = "Lines")]
    pub hidden: HiddenArg,
    /// Hidden lines behind 1 … N front-facing surfaces, in layers hidden-1 … hidden-N
    /// (one closed box in front is level 1), dashed unless --hidden show; deeper ones are
    /// left out. Costs a ray walk per hidden piece.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=linework::drawing::MAX_HIDDEN_LEVELS as i64), help_heading = "Lines")]
    pub hidden_levels: Option<u32>,
    /// Kinds of lines to draw, comma separated: silhouette, crease, boundary,
    /// intersection (where parts pass through each other), border (between parts),
    /// authored (LDraw's edge lines), suggestive (suggestive contours: where the surface
    /// is about to turn away; best with --feature-size on scans).
    #[arg(long, default_value = "silhouette,crease,boundary,intersection", value_parser = parse_kinds, help_heading = "Lines")]
    pub kinds: KindSet,
    /// What border lines separate: objects (OBJ `o`/`g`, LDraw parts, glTF primitives) or
    /// materials.
    #[arg(long, value_enum, default_value = "object", help_heading = "Lines")]
    pub border_by: BorderByArg,
    /// Silhouettes along mesh edges, or the smooth contour of the surface across faces.
    #[arg(long, value_enum, default_value = "mesh", help_heading = "Lines")]
    pub contours: ContoursArg,
    /// Group lines by part: `object` stops chains where objects (OBJ `o`/`g`, LDraw
    /// parts, glTF primitives) meet, puts each object's lines in a group labelled with its
    /// name in each SVG layer, and names it on each JSON polyline.
    #[arg(long, value_enum, default_value = "none", help_heading = "Lines")]
    pub group_by: GroupByArg,
    /// Draw the mesh smoothed at this scale, in model units (0.5) or pixels (3px): scan
    /// noise below it draws no specks or dashes, creases and boundaries stay sharp, and
    /// visibility stays exact (on the smoothed surface). 0: the mesh as it is.
    #[arg(long, value_name = "F", default_value = "0", value_parser = parse_feature_size, help_heading = "Lines")]
    pub feature_size: FeatureSize,
    /// Leave out polylines shorter than PX in the image (specks from scan noise).
    #[arg(long, value_name = "PX", default_value_t = 0.0, value_parser = parse_length, help_heading = "Lines")]
    pub min_length: f32,
    /// Stroke width of a kind (silhouette, crease, boundary, intersection, border,
    /// hidden) in pixels (in --units where a command has them), e.g. crease=0.5;
    /// repeatable.
    #[arg(long, value_name = "KIND=W", value_parser = parse_stroke, help_heading = "Lines")]
    pub stroke_width: Vec<(String, f32)>,
    /// Line colour #RRGGBB, of every kind, or of one (KIND=#RRGGBB, as for
    /// --stroke-width); repeatable, later ones win.
    #[arg(long, value_name = "[KIND=]#RRGGBB", value_parser = parse_line_color, help_heading = "Lines")]
    pub line_color: Vec<(Option<String>, [f32; 3])>,
}

impl LineArgs {
    /// The library's line options.
    pub fn options(&self) -> LineOptions {
        LineOptions {
            crease_angle_deg: self.crease.crease_angle,
            hidden: self.hidden_lines(),
            kinds: self.kinds,
            min_length_px: self.min_length,
            border_by: match self.border_by {
                BorderByArg::Object => BorderBy::Object,
                BorderByArg::Material => BorderBy::Material,
            },
            contours: match self.contours {
                ContoursArg::Mesh => Contours::Mesh,
                ContoursArg::Smooth => Contours::Smooth,
            },
            group_by_object: self.group_by == GroupByArg::Object,
            hidden_levels: self.hidden_levels.unwrap_or(0),
            feature_size: self.feature_size,
            ..LineOptions::default()
        }
    }

    /// The hidden-line mode.
    pub fn hidden_lines(&self) -> HiddenLines {
        match self.hidden {
            HiddenArg::Hide => HiddenLines::Hide,
            HiddenArg::Dashed => HiddenLines::Dashed,
            HiddenArg::Show => HiddenLines::Show,
        }
    }

    /// SVG styling for these flags.
    #[cfg_attr(not(feature = "gpu"), allow(dead_code))]
    pub fn svg_options(&self, title: String) -> SvgOptions {
        self.svg_options_from(SvgOptions::default(), title)
    }

    /// SVG styling for these flags over `defaults` (a unit's stroke widths).
    pub fn svg_options_from(&self, defaults: SvgOptions, title: String) -> SvgOptions {
        let mut o = SvgOptions {
            hidden: self.hidden_lines(),
            title,
            ..defaults
        };
        for (kind, w) in &self.stroke_width {
            match kind.as_str() {
                "silhouette" => o.silhouette_width = *w,
                "crease" => o.crease_width = *w,
                "boundary" => o.boundary_width = *w,
                "intersection" => o.intersection_width = *w,
                "border" => o.border_width = *w,
                "authored" => o.authored_width = *w,
                "suggestive" => o.suggestive_width = *w,
                _ => o.hidden_width = *w,
            }
        }
        for (kind, c) in &self.line_color {
            match kind.as_deref() {
                None => o.set_all_colors(*c),
                Some("hidden") => o.hidden_color = *c,
                Some(k) => {
                    let kind = LineKind::from_name(k).expect("checked by the parser");
                    o.colors[kind as usize] = *c;
                }
            }
        }
        o
    }
}

/// The input mesh argument.
#[derive(Clone, Debug, Args)]
pub struct MeshArg {
    /// Mesh file: OBJ, STL (binary or ASCII), PLY (ASCII or binary), glTF 2.0 (.gltf or
    /// .glb) or LDraw (.ldr, .mpd, .dat), read as its extension says, else as its content
    /// looks.
    pub mesh: PathBuf,
}

pub fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|_| format!("`{s}` is not X,Y,Z"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(DVec3::new(x, y, z)),
        _ => Err(format!("`{s}` is not X,Y,Z (three finite numbers)")),
    }
}

fn parse_zoom(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(z) if z.is_finite() && z > 0.0 => Ok(z),
        _ => Err(format!("`{s}` is not a positive magnification")),
    }
}

fn parse_pan(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("`{s}` is not X,Y (two finite numbers)");
    let (x, y) = s.split_once(',').ok_or_else(bad)?;
    match (x.trim().parse::<f64>(), y.trim().parse::<f64>()) {
        (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => Ok((x, y)),
        _ => Err(bad()),
    }
}

fn parse_size(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("`{s}` is not WxH, e.g. 1024x768");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (f64, f64) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if !(w > 0.0 && h > 0.0 && w <= 32768.0 && h <= 32768.0) {
        return Err(format!(
            "`{s}`: each side must be more than 0 and at most 32768"
        ));
    }
    Ok((w, h))
}

/// `--units`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum UnitArg {
    /// Pixels (1/96 in).
    Px,
    /// Millimetres.
    Mm,
    /// Inches.
    In,
}

/// Parses `A4`, `letter,landscape`, ….
pub fn parse_paper(s: &str) -> Result<Paper, String> {
    Paper::parse(s)
}

/// The drawing's unit and scale, and paper: `draw`'s page flags (`sheet` has its own).
#[derive(Clone, Debug, Args)]
pub struct PageArgs {
    /// Unit of the drawing: its coordinates and size, --size, --margin, --pan,
    /// --stroke-width and --scale [default: px; mm with --paper, in with letter or legal].
    #[arg(long, value_enum, help_heading = "Page")]
    pub units: Option<UnitArg>,
    /// Drawing units per model unit (LDraw: --units mm --scale 0.4 is 1:1). The view is
    /// not fitted: the target sits at the image centre, so views and models line up;
    /// without --size or --paper the drawing is sized to the view.
    #[arg(long, value_name = "S", value_parser = parse_scale, help_heading = "Page")]
    pub scale: Option<f64>,
    /// Paper A0..A5, letter or legal [,landscape]: the drawing's size; without --scale,
    /// the largest standard scale (1:1, 1:2, 1:2.5, 1:5, 2:1, …) that fits within the
    /// margins.
    #[arg(long, value_name = "NAME[,landscape]", value_parser = parse_paper, help_heading = "Page")]
    pub paper: Option<Paper>,
}

/// `draw`'s --size, in its --units.
pub fn size_in_units(arg: Arg) -> Arg {
    arg.help(
        "Drawing size WxH in --units [default: 1024x1024 px; with --paper, the paper's; with \
         --scale alone, the view's]",
    )
}

/// `draw`'s --margin, in its --units.
pub fn margin_in_units(arg: Arg) -> Arg {
    arg.help(
        "Empty border around fitted views, in --units [default: 16 px; 5 mm in mm or in; 10 mm \
         with --paper]",
    )
}

/// `draw`'s --pan, in its --units.
pub fn pan_in_units(arg: Arg) -> Arg {
    arg.help("Shift the image by X,Y in --units (y down), after --zoom")
}

fn parse_scale(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
        _ => Err(format!("`{s}` is not a scale (a positive number)")),
    }
}

impl PageArgs {
    /// The library's page for these flags and `camera`'s --size and --margin.
    pub fn page(&self, camera: &CameraArgs) -> Page {
        Page {
            size: camera.size,
            margin: camera.margin,
            ..self.page_without_camera()
        }
    }

    fn page_without_camera(&self) -> Page {
        Page {
            unit: self.units.map(|u| match u {
                UnitArg::Px => Unit::Px,
                UnitArg::Mm => Unit::Mm,
                UnitArg::In => Unit::In,
            }),
            scale: self.scale,
            paper: self.paper,
            size: None,
            margin: None,
        }
    }

    /// Sets `options` (from `camera`'s flags) to this unit, scale and paper; a usage
    /// error for flags that contradict each other.
    pub fn apply(&self, camera: &CameraArgs, options: &mut CameraOptions) -> Result<(), String> {
        if self.scale.is_some() && camera.perspective {
            return Err("--scale draws orthographic views: leave out --perspective".into());
        }
        if self.scale.is_some() && camera.fit != FitArg::Bounds {
            return Err("--scale does not fit the view: leave out --fit".into());
        }
        self.page(camera).apply(options)
    }

    /// Stroke widths for the unit: today's pixels, or ISO 128's pen widths in mm (0.7
    /// outline, 0.5 boundary and intersection, 0.35 crease, 0.25 border and hidden).
    pub fn svg_defaults(&self) -> SvgOptions {
        Page {
            size: None,
            margin: None,
            ..self.page_without_camera()
        }
        .svg_defaults()
    }
}

fn parse_angle(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(a) if (0.0..=180.0).contains(&a) => Ok(a),
        _ => Err(format!("`{s}` is not an angle between 0 and 180 degrees")),
    }
}

pub fn parse_feature_size(s: &str) -> Result<FeatureSize, String> {
    s.parse()
}

fn parse_length(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(l) if l >= 0.0 && l.is_finite() => Ok(l),
        _ => Err(format!("`{s}` is not a length in pixels (>= 0)")),
    }
}

pub fn parse_kinds(s: &str) -> Result<KindSet, String> {
    KindSet::parse(s.split(','))
}

/// The kinds `--stroke-width` and `--line-color` name: the line kinds, and `hidden`.
const STYLED: [&str; 8] = [
    "silhouette",
    "crease",
    "boundary",
    "intersection",
    "border",
    "authored",
    "suggestive",
    "hidden",
];

fn styled_kind(k: &str) -> Result<(), String> {
    if STYLED.contains(&k) {
        Ok(())
    } else {
        Err(format!("unknown kind `{k}` ({})", STYLED.join(", ")))
    }
}

fn parse_stroke(s: &str) -> Result<(String, f32), String> {
    let (k, w) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not KIND=WIDTH"))?;
    styled_kind(k)?;
    match w.parse::<f32>() {
        Ok(w) if w > 0.0 && w.is_finite() => Ok((k.to_owned(), w)),
        _ => Err(format!("`{w}` is not a positive width")),
    }
}

fn parse_line_color(s: &str) -> Result<(Option<String>, [f32; 3]), String> {
    match s.split_once('=') {
        Some((k, c)) => {
            styled_kind(k)?;
            Ok((Some(k.to_owned()), parse_color(c)?))
        }
        None => Ok((None, parse_color(s)?)),
    }
}

/// `--fill`.
#[cfg(feature = "gpu")]
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum FillArg {
    Gooch,
    Diffuse,
    Normals,
    Depth,
    None,
}

/// `--colors`.
#[cfg(feature = "gpu")]
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ColorsArg {
    /// Materials' colours, --base for faces without one.
    Material,
    /// --base everywhere.
    Base,
}

/// `--shading`.
#[cfg(feature = "gpu")]
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum ShadingArg {
    Flat,
    Smooth,
}

/// Tone-fill flags (Gooch et al. 1998), shared by `render` and `draw --underlay tone`.
#[cfg(feature = "gpu")]
#[derive(Clone, Debug, Args)]
pub struct ToneArgs {
    /// Fill: Gooch tone, k_d·max(0, l·n), normal map, linearised depth, or none.
    #[arg(long, value_enum, default_value = "gooch", help_heading = "Tone")]
    pub fill: FillArg,
    /// k_blue, the cool colour.
    #[arg(long, default_value = "#000066", value_parser = parse_color, help_heading = "Tone")]
    pub cool: [f32; 3],
    /// k_yellow, the warm colour.
    #[arg(long, default_value = "#666600", value_parser = parse_color, help_heading = "Tone")]
    pub warm: [f32; 3],
    /// α: how much of k_d the cool tone takes.
    #[arg(
        long,
        default_value_t = 0.2,
        allow_hyphen_values = true,
        help_heading = "Tone"
    )]
    pub alpha: f32,
    /// β: how much of k_d the warm tone takes.
    #[arg(
        long,
        default_value_t = 0.6,
        allow_hyphen_values = true,
        help_heading = "Tone"
    )]
    pub beta: f32,
    /// k_d, the object colour (of faces without a material colour, with --colors
    /// material).
    #[arg(long, default_value = "#ffffff", value_parser = parse_color, help_heading = "Tone")]
    pub base: [f32; 3],
    /// k_d per face: the material's diffuse colour (OBJ Kd, glTF base colour) where
    /// the file has one, or --base everywhere.
    #[arg(long, value_enum, default_value = "material", help_heading = "Tone")]
    pub colors: ColorsArg,
    /// Direction toward the light: `right` (the camera's right axis) or X,Y,Z.
    #[arg(long, default_value = "right", value_parser = parse_light, allow_hyphen_values = true, help_heading = "Tone")]
    pub light: linework::render::Light,
    /// Face normals, or vertex normals averaged up to the crease angle.
    #[arg(long, value_enum, default_value = "flat", help_heading = "Tone")]
    pub shading: ShadingArg,
}

#[cfg(feature = "gpu")]
impl ToneArgs {
    /// The library's tone options; `crease` bounds smooth shading.
    pub fn options(&self, crease: f32) -> linework::render::ToneOptions {
        use linework::render::{Fill, Shading, ToneOptions};
        ToneOptions {
            fill: match self.fill {
                FillArg::Gooch => Fill::Gooch,
                FillArg::Diffuse => Fill::Diffuse,
                FillArg::Normals => Fill::Normals,
                FillArg::Depth => Fill::Depth,
                FillArg::None => Fill::None,
            },
            cool: self.cool,
            warm: self.warm,
            alpha: self.alpha,
            beta: self.beta,
            base: self.base,
            light: self.light,
            shading: match self.shading {
                ShadingArg::Flat => Shading::Flat,
                ShadingArg::Smooth => Shading::Smooth,
            },
            crease_angle_deg: crease,
            material_colors: self.colors == ColorsArg::Material,
        }
    }
}

/// `--lines on|off`.
#[cfg(feature = "gpu")]
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum OnOff {
    On,
    Off,
}

/// Raster flags of `render` and `view`.
#[cfg(feature = "gpu")]
#[derive(Clone, Debug, Args)]
pub struct RasterArgs {
    /// Draw the vector lines over the fill.
    #[arg(
        long = "lines",
        value_enum,
        default_value = "on",
        help_heading = "Raster"
    )]
    pub draw_lines: OnOff,
    /// Samples per pixel (lavapipe supports 1 and 4).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=4), help_heading = "Raster")]
    pub msaa: u32,
    /// Background: #RRGGBB or `transparent`.
    #[arg(long, default_value = "#ffffff", value_parser = parse_background, help_heading = "Raster")]
    pub background: Background,
}

#[cfg(feature = "gpu")]
impl RasterArgs {
    /// Whether the lines are drawn.
    pub fn lines_on(&self) -> bool {
        self.draw_lines == OnOff::On
    }

    /// The library's render options for these flags and the tone and line flags.
    pub fn options(&self, tone: &ToneArgs, lines: &LineArgs) -> linework::render::RenderOptions {
        linework::render::RenderOptions {
            tone: tone.options(lines.crease.crease_angle),
            lines: self.lines_on(),
            msaa: self.msaa,
            background: self.background.0,
            svg: lines.svg_options(String::new()),
        }
    }
}

/// `#RRGGBB` → 0–1 per channel.
pub fn parse_color(s: &str) -> Result<[f32; 3], String> {
    linework::output::parse_color(s)
}

/// A background colour, or `None` for transparent.
#[cfg(feature = "gpu")]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Background(pub Option<[f32; 3]>);

/// `#RRGGBB` or `transparent`.
#[cfg(feature = "gpu")]
pub fn parse_background(s: &str) -> Result<Background, String> {
    if s == "transparent" {
        Ok(Background(None))
    } else {
        parse_color(s)
            .map(|c| Background(Some(c)))
            .map_err(|e| format!("{e} or `transparent`"))
    }
}

#[cfg(feature = "gpu")]
fn parse_light(s: &str) -> Result<linework::render::Light, String> {
    if s == "right" {
        return Ok(linework::render::Light::CameraRight);
    }
    let v = parse_vec3(s).map_err(|_| format!("`{s}` is not `right` or X,Y,Z"))?;
    if v.length() == 0.0 {
        return Err("the light direction must not be 0,0,0".into());
    }
    Ok(linework::render::Light::Direction(v.as_vec3()))
}
