//! The tone fill of some objects of a model only, some of them emphasised: building
//! instructions' pages (`linework steps --tone`), the step's new parts in their colours
//! and the model built so far paler.
//!
//! In: a [`Model`], a [`Camera`], per object whether it is drawn and whether it is
//! emphasised, and [`RenderOptions`]. Out: an RGBA8 [`Image`] of the fill alone (flat
//! shading), the objects not drawn leaving the background.

use super::device::Gpu;
use super::fill::FillMesh;
use super::frame::RenderOptions;
use super::image::Image;
use crate::camera::Camera;
use crate::error::Result;
use crate::model::Model;

/// How far a part that is not emphasised is faded toward white.
const FADE: f32 = 0.65;

impl Gpu {
    /// The fill of the objects `drawn` marks (one flag per object), those `emphasised`
    /// marks in their colours and the others faded 65 % of the way to white.
    pub fn render_objects(
        &self,
        model: &Model,
        camera: &Camera,
        drawn: &[bool],
        emphasised: &[bool],
        options: &RenderOptions,
    ) -> Result<Image> {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1 << 62);
        let mesh = &model.mesh;
        let colours = &mesh.material_colors;
        let faded = colours.len() as u32;
        let (mut triangles, mut materials) = (Vec::new(), Vec::new());
        for (f, tri) in model.topology.triangles.iter().enumerate() {
            let o = mesh.triangle_objects[f] as usize;
            if drawn.get(o).copied().unwrap_or(false) {
                triangles.push(*tri);
                let m = mesh.triangle_materials[f];
                let pale = !emphasised.get(o).copied().unwrap_or(false);
                materials.push(if pale && m < faded { m + faded } else { m });
            }
        }
        let mut table: Vec<Option<[f32; 3]>> = colours.clone();
        table.extend(
            colours
                .iter()
                .map(|c| c.map(|c| c.map(|x| x + (1.0 - x) * FADE))),
        );
        let fill = FillMesh {
            id: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            positions: &mesh.positions,
            triangles: &triangles,
            diagonal: mesh.diagonal,
            model: None,
            materials: Some((&materials, &table)),
        };
        let options = RenderOptions {
            lines: false,
            ..options.clone()
        };
        let (frame, _) = self.render_fill_frame(&fill, camera, None, &options)?;
        self.read_back(&frame)
    }
}
