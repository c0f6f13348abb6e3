//! What the fill draws and its buffers: a [`FillMesh`] (a model's triangles, or a welded
//! mesh's while the model is prepared) in, vertex and index buffers out, sorted into runs
//! of one material colour and kept on the [`Gpu`] while the same mesh is drawn again.
//! Flat shading uploads the shared positions and the triangles; smooth shading a
//! (position, normal) vertex per corner, the normals those of the smooth contours.

use glam::Vec3;

use super::cache::{FillBuffers, Run};
use super::device::Gpu;
use crate::model::Model;

/// What the fill draws: a model's triangles, or a welded mesh's while its model is being
/// prepared.
#[derive(Clone, Copy)]
pub struct FillMesh<'a> {
    /// Identifies the mesh for the GPU's buffer cache: [`Model::id`], or another number
    /// unique in the process.
    pub id: u64,
    /// Vertex positions (the centred frame).
    pub positions: &'a [Vec3],
    /// Triangles.
    pub triangles: &'a [[u32; 3]],
    /// Bounding-box diagonal (for depth padding).
    pub diagonal: f64,
    /// The model, for smooth shading (flat without it).
    pub model: Option<&'a Model>,
    /// Per triangle its material, and per material its colour: the faces' k_d where
    /// [`ToneOptions::material_colors`](super::ToneOptions::material_colors) asks for them.
    pub materials: Option<Materials<'a>>,
}

/// Per triangle its material, and per material its colour (where it has one).
pub type Materials<'a> = (&'a [u32], &'a [Option<[f32; 3]>]);

impl<'a> FillMesh<'a> {
    /// A prepared model's fill.
    pub fn of(model: &'a Model) -> FillMesh<'a> {
        FillMesh {
            id: model.id(),
            positions: &model.mesh.positions,
            triangles: &model.topology.triangles,
            diagonal: model.mesh.diagonal,
            model: Some(model),
            materials: Some((&model.mesh.triangle_materials, &model.mesh.material_colors)),
        }
    }

    /// Whether any face has a material colour.
    pub(super) fn has_colors(&self) -> bool {
        self.materials
            .is_some_and(|(tm, colors)| colors.iter().any(Option::is_some) && !tm.is_empty())
    }
}

impl Gpu {
    /// The fill's vertex (and index) buffers for `model`: uploaded once and kept while
    /// the same model is drawn with the same shading (the viewer draws many frames of
    /// one model; the dragon's are 15 MB).
    pub(super) fn fill_buffers(
        &self,
        mesh: &FillMesh,
        flat: bool,
        crease_deg: f32,
        colors: bool,
    ) -> FillBuffers {
        let key = (
            mesh.id,
            flat,
            if flat { 0 } else { crease_deg.to_bits() },
            colors,
        );
        let mut cache = self.fill_cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(b) = cache.as_ref().filter(|b| b.key == key) {
            return b.clone();
        }
        // With material colours the triangles are drawn in runs of one colour: sorted
        // by colour (stably, so each run keeps the file's order).
        let n = mesh.triangles.len();
        let (order, runs): (Option<Vec<u32>>, Vec<Run>) = match mesh.materials.filter(|_| colors) {
            Some((tm, palette)) => {
                let color_of = |t: u32| {
                    tm.get(t as usize)
                        .and_then(|&m| palette.get(m as usize).copied().flatten())
                };
                // Key: the colour's bits, None first.
                let key = |t: u32| color_of(t).map(|c| c.map(f32::to_bits));
                let mut order: Vec<u32> = (0..n as u32).collect();
                order.sort_by_key(|&t| key(t));
                let mut runs = Vec::new();
                for run in order.chunk_by(|&a, &b| key(a) == key(b)) {
                    let start = (run.as_ptr() as usize - order.as_ptr() as usize)
                        / std::mem::size_of::<u32>();
                    runs.push((start as u32 * 3, run.len() as u32 * 3, color_of(run[0])));
                }
                (Some(order), runs)
            }
            None => (None, vec![(0, n as u32 * 3, None)]),
        };
        // Flat: shared positions + indices (normals from derivatives in the shader);
        // smooth: a (position, normal) vertex per corner.
        let b = match mesh.model.filter(|_| !flat) {
            None => {
                let sorted: Vec<[u32; 3]>;
                let triangles = match &order {
                    Some(order) => {
                        sorted = order.iter().map(|&t| mesh.triangles[t as usize]).collect();
                        &sorted[..]
                    }
                    None => mesh.triangles,
                };
                FillBuffers {
                    key,
                    vertices: self.buffer(
                        "fill vertices",
                        bytemuck::cast_slice(mesh.positions),
                        wgpu::BufferUsages::VERTEX,
                    ),
                    indices: Some(self.buffer(
                        "fill indices",
                        bytemuck::cast_slice(triangles),
                        wgpu::BufferUsages::INDEX,
                    )),
                    count: n as u32 * 3,
                    runs,
                }
            }
            Some(model) => {
                let smooth = smooth_vertices(model, crease_deg, order.as_deref());
                FillBuffers {
                    key,
                    vertices: self.buffer(
                        "fill vertices",
                        bytemuck::cast_slice(&smooth),
                        wgpu::BufferUsages::VERTEX,
                    ),
                    indices: None,
                    count: (smooth.len() / 6) as u32,
                    runs,
                }
            }
        };
        *cache = Some(b.clone());
        b
    }
}

/// Non-indexed triangle vertices (position, smooth normal) for the smooth fill. The
/// normals are the smooth contours' ([`Model::wedges`]): each corner's is the
/// angle-weighted average over the faces joined to it across edges flatter than the
/// crease angle, so the shading's terminator and `--contours smooth` agree.
fn smooth_vertices(model: &Model, crease_deg: f32, order: Option<&[u32]>) -> Vec<f32> {
    use rayon::prelude::*;
    let pos = &model.mesh.positions;
    let wedges = model.wedges(crease_deg);
    let topo = &model.topology;
    let all: Vec<u32>;
    let order = match order {
        Some(o) => o,
        None => {
            all = (0..topo.triangles.len() as u32).collect();
            &all
        }
    };
    order
        .par_iter()
        .map(|&f| (f as usize, &topo.triangles[f as usize]))
        .flat_map_iter(|(f, t)| {
            let wedges = &wedges;
            (0..3).flat_map(move |k| {
                let p = pos[t[k] as usize];
                let n = wedges.normal[wedges.corner[f * 3 + k] as usize];
                let n = if n == Vec3::ZERO { topo.normals[f] } else { n };
                [p.x, p.y, p.z, n.x, n.y, n.z]
            })
        })
        .collect()
}
