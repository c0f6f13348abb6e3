//! The `linework` command line: parses flags, calls the library, maps errors to exit
//! codes (1 for failures; clap exits with 2 for usage errors). No geometry here.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::{Parser, Subcommand, ValueEnum};
mod cli;

use cli::{CameraArgs, CreaseArg, LineArgs, MeshArg, WeldArgs};
use linework::inspect::Report;
use linework::output::{to_json_timed, to_svg_with_underlay, write_output};
use linework::{Model, Stats};

#[derive(Parser)]
#[command(
    name = "linework",
    version,
    about = "Exact vector line drawings of triangle meshes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Worker threads for the parallel stages (default: one per core).
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

#[derive(Subcommand)]
enum Command {
    /// Draw the visible silhouettes, creases and boundaries of a mesh as SVG or JSON.
    Draw(DrawArgs),
    /// Lay out the standard views (front, top, right, iso) at one scale on a sheet of
    /// paper, with a title block, as SVG or PDF.
    Sheet(SheetArgs),
    /// Print a shell completion script (e.g. `linework completions bash >
    /// /etc/bash_completion.d/linework`).
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff), e.g. `linework man > /usr/local/share/man/man1/linework.1`.
    Man,
    /// Report a mesh's welding, topology and crease angles, and suggest a crease angle.
    Inspect(InspectArgs),
    /// Render the lines of `draw` over a GPU Gooch tone fill, as PNG.
    #[cfg(feature = "gpu")]
    Render(RenderArgs),
    /// Open a window: orbit the model, its exact lines live over the tone fill.
    #[cfg(feature = "viewer")]
    View(ViewArgs),
}

#[cfg(feature = "viewer")]
#[derive(clap::Args)]
struct ViewArgs {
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

#[cfg(feature = "gpu")]
#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    mesh: MeshArg,
    /// Output PNG file.
    #[arg(short, long)]
    output: PathBuf,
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
    /// Print per-stage times (and the GPU adapter) on stderr.
    #[arg(long)]
    timings: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum Underlay {
    /// Vector lines only.
    None,
    /// The GPU tone fill as a PNG image beneath the lines (feature `gpu`).
    Tone,
}

/// `--projection`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum ProjectionArg {
    /// Third angle: the top view above the front view, the right view to its right.
    Third,
    /// First angle: the top view below the front view, the right view to its left.
    First,
}

#[derive(clap::Args)]
struct SheetArgs {
    #[command(flatten)]
    mesh: MeshArg,
    /// Output file, .svg or .pdf.
    #[arg(short, long)]
    output: PathBuf,
    /// Output format [default: from the output's extension, else svg].
    #[arg(long, value_enum)]
    format: Option<Format>,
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
    weld: WeldArgs,
    /// Print per-stage times on stderr.
    #[arg(long)]
    timings: bool,
}

#[derive(clap::Args)]
struct InspectArgs {
    #[command(flatten)]
    mesh: MeshArg,
    #[command(flatten)]
    crease: CreaseArg,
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
    /// Print per-stage times on stderr.
    #[arg(long)]
    timings: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum Format {
    Svg,
    Json,
    Pdf,
}

#[derive(clap::Args)]
struct DrawArgs {
    #[command(flatten)]
    mesh: MeshArg,
    /// Output file; `-` or absent: stdout.
    #[arg(short, long)]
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

/// Lets glibc hand big freed buffers back to the system. By default it raises its mmap
/// threshold up to 32 MiB after the first big free, so the preprocessing's large
/// temporaries (sort buffers, the BVH builder's arrays) land on the heap and stay in the
/// process after they are freed: on the dragon that is 100 MB of the resident peak and
/// of the memory the model then lives in. A fixed threshold keeps every buffer of 256 KiB
/// or more in its own mapping, returned as soon as it is dropped.
fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before any other thread.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 10);
    }
}

