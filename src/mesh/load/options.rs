//! What a model file may make linework read and cost, for files from strangers: the
//! [`LoadOptions`] every reader takes, and the triangle budget's check.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// What a model file may make linework read, and what it may cost: the rules for files
/// from strangers. Default: references only to files beside the model, no triangle
/// budget, no LDraw parts library.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Follow references (glTF buffers, OBJ `mtllib`) that are absolute, `file:` URLs, or
    /// lead out of the model's folder (see [`refs`](crate::mesh::load::refs)). Default: false.
    pub allow_outside_refs: bool,
    /// Refuse a model of more triangles than this (polygons counted as their fans'
    /// triangles, zero-area ones too), as soon as its header or first pass shows the
    /// count: before welding, the edge table and the BVH take their memory. Default:
    /// none.
    pub max_triangles: Option<u64>,
    /// An LDraw parts library (the folder that holds `parts/` and `p/`): the subfiles an
    /// LDraw document does not hold itself are looked for there, and only there.
    /// Default: none.
    pub ldraw_library: Option<PathBuf>,
    /// Which way an LDraw model is turned (LDraw's own axes have −Y up). Default:
    /// [`LdrawUp::Y`], as the other formats come.
    pub ldraw_up: LdrawUp,
    /// Read the lines a model's authors drew (LDraw's type 2 edge lines) into
    /// [`Mesh::authored_lines`](crate::Mesh), for the `authored` kind and `inspect`'s
    /// coverage. Default: false (they cost memory and welding time).
    pub authored_lines: bool,
}

/// Where an LDraw model's up (LDraw's −Y) goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LdrawUp {
    /// +Y up: a half turn about X, `(x, y, z)` → `(x, −y, −z)`. The default.
    #[default]
    Y,
    /// +Z up (Blender's, CAD's): a quarter turn about X, `(x, y, z)` → `(x, z, −y)`.
    Z,
    /// The file's own axes, −Y up.
    Native,
}

impl LdrawUp {
    /// Point `p` of the file turned so.
    pub fn turn(self, p: glam::DVec3) -> glam::DVec3 {
        // (+ 0.0: no −0 coordinates.)
        match self {
            LdrawUp::Y => glam::DVec3::new(p.x, -p.y, -p.z) + 0.0,
            LdrawUp::Z => glam::DVec3::new(p.x, p.z, -p.y) + 0.0,
            LdrawUp::Native => p + 0.0,
        }
    }
}

impl LoadOptions {
    /// Refuses `count` triangles of the file `path` (`at_least`: a count from a header
    /// or a partial pass, which the file may exceed) if they are over the budget.
    pub(crate) fn check_triangles(&self, path: &Path, count: u64, at_least: bool) -> Result<()> {
        match self.max_triangles {
            Some(max) if count > max => Err(Error::TooManyTriangles {
                path: path.to_owned(),
                triangles: count,
                at_least,
                max,
            }),
            _ => Ok(()),
        }
    }
}
