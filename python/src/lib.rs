//! `linework._linework`: the Python package's native module, a thin layer over the
//! library. Options arrive as the CLI's names and values (strings for enums, tuples for
//! vectors) and become the library's option structs here; the Python side
//! (`linework/__init__.py`) adds numpy arrays, dicts and docstrings. The GIL is released
//! while linework works, and a `Model` is shared by any number of threads.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use linework::camera::{CameraOptions, Fit, Unit, ViewPreset};
use linework::classify::{BorderBy, KindSet, LineKind};
use linework::contour::Contours;
use linework::model::LineOptions;
use linework::output::{HiddenLines, SvgOptions};
use linework::page::{Page, Paper};
use linework::weld::WeldOptions;

create_exception!(
    _linework,
    LineworkError,
    PyException,
    "A linework failure: a bad file, a bad option, no GPU. The message is the CLI's one line."
);

fn error(e: impl std::fmt::Display) -> PyErr {
    LineworkError::new_err(e.to_string().replace('\n', " "))
}

fn weld_options(weld_tolerance: Option<f64>, weld: bool) -> PyResult<WeldOptions> {
    let tol = weld_tolerance.unwrap_or(1e-5);
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(error(format!("weld_tolerance {tol} must be 0 or more")));
    }
    Ok(WeldOptions {
        relative_tolerance: weld.then_some(tol),
    })
}

/// Rows of three 8-byte little-endian numbers (a trailing partial row is dropped: the
/// wrapper hands whole rows).
fn triples<T: Copy + Default>(bytes: &[u8], read: fn([u8; 8]) -> T) -> Vec<[T; 3]> {
    bytes
        .chunks_exact(24)
        .map(|row| std::array::from_fn(|k| read(row[8 * k..8 * k + 8].try_into().unwrap())))
        .collect()
}

/// 8-byte little-endian numbers.
fn singles<T>(bytes: &[u8], read: fn([u8; 8]) -> T) -> Vec<T> {
    bytes
        .chunks_exact(8)
        .map(|b| read(b.try_into().unwrap()))
        .collect()
}

fn preset(name: &str) -> PyResult<ViewPreset> {
    ViewPreset::ALL
        .into_iter()
        .find(|v| v.name() == name)
        .ok_or_else(|| {
            error(format!(
                "view `{name}` is not one of iso, front, back, left, right, top, bottom"
            ))
        })
}

fn vec3(v: Option<(f64, f64, f64)>) -> Option<glam::DVec3> {
    v.map(|(x, y, z)| glam::DVec3::new(x, y, z))
}

fn kinds(names: Option<Vec<String>>) -> PyResult<KindSet> {
    match names {
        None => Ok(KindSet::default()),
        Some(names) => KindSet::parse(names.iter().map(String::as_str)).map_err(error),
    }
}

fn color(s: &str) -> PyResult<[f32; 3]> {
    linework::output::parse_color(s).map_err(error)
}

/// Every option of `draw`, as the CLI names them.
#[derive(Clone, Debug)]
struct DrawArgs {
    camera: CameraOptions,
    lines: LineOptions,
    svg: SvgOptions,
}

/// `hidden_levels`, checked: 0 (none) to the most a drawing may have.
/// `feature_size` as given (`"3px"`, `"0.5"`; `None`: off).
fn parse_feature_size(size: Option<String>) -> PyResult<linework::model::FeatureSize> {
    match size {
        Some(f) => f
            .parse()
            .map_err(|e: String| error(format!("feature_size: {e}"))),
        None => Ok(Default::default()),
    }
}

fn checked_levels(levels: u32) -> PyResult<u32> {
    let most = linework::drawing::MAX_HIDDEN_LEVELS;
    if levels > most {
        return Err(error(format!("hidden_levels {levels} is more than {most}")));
    }
    Ok(levels)
}