fn main() -> ExitCode {
    // Mesa's Vulkan device-select layer complains about XDG_RUNTIME_DIR on headless
    // machines; it only orders GPUs, which wgpu does itself. Set before any thread starts.
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    return_freed_memory();
    // SIGINT / SIGTERM: end without leaving a temporary output file (see
    // `output::interrupted`). Without the handler the process would just stop.
    let _ = ctrlc::set_handler(|| linework::output::interrupted());
    let matches = <Cli as clap::CommandFactory>::command().get_matches();
    // `view` opens a window of 1280x800 unless --size says otherwise.
    #[cfg_attr(not(feature = "viewer"), allow(unused_variables))]
    let view_size_given = matches
        .subcommand_matches("view")
        .and_then(|m| m.value_source("size"))
        .is_some_and(|s| s == clap::parser::ValueSource::CommandLine);
    // Sheets dash hidden lines unless --hidden says otherwise.
    let sheet_hidden_given = matches
        .subcommand_matches("sheet")
        .and_then(|m| m.value_source("hidden"))
        .is_some_and(|s| s == clap::parser::ValueSource::CommandLine);
    let cli = match <Cli as clap::FromArgMatches>::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    if let Some(n) = cli.threads {
        // Before any parallel work: the global pool is built once.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build_global();
    }
    let result = match cli.command {
        #[cfg(feature = "viewer")]
        Command::View(args) => view(args, view_size_given),
        Command::Draw(args) => draw(args),
        Command::Sheet(args) => sheet(args, sheet_hidden_given),
        Command::Completions { shell } => {
            let mut cmd = <Cli as clap::CommandFactory>::command();
            let mut out = Vec::new();
            clap_complete::generate(shell, &mut cmd, "linework", &mut out);
            write_output(Path::new("-"), &out).map_err(Into::into)
        }
        Command::Man => man(),
        Command::Inspect(args) => inspect(args),
        #[cfg(feature = "gpu")]
        Command::Render(args) => render(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("linework: {}", one_line(&e));
            ExitCode::from(if e.is::<Usage>() { 2 } else { 1 })
        }
    }
}

/// The error and its causes on one line (the library's messages already carry the file).
fn one_line(e: &anyhow::Error) -> String {
    let mut s = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !s.contains(&c) {
            s.push_str(": ");
            s.push_str(&c);
        }
    }
    s.replace('\n', " ")
}

fn draw(args: DrawArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let mut views = args.camera.views().map_err(Usage)?;
    for (_, options) in &mut views {
        args.page.apply(&args.camera, options).map_err(Usage)?;
    }
    let template = args.output.clone().unwrap_or_else(|| PathBuf::from("-"));
    let outputs = output_paths(&template, &views)?;
    let format = args.format.unwrap_or_else(|| {
        match template
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
        {
            Some(e) if e == "json" => Format::Json,
            Some(e) if e == "pdf" => Format::Pdf,
            _ => Format::Svg,
        }
    });
    for out in &outputs {
        check_output_dir(out)?;
    }
    let model = open_model(&args.mesh.mesh, &args.weld.options())?;
    let lines = args.lines.options();
    let svg_options = args.lines.svg_options_from(
        args.page.svg_defaults(),
        args.mesh.mesh.display().to_string(),
    );
    let underlay = match args.underlay {
        Underlay::None => None,
        Underlay::Tone => Some(ToneUnderlay::new(&args)?),
    };
    let progress = Progress::new(views.len());
    let draw_one = |(_, camera): &(String, linework::CameraOptions), out: &PathBuf| {
        let camera = model.camera(camera)?;
        let mut drawing = draw_view(&model, &camera, &lines, views.len());
        let tone = match &underlay {
            Some(u) => Some(u.png_data_url(&model, &camera)?),
            None => None,
        };
        let t = Instant::now();
        let bytes = match format {
            Format::Svg => {
                to_svg_with_underlay(&drawing, &svg_options, tone.as_deref()).into_bytes()
            }
            Format::Json => to_json_timed(&mut drawing).into_bytes(),
            Format::Pdf => linework::pdf::to_pdf(&drawing, &svg_options),
        };
        write_output(out, &bytes)?;
        drawing.stats.timings_ms.write = elapsed_ms(t);
        progress.inc();
        anyhow::Ok((drawing.stats, drawing.polylines.len()))
    };
    // Views are drawn in parallel, except over the GPU fill, one view at a time.
    let pairs: Vec<_> = views.iter().zip(&outputs).collect();
    let results: Vec<_> = if underlay.is_some() {
        pairs.into_iter().map(|(v, o)| draw_one(v, o)).collect()
    } else {
        use rayon::prelude::*;
        pairs.into_par_iter().map(|(v, o)| draw_one(v, o)).collect()
    };
    progress.finish();
    let results = results.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
    if args.timings {
        print_view_timings(&views, &results, started);
    }
    Ok(())
}

