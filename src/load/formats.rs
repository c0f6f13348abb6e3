//! The input formats besides OBJ, and telling them apart: STL (binary and ASCII, with
//! `stl_io`) and PLY (ASCII and binary, faces of any size, with `ply-rs-bw`).

use std::path::Path;

use glam::DVec3;

use super::{Mesh, NO_MATERIAL};
use crate::error::{Error, Result};

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// STL, binary or ASCII.
    Stl,
    /// PLY, ASCII or binary.
    Ply,
    /// glTF (not read yet; named in errors).
    Gltf,
}

impl Format {
    /// The format a file name says (`.obj`, `.stl`, `.ply`, `.gltf`/`.glb`).
    pub fn from_extension(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "obj" => Format::Obj,
            "stl" => Format::Stl,
            "ply" => Format::Ply,
            "gltf" | "glb" => Format::Gltf,
            _ => return None,
        })
    }

    /// What the bytes look like, where that is certain: a PLY header, a binary STL
    /// whose size matches its triangle count, an ASCII STL's `solid … facet`, glTF's
    /// binary magic. `None` for anything else (OBJ has no signature).
    pub fn sniff(bytes: &[u8]) -> Option<Format> {
        if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
            return Some(Format::Ply);
        }
        if bytes.starts_with(b"glTF") {
            return Some(Format::Gltf);
        }
        if bytes.len() >= 84 {
            let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
            if 84 + 50 * n == bytes.len() as u64 {
                return Some(Format::Stl);
            }
        }
        let head = &bytes[..bytes.len().min(512)];
        let text = String::from_utf8_lossy(head);
        let t = text.trim_start();
        if t.starts_with("solid") && t.contains("facet") {
            return Some(Format::Stl);
        }
        None
    }

    /// How errors name it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Obj => "an OBJ",
            Format::Stl => "an STL",
            Format::Ply => "a PLY",
            Format::Gltf => "a glTF",
        }
    }
}

fn parse_error(path: &Path, message: String) -> Error {
    Error::Parse {
        path: path.to_owned(),
        line: None,
        message,
    }
}

/// Reads an STL file (binary or ASCII). Every facet is a triangle of one object named
/// after the file; the vertices `stl_io` shares exactly are shared, welding does the rest.
pub fn parse_stl(path: &Path, bytes: &[u8]) -> Result<Mesh> {
    let mut cursor = std::io::Cursor::new(bytes);
    let stl = stl_io::read_stl(&mut cursor)
        .map_err(|e| parse_error(path, format!("not a valid STL file: {e}")))?;
    let positions: Vec<DVec3> = stl
        .vertices
        .iter()
        .map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
        .collect();
    if let Some(at) = positions.iter().position(|p| !p.is_finite()) {
        return Err(parse_error(
            path,
            format!("vertex {} has a non-finite coordinate", at + 1),
        ));
    }
    let mut mesh = Mesh {
        positions,
        objects: vec![object_name(path)],
        ..Mesh::default()
    };
    for f in &stl.faces {
        let t = f.vertices.map(|i| i as u32);
        mesh.push_triangle(t, 0, NO_MATERIAL);
    }
    Ok(mesh)
}

fn object_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".to_owned())
}

/// Reads a PLY file (ASCII or binary): the `vertex` element's `x`, `y`, `z` and the
/// `face` element's `vertex_indices` (or `vertex_index`) lists, polygons of any size
/// fanned into triangles.
pub fn parse_ply(path: &Path, bytes: &[u8]) -> Result<Mesh> {
    use ply_rs_bw::ply::Property;
    let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
    let mut cursor = std::io::Cursor::new(bytes);
    let ply = parser
        .read_ply(&mut cursor)
        .map_err(|e| parse_error(path, format!("not a valid PLY file: {e}")))?;
    let number = |p: Option<&Property>| -> Option<f64> {
        Some(match p? {
            Property::Char(v) => *v as f64,
            Property::UChar(v) => *v as f64,
            Property::Short(v) => *v as f64,
            Property::UShort(v) => *v as f64,
            Property::Int(v) => *v as f64,
            Property::UInt(v) => *v as f64,
            Property::Float(v) => *v as f64,
            Property::Double(v) => *v,
            _ => return None,
        })
    };
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| parse_error(path, "PLY file without a `vertex` element".into()))?;
    let mut positions = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let xyz = ["x", "y", "z"].map(|k| number(v.get(k)));
        let [Some(x), Some(y), Some(z)] = xyz else {
            return Err(parse_error(
                path,
                format!("PLY vertex {} has no numeric x, y and z", i + 1),
            ));
        };
        let p = DVec3::new(x, y, z);
        if !p.is_finite() {
            return Err(parse_error(
                path,
                format!("PLY vertex {} has a non-finite coordinate", i + 1),
            ));
        }
        positions.push(p);
    }
    let mut mesh = Mesh {
        objects: vec![object_name(path)],
        ..Mesh::default()
    };
    let n = positions.len();
    mesh.positions = positions;
    let faces = ply.payload.get("face").map(Vec::as_slice).unwrap_or(&[]);
    for (i, f) in faces.iter().enumerate() {
        let list = f.get("vertex_indices").or_else(|| f.get("vertex_index"));
        let indices: Option<Vec<i64>> = match list {
            Some(Property::ListChar(v)) => Some(v.iter().map(|&x| x as i64).collect()),
            Some(Property::ListUChar(v)) => Some(v.iter().map(|&x| x as i64).collect()),
            Some(Property::ListShort(v)) => Some(v.iter().map(|&x| x as i64).collect()),
            Some(Property::ListUShort(v)) => Some(v.iter().map(|&x| x as i64).collect()),
            Some(Property::ListInt(v)) => Some(v.iter().map(|&x| x as i64).collect()),
            Some(Property::ListUInt(v)) => Some(v.iter().map(|&x| x as i64).collect()),
            _ => None,
        };
        let Some(indices) = indices else {
            return Err(parse_error(
                path,
                format!("PLY face {} has no integer vertex_indices list", i + 1),
            ));
        };
        if let Some(bad) = indices.iter().find(|&&x| x < 0 || x as usize >= n) {
            return Err(parse_error(
                path,
                format!(
                    "PLY face {} refers to vertex {bad}, but there are {n} vertices",
                    i + 1
                ),
            ));
        }
        for k in 2..indices.len() {
            let t = [indices[0], indices[k - 1], indices[k]].map(|x| x as u32);
            mesh.push_triangle(t, 0, NO_MATERIAL);
        }
    }
    Ok(mesh)
}
