//! The viewer's camera: the camera options it started from, turned about the target by
//! mouse drags, magnified by the wheel and shifted by panning.
//!
//! Untouched, it is exactly the camera `draw` and `render` build from the same options,
//! so the first frame matches `render`. Turning keeps the target and the up vector:
//! 0.25° per pixel; dragging right turns the model's front toward the right (360 px from
//! the front view is the left view), dragging down raises the eye.

use glam::{DQuat, DVec3};

use crate::camera::{Camera, CameraOptions, ViewPreset};
use crate::error::Result;
use crate::model::Model;

/// Degrees of turn per pixel of drag.
pub const DEGREES_PER_PIXEL: f64 = 0.25;

/// The viewer's camera state.
#[derive(Clone, Debug)]
pub struct Orbit {
    /// The options the view starts from (a preset, or an eye), in file coordinates.
    pub options: CameraOptions,
    /// Once turned: target, unit direction to the eye and distance, in file
    /// coordinates.
    turned: Option<(DVec3, DVec3, f64)>,
    /// The target was set by a double click (so it is not the options' own).
    picked: bool,
}

impl Orbit {
    /// Starts from `options`.
    pub fn new(options: CameraOptions) -> Orbit {
        Orbit {
            options,
            turned: None,
            picked: false,
        }
    }

    /// The options of the view (an explicit eye once turned, or the
    /// standard view itself when a turn lands exactly on one: the same camera, not one
    /// rounding away from it, which matters for axis-aligned geometry seen edge-on).
    pub fn camera_options(&self) -> CameraOptions {
        let mut o = self.options.clone();
        if let Some((target, dir, dist)) = self.turned {
            let up = o.up.unwrap_or(o.view.direction_and_up().1);
            let preset = ViewPreset::ALL.into_iter().find(|v| {
                let (d, u) = v.direction_and_up();
                *v != ViewPreset::Iso && d == dir && u == up
            });
            match preset {
                Some(view)
                    if o.perspective_fov_deg.is_none() && o.target.is_none() && !self.picked =>
                {
                    o.view = view;
                    o.eye = None;
                }
                _ => {
                    o.target = Some(target);
                    o.eye = Some(target + dir * dist);
                }
            }
        }
        o
    }

    /// The concrete camera for `model`.
    pub fn camera(&self, model: &Model) -> Result<Camera> {
        model.camera(&self.camera_options())
    }

    /// Turns the eye about the target by a drag of (dx, dy) pixels.
    pub fn drag(&mut self, model: &Model, dx: f64, dy: f64) -> Result<()> {
        let (target, mut dir, dist) = self.turned_or_current(model)?;
        let up = self.up();
        // Dragging down raises the eye.
        dir = turn(dir, up, dx, dy);
        // Whole quarter turns land exactly on the axes, so that 360 px from the front
        // view is the left view itself, not one rounding away from it (axis-aligned
        // geometry has lines exactly edge-on there).
        let dir = DVec3::from_array(dir.to_array().map(|c| if c.abs() < 1e-9 { 0.0 } else { c }))
            .normalize();
        self.turned = Some((target, dir, dist));
        Ok(())
    }

    /// The turned state (target, direction to the eye, distance), set up from the
    /// current camera when the view has not been turned yet.
    fn turned_or_current(&self, model: &Model) -> Result<(DVec3, DVec3, f64)> {
        if let Some(t) = self.turned {
            return Ok(t);
        }
        let cam = model.camera(&CameraOptions {
            zoom: 1.0,
            pan: (0.0, 0.0),
            ..self.options.clone()
        })?;
        let target = model.mesh.to_file_coords(cam.target);
        let eye = model.mesh.to_file_coords(cam.eye);
        Ok((target, (eye - target).normalize(), eye.distance(target)))
    }

    fn up(&self) -> DVec3 {
        self.options
            .up
            .unwrap_or(self.options.view.direction_and_up().1)
            .normalize_or(DVec3::Y)
    }

