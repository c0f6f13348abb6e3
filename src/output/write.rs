//! Writing an output safely: atomically into place, or to stdout, and never leaving a
//! half-written file behind when the process is interrupted.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Held while a temporary output file exists (from its creation to its rename or
/// removal): [`interrupted`] takes it before the process ends, so an interrupt never
/// leaves a temporary file behind.
static WRITING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Ends the process for an interrupt (SIGINT, SIGTERM, Ctrl+C) with exit code 130,
/// once no output file is half written: a write under way finishes and is renamed into
/// place first (it takes milliseconds), and no new one starts. An existing output that
/// was not yet replaced stays as it was.
pub fn interrupted() -> ! {
    let _writing = WRITING.lock().unwrap_or_else(|e| e.into_inner());
    eprintln!("linework: interrupted");
    std::process::exit(130)
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed,
/// so a failed or interrupted write never leaves a partial or clobbered file. `-`
/// writes to stdout.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |source| Error::Write {
        path: path.to_owned(),
        source,
    };
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        return match out.write_all(bytes).and_then(|_| out.flush()) {
            // The reader closed the pipe (`| head`): it wants no more, which is not a
            // failure (as ripgrep ends).
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            r => r.map_err(err),
        };
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| err(std::io::Error::other("not a file name")))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let _writing = WRITING.lock().unwrap_or_else(|e| e.into_inner());
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}
