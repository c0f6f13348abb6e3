//! `linework sheet`: a mesh, the views and the paper in; one SVG or PDF sheet out — the
//! orthographic views at one scale, arranged by the projection, in a frame with a title
//! block (the library's `output::sheet` lays it out).

use std::path::PathBuf;
use std::time::Instant;

use clap::ValueEnum;
use linework::camera::Unit;
use linework::output::sheet::{Angle, SheetOptions};
use linework::output::{write_output, SvgOptions};

use crate::cli::{self, Format, LineArgs, LoadArgs, MeshArg, WeldArgs};
use crate::shared::{check_output_dir, open_model, Usage};
use crate::timings::elapsed_ms;

/// `--projection`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ProjectionArg {
    /// Third angle: the top view above the front view, the right view to its right.
    Third,
    /// First angle: the top view below the front view, the right view to its left.
    First,
}

/// `--format` of a sheet: `json` is taken (and refused, with the reason) but not offered.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum SheetFormat {
    Svg,
    #[value(hide = true)]
    Json,
    Pdf,
}

/// `sheet`'s flags. Hidden lines are dashed unless --hidden says otherwise.
#[derive(clap::Args)]
#[command(mut_arg("hidden", |a| a.default_value("dashed")))]
pub struct SheetArgs {
    #[command(flatten)]
    mesh: MeshArg,
    /// Output file, .svg or .pdf.
    #[arg(short, long)]
    output: PathBuf,
    /// Output format [default: from the output's extension, else svg].
    #[arg(long, value_enum)]
    format: Option<SheetFormat>,
    /// How the views are arranged around the front view.
    #[arg(long, value_enum, default_value = "third")]
    projection: ProjectionArg,
    /// The views, comma separated; iso goes in a free corner.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "front,top,right,iso"
    )]
    views: Vec<cli::ViewArg>,
    /// Unit of the sheet, its --margin, --stroke-width and --scale [default: mm; in with
    /// letter or legal].
    #[arg(long, value_enum, help_heading = "Page")]
    units: Option<cli::UnitArg>,
    /// Paper A0..A5, letter or legal [,landscape]; `none`: sized to the views at --scale.
    #[arg(
        long,
        value_name = "NAME[,landscape]",
        default_value = "A3,landscape",
        help_heading = "Page"
    )]
    paper: String,
    /// Drawing units per model unit [default: the largest standard scale that fits].
    #[arg(long, value_name = "S", help_heading = "Page")]
    scale: Option<f64>,
    /// Empty border around the frame, in --units [default: 10 mm].
    #[arg(long, allow_hyphen_values = true, help_heading = "Page")]
    margin: Option<f64>,
    #[command(flatten)]
    lines: LineArgs,
    #[command(flatten)]
    load: LoadArgs,
    #[command(flatten)]
    weld: WeldArgs,
    /// Print the views, the scale and the time taken on stderr.
    #[arg(long)]
    timings: bool,
}

/// Lays out and writes the sheet.
pub fn run(args: SheetArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let (options, pdf) = plan(&args)?;
    let model = open_model(
        &args.mesh.mesh,
        &args.load.options_for(args.lines.kinds),
        &args.weld.options(),
    )?;
    let sheet = linework::output::sheet::layout(&model, &options, &args.lines.options())?;
    let svg_options = args
        .lines
        .svg_options_from(SvgOptions::for_unit(options.unit), options.title);
    let bytes = if pdf {
        linework::output::pdf::sheet_to_pdf(&sheet, &svg_options)
    } else {
        linework::output::sheet::to_svg(&sheet, &svg_options).into_bytes()
    };
    write_output(&args.output, &bytes)?;
    if args.timings {
        eprintln!(
            "sheet: {} views at {} in {:.0} ms",
            sheet.views.len(),
            linework::camera::scale_label(sheet.scale),
            elapsed_ms(started)
        );
    }
    Ok(())
}

/// The sheet's options from the flags, and whether it is a PDF; usage errors for flags
/// that contradict each other, before any work.
fn plan(args: &SheetArgs) -> anyhow::Result<(SheetOptions, bool)> {
    let paper = match args.paper.to_ascii_lowercase().as_str() {
        "none" => None,
        _ => Some(cli::parse_paper(&args.paper).map_err(Usage)?),
    };
    let unit = match (args.units, paper) {
        (Some(cli::UnitArg::Px), _) => Unit::Px,
        (Some(cli::UnitArg::Mm), _) => Unit::Mm,
        (Some(cli::UnitArg::In), _) => Unit::In,
        (None, Some(p)) if p.name == "letter" || p.name == "legal" => Unit::In,
        (None, _) => Unit::Mm,
    };
    if let Some(s) = args.scale {
        if !(s > 0.0 && s.is_finite()) {
            return Err(Usage(format!("--scale {s} must be a positive number")).into());
        }
    } else if paper.is_none() {
        return Err(Usage("--paper none sizes the sheet to the views: give --scale".into()).into());
    }
    let per_mm = Unit::Mm.px() / unit.px();
    let format = match args.format {
        Some(SheetFormat::Svg) => Format::Svg,
        Some(SheetFormat::Json) => Format::Json,
        Some(SheetFormat::Pdf) => Format::Pdf,
        None => Format::of(&args.output),
    };
    if format == Format::Json {
        return Err(Usage("a sheet is SVG or PDF".into()).into());
    }
    check_output_dir(&args.output)?;
    let title = args.mesh.mesh.file_name().map_or_else(
        || args.mesh.mesh.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let options = SheetOptions {
        views: args.views.iter().map(|&v| cli::preset(v)).collect(),
        angle: match args.projection {
            ProjectionArg::Third => Angle::Third,
            ProjectionArg::First => Angle::First,
        },
        unit,
        paper: paper.map(|p| (p.size_mm.0 * per_mm, p.size_mm.1 * per_mm)),
        scale: args.scale,
        margin: args.margin.unwrap_or(10.0 * per_mm),
        title,
        date: linework::output::sheet::today(),
    };
    Ok((options, format == Format::Pdf))
}
