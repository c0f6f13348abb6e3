//! The fill's uniforms: a [`Camera`] and the [`ToneOptions`] in, the clip matrix, the eye,
//! the light, the depth range and the ramp's colours out, in the layout `fill.wgsl`
//! reads ([`FillUniforms`]).

use glam::{Mat4, Vec3, Vec4};

use super::tone::{Fill, Light, ToneOptions};
use crate::camera::{Camera, Projection};

/// The fill shader's uniform block, field for field.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct FillUniforms {
    pub(super) clip: [[f32; 4]; 4],
    pub(super) eye: [f32; 4],
    pub(super) forward: [f32; 4],
    pub(super) light: [f32; 4],
    pub(super) cool: [f32; 4],
    pub(super) warm: [f32; 4],
    pub(super) base: [f32; 4],
    pub(super) mode: [u32; 4],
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

/// The uniforms for drawing `positions` (a mesh of bounding-box diagonal `diagonal`)
/// from `camera` with `tone`: the depth range is the mesh's own, padded.
pub(super) fn fill_uniforms(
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
