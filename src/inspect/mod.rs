//! Mesh inspection: welding, topology and crease angles of a mesh before drawing it —
//! "which crease angle?" and "why are there lines all over my smooth surface?".
//!
//! [`Report::new`] reuses the load, weld and adjacency stages; [`picture_svg`] draws every
//! visible edge coloured by its dihedral angle, reusing the visibility stage.

use std::fmt::Write as _;
use std::path::Path;

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use crate::camera::Camera;
use crate::error::Result;
use crate::lines::classify::classify_every_edge;
use crate::lines::ids::Lines;
use crate::lines::visibility::{resolve, VisibilityOptions};
use crate::mesh::adjacency::{count_boundary_edges, EdgeTopology, Topology};
use crate::mesh::load::Mesh;
use crate::mesh::weld::WeldOptions;
use crate::model::Model;

/// The fixed thresholds the report always counts creases at, besides the chosen one.
pub const REPORTED_ANGLES: [f32; 6] = [10.0, 20.0, 30.0, 40.0, 60.0, 90.0];

/// A bin of the histogram is "nearly empty" when it holds at most this fraction of the
/// interior edges.
pub const VALLEY_FRACTION: f64 = 2e-4;
/// A valley must be at least this wide (degrees) to be suggested.
pub const MIN_VALLEY_DEG: usize = 5;
/// The valley must end at or above this angle: creases flatter than this read as
/// tessellation (a coarse sphere's facets), not as edges of a part.
pub const MIN_CREASE_DEG: usize = 25;
/// The fullest bin above a valley must hold this many times the fullest bin inside it:
/// a crease population, not a thinning tail.
pub const MIN_PEAK_RATIO: usize = 10;
/// The crease side of a valley must hold at least this fraction of the interior edges,
/// so that a few noisy edges do not count as "real creases".
pub const MIN_CREASE_FRACTION: f64 = 2e-3;

/// One object of the file and its size.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ObjectInfo {
    /// Object or group name.
    pub name: String,
    /// Triangles it holds (after dropping zero-area ones).
    pub triangles: usize,
}

/// Vertex counts.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Vertices {
    /// As stored in the file.
    pub input: usize,
    /// After welding.
    pub welded: usize,
    /// Welded vertices used by triangles of more than one object: seams that welding closed.
    pub cross_object_welds: usize,
}

/// Edge counts.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Edges {
    /// Two faces, consistent winding.
    pub interior: usize,
    /// One face, after welding.
    pub boundary: usize,
    /// One face, before welding (vertices shared only as in the file).
    pub boundary_before_weld: usize,
    /// More than two faces.
    pub nonmanifold: usize,
    /// Two faces whose winding could not be made consistent.
    pub inconsistent: usize,
}

/// Connected components (across manifold edges).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Components {
    /// All components.
    pub total: usize,
    /// Closed ones (every edge manifold).
    pub closed: usize,
    /// Ones whose winding could not be made consistent everywhere.
    pub unorientable: usize,
}

/// Bounding box.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Bounds {
    /// Smallest corner, file coordinates.
    pub min: [f64; 3],
    /// Largest corner.
    pub max: [f64; 3],
    /// Diagonal length.
    pub diagonal: f64,
}

/// Crease counts at several thresholds, serialised as a JSON object keyed by the angle
/// (`"10"`, `"37.5"`, …) in increasing order.
#[derive(Clone, Debug, PartialEq)]
pub struct CreaseCounts(pub Vec<(f32, usize)>);

impl Serialize for CreaseCounts {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (angle, n) in &self.0 {
            map.serialize_entry(&angle_key(*angle), n)?;
        }
        map.end()
    }
}

fn angle_key(a: f32) -> String {
    if a.fract() == 0.0 {
        format!("{a:.0}")
    } else {
        format!("{a}")
    }
}

