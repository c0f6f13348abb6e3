//! Raster output on the GPU (feature `gpu`): a Gooch cool-to-warm tone fill of the mesh
//! with the [`Drawing`]'s exact vector lines on top, in one image whose lines match the
//! SVG of `draw` pixel for pixel.
//!
//! Headless wgpu: an offscreen colour target and depth buffer; pass 1 draws the fill,
//! pass 2 the polylines, stroked on the CPU with lyon's `StrokeTessellator` (round caps
//! and joins, the SVG's widths) and drawn without a depth test — their visibility is
//! already exact, so there is no z-fighting and no offset. The image is read back with
//! rows padded to 256 bytes.
//!
//! **Tone.** After Gooch et al. 1998, "A Non-Photorealistic Lighting Model for Automatic
//! Technical Illustration": k_cool = k_blue + α·k_d, k_warm = k_yellow + β·k_d,
//! t = (1 + l·n)/2, I = t·k_warm + (1 − t)·k_cool, so that the *warm* tone faces the light
//! as the paper intends (its printed equation swaps the two). The formula works on the
//! colour values as given in hex (0–1 per channel) and its result is written to the PNG
//! unchanged (the target is `Rgba8Unorm`, not sRGB): with the defaults the mid-tone at
//! l·n = 0 is exactly #999999.

use std::sync::Arc;
use std::time::Instant;

use glam::{Mat4, Vec3, Vec4};
use lyon::math::point;
use lyon::tessellation::{
    BuffersBuilder, LineCap, LineJoin, StrokeOptions, StrokeTessellator, StrokeVertex,
    VertexBuffers,
};
use wgpu::util::DeviceExt;

use crate::camera::{Camera, Projection};
use crate::drawing::Drawing;
use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::output::SvgOptions;
use crate::util::ms;

/// What fills the triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Fill {
    /// Gooch cool-to-warm tone (the default).
    #[default]
    Gooch,
    /// k_d · max(0, l·n).
    Diffuse,
    /// The normal map (n · 0.5 + 0.5).
    Normals,
    /// Linearised depth, near white, far black.
    Depth,
    /// No fill: only the lines on the background.
    None,
}

/// Which normals shade the fill.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// Face normals (the default).
    #[default]
    Flat,
    /// Vertex normals averaged over the faces around each corner that meet it at less
    /// than the crease angle (so creases stay sharp).
    Smooth,
}

/// Direction of the light.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Light {
    /// The camera's right axis (the default): every view shows the whole ramp.
    #[default]
    CameraRight,
    /// A direction toward the light, in the mesh's coordinates.
    Direction(Vec3),
}

/// Tone-fill options. Defaults as in the paper's illustrations: cool #000066 (b = 0.4),
/// warm #666600 (y = 0.4), α = 0.2, β = 0.6, k_d = #ffffff.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneOptions {
    /// Fill mode. Default: Gooch.
    pub fill: Fill,
    /// k_blue. Default: #000066.
    pub cool: [f32; 3],
    /// k_yellow. Default: #666600.
    pub warm: [f32; 3],
    /// α. Default: 0.2.
    pub alpha: f32,
    /// β. Default: 0.6.
    pub beta: f32,
    /// k_d. Default: #ffffff.
    pub base: [f32; 3],
    /// Light direction. Default: the camera's right axis.
    pub light: Light,
    /// Flat or smooth normals. Default: flat.
    pub shading: Shading,
    /// Crease angle that bounds smoothing (degrees). Default: 40.
    pub crease_angle_deg: f32,
    /// Faces take their material's diffuse colour (OBJ `Kd`, glTF base colour) as k_d
    /// where the file gives one; `base` is the rest's. Default: true.
    pub material_colors: bool,
}

impl Default for ToneOptions {
    fn default() -> Self {
        ToneOptions {
            fill: Fill::Gooch,
            cool: [0.0, 0.0, 0x66 as f32 / 255.0],
            warm: [0x66 as f32 / 255.0, 0x66 as f32 / 255.0, 0.0],
            alpha: 0.2,
            beta: 0.6,
            base: [1.0; 3],
            light: Light::CameraRight,
            shading: Shading::Flat,
            crease_angle_deg: 40.0,
            material_colors: true,
        }
    }
}

impl ToneOptions {
    /// (k_cool, k_warm) as the shader uses them.
    pub fn cool_warm(&self) -> ([f32; 3], [f32; 3]) {
        self.cool_warm_for(self.base)
    }

