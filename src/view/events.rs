//! The event loop's side of the viewer: window events dispatched to the keyboard, the
//! mouse, the resize and the redraw; the threads' events (the welded mesh, the model,
//! lines); and the script's commands, run between events as if typed, each waiting for
//! the picture (or the exact lines) the one before it asked for.

use std::sync::Arc;
use std::time::Duration;

use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

use super::app::App;
use super::screen::Screen;
use super::script::Command;
use super::worker::{spawn_line_worker, UserEvent};
use crate::drawing::Drawing;
use crate::error::Error;
use crate::mesh::weld::WeldedMesh;
use crate::model::Model;

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.screen.is_some() {
            return;
        }
        match Screen::open(event_loop, self.options.camera.size, &self.title) {
            Ok(s) => {
                self.screen = Some(s);
                self.redraw();
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::Welded(mesh) => self.welded(mesh),
            UserEvent::Model(Err(e)) => self.fail(event_loop, e),
            UserEvent::Model(Ok(model)) => self.model_ready(model),
            UserEvent::Lines(id, drawing, took) => self.lines_arrived(id, drawing, took),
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
            } => self.key_pressed(event_loop, &logical_key),
            WindowEvent::MouseInput { state, button, .. } => {
                self.mouse_button(event_loop, state, button)
            }
            WindowEvent::CursorMoved { position, .. } => self.cursor_moved(event_loop, position),
            WindowEvent::MouseWheel { delta, .. } => self.wheel_turned(delta),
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

impl App {
    /// The welded mesh: its fill is shown (under a buffer id of its own) until the model
    /// is ready.
    fn welded(&mut self, mesh: Arc<WeldedMesh>) {
        static PREVIEWS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1 << 62);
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

    /// The model is ready: the line worker starts on it, the panel gets its dihedral
    /// histogram, and the lines of the current camera are asked for.
    fn model_ready(&mut self, model: Arc<Model>) {
        let tx = spawn_line_worker(model.clone(), self.proxy.clone());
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

    /// Lines for request `id`: kept unless newer ones are already there.
    fn lines_arrived(&mut self, id: u64, drawing: Box<Drawing>, took: Duration) {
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

    /// Runs script commands until one has to wait for the lines.
    pub(super) fn run_script(&mut self, event_loop: &ActiveEventLoop) {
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
                    self.pan(dx, dy);
                    Ok(())
                }
                Command::Wheel(n) => {
                    self.wheel(n);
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
}
