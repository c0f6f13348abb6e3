//! `linework view` (feature `viewer`): a window that orbits a model and keeps its exact
//! lines over the tone fill while the camera moves.
//!
//! * **Frames** are drawn by [`Gpu::render_frame`], the very code of `render`, into an
//!   offscreen image that is copied to the window pixel for pixel; a screenshot is that
//!   image read back, so it matches `linework render` with the same flags and size.
//! * **Lines** are computed on a worker thread from the prepared [`Model`] whenever the
//!   camera or a line option changes; the window never waits for them. Requests carry a
//!   number, the worker takes only the latest, and lines of another camera are never
//!   drawn as if they were exact: while the camera moves, the last lines are shown
//!   *reprojected* from their 3D points through the current camera, in grey, and with
//!   one sample per pixel; once the exact lines of the resting camera arrive, they replace
//!   them, in black, with the full sample count.
//! * **Start-up**: the window opens at once, the mesh is loaded and prepared on a thread
//!   (the title says so), the fill appears when the model is ready, the lines after.

mod export;
mod orbit;
mod panel;
pub mod script;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, ModifiersState, NamedKey};
use winit::window::{Window, WindowId};

use crate::camera::{Camera, CameraOptions, ViewPreset};
use crate::drawing::Drawing;
use crate::drawing::HiddenLines;
use crate::drawing::LineKind;
use crate::error::{Error, Result};
use crate::gpu::{Fill, Gpu, RenderOptions};
use crate::lines::contour::Contours;
use crate::mesh::weld::{WeldOptions, WeldedMesh};
use crate::model::{LineOptions, Model};
pub use orbit::Orbit;
use script::Command;

/// Everything `linework view` is started with.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// The starting camera; its size is the window's inner size.
    pub camera: CameraOptions,
    /// Lines.
    pub lines: LineOptions,
    /// Welding.
    pub weld: WeldOptions,
    /// Tone fill and raster options.
    pub render: RenderOptions,
    /// Commands to run as window events, with their lines, and the file they came from.
    pub script: Option<(PathBuf, Vec<(usize, Command)>)>,
    /// Print frame and line-latency statistics at exit.
    pub timings: bool,
    /// Where `Ctrl+S` writes (default: beside the model).
    pub out_dir: Option<PathBuf>,
}

/// Opens the window on `mesh` and runs until it is closed (or the script quits).
pub fn run(mesh: &Path, options: ViewOptions) -> Result<()> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err(Error::View(
            "no display: neither DISPLAY nor WAYLAND_DISPLAY is set (on a machine without \
             a screen, run it under `xvfb-run -a`)"
                .into(),
        ));
    }
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| Error::View(format!("cannot open a window: {e}")))?;
    let proxy = event_loop.create_proxy();
    {
        let (proxy, path, weld) = (proxy.clone(), mesh.to_owned(), options.weld);
        std::thread::spawn(move || {
            let preview = proxy.clone();
            let model = Model::open_with(&path, &weld, |welded| {
                let _ = preview.send_event(UserEvent::Welded(Arc::new(welded.clone())));
            })
            .map(Arc::new);
            let _ = proxy.send_event(UserEvent::Model(model));
        });
    }
    let mut app = App::new(mesh, options, proxy);
    event_loop
        .run_app(&mut app)
        .map_err(|e| Error::View(format!("the window failed: {e}")))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if app.options.timings {
        app.stats.print();
    }
    Ok(())
}

/// What the threads tell the window.
enum UserEvent {
    /// The mesh is loaded and welded: its fill can be shown while the model is prepared.
    Welded(Arc<WeldedMesh>),
    /// The model is ready (or failed to load).
    Model(Result<Arc<Model>>),
    /// Lines for request `id`, and how long they took.
    Lines(u64, Box<Drawing>, Duration),
}

/// A request to the line worker.
struct Request {
    id: u64,
    camera: Camera,
    lines: LineOptions,
}

/// The window, its GPU and what it shows.
struct Screen {
    window: Arc<Window>,
    gpu: Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    blit: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    panel: panel::Panel,
}

