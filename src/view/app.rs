//! The viewer's state: the window, the model (or its welded preview), the orbit camera,
//! the line requests and the newest lines, the options as the keys and the panel change
//! them, and the script still to run; with the few steps every input ends in (ask for
//! the lines of the new camera, draw again).

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Instant;

use winit::event::MouseButton;
use winit::event_loop::{ActiveEventLoop, EventLoopProxy};
use winit::keyboard::ModifiersState;

use super::options::ViewOptions;
use super::orbit::Orbit;
use super::screen::Screen;
use super::script::Command;
use super::stats::Stats;
use super::worker::{Request, UserEvent};
use crate::camera::Camera;
use crate::drawing::Drawing;
use crate::error::{Error, Result};
use crate::mesh::weld::WeldedMesh;
use crate::model::Model;

/// The viewer: what it shows and how it got there.
pub(super) struct App {
    pub(super) started: Instant,
    pub(super) mesh: PathBuf,
    pub(super) title: String,
    pub(super) options: ViewOptions,
    pub(super) proxy: EventLoopProxy<UserEvent>,
    pub(super) screen: Option<Screen>,
    pub(super) model: Option<Arc<Model>>,
    /// The welded mesh, shown (its fill) until the model is ready, with its buffer id.
    pub(super) preview: Option<(Arc<WeldedMesh>, u64)>,
    pub(super) orbit: Orbit,
    pub(super) worker: Option<mpsc::Sender<Request>>,
    /// The latest request, and when the camera last changed.
    pub(super) latest: u64,
    pub(super) changed: Instant,
    /// The newest lines received: their request and the drawing.
    pub(super) lines: Option<(u64, Drawing)>,
    /// Draw the lines at all (E).
    pub(super) show_lines: bool,
    /// FPS mode (Tab): the mouse looks about the eye, W A S D Space Ctrl move it.
    pub(super) fps: bool,
    /// The model's dihedral histogram and suggested crease angle, for the panel.
    pub(super) histogram: (Vec<usize>, Option<f32>),
    pub(super) drag: Option<(MouseButton, winit::dpi::PhysicalPosition<f64>)>,
    /// The last left click, for telling double clicks.
    pub(super) last_click: Option<(Instant, winit::dpi::PhysicalPosition<f64>)>,
    pub(super) cursor: winit::dpi::PhysicalPosition<f64>,
    pub(super) modifiers: ModifiersState,
    pub(super) script: Vec<(usize, Command)>,
    pub(super) script_file: Option<PathBuf>,
    /// A script command changed the picture: the next one waits for it to be shown, as
    /// real input arrives between frames.
    pub(super) script_frame_pending: bool,
    pub(super) error: Option<Error>,
    pub(super) stats: Stats,
}

impl App {
    /// The viewer of `mesh` before its window opens.
    pub(super) fn new(mesh: &Path, options: ViewOptions, proxy: EventLoopProxy<UserEvent>) -> App {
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

    /// Keeps the first error and closes the window.
    pub(super) fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    /// The camera as the window shows it now (the window's size).
    pub(super) fn camera(&self) -> Option<Result<Camera>> {
        let model = self.model.as_ref()?;
        Some(self.orbit.camera(model))
    }

    /// Asks the worker for the lines of the current camera and line options.
    pub(super) fn request_lines(&mut self) {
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
    pub(super) fn exact(&self) -> bool {
        self.model.is_some()
            && self
                .lines
                .as_ref()
                .is_some_and(|(id, _)| *id == self.latest)
    }

    /// Asks the window to draw again.
    pub(super) fn redraw(&self) {
        if let Some(s) = &self.screen {
            s.window.request_redraw();
        }
    }

    /// The window's new size: the surface follows, and the camera, and its lines.
    pub(super) fn resize(&mut self, size: winit::dpi::PhysicalSize<u32>) {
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
