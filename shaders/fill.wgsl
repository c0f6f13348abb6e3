// Tone fill: Gooch cool-to-warm shading (and the diffuse, normal and depth inspection
// views) of the mesh's triangles. Positions are in the mesh's centred frame; `clip` maps
// them to exactly the pixels of the SVG drawn by `draw` with the same camera.

struct Uniforms {
    clip: mat4x4<f32>,
    // xyz: eye position; w: 1 for perspective, 0 for orthographic.
    eye: vec4<f32>,
    // xyz: unit view direction; w: nearest depth of the model.
    forward: vec4<f32>,
    // xyz: unit direction toward the light; w: depth range of the model.
    light: vec4<f32>,
    // k_cool = k_blue + alpha * k_d, k_warm = k_yellow + beta * k_d, k_d.
    cool: vec4<f32>,
    warm: vec4<f32>,
    base: vec4<f32>,
    // x: fill mode (0 gooch, 1 diffuse, 2 normals, 3 depth).
    mode: vec4<u32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) world: vec3<f32>,
};

@vertex
fn vs_main(@location(0) p: vec3<f32>, @location(1) n: vec3<f32>) -> VsOut {
    var out: VsOut;
    out.position = u.clip * vec4<f32>(p, 1.0);
    out.normal = n;
    out.world = p;
    return out;
}

// Flat shading from shared, indexed vertices: the face normal comes from the
// screen-space derivatives of the position, exact inside each triangle.
struct FlatOut {
    @builtin(position) position: vec4<f32>,
    @location(1) world: vec3<f32>,
};

@vertex
fn vs_flat(@location(0) p: vec3<f32>) -> FlatOut {
    var out: FlatOut;
    out.position = u.clip * vec4<f32>(p, 1.0);
    out.world = p;
    return out;
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return shade(cross(dpdx(in.world), dpdy(in.world)), in.world);
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return shade(in.normal, in.world);
}

fn shade(normal: vec3<f32>, world: vec3<f32>) -> vec4<f32> {
    var n = normalize(normal);
    var to_eye = -u.forward.xyz;
    if (u.eye.w > 0.5) {
        to_eye = normalize(u.eye.xyz - world);
    }
    // Two-sided: an open surface seen from behind is shaded with the normal facing us.
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let ln = dot(u.light.xyz, n);
    switch u.mode.x {
        case 0u: {
            // Warm faces the light: t = (1 + l.n) / 2, I = t k_warm + (1 - t) k_cool.
            let t = (1.0 + ln) * 0.5;
            return vec4<f32>(t * u.warm.rgb + (1.0 - t) * u.cool.rgb, 1.0);
        }
        case 1u: {
            return vec4<f32>(u.base.rgb * max(0.0, ln), 1.0);
        }
        case 2u: {
            return vec4<f32>(n * 0.5 + vec3<f32>(0.5), 1.0);
        }
        default: {
            // Linearised depth: near white, far black.
            let d = dot(world - u.eye.xyz, u.forward.xyz);
            let z = clamp((d - u.forward.w) / max(u.light.w, 1e-20), 0.0, 1.0);
            return vec4<f32>(vec3<f32>(1.0 - z), 1.0);
        }
    }
}
