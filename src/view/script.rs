//! `linework view --script FILE`: window events from a file, one command a line, for
//! tests and for users who want the same views again.
//!
//! ```text
//! key NAME         a key as the keyboard sends it: G, ], shift+], ctrl+1, ArrowLeft, Home…
//! drag DX DY       a left-button drag (orbit) of DX, DY pixels
//! pan DX DY        a right-button drag (pan)
//! wheel N          N wheel steps (negative: away)
//! doubleclick X Y  a double click at pixel (X, Y): the surface point there is the target
//! wait             until the lines of the current camera are exact and drawn
//! screenshot PATH  the window's picture as PNG (after a wait)
//! export [DIR]     Ctrl+S: STEM-N.svg and STEM-N.png, and the commands that make them
//! quit
//! ```
//!
//! Blank lines and lines starting with `#` are skipped.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// One script command.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// A key press, named as in the key table (`G`, `shift+]`, `ctrl+1`, `ArrowLeft`).
    Key(String),
    /// A left-button drag.
    Drag(f64, f64),
    /// A pan drag.
    Pan(f32, f32),
    /// Wheel steps.
    Wheel(f32),
    /// A double click at a pixel.
    DoubleClick(f32, f32),
    /// Until the lines are exact.
    Wait,
    /// The window's picture as PNG.
    Screenshot(PathBuf),
    /// Ctrl+S, into this folder (default: `--out-dir`, else the model's).
    Export(Option<PathBuf>),
    /// Close the window.
    Quit,
}

/// Reads a script file: each command with its 1-based line.
pub fn read(path: &Path) -> Result<Vec<(usize, Command)>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_owned(),
        source,
    })?;
    parse(path, &text)
}

/// Parses script text (`path` names it in errors).
pub fn parse(path: &Path, text: &str) -> Result<Vec<(usize, Command)>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |what: &str| Error::Parse {
            path: path.to_owned(),
            line: Some(i + 1),
            message: format!("{what} (`{line}`)"),
        };
        let mut words = line.split_whitespace();
        let head = words.next().unwrap_or_default();
        let rest: Vec<&str> = words.collect();
        let num = |k: usize| -> Result<f64> {
            rest.get(k)
                .and_then(|w| w.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("`{head}` needs {} numbers", count(head))))
        };
        let command = match (head, rest.len()) {
            ("key", 1) => Command::Key(rest[0].to_owned()),
            ("drag", 2) => Command::Drag(num(0)?, num(1)?),
            ("pan", 2) => Command::Pan(num(0)? as f32, num(1)? as f32),
            ("wheel", 1) => Command::Wheel(num(0)? as f32),
            ("doubleclick", 2) => Command::DoubleClick(num(0)? as f32, num(1)? as f32),
            ("wait", 0) => Command::Wait,
            ("screenshot", 1) => Command::Screenshot(PathBuf::from(rest[0])),
            ("export", 0) => Command::Export(None),
            ("export", 1) => Command::Export(Some(PathBuf::from(rest[0]))),
            ("quit", 0) => Command::Quit,
            (
                "key" | "drag" | "pan" | "wheel" | "doubleclick" | "wait" | "screenshot" | "export"
                | "quit",
                _,
            ) => {
                return Err(bad(&format!(
                    "`{head}` takes {} argument{}",
                    count(head),
                    if count(head) == 1 { "" } else { "s" }
                )))
            }
            _ => return Err(bad(&format!("unknown command `{head}`"))),
        };
        out.push((i + 1, command));
    }
    Ok(out)
}

fn count(head: &str) -> usize {
    match head {
        "drag" | "pan" | "doubleclick" => 2,
        "key" | "wheel" | "screenshot" => 1,
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_and_errors_with_their_line() {
        let p = Path::new("s.txt");
        let s = parse(
            p,
            "# start\nkey shift+]\n\ndrag 360 0\nwheel -2\nwait\nscreenshot a.png\nquit\n",
        )
        .unwrap();
        assert_eq!(
            s,
            vec![
                (2, Command::Key("shift+]".into())),
                (4, Command::Drag(360.0, 0.0)),
                (5, Command::Wheel(-2.0)),
                (6, Command::Wait),
                (7, Command::Screenshot("a.png".into())),
                (8, Command::Quit),
            ]
        );
        let e = parse(p, "wait\nspin 3\n").unwrap_err().to_string();
        assert!(e.starts_with("s.txt:2: unknown command `spin`"), "{e}");
        let e = parse(p, "drag 1 x\n").unwrap_err().to_string();
        assert!(e.starts_with("s.txt:1: `drag` needs 2 numbers"), "{e}");
        let e = parse(p, "wait now\n").unwrap_err().to_string();
        assert!(e.contains(":1: `wait` takes 0 arguments"), "{e}");
    }
}
