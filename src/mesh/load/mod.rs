//! Stage 1 — **load**: a mesh file's bytes in — Wavefront OBJ, STL, PLY, glTF or LDraw, told
//! apart by extension and content — and a [`Mesh`] of triangles out, for the weld stage.
//!
//! Every object and group of the file is kept; polygons are triangulated as fans; each
//! triangle remembers its object and material. Coordinates are read in `f64` so that CAD
//! exports far from the origin keep their precision until the weld stage centres them.
//! Zero-area triangles are dropped here and counted. The OBJ reader is here; the other
//! formats are in `formats` and `ldraw`, arrays a caller already holds ([`MeshArrays`]) in `arrays`,
//! and the [`Mesh`] they all fill in `soup`.

use std::path::Path;

use glam::DVec3;

use crate::error::{Error, Result};

mod arrays;
pub mod formats;
pub mod ldraw;
mod options;
pub mod refs;
mod soup;
pub use arrays::MeshArrays;
pub use formats::Format;
pub use options::{LdrawUp, LoadOptions};
pub(crate) use soup::area_below;
pub use soup::{Mesh, NO_MATERIAL};

/// Reads an OBJ file.
///
/// Errors name the file and, where it can be located, the line: unreadable file,
/// malformed numbers, face indices out of range, non-finite coordinates, and a file with
/// no triangles (or only zero-area ones).
///
/// The lines are parsed in parallel, in chunks of about a megabyte, with tobj's rules:
/// an object starts at `o` or `g`, or where `usemtl` changes the material, once the
/// current object has faces; each object's vertices are its own, in the order its faces
/// first use them; polygons are fans from their first corner. Points and `l` polylines
/// are not faces and are left out. MTL libraries are read with tobj.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let text = std::fs::read(path).map_err(|source| Error::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_obj(path, &text)
}

/// Reads a mesh file: OBJ, STL (binary or ASCII) or PLY (ASCII or binary), chosen by
/// the extension and checked against the content — an STL named `.obj` is an error that
/// says what the file looks like. A name without a known extension is read as what its
/// content looks like (OBJ when it has no signature).
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    load_mesh_with_progress(path, &Default::default())
}

/// [`load_mesh`], adding to `progress` the bytes parsed so far (for a progress bar: the
/// total is the file's size; OBJ files count as they are parsed, the others at the end).
pub fn load_mesh_with_progress(
    path: &Path,
    progress: &std::sync::atomic::AtomicU64,
) -> Result<Mesh> {
    load_mesh_with(path, &LoadOptions::default(), progress)
}

/// [`load_mesh_with_progress`] under the rules of `options`.
pub fn load_mesh_with(
    path: &Path,
    options: &LoadOptions,
    progress: &std::sync::atomic::AtomicU64,
) -> Result<Mesh> {
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_mesh_with(path, &bytes, options, progress)
}

/// Parses the bytes of a mesh file named `path` (see [`load_mesh`]); the files it refers
/// to are looked for beside `path`.
pub fn parse_mesh(path: &Path, bytes: &[u8]) -> Result<Mesh> {
    parse_mesh_with(path, bytes, &LoadOptions::default(), &Default::default())
}

/// [`parse_mesh`] under the rules of `options`, adding to `progress` the bytes parsed.
pub fn parse_mesh_with(
    path: &Path,
    bytes: &[u8],
    options: &LoadOptions,
    progress: &std::sync::atomic::AtomicU64,
) -> Result<Mesh> {
    use formats::Format;
    let named = Format::from_extension(path);
    let looks = Format::sniff(bytes);
    let format = match (named, looks) {
        (Some(n), Some(l)) if n != l => {
            return Err(Error::Parse {
                path: path.to_owned(),
                line: None,
                message: format!(
                    "named {} file, but it looks like {} file",
                    n.name(),
                    l.name()
                ),
            })
        }
        (Some(n), _) => n,
        (None, Some(l)) => l,
        (None, None) => Format::Obj,
    };
    let mesh = match format {
        Format::Obj => return parse_obj_with(path, bytes, options, progress),
        Format::Stl => formats::parse_stl_with(path, bytes, options)?,
        Format::Ply => formats::parse_ply_with(path, bytes, options)?,
        Format::Gltf => formats::parse_gltf_with(path, bytes, options)?,
        Format::Ldraw => ldraw::parse_ldraw_with(path, bytes, options)?,
    };
    progress.fetch_add(bytes.len() as u64, std::sync::atomic::Ordering::Relaxed);
    let triangles = (mesh.triangles.len() + mesh.degenerate_triangles) as u64;
    options.check_triangles(path, triangles, false)?;
    non_empty(path, mesh)
}

/// Parses the bytes of an OBJ file (`path` names it in errors and locates its MTL files).
pub fn parse_obj(path: &Path, text: &[u8]) -> Result<Mesh> {
    parse_obj_with_progress(path, text, &Default::default())
}

