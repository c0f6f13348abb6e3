//! The inspection [`Report`]: what the load, weld and adjacency stages made of a mesh
//! (objects, vertices before and after welding, edges, components, reoriented
//! triangles), its crease angles at several thresholds and the suggested one, and the
//! view-independent line counts. Serialised as documented in the README.

use std::path::Path;

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use super::histogram::{count_creases, dihedral_histogram, suggest_crease_angle};
use crate::error::Result;
use crate::mesh::adjacency::{count_boundary_edges, EdgeTopology};
use crate::mesh::load::Mesh;
use crate::mesh::weld::WeldOptions;
use crate::model::Model;

/// The fixed thresholds the report always counts creases at, besides the chosen one.
pub const REPORTED_ANGLES: [f32; 6] = [10.0, 20.0, 30.0, 40.0, 60.0, 90.0];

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

/// The angle as a key and a label: `10`, `37.5`.
pub(super) fn angle_key(a: f32) -> String {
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
    /// The lines the model's authors drew (LDraw type 2) against the creases; `None`
    /// where it has none.
    pub authored: Option<super::authored::AuthoredCoverage>,
    /// The mesh's noise and the feature size suggested for it, in the report's view
    /// ([`Report::with_noise`]); `None` where not measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<super::noise::Noise>,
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
                // (An authored line's two ends are no vertices of the file's faces.)
                input: mesh.positions.len() - 2 * mesh.authored_lines.len(),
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
            authored: super::authored::AuthoredCoverage::new(model, crease_angle_deg),
            noise: None,
        }
    }

    /// The report with `model`'s noise measured for the view from `cam`, and the view
    /// drawn at feature size `size` where one is given ([`super::noise::Noise`]).
    pub fn with_noise(
        self,
        model: &Model,
        cam: &crate::camera::Camera,
        size: crate::model::FeatureSize,
    ) -> Report {
        let noise = super::noise::Noise::new(model, cam, self.crease_angle_deg, size);
        Report {
            noise: Some(noise),
            ..self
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crease_keys_are_numeric_and_ordered() {
        let c = CreaseCounts(vec![(10.0, 5), (37.5, 2), (40.0, 1)]);
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            r#"{"10":5,"37.5":2,"40":1}"#
        );
    }
}