#[allow(clippy::too_many_arguments)]
fn draw_args(
    view: &str,
    eye: Option<(f64, f64, f64)>,
    target: Option<(f64, f64, f64)>,
    up: Option<(f64, f64, f64)>,
    perspective: bool,
    fov: f64,
    size: Option<(f64, f64)>,
    margin: Option<f64>,
    orbit: f64,
    fit: &str,
    zoom: f64,
    pan: (f64, f64),
    units: Option<&str>,
    scale: Option<f64>,
    paper: Option<&str>,
    crease_angle: f32,
    hidden: &str,
    kind_names: Option<Vec<String>>,
    border_by: &str,
    contours: &str,
    min_length: f32,
    group_by: &str,
    stroke_width: Option<Vec<(String, f32)>>,
    line_color: Option<Vec<(Option<String>, String)>>,
) -> PyResult<DrawArgs> {
    let hidden = match hidden {
        "hide" => HiddenLines::Hide,
        "dashed" => HiddenLines::Dashed,
        "show" => HiddenLines::Show,
        h => return Err(error(format!("hidden `{h}` is not hide, dashed or show"))),
    };
    if !(0.0..=180.0).contains(&crease_angle) {
        return Err(error(format!(
            "crease_angle {crease_angle} is not an angle between 0 and 180 degrees"
        )));
    }
    if !(min_length >= 0.0 && min_length.is_finite()) {
        return Err(error(format!("min_length {min_length} must be 0 or more")));
    }
    let lines = LineOptions {
        crease_angle_deg: crease_angle,
        hidden,
        kinds: kinds(kind_names)?,
        min_length_px: min_length,
        border_by: match border_by {
            "object" => BorderBy::Object,
            "material" => BorderBy::Material,
            b => return Err(error(format!("border_by `{b}` is not object or material"))),
        },
        contours: match contours {
            "mesh" => Contours::Mesh,
            "smooth" => Contours::Smooth,
            c => return Err(error(format!("contours `{c}` is not mesh or smooth"))),
        },
        group_by_object: match group_by {
            "none" => false,
            "object" => true,
            g => return Err(error(format!("group_by `{g}` is not none or object"))),
        },
        ..LineOptions::default()
    };
    let mut camera = CameraOptions {
        view: preset(view)?,
        eye: vec3(eye),
        target: vec3(target),
        up: vec3(up),
        perspective_fov_deg: perspective.then_some(fov),
        orbit_deg: orbit,
        fit: match fit {
            "bounds" => Fit::Bounds,
            "sphere" => Fit::Sphere,
            f => return Err(error(format!("fit `{f}` is not bounds or sphere"))),
        },
        zoom,
        pan,
        ..CameraOptions::default()
    };
    let unit = match units {
        None => None,
        Some("px") => Some(Unit::Px),
        Some("mm") => Some(Unit::Mm),
        Some("in") => Some(Unit::In),
        Some(u) => return Err(error(format!("units `{u}` is not px, mm or in"))),
    };
    if scale.is_some() && fit != "bounds" {
        return Err(error("a scale does not fit the view: leave out fit"));
    }
    let page = Page {
        unit,
        scale,
        paper: paper.map(Paper::parse).transpose().map_err(error)?,
        size,
        margin,
    };
    if let Some((w, h)) = size {
        if !(w > 0.0 && h > 0.0 && w <= 32768.0 && h <= 32768.0) {
            return Err(error(format!(
                "size ({w}, {h}): each side must be more than 0 and at most 32768"
            )));
        }
    }
    // The size and margin become the camera's there, in the unit.
    page.apply(&mut camera).map_err(error)?;
    let mut svg = SvgOptions {
        hidden,
        ..page.svg_defaults()
    };
    for (kind, w) in stroke_width.unwrap_or_default() {
        if !(w > 0.0 && w.is_finite()) {
            return Err(error(format!("`{w}` is not a positive width")));
        }
        match kind.as_str() {
            "silhouette" => svg.silhouette_width = w,
            "crease" => svg.crease_width = w,
            "boundary" => svg.boundary_width = w,
            "intersection" => svg.intersection_width = w,
            "border" => svg.border_width = w,
            "authored" => svg.authored_width = w,
            "suggestive" => svg.suggestive_width = w,
            "hidden" => svg.hidden_width = w,
            k => return Err(error(format!("unknown kind `{k}` in stroke_width"))),
        }
    }
    for (kind, c) in line_color.unwrap_or_default() {
        let c = color(&c)?;
        match kind.as_deref() {
            None => svg.set_all_colors(c),
            Some("hidden") => svg.hidden_color = c,
            Some(k) => {
                let kind = LineKind::from_name(k)
                    .ok_or_else(|| error(format!("unknown kind `{k}` in line_color")))?;
                svg.colors[kind as usize] = c;
            }
        }
    }
    Ok(DrawArgs { camera, lines, svg })
}

