//! The [`Mesh`] every reader fills: a triangle soup as stored in the file, objects and
//! materials kept, zero-area triangles dropped as they are added.

use glam::DVec3;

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
    /// Per material: its diffuse colour (OBJ `Kd`, glTF base colour), where it has one.
    pub material_colors: Vec<Option<[f32; 3]>>,
    /// Per triangle, where the file says which side is the front (LDraw's BFC-certified
    /// faces, written counter-clockwise): winding repair leaves it as it is. Empty: no
    /// triangle is certified.
    pub certified: Vec<bool>,
    /// Lines the file's authors drew (LDraw's type 2 edge lines, read where
    /// [`LoadOptions::authored_lines`](crate::LoadOptions) asks), as pairs of `positions`.
    pub authored_lines: Vec<[u32; 2]>,
    /// Zero-area triangles that were dropped while loading.
    pub degenerate_triangles: usize,
    /// What was wrong but not fatal (a missing material library), one line each, naming
    /// the file.
    pub warnings: Vec<String>,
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

    /// [`Mesh::push_triangle`], with whether its winding is certified (see
    /// [`Mesh::certified`]).
    pub fn push_certified_triangle(
        &mut self,
        t: [u32; 3],
        object: u32,
        material: u32,
        certified: bool,
    ) {
        let n = self.triangles.len();
        self.push_triangle(t, object, material);
        if self.triangles.len() > n && (certified || !self.certified.is_empty()) {
            self.certified.resize(n, false);
            self.certified.push(certified);
        }
    }

    /// Axis-aligned bounds of the vertices that triangles use, or `None` for no triangles.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        use rayon::prelude::*;
        let first = self.positions[*self.triangles.first()?.first()? as usize];
        // (On both cores: three million corners on the AT-ST.)
        Some(
            self.triangles
                .par_iter()
                .fold(
                    || (first, first),
                    |(lo, hi), t| {
                        t.iter().fold((lo, hi), |(lo, hi), &i| {
                            let p = self.positions[i as usize];
                            (lo.min(p), hi.max(p))
                        })
                    },
                )
                .reduce(|| (first, first), |a, b| (a.0.min(b.0), a.1.max(b.1))),
        )
    }
}

/// A triangle whose area is zero in `f64` (relative to its edge lengths).
pub(crate) fn is_degenerate(a: DVec3, b: DVec3, c: DVec3) -> bool {
    area_below(a, b, c, 1e-12)
}

/// Whether twice the area of triangle a, b, c is at most `rel` times the square of its
/// longer side from `a` (for sides alike, the sine of the corner at `a`).
pub(crate) fn area_below(a: DVec3, b: DVec3, c: DVec3, rel: f64) -> bool {
    let (e1, e2) = (b - a, c - a);
    let scale = e1.length_squared().max(e2.length_squared());
    e1.cross(e2).length_squared() <= scale * scale * (rel * rel)
}