    /// (k_cool, k_warm) for a face of diffuse colour `kd`.
    pub fn cool_warm_for(&self, kd: [f32; 3]) -> ([f32; 3], [f32; 3]) {
        let kd = Vec3::from(kd);
        let cool = Vec3::from(self.cool) + self.alpha * kd;
        let warm = Vec3::from(self.warm) + self.beta * kd;
        (cool.to_array(), warm.to_array())
    }

    /// The tone for a given l·n, as the shader computes it (before 8-bit rounding).
    pub fn gooch(&self, l_dot_n: f32) -> [f32; 3] {
        let (cool, warm) = self.cool_warm();
        let t = (1.0 + l_dot_n) * 0.5;
        (t * Vec3::from(warm) + (1.0 - t) * Vec3::from(cool)).to_array()
    }
}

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

/// An RGBA8 image, rows top to bottom, not premultiplied.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// PNG bytes of the image.
    pub fn to_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_compression(png::Compression::Fast);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("writing to a Vec cannot fail");
            w.write_image_data(&self.rgba)
                .expect("the buffer has the image's size");
        }
        out
    }
}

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
    /// [`ToneOptions::material_colors`] asks for them.
    pub materials: Option<Materials<'a>>,
}

/// Per triangle its material, and per material its colour (where it has one).
pub type Materials<'a> = (&'a [u32], &'a [Option<[f32; 3]>]);

/// A run of fill vertices (or indices) of one k_d: start, count, colour (`None`: base).
type Run = (u32, u32, Option<[f32; 3]>);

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
    fn has_colors(&self) -> bool {
        self.materials
            .is_some_and(|(tm, colors)| colors.iter().any(Option::is_some) && !tm.is_empty())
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

/// The pipelines for one sample count: smooth fill, lines, flat fill.
type Pipelines = (
    wgpu::RenderPipeline,
    wgpu::RenderPipeline,
    wgpu::RenderPipeline,
);

/// A headless GPU device, created once and used for any number of renders.
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    msaa4: bool,
    uniform_layout: wgpu::BindGroupLayout,
    fill_shader: wgpu::ShaderModule,
    line_shader: wgpu::ShaderModule,
    /// Compiled (fill, lines) pipelines per sample count: compiling is the slow part on a
    /// software driver, so it happens once.
    pipelines: std::sync::Mutex<Vec<(u32, Arc<Pipelines>)>>,
    adapter: wgpu::Adapter,
    /// The last model's fill buffers.
    fill_cache: std::sync::Mutex<Option<FillBuffers>>,
}

/// A model's fill on the GPU, with what it was made for (model id, flat, crease bits).
#[derive(Clone)]
struct FillBuffers {
    key: (u64, bool, u32, bool),
    vertices: wgpu::Buffer,
    indices: Option<wgpu::Buffer>,
    count: u32,
    /// Runs of vertices (or indices) drawn with one k_d: start, count, colour (`None`:
    /// the base colour). One run of everything without material colours.
    runs: Vec<Run>,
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

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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