fn sheet(mut args: SheetArgs, hidden_given: bool) -> anyhow::Result<()> {
    use linework::camera::Unit;
    use linework::sheet::{Angle, SheetOptions};
    let started = Instant::now();
    if !hidden_given {
        args.lines.hidden = cli::HiddenArg::Dashed;
    }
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
    let format = args.format.unwrap_or(
        match args
            .output
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
        {
            Some(e) if e == "pdf" => Format::Pdf,
            Some(e) if e == "json" => Format::Json,
            _ => Format::Svg,
        },
    );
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
        title: title.clone(),
        date: linework::sheet::today(),
    };
    let model = open_model(&args.mesh.mesh, &args.weld.options())?;
    let sheet = linework::sheet::layout(&model, &options, &args.lines.options())?;
    let svg_options = args
        .lines
        .svg_options_from(linework::SvgOptions::for_unit(unit), title);
    let bytes = match format {
        Format::Pdf => linework::pdf::sheet_to_pdf(&sheet, &svg_options),
        _ => linework::sheet::to_svg(&sheet, &svg_options).into_bytes(),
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

/// The man page: the top command's, then each subcommand's options as sections.
fn man() -> anyhow::Result<()> {
    let cmd = <Cli as clap::CommandFactory>::command();
    let mut out = Vec::new();
    let page = clap_mangen::Man::new(cmd.clone());
    page.render(&mut out)?;
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        let title = format!("LINEWORK {}", sub.get_name().to_uppercase());
        let mut roff = Vec::new();
        clap_mangen::Man::new(sub.clone()).render(&mut roff)?;
        // Each subcommand's page without its own title header: one page, many sections.
        let text = String::from_utf8_lossy(&roff);
        let body: String = text
            .lines()
            .filter(|l| !l.starts_with(".TH") && !l.starts_with(".ie") && !l.starts_with(".el"))
            .map(|l| match l {
                ".SH NAME" | ".SH SYNOPSIS" | ".SH DESCRIPTION" | ".SH OPTIONS" => {
                    format!(".SS {}", &l[4..])
                }
                _ => l.to_owned(),
            })
            .collect::<Vec<_>>()
            .join("\n");
        out.extend_from_slice(format!(".SH \"{title}\"\n").as_bytes());
        out.extend_from_slice(body.as_bytes());
        out.push(b'\n');
    }
    write_output(Path::new("-"), &out)?;
    Ok(())
}

/// A usage error found after parsing: exit code 2, as clap's.
#[derive(Debug)]
struct Usage(String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// The output file of each view: `template` with `{view}` (the view's name) and `{n}`
/// (its 1-based index) replaced. Several views need one of them, and files, not stdout.
fn output_paths(
    template: &Path,
    views: &[(String, linework::CameraOptions)],
) -> anyhow::Result<Vec<PathBuf>> {
    let text = template.to_string_lossy();
    let placeholder = text.contains("{view}") || text.contains("{n}");
    if !placeholder {
        if views.len() > 1 {
            return Err(Usage(format!(
                "{} views need an output name with {{view}} or {{n}}, e.g. -o out-{{view}}.svg",
                views.len()
            ))
            .into());
        }
        return Ok(vec![template.to_path_buf()]);
    }
    let paths: Vec<PathBuf> = views
        .iter()
        .enumerate()
        .map(|(k, (name, _))| {
            PathBuf::from(
                text.replace("{view}", name)
                    .replace("{n}", &(k + 1).to_string()),
            )
        })
        .collect();
    let mut sorted = paths.clone();
    sorted.sort();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(Usage(format!(
            "two views would write {}: use {{n}} in the output name",
            w[0].display()
        ))
        .into());
    }
    Ok(paths)
}

/// Opens a model, with a bar of the bytes parsed (then a note of the preparing stages)
/// on stderr when it is a terminal and opening takes more than a second.
/// One view's lines in a run of `views` views: the only one is drawn alone (finding
/// only the intersection lines it may show), one of several as the model's views are.
fn draw_view(
    model: &Model,
    camera: &linework::Camera,
    lines: &linework::LineOptions,
    views: usize,
) -> linework::Drawing {
    if views == 1 {
        model.draw_single_view(camera, lines)
    } else {
        model.draw_with(camera, lines)
    }
}

