//! `linework draw`: a mesh and its camera, page, line and weld flags in; one SVG, PDF or
//! JSON drawing per view out (stdout, or files named with `{view}` / `{n}`), the views
//! drawn in parallel from one prepared model, over a GPU tone fill with `--underlay tone`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::ValueEnum;
use linework::camera::{Camera, CameraOptions};
use linework::drawing::Stats;
use linework::model::{LineOptions, Model};
use linework::output::{to_json_timed, to_svg_with_underlay, write_output, SvgOptions};

use crate::cli::{self, CameraArgs, Format, LineArgs, LoadArgs, MeshArg, WeldArgs};
use crate::shared::{check_output_dir, draw_view, open_model, output_paths, Progress, Usage};
use crate::timings::{elapsed_ms, print_view_timings};

/// `--underlay`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Underlay {
    /// Vector lines only.
    None,
    /// The GPU tone fill of `render` (the Tone flags) as a PNG image beneath the lines
    /// (feature `gpu`).
    Tone,
}

/// `draw`'s flags. With a page (`--units`), the camera's lengths are in its unit.
#[derive(clap::Args)]
#[command(
    mut_arg("size", cli::size_in_units),
    mut_arg("margin", cli::margin_in_units),
    mut_arg("pan", cli::pan_in_units)
)]
pub struct DrawArgs {
    #[command(flatten)]
    mesh: MeshArg,
    // Output file (its help names `{n}`: see `cli::placeholders`).
    #[arg(short, long, help = cli::placeholders(
        "Output file; `-` or absent: stdout; for several views, a name with {view} or {n}"
    ))]
    output: Option<PathBuf>,
    /// Output format [default: from the output's extension, else svg].
    #[arg(long, value_enum)]
    format: Option<Format>,
    #[command(flatten)]
    camera: CameraArgs,
    #[command(flatten)]
    page: cli::PageArgs,
    #[command(flatten)]
    lines: LineArgs,
    #[command(flatten)]
    load: LoadArgs,
    #[command(flatten)]
    weld: WeldArgs,
    /// Put a raster tone fill beneath the vector lines, for one-file illustrations.
    #[arg(long, value_enum, default_value = "none")]
    underlay: Underlay,
    #[cfg(feature = "gpu")]
    #[command(flatten)]
    tone: cli::ToneArgs,
    /// Print per-stage times on stderr.
    #[arg(long)]
    timings: bool,
}

/// Draws every view asked for into its output.
pub fn run(args: DrawArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let mut views = args.camera.views().map_err(Usage)?;
    for (_, options) in &mut views {
        args.page.apply(&args.camera, options).map_err(Usage)?;
    }
    let template = args.output.clone().unwrap_or_else(|| PathBuf::from("-"));
    let outputs = output_paths(&template, &views)?;
    let format = args.format.unwrap_or_else(|| Format::of(&template));
    for out in &outputs {
        check_output_dir(out)?;
    }
    let model = open_model(
        &args.mesh.mesh,
        &args.load.options_for(args.lines.kinds),
        &args.weld.options(),
    )?;
    let job = Job {
        model: &model,
        lines: args.lines.options(),
        svg: args.lines.svg_options_from(
            args.page.svg_defaults(),
            args.mesh.mesh.display().to_string(),
        ),
        format,
        underlay: match args.underlay {
            Underlay::None => None,
            Underlay::Tone => Some(ToneUnderlay::new(&args)?),
        },
        views: views.len(),
        progress: Progress::new(views.len()),
    };
    // Views are drawn in parallel, except over the GPU fill, one view at a time.
    let pairs: Vec<_> = views.iter().zip(&outputs).collect();
    let results: Vec<_> = if job.underlay.is_some() {
        pairs
            .into_iter()
            .map(|((_, v), o)| job.draw(v, o))
            .collect()
    } else {
        use rayon::prelude::*;
        pairs
            .into_par_iter()
            .map(|((_, v), o)| job.draw(v, o))
            .collect()
    };
    job.progress.finish();
    let results = results.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
    if args.timings {
        print_view_timings(&views, &results, started);
    }
    Ok(())
}

/// What every view of one run shares.
struct Job<'a> {
    model: &'a Model,
    lines: LineOptions,
    svg: SvgOptions,
    format: Format,
    underlay: Option<ToneUnderlay>,
    /// How many views the run draws.
    views: usize,
    progress: Progress,
}

impl Job<'_> {
    /// Draws the view of `camera` into `out`: its stats and polyline count.
    fn draw(&self, camera: &CameraOptions, out: &Path) -> anyhow::Result<(Stats, usize)> {
        let camera = self.model.camera(camera)?;
        let mut drawing = draw_view(self.model, &camera, &self.lines, self.views);
        let tone = match &self.underlay {
            Some(u) => Some(u.png_data_url(self.model, &camera)?),
            None => None,
        };
        let t = Instant::now();
        let bytes = match self.format {
            Format::Svg => to_svg_with_underlay(&drawing, &self.svg, tone.as_deref()).into_bytes(),
            Format::Json => to_json_timed(&mut drawing).into_bytes(),
            Format::Pdf => linework::output::pdf::to_pdf(&drawing, &self.svg),
        };
        write_output(out, &bytes)?;
        drawing.stats.timings_ms.write = elapsed_ms(t);
        self.progress.inc();
        Ok((drawing.stats, drawing.polylines.len()))
    }
}

/// The tone fill of `draw --underlay tone`: one GPU for every view.
#[cfg(feature = "gpu")]
struct ToneUnderlay {
    gpu: linework::gpu::Gpu,
    options: linework::gpu::RenderOptions,
}

#[cfg(feature = "gpu")]
impl ToneUnderlay {
    fn new(args: &DrawArgs) -> anyhow::Result<ToneUnderlay> {
        use linework::gpu::{Gpu, RenderOptions};
        let options = RenderOptions {
            tone: args.tone.options(args.lines.crease.crease_angle),
            lines: false,
            background: None,
            ..RenderOptions::default()
        };
        Ok(ToneUnderlay {
            gpu: Gpu::with_pipelines(options.msaa)?,
            options,
        })
    }

    /// The fill of `model` seen by `camera` as a PNG `data:` URL.
    fn png_data_url(&self, model: &Model, camera: &Camera) -> anyhow::Result<String> {
        let (image, _) = self.gpu.render(model, camera, None, &self.options)?;
        Ok(linework::output::png_data_url(&image.to_png()))
    }
}

#[cfg(not(feature = "gpu"))]
struct ToneUnderlay;

#[cfg(not(feature = "gpu"))]
impl ToneUnderlay {
    fn new(_args: &DrawArgs) -> anyhow::Result<ToneUnderlay> {
        anyhow::bail!("--underlay tone needs the GPU: linework was built without the `gpu` feature")
    }

    fn png_data_url(&self, _: &Model, _: &Camera) -> anyhow::Result<String> {
        unreachable!("ToneUnderlay::new fails without the `gpu` feature")
    }
}
