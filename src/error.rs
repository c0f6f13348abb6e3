//! The library's one error type.

use std::path::PathBuf;

/// Everything that can go wrong between reading a mesh and writing a drawing.
///
/// Every variant names the file it is about, and the line where that is known, so that
/// the binary can print it as one line. Mesh defects that still give a drawing (duplicate
/// vertices, flipped faces, non-manifold edges, zero-area triangles) are *not* errors: they
/// are counted in [`crate::Stats`].
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input file could not be opened or read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The OBJ text is malformed (a bad number, a face index out of range, ...).
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The 1-based line, when it could be located.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The file parsed but holds no triangle with a non-zero area.
    #[error("{}: no triangles to draw ({message})", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
        /// Why: no faces at all, or only degenerate ones.
        message: String,
    },
    /// The file holds more triangles than the caller's budget
    /// ([`LoadOptions::max_triangles`](crate::mesh::load::LoadOptions)).
    #[error("{}: {}{triangles} triangles, over the budget of {max} (--max-triangles)", path.display(), if *at_least { "at least " } else { "" })]
    TooManyTriangles {
        /// The file.
        path: PathBuf,
        /// Its triangles, as far as they were counted.
        triangles: u64,
        /// Whether it may hold more (the count came from a header or a partial pass).
        at_least: bool,
        /// The budget.
        max: u64,
    },
    /// An option value is out of range (for example a negative weld tolerance).
    #[error("invalid option: {0}")]
    Option(String),
    /// Arrays handed to [`Model::from_arrays`](crate::Model::from_arrays) are malformed
    /// (a shape, an index out of range, a coordinate that is not finite): which array,
    /// which row, what is wrong.
    #[error("{0}")]
    Arrays(String),
    /// No GPU adapter could be opened, or the GPU failed (feature `gpu`).
    #[error("{0}")]
    Gpu(String),
    /// The viewer could not open a window (no display), or a script line is wrong
    /// (feature `viewer`).
    #[error("{0}")]
    View(String),
    /// The output file could not be written; nothing was left at its path.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