/// The inspection report; its JSON form is documented in the README.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The file.
    pub file: String,
    /// Number of objects / groups.
    pub objects: usize,
    /// The largest objects by triangle count (at most five).
    pub largest_objects: Vec<ObjectInfo>,
    /// Number of materials in the MTL library.
    pub materials: usize,
    /// Vertex counts.
    pub vertices: Vertices,
    /// Triangles kept.
    pub triangles: usize,
    /// Triangles dropped: zero area as stored, collapsed by welding, or copies of another.
    pub degenerate: usize,
    /// Of those, the copies of another triangle over the same three welded vertices.
    pub duplicates: usize,
    /// Bounding box.
    pub bounds: Bounds,
    /// Weld tolerance used, relative to the diagonal (`null`: welding disabled).
    pub weld_tolerance: Option<f64>,
    /// Edge counts.
    pub edges: Edges,
    /// Components.
    pub components: Components,
    /// Triangles whose winding was flipped to make it consistent.
    pub reoriented_triangles: usize,
    /// The crease threshold asked for.
    pub crease_angle_deg: f32,
    /// Interior edges per dihedral angle: bin `i` counts angles in `[i, i+1)` degrees
    /// (bin 180 holds exactly 180°). 181 bins.
    pub dihedral_histogram_deg: Vec<usize>,
    /// Interior edges at or above each threshold.
    pub creases_at: CreaseCounts,
    /// The suggested crease angle, or `None` when the histogram has no clear valley.
    pub suggested_crease_angle_deg: Option<f32>,
    /// Why (or why not).
    pub suggestion_reason: String,
    /// Line counts that do not depend on the view.
    pub lines: LineCounts,
}

/// Counts of the view-independent lines.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct LineCounts {
    /// Interior edges between faces of different objects (`border` lines).
    pub border_edges_by_object: usize,
    /// Interior edges between faces of different materials (`--border-by material`).
    pub border_edges_by_material: usize,
    /// Segments where triangles pass through each other (`intersection` lines).
    pub intersection_segments: usize,
    /// Triangles such a segment lies on.
    pub intersecting_triangles: usize,
}

impl LineCounts {
    /// Counts the border edges and intersection segments of `model` (finding the
    /// intersections, once, if no view has).
    pub fn new(model: &Model) -> LineCounts {
        let topo = &model.topology;
        let mesh = &model.mesh;
        let borders = |parts: &[u32]| {
            topo.edges
                .iter()
                .filter(|e| {
                    e.topology == EdgeTopology::Manifold
                        && parts[e.faces[0] as usize] != parts[e.faces[1] as usize]
                })
                .count()
        };
        let ix = &model.intersections().lines;
        let mut faces: Vec<u32> = ix.faces.iter().flatten().copied().collect();
        faces.sort_unstable();
        faces.dedup();
        LineCounts {
            border_edges_by_object: borders(&mesh.triangle_objects),
            border_edges_by_material: borders(&mesh.triangle_materials),
            intersection_segments: ix.ends.len(),
            intersecting_triangles: faces.len(),
        }
    }
}

impl Report {
    /// Builds the report from the stages' outputs: `mesh` as loaded, and `model`
    /// prepared from it. `boundary_before_weld` is the boundary count of `mesh` as stored
    /// (see [`count_boundary_edges`]); `rel_tolerance` the weld tolerance asked for.
    pub fn new(
        path: &Path,
        mesh: &Mesh,
        model: &Model,
        boundary_before_weld: usize,
        rel_tolerance: Option<f64>,
        crease_angle_deg: f32,
    ) -> Report {
        let (welded, topo) = (&model.mesh, &model.topology);
        let mut per_object = vec![0usize; mesh.objects.len()];
        for &o in &welded.triangle_objects {
            per_object[o as usize] += 1;
        }
        let mut largest: Vec<ObjectInfo> = mesh
            .objects
            .iter()
            .zip(&per_object)
            .map(|(name, &triangles)| ObjectInfo {
                name: name.clone(),
                triangles,
            })
            .collect();
        largest.sort_by(|a, b| b.triangles.cmp(&a.triangles).then(a.name.cmp(&b.name)));
        largest.truncate(5);

        let (lo, hi) = mesh.bounds().unwrap_or_default();
        let [boundary, interior, inconsistent, nonmanifold] = topo.edge_counts();
        let histogram = dihedral_histogram(topo);
        let mut thresholds: Vec<f32> = REPORTED_ANGLES.to_vec();
        if !thresholds.contains(&crease_angle_deg) {
            thresholds.push(crease_angle_deg);
        }
        let (suggested, reason) = suggest_crease_angle(&histogram);
        if let Some(s) = suggested {
            if !thresholds.contains(&s) {
                thresholds.push(s);
            }
        }
        thresholds.sort_by(f32::total_cmp);
        let creases_at = CreaseCounts(
            thresholds
                .iter()
                .map(|&a| (a, count_creases(topo, a)))
                .collect(),
        );
        let (total, closed) = topo.component_counts();
        Report {
            file: path.display().to_string(),
            objects: mesh.objects.len(),
            largest_objects: largest,
            materials: mesh.materials.len(),
            vertices: Vertices {
                input: mesh.positions.len(),
                welded: welded.positions.len(),
                cross_object_welds: welded.cross_object_welds,
            },
            triangles: topo.triangles.len(),
            degenerate: mesh.degenerate_triangles
                + welded.collapsed_triangles
                + welded.duplicate_triangles,
            duplicates: welded.duplicate_triangles,
            bounds: Bounds {
                min: lo.to_array(),
                max: hi.to_array(),
                diagonal: welded.diagonal,
            },
            weld_tolerance: rel_tolerance,
            edges: Edges {
                interior,
                boundary,
                boundary_before_weld,
                nonmanifold,
                inconsistent,
            },
            components: Components {
                total,
                closed,
                unorientable: topo.unorientable_components,
            },
            reoriented_triangles: topo.reoriented_triangles,
            crease_angle_deg,
            dihedral_histogram_deg: histogram,
            creases_at,
            suggested_crease_angle_deg: suggested,
            suggestion_reason: reason,
            lines: LineCounts::new(model),
        }
    }

