// Volume ray casting: one full-screen triangle, one ray per pixel (app/src/render/raycast.rs).
//
// Spaces: clip (wgpu NDC, depth in [0, 1]), world (the volume box centred at the origin, extents
// dims × spacing), volume (texture coordinates, the box is [0, 1]³). The ray parameter t is a
// world distance from the near plane, so the step is in world units whatever the aspect.
//
// The tables and r32float volumes are read with textureLoad and interpolated here: r32float and
// rgba32float are not filterable without an optional feature. r8unorm volumes are filtered by
// the sampler (flags.w = 1), which is several times faster on lavapipe.

struct Params {
    world_from_clip: mat4x4<f32>,
    volume_from_world: mat4x4<f32>,
    // rgb: background colour (linear, [0, 1]).
    background: vec4<f32>,
    // x, y: the target size in pixels.
    viewport: vec4<f32>,
    // TF coordinate u = texel · scale + offset: x, y for the 1D LUT, z, w for the 2D table.
    value_map: vec4<f32>,
    // x: step (world units), y: step / opacity unit distance, z: the most steps a ray takes.
    march: vec4<f32>,
    // Blinn–Phong: ambient, diffuse, specular, shininess.
    shading: vec4<f32>,
    // xyz: 1 / (2 · voxel spacing), world units: central differences in data units per world unit.
    inv_two_spacing: vec4<f32>,
    // 2D TF coordinates: value u = texel · x + y, gradient magnitude v = |∇texel| · z + w.
    tf2d_map: vec4<f32>,
    // x: technique (0 post-classification, 1 pre-integrated table, 2 pre-classified volume,
    // 3 2D TF), y: shading on (both informational: the overrides decide), z: jitter,
    // w: the sampler filters the volume (else textureLoad and trilinear weights here).
    flags: vec4<u32>,
}

// The technique (TECHNIQUE_*), fixed per pipeline so that only its branch is compiled.
override TECHNIQUE: u32 = 0u;
// Blinn–Phong on or off, fixed per pipeline for the same reason.
override SHADING: bool = false;

const TECHNIQUE_POST: u32 = 0u;
const TECHNIQUE_PRE: u32 = 2u;
const TECHNIQUE_TF2D: u32 = 3u;
const OPAQUE_ENOUGH: f32 = 0.99;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var volume: texture_3d<f32>;
@group(0) @binding(2) var lut: texture_2d<f32>;
@group(0) @binding(3) var table: texture_2d<f32>;
// Linear for r8unorm volumes; a non-filtering (nearest) sampler, unused, for r32float.
@group(0) @binding(4) var volume_sampler: sampler;
// The pre-classified volume: RGBA with colour premultiplied by the TF opacity.
@group(0) @binding(5) var classified: texture_3d<f32>;
// The 2D TF over (value, |∇|): non-premultiplied RGBA, x = value, y = gradient magnitude.
@group(0) @binding(6) var tf2d: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    // (-1, -1), (3, -1), (-1, 3): one triangle covering the viewport.
    let x = f32((index << 1u) & 2u);
    let y = f32(index & 2u);
    return vec4<f32>(x * 2.0 - 1.0, y * 2.0 - 1.0, 0.0, 1.0);
}

