//! `linework view` (feature `viewer`): a mesh and `render`'s flags in, with a script or a
//! screenshot to take; out, the library's interactive window (`view::run`), and the PNGs
//! and exports its script or Ctrl+S write.

use std::path::PathBuf;

use linework::view::script::{self, Command as Step};

use crate::cli::{self, CameraArgs, LineArgs, MeshArg, WeldArgs};
use crate::shared::{check_output_dir, Usage};

/// `view`'s flags. The camera is the one the window opens with.
#[derive(clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    mesh: MeshArg,
    #[command(flatten)]
    camera: CameraArgs,
    #[command(flatten)]
    lines: LineArgs,
    #[command(flatten)]
    weld: WeldArgs,
    #[command(flatten)]
    tone: cli::ToneArgs,
    #[command(flatten)]
    raster: cli::RasterArgs,
    /// Run the commands of FILE (key, drag, pan, wheel, wait, screenshot, quit) as window
    /// events.
    #[arg(long, value_name = "FILE", conflicts_with = "screenshot")]
    script: Option<PathBuf>,
    /// Wait for the exact lines, save the window's picture as PNG, and quit.
    #[arg(long, value_name = "PATH")]
    screenshot: Option<PathBuf>,
    /// Print frame times and line latencies at exit.
    #[arg(long)]
    timings: bool,
    /// Folder for Ctrl+S exports [default: the model's].
    #[arg(long, value_name = "DIR")]
    out_dir: Option<PathBuf>,
}

/// Opens the window and runs it until it is closed or its script quits; it opens at
/// 1280x800 unless --size was given.
pub fn run(args: ViewArgs, size_given: bool) -> anyhow::Result<()> {
    let mut camera = args.camera.single().map_err(Usage)?;
    if !size_given {
        camera.size = (1280, 800);
    }
    let steps = match (&args.script, &args.screenshot) {
        (Some(file), _) => Some((file.clone(), script::read(file)?)),
        (None, Some(path)) => Some((
            PathBuf::from("--screenshot"),
            vec![
                (1, Step::Wait),
                (1, Step::Screenshot(path.clone())),
                (1, Step::Quit),
            ],
        )),
        (None, None) => None,
    };
    for (_, step) in steps.iter().flat_map(|(_, s)| s) {
        if let Step::Screenshot(path) = step {
            check_output_dir(path)?;
        }
    }
    let options = linework::view::ViewOptions {
        camera,
        lines: args.lines.options(),
        weld: args.weld.options(),
        render: args.raster.options(&args.tone, &args.lines),
        script: steps,
        timings: args.timings,
        out_dir: args.out_dir,
    };
    linework::view::run(&args.mesh.mesh, options)?;
    Ok(())
}
