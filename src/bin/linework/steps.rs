//! `linework steps`: a model whose parts name their building step (LDraw) in; building
//! instructions out: one PDF with a cover and a page per step, or one SVG per page
//! (`-o step-{n}.svg`, the cover as 0). The library's `instructions` lays the pages out.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec3;
use linework::camera::CameraOptions;
use linework::instructions::layout::{pages, PageOptions};
use linework::instructions::StepPlan;
use linework::output::steps::{page_to_svg, pages_to_pdf, StepStyle};
use linework::output::write_output;
use linework::KindSet;

use crate::cli::{self, CreaseArg, LoadArgs, MeshArg, ViewArg, WeldArgs};
use crate::shared::{check_output_dir, open_model, Usage};
use crate::timings::elapsed_ms;

/// `steps`' flags.
#[derive(clap::Args)]
pub struct StepsArgs {
    #[command(flatten)]
    mesh: MeshArg,
    // (Its help names `{n}`: see `cli::placeholders`.)
    #[arg(short, long, help = cli::placeholders(
        "Output: a .pdf with every page, or .svg files named with {n} (the step; 0 for the cover)"
    ))]
    output: PathBuf,
    /// The steps to draw: N, A..B, A.. or ..B [default: all].
    #[arg(long, value_name = "A..B", value_parser = parse_steps)]
    steps: Option<(u32, u32)>,
    /// Leave out the cover page (the finished model).
    #[arg(long)]
    no_cover: bool,
    /// A GPU tone fill beneath each page's model: the step's new parts in their colours,
    /// the model built so far paler (feature gpu).
    #[cfg(feature = "gpu")]
    #[arg(long)]
    tone: bool,
    /// Paper A0..A5, letter or legal [,landscape].
    #[arg(long, value_name = "NAME[,landscape]", default_value = "A4,landscape")]
    paper: String,
    /// The view of the model.
    #[arg(long, value_enum, default_value = "iso", help_heading = "Camera")]
    view: ViewArg,
    /// Turn the eye about the up vector through the target by DEG degrees.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true,
        help_heading = "Camera"
    )]
    orbit: f64,
    /// Eye position X,Y,Z (overrides --view).
    #[arg(long, value_parser = cli::parse_vec3, allow_hyphen_values = true, help_heading = "Camera")]
    eye: Option<DVec3>,
    /// Up vector X,Y,Z [default: +Y].
    #[arg(long, value_parser = cli::parse_vec3, allow_hyphen_values = true, help_heading = "Camera")]
    up: Option<DVec3>,
    /// Perspective projection with this vertical field of view in degrees.
    #[arg(long, value_name = "DEG", help_heading = "Camera")]
    fov: Option<f64>,
    #[command(flatten)]
    crease: CreaseArg,
    /// Kinds of lines to draw, comma separated (see `draw --kinds`).
    #[arg(long, default_value = "silhouette,crease,boundary,intersection", value_parser = cli::parse_kinds, help_heading = "Lines")]
    kinds: KindSet,
    #[command(flatten)]
    load: LoadArgs,
    #[command(flatten)]
    weld: WeldArgs,
    /// Print the pages and the time taken on stderr.
    #[arg(long)]
    timings: bool,
}

