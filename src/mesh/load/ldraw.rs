//! LDraw models (`.ldr`, `.mpd`, `.dat`): in, the bytes of one document — its own lines
//! and, in a multi-part document, every `0 FILE` section (submodels, parts, primitives);
//! out, the [`Mesh`] of every face the main model expands to, one object per part (named
//! after the part file and the building step it comes in), one material per LDraw
//! colour, turned to +Y up (or as [`LoadOptions::ldraw_up`] says).
//!
//! Line types: 1 (a subfile, placed by its 4×3 transform, recursively), 3 and 4 (a
//! triangle, a quad as two triangles); 2 (an edge line the part's author drew) where
//! [`LoadOptions::authored_lines`] asks, into [`Mesh::authored_lines`]; 5 (conditional
//! lines) is left out. Meta commands: `0 FILE`/`0 NOFILE` (sections), `0 STEP`,
//! `0 !COLOUR` (the colour table: the document's, then the parts library's `LDConfig.ldr`,
//! then the standard colours built in) and `0 BFC`
//! (`CERTIFY CCW|CW`, `CCW`/`CW`, `INVERTNEXT`; a mirroring transform flips the
//! winding). Faces of BFC-certified files are written counter-clockwise and marked
//! [`Mesh::certified`], so that winding repair leaves them so; it sees to the rest.
//!
//! Subfiles are found inside the document, by name without regard to case or slashes,
//! as given and under `parts/`, `p/` and `models/`; then, where
//! [`LoadOptions::ldraw_library`] names one, in that parts library's `parts/`, `p/` and
//! `models/` folders (whatever the case of its folder and file names). A subfile found
//! nowhere is one warning naming it, and its lines are skipped. References form no cycle (an error
//! naming the files in it) and nest at most [`MAX_DEPTH`] deep; the triangles they
//! expand to are counted before any is made, against the triangle budget.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DMat3, DVec3};

use super::options::LoadOptions;
use super::soup::Mesh;
use crate::error::{Error, Result};

/// How deep references may nest (the official library nests under ten).
pub const MAX_DEPTH: usize = 64;
/// The most triangles a document may expand to without a budget of its own (twenty
/// times the largest model here; a few lines nested ten deep can ask for billions).
pub const MAX_EXPANDED: u64 = 20_000_000;
/// LDraw's "the colour of the part it is placed in".
const INHERIT: u32 = 16;
/// LDraw's "the edge colour of the part it is placed in".
const EDGE: u32 = 24;

/// One line that matters of a section.
enum Line {
    /// A subfile placed by `rot`, `offset` (file coordinates), in `colour`; `invert`:
    /// after `0 BFC INVERTNEXT`.
    Ref {
        colour: u32,
        rot: DMat3,
        offset: DVec3,
        name: String,
        invert: bool,
    },
    /// A triangle or quad in `colour`; `ccw`: its winding where the file is certified.
    Face {
        colour: u32,
        corners: Vec<DVec3>,
        ccw: Option<bool>,
    },
    /// An edge line's two ends (type 2).
    Edge { ends: [DVec3; 2] },
    /// `0 STEP`.
    Step,
}

/// A section: the main model or one `0 FILE`.
struct Section {
    name: String,
    lines: Vec<Line>,
    /// A part or primitive (not a model): everything below a reference to it is one object.
    is_part: bool,
}

/// The parsed document.
struct Document {
    sections: Vec<Section>,
    /// The main model: the lines before the first `0 FILE`, or the first `0 FILE`.
    main: usize,
    by_name: HashMap<String, usize>,
    colours: HashMap<u32, (String, [f32; 3])>,
    /// The colour codes the document's own `0 !COLOUR` lines define (a library's
    /// `LDConfig.ldr` does not override them).
    own_colours: std::collections::HashSet<u32>,
    /// Per colour code, its edge colour (`EDGE #RRGGBB`), where given.
    edges: HashMap<u32, [f32; 3]>,
    /// Keep the edge lines (type 2).
    authored: bool,
}