    /// FPS look: turns the view direction about the eye by a drag of (dx, dy) pixels
    /// (right looks right, up looks up).
    pub fn look(&mut self, model: &Model, dx: f64, dy: f64) -> Result<()> {
        let (target, dir, dist) = self.turned_or_current(model)?;
        let eye = target + dir * dist;
        let up = self.up();
        // Dragging up looks up.
        let forward = turn(-dir, up, dx, -dy);
        self.turned = Some((eye + forward * dist, -forward, dist));
        Ok(())
    }

    /// FPS move: the eye (and what it looks at) moves by `forward`, `right` and `up`
    /// steps of 2 % of the model's diagonal.
    pub fn walk(&mut self, model: &Model, forward: f64, right: f64, up: f64) -> Result<()> {
        let (target, dir, dist) = self.turned_or_current(model)?;
        let step = 0.02 * model.mesh.diagonal;
        let f = -dir;
        let world_up = self.up();
        let r = f.cross(world_up).normalize_or_zero();
        let by = (f * forward + r * right + world_up * up) * step;
        self.turned = Some((target + by, dir, dist));
        Ok(())
    }

    /// Double click at pixel `px`: the surface point under it (a BVH ray) becomes the
    /// target, at the image centre, framed by the bounding sphere about it at the scale
    /// the view had, so that orbiting now turns about that point. `false` when the ray
    /// meets no surface.
    pub fn set_target_at(&mut self, model: &Model, px: glam::Vec2) -> Result<bool> {
        let cam = self.camera(model)?;
        let d = (px - cam.center_px) / cam.scale;
        let (origin, dir) = if cam.is_perspective() {
            (cam.eye, cam.forward + cam.right * d.x - cam.true_up * d.y)
        } else {
            let on_plane = cam.target + cam.right * d.x - cam.true_up * d.y;
            let back = model.mesh.diagonal as f32 * 2.0;
            (on_plane - cam.forward * back, cam.forward)
        };
        let Some(hit) = model.first_hit(origin, dir) else {
            return Ok(false);
        };
        let target = model.mesh.to_file_coords(hit);
        let eye = model.mesh.to_file_coords(cam.eye);
        let (dir, dist) = if cam.is_perspective() {
            ((eye - target).normalize(), eye.distance(target))
        } else {
            let (_, dir, dist) = self.turned_or_current(model)?;
            (dir, dist)
        };
        self.turned = Some((target, dir, dist));
        self.picked = true;
        self.options.fit = crate::camera::Fit::Sphere;
        self.options.pan = (0.0, 0.0);
        if !cam.is_perspective() {
            // Keep the picture's size: the zoom that gives the scale it had.
            self.options.zoom = 1.0;
            let fitted = self.camera(model)?;
            self.options.zoom = (cam.scale / fitted.scale) as f64;
        }
        Ok(true)
    }

    /// Shifts the image by (dx, dy) pixels.
    pub fn pan_by(&mut self, dx: f32, dy: f32) {
        self.options.pan.0 += dx as f64;
        self.options.pan.1 += dy as f64;
    }

    /// Magnifies by 1.1 per wheel step (negative steps shrink), about the image centre.
    pub fn wheel(&mut self, steps: f32) {
        let f = 1.1f64.powf(steps as f64);
        let zoom = (self.options.zoom * f).clamp(1e-3, 1e4);
        let f = zoom / self.options.zoom;
        self.options.zoom = zoom;
        self.options.pan = (self.options.pan.0 * f, self.options.pan.1 * f);
    }

    /// A standard view, fitted afresh.
    pub fn preset(&mut self, view: ViewPreset) {
        self.options.view = view;
        self.options.eye = None;
        self.turned = None;
        self.picked = false;
        self.home();
    }

    /// Whether the view is in perspective.
    pub fn is_perspective(&self) -> bool {
        self.options.perspective_fov_deg.is_some()
    }

    /// Perspective ↔ orthographic, keeping the direction; a perspective eye sits where
    /// the bounding sphere fits the field of view, as in `draw --perspective`.
    pub fn toggle_perspective(&mut self, model: &Model, fov_deg: f64) -> Result<()> {
        self.options.perspective_fov_deg = match self.options.perspective_fov_deg {
            Some(_) => None,
            None => Some(fov_deg),
        };
        if let Some((target, dir, _)) = self.turned {
            let fitted = CameraOptions {
                eye: None,
                target: Some(target),
                zoom: 1.0,
                pan: (0.0, 0.0),
                ..self.options.clone()
            };
            let cam = model.camera(&fitted)?;
            let dist = model
                .mesh
                .to_file_coords(cam.eye)
                .distance(model.mesh.to_file_coords(cam.target));
            self.turned = Some((target, dir, dist));
        }
        self.home();
        Ok(())
    }