/// [`parse_obj`], adding to `progress` the bytes parsed so far.
pub fn parse_obj_with_progress(
    path: &Path,
    text: &[u8],
    progress: &std::sync::atomic::AtomicU64,
) -> Result<Mesh> {
    parse_obj_with(path, text, &LoadOptions::default(), progress)
}

/// [`parse_obj_with_progress`] under the rules of `options`: its `mtllib` files only
/// beside it (a refused one is a warning, as a missing one is), its triangles counted
/// after the first pass over its lines, before its objects are assembled.
pub fn parse_obj_with(
    path: &Path,
    text: &[u8],
    options: &LoadOptions,
    progress: &std::sync::atomic::AtomicU64,
) -> Result<Mesh> {
    use rayon::prelude::*;
    let bad = |err: tobj::LoadError| locate_error(path, text, err);
    if std::str::from_utf8(text).is_err() {
        return Err(bad(tobj::LoadError::ReadError));
    }
    // Chunks of whole lines.
    let target = (text.len() / (1 << 20)).clamp(1, 1024);
    let mut bounds = vec![0];
    for k in 1..target {
        let at = (text.len() * k / target).max(*bounds.last().unwrap());
        match text[at..].iter().position(|&b| b == b'\n') {
            Some(nl) => bounds.push(at + nl + 1),
            None => break,
        }
    }
    bounds.push(text.len());
    bounds.dedup();
    let chunks: Vec<&[u8]> = bounds.windows(2).map(|w| &text[w[0]..w[1]]).collect();
    // Vertices before each chunk, for relative indices and bounds.
    let counts: Vec<usize> = chunks.par_iter().map(|c| count_vertices(c)).collect();
    let mut first = Vec::with_capacity(chunks.len());
    let mut total = 0;
    for c in &counts {
        first.push(total);
        total += c;
    }
    let parsed: Vec<Chunk> = chunks
        .par_iter()
        .zip(&first)
        .map(|(c, &first)| {
            let chunk = Chunk::parse(c, first, total);
            progress.fetch_add(c.len() as u64, std::sync::atomic::Ordering::Relaxed);
            chunk
        })
        .collect();
    if let Some(e) = parsed.iter().find_map(|c| c.bad) {
        return Err(bad(e));
    }
    let triangles: u64 = parsed
        .iter()
        .flat_map(|c| &c.faces)
        .map(|&n| (n as u64).saturating_sub(2))
        .sum();
    options.check_triangles(path, triangles, false)?;
    let positions: Vec<DVec3> = parsed.iter().flat_map(|c| &c.positions).copied().collect();

    // Objects, materials and each object's own vertices, in file order.
    let mut objects = Objects {
        mesh: Mesh::default(),
        model: path.to_owned(),
        allow_outside_refs: options.allow_outside_refs,
        name: "unnamed_object".to_owned(),
        material: None,
        faces: 0,
        materials: Vec::new(),
        material_colors: Vec::new(),
        material_ids: Default::default(),
    };
    // Per file vertex: the object (+ 1) that last took it, and its index there.
    let mut taken = vec![0u32; positions.len()];
    let mut local = vec![0u32; positions.len()];
    for chunk in &parsed {
        let mut events = chunk.events.iter().peekable();
        let mut corner = 0;
        for (f, &n) in chunk.faces.iter().enumerate() {
            while let Some((_, event)) = events.next_if(|(at, _)| *at <= f) {
                objects.event(event);
            }
            let face = &chunk.corners[corner..corner + n as usize];
            corner += n as usize;
            let object = objects.mesh.objects.len() as u32;
            let material = objects.material_id();
            let mesh = &mut objects.mesh;
            let mut ids = [0u32; 3];
            for (k, &v) in face.iter().enumerate() {
                let v = v as usize;
                if taken[v] != object + 1 {
                    taken[v] = object + 1;
                    local[v] = mesh.positions.len() as u32;
                    if !positions[v].is_finite() {
                        return Err(non_finite_error(path, text));
                    }
                    mesh.positions.push(positions[v]);
                }
                // A fan: (0, k − 1, k).
                if k < 2 {
                    ids[k] = local[v];
                } else {
                    ids[2] = local[v];
                    mesh.push_triangle(ids, object, material);
                    ids[1] = ids[2];
                }
            }
            objects.faces += 1;
        }
        for (_, event) in events {
            objects.event(event);
        }
    }
    let Objects {
        mut mesh,
        name,
        materials,
        material_colors,
        ..
    } = objects;
    // The last object always counts, as in tobj.
    mesh.objects.push(name);
    mesh.materials = materials;
    mesh.material_colors = material_colors;
    non_empty(path, mesh)
}