/// Reads an LDraw document (see the module's notes).
pub fn parse_ldraw_with(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<Mesh> {
    // (Older files may be Latin-1: their comments are all that could be non-ASCII.)
    let text = String::from_utf8_lossy(bytes);
    let mut doc = Document::parse(path, &text, options.authored_lines)?;
    let mut warnings = Vec::new();
    let links = doc.resolve(path, options.ldraw_library.as_deref(), &mut warnings)?;
    let total = doc.count_triangles(path, &links)?;
    options.check_triangles(path, total, false)?;
    if total > MAX_EXPANDED && options.max_triangles.is_none() {
        return Err(bad(
            path,
            None,
            format!("it expands to {total} triangles, over {MAX_EXPANDED} (--max-triangles allows more)"),
        ));
    }
    let mut out = Expansion {
        doc: &doc,
        links: &links,
        mesh: Mesh {
            warnings,
            ..Mesh::default()
        },
        materials: HashMap::new(),
        model_objects: HashMap::new(),
        step: 0,
        submodels: Vec::new(),
        up: options.ldraw_up,
        // Edge lines are no triangles: bounded by the triangles, so that a document of
        // nested edge lines alone cannot ask for billions.
        line_cap: 2 * total + 1024,
        lines_left_out: false,
    };
    out.model(doc.main, Placement::identity());
    Ok(out.mesh)
}

fn bad(path: &Path, line: Option<usize>, message: String) -> Error {
    Error::Parse {
        path: path.to_owned(),
        line,
        message,
    }
}

/// A subfile's name as the document is searched for it: lower case, `/` for `\`.
fn key(name: &str) -> String {
    name.trim().replace('\\', "/").to_ascii_lowercase()
}

impl Document {
    /// The sections of `text`: the lines before the first `0 FILE` (the main model, where
    /// it has any), then one per `0 FILE`.
    fn parse(path: &Path, text: &str, authored: bool) -> Result<Document> {
        let mut doc = Document {
            sections: Vec::new(),
            main: 0,
            by_name: HashMap::new(),
            colours: standard_colours(),
            own_colours: Default::default(),
            edges: HashMap::new(),
            authored,
        };
        doc.add_text(path, text, main_name(path))?;
        let drawn = |s: &Section| {
            s.lines
                .iter()
                .any(|l| matches!(l, Line::Face { .. } | Line::Ref { .. }))
        };
        if !drawn(&doc.sections[0]) && doc.sections.len() > 1 {
            doc.main = 1;
        }
        Ok(doc)
    }

    /// Adds the sections of `text` (the file `path`): one named `name` for its lines
    /// before any `0 FILE`, then one per `0 FILE`.
    fn add_text(&mut self, path: &Path, text: &str, name: String) -> Result<()> {
        self.add_section(name);
        let mut bfc = Bfc::default();
        for (k, raw) in text.lines().enumerate() {
            let n = k + 1;
            let fields: Vec<&str> = raw.split_whitespace().collect();
            let current = self.sections.len() - 1;
            match fields.first().copied() {
                Some("0") => match Meta::of(&fields[1..]) {
                    Meta::File(name) => {
                        self.add_section(name);
                        bfc = Bfc::default();
                    }
                    Meta::Step => self.sections[current].lines.push(Line::Step),
                    Meta::Part => self.sections[current].is_part = true,
                    Meta::Colour(code, name, rgb, edge) => {
                        self.colours.insert(code, (name, rgb));
                        self.own_colours.insert(code);
                        if let Some(e) = edge {
                            self.edges.insert(code, e);
                        }
                    }
                    Meta::Bfc(words) => bfc.apply(&words),
                    Meta::Other => {}
                },
                Some("1") => {
                    let line = parse_ref(path, n, &fields, bfc.invert_next)?;
                    bfc.invert_next = false;
                    self.sections[current].lines.push(line);
                }
                Some(kind @ ("3" | "4")) => {
                    let count = if kind == "3" { 3 } else { 4 };
                    let face = parse_face(path, n, &fields, count, bfc.ccw())?;
                    self.sections[current].lines.push(face);
                }
                Some("2") if self.authored => {
                    if let Line::Face { corners, .. } = parse_face(path, n, &fields, 2, None)? {
                        let ends = [corners[0], corners[1]];
                        self.sections[current].lines.push(Line::Edge { ends });
                    }
                }
                // Conditional lines, and whatever else: not faces.
                _ => {}
            }
        }
        Ok(())
    }

    fn add_section(&mut self, name: String) {
        self.by_name
            .entry(key(&name))
            .or_insert(self.sections.len());
        self.sections.push(Section {
            is_part: is_part_name(&name),
            name,
            lines: Vec::new(),
        });
    }

    /// The colours of the library's `LDConfig.ldr` (at its root, whatever its case), but
    /// for those the document defines itself; a warning where it cannot be read.
    fn add_library_colours(
        &mut self,
        library: &mut Library,
        path: &Path,
        warnings: &mut Vec<String>,
    ) {
        let root = library.root.clone();
        let Some(file) = library.child(&root, "ldconfig.ldr") else {
            return;
        };
        let text = match std::fs::read(&file) {
            Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
            Err(e) => {
                warnings.push(format!(
                    "{}: cannot read {}: {e}",
                    path.display(),
                    file.display()
                ));
                return;
            }
        };
        for line in text.lines() {
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.first() != Some(&"0") {
                continue;
            }
            if let Meta::Colour(code, name, rgb, edge) = Meta::of(&fields[1..]) {
                if !self.own_colours.contains(&code) {
                    self.colours.insert(code, (name, rgb));
                    if let Some(e) = edge {
                        self.edges.insert(code, e);
                    }
                }
            }
        }
    }

    /// Reads from `library` every subfile the sections name and the document lacks (and
    /// what those name in turn); then per section and line, the section a reference
    /// names. A warning for each name found nowhere, or unreadable.
    fn resolve(
        &mut self,
        path: &Path,
        library: Option<&Path>,
        warnings: &mut Vec<String>,
    ) -> Result<Vec<Vec<Option<usize>>>> {
        let mut library = library.map(Library::new);
        if let Some(lib) = library.as_mut() {
            self.add_library_colours(lib, path, warnings);
        }
        let mut missing: Vec<String> = Vec::new();
        let mut s = 0;
        while s < self.sections.len() {
            let names: Vec<String> = self.sections[s]
                .lines
                .iter()
                .filter_map(|l| match l {
                    Line::Ref { name, .. } => Some(name.clone()),
                    _ => None,
                })
                .collect();
            for name in names {
                if self.find(&name).is_some() || missing.contains(&name) {
                    continue;
                }
                match library.as_mut().and_then(|l| l.find(&name)) {
                    Some(file) => match std::fs::read(&file) {
                        Ok(bytes) => {
                            self.add_text(&file, &String::from_utf8_lossy(&bytes), name)?
                        }
                        Err(e) => {
                            warnings.push(format!(
                                "{}: cannot read {}: {e}",
                                path.display(),
                                file.display()
                            ));
                            missing.push(name);
                        }
                    },
                    None => missing.push(name),
                }
            }
            s += 1;
        }
        let where_ = if library.is_some() {
            "in the document or the library"
        } else {
            "in the document"
        };
        for name in &missing {
            warnings.push(format!(
                "{}: subfile {name} is not {where_}: its lines are left out",
                path.display()
            ));
        }
        Ok(self.links())
    }

    /// Per section and line: the section a reference names, where there is one.
    fn links(&self) -> Vec<Vec<Option<usize>>> {
        self.sections
            .iter()
            .map(|s| {
                s.lines
                    .iter()
                    .map(|l| match l {
                        Line::Ref { name, .. } => self.find(name),
                        _ => None,
                    })
                    .collect()
            })
            .collect()
    }

    fn find(&self, name: &str) -> Option<usize> {
        let k = key(name);
        ["", "parts/", "p/", "models/"]
            .iter()
            .find_map(|prefix| self.by_name.get(&format!("{prefix}{k}")).copied())
    }

    /// The triangles the main model expands to; an error for a reference cycle or
    /// nesting deeper than [`MAX_DEPTH`].
    fn count_triangles(&self, path: &Path, links: &[Vec<Option<usize>>]) -> Result<u64> {
        let mut memo: Vec<Option<u64>> = vec![None; self.sections.len()];
        let mut stack: Vec<usize> = Vec::new();
        self.count(path, links, self.main, &mut memo, &mut stack)
    }

    fn count(
        &self,
        path: &Path,
        links: &[Vec<Option<usize>>],
        s: usize,
        memo: &mut Vec<Option<u64>>,
        stack: &mut Vec<usize>,
    ) -> Result<u64> {
        if let Some(n) = memo[s] {
            return Ok(n);
        }
        if let Some(at) = stack.iter().position(|&x| x == s) {
            let names: Vec<&str> = stack[at..]
                .iter()
                .map(|&x| self.sections[x].name.as_str())
                .collect();
            return Err(bad(
                path,
                None,
                format!("a reference cycle: {} → {}", names.join(" → "), names[0]),
            ));
        }
        if stack.len() >= MAX_DEPTH {
            return Err(bad(
                path,
                None,
                format!(
                    "references nest more than {MAX_DEPTH} deep (at {})",
                    self.sections[s].name
                ),
            ));
        }
        stack.push(s);
        let mut n: u64 = 0;
        for (line, link) in self.sections[s].lines.iter().zip(&links[s]) {
            n = n.saturating_add(match (line, link) {
                (Line::Face { corners, .. }, _) => corners.len() as u64 - 2,
                (Line::Ref { .. }, Some(t)) => self.count(path, links, *t, memo, stack)?,
                _ => 0,
            });
        }
        stack.pop();
        memo[s] = Some(n);
        Ok(n)
    }
}

/// An LDraw parts library on disk: its files found by name whatever their case, under
/// `parts/`, `p/` and `models/`, each folder listed once.
struct Library {
    root: PathBuf,
    listings: HashMap<PathBuf, HashMap<String, PathBuf>>,
}

impl Library {
    fn new(root: &Path) -> Library {
        Library {
            root: root.to_owned(),
            listings: HashMap::new(),
        }
    }

    /// The file subfile `name` names in the library, if any. Only plain names are
    /// looked up: one with `..`, a root or a drive never leaves the library's folders.
    fn find(&mut self, name: &str) -> Option<PathBuf> {
        let rel = key(name);
        let parts: Vec<&str> = rel.split('/').collect();
        if parts
            .iter()
            .any(|c| c.is_empty() || *c == "." || *c == ".." || c.contains(':'))
        {
            return None;
        }
        for base in ["parts", "p", "models"] {
            let mut at = self.child(&self.root.clone(), base);
            for part in &parts {
                at = at.and_then(|dir| self.child(&dir, part));
            }
            if let Some(file) = at.filter(|f| f.is_file()) {
                return Some(file);
            }
        }
        None
    }

    /// The entry of folder `dir` whose name is `lower` whatever its case.
    fn child(&mut self, dir: &Path, lower: &str) -> Option<PathBuf> {
        let listing = self.listings.entry(dir.to_owned()).or_insert_with(|| {
            std::fs::read_dir(dir)
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| {
                    (
                        e.file_name().to_string_lossy().to_ascii_lowercase(),
                        e.path(),
                    )
                })
                .collect()
        });
        listing.get(lower).cloned()
    }
}