    /// The whole model, fitted: no zoom, no pan.
    pub fn home(&mut self) {
        self.options.zoom = 1.0;
        self.options.pan = (0.0, 0.0);
    }
}

/// `v` turned about `up` by a drag of (dx, dy) pixels: `dx` right turns it clockwise seen
/// from above, `dy` down tilts it toward `up`; it never passes within 0.5° of the pole.
fn turn(v: DVec3, up: DVec3, dx: f64, dy: f64) -> DVec3 {
    let v = DQuat::from_axis_angle(up, (-DEGREES_PER_PIXEL * dx).to_radians()) * v;
    let toward_up = (up - v * v.dot(up)).normalize_or_zero();
    if toward_up == DVec3::ZERO || dy == 0.0 {
        return v;
    }
    let a = (DEGREES_PER_PIXEL * dy).to_radians();
    let turned = (v * a.cos() + toward_up * a.sin()).normalize();
    if turned.dot(up).abs() < 0.5f64.to_radians().cos() {
        turned
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{cuboid, to_mesh};

    fn model() -> Model {
        let p = cuboid(
            "box",
            glam::DVec3::new(-1.0, -0.5, -2.0),
            glam::DVec3::new(3.0, 1.5, 0.5),
        );
        Model::new(&to_mesh(&[p]), &Default::default()).unwrap()
    }

    #[test]
    fn a_quarter_turn_from_front_is_the_left_view_and_untouched_is_the_options() {
        let m = model();
        let front = CameraOptions {
            view: ViewPreset::Front,
            ..Default::default()
        };
        let mut orbit = Orbit::new(front.clone());
        let a = orbit.camera(&m).unwrap();
        let b = m.camera(&front).unwrap();
        assert_eq!(
            (a.forward, a.right, a.scale, a.center_px),
            (b.forward, b.right, b.scale, b.center_px)
        );
        orbit.drag(&m, 360.0, 0.0).unwrap();
        let a = orbit.camera(&m).unwrap();
        let left = m
            .camera(&CameraOptions {
                view: ViewPreset::Left,
                ..Default::default()
            })
            .unwrap();
        assert_eq!(a.forward, left.forward);
        assert_eq!(a.right, left.right);
        assert_eq!(a.true_up, left.true_up);
        assert_eq!(a.eye, left.eye);
        assert_eq!(a.target, left.target);
        assert_eq!((a.scale, a.center_px), (left.scale, left.center_px));
    }

    #[test]
    fn fps_look_keeps_the_eye_and_walk_moves_it_along_the_view() {
        let m = model();
        let persp = CameraOptions {
            view: ViewPreset::Front,
            perspective_fov_deg: Some(35.0),
            ..Default::default()
        };
        let mut orbit = Orbit::new(persp);
        let before = orbit.camera(&m).unwrap();
        orbit.look(&m, 360.0, 0.0).unwrap();
        let after = orbit.camera(&m).unwrap();
        assert!((after.eye - before.eye).length() < 1e-4, "the eye stays");
        // Looking right by 90°: from looking down −Z to looking down +X.
        assert!(
            (after.forward - glam::Vec3::X).length() < 1e-5,
            "{}",
            after.forward
        );
        orbit.walk(&m, 5.0, 0.0, 0.0).unwrap();
        let walked = orbit.camera(&m).unwrap();
        let step = 0.02 * m.mesh.diagonal as f32 * 5.0;
        assert!((walked.eye - (after.eye + glam::Vec3::X * step)).length() < 1e-4);
        assert_eq!(walked.forward, after.forward);
        orbit.walk(&m, 0.0, 0.0, -1.0).unwrap();
        let down = orbit.camera(&m).unwrap();
        assert!((down.eye.y - (walked.eye.y - 0.02 * m.mesh.diagonal as f32)).abs() < 1e-4);
    }
}