    /// Prepares `mesh` (weld, edge table, BVH, intersections) and reports on it. The
    /// boundary count before welding runs alongside.
    pub fn analyze(
        path: &Path,
        mesh: &Mesh,
        weld_options: &WeldOptions,
        crease_angle_deg: f32,
    ) -> Result<(Model, Report)> {
        let (before, model) = rayon::join(
            || count_boundary_edges(&mesh.triangles),
            || Model::new(mesh, weld_options),
        );
        let model = model?;
        let report = Report::new(
            path,
            mesh,
            &model,
            before,
            weld_options.relative_tolerance,
            crease_angle_deg,
        );
        Ok((model, report))
    }

    /// Number of crease edges at `angle` (as reported in `creases_at`).
    pub fn creases_at(&self, angle: f32) -> Option<usize> {
        self.creases_at
            .0
            .iter()
            .find(|(a, _)| *a == angle)
            .map(|(_, n)| *n)
    }

    /// The report as JSON.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a Report always serialises");
        s.push('\n');
        s
    }

    /// The report as readable text, with a bar chart of the histogram in 10° bins.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}", self.file);
        let _ = writeln!(s, "\nInput");
        let _ = writeln!(s, "  objects        {}", self.objects);
        for o in &self.largest_objects {
            let _ = writeln!(
                s,
                "    {:<28} {:>9} triangles",
                truncate(&o.name, 28),
                o.triangles
            );
        }
        let _ = writeln!(s, "  materials      {}", self.materials);
        let _ = writeln!(s, "  vertices       {}", self.vertices.input);
        let _ = writeln!(
            s,
            "  triangles      {} ({} dropped: {} degenerate, {} duplicates)",
            self.triangles,
            self.degenerate,
            self.degenerate - self.duplicates,
            self.duplicates
        );
        let b = &self.bounds;
        let _ = writeln!(
            s,
            "  bounds         [{}] .. [{}], diagonal {}",
            fmt3(b.min),
            fmt3(b.max),
            sig(b.diagonal)
        );
        let _ = writeln!(s, "\nWelding");
        match self.weld_tolerance {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "  tolerance      {t:e} of the diagonal = {}",
                    sig(t * b.diagonal)
                );
            }
            None => {
                let _ = writeln!(s, "  tolerance      off (--no-weld)");
            }
        }
        let _ = writeln!(
            s,
            "  vertices       {} -> {}",
            self.vertices.input, self.vertices.welded
        );
        let _ = writeln!(
            s,
            "  seams closed   {} welded vertices join different objects",
            self.vertices.cross_object_welds
        );
        let _ = writeln!(
            s,
            "  boundary edges {} before welding -> {} after",
            self.edges.boundary_before_weld, self.edges.boundary
        );
        let _ = writeln!(s, "\nTopology");
        let e = &self.edges;
        let _ = writeln!(
            s,
            "  edges          {} interior, {} boundary, {} non-manifold, {} inconsistent",
            e.interior, e.boundary, e.nonmanifold, e.inconsistent
        );
        let c = &self.components;
        let _ = writeln!(
            s,
            "  components     {} ({} closed, {} not orientable)",
            c.total, c.closed, c.unorientable
        );
        let _ = writeln!(
            s,
            "  reoriented     {} triangles flipped to consistent winding",
            self.reoriented_triangles
        );
        let _ = writeln!(
            s,
            "\nCrease angles (angle between face normals, interior edges)"
        );
        let bins: Vec<usize> = (0..18)
            .map(|k| {
                self.dihedral_histogram_deg[k * 10..(k * 10 + 10).min(181)]
                    .iter()
                    .sum::<usize>()
                    + if k == 17 {
                        self.dihedral_histogram_deg[180]
                    } else {
                        0
                    }
            })
            .collect();
        let max = bins.iter().copied().max().unwrap_or(0).max(1) as f64;
        for (k, &n) in bins.iter().enumerate() {
            // Log scale: flat and smooth edges outnumber creases by orders of magnitude.
            let w = if n == 0 {
                0
            } else {
                1 + ((n as f64).ln() / max.ln().max(1e-9) * 39.0).round() as usize
            };
            let label = format!("{}-{}°", k * 10, k * 10 + 10);
            let _ = writeln!(s, "  {label:>8} {n:>9} {}", "#".repeat(w));
        }
        let _ = writeln!(s, "  (bars on a log scale)");
        let _ = write!(s, "  creases at   ");
        for (a, n) in &self.creases_at.0 {
            let mark = if *a == self.crease_angle_deg { "*" } else { "" };
            let _ = write!(s, " {}°{mark}: {n} ", angle_key(*a));
        }
        let _ = writeln!(
            s,
            "\n  (* the chosen --crease-angle {}°)",
            angle_key(self.crease_angle_deg)
        );
        match self.suggested_crease_angle_deg {
            Some(a) => {
                let _ = writeln!(s, "  suggested      --crease-angle {}", angle_key(a));
            }
            None => {
                let _ = writeln!(s, "  suggested      none");
            }
        }
        let _ = writeln!(s, "  why            {}", self.suggestion_reason);
        let l = &self.lines;
        let _ = writeln!(s, "\nLines (any view)");
        let _ = writeln!(
            s,
            "  border edges   {} between objects, {} between materials",
            l.border_edges_by_object, l.border_edges_by_material
        );
        let _ = writeln!(
            s,
            "  intersections  {} segments where {} triangles pass through others",
            l.intersection_segments, l.intersecting_triangles
        );
        s
    }
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_owned()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
    }
}

