//! The mouse: a left drag orbits (in FPS mode looks about the eye), a right or middle
//! drag or Shift+left drag pans, the wheel zooms, a double click sets the target on the
//! surface under the cursor. Scripts reach the same steps by their commands.

use std::time::{Duration, Instant};

use winit::dpi::PhysicalPosition;
use winit::event::{ElementState, MouseButton, MouseScrollDelta};
use winit::event_loop::ActiveEventLoop;

use super::app::App;
use crate::error::Result;

impl App {
    /// A button pressed or released: a drag starts or ends; two left presses within
    /// 400 ms and 4 pixels are a double click.
    pub(super) fn mouse_button(
        &mut self,
        event_loop: &ActiveEventLoop,
        state: ElementState,
        button: MouseButton,
    ) {
        let pressed = state == ElementState::Pressed;
        self.drag = pressed.then_some((button, self.cursor));
        if pressed && button == MouseButton::Left {
            let c = self.cursor;
            let double = self.last_click.is_some_and(|(t, p)| {
                t.elapsed() < Duration::from_millis(400) && (p.x - c.x).hypot(p.y - c.y) < 4.0
            });
            self.last_click = (!double).then_some((Instant::now(), c));
            if double {
                if let Err(e) = self.double_click(c.x as f32, c.y as f32) {
                    self.fail(event_loop, e);
                }
            }
        }
    }

    /// The cursor moved: a drag under way pans or orbits by the move.
    pub(super) fn cursor_moved(
        &mut self,
        event_loop: &ActiveEventLoop,
        position: PhysicalPosition<f64>,
    ) {
        self.cursor = position;
        if let Some((button, last)) = self.drag {
            let (dx, dy) = (position.x - last.x, position.y - last.y);
            self.drag = Some((button, position));
            let pan = button != MouseButton::Left || self.modifiers.shift_key();
            if pan {
                self.pan(dx as f32, dy as f32);
            } else if let Err(e) = self.drag_by(dx, dy) {
                self.fail(event_loop, e);
            }
        }
    }

    /// The wheel turned, by lines or (40 pixels a step) by pixels.
    pub(super) fn wheel_turned(&mut self, delta: MouseScrollDelta) {
        let steps = match delta {
            MouseScrollDelta::LineDelta(_, y) => y,
            MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
        };
        self.wheel(steps);
    }

    /// Pans by (`dx`, `dy`) pixels.
    pub(super) fn pan(&mut self, dx: f32, dy: f32) {
        self.orbit.pan_by(dx, dy);
        self.request_lines();
    }

    /// Zooms by `steps` wheel steps.
    pub(super) fn wheel(&mut self, steps: f32) {
        self.orbit.wheel(steps);
        self.request_lines();
    }

    /// A double click at a pixel: the surface point there becomes the target.
    pub(super) fn double_click(&mut self, x: f32, y: f32) -> Result<()> {
        if let Some(model) = self.model.clone() {
            if self.orbit.set_target_at(&model, glam::Vec2::new(x, y))? {
                self.request_lines();
            }
        }
        Ok(())
    }

    /// A left drag: orbit about the target, or in FPS mode look about the eye.
    pub(super) fn drag_by(&mut self, dx: f64, dy: f64) -> Result<()> {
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
}