    async fn open(
        display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>,
        make_surface: &dyn Fn(&wgpu::Instance) -> Result<Option<wgpu::Surface<'static>>>,
    ) -> Result<(Gpu, Option<wgpu::Surface<'static>>)> {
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

    fn pipelines_for(&self, samples: u32) -> Arc<Pipelines> {
        let mut cache = self.pipelines.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, p)) = cache.iter().find(|(n, _)| *n == samples) {
            return p.clone();
        }
        let multisample = wgpu::MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let depth = Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        });
        let fill = self.pipeline(
            "fill",
            &self.fill_shader,
            ("vs_main", "fs_main"),
            &[wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            }],
            depth.clone(),
            multisample,
        );
        let flat = self.pipeline(
            "fill flat",
            &self.fill_shader,
            ("vs_flat", "fs_flat"),
            &[wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            }],
            depth,
            multisample,
        );
        let lines = self.pipeline(
            "lines",
            &self.line_shader,
            ("vs_main", "fs_main"),
            &[wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4],
            }],
            None,
            multisample,
        );
        let p = Arc::new((fill, lines, flat));
        cache.push((samples, p.clone()));
        p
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
        let samples = match options.msaa {
            1 => 1,
            4 if self.msaa4 => 4,
            4 => {
                return Err(Error::Option(format!(
                    "{} does not support 4× MSAA; use --msaa 1",
                    self.adapter()
                )))
            }
            n => {
                return Err(Error::Option(format!(
                    "--msaa {n}: only 1 and 4 are supported"
                )))
            }
        };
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
            texture(
                "msaa",
                FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
        });
        let msaa_view = msaa.as_ref().map(|t| t.create_view(&Default::default()));
        let target = msaa_view.as_ref().unwrap_or(&resolved_view);
        let depth = texture(
            "depth",
            DEPTH,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth_view = depth.create_view(&Default::default());
        let clear = match options.background {
            Some([r, g, b]) => wgpu::Color {
                r: r as f64,
                g: g as f64,
                b: b as f64,
                a: 1.0,
            },
            None => wgpu::Color::TRANSPARENT,
        };
        let pipelines = self.pipelines_for(samples);

        // Pass 1: the fill.
        let t = Instant::now();
        let mut encoder = device.create_command_encoder(&Default::default());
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
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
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
            // One bind group per material colour (k_cool and k_warm follow k_d).
            let run_binds: Vec<_> = buffers
                .iter()
                .flat_map(|b| &b.runs)
                .map(|&(_, _, color)| {
                    color.map(|kd| {
                        let (cool, warm) = options.tone.cool_warm_for(kd);
                        let u = FillUniforms {
                            cool: Vec3::from(cool).extend(1.0).to_array(),
                            warm: Vec3::from(warm).extend(1.0).to_array(),
                            base: Vec3::from(kd).extend(1.0).to_array(),
                            ..uniforms
                        };
                        self.uniforms("fill material", bytemuck::bytes_of(&u))
                    })
                })
                .collect();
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
        self.wait()?;
        timings.fill = ms(t.elapsed());

        // Pass 2: the lines (and the MSAA resolve).
        let t = Instant::now();
        let (line_vertices, line_indices) = match drawing {
            Some(d) if options.lines => stroke_lines(d, options),
            _ => (Vec::new(), Vec::new()),
        };
        timings.tessellate = ms(t.elapsed());
        let t = Instant::now();
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let size = [w as f32, h as f32, 0.0, 0.0];
            let (_ubuf, bind) = self.uniforms("lines", bytemuck::cast_slice(&size));
            let pipeline = &pipelines.1;
            let buffers = (!line_indices.is_empty()).then(|| {
                (
                    self.buffer(
                        "line vertices",
                        bytemuck::cast_slice(&line_vertices),
                        wgpu::BufferUsages::VERTEX,
                    ),
                    self.buffer(
                        "line indices",
                        bytemuck::cast_slice(&line_indices),
                        wgpu::BufferUsages::INDEX,
                    ),
                )
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lines"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: msaa_view.as_ref().map(|_| &resolved_view),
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
                pass.draw_indexed(0..line_indices.len() as u32, 0, 0..1);
            }
        }
        self.queue.submit([encoder.finish()]);
        self.wait()?;
        timings.lines = ms(t.elapsed());

        Ok((Frame { texture: resolved }, timings))
    }

    /// Copies a frame back to the CPU, rows padded to 256 bytes on the way.
    pub fn read_back(&self, frame: &Frame) -> Result<Image> {
        let resolved = &frame.texture;
        let (w, h) = (resolved.width(), resolved.height());
        let extent = resolved.size();
        let device = &self.device;
        let row = w * 4;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            extent,
        );
        self.queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|_| Error::Gpu("the GPU never answered the readback".into()))?
            .map_err(|e| Error::Gpu(format!("cannot read the image back: {e}")))?;
        let mut rgba = Vec::with_capacity((row * h) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("cannot read the image back: {e}")))?;
            for y in 0..h as usize {
                rgba.extend_from_slice(
                    &data[y * padded as usize..y * padded as usize + row as usize],
                );
            }
        }
        readback.unmap();
        Ok(Image {
            width: w,
            height: h,
            rgba,
        })
    }

    /// The fill's vertex (and index) buffers for `model`: uploaded once and kept while
    /// the same model is drawn with the same shading (the viewer draws many frames of
    /// one model; the dragon's are 15 MB).
    fn fill_buffers(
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

    fn buffer(&self, label: &str, contents: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
    }

    /// A uniform buffer with `contents` and its bind group (binding 0).
    fn uniforms(&self, label: &str, contents: &[u8]) -> (wgpu::Buffer, wgpu::BindGroup) {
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

    fn wait(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu(format!("GPU error: {e}")))
    }

    fn pipeline(
        &self,
        label: &str,
        shader: &wgpu::ShaderModule,
        (vs, fs): (&str, &str),
        buffers: &[wgpu::VertexBufferLayout],
        depth_stencil: Option<wgpu::DepthStencilState>,
        multisample: wgpu::MultisampleState,
    ) -> wgpu::RenderPipeline {
        let layout = self
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&self.uniform_layout)],
                immediate_size: 0,
            });
        let buffers: Vec<Option<wgpu::VertexBufferLayout>> =
            buffers.iter().cloned().map(Some).collect();
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil,
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: FORMAT,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FillUniforms {
    clip: [[f32; 4]; 4],
    eye: [f32; 4],
    forward: [f32; 4],
    light: [f32; 4],
    cool: [f32; 4],
    warm: [f32; 4],
    base: [f32; 4],
    mode: [u32; 4],
}