/// The extents (bounding-box diagonals) linework draws: its geometry is `f32` once
/// centred, and products of coordinates (cross products, squared lengths) must stay far
/// inside `f32`'s range.
pub const EXTENT_RANGE: (f64, f64) = (1e-12, 1e15);

/// Why a model whose bounding-box diagonal is `diagonal` cannot be drawn, if it is
/// outside [`EXTENT_RANGE`] (a single point, diagonal 0, is the empty mesh's business).
pub(crate) fn extent_problem(diagonal: f64) -> Option<String> {
    let (min, max) = EXTENT_RANGE;
    (!diagonal.is_finite() || diagonal > max || (diagonal < min && diagonal > 0.0)).then(|| {
        format!(
            "the model spans {diagonal:e} units, outside the {min:e} to {max:e} that linework's single-precision geometry resolves: rescale it"
        )
    })
}

/// `mesh`, or the error that it has no triangle to draw, or that its extent is outside
/// [`EXTENT_RANGE`].
fn non_empty(path: &Path, mesh: Mesh) -> Result<Mesh> {
    if let Some(message) = mesh
        .bounds()
        .and_then(|(lo, hi)| extent_problem((hi - lo).length()))
    {
        return Err(Error::Parse {
            path: path.to_owned(),
            line: None,
            message,
        });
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

/// The object and material state while the chunks' faces and events are replayed in
/// file order. `mesh.objects` holds the objects closed so far.
struct Objects {
    mesh: Mesh,
    /// The OBJ file (its `mtllib` files are resolved beside it).
    model: std::path::PathBuf,
    allow_outside_refs: bool,
    name: String,
    material: Option<usize>,
    /// Faces of the current object so far.
    faces: usize,
    materials: Vec<String>,
    material_colors: Vec<Option<[f32; 3]>>,
    material_ids: std::collections::HashMap<String, usize>,
}

impl Objects {
    fn event(&mut self, event: &Event) {
        match event {
            Event::Name(name) => {
                self.close_if_used();
                self.name.clone_from(name);
            }
            Event::UseMtl(m) => {
                let new = self.material_ids.get(m).copied();
                if new != self.material {
                    self.close_if_used();
                }
                self.material = new;
            }
            Event::MtlLib(lib) => self.material_library(lib),
        }
    }

    /// Reads the materials of `mtllib lib`. A library that is missing, unreadable or
    /// refused (see [`refs`]) means no materials, not an error: a warning says so.
    fn material_library(&mut self, lib: &str) {
        let file = match refs::resolve_reference(&self.model, lib, self.allow_outside_refs) {
            Ok(file) => file,
            Err(refused) => {
                self.mesh.warnings.push(format!(
                    "{}: its material library {lib:?} {}; its materials are left out ({})",
                    self.model.display(),
                    refused.reason(),
                    refused.remedy()
                ));
                return;
            }
        };
        match tobj::load_mtl(&file) {
            Ok((mats, _)) => {
                for m in mats {
                    self.material_ids
                        .insert(m.name.clone(), self.materials.len());
                    self.materials.push(m.name);
                    self.material_colors
                        .push(m.diffuse.map(|c| c.map(|x| x as f32)));
                }
            }
            Err(e) => self.mesh.warnings.push(format!(
                "{}: cannot read the material library ({}); its materials are left out",
                file.display(),
                match e {
                    tobj::LoadError::OpenFileFailed => "no such file".to_owned(),
                    e => e.to_string(),
                }
            )),
        }
    }

    /// Ends the current object if it has faces (a name or material change alone does
    /// not make a new object).
    fn close_if_used(&mut self) {
        if self.faces > 0 {
            self.mesh.objects.push(self.name.clone());
            self.faces = 0;
        }
    }

    fn material_id(&self) -> u32 {
        match self.material {
            Some(id) if id < self.materials.len() => id as u32,
            _ => NO_MATERIAL,
        }
    }
}

/// Lines whose first word is `v`.
fn count_vertices(text: &[u8]) -> usize {
    text.split(|&b| b == b'\n')
        .filter(|line| {
            let line = line.trim_ascii_start();
            line.first() == Some(&b'v') && line.get(1).is_some_and(|b| b.is_ascii_whitespace())
        })
        .count()
}

/// Whether the next `n` words are numbers.
fn floats(words: std::str::SplitWhitespace, n: usize) -> bool {
    words.take(n).filter(|w| w.parse::<f64>().is_ok()).count() == n
}

/// An `o`/`g`, `usemtl` or `mtllib` line.
enum Event {
    Name(String),
    UseMtl(String),
    MtlLib(String),
}

/// The lines of one chunk.
#[derive(Default)]
struct Chunk {
    positions: Vec<DVec3>,
    /// File vertex index (from 0) of every corner of every face, face after face.
    corners: Vec<u32>,
    /// Corners per face (three or more).
    faces: Vec<u32>,
    /// Events, each with the number of this chunk's faces before it.
    events: Vec<(usize, Event)>,
    /// The first thing tobj would reject (found again, with its line, by
    /// `find_bad_line`).
    bad: Option<tobj::LoadError>,
}

impl Chunk {
    /// Parses `text`, whose first vertex is the file's `first`-th of `total`.
    fn parse(text: &[u8], first: usize, total: usize) -> Chunk {
        let mut c = Chunk::default();
        // The whole file is UTF-8 and chunks end at line ends.
        let text = std::str::from_utf8(text).unwrap_or_default();
        for line in text.split('\n') {
            if let Err(e) = c.line(line, first, total) {
                c.bad = Some(e);
                break;
            }
        }
        c
    }

    fn line(
        &mut self,
        line: &str,
        first: usize,
        total: usize,
    ) -> std::result::Result<(), tobj::LoadError> {
        use tobj::LoadError as E;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut xyz = [0.0; 3];
                for x in &mut xyz {
                    *x = words
                        .next()
                        .and_then(|w| w.parse().ok())
                        .ok_or(E::PositionParseError)?;
                }
                let mut p = DVec3::from(xyz);
                match (words.next(), words.next(), words.next(), words.next()) {
                    (None, ..) => {}
                    (Some(w), None, ..) => {
                        let w: f64 = w.parse().map_err(|_| E::PositionParseError)?;
                        if w == 0.0 {
                            return Err(E::ScalingByZeroError);
                        }
                        p /= w;
                    }
                    (Some(_), Some(_), Some(_), None) => {} // a vertex colour
                    _ => return Err(E::ColorParseError),
                }
                self.positions.push(p);
            }
            Some("vt") if !floats(words.clone(), 2) => return Err(E::TexcoordParseError),
            Some("vn") if !floats(words.clone(), 3) => return Err(E::NormalParseError),
            Some("f") => {
                let start = self.corners.len();
                let seen = first + self.positions.len();
                for w in words {
                    let mut parts = w.split('/');
                    let v = parts.next().unwrap_or_default();
                    let v: isize = v.parse().map_err(|_| E::FaceParseError)?;
                    let v = if v < 0 { seen as isize + v } else { v - 1 };
                    if v < 0 || v as usize >= total {
                        return Err(E::FaceVertexOutOfBounds);
                    }
                    for (k, part) in parts.enumerate() {
                        if k >= 2 || (!part.is_empty() && part.parse::<isize>().is_err()) {
                            return Err(E::FaceParseError);
                        }
                    }
                    self.corners.push(v as u32);
                }
                match self.corners.len() - start {
                    n if n >= 3 => self.faces.push(n as u32),
                    // Points and lines are not faces.
                    _ => self.corners.truncate(start),
                }
            }
            Some("o") | Some("g") => {
                let rest = line.trim_start();
                let name = rest[1..].trim();
                let name = if name.is_empty() {
                    "unnamed_object"
                } else {
                    name
                };
                self.events
                    .push((self.faces.len(), Event::Name(name.to_owned())));
            }
            Some("mtllib") => {
                let lib = line.split_once(' ').unwrap_or_default().1.trim();
                self.events
                    .push((self.faces.len(), Event::MtlLib(lib.to_owned())));
            }
            Some("usemtl") => {
                let m = line.split_once(' ').unwrap_or_default().1.trim();
                if m.is_empty() {
                    return Err(E::MaterialParseError);
                }
                self.events
                    .push((self.faces.len(), Event::UseMtl(m.to_owned())));
            }
            _ => {}
        }
        Ok(())
    }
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
    fn progress_counts_every_byte() {
        let text: String = (0..50_000)
            .map(|i| format!("v {i} 0 0\nv {i} 1 0\nv {i} 0 1\nf -3 -2 -1\n"))
            .collect();
        let progress = Default::default();
        let mesh = parse_obj_with_progress(Path::new("p.obj"), text.as_bytes(), &progress).unwrap();
        assert_eq!(mesh.triangles.len(), 50_000);
        assert_eq!(progress.into_inner(), text.len() as u64);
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
    fn relative_indices_w_fans_and_crlf() {
        let m = load_str(
            "v 0 0 0\r\nv 2 0 0 2\r\nv 1 1 0\r\nv 0 1 0\r\nv -1 0.5 0\r\n\
             f -5 -4 -3 -2 -1\r\nl 1 2 3\r\nf 1/1 2//3 3/4/5\r\n",
        )
        .unwrap();
        // The pentagon as a fan from its first corner, then the triangle; `l` is a line.
        assert_eq!(
            m.triangles,
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 1, 2]]
        );
        assert_eq!(m.positions[1], DVec3::new(1.0, 0.0, 0.0), "divided by w");
        assert_eq!(m.objects, vec!["unnamed_object"]);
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