/// A mesh prepared once (welded, its edge table and BVH built), drawn from any view.
#[pyclass(frozen, module = "linework._linework")]
struct Model {
    model: Arc<linework::Model>,
    path: String,
}

#[pymethods]
impl Model {
    /// Loads and prepares `path` (OBJ, STL, PLY, glTF, LDraw), its references only
    /// beside it unless `allow_outside_refs`, refused over `max_triangles`.
    #[staticmethod]
    #[pyo3(signature = (path, weld_tolerance=None, weld=true, allow_outside_refs=false, max_triangles=None, ldraw_library=None, authored_lines=false, ldraw_up="y"))]
    // (Its arguments are the Python function's.)
    #[allow(clippy::too_many_arguments)]
    fn open(
        py: Python<'_>,
        path: PathBuf,
        weld_tolerance: Option<f64>,
        weld: bool,
        allow_outside_refs: bool,
        max_triangles: Option<u64>,
        ldraw_library: Option<PathBuf>,
        authored_lines: bool,
        ldraw_up: &str,
    ) -> PyResult<Model> {
        let options = weld_options(weld_tolerance, weld)?;
        let load = linework::LoadOptions {
            allow_outside_refs,
            max_triangles,
            ldraw_library,
            authored_lines,
            ldraw_up: match ldraw_up {
                "y" => linework::mesh::load::LdrawUp::Y,
                "z" => linework::mesh::load::LdrawUp::Z,
                "native" => linework::mesh::load::LdrawUp::Native,
                other => return Err(error(format!("ldraw_up `{other}` is not y, z or native"))),
            },
        };
        let p = path.clone();
        let model = py
            .detach(move || linework::Model::load(&p, &load, &options))
            .map_err(error)?;
        Ok(Model {
            model: Arc::new(model),
            path: path.display().to_string(),
        })
    }