fn open_model(path: &Path, weld: &linework::WeldOptions) -> linework::Result<Model> {
    use std::io::IsTerminal;
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let (parsed, done) = (AtomicU64::new(0), AtomicBool::new(false));
    std::thread::scope(|scope| {
        if std::io::stderr().is_terminal() && size > 0 {
            scope.spawn(|| {
                let started = Instant::now();
                let bar = indicatif::ProgressBar::hidden();
                bar.set_length(size);
                if let Ok(style) = indicatif::ProgressStyle::with_template(
                    "{msg} {bar:40} {bytes}/{total_bytes}, {elapsed}",
                ) {
                    bar.set_style(style);
                }
                bar.set_message("loading");
                let mut shown = false;
                while !done.load(Relaxed) {
                    let n = parsed.load(Relaxed);
                    if !shown && started.elapsed().as_secs_f64() > 1.0 {
                        bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                        shown = true;
                    }
                    if n >= size {
                        bar.set_message("welding, edge table, BVH");
                    }
                    bar.set_position(n);
                    std::thread::sleep(std::time::Duration::from_millis(50));
                }
                bar.finish_and_clear();
            });
        }
        let model = Model::open_with_progress(path, weld, &parsed, |_| {});
        done.store(true, Relaxed);
        if let Ok(m) = &model {
            for w in &m.mesh.warnings {
                eprintln!("linework: warning: {w}");
            }
        }
        model
    })
}

/// Views done out of all, on stderr when it is a terminal and the work takes more than a
/// second; nothing otherwise.
struct Progress {
    bar: indicatif::ProgressBar,
    started: Instant,
    shown: std::sync::atomic::AtomicBool,
}

