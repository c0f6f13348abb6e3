//! One frame on the GPU: a [`FillMesh`], a [`Camera`], the [`Drawing`] and the
//! [`RenderOptions`] in, a [`Frame`] (the image, still on the GPU) and the
//! [`RenderTimings`] of its passes out. An offscreen colour target and depth buffer (and a
//! multisampled target with more than one sample); pass 1 draws the fill, one draw per
//! run of one material colour; pass 2 the stroked polylines without a depth test — their
//! visibility is already exact, so there is no z-fighting and no offset — and resolves
//! the samples.

use std::time::Instant;

use glam::Vec3;

use super::cache::{Pipelines, Run};
use super::device::{Gpu, DEPTH, FORMAT};
use super::fill::FillMesh;
use super::stroke::{stroke_lines, LineVertex};
use super::tone::{Fill, Shading, ToneOptions};
use super::uniforms::{fill_uniforms, FillUniforms};
use crate::camera::Camera;
use crate::drawing::Drawing;
use crate::error::{Error, Result};
use crate::output::SvgOptions;
use crate::util::ms;

/// Everything `render` needs besides the model, camera and drawing.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// The fill.
    pub tone: ToneOptions,
    /// Draw the drawing's lines on top. Default: true.
    pub lines: bool,
    /// Samples per pixel, 1 or 4. Default: 4.
    pub msaa: u32,
    /// Background colour, or `None` for transparent. Default: white.
    pub background: Option<[f32; 3]>,
    /// Stroke widths and colours and the hidden-line style, as in the SVG.
    pub svg: SvgOptions,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            tone: ToneOptions::default(),
            lines: true,
            msaa: 4,
            background: Some([1.0; 3]),
            svg: SvgOptions::default(),
        }
    }
}

/// A rendered image on the GPU: `Rgba8Unorm`, one sample, usable as a copy source and a
/// sampled texture.
pub struct Frame {
    /// The image.
    pub texture: wgpu::Texture,
}

/// Per-stage times of one render, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderTimings {
    /// Building the vertex data and drawing the fill (pass 1, waited for).
    pub fill: f64,
    /// Stroking the polylines with lyon.
    pub tessellate: f64,
    /// Drawing the lines (pass 2, waited for).
    pub lines: f64,
    /// Copying the image back and unpadding it.
    pub readback: f64,
}

/// The textures one frame draws into.
struct Targets {
    /// The one-sample image the frame ends in.
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    /// The multisampled colour target and its view, with more than one sample.
    msaa: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// The depth buffer (kept alive while its view is used) and its view.
    _depth: wgpu::Texture,
    depth_view: wgpu::TextureView,
}

impl Targets {
    /// Where the passes draw: the multisampled target, else the image itself.
    fn target(&self) -> &wgpu::TextureView {
        self.msaa.as_ref().map_or(&self.resolved_view, |(_, v)| v)
    }
}

impl Gpu {
    /// [`Gpu::render_frame`] of any [`FillMesh`], e.g. a welded mesh whose edge table and
    /// BVH are still being built (flat shading until then).
    pub fn render_fill_frame(
        &self,
        mesh: &FillMesh,
        camera: &Camera,
        drawing: Option<&Drawing>,
        options: &RenderOptions,
    ) -> Result<(Frame, RenderTimings)> {
        let mut timings = RenderTimings::default();
        let (w, h) = (camera.width, camera.height);
        let samples = self.sample_count(options.msaa)?;
        let targets = self.targets(w, h, samples)?;
        let pipelines = self.pipelines_for(samples);

        // Pass 1: the fill.
        let t = Instant::now();
        self.fill_pass(mesh, camera, options, &pipelines, &targets)?;
        timings.fill = ms(t.elapsed());

        // Pass 2: the lines (and the MSAA resolve).
        let t = Instant::now();
        let (line_vertices, line_indices) = match drawing {
            Some(d) if options.lines => stroke_lines(d, &options.svg),
            _ => (Vec::new(), Vec::new()),
        };
        timings.tessellate = ms(t.elapsed());
        let t = Instant::now();
        self.line_pass(
            &line_vertices,
            &line_indices,
            (w, h),
            &pipelines.1,
            &targets,
        )?;
        timings.lines = ms(t.elapsed());

        Ok((
            Frame {
                texture: targets.resolved,
            },
            timings,
        ))
    }

    /// The samples per pixel for `--msaa`: 1, or 4 where the adapter has it.
    fn sample_count(&self, msaa: u32) -> Result<u32> {
        match msaa {
            1 => Ok(1),
            4 if self.msaa4 => Ok(4),
            4 => Err(Error::Option(format!(
                "{} does not support 4× MSAA; use --msaa 1",
                self.adapter()
            ))),
            n => Err(Error::Option(format!(
                "--msaa {n}: only 1 and 4 are supported"
            ))),
        }
    }