struct App {
    started: Instant,
    mesh: PathBuf,
    title: String,
    options: ViewOptions,
    proxy: EventLoopProxy<UserEvent>,
    screen: Option<Screen>,
    model: Option<Arc<Model>>,
    /// The welded mesh, shown (its fill) until the model is ready, with its buffer id.
    preview: Option<(Arc<WeldedMesh>, u64)>,
    orbit: Orbit,
    worker: Option<mpsc::Sender<Request>>,
    /// The latest request, and when the camera last changed.
    latest: u64,
    changed: Instant,
    /// The newest lines received: their request and the drawing.
    lines: Option<(u64, Drawing)>,
    /// Draw the lines at all (E).
    show_lines: bool,
    /// FPS mode (Tab): the mouse looks about the eye, W A S D Space Ctrl move it.
    fps: bool,
    /// The model's dihedral histogram and suggested crease angle, for the panel.
    histogram: (Vec<usize>, Option<f32>),
    drag: Option<(MouseButton, winit::dpi::PhysicalPosition<f64>)>,
    /// The last left click, for telling double clicks.
    last_click: Option<(Instant, winit::dpi::PhysicalPosition<f64>)>,
    cursor: winit::dpi::PhysicalPosition<f64>,
    modifiers: ModifiersState,
    script: Vec<(usize, Command)>,
    script_file: Option<PathBuf>,
    /// A script command changed the picture: the next one waits for it to be shown, as
    /// real input arrives between frames.
    script_frame_pending: bool,
    error: Option<Error>,
    stats: Stats,
}

/// Frame and line timings for `--timings`.
#[derive(Default)]
struct Stats {
    /// From the start to the first fill on screen, and to the first exact lines.
    first_fill_ms: Option<f64>,
    first_lines_ms: Option<f64>,
    /// Frames drawn while lines were being computed (drafts), and the others.
    frames_ms: Vec<f64>,
    resting_ms: Vec<f64>,
    last_frame_ms: f64,
    /// From the camera's last change to its exact lines on screen.
    latencies_ms: Vec<f64>,
    /// The per-view time of each exact drawing.
    lines_ms: Vec<f64>,
}

impl Stats {
    fn print(&mut self) {
        let summary = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            match (v.get(v.len() / 2), v.last()) {
                (Some(m), Some(w)) => format!("median {m:.1} ms, worst {w:.1} ms"),
                _ => "none".to_owned(),
            }
        };
        let opt = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.0} ms"));
        eprintln!(
            "linework view: fill shown after {}, exact lines after {}; {} frames while lines were computed ({}), {} with exact lines ({}); lines exact after the camera rests: {}; per view: {}",
            opt(self.first_fill_ms),
            opt(self.first_lines_ms),
            self.frames_ms.len(),
            summary(&mut self.frames_ms),
            self.resting_ms.len(),
            summary(&mut self.resting_ms),
            summary(&mut self.latencies_ms),
            summary(&mut self.lines_ms)
        );
    }
}

