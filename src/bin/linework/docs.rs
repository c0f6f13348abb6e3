//! What the clap definitions give besides `--help`: the command tree of `main.rs` in; out
//! on stdout, the man page (roff, one page with every subcommand a section) or a shell's
//! completion script — the same texts as `--help`, so they cannot drift from it.

use std::path::Path;

use clap::Command;
use linework::output::write_output;

/// `linework completions SHELL`.
pub fn completions(shell: clap_complete::Shell, mut cmd: Command) -> anyhow::Result<()> {
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "linework", &mut out);
    write_output(Path::new("-"), &out).map_err(Into::into)
}

/// `linework man`: the top command's page, then each subcommand's as one of its sections.
pub fn man(mut cmd: Command) -> anyhow::Result<()> {
    // Built, the subcommands know their full names (`linework draw`) and the global flags.
    cmd.build();
    let mut out = top_page(&cmd)?;
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        out.push_str(&section(sub)?);
    }
    write_output(Path::new("-"), out.as_bytes())?;
    Ok(())
}

/// The top command's page, its list of subcommands naming their sections below
/// (`linework draw`), not pages of their own (`linework-draw(1)`).
fn top_page(cmd: &Command) -> anyhow::Result<String> {
    let mut roff = Vec::new();
    clap_mangen::Man::new(cmd.clone()).render(&mut roff)?;
    let text = String::from_utf8_lossy(&roff);
    let mut page = String::new();
    for line in text.lines() {
        match line
            .strip_prefix("linework\\-")
            .and_then(|l| l.strip_suffix("(1)"))
        {
            Some(name) => page.push_str(&format!("\\fBlinework {name}\\fR")),
            None => page.push_str(line),
        }
        page.push('\n');
    }
    Ok(page)
}

/// A subcommand's page as a section `LINEWORK NAME`: without its own title header, its
/// sections (name, synopsis, options, each flag group) as subsections.
fn section(sub: &Command) -> anyhow::Result<String> {
    let name = format!("linework {}", sub.get_name());
    let mut roff = Vec::new();
    clap_mangen::Man::new(sub.clone().display_name(name)).render(&mut roff)?;
    let text = String::from_utf8_lossy(&roff);
    let body: Vec<String> = text
        .lines()
        .filter(|l| !l.starts_with(".TH") && !l.starts_with(".ie") && !l.starts_with(".el"))
        .map(|l| match l.strip_prefix(".SH ") {
            Some(heading) => format!(".SS {heading}"),
            None => l.to_owned(),
        })
        .collect();
    let title = format!("LINEWORK {}", sub.get_name().to_uppercase());
    Ok(format!(".SH \"{title}\"\n{}\n", body.join("\n")))
}
