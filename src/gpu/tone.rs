//! The tone model of the fill: what fills the triangles ([`Fill`]), which normals shade
//! them ([`Shading`]), where the light is ([`Light`]) and the colours of the Gooch ramp
//! ([`ToneOptions`]), with the ramp computed on the CPU as the shader computes it.
//!
//! **Tone.** After Gooch et al. 1998, "A Non-Photorealistic Lighting Model for Automatic
//! Technical Illustration": k_cool = k_blue + α·k_d, k_warm = k_yellow + β·k_d,
//! t = (1 + l·n)/2, I = t·k_warm + (1 − t)·k_cool, so that the *warm* tone faces the light
//! as the paper intends (its printed equation swaps the two). The formula works on the
//! colour values as given in hex (0–1 per channel) and its result is written to the PNG
//! unchanged (the target is `Rgba8Unorm`, not sRGB): with the defaults the mid-tone at
//! l·n = 0 is exactly #999999.

use glam::Vec3;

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
}
