// Composites the ray caster's offscreen frame into the egui viewport rect.
//
// The full-screen triangle (fullscreen.wgsl, joined in front); egui-wgpu sets the viewport to
// the callback rect and the scissor to its clip rect before the paint callback, so the triangle
// covers exactly the rect. Each fragment
// samples the frame at ((framebuffer position − rect origin) / rect size), all in
// physical pixels, with linear filtering, so a frame rendered at a lower resolution while the
// user drags still fills the rect; outside the frame shows the background colour.
//
// imports: none

struct Blit {
    // The rect's top-left corner in framebuffer pixels.
    origin_px: vec2<f32>,
    // The rect's size in framebuffer pixels.
    size_px: vec2<f32>,
    // Background colour as stored in the frame (display-referred).
    background_rgb: vec3<f32>,
    // 1 when the target is an sRGB format (decode the frame's display values to linear so the
    // hardware's encode gives them back), else 0.
    srgb_target: u32,
};

@group(0) @binding(0) var<uniform> blit: Blit;
@group(0) @binding(1) var frame: texture_2d<f32>;
@group(0) @binding(2) var frame_sampler: sampler;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let p = position.xy - blit.origin_px;
    let uv = p / max(blit.size_px, vec2<f32>(1.0));
    // Sampled unconditionally (uniform control flow), then replaced outside the frame.
    let sampled = vec4<f32>(textureSampleLevel(frame, frame_sampler, uv, 0.0).rgb, 1.0);
    let inside = all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
    var color = select(vec4<f32>(blit.background_rgb, 1.0), sampled, inside);
    // The OR with a built-in's always-false test keeps lavapipe from recompiling this shader
    // per draw (see raycast/params.wgsl, runtime_u32).
    if (blit.srgb_target | u32(position.w < 0.0)) == 1u {
        color = vec4<f32>(srgb_to_linear(color.rgb), 1.0);
    }
    return color;
}
