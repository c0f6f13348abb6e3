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

/// `linework man`: the top command's page, then each subcommand's options as sections.
pub fn man(cmd: Command) -> anyhow::Result<()> {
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