// Trilinear reconstruction at p (volume space), voxel centres at (i + ½)/dims, clamped at the
// border voxels (what a linear sampler with clamp-to-edge does).
fn sample_volume(p: vec3<f32>) -> f32 {
    if params.flags.w != 0u {
        return textureSampleLevel(volume, volume_sampler, p, 0.0).r;
    }
    let dims = vec3<i32>(textureDimensions(volume));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let i1 = min(i0 + vec3<i32>(1), last);
    let w = f - vec3<f32>(i0);
    let c000 = textureLoad(volume, vec3<i32>(i0.x, i0.y, i0.z), 0).r;
    let c100 = textureLoad(volume, vec3<i32>(i1.x, i0.y, i0.z), 0).r;
    let c010 = textureLoad(volume, vec3<i32>(i0.x, i1.y, i0.z), 0).r;
    let c110 = textureLoad(volume, vec3<i32>(i1.x, i1.y, i0.z), 0).r;
    let c001 = textureLoad(volume, vec3<i32>(i0.x, i0.y, i1.z), 0).r;
    let c101 = textureLoad(volume, vec3<i32>(i1.x, i0.y, i1.z), 0).r;
    let c011 = textureLoad(volume, vec3<i32>(i0.x, i1.y, i1.z), 0).r;
    let c111 = textureLoad(volume, vec3<i32>(i1.x, i1.y, i1.z), 0).r;
    let c00 = mix(c000, c100, w.x);
    let c10 = mix(c010, c110, w.x);
    let c01 = mix(c001, c101, w.x);
    let c11 = mix(c011, c111, w.x);
    return mix(mix(c00, c10, w.y), mix(c01, c11, w.y), w.z);
}

// Trilinear RGBA from the pre-classified volume, like sample_volume.
fn sample_classified(p: vec3<f32>) -> vec4<f32> {
    let dims = vec3<i32>(textureDimensions(classified));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let i1 = min(i0 + vec3<i32>(1), last);
    let w = f - vec3<f32>(i0);
    let c000 = textureLoad(classified, vec3<i32>(i0.x, i0.y, i0.z), 0);
    let c100 = textureLoad(classified, vec3<i32>(i1.x, i0.y, i0.z), 0);
    let c010 = textureLoad(classified, vec3<i32>(i0.x, i1.y, i0.z), 0);
    let c110 = textureLoad(classified, vec3<i32>(i1.x, i1.y, i0.z), 0);
    let c001 = textureLoad(classified, vec3<i32>(i0.x, i0.y, i1.z), 0);
    let c101 = textureLoad(classified, vec3<i32>(i1.x, i0.y, i1.z), 0);
    let c011 = textureLoad(classified, vec3<i32>(i0.x, i1.y, i1.z), 0);
    let c111 = textureLoad(classified, vec3<i32>(i1.x, i1.y, i1.z), 0);
    let c00 = mix(c000, c100, w.x);
    let c10 = mix(c010, c110, w.x);
    let c01 = mix(c001, c101, w.x);
    let c11 = mix(c011, c111, w.x);
    return mix(mix(c00, c10, w.y), mix(c01, c11, w.y), w.z);
}

// The 1D TF (non-premultiplied RGBA) at u ∈ [0, 1], texel centres at (k + ½)/n, linear between
// them and clamped at the ends — the convention the pre-integrator assumes.
fn lut_at(u: f32) -> vec4<f32> {
    let n = i32(textureDimensions(lut).x);
    let f = clamp(u * f32(n) - 0.5, 0.0, f32(n - 1));
    let k0 = i32(floor(f));
    let k1 = min(k0 + 1, n - 1);
    let a = textureLoad(lut, vec2<i32>(k0, 0), 0);
    let b = textureLoad(lut, vec2<i32>(k1, 0), 0);
    return mix(a, b, f - f32(k0));
}

// A 2D table at uv ∈ [0, 1]², bilinear between texel centres, clamped at the edges.
fn bilinear(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let n = vec2<i32>(textureDimensions(t));
    let last = n - vec2<i32>(1);
    let f = clamp(uv * vec2<f32>(n) - 0.5, vec2<f32>(0.0), vec2<f32>(last));
    let i0 = vec2<i32>(floor(f));
    let i1 = min(i0 + vec2<i32>(1), last);
    let w = f - vec2<f32>(i0);
    let c00 = textureLoad(t, vec2<i32>(i0.x, i0.y), 0);
    let c10 = textureLoad(t, vec2<i32>(i1.x, i0.y), 0);
    let c01 = textureLoad(t, vec2<i32>(i0.x, i1.y), 0);
    let c11 = textureLoad(t, vec2<i32>(i1.x, i1.y), 0);
    return mix(mix(c00, c10, w.x), mix(c01, c11, w.x), w.y);
}

