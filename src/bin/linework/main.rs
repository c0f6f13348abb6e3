//! The `linework` command line: parses the flags, hands each command to its module, and
//! maps errors to exit codes (1 for failures, 2 for usage errors, as clap's) with one
//! line on stderr. No geometry here: the commands call the library.
//!
//! `cli` holds the flag groups the commands share; `draw`, `sheet`, `steps`, `inspect`, `render`
//! and `view` one command each; `docs` the man page and completions; `shared` and
//! `timings` what the commands have in common.

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

mod cli;
mod docs;
mod draw;
mod inspect;
#[cfg(feature = "gpu")]
mod render;
mod shared;
mod sheet;
mod steps;
mod timings;
#[cfg(feature = "viewer")]
mod view;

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
    /// Draw the visible silhouettes, creases, boundaries and intersection lines of a mesh
    /// as SVG, PDF or JSON.
    Draw(draw::DrawArgs),
    /// Lay out the standard views (by default front, top, right, iso) at one scale on a
    /// sheet of paper, with a title block, as SVG or PDF.
    Sheet(sheet::SheetArgs),
    /// Draw building instructions of an LDraw model: a cover and a page per step, the
    /// step's new parts heavier than the model built so far, with a callout of the new
    /// parts, as PDF or SVG pages.
    Steps(steps::StepsArgs),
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
    Inspect(inspect::InspectArgs),
    /// Render the lines of `draw` over a GPU tone fill (Gooch's by default), as PNG.
    #[cfg(feature = "gpu")]
    Render(render::RenderArgs),
    /// Open a window: orbit the model, its exact lines live over the tone fill.
    #[cfg(feature = "viewer")]
    View(view::ViewArgs),
}

fn main() -> ExitCode {
    shared::prepare_process();
    let cli = Cli::parse();
    shared::use_threads(cli.threads);
    let result = match cli.command {
        Command::Draw(args) => draw::run(args),
        Command::Sheet(args) => sheet::run(args),
        Command::Steps(args) => steps::run(args),
        Command::Completions { shell } => docs::completions(shell, Cli::command()),
        Command::Man => docs::man(Cli::command()),
        Command::Inspect(args) => inspect::run(args),
        #[cfg(feature = "gpu")]
        Command::Render(args) => render::run(args),
        #[cfg(feature = "viewer")]
        Command::View(args) => view::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("linework: {}", one_line(&e));
            ExitCode::from(if e.is::<shared::Usage>() { 2 } else { 1 })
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