impl Progress {
    fn new(total: usize) -> Progress {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(total as u64),
            indicatif::ProgressDrawTarget::hidden(),
        );
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} views, {elapsed} ({eta} left)",
        ) {
            bar.set_style(style);
        }
        Progress {
            bar,
            started: Instant::now(),
            shown: false.into(),
        }
    }

    fn inc(&self) {
        use std::io::IsTerminal;
        use std::sync::atomic::Ordering::Relaxed;
        if !self.shown.load(Relaxed)
            && self.started.elapsed().as_secs_f64() > 1.0
            && std::io::stderr().is_terminal()
            && !self.shown.swap(true, Relaxed)
        {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        self.bar.inc(1);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn inspect(args: InspectArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let camera_options = args.camera.single().map_err(Usage)?;
    for out in [&args.svg, &args.png].into_iter().flatten() {
        check_output_dir(out)?;
    }
    let path = &args.mesh.mesh;
    let weld = args.weld.options();
    let crease = args.crease.crease_angle;
    let t = Instant::now();
    let mesh = linework::load_mesh(path)?;
    let load_ms = elapsed_ms(t);
    let t = Instant::now();
    let pictures = args.svg.is_some() || args.png.is_some();
    let (model, report) = Report::analyze(path, &mesh, &weld, crease)?;
    let picture = if pictures {
        let camera = model.camera(&camera_options)?;
        Some(linework::inspect::picture_svg(&model, &camera, &report))
    } else {
        None
    };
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

/// The tone fill of `draw --underlay tone`: one GPU for every view.
#[cfg(feature = "gpu")]
struct ToneUnderlay {
    gpu: linework::render::Gpu,
    options: linework::render::RenderOptions,
}

#[cfg(feature = "gpu")]
impl ToneUnderlay {
    fn new(args: &DrawArgs) -> anyhow::Result<ToneUnderlay> {
        use linework::render::{Gpu, RenderOptions};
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
    fn png_data_url(&self, model: &Model, camera: &linework::Camera) -> anyhow::Result<String> {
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

    fn png_data_url(&self, _: &Model, _: &linework::Camera) -> anyhow::Result<String> {
        unreachable!("ToneUnderlay::new fails without the `gpu` feature")
    }
}

#[cfg(feature = "gpu")]
fn render(args: RenderArgs) -> anyhow::Result<()> {
    use linework::render::Gpu;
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
    let model = open_model(&args.mesh.mesh, &args.weld.options())?;
    let draw_lines = args.raster.lines_on();
    let lines = args.lines.options();
    let draw = |camera: &linework::CameraOptions| -> anyhow::Result<_> {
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
    let mut last_render = Default::default();
    for ((_, view), out) in views.iter().zip(&outputs) {
        let (camera, drawing) = match first.take() {
            Some(done) => done,
            None => draw(view)?,
        };
        let (image, rt) = gpu.render(&model, &camera, drawing.as_ref(), &options)?;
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
        let rt: linework::render::RenderTimings = last_render;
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
    Ok(())
}

#[cfg(feature = "viewer")]
fn view(args: ViewArgs, size_given: bool) -> anyhow::Result<()> {
    use linework::view::script::{self, Command as Step};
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

/// Fails early, before any work, when the output's folder does not exist.
fn check_output_dir(output: &Path) -> anyhow::Result<()> {
    if output.as_os_str() == "-" {
        return Ok(());
    }
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::metadata(dir).with_context(|| {
            format!(
                "{}: cannot write: folder {} does not exist",
                output.display(),
                dir.display()
            )
        })?;
    }
    if output.is_dir() {
        anyhow::bail!("{}: cannot write: it is a folder", output.display());
    }
    Ok(())
}

fn elapsed_ms(t: Instant) -> f64 {
    (t.elapsed().as_secs_f64() * 1e6).round() / 1e3
}

/// [`print_timings`] for one view; for several, the shared stages once and a line per view.
fn print_view_timings(
    views: &[(String, linework::CameraOptions)],
    results: &[(Stats, usize)],
    started: Instant,
) {
    if let [(stats, polylines)] = results {
        return print_timings(stats, *polylines, started);
    }
    let Some((first, _)) = results.first() else {
        return;
    };
    let t = &first.timings_ms;
    eprintln!(
        "linework: {} triangles, {} welded vertices, {} views",
        first.triangles,
        first.welded_vertices,
        results.len()
    );
    for (name, ms) in model_stages(t) {
        eprintln!("  {name:<14}{ms:>8.1} ms");
    }
    for ((name, _), (s, polylines)) in views.iter().zip(results) {
        let t = &s.timings_ms;
        eprintln!(
            "  {name:<14}{:>8.1} ms per view (classify → chain), write {:.1} ms: {} candidate edges, {} rays, {} pieces sharing a neighbour's ray, {} proven hidden, {} hidden by crossing a contour's face, {polylines} polylines",
            t.classify + t.visibility + t.chain,
            t.write,
            s.candidate_edges,
            s.rays,
            s.shared_rays,
            s.proven_hidden,
            s.entered_hidden
        );
    }
    eprintln!("  {:<14}{:>8.1} ms", "total", elapsed_ms(started));
}

/// The stages that prepare a model, done once however many views follow.
fn model_stages(t: &linework::Timings) -> [(&'static str, f64); 5] {
    [
        ("load", t.load),
        ("weld", t.weld),
        ("adjacency", t.adjacency),
        ("bvh", t.bvh),
        ("intersections", t.intersections),
    ]
}

fn print_timings(s: &Stats, polylines: usize, started: Instant) {
    let t = &s.timings_ms;
    eprintln!(
        "linework: {} triangles, {} welded vertices, {} candidate edges, {} rays, {} pieces sharing a neighbour's ray, {} proven hidden without a ray, {} hidden by crossing a contour's face, {} polylines",
        s.triangles, s.welded_vertices, s.candidate_edges, s.rays, s.shared_rays, s.proven_hidden, s.entered_hidden, polylines
    );
    let view = [
        ("classify", t.classify),
        ("visibility", t.visibility),
        ("chain", t.chain),
        ("write", t.write),
    ];
    for (name, ms) in model_stages(t).into_iter().chain(view) {
        eprintln!("  {name:<14}{ms:>8.1} ms");
    }
    eprintln!(
        "  {:<14}{:>8.1} ms   (classify → chain)",
        "per view",
        t.classify + t.visibility + t.chain
    );
    eprintln!("  {:<14}{:>8.1} ms", "total", elapsed_ms(started));
}