fn sig(x: f64) -> String {
    format!("{}", (x * 1e6).round() / 1e6)
}

fn fmt3(a: [f64; 3]) -> String {
    a.map(sig).join(", ")
}

/// 181 bins of dihedral angle over the interior edges.
pub fn dihedral_histogram(topo: &Topology) -> Vec<usize> {
    let mut h = vec![0usize; 181];
    for (e, &a) in topo.edges.iter().zip(&topo.dihedral_deg) {
        if e.topology == EdgeTopology::Manifold {
            h[(a.floor() as usize).min(180)] += 1;
        }
    }
    h
}

/// Interior edges whose dihedral angle is at least `angle` — exactly the edges `draw`
/// classifies as creases at that threshold.
pub fn count_creases(topo: &Topology, angle: f32) -> usize {
    topo.edges
        .iter()
        .zip(&topo.dihedral_deg)
        .filter(|(e, &a)| e.topology == EdgeTopology::Manifold && a >= angle)
        .count()
}

/// Finds the widest nearly empty valley of the histogram between the small angles of
/// smooth-surface tessellation and a population of real creases; suggests its middle.
///
/// A bin is nearly empty when it holds at most [`VALLEY_FRACTION`] of the interior edges.
/// A valley must be at least [`MIN_VALLEY_DEG`] wide, start above the flat edges, end at
/// or above [`MIN_CREASE_DEG`], have at
/// least [`MIN_CREASE_FRACTION`] of the edges above it, and a bin above it with
/// [`MIN_PEAK_RATIO`] times the fullest bin inside it. Scans, whose angles spread
/// continuously, usually have none — and then none is suggested.
pub fn suggest_crease_angle(histogram: &[usize]) -> (Option<f32>, String) {
    let total: usize = histogram.iter().sum();
    if total == 0 {
        return (None, "the mesh has no interior edges".to_owned());
    }
    let empty = (total as f64 * VALLEY_FRACTION).floor() as usize;
    let mut below = vec![0usize; histogram.len() + 1];
    for (i, &n) in histogram.iter().enumerate() {
        below[i + 1] = below[i] + n;
    }
    let mut best: Option<(usize, usize)> = None;
    let mut i = 1; // A valley starts above the flat (0°) bin.
    while i < histogram.len() {
        if histogram[i] > empty {
            i += 1;
            continue;
        }
        let start = i;
        while i < histogram.len() && histogram[i] <= empty {
            i += 1;
        }
        let (lo, hi) = (start, i); // bins lo..hi are nearly empty
        let above = total - below[hi];
        let width = hi - lo;
        let valley_max = histogram[lo..hi].iter().copied().max().unwrap_or(0).max(1);
        let peak_above = histogram[hi..].iter().copied().max().unwrap_or(0);
        if width >= MIN_VALLEY_DEG
            && hi >= MIN_CREASE_DEG
            && above as f64 >= total as f64 * MIN_CREASE_FRACTION
            && peak_above >= MIN_PEAK_RATIO * valley_max
            && best.is_none_or(|(l, h)| width > h - l)
        {
            best = Some((lo, hi));
        }
    }
    match best {
        Some((lo, hi)) => {
            let mid = ((lo + hi) as f32 / 2.0).round();
            let smooth = below[lo];
            let creases = total - below[hi];
            let inside = below[hi] - below[lo];
            (
                Some(mid),
                format!(
                    "the widest nearly empty valley of the histogram runs from {lo}° to {hi}° ({inside} edges in it): \
                     below it {smooth} edges of flat and smoothly tessellated surface, above it {creases} creases; \
                     any threshold in the valley gives nearly the same lines, its middle is {mid}°"
                ),
            )
        }
        None => {
            let p99 = percentile(histogram, 0.99);
            (
                None,
                format!(
                    "no clear valley: the dihedral angles fall off without a gap of {MIN_VALLEY_DEG}° or more \
                     between smooth surface and creases (99% of interior edges are below {p99}°), as on scans \
                     and smoothly tessellated parts; choose the angle by the lines you want"
                ),
            )
        }
    }
}