    /// Prepares a model from arrays (the Python wrapper checks their shapes and hands
    /// them over as little-endian bytes: positions `f64` × 3, triangles and ids `i64`).
    #[staticmethod]
    #[pyo3(signature = (positions, triangles, objects=None, object_names=vec![], materials=None,
        material_names=vec![], material_colors=vec![], weld_tolerance=None, weld=true))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        positions: &[u8],
        triangles: &[u8],
        objects: Option<&[u8]>,
        object_names: Vec<String>,
        materials: Option<&[u8]>,
        material_names: Vec<String>,
        material_colors: Vec<Option<(f32, f32, f32)>>,
        weld_tolerance: Option<f64>,
        weld: bool,
    ) -> PyResult<Model> {
        let options = weld_options(weld_tolerance, weld)?;
        let positions: Vec<[f64; 3]> = triples(positions, f64::from_le_bytes);
        let triangles: Vec<[i64; 3]> = triples(triangles, i64::from_le_bytes);
        let objects = objects.map(|b| singles(b, i64::from_le_bytes));
        let materials = materials.map(|b| singles(b, i64::from_le_bytes));
        let colors: Vec<Option<[f32; 3]>> = material_colors
            .into_iter()
            .map(|c| c.map(|(r, g, b)| [r, g, b]))
            .collect();
        let arrays = linework::MeshArrays {
            positions: &positions,
            triangles: &triangles,
            object_ids: objects.as_deref(),
            object_names: &object_names,
            material_ids: materials.as_deref(),
            material_names: &material_names,
            material_colors: &colors,
        };
        let model = py
            .detach(|| linework::Model::from_arrays(&arrays, &options))
            .map_err(error)?;
        Ok(Model {
            model: Arc::new(model),
            path: String::new(),
        })
    }

    /// The file it was opened from.
    #[getter]
    fn path(&self) -> String {
        self.path.clone()
    }

    /// The model's counts and timings as JSON (the `stats` of a drawing, less the view's).
    fn stats_json(&self) -> String {
        serde_json::to_string(&self.model.stats).expect("stats serialise")
    }

    /// The warnings loading it gave (a missing material library).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model.mesh.warnings.clone()
    }

    #[pyo3(signature = (view="iso", eye=None, target=None, up=None, perspective=false, fov=35.0,
        size=None, margin=None, orbit=0.0, fit="bounds", zoom=1.0, pan=(0.0, 0.0), units=None,
        scale=None, paper=None, crease_angle=40.0, hidden="hide", kinds=None, border_by="object",
        contours="mesh", min_length=0.0, group_by="none", stroke_width=None, line_color=None,
        hidden_levels=0, feature_size=None))]
    #[allow(clippy::too_many_arguments)]
    fn draw(
        &self,
        py: Python<'_>,
        view: &str,
        eye: Option<(f64, f64, f64)>,
        target: Option<(f64, f64, f64)>,
        up: Option<(f64, f64, f64)>,
        perspective: bool,
        fov: f64,
        size: Option<(f64, f64)>,
        margin: Option<f64>,
        orbit: f64,
        fit: &str,
        zoom: f64,
        pan: (f64, f64),
        units: Option<&str>,
        scale: Option<f64>,
        paper: Option<&str>,
        crease_angle: f32,
        hidden: &str,
        kinds: Option<Vec<String>>,
        border_by: &str,
        contours: &str,
        min_length: f32,
        group_by: &str,
        stroke_width: Option<Vec<(String, f32)>>,
        line_color: Option<Vec<(Option<String>, String)>>,
        hidden_levels: u32,
        feature_size: Option<String>,
    ) -> PyResult<Drawing> {
        let args = draw_args(
            view,
            eye,
            target,
            up,
            perspective,
            fov,
            size,
            margin,
            orbit,
            fit,
            zoom,
            pan,
            units,
            scale,
            paper,
            crease_angle,
            hidden,
            kinds,
            border_by,
            contours,
            min_length,
            group_by,
            stroke_width,
            line_color,
        )?;
        let model = Arc::clone(&self.model);
        let camera = args.camera.clone();
        let lines = LineOptions {
            hidden_levels: checked_levels(hidden_levels)?,
            feature_size: match feature_size {
                Some(f) => f
                    .parse()
                    .map_err(|e: String| error(format!("feature_size: {e}")))?,
                None => Default::default(),
            },
            ..args.lines
        };
        let drawing = py
            .detach(move || model.draw(&camera, &lines))
            .map_err(error)?;
        let mut svg = args.svg;
        svg.title = self.path.clone();
        Ok(Drawing { drawing, svg })
    }

    /// The drawing over the GPU tone fill as PNG bytes (the CLI's `render`).
    #[cfg(feature = "gpu")]
    #[pyo3(signature = (view="iso", eye=None, target=None, up=None, perspective=false, fov=35.0,
        size=None, margin=None, orbit=0.0, fit="bounds", zoom=1.0, pan=(0.0, 0.0),
        scale=None, crease_angle=40.0, hidden="hide", kinds=None, border_by="object",
        contours="mesh", min_length=0.0, stroke_width=None, line_color=None, fill="gooch", cool="#000066",
        warm="#666600", alpha=0.2, beta=0.6, base="#ffffff", light=None, shading="flat",
        colors="material", lines=true, msaa=4, background=Some("#ffffff"), hidden_levels=0,
        feature_size=None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        view: &str,
        eye: Option<(f64, f64, f64)>,
        target: Option<(f64, f64, f64)>,
        up: Option<(f64, f64, f64)>,
        perspective: bool,
        fov: f64,
        size: Option<(f64, f64)>,
        margin: Option<f64>,
        orbit: f64,
        fit: &str,
        zoom: f64,
        pan: (f64, f64),
        scale: Option<f64>,
        crease_angle: f32,
        hidden: &str,
        kinds: Option<Vec<String>>,
        border_by: &str,
        contours: &str,
        min_length: f32,
        stroke_width: Option<Vec<(String, f32)>>,
        line_color: Option<Vec<(Option<String>, String)>>,
        fill: &str,
        cool: &str,
        warm: &str,
        alpha: f32,
        beta: f32,
        base: &str,
        light: Option<(f32, f32, f32)>,
        shading: &str,
        colors: &str,
        lines: bool,
        msaa: u32,
        background: Option<&str>,
        hidden_levels: u32,
        feature_size: Option<String>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        use linework::render::{Fill, Light, RenderOptions, Shading, ToneOptions};
        let args = draw_args(
            view,
            eye,
            target,
            up,
            perspective,
            fov,
            size,
            margin,
            orbit,
            fit,
            zoom,
            pan,
            None,
            scale,
            None,
            crease_angle,
            hidden,
            kinds,
            border_by,
            contours,
            min_length,
            "none",
            stroke_width,
            line_color,
        )?;
        let tone = ToneOptions {
            fill: match fill {
                "gooch" => Fill::Gooch,
                "diffuse" => Fill::Diffuse,
                "normals" => Fill::Normals,
                "depth" => Fill::Depth,
                "none" => Fill::None,
                f => {
                    return Err(error(format!(
                        "fill `{f}` is not gooch, diffuse, normals, depth or none"
                    )))
                }
            },
            cool: color(cool)?,
            warm: color(warm)?,
            alpha,
            beta,
            base: color(base)?,
            light: match light {
                None => Light::CameraRight,
                Some((x, y, z)) => Light::Direction(glam::Vec3::new(x, y, z)),
            },
            shading: match shading {
                "flat" => Shading::Flat,
                "smooth" => Shading::Smooth,
                s => return Err(error(format!("shading `{s}` is not flat or smooth"))),
            },
            crease_angle_deg: crease_angle,
            material_colors: match colors {
                "material" => true,
                "base" => false,
                c => return Err(error(format!("colors `{c}` is not material or base"))),
            },
        };
        let options = RenderOptions {
            tone,
            lines,
            msaa,
            background: background.map(color).transpose()?,
            svg: args.svg,
        };
        let model = Arc::clone(&self.model);
        let camera = args.camera;
        let line_options = LineOptions {
            hidden_levels: checked_levels(hidden_levels)?,
            feature_size: parse_feature_size(feature_size)?,
            ..args.lines
        };
        let png = py
            .detach(move || -> linework::Result<Vec<u8>> {
                let gpu = gpu()?;
                let cam = model.camera(&camera)?;
                let drawing = model.draw_with(&cam, &line_options);
                // At a feature size the fill shows the smoothed surface.
                let surface = model.feature_surface(&cam, &line_options);
                let fill = surface.as_ref().map_or(&*model, |s| &s.model);
                let (image, _) = gpu.render(fill, &cam, Some(&drawing), &options)?;
                Ok(image.to_png())
            })
            .map_err(error)?;
        Ok(PyBytes::new(py, &png))
    }
}

