//! The device: the adapter chosen (backends tried in turn, a window's surface made on
//! each candidate), the device and queue opened on it with the shaders compiled, and the
//! small helpers every pass uses (buffers, uniform bind groups, waiting for the GPU).

use std::sync::Arc;

use wgpu::util::DeviceExt;

use super::cache::{FillBuffers, Pipelines};
use crate::error::{Error, Result};

/// A headless GPU device, created once and used for any number of renders.
pub struct Gpu {
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    pub(super) msaa4: bool,
    pub(super) uniform_layout: wgpu::BindGroupLayout,
    pub(super) fill_shader: wgpu::ShaderModule,
    pub(super) line_shader: wgpu::ShaderModule,
    /// Compiled (fill, lines) pipelines per sample count: compiling is the slow part on a
    /// software driver, so it happens once.
    pub(super) pipelines: std::sync::Mutex<Vec<(u32, Arc<Pipelines>)>>,
    adapter: wgpu::Adapter,
    /// The last model's fill buffers.
    pub(super) fill_cache: std::sync::Mutex<Option<FillBuffers>>,
}

/// One display handle shared by the instances tried in turn.
#[derive(Debug)]
struct SharedDisplay(std::sync::Arc<dyn wgpu::wgt::WgpuHasDisplayHandle>);

impl wgpu::rwh::HasDisplayHandle for SharedDisplay {
    fn display_handle(
        &self,
    ) -> std::result::Result<wgpu::rwh::DisplayHandle<'_>, wgpu::rwh::HandleError> {
        self.0.display_handle()
    }
}

/// The message for "no adapter", with what to install.
const NO_ADAPTER: &str =
    "no GPU adapter found (Vulkan, Metal, DX12 or OpenGL); on Debian install Mesa's \
     software Vulkan driver with `apt-get install mesa-vulkan-drivers libvulkan1` \
     (or `libegl1 libgl1-mesa-dri` for OpenGL)";

/// The colour target's format: the shader's values reach the PNG unchanged.
pub(super) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The depth buffer's format.
pub(super) const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl Gpu {
    /// Opens the first suitable adapter. Backends come from `WGPU_BACKEND` when set
    /// (e.g. `vulkan`, `gl`), else all: Vulkan (lavapipe on machines without a GPU),
    /// Metal, DX12, then OpenGL as the fallback.
    pub fn new() -> Result<Gpu> {
        pollster::block_on(Self::open(None, &|_| Ok(None))).map(|(gpu, _)| gpu)
    }

    /// Opens an adapter that can present to a window: `display` is the windowing
    /// system's display (winit's `OwnedDisplayHandle`), `surface` makes the window's
    /// surface on a candidate instance. Backends are tried as in [`Gpu::new`].
    pub fn for_window(
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
        surface: &dyn Fn(&wgpu::Instance) -> Result<wgpu::Surface<'static>>,
    ) -> Result<(Gpu, wgpu::Surface<'static>)> {
        let (gpu, surface) =
            pollster::block_on(Self::open(Some(display), &|i| surface(i).map(Some)))?;
        let surface = surface.ok_or_else(|| Error::Gpu("no window surface".into()))?;
        Ok((gpu, surface))
    }

    /// Opens the adapter [`Gpu::choose_adapter`] finds, its device and queue, and
    /// compiles the shaders.
    async fn open(
        display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>,
        make_surface: &dyn Fn(&wgpu::Instance) -> Result<Option<wgpu::Surface<'static>>>,
    ) -> Result<(Gpu, Option<wgpu::Surface<'static>>)> {
        let (adapter, surface) = Self::choose_adapter(display, make_surface).await?;
        let info = adapter.get_info();
        let msaa4 = adapter
            .get_texture_format_features(FORMAT)
            .flags
            .sample_count_supported(4)
            && adapter
                .get_texture_format_features(DEPTH)
                .flags
                .sample_count_supported(4);
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("linework"),
                required_features: wgpu::Features::empty(),
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| Error::Gpu(format!("cannot open the GPU device on {}: {e}", info.name)))?;
        let fill_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("fill"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/fill.wgsl").into()),
        });
        let line_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lines"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/lines.wgsl").into()),
        });
        let uniform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        Ok((
            Gpu {
                device,
                queue,
                info,
                msaa4,
                uniform_layout,
                fill_shader,
                line_shader,
                pipelines: Default::default(),
                adapter,
                fill_cache: Default::default(),
            },
            surface,
        ))
    }

    /// The adapter of the first backends that have one (see [`Gpu::new`]), with the
    /// window's surface made on its instance.
    async fn choose_adapter(
        display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>,
        make_surface: &dyn Fn(&wgpu::Instance) -> Result<Option<wgpu::Surface<'static>>>,
    ) -> Result<(wgpu::Adapter, Option<wgpu::Surface<'static>>)> {
        let display: Option<std::sync::Arc<dyn wgpu::wgt::WgpuHasDisplayHandle>> =
            display.map(Into::into);
        let instance = |backends: Option<wgpu::Backends>| {
            let mut desc = match &display {
                Some(d) => wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
                    SharedDisplay(d.clone()),
                )),
                None => wgpu::InstanceDescriptor::new_without_display_handle_from_env(),
            };
            if let Some(b) = backends {
                desc.backends = b;
            }
            wgpu::Instance::new(desc)
        };
        // An adapter on one instance, with the window's surface made on it.
        let try_instance = |backends: Option<wgpu::Backends>| async move {
            let instance = instance(backends);
            let surface = make_surface(&instance).ok().flatten();
            let options = wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                compatible_surface: surface.as_ref(),
                ..Default::default()
            };
            let adapter = instance.request_adapter(&options).await.ok()?;
            Some((adapter, surface))
        };
        let found = if std::env::var_os("WGPU_BACKEND").is_some() {
            try_instance(None).await
        } else {
            // Vulkan, Metal or DX12 first; OpenGL only when none of them has an adapter
            // (probing GL is slow and noisy on headless machines).
            match try_instance(Some(wgpu::Backends::PRIMARY)).await {
                Some(a) => Some(a),
                None => try_instance(Some(wgpu::Backends::GL)).await,
            }
        };
        let (adapter, surface) = match found {
            Some((a, s)) => (Some(a), s),
            None => (None, None),
        };
        let adapter = adapter.ok_or_else(|| Error::Gpu(NO_ADAPTER.to_owned()))?;
        Ok((adapter, surface))
    }

    /// Whether 4× MSAA is available.
    pub fn supports_msaa4(&self) -> bool {
        self.msaa4
    }

    /// The device, for callers that draw more with it (the viewer's window).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue of [`Gpu::device`].
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The wgpu adapter (e.g. to ask a window surface for its formats).
    pub fn wgpu_adapter(&self) -> &wgpu::Adapter {
        &self.adapter
    }

    /// The adapter's name and backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub fn adapter(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }

    /// A buffer holding `contents`.
    pub(super) fn buffer(
        &self,
        label: &str,
        contents: &[u8],
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
    }

    /// A uniform buffer with `contents` and its bind group (binding 0).
    pub(super) fn uniforms(&self, label: &str, contents: &[u8]) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = self.buffer(label, contents, wgpu::BufferUsages::UNIFORM);
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.uniform_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        (buffer, bind)
    }

    /// Waits until the GPU has done all that was submitted.
    pub(super) fn wait(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu(format!("GPU error: {e}")))
    }
}
