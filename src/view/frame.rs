//! The window's picture: `render`'s own frame of the current camera, with the exact lines
//! when they are there, else a draft (half size, one sample, the last lines reprojected
//! through the current camera and grey); shown with the panel over it, or read back as a
//! screenshot.

use std::path::Path;
use std::time::Instant;

use super::app::App;
use super::panel;
use crate::camera::Camera;
use crate::drawing::Drawing;
use crate::error::Result;
use crate::gpu::Frame;
use crate::model::Model;

impl App {
    /// Renders the current frame offscreen: `render`'s own pipeline and options, with the
    /// exact lines when they are there, else the last lines reprojected and grey.
    pub(super) fn frame(&self, full_quality: bool) -> Option<Result<Frame>> {
        let screen = self.screen.as_ref()?;
        let Some(model) = self.model.as_ref() else {
            // Only the welded mesh so far: its flat fill, no lines.
            let (mesh, id) = self.preview.as_ref()?;
            let camera = Camera::new(
                &self.orbit.camera_options(),
                &mesh.positions,
                mesh.center,
                mesh.diagonal,
            );
            let fill = crate::gpu::FillMesh {
                id: *id,
                positions: &mesh.positions,
                triangles: &mesh.triangles,
                diagonal: mesh.diagonal,
                model: None,
                materials: Some((&mesh.triangle_materials, &mesh.material_colors)),
            };
            let mut options = self.options.render.clone();
            options.msaa = 1;
            return Some(camera.and_then(|c| {
                screen
                    .gpu
                    .render_fill_frame(&fill, &c, None, &options)
                    .map(|(f, _)| f)
            }));
        };
        let mut camera = match self.orbit.camera(model) {
            Ok(c) => c,
            Err(e) => return Some(Err(e)),
        };
        let mut options = self.options.render.clone();
        options.lines = self.show_lines;
        options.svg.hidden = self.options.lines.hidden;
        let exact = self.exact();
        if !exact && !full_quality {
            // A draft while the camera moves: half the size (the window scales it up),
            // so that the line worker gets the cores sooner.
            camera = draft(camera);
            let w = &mut options.svg;
            for x in [
                &mut w.silhouette_width,
                &mut w.boundary_width,
                &mut w.crease_width,
                &mut w.hidden_width,
            ] {
                *x *= 0.5;
            }
        }
        let reprojected;
        let drawing = match &self.lines {
            Some((_, d)) if exact => Some(d),
            Some((_, d)) => {
                reprojected = reproject(d, model, &camera);
                options.svg.set_all_colors([0.6; 3]);
                Some(&reprojected)
            }
            None => None,
        };
        if !exact && !full_quality {
            options.msaa = 1;
        }
        Some(
            screen
                .gpu
                .render_frame(model, &camera, drawing, &options)
                .map(|(f, _)| f),
        )
    }

    /// Draws the current picture in the window, the panel over it.
    pub(super) fn present(&mut self) -> Result<()> {
        let t = Instant::now();
        let Some(frame) = self.frame(false).transpose()? else {
            return Ok(());
        };
        let Some(screen) = &self.screen else {
            return Ok(());
        };
        let Some((target, view)) = screen.blit(&frame) else {
            return Ok(());
        };
        let numbers = panel::Numbers {
            stats: self.lines.as_ref().map(|(_, d)| d.stats),
            frame_ms: self.stats.last_frame_ms,
            histogram: self.histogram.0.clone(),
            suggestion: self.histogram.1,
        };
        let Some(screen) = self.screen.as_mut() else {
            return Ok(());
        };
        let (lines_changed, again) = screen.panel.draw(
            &screen.window,
            &screen.gpu,
            &view,
            &mut self.options.lines,
            &mut self.options.render,
            &mut self.show_lines,
            &numbers,
        );
        screen.window.pre_present_notify();
        screen.gpu.queue().present(target);
        if again {
            screen.window.request_redraw();
        }
        let took = crate::util::ms(t.elapsed());
        self.stats.last_frame_ms = took;
        if self.exact() {
            self.stats.resting_ms.push(took);
        } else {
            self.stats.frames_ms.push(took);
        }
        let since = crate::util::ms(self.started.elapsed());
        self.stats.first_fill_ms.get_or_insert(since);
        if self.exact() && self.show_lines {
            self.stats.first_lines_ms.get_or_insert(since);
        }
        self.script_frame_pending = false;
        if lines_changed {
            self.request_lines();
        }
        Ok(())
    }

    /// The window's picture, at full quality, as PNG.
    pub(super) fn screenshot(&self, path: &Path) -> Result<()> {
        let (Some(screen), Some(frame)) = (&self.screen, self.frame(true).transpose()?) else {
            return Ok(());
        };
        let image = screen.gpu.read_back(&frame)?;
        crate::output::write_output(path, &image.to_png())
    }
}

/// `camera` at half the image size (at least one pixel).
fn draft(mut camera: Camera) -> Camera {
    let (w, h) = ((camera.width / 2).max(1), (camera.height / 2).max(1));
    let f = w as f32 / camera.width as f32;
    camera.width = w;
    camera.height = h;
    camera.scale *= f;
    camera.center_px *= f;
    camera
}

/// `drawing`'s polylines moved to where `camera` sees their 3D points.
fn reproject(drawing: &Drawing, model: &Model, camera: &Camera) -> Drawing {
    let mut d = drawing.clone();
    let centre = model.mesh.center;
    for p in &mut d.polylines {
        for (q2, q3) in p.points.iter_mut().zip(&p.points3d) {
            let local = (glam::DVec3::from(*q3) - centre).as_vec3();
            *q2 = camera.project(local).0.to_array();
        }
    }
    d
}
