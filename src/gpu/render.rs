//! `render`'s entry: a [`Model`], a [`Camera`], the [`Drawing`] and [`RenderOptions`] in,
//! an [`Image`] and the [`RenderTimings`] of its stages out, by way of one [`Frame`] read
//! back; and the warm-up that compiles the pipelines before the first render.

use std::time::Instant;

use super::device::Gpu;
use super::fill::FillMesh;
use super::frame::{Frame, RenderOptions, RenderTimings};
use super::image::Image;
use crate::camera::Camera;
use crate::drawing::Drawing;
use crate::error::Result;
use crate::model::Model;
use crate::util::ms;

impl Gpu {
    /// Opens the adapter and compiles the pipelines for `msaa` samples ahead of the first
    /// render (so that it can run while the mesh is being prepared).
    pub fn with_pipelines(msaa: u32) -> Result<Gpu> {
        let gpu = Gpu::new()?;
        if msaa == 1 || (msaa == 4 && gpu.msaa4) {
            gpu.warm_up(msaa)?;
        }
        Ok(gpu)
    }

    /// Compiles the pipelines and draws one triangle with each into an 8×8 image: software
    /// drivers (lavapipe) finish compiling shaders at the first draw, which this moves
    /// out of the first real render.
    pub(crate) fn warm_up(&self, samples: u32) -> Result<()> {
        let mesh = crate::mesh::load::Mesh::from_triangles(
            vec![glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::Y],
            vec![[0, 1, 2]],
        );
        let model = Model::new(&mesh, &Default::default())?;
        let camera = model.camera(&crate::camera::CameraOptions {
            view: crate::camera::ViewPreset::Front,
            size: (8, 8),
            margin: 1.0,
            ..Default::default()
        })?;
        let drawing = model.draw_with(&camera, &Default::default());
        let options = RenderOptions {
            msaa: samples,
            ..RenderOptions::default()
        };
        self.render(&model, &camera, Some(&drawing), &options)
            .map(|_| ())
    }

    /// Renders the tone fill of `model` seen by `camera`, and, when `drawing` is given and
    /// `options.lines` is set, its polylines on top.
    pub fn render(
        &self,
        model: &Model,
        camera: &Camera,
        drawing: Option<&Drawing>,
        options: &RenderOptions,
    ) -> Result<(Image, RenderTimings)> {
        let (frame, mut timings) = self.render_frame(model, camera, drawing, options)?;
        let t = Instant::now();
        let image = self.read_back(&frame)?;
        timings.readback = ms(t.elapsed());
        Ok((image, timings))
    }

    /// [`Gpu::render`] without the read-back: the image stays on the GPU (to be shown in
    /// a window, or read back later).
    pub fn render_frame(
        &self,
        model: &Model,
        camera: &Camera,
        drawing: Option<&Drawing>,
        options: &RenderOptions,
    ) -> Result<(Frame, RenderTimings)> {
        self.render_fill_frame(&FillMesh::of(model), camera, drawing, options)
    }
}
