//! `linework render` (feature `gpu`): a mesh and `draw`'s camera, line and weld flags, with
//! the tone and raster flags, in; one PNG per view out — `draw`'s exact lines over the
//! library's GPU tone fill (`gpu::Gpu`), the GPU opened while the model is prepared.

use std::path::PathBuf;
use std::time::Instant;

use linework::camera::CameraOptions;
use linework::gpu::{Gpu, RenderTimings};
use linework::output::write_output;

use crate::cli::{self, CameraArgs, LineArgs, LoadArgs, MeshArg, WeldArgs};
use crate::shared::{check_output_dir, draw_view, open_model, output_paths, Progress, Usage};
use crate::timings::{elapsed_ms, print_view_timings};

/// `render`'s flags.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    mesh: MeshArg,
    // Output PNG file (its help names `{n}`: see `cli::placeholders`).
    #[arg(short, long, help = cli::placeholders(
        "Output PNG file; for several views, a name with {view} or {n}"
    ))]
    output: PathBuf,
    #[command(flatten)]
    camera: CameraArgs,
    #[command(flatten)]
    lines: LineArgs,
    #[command(flatten)]
    load: LoadArgs,
    #[command(flatten)]
    weld: WeldArgs,
    #[command(flatten)]
    tone: cli::ToneArgs,
    #[command(flatten)]
    raster: cli::RasterArgs,
    /// Print per-stage times (and the GPU adapter) on stderr.
    #[arg(long)]
    timings: bool,
}

/// Renders every view asked for into its PNG.
pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let views = args.camera.views().map_err(Usage)?;
    let outputs = output_paths(&args.output, &views)?;
    for out in &outputs {
        check_output_dir(out)?;
    }
    // Open the GPU and compile the pipelines while the mesh is prepared and drawn.
    let msaa = args.raster.msaa;
    let gpu_thread = std::thread::spawn(move || {
        let t = Instant::now();
        Gpu::with_pipelines(msaa).map(|g| (g, elapsed_ms(t)))
    });
    let model = open_model(
        &args.mesh.mesh,
        &args.load.options_for(args.lines.kinds),
        &args.weld.options(),
    )?;
    let draw_lines = args.raster.lines_on();
    let lines = args.lines.options();
    let draw = |camera: &CameraOptions| -> anyhow::Result<_> {
        let camera = model.camera(camera)?;
        let drawing = draw_lines.then(|| draw_view(&model, &camera, &lines, views.len()));
        Ok((camera, drawing))
    };
    let mut first = Some(draw(&views[0].1)?);
    let (gpu, gpu_ms) = gpu_thread
        .join()
        .map_err(|_| anyhow::anyhow!("the GPU thread panicked"))??;
    let options = args.raster.options(&args.tone, &args.lines);
    let progress = Progress::new(views.len());
    let mut results = Vec::new();
    let mut last_render = RenderTimings::default();
    for ((_, view), out) in views.iter().zip(&outputs) {
        let (camera, drawing) = match first.take() {
            Some(done) => done,
            None => draw(view)?,
        };
        // At a feature size the fill shows the smoothed surface the lines are drawn from.
        let surface = model.feature_surface(&camera, &lines);
        let fill = surface.as_ref().map_or(&model, |s| &s.model);
        let (image, rt) = gpu.render(fill, &camera, drawing.as_ref(), &options)?;
        let t = Instant::now();
        write_output(out, &image.to_png())?;
        let mut stats = drawing.as_ref().map_or(model.stats, |d| d.stats);
        stats.timings_ms.write = elapsed_ms(t);
        results.push((stats, drawing.as_ref().map_or(0, |d| d.polylines.len())));
        last_render = rt;
        progress.inc();
    }
    progress.finish();
    if args.timings {
        print_view_timings(&views, &results, started);
        print_gpu_timings(&gpu, gpu_ms, &last_render);
    }
    Ok(())
}

/// The GPU's adapter and the last view's GPU stages, after the views' timings.
fn print_gpu_timings(gpu: &Gpu, gpu_ms: f64, rt: &RenderTimings) {
    eprintln!("  gpu: {} (* in parallel with load → chain)", gpu.adapter());
    for (name, ms) in [
        ("gpu init*", gpu_ms),
        ("fill", rt.fill),
        ("tessellate", rt.tessellate),
        ("lines", rt.lines),
        ("readback", rt.readback),
    ] {
        eprintln!("  {name:<14}{ms:>8.1} ms");
    }
}