/// The main model's name: the file's.
fn main_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A part or primitive file, by its name (`.dat`), as opposed to a model.
fn is_part_name(name: &str) -> bool {
    key(name).ends_with(".dat")
}

/// The meta commands of type 0 lines that matter here.
enum Meta {
    File(String),
    Step,
    Part,
    /// A code, its name, its value and its edge colour (where given as `#RRGGBB`).
    Colour(u32, String, [f32; 3], Option<[f32; 3]>),
    Bfc(Vec<String>),
    Other,
}

impl Meta {
    fn of(words: &[&str]) -> Meta {
        match words.first().copied() {
            Some("FILE") => Meta::File(words[1..].join(" ")),
            Some("STEP") => Meta::Step,
            Some("!LDRAW_ORG") => match words.get(1) {
                Some(kind) if kind.contains("Part") || kind.contains("Primitive") => Meta::Part,
                _ => Meta::Other,
            },
            Some("!COLOUR") => colour_line(words).unwrap_or(Meta::Other),
            Some("BFC") => Meta::Bfc(words[1..].iter().map(|w| w.to_ascii_uppercase()).collect()),
            _ => Meta::Other,
        }
    }
}

/// `!COLOUR name CODE n VALUE #RRGGBB …`.
fn colour_line(words: &[&str]) -> Option<Meta> {
    let name = words.get(1)?.to_string();
    let at = |tag: &str| {
        words
            .iter()
            .position(|w| *w == tag)
            .and_then(|k| words.get(k + 1))
    };
    let code: u32 = at("CODE")?.parse().ok()?;
    let rgb = hex_rgb(at("VALUE")?.trim_start_matches('#'))?;
    let edge = at("EDGE")
        .filter(|e| e.starts_with('#'))
        .and_then(|e| hex_rgb(e.trim_start_matches('#')));
    Some(Meta::Colour(code, name, rgb, edge))
}

