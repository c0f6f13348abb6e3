//! The input formats besides OBJ, and telling them apart: STL (binary and ASCII, with
//! `stl_io`), PLY (ASCII and binary, faces of any size, with `ply-rs-bw`) and glTF 2.0
//! (`.gltf` and `.glb`, with `gltf`).

use std::path::Path;

use glam::{DMat4, DVec3};

use super::options::LoadOptions;
use super::refs::resolve_reference;
use super::soup::{Mesh, NO_MATERIAL};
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
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`).
    Gltf,
    /// LDraw: a model (`.ldr`), a multi-part document (`.mpd`) or a part (`.dat`).
    Ldraw,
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
            "ldr" | "mpd" | "dat" => Format::Ldraw,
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
        // glTF's JSON: an object whose first key is (nearly always) "asset".
        let start = String::from_utf8_lossy(&bytes[..bytes.len().min(256)]);
        let start = start.trim_start_matches('\u{feff}').trim_start();
        if start.starts_with('{') && start[1..].trim_start().starts_with("\"asset\"") {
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
        // LDraw: lines that start with a line type, a comment or meta command first.
        let first = t
            .trim_start_matches('\u{feff}')
            .split_whitespace()
            .take(2)
            .collect::<Vec<_>>();
        if matches!(first.as_slice(), ["0", _] | ["1" | "3" | "4", _]) {
            return Some(Format::Ldraw);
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
            Format::Ldraw => "an LDraw",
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
    parse_stl_with(path, bytes, &LoadOptions::default())
}

/// [`parse_stl`] under the budget of `options`: a binary STL's header gives its count
/// before its facets are read.
pub fn parse_stl_with(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<Mesh> {
    if !bytes.starts_with(b"solid") && bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
        options.check_triangles(path, count as u64, false)?;
    }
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
    parse_ply_with(path, bytes, &LoadOptions::default())
}

/// [`parse_ply`] under the budget of `options`: the header's face count (each face is at
/// least one triangle) is checked before the faces are read.
pub fn parse_ply_with(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<Mesh> {
    use ply_rs_bw::ply::Property;
    let invalid =
        |e: ply_rs_bw::parser::ParseError| parse_error(path, format!("not a valid PLY file: {e}"));
    let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
    let mut reader = ply_rs_bw::parser::Reader::new(std::io::BufReader::new(bytes));
    let header = parser.read_header(&mut reader).map_err(invalid)?;
    if let Some(faces) = header.elements.get("face") {
        options.check_triangles(path, faces.count as u64, true)?;
    }
    let mut ply = ply_rs_bw::ply::Ply::new();
    ply.payload = parser.read_payload(&mut reader, &header).map_err(invalid)?;
    ply.header = header;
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

/// Reads a glTF 2.0 file: `.gltf` (JSON, its buffers in files beside it or in `data:`
/// URIs) or `.glb` (binary, with its own buffer). The default scene's node hierarchy is
/// walked with each node's transform applied (mirroring transforms keep the winding
/// outward); every primitive of every mesh instance is an object, its material kept with
/// the base colour factor as its colour. Points and lines are left out.
pub fn parse_gltf(path: &Path, bytes: &[u8]) -> Result<Mesh> {
    parse_gltf_with(path, bytes, &LoadOptions::default())
}

/// [`parse_gltf`] under the rules of `options`: buffer files only beside the model (see
/// [`refs`](super::refs)), and the budget checked primitive by primitive, before each is
/// read.
pub fn parse_gltf_with(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<Mesh> {
    // The crate's accessor iterators assume data they have not checked in a few places
    // (index types, strides): a malformed file must be an error, not a crash.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        read_gltf(path, bytes, options)
    })) {
        Ok(result) => result,
        Err(_) => Err(parse_error(
            path,
            format!("{GLTF_PANIC}: please report this file"),
        )),
    }
}

/// What a glTF file that made the reader panic is told (the fuzz target asserts it
/// never happens).
pub const GLTF_PANIC: &str = "the glTF reader failed on this file (an internal error)";

/// [`parse_gltf`] without the guard: the file checked where the `gltf` crate trusts it,
/// its buffers read, then its default scene.
fn read_gltf(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<Mesh> {
    let invalid = |e: gltf::Error| parse_error(path, format!("not a valid glTF file: {e}"));
    check_glb_header(path, bytes)?;
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    let blob = raw.blob;
    let root = raw.document.into_json();
    check_position_accessors(path, &root)?;
    let doc = gltf::Document::from_json(root).map_err(invalid)?;
    let buffers = read_buffers(path, &doc, blob, options)?;
    check_views(path, &doc)?;
    check_accessors(path, &doc)?;
    read_scene(path, &doc, &buffers, options)
}

/// Refuses a GLB whose header is cut short: the crate subtracts the header's size from
/// the GLB's declared length unchecked.
fn check_glb_header(path: &Path, bytes: &[u8]) -> Result<()> {
    if bytes.starts_with(b"glTF")
        && (bytes.len() < 12 || u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) < 12)
    {
        return Err(parse_error(
            path,
            "not a valid glTF file: the GLB header is cut short".into(),
        ));
    }
    Ok(())
}

/// Refuses a POSITION attribute naming an accessor that does not exist: the crate's
/// validation indexes the accessors with it unchecked.
fn check_position_accessors(path: &Path, root: &gltf::json::Root) -> Result<()> {
    use gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for p in &mesh.primitives {
            let position = p
                .attributes
                .get(&Checked::Valid(gltf::json::mesh::Semantic::Positions));
            if position.is_some_and(|i| i.value() >= root.accessors.len()) {
                return Err(parse_error(
                    path,
                    format!("not a valid glTF file: mesh {m} names a POSITION accessor that does not exist"),
                ));
            }
        }
    }
    Ok(())
}

/// The buffers: the GLB's own (`blob`), data URIs, or files beside this one; each at
/// least as long as it declares.
fn read_buffers(
    path: &Path,
    doc: &gltf::Document,
    mut blob: Option<Vec<u8>>,
    options: &LoadOptions,
) -> Result<Vec<Vec<u8>>> {
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            // Only one buffer may be the GLB's own: take it rather than copy it.
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| parse_error(path, "the GLB has no binary chunk".into()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, b64) = uri.split_once(',').ok_or_else(|| {
                    parse_error(path, format!("buffer {} has a bad data URI", b.index()))
                })?;
                base64_decode(b64).ok_or_else(|| {
                    parse_error(path, format!("buffer {} is not valid base64", b.index()))
                })?
            }
            gltf::buffer::Source::Uri(uri) => {
                let decoded = percent_decode(uri);
                let file = resolve_reference(path, &decoded, options.allow_outside_refs).map_err(
                    |refused| {
                        parse_error(
                            path,
                            format!(
                                "its buffer {} refers to {uri:?}, which {}: refused ({})",
                                b.index(),
                                refused.reason(),
                                refused.remedy()
                            ),
                        )
                    },
                )?;
                std::fs::read(&file).map_err(|e| {
                    parse_error(
                        path,
                        format!("cannot read its buffer {}: {e}", file.display()),
                    )
                })?
            }
        };
        if data.len() < b.length() {
            return Err(parse_error(
                path,
                format!(
                    "buffer {} has {} bytes, but declares {}",
                    b.index(),
                    data.len(),
                    b.length()
                ),
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Refuses a buffer view that runs past its buffer.
fn check_views(path: &Path, doc: &gltf::Document) -> Result<()> {
    for v in doc.views() {
        let end = v.offset().checked_add(v.length());
        if end.is_none_or(|end| end > v.buffer().length()) {
            return Err(parse_error(
                path,
                format!("buffer view {} runs past its buffer", v.index()),
            ));
        }
    }
    Ok(())
}

/// Refuses an accessor the crate's readers would read out of bounds: sparse, without a
/// buffer view, with overlapping elements, or running past its view.
fn check_accessors(path: &Path, doc: &gltf::Document) -> Result<()> {
    for a in doc.accessors() {
        // An accessor without a view is zeros, as many as it says: a few bytes could ask
        // for gigabytes. Sparse ones are rare in meshes; both are refused.
        if a.sparse().is_some() {
            return Err(parse_error(
                path,
                format!("accessor {} is sparse, which is not supported", a.index()),
            ));
        }
        let Some(v) = a.view() else {
            return Err(parse_error(
                path,
                format!("accessor {} has no buffer view", a.index()),
            ));
        };
        let elem = a.size();
        let stride = v.stride().unwrap_or(elem);
        if stride < elem {
            return Err(parse_error(
                path,
                format!(
                    "accessor {}'s elements overlap (stride {stride} < {elem})",
                    a.index()
                ),
            ));
        }
        let need = match a.count() {
            0 => Some(0),
            n => stride
                .checked_mul(n - 1)
                .and_then(|x| x.checked_add(a.offset()))
                .and_then(|x| x.checked_add(elem)),
        };
        if need.is_none_or(|need| need > v.length()) {
            return Err(parse_error(
                path,
                format!("accessor {} runs past its buffer view", a.index()),
            ));
        }
    }
    Ok(())
}

/// The materials, then every mesh instance of the scene's node hierarchy, depth first
/// in document order, each with its node's world transform.
fn read_scene(
    path: &Path,
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    options: &LoadOptions,
) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    for m in doc.materials() {
        let i = m.index().unwrap_or(0);
        mesh.materials.push(
            m.name()
                .map_or_else(|| format!("material{i}"), str::to_owned),
        );
        let [r, g, b, _] = m.pbr_metallic_roughness().base_color_factor();
        mesh.material_colors.push(Some([r, g, b]));
    }
    // Depth first in document order (the stack pops the last pushed).
    let mut stack: Vec<(gltf::Node, DMat4, usize)> = scene_roots(doc)
        .into_iter()
        .rev()
        .map(|n| (n, DMat4::IDENTITY, 0))
        .collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 256 {
            return Err(parse_error(
                path,
                "the node hierarchy is deeper than 256 (a cycle?)".into(),
            ));
        }
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        let children: Vec<gltf::Node> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world, depth + 1));
        }
        let Some(m) = node.mesh() else { continue };
        let name = m
            .name()
            .or(node.name())
            .map_or_else(|| format!("mesh{}", m.index()), str::to_owned);
        let instance = Instance {
            name,
            several: m.primitives().len() > 1,
            world,
            flip: world.determinant() < 0.0,
        };
        for (k, prim) in m.primitives().enumerate() {
            let so_far = (mesh.triangles.len() + mesh.degenerate_triangles) as u64;
            options.check_triangles(path, so_far + primitive_triangles(&prim), true)?;
            read_primitive(path, &instance, k, prim, buffers, &mut mesh)?;
        }
    }
    Ok(mesh)
}

/// The triangles primitive `prim` describes, from its accessors' counts (none for points
/// and lines).
fn primitive_triangles(prim: &gltf::Primitive) -> u64 {
    use gltf::mesh::Mode;
    let corners = match prim.indices() {
        Some(ix) => ix.count(),
        None => prim
            .get(&gltf::Semantic::Positions)
            .map_or(0, |a| a.count()),
    } as u64;
    match prim.mode() {
        Mode::Triangles => corners / 3,
        Mode::TriangleStrip | Mode::TriangleFan => corners.saturating_sub(2),
        _ => 0,
    }
}

/// The nodes to draw: the default scene's, else the first scene's, else every node
/// that is nobody's child.
fn scene_roots(doc: &gltf::Document) -> Vec<gltf::Node<'_>> {
    match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let children: std::collections::HashSet<usize> = doc
                .nodes()
                .flat_map(|n| n.children().map(|c| c.index()))
                .collect();
            doc.nodes()
                .filter(|n| !children.contains(&n.index()))
                .collect()
        }
    }
}

/// A mesh placed by a node.
struct Instance {
    /// The mesh's name, else its node's, else `mesh{index}`.
    name: String,
    /// Whether the mesh has more than one primitive (each object is then `name.k`).
    several: bool,
    /// The node's world transform.
    world: DMat4,
    /// Whether the transform mirrors, so that the winding must be reversed to stay
    /// outward.
    flip: bool,
}

/// Appends primitive `k` of `instance` to `mesh` as an object: its vertices
/// transformed, its triangles (of a list, a strip or a fan) with its material. Points
/// and lines, and primitives with nothing to draw, are left out.
fn read_primitive(
    path: &Path,
    instance: &Instance,
    k: usize,
    prim: gltf::Primitive,
    buffers: &[Vec<u8>],
    mesh: &mut Mesh,
) -> Result<()> {
    use gltf::mesh::Mode;
    let Instance {
        name,
        several,
        world,
        flip,
    } = instance;
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Ok(());
    }
    // The types the readers below assume.
    use gltf::accessor::{DataType, Dimensions};
    let positions_ok = prim
        .get(&gltf::Semantic::Positions)
        .is_some_and(|a| a.data_type() == DataType::F32 && a.dimensions() == Dimensions::Vec3);
    let indices_ok = prim.indices().is_none_or(|a| {
        matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
            && a.dimensions() == Dimensions::Scalar
    });
    // Nothing to draw (and the crate's readers assume at least one element).
    let empty = |a: Option<gltf::Accessor>| a.is_some_and(|a| a.count() == 0);
    if empty(prim.get(&gltf::Semantic::Positions)) || empty(prim.indices()) {
        return Ok(());
    }
    if !(positions_ok && indices_ok) {
        return Err(parse_error(
            path,
            format!("mesh {name} primitive {k}: positions must be float VEC3 and indices unsigned integers"),
        ));
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let Some(positions) = reader.read_positions() else {
        return Err(parse_error(
            path,
            format!("mesh {name} primitive {k} has no positions"),
        ));
    };
    let base = mesh.positions.len() as u32;
    let mut count = 0u32;
    for p in positions {
        let q = world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        if !q.is_finite() {
            return Err(parse_error(
                path,
                format!("mesh {name} has a non-finite vertex"),
            ));
        }
        mesh.positions.push(q);
        count += 1;
    }
    let indices: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..count).collect(),
    };
    if let Some(bad) = indices.iter().find(|&&i| i >= count) {
        return Err(parse_error(
            path,
            format!("mesh {name} refers to vertex {bad}, but has {count}"),
        ));
    }
    let object = mesh.objects.len() as u32;
    mesh.objects.push(if *several {
        format!("{name}.{k}")
    } else {
        name.clone()
    });
    let material = prim.material().index().map_or(NO_MATERIAL, |i| i as u32);
    for_each_triangle(mode, &indices, |t| {
        let t = if *flip { [t[0], t[2], t[1]] } else { t };
        mesh.push_triangle(t.map(|i| base + i), object, material);
    });
    Ok(())
}

/// Each triangle of `indices` read as `mode` (a list, a strip or a fan), in order, to
/// `push`.
fn for_each_triangle(mode: gltf::mesh::Mode, indices: &[u32], mut push: impl FnMut([u32; 3])) {
    use gltf::mesh::Mode;
    let n = indices.len();
    match mode {
        Mode::Triangles => {
            for t in indices.chunks_exact(3) {
                push([t[0], t[1], t[2]]);
            }
        }
        Mode::TriangleStrip => {
            for i in 2..n {
                if i % 2 == 0 {
                    push([indices[i - 2], indices[i - 1], indices[i]]);
                } else {
                    push([indices[i - 1], indices[i - 2], indices[i]]);
                }
            }
        }
        _ => {
            for i in 2..n {
                push([indices[0], indices[i - 1], indices[i]]);
            }
        }
    }
}

/// `%20` and friends in a relative URI.
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Standard base64 (padding optional, whitespace ignored); `None` for other bytes.
fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0);
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' | b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => return None,
        } as u32;
        acc = acc << 6 | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}