    /// The textures of a `w`×`h` frame of `samples` samples, within the GPU's limit.
    fn targets(&self, w: u32, h: u32, samples: u32) -> Result<Targets> {
        let max = self.device.limits().max_texture_dimension_2d;
        if w > max || h > max {
            return Err(Error::Option(format!(
                "image {w}x{h} is larger than this GPU's {max}x{max}"
            )));
        }
        let device = &self.device;
        let extent = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let resolved = texture(
            "image",
            FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let resolved_view = resolved.create_view(&Default::default());
        let msaa = (samples > 1).then(|| {
            let t = texture(
                "msaa",
                FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            );
            let view = t.create_view(&Default::default());
            (t, view)
        });
        let depth = texture(
            "depth",
            DEPTH,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth_view = depth.create_view(&Default::default());
        Ok(Targets {
            resolved,
            resolved_view,
            msaa,
            _depth: depth,
            depth_view,
        })
    }

    /// Pass 1: clears to the background and draws the fill, one draw per material run;
    /// waits for it.
    fn fill_pass(
        &self,
        mesh: &FillMesh,
        camera: &Camera,
        options: &RenderOptions,
        pipelines: &Pipelines,
        targets: &Targets,
    ) -> Result<()> {
        let clear = match options.background {
            Some([r, g, b]) => wgpu::Color {
                r: r as f64,
                g: g as f64,
                b: b as f64,
                a: 1.0,
            },
            None => wgpu::Color::TRANSPARENT,
        };
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let fill = options.tone.fill != Fill::None;
            let flat = options.tone.shading == Shading::Flat || mesh.model.is_none();
            let uniforms = fill_uniforms(mesh.positions, mesh.diagonal, camera, &options.tone);
            let (_ubuf, bind) = self.uniforms("fill", bytemuck::bytes_of(&uniforms));
            let pipeline = if flat { &pipelines.2 } else { &pipelines.0 };
            let colors = options.tone.material_colors
                && options.tone.fill != Fill::Normals
                && options.tone.fill != Fill::Depth
                && mesh.has_colors();
            let buffers =
                fill.then(|| self.fill_buffers(mesh, flat, options.tone.crease_angle_deg, colors));
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("fill"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: targets.target(),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &targets.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let runs = buffers.as_ref().map_or(&[][..], |b| &b.runs[..]);
            let run_binds = self.material_binds(runs, &options.tone, &uniforms);
            if let Some(b) = buffers.as_ref().filter(|b| b.count > 0) {
                pass.set_pipeline(pipeline);
                pass.set_vertex_buffer(0, b.vertices.slice(..));
                if let Some(ibuf) = &b.indices {
                    pass.set_index_buffer(ibuf.slice(..), wgpu::IndexFormat::Uint32);
                }
                for (&(start, count, _), own) in b.runs.iter().zip(&run_binds) {
                    pass.set_bind_group(0, own.as_ref().map_or(&bind, |o| &o.1), &[]);
                    match &b.indices {
                        Some(_) => pass.draw_indexed(start..start + count, 0, 0..1),
                        None => pass.draw(start..start + count, 0..1),
                    }
                }
            }
        }
        self.queue.submit([encoder.finish()]);
        self.wait()
    }

    /// One bind group per material colour of `runs` (k_cool and k_warm follow k_d), `None`
    /// for the runs of the base colour.
    fn material_binds(
        &self,
        runs: &[Run],
        tone: &ToneOptions,
        uniforms: &FillUniforms,
    ) -> Vec<Option<(wgpu::Buffer, wgpu::BindGroup)>> {
        runs.iter()
            .map(|&(_, _, color)| {
                color.map(|kd| {
                    let (cool, warm) = tone.cool_warm_for(kd);
                    let u = FillUniforms {
                        cool: Vec3::from(cool).extend(1.0).to_array(),
                        warm: Vec3::from(warm).extend(1.0).to_array(),
                        base: Vec3::from(kd).extend(1.0).to_array(),
                        ..*uniforms
                    };
                    self.uniforms("fill material", bytemuck::bytes_of(&u))
                })
            })
            .collect()
    }

    /// Pass 2: draws the stroked lines of a `w`×`h` frame over the fill and resolves the
    /// samples into the image; waits for it.
    fn line_pass(
        &self,
        vertices: &[LineVertex],
        indices: &[u32],
        (w, h): (u32, u32),
        pipeline: &wgpu::RenderPipeline,
        targets: &Targets,
    ) -> Result<()> {
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let size = [w as f32, h as f32, 0.0, 0.0];
            let (_ubuf, bind) = self.uniforms("lines", bytemuck::cast_slice(&size));
            let buffers = (!indices.is_empty()).then(|| {
                (
                    self.buffer(
                        "line vertices",
                        bytemuck::cast_slice(vertices),
                        wgpu::BufferUsages::VERTEX,
                    ),
                    self.buffer(
                        "line indices",
                        bytemuck::cast_slice(indices),
                        wgpu::BufferUsages::INDEX,
                    ),
                )
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lines"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: targets.target(),
                    depth_slice: None,
                    resolve_target: targets.msaa.as_ref().map(|_| &targets.resolved_view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let Some((v, i)) = &buffers {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.set_vertex_buffer(0, v.slice(..));
                pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..indices.len() as u32, 0, 0..1);
            }
        }
        self.queue.submit([encoder.finish()]);
        self.wait()
    }
}