fn hex_rgb(hex: &str) -> Option<[f32; 3]> {
    let v = u32::from_str_radix(hex.get(hex.len().checked_sub(6)?..)?, 16).ok()?;
    Some([(v >> 16) & 255, (v >> 8) & 255, v & 255].map(|c| c as f32 / 255.0))
}

/// The BFC state of a section.
#[derive(Default)]
struct Bfc {
    certified: bool,
    /// The winding the next faces are written in: counter-clockwise unless `CW`.
    cw: bool,
    invert_next: bool,
}

impl Bfc {
    fn apply(&mut self, words: &[String]) {
        for w in words {
            match w.as_str() {
                "CERTIFY" => self.certified = true,
                "NOCERTIFY" => self.certified = false,
                "CW" => self.cw = true,
                "CCW" => self.cw = false,
                "INVERTNEXT" => self.invert_next = true,
                _ => {}
            }
        }
    }

    /// The winding of the next faces, where the section is certified.
    fn ccw(&self) -> Option<bool> {
        self.certified.then_some(!self.cw)
    }
}

fn numbers(path: &Path, line: usize, fields: &[&str]) -> Result<Vec<f64>> {
    fields
        .iter()
        .map(|f| match f.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(bad(
                path,
                Some(line),
                format!("`{f}` is not a finite number"),
            )),
        })
        .collect()
}

