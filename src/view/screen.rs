//! The window and what draws into it: its GPU (opened for the window's surface, with the
//! pipelines compiled while the model loads), the surface, the panel, and the blit that
//! copies an offscreen [`Frame`] onto the surface pixel for pixel (scaled up for a draft).

use std::sync::Arc;

use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::panel::Panel;
use crate::error::{Error, Result};
use crate::gpu::{Frame, Gpu};

/// The window, its GPU and what it shows.
pub(super) struct Screen {
    pub(super) window: Arc<Window>,
    pub(super) gpu: Gpu,
    pub(super) surface: wgpu::Surface<'static>,
    pub(super) config: wgpu::SurfaceConfiguration,
    blit: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    pub(super) panel: Panel,
}

impl Screen {
    /// Opens a window of `size` pixels titled `title`, and the GPU to draw in it.
    pub(super) fn open(
        event_loop: &ActiveEventLoop,
        (w, h): (u32, u32),
        title: &str,
    ) -> Result<Screen> {
        let attributes = Window::default_attributes()
            .with_title(format!("{title} (loading the mesh…)"))
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h))
            .with_resizable(true);
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| Error::View(format!("cannot open a window: {e}")))?,
        );
        let (gpu, surface) = Gpu::for_window(Box::new(event_loop.owned_display_handle()), &|i| {
            i.create_surface(window.clone())
                .map_err(|e| Error::Gpu(format!("cannot draw in the window: {e}")))
        })?;
        let caps = surface.get_capabilities(gpu.wgpu_adapter());
        // The frame's values must reach the screen unchanged: a non-sRGB format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or(caps.formats.first().copied())
            .ok_or_else(|| Error::Gpu("the window offers no surface format".into()))?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoNoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or_default(),
            view_formats: vec![],
            color_space: Default::default(),
        };
        surface.configure(gpu.device(), &config);
        // Compile both sample counts now, while the model loads: the first frame of each
        // would otherwise stall on it (software drivers finish shaders at the first draw).
        gpu.warm_up(1)?;
        if gpu.supports_msaa4() {
            gpu.warm_up(4)?;
        }
        let (blit, blit_layout) = blit_pipeline(&gpu, format);
        let panel = Panel::new(&window, &gpu, format);
        Ok(Screen {
            window,
            gpu,
            surface,
            config,
            blit,
            blit_layout,
            panel,
        })
    }

    /// Copies `frame` onto the window's next surface texture, scaled to fill it; the
    /// texture and a view of it, for the panel to draw on and to be presented. `None`
    /// when the surface had to be configured again (the frame is then dropped).
    pub(super) fn blit(&self, frame: &Frame) -> Option<(wgpu::SurfaceTexture, wgpu::TextureView)> {
        let target = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            _ => {
                self.surface.configure(self.gpu.device(), &self.config);
                return None;
            }
        };
        let device = self.gpu.device();
        let source = frame.texture.create_view(&Default::default());
        let scale = [
            frame.texture.width() as f32 / self.config.width as f32,
            frame.texture.height() as f32 / self.config.height as f32,
            0.0,
            0.0,
        ];
        let scale = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("blit scale"),
                contents: bytemuck::cast_slice(&scale),
                usage: wgpu::BufferUsages::UNIFORM,
            },
        );
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &self.blit_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&source),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: scale.as_entire_binding(),
                },
            ],
        });
        let view = target.texture.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("blit"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.blit);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3, 0..1);
        }
        self.gpu.queue().submit([encoder.finish()]);
        Some((target, view))
    }
}

/// The pipeline that draws a texture over the whole target, and its bind group layout.
fn blit_pipeline(
    gpu: &Gpu,
    format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let device = gpu.device();
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("blit"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("blit"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("blit"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("blit"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, layout)
}