/// The matrix from the mesh's centred frame to clip space that lands every point on the
/// pixel [`Camera::project`] gives it (x/W·2 − 1, 1 − y/H·2), with depth in [0, 1] over
/// the model's depth range.
pub fn clip_matrix(camera: &Camera, near: f32, far: f32) -> Mat4 {
    let (w, h) = (camera.width as f32, camera.height as f32);
    let (r, u, f) = (camera.right, camera.true_up, camera.forward);
    let c = camera.center_px;
    let s = camera.scale;
    // Rows over (x, y, z, 1).
    let (rx, ry, rz, rw) = match camera.projection {
        Projection::Orthographic => {
            let o = camera.target;
            // px = c.x + s·r·(p − o); ndc_x = 2 px / w − 1.
            let rx = (r * (2.0 * s / w)).extend(2.0 * (c.x - s * r.dot(o)) / w - 1.0);
            // py = c.y − s·u·(p − o); ndc_y = 1 − 2 py / h.
            let ry = (u * (2.0 * s / h)).extend(1.0 - 2.0 * (c.y + s * u.dot(o)) / h);
            // depth = f·(p − eye); z = (depth − near) / (far − near).
            let k = 1.0 / (far - near);
            let rz = (f * k).extend(-(f.dot(camera.eye) + near) * k);
            (rx, ry, rz, Vec4::new(0.0, 0.0, 0.0, 1.0))
        }
        Projection::Perspective { .. } => {
            let e = camera.eye;
            // With zv = f·(p − e): clip_x = (2/w)(c.x·zv + s·xv) − zv, w_clip = zv.
            let zv = f.extend(-f.dot(e));
            let xv = r.extend(-r.dot(e));
            let yv = u.extend(-u.dot(e));
            let rx = (zv * c.x + xv * s) * (2.0 / w) - zv;
            let ry = zv - (zv * c.y - yv * s) * (2.0 / h);
            // z_ndc = far (zv − near) / ((far − near) zv).
            let k = far / (far - near);
            let rz = zv * k - Vec4::new(0.0, 0.0, 0.0, near * k);
            (rx, ry, rz, zv)
        }
    };
    Mat4::from_cols(rx, ry, rz, rw).transpose()
}