fn colour_code(path: &Path, line: usize, field: &str) -> Result<u32> {
    if let Some(hex) = field
        .strip_prefix("0x2")
        .or_else(|| field.strip_prefix("0X2"))
    {
        // A direct colour 0x2RRGGBB: kept as its own code above the table's.
        return u32::from_str_radix(hex, 16)
            .map(|v| 0x0200_0000 | v)
            .map_err(|_| bad(path, Some(line), format!("`{field}` is not a colour")));
    }
    field
        .parse()
        .map_err(|_| bad(path, Some(line), format!("`{field}` is not a colour")))
}

fn parse_ref(path: &Path, line: usize, fields: &[&str], invert: bool) -> Result<Line> {
    if fields.len() < 15 {
        return Err(bad(
            path,
            Some(line),
            "a type 1 line needs a colour, 12 numbers and a file".into(),
        ));
    }
    let colour = colour_code(path, line, fields[1])?;
    let v = numbers(path, line, &fields[2..14])?;
    let offset = DVec3::new(v[0], v[1], v[2]);
    // Rows a b c / d e f / g h i: x' = a·x + b·y + c·z + x0, …
    let rot = DMat3::from_cols(
        DVec3::new(v[3], v[6], v[9]),
        DVec3::new(v[4], v[7], v[10]),
        DVec3::new(v[5], v[8], v[11]),
    );
    Ok(Line::Ref {
        colour,
        rot,
        offset,
        name: fields[14..].join(" "),
        invert,
    })
}

fn parse_face(
    path: &Path,
    line: usize,
    fields: &[&str],
    count: usize,
    ccw: Option<bool>,
) -> Result<Line> {
    if fields.len() < 2 + 3 * count {
        return Err(bad(
            path,
            Some(line),
            format!(
                "a type {} line needs a colour and {} numbers",
                count,
                3 * count
            ),
        ));
    }
    let colour = colour_code(path, line, fields[1])?;
    let v = numbers(path, line, &fields[2..2 + 3 * count])?;
    let corners = v.chunks(3).map(|c| DVec3::new(c[0], c[1], c[2])).collect();
    Ok(Line::Face {
        colour,
        corners,
        ccw,
    })
}

/// Where a section is placed: its transform to the file's (model) coordinates, the
/// colour code 16 stands for, and whether its winding is inverted.
#[derive(Clone, Copy)]
struct Placement {
    rot: DMat3,
    offset: DVec3,
    colour: u32,
    invert: bool,
    /// The object the section's faces belong to, once inside a part.
    object: Option<u32>,
    /// The submodel placement (index into [`Expansion::submodels`]) the section is
    /// inside, where the main model placed one.
    sub: Option<usize>,
}

