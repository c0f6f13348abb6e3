//! A mesh from arrays a caller already holds (numpy arrays in Python, an engine's
//! buffers): in, vertex positions and triangles, with optional per-triangle object and
//! material ids, their names and the materials' colours; out, the [`Mesh`] that a file of
//! the same triangles loads as (zero-area triangles dropped and counted), or an error that
//! names the array and the row.

use glam::DVec3;

use super::soup::{Mesh, NO_MATERIAL};
use crate::error::{Error, Result};

/// A mesh as arrays, checked by [`MeshArrays::to_mesh`].
#[derive(Clone, Copy, Debug, Default)]
pub struct MeshArrays<'a> {
    /// Vertex positions.
    pub positions: &'a [[f64; 3]],
    /// Triangles as indices into `positions` (signed, so that a negative index is an
    /// error rather than a wrap).
    pub triangles: &'a [[i64; 3]],
    /// Per triangle: its object, an index into `object_names`; `None`: one object.
    pub object_ids: Option<&'a [i64]>,
    /// The objects' names; where fewer than the ids need, `object k` names the rest.
    pub object_names: &'a [String],
    /// Per triangle: its material, an index into `material_names`, or −1 for none.
    pub material_ids: Option<&'a [i64]>,
    /// The materials' names; where fewer than the ids need, `material k` names the rest.
    pub material_names: &'a [String],
    /// Per material: its colour (linear RGB in 0..1), where it has one.
    pub material_colors: &'a [Option<[f32; 3]>],
}

impl MeshArrays<'_> {
    /// The mesh these arrays describe.
    pub fn to_mesh(&self) -> Result<Mesh> {
        let n = self.positions.len();
        if n > u32::MAX as usize {
            return Err(bad(format!("positions: {n} vertices, more than 2^32 − 1")));
        }
        if let Some(i) = self
            .positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            let [x, y, z] = self.positions[i];
            return Err(bad(format!(
                "positions: row {i} is not finite ({x}, {y}, {z})"
            )));
        }
        let objects = ids("object_ids", self.object_ids, self.triangles.len(), 0)?;
        let materials = ids("material_ids", self.material_ids, self.triangles.len(), -1)?;
        let object_count = objects.iter().map(|&o| o as usize + 1).max().unwrap_or(1);
        let material_count = materials
            .iter()
            .filter(|&&m| m >= 0)
            .map(|&m| m as usize + 1)
            .max()
            .unwrap_or(0)
            .max(self.material_names.len())
            .max(self.material_colors.len());
        let mut mesh = Mesh {
            positions: self.positions.iter().map(|&p| DVec3::from(p)).collect(),
            // (One object and no names: the name `Mesh::from_triangles` gives.)
            objects: match (self.object_names, object_count) {
                ([], 1) => vec!["mesh".to_owned()],
                (given, count) => names(given, count.max(given.len()), "object"),
            },
            materials: names(self.material_names, material_count, "material"),
            material_colors: (0..material_count)
                .map(|m| self.material_colors.get(m).copied().flatten())
                .collect(),
            ..Mesh::default()
        };
        for (row, t) in self.triangles.iter().enumerate() {
            let mut v = [0u32; 3];
            for (k, &i) in t.iter().enumerate() {
                if i < 0 || i as usize >= n {
                    return Err(bad(format!(
                        "triangles: row {row} refers to vertex {i}, of {n} (0 to {})",
                        n as i64 - 1
                    )));
                }
                v[k] = i as u32;
            }
            let material = match materials.get(row) {
                Some(&m) if m >= 0 => m as u32,
                _ => NO_MATERIAL,
            };
            mesh.push_triangle(v, objects.get(row).map_or(0, |&o| o as u32), material);
        }
        if mesh.triangles.is_empty() {
            return Err(bad(format!(
                "triangles: none with a non-zero area ({} given)",
                self.triangles.len()
            )));
        }
        Ok(mesh)
    }
}

fn bad(message: String) -> Error {
    Error::Arrays(message)
}

/// Per-triangle ids named `what`, checked: one per triangle, none below `least`, none
/// above `u32::MAX − 1`; empty where there are none.
fn ids<'a>(what: &str, ids: Option<&'a [i64]>, triangles: usize, least: i64) -> Result<&'a [i64]> {
    let Some(ids) = ids else {
        return Ok(&[]);
    };
    if ids.len() != triangles {
        return Err(bad(format!(
            "{what}: {} ids for {triangles} triangles (one per triangle)",
            ids.len()
        )));
    }
    if let Some(row) = ids.iter().position(|&i| i < least || i >= u32::MAX as i64) {
        let hint = if least < 0 { " (−1 for none)" } else { "" };
        return Err(bad(format!(
            "{what}: row {row} is {}, not an id{hint}",
            ids[row]
        )));
    }
    Ok(ids)
}

/// `count` names: those given, then `{stem} k`.
fn names(given: &[String], count: usize, stem: &str) -> Vec<String> {
    (0..count)
        .map(|k| {
            given
                .get(k)
                .cloned()
                .unwrap_or_else(|| format!("{stem} {k}"))
        })
        .collect()
}