fn percentile(h: &[usize], q: f64) -> usize {
    let total: usize = h.iter().sum();
    let mut acc = 0;
    for (i, &n) in h.iter().enumerate() {
        acc += n;
        if acc as f64 >= q * total as f64 {
            return i + 1;
        }
    }
    h.len()
}

/// Colour of a dihedral angle on the perceptual viridis map (0° dark, 180° yellow).
pub fn angle_color(deg: f32) -> String {
    let c = colorous::VIRIDIS.eval_continuous((deg as f64 / 180.0).clamp(0.0, 1.0));
    format!("#{:02x}{:02x}{:02x}", c.r, c.g, c.b)
}

/// Colour of boundary edges in the picture.
pub const BOUNDARY_COLOR: &str = "#e41a1c";
/// Colour of non-manifold (and inconsistently wound) edges in the picture.
pub const NONMANIFOLD_COLOR: &str = "#ff7f00";
/// Height of the legend panel under the drawing, in pixels.
pub const PANEL_HEIGHT: u32 = 230;

/// The inspection picture: every visible edge of `model` seen by `camera`, coloured by
/// its dihedral angle; creases over the threshold thicker; boundary and non-manifold edges
/// in their own colours; hidden edges left out. Below the drawing, a panel with the
/// histogram (log scale, in the same colours), the threshold and the suggestion, and the
/// legend. The SVG is `camera.width` × (`camera.height` + [`PANEL_HEIGHT`]).
pub fn picture_svg(model: &Model, camera: &Camera, report: &Report) -> String {
    let topo = &model.topology;
    let eye_outside = model.eye_outside(camera);
    let cls = classify_every_edge(
        topo,
        &model.mesh.positions,
        camera,
        report.crease_angle_deg,
        &eye_outside,
    );
    let options = VisibilityOptions::default();
    let lines = Lines::new(model.scene(), None, None);
    let vis = resolve(&lines, camera, &cls, &eye_outside, &options, None);

    // Group pieces by colour and width: one <path> per group.
    let threshold = report.crease_angle_deg;
    let mut groups: std::collections::BTreeMap<(u8, u32), String> = Default::default();
    for piece in &vis.pieces {
        let e = topo.edges[piece.edge as usize];
        let (class, bin) = match e.topology {
            EdgeTopology::Boundary => (1u8, 0u32),
            EdgeTopology::NonManifold | EdgeTopology::Inconsistent => (2, 0),
            EdgeTopology::Manifold => {
                let a = topo.dihedral_deg[piece.edge as usize];
                (
                    if a >= threshold { 3 } else { 0 },
                    (a.floor() as u32).min(180),
                )
            }
        };
        let (p, q) = (
            model.mesh.positions[e.v[0] as usize],
            model.mesh.positions[e.v[1] as usize],
        );
        let a = camera.project(p.lerp(q, piece.t0)).0;
        let b = camera.project(p.lerp(q, piece.t1)).0;
        let d = groups.entry((class, bin)).or_default();
        let _ = write!(d, "M{:.1} {:.1}L{:.1} {:.1}", a.x, a.y, b.x, b.y);
    }

    let (w, h) = (camera.width, camera.height);
    let total_h = h + PANEL_HEIGHT;
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{total_h}" viewBox="0 0 {w} {total_h}" font-family="DejaVu Sans, Verdana, sans-serif">"#
    );
    let _ = writeln!(s, "<title>linework inspect: {}</title>", xml(&report.file));
    let _ = writeln!(s, r#"<rect width="{w}" height="{total_h}" fill="white"/>"#);
    let _ = writeln!(s, r#"<g id="edges" fill="none" stroke-linecap="round">"#);
    // Thin smooth edges first, then creases, boundaries and non-manifold edges on top.
    for class in [0u8, 3, 1, 2] {
        for ((c, bin), d) in groups.iter().filter(|((c, _), _)| *c == class) {
            let (color, width) = match c {
                1 => (BOUNDARY_COLOR.to_owned(), 1.6),
                2 => (NONMANIFOLD_COLOR.to_owned(), 2.0),
                3 => (angle_color(*bin as f32), 1.6),
                _ => (angle_color(*bin as f32), 0.5),
            };
            let _ = writeln!(
                s,
                r#"<path stroke="{color}" stroke-width="{width}" d="{d}"/>"#
            );
        }
    }
    let _ = writeln!(s, "</g>");
    panel(&mut s, report, w, h);
    s.push_str("</svg>\n");
    s
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The legend panel: histogram bars (log scale) coloured like the edges, the threshold,
/// the suggestion, and swatches.
fn panel(s: &mut String, r: &Report, w: u32, top: u32) {
    let (x0, x1) = (50.0, w as f64 - 30.0);
    let (y0, y1) = (top as f64 + 30.0, top as f64 + 150.0); // bar area
    let x = |deg: f64| x0 + (x1 - x0) * deg / 181.0;
    let max = r
        .dihedral_histogram_deg
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let _ = writeln!(s, r##"<g id="legend" font-size="12" fill="#222">"##);
    let _ = writeln!(
        s,
        r##"<line x1="0" y1="{top}" x2="{w}" y2="{top}" stroke="#888"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="{x0}" y="{}">dihedral angle histogram ({} interior edges, log scale)</text>"#,
        top + 18,
        r.edges.interior
    );
    let bw = (x1 - x0) / 181.0;
    for (i, &n) in r.dihedral_histogram_deg.iter().enumerate() {
        if n == 0 {
            continue;
        }
        let frac = (1.0 + (n as f64).ln()) / (1.0 + max.ln());
        let hgt = (y1 - y0) * frac;
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
            x(i as f64),
            y1 - hgt,
            bw.max(0.5),
            hgt,
            angle_color(i as f32)
        );
    }
    // Colour bar as the x axis, with ticks.
    for i in 0..181 {
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="8" fill="{}"/>"#,
            x(i as f64),
            y1 + 2.0,
            bw + 0.3,
            angle_color(i as f32)
        );
    }
    for deg in (0..=180).step_by(30) {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{deg}°</text>"#,
            x(deg as f64),
            y1 + 24.0
        );
    }
    // Threshold (solid) and suggestion (dashed) markers; the lower one's label goes to
    // the left of its line, the higher one's to the right, so they never cross.
    let mut marks = vec![(r.crease_angle_deg, "threshold", "")];
    match r.suggested_crease_angle_deg {
        Some(a) => marks.push((a, "suggested", r#" stroke-dasharray="4 3""#)),
        None => {
            let _ = writeln!(
                s,
                r#"<text x="{x0}" y="{:.1}">no suggested crease angle: no clear valley in the histogram</text>"#,
                y1 + 44.0
            );
        }
    }
    let lowest = marks.iter().map(|m| m.0).fold(f32::INFINITY, f32::min);
    for (k, (a, label, dash)) in marks.iter().enumerate() {
        let left = marks.len() > 1
            && *a == lowest
            && k == marks.iter().position(|m| m.0 == lowest).unwrap();
        let (tx, anchor) = if left {
            (x(*a as f64) - 4.0, "end")
        } else {
            (x(*a as f64) + 4.0, "start")
        };
        let _ = writeln!(
            s,
            r#"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="black" stroke-width="1.5"{dash}/><text x="{3:.1}" y="{4:.1}" text-anchor="{anchor}">{label} {5}° ({6} creases)</text>"#,
            x(*a as f64),
            y0 - 6.0,
            y1 + 10.0,
            tx,
            y0 + 4.0 + 14.0 * k as f64,
            angle_key(*a),
            r.creases_at(*a).unwrap_or(0)
        );
    }
    let ly = y1
        + if r.suggested_crease_angle_deg.is_some() {
            44.0
        } else {
            62.0
        };
    // Swatches.
    let sw = |s: &mut String, x: f64, color: &str, width: f64, label: &str| {
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="{color}" stroke-width="{width}"/><text x="{2:.1}" y="{3:.1}">{label}</text>"#,
            ly - 4.0,
            x + 24.0,
            x + 30.0,
            ly
        );
    };
    sw(
        s,
        x0,
        &angle_color(20.0),
        0.8,
        "edge (colour: dihedral angle)",
    );
    sw(
        s,
        x0 + 230.0,
        &angle_color(90.0),
        2.0,
        &format!("≥ {}°: crease", angle_key(r.crease_angle_deg)),
    );
    sw(
        s,
        x0 + 390.0,
        BOUNDARY_COLOR,
        2.0,
        &format!("boundary ({})", r.edges.boundary),
    );
    sw(
        s,
        x0 + 540.0,
        NONMANIFOLD_COLOR,
        2.0,
        &format!(
            "non-manifold ({})",
            r.edges.nonmanifold + r.edges.inconsistent
        ),
    );
    let _ = writeln!(s, "</g>");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valley_is_found_and_scans_get_none() {
        // Tessellation up to 12°, creases around 90°: valley 13°..85°.
        let mut h = vec![0usize; 181];
        h[0] = 5000;
        for (i, b) in h.iter_mut().enumerate().take(13).skip(1) {
            *b = 1000 / i;
        }
        for b in &mut h[85..95] {
            *b = 30;
        }
        let (s, reason) = suggest_crease_angle(&h);
        assert_eq!(s, Some(49.0), "{reason}");
        // A continuous spread: no valley.
        let h: Vec<usize> = (0..181)
            .map(|i| if i < 120 { 1000 - 8 * i } else { 0 })
            .collect();
        assert_eq!(suggest_crease_angle(&h).0, None);
        // A handful of noisy edges far out is not a crease population.
        let mut h: Vec<usize> = (0..181).map(|i| if i < 30 { 10_000 } else { 0 }).collect();
        h[150] = 3;
        assert_eq!(suggest_crease_angle(&h).0, None);
    }

    #[test]
    fn crease_keys_are_numeric_and_ordered() {
        let c = CreaseCounts(vec![(10.0, 5), (37.5, 2), (40.0, 1)]);
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            r#"{"10":5,"37.5":2,"40":1}"#
        );
    }
}