// The pre-integrated table (premultiplied RGBA) for front u_f and back u_b, bilinear between
// entry centres: x = front index, y = back index.
fn table_at(u_f: f32, u_b: f32) -> vec4<f32> {
    let n = vec2<i32>(textureDimensions(table));
    let last = n - vec2<i32>(1);
    let f = clamp(vec2<f32>(u_f, u_b) * vec2<f32>(n) - 0.5, vec2<f32>(0.0), vec2<f32>(last));
    let i0 = vec2<i32>(floor(f));
    let i1 = min(i0 + vec2<i32>(1), last);
    let w = f - vec2<f32>(i0);
    let c00 = textureLoad(table, vec2<i32>(i0.x, i0.y), 0);
    let c10 = textureLoad(table, vec2<i32>(i1.x, i0.y), 0);
    let c01 = textureLoad(table, vec2<i32>(i0.x, i1.y), 0);
    let c11 = textureLoad(table, vec2<i32>(i1.x, i1.y), 0);
    return mix(mix(c00, c10, w.x), mix(c01, c11, w.x), w.y);
}

// Central differences of the reconstructed field, in texel units per world unit (only the
// direction matters for lighting).
fn gradient(p: vec3<f32>) -> vec3<f32> {
    let h = 1.0 / vec3<f32>(textureDimensions(volume));
    let gx = sample_volume(p + vec3<f32>(h.x, 0.0, 0.0)) - sample_volume(p - vec3<f32>(h.x, 0.0, 0.0));
    let gy = sample_volume(p + vec3<f32>(0.0, h.y, 0.0)) - sample_volume(p - vec3<f32>(0.0, h.y, 0.0));
    let gz = sample_volume(p + vec3<f32>(0.0, 0.0, h.z)) - sample_volume(p - vec3<f32>(0.0, 0.0, h.z));
    return vec3<f32>(gx, gy, gz) * params.inv_two_spacing.xyz;
}

// Blinn–Phong with a headlight on a premultiplied colour: two-sided, so the sign of the
// gradient does not matter. Where the gradient vanishes the colour is left unshaded.
fn shade(c: vec4<f32>, p: vec3<f32>, to_eye_world: vec3<f32>) -> vec4<f32> {
    let g = gradient(p);
    let len = length(g);
    if len < 1e-12 {
        return c;
    }
    let n = g / len;
    // World and volume axes are parallel (world_from_volume is a scale and a translation), so
    // the gradient's components are already world components.
    let l = to_eye_world;
    let h = l;
    let diffuse = abs(dot(n, l));
    let specular = pow(abs(dot(n, h)), params.shading.w);
    let lit = c.rgb * (params.shading.x + params.shading.y * diffuse) + params.shading.z * specular * c.a;
    return vec4<f32>(lit, c.a);
}

