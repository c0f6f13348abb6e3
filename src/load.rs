//! Stage 1 — **load**: read a Wavefront OBJ into a [`Mesh`] of triangles.
//!
//! Every object and group of the file is kept; polygons are triangulated as fans; each
//! triangle remembers its object and material. Coordinates are read in `f64` so that CAD
//! exports far from the origin keep their precision until the weld stage centres them.
//! Zero-area triangles are dropped here and counted.

use std::path::Path;

use glam::DVec3;

use crate::error::{Error, Result};

/// Sentinel for "no material" in [`Mesh::triangle_materials`].
pub const NO_MATERIAL: u32 = u32::MAX;

/// A triangle soup as stored in the file: vertices are not shared between objects.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions in the file's own coordinates.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`, in the file's winding.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: index into `objects`.
    pub triangle_objects: Vec<u32>,
    /// Per triangle: index into `materials`, or [`NO_MATERIAL`].
    pub triangle_materials: Vec<u32>,
    /// Object / group names, in file order (a name may repeat when an object is split
    /// by `usemtl`).
    pub objects: Vec<String>,
    /// Material names from the MTL library, when it could be read.
    pub materials: Vec<String>,
    /// Zero-area triangles that were dropped while loading.
    pub degenerate_triangles: usize,
}

impl Mesh {
    /// Builds a mesh from positions and triangles (one object, no materials), dropping
    /// zero-area triangles. Handy for tests and generated geometry.
    pub fn from_triangles(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        let mut mesh = Mesh {
            positions,
            objects: vec!["mesh".to_owned()],
            ..Mesh::default()
        };
        for t in triangles {
            mesh.push_triangle(t, 0, NO_MATERIAL);
        }
        mesh
    }

    /// Appends one triangle unless it has zero area (then it is counted as degenerate).
    pub fn push_triangle(&mut self, t: [u32; 3], object: u32, material: u32) {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || is_degenerate(a, b, c) {
            self.degenerate_triangles += 1;
            return;
        }
        self.triangles.push(t);
        self.triangle_objects.push(object);
        self.triangle_materials.push(material);
    }

    /// Axis-aligned bounds of the vertices that triangles use, or `None` for no triangles.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut it = self.triangles.iter().flatten();
        let first = self.positions[*it.next()? as usize];
        let (mut lo, mut hi) = (first, first);
        for &i in it {
            let p = self.positions[i as usize];
            lo = lo.min(p);
            hi = hi.max(p);
        }
        Some((lo, hi))
    }
}

/// A triangle whose area is zero in `f64` (relative to its edge lengths).
pub(crate) fn is_degenerate(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let (e1, e2) = (b - a, c - a);
    let scale = e1.length_squared().max(e2.length_squared());
    e1.cross(e2).length_squared() <= scale * scale * 1e-24
}

/// Reads an OBJ file.
///
/// Errors name the file and, where it can be located, the line: unreadable file,
/// malformed numbers, face indices out of range, non-finite coordinates, and a file with
/// no triangles (or only zero-area ones).
pub fn load_obj(path: &Path) -> Result<Mesh> {
    // Read the bytes ourselves so that an unreadable file is an I/O error with its cause
    // (tobj only says "open failed").
    let text = std::fs::read(path).map_err(|source| Error::Read {
        path: path.to_owned(),
        source,
    })?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let dir = path.parent().map(Path::to_owned).unwrap_or_default();
    let parsed = tobj::load_obj_buf(&mut text.as_slice(), &options, |mtl| {
        tobj::load_mtl(dir.join(mtl))
    });
    let (models, materials) = match parsed {
        Ok(ok) => ok,
        Err(err) => return Err(locate_error(path, &text, err)),
    };
    let materials: Vec<String> = materials
        .map(|m| m.into_iter().map(|m| m.name).collect())
        .unwrap_or_default();

    let mut mesh = Mesh {
        materials,
        ..Mesh::default()
    };
    for (object, model) in models.iter().enumerate() {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        for p in m.positions.chunks_exact(3) {
            let p = DVec3::new(p[0], p[1], p[2]);
            if !p.is_finite() {
                return Err(non_finite_error(path, &text));
            }
            mesh.positions.push(p);
        }
        mesh.objects.push(model.name.clone());
        let material = match m.material_id {
            Some(id) if id < mesh.materials.len() => id as u32,
            _ => NO_MATERIAL,
        };
        for t in m.indices.chunks_exact(3) {
            mesh.push_triangle(
                [base + t[0], base + t[1], base + t[2]],
                object as u32,
                material,
            );
        }
    }
    if mesh.triangles.is_empty() {
        let message = if mesh.degenerate_triangles > 0 {
            format!("all {} faces have zero area", mesh.degenerate_triangles)
        } else {
            "the file has no faces".to_owned()
        };
        return Err(Error::Empty {
            path: path.to_owned(),
            message,
        });
    }
    Ok(mesh)
}