impl Placement {
    fn identity() -> Placement {
        Placement {
            rot: DMat3::IDENTITY,
            offset: DVec3::ZERO,
            colour: 7,
            invert: false,
            object: None,
            sub: None,
        }
    }
}

/// A submodel placed by the main model: its name, which placement of it this is (from
/// 1), the section, and its own step so far.
struct SubPlacement {
    name: String,
    number: usize,
    section: usize,
    step: u32,
}

/// The mesh being made from the document.
struct Expansion<'a> {
    doc: &'a Document,
    links: &'a [Vec<Option<usize>>],
    mesh: Mesh,
    materials: HashMap<u32, u32>,
    /// Per model section: the object of the faces written straight into it.
    model_objects: HashMap<usize, u32>,
    /// The main model's step so far.
    step: u32,
    /// The submodels the main model placed, in order.
    submodels: Vec<SubPlacement>,
    /// Where LDraw's up goes.
    up: super::options::LdrawUp,
    /// The most edge lines kept.
    line_cap: u64,
    /// Whether some were left out (and warned of).
    lines_left_out: bool,
}

impl Expansion<'_> {
    /// Section `s`'s faces and subfiles, placed by `at`.
    fn model(&mut self, s: usize, at: Placement) {
        let (doc, links) = (self.doc, self.links);
        for (line, link) in doc.sections[s].lines.iter().zip(&links[s]) {
            match line {
                Line::Step if s == doc.main => self.step += 1,
                Line::Step => {
                    if let Some(i) = at.sub.filter(|&i| self.submodels[i].section == s) {
                        self.submodels[i].step += 1;
                    }
                }
                Line::Edge { ends } => self.edge(&at, ends),
                Line::Face {
                    colour,
                    corners,
                    ccw,
                } => {
                    let object = match at.object {
                        Some(o) => o,
                        None => self.model_object(s),
                    };
                    self.face(&at, object, *colour, corners, *ccw);
                }
                Line::Ref {
                    colour,
                    rot,
                    offset,
                    invert,
                    name,
                } => {
                    let Some(t) = *link else { continue };
                    let object = match at.object {
                        Some(o) => Some(o),
                        None if doc.sections[t].is_part => Some(self.new_object(name, at.sub)),
                        None => None,
                    };
                    let sub = match at.sub {
                        None if s == doc.main && object.is_none() => Some(self.place_submodel(t)),
                        sub => sub,
                    };
                    let placed = Placement {
                        rot: at.rot * *rot,
                        offset: at.rot * *offset + at.offset,
                        colour: resolve_colour(*colour, at.colour),
                        invert: at.invert ^ *invert,
                        object,
                        sub,
                    };
                    self.model(t, placed);
                }
            }
        }
    }

    /// A new object for part `part`, named after it and the main model's step.
    /// Inside a submodel the main model placed, the name also gives that placement and
    /// the submodel's own step: `parts/3001.dat (step 4, leg.ldr#2 step 3)`.
    fn new_object(&mut self, part: &str, sub: Option<usize>) -> u32 {
        let name = match sub.map(|i| &self.submodels[i]) {
            Some(p) => format!(
                "{} (step {}, {}#{} step {})",
                key(part),
                self.step + 1,
                p.name,
                p.number,
                p.step + 1
            ),
            None => format!("{} (step {})", key(part), self.step + 1),
        };
        self.mesh.objects.push(name);
        self.mesh.objects.len() as u32 - 1
    }

    /// A new placement of submodel section `t` by the main model.
    fn place_submodel(&mut self, t: usize) -> usize {
        let name = key(&self.doc.sections[t].name);
        let number = 1 + self.submodels.iter().filter(|p| p.section == t).count();
        self.submodels.push(SubPlacement {
            name,
            number,
            section: t,
            step: 0,
        });
        self.submodels.len() - 1
    }

    /// The object of the faces written straight into model section `s`.
    fn model_object(&mut self, s: usize) -> u32 {
        if let Some(&o) = self.model_objects.get(&s) {
            return o;
        }
        let name = self.doc.sections[s].name.clone();
        self.mesh.objects.push(key(&name));
        let o = self.mesh.objects.len() as u32 - 1;
        self.model_objects.insert(s, o);
        o
    }

    /// One edge line, placed by `at` (at most twice as many as the document's triangles,
    /// and 1024; the rest are left out, with one warning).
    fn edge(&mut self, at: &Placement, ends: &[DVec3; 2]) {
        if self.mesh.authored_lines.len() as u64 >= self.line_cap {
            if !self.lines_left_out {
                self.lines_left_out = true;
                self.mesh.warnings.push(format!(
                    "{}: over {} edge lines (twice the triangles): the rest are left out",
                    self.doc.sections[self.doc.main].name, self.line_cap
                ));
            }
            return;
        }
        let base = self.mesh.positions.len() as u32;
        for &e in ends {
            self.mesh
                .positions
                .push(self.up.turn(at.rot * e + at.offset));
        }
        self.mesh.authored_lines.push([base, base + 1]);
    }

    /// One triangle or quad of `object`, placed by `at`, its winding made
    /// counter-clockwise where its file is certified.
    fn face(
        &mut self,
        at: &Placement,
        object: u32,
        colour: u32,
        corners: &[DVec3],
        ccw: Option<bool>,
    ) {
        let material = self.material(resolve_colour(colour, at.colour));
        // Mirrored placements and INVERTNEXT flip the winding of certified faces.
        let flip = match ccw {
            Some(ccw) => !ccw ^ at.invert ^ (at.rot.determinant() < 0.0),
            None => false,
        };
        let base = self.mesh.positions.len() as u32;
        for &c in corners {
            let p = at.rot * c + at.offset;
            // LDraw's −Y is up: turned as asked (a turn keeps the winding).
            self.mesh.positions.push(self.up.turn(p));
        }
        let fan = [[0, 1, 2], [0, 2, 3]];
        for tri in &fan[..corners.len() - 2] {
            let mut t = tri.map(|i| base + i);
            if flip {
                t.swap(1, 2);
            }
            self.mesh
                .push_certified_triangle(t, object, material, ccw.is_some());
        }
    }

    fn material(&mut self, code: u32) -> u32 {
        if let Some(&m) = self.materials.get(&code) {
            return m;
        }
        let (name, rgb) = match self.doc.colours.get(&code) {
            _ if code & EDGE_OF != 0 => {
                let parent = code & !EDGE_OF;
                let name = self
                    .doc
                    .colours
                    .get(&parent)
                    .map_or_else(|| format!("colour {parent}"), |(n, _)| n.clone());
                let rgb = self.doc.edges.get(&parent).copied().unwrap_or(DEFAULT_EDGE);
                (format!("{name} edge"), Some(rgb))
            }
            Some((name, rgb)) => (name.clone(), Some(*rgb)),
            None if code >= 0x0200_0000 => (
                format!("#{:06X}", code & 0xFF_FFFF),
                hex_rgb(&format!("{:06X}", code & 0xFF_FFFF)),
            ),
            None => (format!("colour {code}"), None),
        };
        let m = self.mesh.materials.len() as u32;
        self.mesh.materials.push(name);
        self.mesh.material_colors.push(rgb);
        self.materials.insert(code, m);
        m
    }
}