impl App {
    fn new(mesh: &Path, options: ViewOptions, proxy: EventLoopProxy<UserEvent>) -> App {
        let (script_file, script) = match &options.script {
            Some((f, s)) => (Some(f.clone()), s.clone()),
            None => (None, Vec::new()),
        };
        App {
            started: Instant::now(),
            mesh: mesh.to_owned(),
            title: format!(
                "{} — linework",
                mesh.file_name().unwrap_or_default().to_string_lossy()
            ),
            orbit: Orbit::new(options.camera.clone()),
            show_lines: options.render.lines,
            fps: false,
            histogram: (Vec::new(), None),
            options,
            proxy,
            screen: None,
            model: None,
            preview: None,
            worker: None,
            latest: 0,
            changed: Instant::now(),
            lines: None,
            drag: None,
            last_click: None,
            cursor: Default::default(),
            modifiers: ModifiersState::empty(),
            script,
            script_file,
            script_frame_pending: false,
            error: None,
            stats: Stats::default(),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    /// The camera as the window shows it now (the window's size).
    fn camera(&self) -> Option<Result<Camera>> {
        let model = self.model.as_ref()?;
        Some(self.orbit.camera(model))
    }

    /// Asks the worker for the lines of the current camera and line options.
    fn request_lines(&mut self) {
        self.changed = Instant::now();
        let (Some(worker), Some(Ok(camera))) = (&self.worker, self.camera()) else {
            return;
        };
        self.latest += 1;
        let _ = worker.send(Request {
            id: self.latest,
            camera,
            lines: self.options.lines,
        });
        if let Some(s) = &self.screen {
            s.window.request_redraw();
        }
    }

    /// Whether the lines on screen are the exact lines of the current camera.
    fn exact(&self) -> bool {
        self.model.is_some()
            && self
                .lines
                .as_ref()
                .is_some_and(|(id, _)| *id == self.latest)
    }

    fn redraw(&self) {
        if let Some(s) = &self.screen {
            s.window.request_redraw();
        }
    }

    /// Renders the current frame offscreen: `render`'s own pipeline and options, with the
    /// exact lines when they are there, else the last lines reprojected and grey.
    fn frame(&self, full_quality: bool) -> Option<Result<crate::gpu::Frame>> {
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

    fn present(&mut self) -> Result<()> {
        let t = Instant::now();
        let Some(frame) = self.frame(false).transpose()? else {
            return Ok(());
        };
        let Some(screen) = &self.screen else {
            return Ok(());
        };
        let target = match screen.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            _ => {
                screen
                    .surface
                    .configure(screen.gpu.device(), &screen.config);
                return Ok(());
            }
        };
        let device = screen.gpu.device();
        let source = frame.texture.create_view(&Default::default());
        let scale = [
            frame.texture.width() as f32 / screen.config.width as f32,
            frame.texture.height() as f32 / screen.config.height as f32,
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
            layout: &screen.blit_layout,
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
            pass.set_pipeline(&screen.blit);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3, 0..1);
        }
        screen.gpu.queue().submit([encoder.finish()]);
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

    /// A key, named as in the key table (`G`, `shift+]`, `ctrl+1`, `ArrowLeft`).
    fn key(&mut self, event_loop: &ActiveEventLoop, name: &str) -> Result<()> {
        let lower = name.to_ascii_lowercase();
        let (mods, key) = match lower.rsplit_once('+') {
            Some((m, k)) if !k.is_empty() => (m.to_owned(), k.to_owned()),
            _ => (String::new(), lower.clone()),
        };
        let (shift, ctrl) = (mods.contains("shift"), mods.contains("ctrl"));
        if self.fps {
            let fast = if shift { 4.0 } else { 1.0 };
            let step = match key.as_str() {
                "w" => Some((1.0, 0.0, 0.0)),
                "s" if !ctrl => Some((-1.0, 0.0, 0.0)),
                "a" => Some((0.0, -1.0, 0.0)),
                "d" => Some((0.0, 1.0, 0.0)),
                "space" | " " => Some((0.0, 0.0, 1.0)),
                "control" => Some((0.0, 0.0, -1.0)),
                _ => None,
            };
            if let (Some((f, r, u)), Some(model)) = (step, self.model.clone()) {
                self.orbit.walk(&model, f * fast, r * fast, u * fast)?;
                self.request_lines();
                return Ok(());
            }
        }
        let tone = &mut self.options.render.tone;
        let mut lines_changed = false;
        match key.as_str() {
            "g" => tone.fill = Fill::Gooch,
            "f" => tone.fill = Fill::Diffuse,
            "u" => tone.fill = Fill::Normals,
            "i" => tone.fill = Fill::Depth,
            "n" => tone.fill = Fill::None,
            "e" => self.show_lines = !self.show_lines,
            "h" => {
                self.options.lines.kinds = self.options.lines.kinds.toggled(LineKind::Crease);
                lines_changed = true;
            }
            "j" => {
                let k = self.options.lines.kinds;
                self.options.lines.kinds =
                    k.toggled(LineKind::Silhouette).toggled(LineKind::Boundary);
                lines_changed = true;
            }
            "arrowleft" => tone.alpha -= 0.05,
            "arrowright" => tone.alpha += 0.05,
            "arrowup" => tone.beta += 0.05,
            "arrowdown" => tone.beta -= 0.05,
            // Shift+[ arrives as `{` on most layouts.
            "[" | "]" | "{" | "}" => {
                let step = if shift || key == "{" || key == "}" {
                    5.0
                } else {
                    1.0
                };
                let sign = if key == "[" || key == "{" { -1.0 } else { 1.0 };
                let a = (self.options.lines.crease_angle_deg + sign * step).clamp(0.0, 180.0);
                self.options.lines.crease_angle_deg = a;
                self.options.render.tone.crease_angle_deg = a;
                lines_changed = true;
            }
            "c" => {
                self.options.lines.contours = match self.options.lines.contours {
                    Contours::Mesh => Contours::Smooth,
                    Contours::Smooth => Contours::Mesh,
                };
                lines_changed = true;
            }
            "d" => {
                self.options.lines.hidden = match self.options.lines.hidden {
                    HiddenLines::Hide => HiddenLines::Dashed,
                    HiddenLines::Dashed => HiddenLines::Show,
                    HiddenLines::Show => HiddenLines::Hide,
                };
                lines_changed = true;
            }
            "1" | "3" | "7" | "0" => {
                let view = match (key.as_str(), ctrl) {
                    ("1", false) => ViewPreset::Front,
                    ("1", true) => ViewPreset::Back,
                    ("3", false) => ViewPreset::Right,
                    ("3", true) => ViewPreset::Left,
                    ("7", false) => ViewPreset::Top,
                    ("7", true) => ViewPreset::Bottom,
                    _ => ViewPreset::Iso,
                };
                self.orbit.preset(view);
                lines_changed = true;
            }
            "5" => {
                if let Some(model) = self.model.clone() {
                    self.orbit.toggle_perspective(&model, 35.0)?;
                    lines_changed = true;
                }
            }
            "home" => {
                self.orbit.home();
                lines_changed = true;
            }
            "tab" => {
                self.fps = !self.fps;
                if self.fps && !self.orbit.is_perspective() {
                    if let Some(model) = self.model.clone() {
                        self.orbit.toggle_perspective(&model, 35.0)?;
                        lines_changed = true;
                    }
                }
            }
            "s" if ctrl => self.export(None)?,
            "p" => {
                if let Some(s) = &mut self.screen {
                    s.panel.shown = !s.panel.shown;
                }
            }
            "f1" | "?" => {
                if let Some(s) = &mut self.screen {
                    s.panel.help = !s.panel.help;
                }
            }
            "escape" | "q" => event_loop.exit(),
            _ => {}
        }
        if lines_changed {
            self.request_lines();
        }
        self.redraw();
        Ok(())
    }

    /// Runs script commands until one has to wait for the lines.
    fn run_script(&mut self, event_loop: &ActiveEventLoop) {
        while let Some((line, command)) = self.script.first().cloned() {
            if self.script_frame_pending {
                return;
            }
            let needs_exact = matches!(
                command,
                Command::Wait | Command::Screenshot(_) | Command::Export(_)
            );
            if needs_exact && !(self.exact() || (!self.show_lines && self.model.is_some())) {
                return;
            }
            if self.model.is_none() {
                return;
            }
            self.script.remove(0);
            let file = self.script_file.clone().unwrap_or_default();
            let at = |e: Error| Error::View(format!("{}:{line}: {e}", file.display()));
            let result = match command {
                Command::Key(k) => self.key(event_loop, &k),
                Command::Drag(dx, dy) => self.drag_by(dx, dy),
                Command::Pan(dx, dy) => {
                    self.orbit.pan_by(dx, dy);
                    self.request_lines();
                    Ok(())
                }
                Command::Wheel(n) => {
                    self.orbit.wheel(n);
                    self.request_lines();
                    Ok(())
                }
                Command::DoubleClick(x, y) => self.double_click(x, y),
                Command::Wait => Ok(()),
                Command::Screenshot(path) => self.screenshot(&path),
                Command::Export(dir) => self.export(dir.as_deref()),
                Command::Quit => {
                    event_loop.exit();
                    return;
                }
            };
            if let Err(e) = result {
                let e = at(e);
                self.fail(event_loop, e);
                return;
            }
            if !needs_exact {
                self.script_frame_pending = true;
                self.redraw();
            }
        }
    }

    /// A double click at a pixel: the surface point there becomes the target.
    fn double_click(&mut self, x: f32, y: f32) -> Result<()> {
        if let Some(model) = self.model.clone() {
            if self.orbit.set_target_at(&model, glam::Vec2::new(x, y))? {
                self.request_lines();
            }
        }
        Ok(())
    }

    /// A left drag: orbit about the target, or in FPS mode look about the eye.
    fn drag_by(&mut self, dx: f64, dy: f64) -> Result<()> {
        if let Some(model) = self.model.clone() {
            if self.fps {
                self.orbit.look(&model, dx, dy)?;
            } else {
                self.orbit.drag(&model, dx, dy)?;
            }
            self.request_lines();
        }
        Ok(())
    }

    /// The window's picture, at full quality, as PNG.
    fn screenshot(&self, path: &Path) -> Result<()> {
        let (Some(screen), Some(frame)) = (&self.screen, self.frame(true).transpose()?) else {
            return Ok(());
        };
        let image = screen.gpu.read_back(&frame)?;
        crate::output::write_output(path, &image.to_png())
    }

    /// `Ctrl+S`: the view as `STEM-N.svg` and `STEM-N.png` (the exact lines of this
    /// camera, computed now), and on stdout the `draw` and `render` commands that
    /// write the same files.
    fn export(&self, dir: Option<&Path>) -> Result<()> {
        let (Some(screen), Some(model)) = (&self.screen, &self.model) else {
            return Ok(());
        };
        let camera_options = self.orbit.camera_options();
        let camera = model.camera(&camera_options)?;
        let drawing = model.draw_with(&camera, &self.options.lines);
        let mut render = self.options.render.clone();
        render.lines = self.show_lines;
        render.svg.hidden = self.options.lines.hidden;
        let (svg_path, png_path) =
            export::next_paths(&self.mesh, dir.or(self.options.out_dir.as_deref()));
        let svg_options = crate::output::SvgOptions {
            title: self.mesh.display().to_string(),
            ..render.svg.clone()
        };
        let svg = crate::output::to_svg(&drawing, &svg_options);
        let (image, _) = screen.gpu.render(model, &camera, Some(&drawing), &render)?;
        crate::output::write_output(&svg_path, svg.as_bytes())?;
        crate::output::write_output(&png_path, &image.to_png())?;
        let flags = export::Flags {
            mesh: &self.mesh,
            camera: &camera_options,
            lines: &self.options.lines,
            weld: &self.options.weld,
            render: &render,
        };
        println!("{}", flags.draw(&svg_path));
        println!("{}", flags.render(&png_path));
        Ok(())
    }

    fn open_screen(&mut self, event_loop: &ActiveEventLoop) -> Result<Screen> {
        let (w, h) = self.options.camera.size;
        let attributes = Window::default_attributes()
            .with_title(format!("{} (loading the mesh…)", self.title))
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
        let panel = panel::Panel::new(&window, &gpu, format);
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

    fn resize(&mut self, size: winit::dpi::PhysicalSize<u32>) {
        let Some(screen) = &mut self.screen else {
            return;
        };
        if size.width == 0 || size.height == 0 {
            return;
        }
        screen.config.width = size.width;
        screen.config.height = size.height;
        screen
            .surface
            .configure(screen.gpu.device(), &screen.config);
        self.orbit.options.size = (size.width, size.height);
        self.request_lines();
    }
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.screen.is_some() {
            return;
        }
        match self.open_screen(event_loop) {
            Ok(s) => {
                self.screen = Some(s);
                self.redraw();
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::Welded(mesh) => {
                static PREVIEWS: std::sync::atomic::AtomicU64 =
                    std::sync::atomic::AtomicU64::new(1 << 62);
                let id = PREVIEWS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if let Some(s) = &self.screen {
                    s.window.set_title(&format!(
                        "{} (preparing: {} triangles, edge table and BVH…)",
                        self.title,
                        mesh.triangles.len()
                    ));
                }
                self.preview = Some((mesh, id));
                self.redraw();
            }
            UserEvent::Model(Err(e)) => self.fail(event_loop, e),
            UserEvent::Model(Ok(model)) => {
                let (tx, rx) = mpsc::channel::<Request>();
                let (worker_model, proxy) = (model.clone(), self.proxy.clone());
                std::thread::spawn(move || {
                    while let Ok(mut request) = rx.recv() {
                        // Only the latest request counts.
                        while let Ok(newer) = rx.try_recv() {
                            request = newer;
                        }
                        let t = Instant::now();
                        let drawing = worker_model.draw_with(&request.camera, &request.lines);
                        if proxy
                            .send_event(UserEvent::Lines(
                                request.id,
                                Box::new(drawing),
                                t.elapsed(),
                            ))
                            .is_err()
                        {
                            break;
                        }
                    }
                });
                let histogram = crate::inspect::dihedral_histogram(&model.topology);
                let suggestion = crate::inspect::suggest_crease_angle(&histogram).0;
                self.histogram = (histogram, suggestion);
                self.model = Some(model);
                self.preview = None;
                self.worker = Some(tx);
                if let Some(s) = &self.screen {
                    s.window.set_title(&self.title);
                }
                self.request_lines();
            }
            UserEvent::Lines(id, drawing, took) => {
                if id == self.latest {
                    self.stats.lines_ms.push(crate::util::ms(took));
                    self.stats
                        .latencies_ms
                        .push(crate::util::ms(self.changed.elapsed()));
                }
                if self.lines.as_ref().is_none_or(|(old, _)| id > *old) {
                    self.lines = Some((id, *drawing));
                }
                self.redraw();
            }
        }
        self.run_script(event_loop);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        // The panel takes the clicks and keys that land on it.
        let input = matches!(
            event,
            WindowEvent::KeyboardInput { .. }
                | WindowEvent::MouseInput { .. }
                | WindowEvent::CursorMoved { .. }
                | WindowEvent::MouseWheel { .. }
        );
        if let Some(screen) = &mut self.screen {
            if screen.panel.on_event(&screen.window, &event) {
                screen.window.request_redraw();
                if input && !matches!(event, WindowEvent::CursorMoved { .. }) {
                    return;
                }
            }
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => self.resize(size),
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => {
                let base = match &logical_key {
                    Key::Character(c) => c.to_string(),
                    Key::Named(NamedKey::ArrowLeft) => "ArrowLeft".into(),
                    Key::Named(NamedKey::ArrowRight) => "ArrowRight".into(),
                    Key::Named(NamedKey::ArrowUp) => "ArrowUp".into(),
                    Key::Named(NamedKey::ArrowDown) => "ArrowDown".into(),
                    Key::Named(NamedKey::Home) => "Home".into(),
                    Key::Named(NamedKey::Escape) => "Escape".into(),
                    Key::Named(NamedKey::Tab) => "Tab".into(),
                    Key::Named(NamedKey::F1) => "F1".into(),
                    Key::Named(NamedKey::Space) => "Space".into(),
                    // Left Ctrl alone moves down in FPS mode.
                    Key::Named(NamedKey::Control) if self.fps => "Control".into(),
                    _ => return,
                };
                let mut name = base;
                if self.modifiers.shift_key() {
                    name = format!("shift+{name}");
                }
                if self.modifiers.control_key() {
                    name = format!("ctrl+{name}");
                }
                if let Err(e) = self.key(event_loop, &name) {
                    self.fail(event_loop, e);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                self.drag = pressed.then_some((button, self.cursor));
                if pressed && button == MouseButton::Left {
                    let c = self.cursor;
                    let double = self.last_click.is_some_and(|(t, p)| {
                        t.elapsed() < Duration::from_millis(400)
                            && (p.x - c.x).hypot(p.y - c.y) < 4.0
                    });
                    self.last_click = (!double).then_some((Instant::now(), c));
                    if double {
                        if let Err(e) = self.double_click(c.x as f32, c.y as f32) {
                            self.fail(event_loop, e);
                        }
                    }
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = position;
                if let Some((button, last)) = self.drag {
                    let (dx, dy) = (position.x - last.x, position.y - last.y);
                    self.drag = Some((button, position));
                    let pan = button != MouseButton::Left || self.modifiers.shift_key();
                    if pan {
                        self.orbit.pan_by(dx as f32, dy as f32);
                        self.request_lines();
                    } else if let Err(e) = self.drag_by(dx, dy) {
                        self.fail(event_loop, e);
                    }
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit.wheel(steps);
                self.request_lines();
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.present() {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.run_script(event_loop);
        // Once the camera rests, draw again at full quality when the exact lines arrive
        // (they wake the loop); until then nothing to do.
        event_loop.set_control_flow(ControlFlow::Wait);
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