/// The process's GPU, opened on first use.
#[cfg(feature = "gpu")]
fn gpu() -> linework::Result<&'static linework::render::Gpu> {
    use std::sync::OnceLock;
    static GPU: OnceLock<std::result::Result<linework::render::Gpu, String>> = OnceLock::new();
    GPU.get_or_init(|| linework::render::Gpu::new().map_err(|e| e.to_string()))
        .as_ref()
        .map_err(|e| linework::Error::Option(e.clone()))
}

/// One view's lines.
#[pyclass(frozen, module = "linework._linework")]
struct Drawing {
    drawing: linework::Drawing,
    svg: SvgOptions,
}

#[pymethods]
impl Drawing {
    /// The layered SVG document (the CLI's `draw -o out.svg`).
    fn svg(&self, py: Python<'_>) -> String {
        py.detach(|| linework::output::to_svg(&self.drawing, &self.svg))
    }

    /// The JSON document (the CLI's `draw -o out.json`).
    fn json(&self, py: Python<'_>) -> String {
        py.detach(|| linework::output::to_json(&self.drawing))
    }

    /// The PDF document (the CLI's `draw -o out.pdf`).
    fn pdf<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let bytes = py.detach(|| linework::pdf::to_pdf(&self.drawing, &self.svg));
        PyBytes::new(py, &bytes)
    }

    /// Raster width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.drawing.width
    }

    /// Raster height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.drawing.height
    }

    /// The polylines as tuples (kind, visible, closed, points as little-endian f32 x, y
    /// pairs, points3d as f64 x, y, z triples, object name or None, hidden level or None).
    #[allow(clippy::type_complexity)]
    fn raw_polylines<'py>(
        &self,
        py: Python<'py>,
    ) -> Vec<(
        &'static str,
        bool,
        bool,
        Bound<'py, PyBytes>,
        Bound<'py, PyBytes>,
        Option<String>,
        Option<u32>,
    )> {
        self.drawing
            .polylines
            .iter()
            .map(|p| {
                let mut xy = Vec::with_capacity(p.points.len() * 8);
                for q in &p.points {
                    xy.extend_from_slice(&q[0].to_le_bytes());
                    xy.extend_from_slice(&q[1].to_le_bytes());
                }
                let mut xyz = Vec::with_capacity(p.points3d.len() * 24);
                for q in &p.points3d {
                    for c in q {
                        xyz.extend_from_slice(&c.to_le_bytes());
                    }
                }
                (
                    p.kind.name(),
                    p.visible,
                    p.closed,
                    PyBytes::new(py, &xy),
                    PyBytes::new(py, &xyz),
                    p.object.clone(),
                    p.qi,
                )
            })
            .collect()
    }

    /// The counts and timings as JSON.
    fn stats_json(&self) -> String {
        serde_json::to_string(&self.drawing.stats).expect("stats serialise")
    }
}

