//! `linework inspect`: a mesh and its weld and crease flags in; out, the library's
//! `inspect::Report` (welding, topology, dihedral angles, a suggested crease angle) as
//! text or JSON on stdout, and optionally its picture from one view as SVG or PNG.

use std::path::{Path, PathBuf};
use std::time::Instant;

use linework::inspect::Report;
use linework::output::write_output;

use crate::cli::{CameraArgs, CreaseArg, LoadArgs, MeshArg, WeldArgs};
use crate::shared::{check_output_dir, Usage};
use crate::timings::elapsed_ms;

/// `inspect`'s flags. The camera is the picture's, one view.
#[derive(clap::Args)]
#[command(
    mut_arg("view", |a| a.help(
        "Viewing direction of the --svg and --png picture (orthographic unless --perspective)"
    )),
    mut_arg("turntable", |a| a.hide(true))
)]
pub struct InspectArgs {
    #[command(flatten)]
    mesh: MeshArg,
    #[command(flatten)]
    crease: CreaseArg,
    #[command(flatten)]
    load: LoadArgs,
    #[command(flatten)]
    weld: WeldArgs,
    /// Print the report as JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Write a picture of every visible edge coloured by its dihedral angle, with the
    /// histogram and legend, as SVG.
    #[arg(long, value_name = "OUT")]
    svg: Option<PathBuf>,
    /// The same picture as PNG.
    #[arg(long, value_name = "OUT")]
    png: Option<PathBuf>,
    #[command(flatten)]
    camera: CameraArgs,
    /// Also report the view drawn at this feature size (model units, or pixels: 3px):
    /// σ, and how far it moves the drawing.
    #[arg(long, value_name = "F", default_value = "0", value_parser = crate::cli::parse_feature_size)]
    feature_size: linework::model::FeatureSize,
    /// Print per-stage times on stderr.
    #[arg(long)]
    timings: bool,
}

/// Prints the report and writes the pictures asked for.
pub fn run(args: InspectArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let camera_options = args.camera.single().map_err(Usage)?;
    for out in [&args.svg, &args.png].into_iter().flatten() {
        check_output_dir(out)?;
    }
    let path = &args.mesh.mesh;
    let weld = args.weld.options();
    let crease = args.crease.crease_angle;
    let t = Instant::now();
    let parsed = Default::default();
    let mesh = linework::mesh::load::load_mesh_with(
        path,
        &linework::LoadOptions {
            authored_lines: true,
            ..args.load.options()
        },
        &parsed,
    )?;
    let load_ms = elapsed_ms(t);
    let t = Instant::now();
    let pictures = args.svg.is_some() || args.png.is_some();
    let (model, report) = Report::analyze(path, &mesh, &weld, crease)?;
    let camera = model.camera(&camera_options)?;
    let report = report.with_noise(&model, &camera, args.feature_size);
    let picture = pictures.then(|| linework::inspect::picture_svg(&model, &camera, &report));
    let analyze_ms = elapsed_ms(t);
    let t = Instant::now();
    let text = if args.json {
        report.to_json()
    } else {
        report.to_text()
    };
    if let Some(svg) = &picture {
        if let Some(out) = &args.svg {
            write_output(out, svg.as_bytes())?;
        }
        if let Some(out) = &args.png {
            write_output(out, &png_bytes(out, svg)?)?;
        }
    }
    write_output(Path::new("-"), text.as_bytes())?;
    if args.timings {
        eprintln!("linework: load {load_ms:.1} ms, weld + adjacency + bvh + intersections{} {analyze_ms:.1} ms, write {:.1} ms, total {:.1} ms",
            if pictures { " + picture" } else { "" }, elapsed_ms(t), elapsed_ms(started));
    }
    Ok(())
}

/// The picture rasterised, for `--png`.
#[cfg(feature = "png")]
fn png_bytes(out: &Path, svg: &str) -> anyhow::Result<Vec<u8>> {
    linework::output::svg_to_png(svg)
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", out.display()))
}

#[cfg(not(feature = "png"))]
fn png_bytes(out: &Path, _svg: &str) -> anyhow::Result<Vec<u8>> {
    anyhow::bail!(
        "{}: cannot write: linework was built without the `png` feature",
        out.display()
    )
}