/// Marks a colour code as the edge colour of the code in its other bits (code 24 placed
/// in that colour); above LDraw's codes and its direct colours (`0x2RRGGBB`).
const EDGE_OF: u32 = 1 << 30;
/// The edge colour of a colour whose table gives none (LDraw's usual `#333333`).
const DEFAULT_EDGE: [f32; 3] = [0.2; 3];

/// A line's colour placed in a part of colour `parent`: 16 is the parent's, 24 its edge
/// colour.
fn resolve_colour(code: u32, parent: u32) -> u32 {
    match code {
        INHERIT => parent,
        EDGE if parent & EDGE_OF != 0 => parent,
        EDGE => parent | EDGE_OF,
        c => c,
    }
}

/// The standard solid colours, for documents that carry no colour table.
fn standard_colours() -> HashMap<u32, (String, [f32; 3])> {
    [
        (0, "Black", "05131D"),
        (1, "Blue", "0055BF"),
        (2, "Green", "257A3E"),
        (4, "Red", "C91A09"),
        (7, "Light_Grey", "9BA19D"),
        (8, "Dark_Grey", "6D6E5C"),
        (14, "Yellow", "F2CD37"),
        (15, "White", "FFFFFF"),
        (19, "Tan", "E4CD9E"),
        (25, "Orange", "FE8A18"),
        (28, "Dark_Tan", "958A73"),
        (70, "Reddish_Brown", "582A12"),
        (71, "Light_Bluish_Grey", "A0A5A9"),
        (72, "Dark_Bluish_Grey", "6C6E68"),
    ]
    .into_iter()
    .map(|(code, name, hex)| (code, (name.to_owned(), hex_rgb(hex).unwrap())))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh> {
        parse_ldraw_with(Path::new("t.ldr"), text.as_bytes(), &LoadOptions::default())
    }

    #[test]
    fn a_quad_in_a_placed_part_is_two_triangles_turned_up_and_coloured() {
        let doc = "0 FILE main.ldr\n1 4 10 0 0 1 0 0 0 1 0 0 0 1 sq.dat\n0 STEP\n0 FILE sq.dat\n0 BFC CERTIFY CCW\n4 16 0 0 0 1 0 0 1 0 1 0 0 1\n";
        let m = parse(doc).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.objects, vec!["sq.dat (step 1)".to_owned()]);
        assert_eq!(m.materials, vec!["Red".to_owned()]);
        // (10, 0, 0) + (1, 0, 1) → (11, 0, 1) → +Y up: (11, −0, −1).
        assert!(m
            .positions
            .iter()
            .any(|p| (*p - DVec3::new(11.0, 0.0, -1.0)).length() < 1e-12));
    }

    #[test]
    fn a_mirroring_placement_flips_certified_winding() {
        let part = "0 FILE t.dat\n0 BFC CERTIFY CCW\n3 16 0 0 0 1 0 0 0 0 1\n";
        let normal = |m: &Mesh| {
            let [a, b, c] = m.triangles[0].map(|i| m.positions[i as usize]);
            (b - a).cross(c - a).normalize()
        };
        let plain = parse(&format!(
            "0 FILE m.ldr\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 t.dat\n{part}"
        ))
        .unwrap();
        let mirrored = parse(&format!(
            "0 FILE m.ldr\n1 7 0 0 0 -1 0 0 0 1 0 0 0 1 t.dat\n{part}"
        ))
        .unwrap();
        // The mirror maps the face's normal to its mirror image, not to its negation.
        let (n0, n1) = (normal(&plain), normal(&mirrored));
        assert!(
            (n1 - DVec3::new(-n0.x, n0.y, n0.z)).length() < 1e-12,
            "{n0} {n1}"
        );
    }

    #[test]
    fn cycles_depth_and_missing_files() {
        let cyclic = "0 FILE a.ldr\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 b.ldr\n0 FILE b.ldr\n1 7 0 0 0 1 0 0 0 1 0 0 0 1 a.ldr\n";
        let e = parse(cyclic).unwrap_err().to_string();
        assert!(
            e.contains("cycle") && e.contains("a.ldr") && e.contains("b.ldr"),
            "{e}"
        );
        let m = parse("1 7 0 0 0 1 0 0 0 1 0 0 0 1 gone.dat\n3 7 0 0 0 1 0 0 0 1 0\n").unwrap();
        assert!(
            m.warnings.iter().any(|w| w.contains("gone.dat")),
            "{:?}",
            m.warnings
        );
        let e = parse("3 7 0 0 0 1 0 nan 0 1 0\n").unwrap_err().to_string();
        assert!(e.contains(":1") || e.contains("line 1"), "{e}");
    }

    #[test]
    fn nested_repeats_are_counted_before_they_are_made() {
        // Ten levels of ten references: 10^10 triangles, refused before any is made.
        let mut doc = String::new();
        for k in 0..10 {
            doc += &format!("0 FILE l{k}.ldr\n");
            for _ in 0..10 {
                doc += &format!("1 7 0 0 0 1 0 0 0 1 0 0 0 1 l{}.ldr\n", k + 1);
            }
        }
        doc += "0 FILE l10.ldr\n3 7 0 0 0 1 0 0 0 1 0\n";
        let e = parse(&doc).unwrap_err().to_string();
        assert!(e.contains("10000000000 triangles"), "{e}");
    }
}