/// The inspect report of `path` as JSON (the CLI's `inspect --json`).
#[pyfunction]
#[pyo3(signature = (path, crease_angle=40.0, weld_tolerance=None, weld=true, allow_outside_refs=false, max_triangles=None, ldraw_library=None))]
#[allow(clippy::too_many_arguments)] // the Python function's keyword arguments
fn inspect_json(
    py: Python<'_>,
    path: PathBuf,
    crease_angle: f32,
    weld_tolerance: Option<f64>,
    weld: bool,
    allow_outside_refs: bool,
    max_triangles: Option<u64>,
    ldraw_library: Option<PathBuf>,
) -> PyResult<String> {
    let load = linework::LoadOptions {
        allow_outside_refs,
        max_triangles,
        ldraw_library,
        ..Default::default()
    };
    let weld = weld_options(weld_tolerance, weld)?;
    if !(0.0..=180.0).contains(&crease_angle) {
        return Err(error(format!(
            "crease_angle {crease_angle} is not an angle between 0 and 180 degrees"
        )));
    }
    py.detach(move || -> linework::Result<String> {
        let mesh = linework::mesh::load::load_mesh_with(&path, &load, &Default::default())?;
        let (model, report) =
            linework::inspect::Report::analyze(&path, &mesh, &weld, crease_angle)?;
        // The noise in the CLI's default view, as `linework inspect` reports it.
        let camera = model.camera(&Default::default())?;
        let report = report.with_noise(&model, &camera, Default::default());
        Ok(report.to_json())
    })
    .map_err(error)
}

/// Whether `Model.render` was built in.
#[pyfunction]
fn has_gpu_feature() -> bool {
    cfg!(feature = "gpu")
}

#[pymodule]
fn _linework(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Drawing>()?;
    m.add_function(wrap_pyfunction!(inspect_json, m)?)?;
    m.add_function(wrap_pyfunction!(has_gpu_feature, m)?)?;
    m.add("LineworkError", m.py().get_type::<LineworkError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