/// `--steps`: `N`, `A..B`, `A..` or `..B`.
fn parse_steps(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}` is not a step or a range of steps (3, 2..5, 4.. or ..6)");
    let number = |t: &str, empty: u32| match t.trim() {
        "" => Ok(empty),
        t => t.parse::<u32>().map_err(|_| bad()),
    };
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (number(a, 1)?, number(b, u32::MAX)?),
        None => {
            let n = number(s, 0)?;
            (n, n)
        }
    };
    if a == 0 || a > b {
        return Err(bad());
    }
    Ok((a, b))
}

/// Lays out and writes the instructions.
pub fn run(args: StepsArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let pdf = plan_output(&args.output)?;
    let paper = cli::parse_paper(&args.paper).map_err(Usage)?;
    let model = open_model(
        &args.mesh.mesh,
        &args.load.options_for(args.kinds),
        &args.weld.options(),
    )?;
    let plan = StepPlan::of(&model.mesh).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: no building steps (its objects name none, as LDraw parts do: `part (step N)`)",
            args.mesh.mesh.display()
        )
    })?;
    let title = args.mesh.mesh.file_name().map_or_else(
        || args.mesh.mesh.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let px = 96.0 / 25.4;
    let options = PageOptions {
        size: (paper.size_mm.0 * px, paper.size_mm.1 * px),
        camera: CameraOptions {
            view: cli::preset(args.view),
            eye: args.eye,
            up: args.up,
            perspective_fov_deg: args.fov,
            orbit_deg: args.orbit,
            ..CameraOptions::default()
        },
        lines: linework::LineOptions {
            crease_angle_deg: args.crease.crease_angle,
            kinds: args.kinds,
            ..Default::default()
        },
        steps: args.steps,
        cover: !args.no_cover,
        title: title.clone(),
    };
    let laid = pages(&model, &plan, &options)?;
    let style = StepStyle::default();
    #[cfg(feature = "gpu")]
    let tone = args.tone.then(|| Tone::open(&model, &plan)).transpose()?;
    if pdf {
        #[cfg(feature = "gpu")]
        let tones = match &tone {
            Some(t) => laid
                .iter()
                .map(|p| t.image(p).map(Some))
                .collect::<anyhow::Result<Vec<_>>>()?,
            None => Vec::new(),
        };
        #[cfg(not(feature = "gpu"))]
        let tones = Vec::new();
        write_output(&args.output, &pages_to_pdf(&laid, &style, &title, &tones))?;
    } else {
        for page in &laid {
            let n = if page.label.is_empty() {
                "0"
            } else {
                &page.label
            };
            let path = PathBuf::from(args.output.to_string_lossy().replace("{n}", n));
            #[cfg(feature = "gpu")]
            let url = tone.as_ref().map(|t| t.under(page)).transpose()?;
            #[cfg(not(feature = "gpu"))]
            let url: Option<String> = None;
            write_output(
                &path,
                page_to_svg(page, &style, &title, url.as_deref()).as_bytes(),
            )?;
        }
    }
    if args.timings {
        eprintln!(
            "steps: {} pages ({} steps in the model) in {:.0} ms",
            laid.len(),
            plan.steps.len(),
            elapsed_ms(started)
        );
    }
    Ok(())
}

/// The tone fill beneath the pages (`--tone`).
#[cfg(feature = "gpu")]
struct Tone<'a> {
    gpu: linework::gpu::Gpu,
    model: &'a linework::Model,
    plan: &'a StepPlan,
}

#[cfg(feature = "gpu")]
impl<'a> Tone<'a> {
    fn open(model: &'a linework::Model, plan: &'a StepPlan) -> anyhow::Result<Tone<'a>> {
        Ok(Tone {
            gpu: linework::gpu::Gpu::new()?,
            model,
            plan,
        })
    }

    /// [`Tone::image`] as a `data:` URL of a PNG.
    fn under(
        &self,
        page: &linework::instructions::layout::InstructionPage,
    ) -> anyhow::Result<String> {
        let t = self.image(page)?;
        let image = linework::gpu::Image {
            width: t.width,
            height: t.height,
            rgba: t.rgba,
        };
        Ok(linework::output::png_data_url(&image.to_png()))
    }

    /// The fill beneath `page`'s model: the parts built by its step (the cover: all),
    /// those it adds in their colours.
    fn image(
        &self,
        page: &linework::instructions::layout::InstructionPage,
    ) -> anyhow::Result<linework::output::steps::ToneImage> {
        let all = vec![true; self.model.mesh.objects.len()];
        let (drawn, new) = match &page.step {
            Some(id) => (
                self.plan.built_by(id),
                (0..all.len()).map(|o| self.plan.is_new(o, id)).collect(),
            ),
            None => (all.clone(), all),
        };
        let options = linework::gpu::RenderOptions {
            tone: linework::gpu::ToneOptions {
                material_colors: true,
                ..Default::default()
            },
            background: None,
            ..Default::default()
        };
        let image = self
            .gpu
            .render_objects(self.model, &page.camera, &drawn, &new, &options)?;
        Ok(linework::output::steps::ToneImage {
            width: image.width,
            height: image.height,
            rgba: image.rgba,
        })
    }
}

/// Whether the output is one PDF (else SVG pages named with `{n}`); a usage error for
/// any other name, before any work.
fn plan_output(output: &Path) -> anyhow::Result<bool> {
    let name = output.to_string_lossy();
    let ext = output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("pdf") if !name.contains("{n}") => {}
        Some("pdf") => {
            return Err(Usage("a .pdf holds every page: leave {n} out of its name".into()).into())
        }
        Some("svg") if name.contains("{n}") => {}
        Some("svg") => {
            return Err(Usage(format!(
                "an SVG holds one page: name the pages with {{n}}, e.g. {}",
                name.replace(".svg", "-{n}.svg")
            ))
            .into())
        }
        _ => return Err(Usage("the output is a .pdf, or .svg pages named with {n}".into()).into()),
    }
    check_output_dir(output)?;
    Ok(ext.as_deref() == Some("pdf"))
}
