// The full-screen triangle shared by every full-screen pass (ray casting, the viewport blit):
// (−1, −1), (3, −1), (−1, 3) cover the whole viewport with one triangle. Joined in front of the
// pass's own stages (voltf-render's `shaders` module).
//
// imports: none

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}