fn fill_uniforms(
    positions: &[Vec3],
    diagonal: f64,
    camera: &Camera,
    tone: &ToneOptions,
) -> FillUniforms {
    // Depth range of the model along the view direction, padded.
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &p in positions {
        let d = camera.depth(p);
        lo = lo.min(d);
        hi = hi.max(d);
    }
    // Padded relative to the model size too: a flat model seen face-on has no depth
    // range, and its depth must still sit well inside [near, far] in f32.
    let pad = (hi - lo) * 0.01 + 1e-3 * diagonal as f32;
    let near = match camera.projection {
        Projection::Perspective { .. } => (lo - pad).max(crate::camera::NEAR_REL * diagonal as f32),
        Projection::Orthographic => lo - pad,
    };
    let far = hi + pad;
    let light = match tone.light {
        Light::CameraRight => camera.right,
        Light::Direction(d) => d.normalize_or(camera.right),
    };
    let (cool, warm) = tone.cool_warm();
    let mode = match tone.fill {
        Fill::Gooch | Fill::None => 0,
        Fill::Diffuse => 1,
        Fill::Normals => 2,
        Fill::Depth => 3,
    };
    FillUniforms {
        clip: clip_matrix(camera, near, far).to_cols_array_2d(),
        eye: camera
            .eye
            .extend(if camera.is_perspective() { 1.0 } else { 0.0 })
            .to_array(),
        forward: camera.forward.extend(lo).to_array(),
        light: light.extend(hi - lo).to_array(),
        cool: Vec3::from(cool).extend(1.0).to_array(),
        warm: Vec3::from(warm).extend(1.0).to_array(),
        base: Vec3::from(tone.base).extend(1.0).to_array(),
        mode: [mode, 0, 0, 0],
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

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct LineVertex {
    pos: [f32; 2],
    color: [f32; 4],
}

/// Strokes the drawing's polylines like the SVG does: hidden lines first (dashed or
/// grey), then creases, boundaries and silhouettes, with the SVG's widths.
fn stroke_lines(drawing: &Drawing, options: &RenderOptions) -> (Vec<LineVertex>, Vec<u32>) {
    let mut buffers: VertexBuffers<LineVertex, u32> = VertexBuffers::new();
    let mut tess = StrokeTessellator::new();
    let svg = &options.svg;
    let rgba = |c: [f32; 3]| Vec3::from(c).extend(1.0).to_array();
    let ink = rgba(svg.hidden_color);
    let grey = [0.5019608, 0.5019608, 0.5019608, 1.0];
    let mut stroke = |points: &[[f32; 2]], closed: bool, width: f32, color: [f32; 4]| {
        let pts: Vec<_> = points.iter().map(|p| point(p[0], p[1])).collect();
        let opts = StrokeOptions::default()
            .with_line_width(width)
            .with_line_join(LineJoin::Round)
            .with_line_cap(LineCap::Round)
            .with_tolerance(0.05);
        let _ = tess.tessellate_polygon(
            lyon::path::Polygon {
                points: &pts,
                closed,
            },
            &opts,
            &mut BuffersBuilder::new(&mut buffers, |v: StrokeVertex| LineVertex {
                pos: v.position().to_array(),
                color,
            }),
        );
    };
    let hw = svg.hidden_width;
    for p in drawing.polylines.iter().filter(|p| !p.visible) {
        match svg.hidden {
            HiddenLines::Hide => {}
            HiddenLines::Show => stroke(&p.points, p.closed, hw, grey),
            HiddenLines::Dashed => {
                for dash in dashes(&p.points, p.closed, hw * 4.0, hw * 3.0) {
                    stroke(&dash, false, hw, ink);
                }
            }
        }
    }
    for kind in LineKind::DRAW_ORDER {
        for p in drawing
            .polylines
            .iter()
            .filter(|p| p.visible && p.kind == kind)
        {
            stroke(&p.points, p.closed, svg.width(kind), rgba(svg.color(kind)));
        }
    }
    (buffers.vertices, buffers.indices)
}

/// Splits a polyline into dashes `on` long with gaps `off` long, as SVG's
/// `stroke-dasharray` does (the pattern runs on across vertices).
pub fn dashes(points: &[[f32; 2]], closed: bool, on: f32, off: f32) -> Vec<Vec<[f32; 2]>> {
    let mut pts: Vec<glam::Vec2> = points.iter().map(|&p| p.into()).collect();
    if closed && pts.len() > 2 {
        pts.push(pts[0]);
    }
    let mut out = Vec::new();
    let mut current: Vec<[f32; 2]> = Vec::new();
    let (mut drawing, mut left) = (true, on);
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut seg = a.distance(b);
        while seg > 0.0 {
            if drawing && current.is_empty() {
                current.push(a.to_array());
            }
            let step = seg.min(left);
            let p = a + (b - a) * (step / seg);
            if drawing {
                current.push(p.to_array());
            }
            left -= step;
            seg -= step;
            a = p;
            if left <= 0.0 {
                if drawing {
                    out.push(std::mem::take(&mut current));
                }
                drawing = !drawing;
                left = if drawing { on } else { off };
            }
        }
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_mid_tone_is_999999() {
        let t = ToneOptions::default().gooch(0.0);
        for c in t {
            assert!((c * 255.0 - 153.0).abs() < 1e-3, "{t:?}");
        }
        // Warm faces the light.
        let lit = ToneOptions::default().gooch(1.0);
        assert!(lit[0] > lit[2]);
    }

    #[test]
    fn dashes_follow_the_pattern() {
        let d = dashes(&[[0.0, 0.0], [10.0, 0.0]], false, 3.0, 2.0);
        let lens: Vec<f32> = d.iter().map(|p| p.last().unwrap()[0] - p[0][0]).collect();
        assert_eq!(lens, vec![3.0, 3.0]);
        assert_eq!(d[1][0][0], 5.0);
    }
}