/// tobj reports what went wrong but not where: find the first offending line ourselves.
fn locate_error(path: &Path, text: &[u8], err: tobj::LoadError) -> Error {
    use tobj::LoadError as E;
    let what = match err {
        E::PositionParseError | E::ScalingByZeroError | E::ColorParseError => "bad vertex",
        E::NormalParseError => "bad normal",
        E::TexcoordParseError => "bad texture coordinate",
        E::FaceParseError
        | E::FaceVertexOutOfBounds
        | E::FaceTexCoordOutOfBounds
        | E::FaceNormalOutOfBounds
        | E::FaceColorOutOfBounds
        | E::InvalidPolygon => "bad face",
        E::MaterialParseError => "bad usemtl",
        E::ReadError | E::UnrecognizedCharacter => "not a text OBJ file",
        _ => "malformed OBJ",
    };
    let (line, detail) = match find_bad_line(text) {
        Some((line, detail)) => (Some(line), detail),
        None => (None, format!("{what} ({err})")),
    };
    Error::Parse {
        path: path.to_owned(),
        line,
        message: detail,
    }
}

fn non_finite_error(path: &Path, text: &[u8]) -> Error {
    let line = String::from_utf8_lossy(text)
        .lines()
        .position(|l| {
            let mut w = l.split_whitespace();
            w.next() == Some("v")
                && w.take(3)
                    .any(|x| x.parse::<f64>().map(|v| !v.is_finite()).unwrap_or(false))
        })
        .map(|i| i + 1);
    Error::Parse {
        path: path.to_owned(),
        line,
        message: "vertex has a non-finite coordinate".to_owned(),
    }
}

/// Scans the text with the same rules tobj applies and returns the first line that
/// breaks one, with a description. Only runs after tobj has failed.
fn find_bad_line(text: &[u8]) -> Option<(usize, String)> {
    let text = match std::str::from_utf8(text) {
        Ok(t) => t,
        Err(e) => {
            let line = text[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            return Some((line, "not UTF-8 text (is this a binary file?)".to_owned()));
        }
    };
    let (mut nv, mut nvt, mut nvn) = (0isize, 0isize, 0isize);
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let head = words.next();
        let rest: Vec<&str> = words.collect();
        let floats_ok =
            |n: usize| rest.len() >= n && rest[..n].iter().all(|w| w.parse::<f64>().is_ok());
        match head {
            Some("v") => {
                if !floats_ok(3) || !(rest.len() == 3 || rest.len() == 4 || rest.len() == 6) {
                    return Some((i + 1, format!("bad vertex line `{}`", line.trim())));
                }
                if rest.len() == 4 && rest[3].parse::<f64>().ok() == Some(0.0) {
                    return Some((i + 1, "vertex has w = 0".to_owned()));
                }
                nv += 1;
            }
            Some("vt") => {
                if !floats_ok(2) {
                    return Some((i + 1, format!("bad texture coordinate `{}`", line.trim())));
                }
                nvt += 1;
            }
            Some("vn") => {
                if !floats_ok(3) {
                    return Some((i + 1, format!("bad normal `{}`", line.trim())));
                }
                nvn += 1;
            }
            Some("f") => {
                for w in &rest {
                    for (k, part) in w.split('/').enumerate() {
                        if part.is_empty() && k > 0 {
                            continue;
                        }
                        let count = [nv, nvt, nvn].get(k).copied();
                        let ok = match (part.parse::<isize>(), count) {
                            (Ok(x), Some(n)) if x > 0 => x <= n,
                            (Ok(x), Some(n)) if x < 0 => -x <= n,
                            _ => false,
                        };
                        if !ok {
                            let what = ["vertex", "texture coordinate", "normal"]
                                .get(k)
                                .unwrap_or(&"index");
                            return Some((
                                i + 1,
                                format!("face refers to a missing {what} (`{w}`)"),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_str(s: &str) -> Result<Mesh> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.obj");
        std::fs::write(&p, s).unwrap();
        load_obj(&p)
    }

    #[test]
    fn quads_are_triangulated_and_objects_kept() {
        let m =
            load_str("o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\no b\nf 1 2 3\n").unwrap();
        assert_eq!(m.triangles.len(), 3);
        assert_eq!(m.objects.len(), 2);
        assert_eq!(m.triangle_objects, vec![0, 0, 1]);
    }

    #[test]
    fn degenerate_triangles_are_counted() {
        let m = load_str("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n").unwrap();
        assert_eq!(m.triangles.len(), 1);
        assert_eq!(m.degenerate_triangles, 1);
    }

    #[test]
    fn errors_name_the_line() {
        let e = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(":4: face refers to a missing vertex (`9`)"),
            "{e}"
        );
        let e = load_str("v 0 0 0\nv 1 x 0\n").unwrap_err().to_string();
        assert!(e.contains(":2: bad vertex line"), "{e}");
        let e = load_str("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2: vertex has a non-finite coordinate"), "{e}");
        let e = load_str("# nothing\n").unwrap_err().to_string();
        assert!(e.contains("no triangles"), "{e}");
    }
}
