//! `linework view` (feature `viewer`): a mesh and `render`'s flags in, with a script or a
//! screenshot to take; out, the library's interactive window (`view::run`), and the PNGs
//! and exports its script or Ctrl+S write.

use std::path::PathBuf;

use linework::view::script::{self, Command as Step};

use crate::cli::{self, CameraArgs, LineArgs, LoadArgs, MeshArg, WeldArgs};
use crate::shared::{check_output_dir, Usage};

/// `view`'s flags. The camera is the one the window opens with, at 1280x800.
#[derive(clap::Args)]
#[command(
    mut_arg("view", |a| a.help(
        "Viewing direction the window opens with (orthographic unless --perspective)"
    )),
    mut_arg("turntable", |a| a.hide(true)),
    mut_arg("size", |a| a.help("The window's inner size WxH in pixels").default_value("1280x800"))
)]
pub struct ViewArgs {
    #[command(flatten)]
    mesh: MeshArg,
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
    /// Run the commands of FILE (key, drag, pan, wheel, doubleclick, wait, screenshot,
    /// export, quit) as window events.
    #[arg(long, value_name = "FILE", conflicts_with = "screenshot")]
    script: Option<PathBuf>,
    /// Wait for the exact lines, save the window's picture as PNG, and quit.
    #[arg(long, value_name = "PATH")]
    screenshot: Option<PathBuf>,
    /// Print frame times and line latencies at exit.
    #[arg(long)]
    timings: bool,
    /// Folder for Ctrl+S exports and the script's `export` [default: the model's folder].
    #[arg(long, value_name = "DIR")]
    out_dir: Option<PathBuf>,
}

/// Opens the window and runs it until it is closed or its script quits.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    let camera = args.camera.single().map_err(Usage)?;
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
        load: args.load.options_for(args.lines.kinds),
        weld: args.weld.options(),
        render: args.raster.options(&args.tone, &args.lines),
        script: steps,
        timings: args.timings,
        out_dir: args.out_dir,
    };
    linework::view::run(&args.mesh.mesh, options)?;
    Ok(())
}