// A deterministic value in [0, 1) per pixel (for the optional ray-start jitter).
fn pixel_hash(pixel: vec2<f32>) -> f32 {
    let q = vec2<u32>(pixel);
    var h = q.x * 1973u + q.y * 9277u + 89173u;
    h = (h ^ (h >> 15u)) * 0x2c1b3c6du;
    h = (h ^ (h >> 12u)) * 0x297a2d39u;
    h = h ^ (h >> 15u);
    return f32(h & 0xffffu) / 65536.0;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let background = vec4<f32>(params.background.rgb, 1.0);
    let ndc = vec2<f32>(
        frag.x / params.viewport.x * 2.0 - 1.0,
        1.0 - frag.y / params.viewport.y * 2.0,
    );
    let near_h = params.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far_h = params.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let origin_world = near_h.xyz / near_h.w;
    let dir_world = normalize(far_h.xyz / far_h.w - origin_world);
    let origin = (params.volume_from_world * vec4<f32>(origin_world, 1.0)).xyz;
    let dir_raw = (params.volume_from_world * vec4<f32>(dir_world, 0.0)).xyz;
    // Avoid dividing by zero for rays parallel to a face.
    let tiny = vec3<f32>(1e-20);
    let dir = select(dir_raw, tiny, abs(dir_raw) < tiny);

    // Ray–box intersection with [0, 1]³; the ray starts at the near plane (t = 0), so a camera
    // inside the volume sees from the near plane on.
    let inv = 1.0 / dir;
    let t_a = (vec3<f32>(0.0) - origin) * inv;
    let t_b = (vec3<f32>(1.0) - origin) * inv;
    let t_lo = min(t_a, t_b);
    let t_hi = max(t_a, t_b);
    var t0 = max(max(t_lo.x, t_lo.y), max(t_lo.z, 0.0));
    let t1 = min(min(t_hi.x, t_hi.y), t_hi.z);
    if t1 <= t0 {
        return background;
    }
    let step = params.march.x;
    if params.flags.z != 0u {
        t0 = t0 + step * pixel_hash(frag.xy);
    }
    let span = max(t1 - t0, 0.0);
    let steps = min(u32(floor(span / step)) + 1u, u32(params.march.z));
    let exponent = params.march.y;
    let technique = TECHNIQUE;
    let shading_on = SHADING;

    var acc = vec4<f32>(0.0);
    var s_prev = sample_volume(origin + dir * t0);
    for (var k = 0u; k < steps; k = k + 1u) {
        let p = origin + dir * (t0 + f32(k) * step);
        var s = s_prev;
        if k > 0u && technique != TECHNIQUE_PRE {
            s = sample_volume(p);
        }
        var c = vec4<f32>(0.0);
        if technique == TECHNIQUE_POST {
            let tf = lut_at(s * params.value_map.x + params.value_map.y);
            // Opacity correction: a per opacity unit distance becomes 1 − (1 − a)^(d/u).
            let a = clamp(tf.a, 0.0, 1.0);
            let alpha = select(1.0 - pow(1.0 - a, exponent), 1.0, a >= 1.0);
            c = vec4<f32>(tf.rgb * alpha, alpha);
        } else if technique == TECHNIQUE_TF2D {
            let g = length(gradient(p));
            let tf = bilinear(
                tf2d,
                vec2<f32>(
                    s * params.tf2d_map.x + params.tf2d_map.y,
                    g * params.tf2d_map.z + params.tf2d_map.w,
                ),
            );
            let a = clamp(tf.a, 0.0, 1.0);
            let alpha = select(1.0 - pow(1.0 - a, exponent), 1.0, a >= 1.0);
            c = vec4<f32>(tf.rgb * alpha, alpha);
        } else if technique == TECHNIQUE_PRE {
            let rgba = sample_classified(p);
            let a = clamp(rgba.a, 0.0, 1.0);
            let alpha = select(1.0 - pow(1.0 - a, exponent), 1.0, a >= 1.0);
            var colour = vec3<f32>(0.0);
            if a > 0.0 {
                colour = rgba.rgb / a;
            }
            c = vec4<f32>(colour * alpha, alpha);
        } else if k > 0u {
            // The segment from the previous sample (front) to this one (back).
            c = table_at(
                s_prev * params.value_map.z + params.value_map.w,
                s * params.value_map.z + params.value_map.w,
            );
        }
        if shading_on && c.a > 0.0 {
            // Post-classification shades at the sample; a pre-integrated segment at its
            // midpoint, between the front and back gradients.
            var p_shade = p;
            if technique != TECHNIQUE_POST {
                p_shade = p - 0.5 * step * dir;
            }
            c = shade(c, p_shade, -dir_world);
        }
        acc = acc + (1.0 - acc.a) * c;
        s_prev = s;
        if acc.a >= OPAQUE_ENOUGH {
            break;
        }
    }
    return vec4<f32>(acc.rgb + (1.0 - acc.a) * background.rgb, 1.0);
}
