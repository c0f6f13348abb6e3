// The viewer's frame (rendered exactly as `render` renders its PNG) copied to the window,
// pixel for pixel: a triangle covering the screen, each pixel loaded, not filtered. A
// draft frame (half size, while the camera moves) is scaled up by `scale`.

@group(0) @binding(0) var image: texture_2d<f32>;
// xy: frame pixels per window pixel (1 for a full frame).
@group(0) @binding(1) var<uniform> scale: vec4<f32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    return vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let dims = vec2<i32>(textureDimensions(image)) - vec2<i32>(1, 1);
    return textureLoad(image, min(vec2<i32>(p.xy * scale.xy), dims), 0);
}
