// Volume ray casting: one full-screen triangle, one ray per pixel (app/src/render/raycast.rs).
//
// Spaces: clip (wgpu NDC, depth in [0, 1]), world (the volume box centred at the origin, extents
// dims × spacing), volume (texture coordinates, the box is [0, 1]³). The ray parameter t is a
// world distance from the near plane, so the step is in world units whatever the aspect.
//
// The tables and r32float volumes are read with textureLoad and interpolated here: r32float and
// rgba32float are not filterable without an optional feature. r8unorm volumes may be filtered
// by the sampler (flags.w = 1 for trilinear, flags2.z for the B-spline's fetches); the
// rgba16float gradient texture always is.
//
// Pass: the ray enters the volume box (outline coverage at entry and exit), marches through the
// clip box (front to back, early termination at OPAQUE_ENOUGH), and composites: the back
// edges over the background, the volume over that, the front edges on top.

struct Params {
    world_from_clip: mat4x4<f32>,
    volume_from_world: mat4x4<f32>,
    // rgb: background colour (linear, [0, 1]).
    background: vec4<f32>,
    // x, y: the target size in pixels.
    viewport: vec4<f32>,
    // TF coordinate u = texel · scale + offset: x, y for the 1D LUT, z, w for the 2D table.
    value_map: vec4<f32>,
    // x: step (world units), y: step / opacity unit distance, z: the most steps a ray takes,
    // w: the table rescale exponent d′/d (1: the table was computed for this step).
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
    // The clip box in volume space (already intersected with [0, 1]³): xyz min, xyz max.
    clip_lo: vec4<f32>,
    clip_hi: vec4<f32>,
    // xyz: the eye, world space; w: the world size of one pixel at unit distance from the eye.
    eye_world: vec4<f32>,
    // xyz: the volume box's world extent; w: outline width, pixels (0: no outline).
    extent_world: vec4<f32>,
    // rgb: outline colour.
    outline: vec4<f32>,
    // xyz: unit vector towards the light, world space; w: 1 for a fixed light, 0 a headlight.
    light: vec4<f32>,
    // Up to four iso values in texel units (sorted), for shading at the iso crossing.
    iso_values: vec4<f32>,
    // x: how many of iso_values are set, y: filter (0 trilinear, 1 tricubic B-spline;
    // informational: the override decides), z: the tricubic filter's eight fetches use the
    // linear sampler (else textureLoad and trilinear weights), w: unused.
    flags2: vec4<u32>,
    // x: a sampled gradient-texture xyz times this is the gradient in texel units per world unit.
    gradient_map: vec4<f32>,
}

// The technique (TECHNIQUE_*), fixed per pipeline so that only its branch is compiled.
override TECHNIQUE: u32 = 0u;
// Blinn–Phong on or off, fixed per pipeline for the same reason.
override SHADING: bool = false;
// The reconstruction filter: 0 trilinear, 1 tricubic B-spline (Sigg & Hadwiger).
override FILTER: u32 = 0u;
// Gradients from the precomputed texture (one filtered fetch) instead of central differences
// of the reconstructed field (six reconstructions).
override GRADIENT_TEXTURE: bool = false;

const TECHNIQUE_POST: u32 = 0u;
const TECHNIQUE_TABLE: u32 = 1u;
const TECHNIQUE_PRE: u32 = 2u;
const TECHNIQUE_TF2D: u32 = 3u;
const FILTER_TRICUBIC: u32 = 1u;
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
// Precomputed voxel gradients (rgba16float, xyz / gradient_map.x), filtered by gradient_sampler.
@group(0) @binding(7) var gradients: texture_3d<f32>;
@group(0) @binding(8) var gradient_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    // (-1, -1), (3, -1), (-1, 3): one triangle covering the viewport.
    let x = f32((index << 1u) & 2u);
    let y = f32(index & 2u);
    return vec4<f32>(x * 2.0 - 1.0, y * 2.0 - 1.0, 0.0, 1.0);
}

// The reconstructed scalar at p (volume space): trilinear or tricubic B-spline.
fn sample_volume(p: vec3<f32>) -> f32 {
    if FILTER == FILTER_TRICUBIC {
        return tricubic_bspline(p);
    }
    if params.flags.w != 0u {
        return textureSampleLevel(volume, volume_sampler, p, 0.0).r;
    }
    return trilinear_loads(p);
}

// One trilinear fetch for the B-spline: the linear sampler when the format is filterable,
// else the same interpolation from eight textureLoads (identical weights, slower).
fn trilinear_fetch(p: vec3<f32>) -> f32 {
    if params.flags2.z != 0u {
        return textureSampleLevel(volume, volume_sampler, p, 0.0).r;
    }
    return trilinear_loads(p);
}

// Tricubic uniform B-spline from eight trilinear fetches (Sigg & Hadwiger, GPU Gems 2, ch. 20):
// along each axis the four weights w0..w3 of the cubic B-spline combine pairwise into two
// linear fetches at i − 1 + w1/(w0 + w1) and i + 1 + w3/(w2 + w3) with weights w0 + w1 and
// w2 + w3. The border clamps as the trilinear filter does.
fn tricubic_bspline(p: vec3<f32>) -> f32 {
    let dims = vec3<f32>(textureDimensions(volume));
    let x = p * dims - 0.5;
    let i = floor(x);
    let f = x - i;
    let f2 = f * f;
    let f3 = f2 * f;
    let w0 = (1.0 - 3.0 * f + 3.0 * f2 - f3) / 6.0;
    let w1 = (4.0 - 6.0 * f2 + 3.0 * f3) / 6.0;
    let w2 = (1.0 + 3.0 * f + 3.0 * f2 - 3.0 * f3) / 6.0;
    let w3 = f3 / 6.0;
    let g0 = w0 + w1;
    let g1 = w2 + w3;
    // Index-space positions, then volume space (texel centres at (k + ½)/dims).
    let c0 = (i - 1.0 + w1 / g0 + 0.5) / dims;
    let c1 = (i + 1.0 + w3 / g1 + 0.5) / dims;
    let v000 = trilinear_fetch(vec3<f32>(c0.x, c0.y, c0.z));
    let v100 = trilinear_fetch(vec3<f32>(c1.x, c0.y, c0.z));
    let v010 = trilinear_fetch(vec3<f32>(c0.x, c1.y, c0.z));
    let v110 = trilinear_fetch(vec3<f32>(c1.x, c1.y, c0.z));
    let v001 = trilinear_fetch(vec3<f32>(c0.x, c0.y, c1.z));
    let v101 = trilinear_fetch(vec3<f32>(c1.x, c0.y, c1.z));
    let v011 = trilinear_fetch(vec3<f32>(c0.x, c1.y, c1.z));
    let v111 = trilinear_fetch(vec3<f32>(c1.x, c1.y, c1.z));
    let y0 = g0.z * (g0.y * (g0.x * v000 + g1.x * v100) + g1.y * (g0.x * v010 + g1.x * v110));
    let y1 = g1.z * (g0.y * (g0.x * v001 + g1.x * v101) + g1.y * (g0.x * v011 + g1.x * v111));
    return y0 + y1;
}

// Trilinear reconstruction at p (volume space), voxel centres at (i + ½)/dims, clamped at the
// border voxels (what a linear sampler with clamp-to-edge does).
fn trilinear_loads(p: vec3<f32>) -> f32 {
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
    if GRADIENT_TEXTURE {
        return textureSampleLevel(gradients, gradient_sampler, p, 0.0).xyz * params.gradient_map.x;
    }
    let h = 1.0 / vec3<f32>(textureDimensions(volume));
    let gx = sample_volume(p + vec3<f32>(h.x, 0.0, 0.0)) - sample_volume(p - vec3<f32>(h.x, 0.0, 0.0));
    let gy = sample_volume(p + vec3<f32>(0.0, h.y, 0.0)) - sample_volume(p - vec3<f32>(0.0, h.y, 0.0));
    let gz = sample_volume(p + vec3<f32>(0.0, 0.0, h.z)) - sample_volume(p - vec3<f32>(0.0, 0.0, h.z));
    return vec3<f32>(gx, gy, gz) * params.inv_two_spacing.xyz;
}

// Blinn–Phong on a premultiplied colour with the gradient g: two-sided (the normal is turned
// towards the viewer, so the sign of the gradient does not matter), with the headlight
// (light = viewer) or the fixed light of params.light. Where the gradient vanishes the colour is
// left unshaded.
fn shade(c: vec4<f32>, g: vec3<f32>, to_eye_world: vec3<f32>) -> vec4<f32> {
    let len = length(g);
    if len < 1e-12 {
        return c;
    }
    // World and volume axes are parallel (world_from_volume is a scale and a translation), so
    // the gradient's components are already world components.
    var n = g / len;
    let v = to_eye_world;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    var l = v;
    if params.light.w != 0.0 {
        l = params.light.xyz;
    }
    let h = normalize(l + v);
    let diffuse = max(dot(n, l), 0.0);
    var specular = 0.0;
    if diffuse > 0.0 {
        specular = pow(max(dot(n, h), 0.0), params.shading.w);
    }
    let lit = c.rgb * (params.shading.x + params.shading.y * diffuse) + params.shading.z * specular * c.a;
    return vec4<f32>(lit, c.a);
}

// Where the segment from s_f to s_b (texel units) first crosses one of the iso values: x the
// fraction of the segment (−1 when it crosses none), y that iso value.
fn iso_crossing(s_f: f32, s_b: f32) -> vec2<f32> {
    let count = params.flags2.x;
    var best = vec2<f32>(-1.0, 0.0);
    let d = s_b - s_f;
    for (var i = 0u; i < count; i = i + 1u) {
        let iso = params.iso_values[i];
        if (s_f - iso) * (s_b - iso) <= 0.0 && abs(d) > 1e-12 {
            let w = clamp((iso - s_f) / d, 0.0, 1.0);
            if best.x < 0.0 || w < best.x {
                best = vec2<f32>(w, iso);
            }
        }
    }
    return best;
}

// Table coordinates (u_f, u_b) of a segment moved, near each iso value, so that all four
// entries of the bilinear footprint lie on the segment's own sides of it: a crossing segment
// reads only crossing entries, a segment on one side only entries on that side. Otherwise a
// segment whose end lies within one entry of the surface blends crossing with non-crossing
// entries: the surface turns partly transparent on one segment and leaks onto the next. The
// coordinates move by less than one entry; iso values closer than one entry apart may conflict.
fn snap_to_iso_sides(uv: vec2<f32>) -> vec2<f32> {
    let n = f32(textureDimensions(table).x);
    var out = uv;
    for (var i = 0u; i < params.flags2.x; i = i + 1u) {
        let u_iso = params.iso_values[i] * params.value_map.z + params.value_map.w;
        let k = u_iso * n - 0.5;
        // The last entry centre below the iso value and the first at or above it, as
        // coordinates (an entry crosses v when centre_f < v ≤ centre_b, as the table has it).
        let below = (ceil(k) - 1.0 + 0.5) / n;
        let above = (ceil(k) + 0.5) / n;
        let f_above = uv.x >= u_iso;
        let b_above = uv.y >= u_iso;
        out.x = select(min(out.x, below), max(out.x, above), f_above);
        out.y = select(min(out.y, below), max(out.y, above), b_above);
    }
    return out;
}

// Rescales a premultiplied table entry computed for step d to the frame's step d′ = r·d:
// α′ = 1 − (1 − α)^r, C′ = C·α′/α (exact for constant segments).
fn rescale_entry(c: vec4<f32>, r: f32) -> vec4<f32> {
    let a = clamp(c.a, 0.0, 1.0);
    if a <= 0.0 {
        return c * r;
    }
    let a2 = select(1.0 - pow(1.0 - a, r), 1.0, a >= 1.0);
    return vec4<f32>(c.rgb * (a2 / a), a2);
}

// Ray–box intersection with [lo, hi] (volume space): (t entry, t exit); empty when exit ≤ entry.
fn ray_box(origin: vec3<f32>, inv: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    let t_a = (lo - origin) * inv;
    let t_b = (hi - origin) * inv;
    let t_lo = min(t_a, t_b);
    let t_hi = max(t_a, t_b);
    return vec2<f32>(max(max(t_lo.x, t_lo.y), t_lo.z), min(min(t_hi.x, t_hi.y), t_hi.z));
}

// How much of the pixel an edge of the volume box covers at q (volume space, on the box's
// surface): the second-smallest world distance to a face is the distance to the nearest edge,
// compared with half the outline width in world units at that distance from the eye.
fn edge_coverage(q: vec3<f32>) -> f32 {
    let e = params.extent_world.xyz;
    let d = min(q, vec3<f32>(1.0) - q) * e;
    let lo = min(d.x, min(d.y, d.z));
    let hi = max(d.x, max(d.y, d.z));
    let mid = d.x + d.y + d.z - lo - hi;
    let q_world = (q - vec3<f32>(0.5)) * e;
    let pixel_world = params.eye_world.w * length(q_world - params.eye_world.xyz);
    let half_width = 0.5 * params.extent_world.w * pixel_world;
    return 1.0 - smoothstep(half_width - 0.5 * pixel_world, half_width + 0.5 * pixel_world, mid);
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
    let inv = 1.0 / dir;

    // The outline: the volume box's edges where the ray enters (drawn over the volume) and
    // leaves it (drawn behind the volume, so material in front dims or hides them).
    var front_edge = 0.0;
    var back_background = background.rgb;
    if params.extent_world.w > 0.0 {
        let tv = ray_box(origin, inv, vec3<f32>(0.0), vec3<f32>(1.0));
        if tv.y > max(tv.x, 0.0) {
            if tv.x >= 0.0 {
                front_edge = edge_coverage(origin + dir * tv.x);
            }
            let back_edge = edge_coverage(origin + dir * tv.y);
            back_background = mix(background.rgb, params.outline.rgb, back_edge);
        }
    }

    // The ray marches through the clip box (already inside [0, 1]³) from the near plane on
    // (t = 0), so a camera inside the volume sees from the near plane on.
    let tc = ray_box(origin, inv, params.clip_lo.xyz, params.clip_hi.xyz);
    var t0 = max(tc.x, 0.0);
    let t1 = tc.y;
    var acc = vec4<f32>(0.0);
    if t1 > t0 {
        acc = march(origin, dir, dir_world, t0, t1, frag.xy);
    }
    let composited = acc.rgb + (1.0 - acc.a) * back_background;
    return vec4<f32>(mix(composited, params.outline.rgb, front_edge), 1.0);
}

// Front-to-back compositing from t0 to t1 (volume-space ray parameter): premultiplied RGBA.
fn march(
    origin: vec3<f32>,
    dir: vec3<f32>,
    dir_world: vec3<f32>,
    t_enter: f32,
    t1: f32,
    pixel: vec2<f32>,
) -> vec4<f32> {
    let step = params.march.x;
    var t0 = t_enter;
    if params.flags.z != 0u {
        t0 = t0 + step * pixel_hash(pixel);
    }
    let span = max(t1 - t0, 0.0);
    let steps = min(u32(floor(span / step)) + 1u, u32(params.march.z));
    let exponent = params.march.y;
    let rescale = params.march.w;
    let technique = TECHNIQUE;
    let shading_on = SHADING;
    let to_eye = -dir_world;

    var acc = vec4<f32>(0.0);
    var s_prev = sample_volume(origin + dir * t0);
    // The gradient at the previous sample, when it was computed there.
    var g_prev = vec3<f32>(0.0);
    var g_prev_valid = false;
    for (var k = 0u; k < steps; k = k + 1u) {
        let p = origin + dir * (t0 + f32(k) * step);
        var s = s_prev;
        if k > 0u && technique != TECHNIQUE_PRE {
            s = sample_volume(p);
        }
        var c = vec4<f32>(0.0);
        var g = vec3<f32>(0.0);
        var g_valid = false;
        var crossing = vec2<f32>(-1.0, 0.0);
        if technique == TECHNIQUE_POST {
            let tf = lut_at(s * params.value_map.x + params.value_map.y);
            // Opacity correction: a per opacity unit distance becomes 1 − (1 − a)^(d/u).
            let a = clamp(tf.a, 0.0, 1.0);
            let alpha = select(1.0 - pow(1.0 - a, exponent), 1.0, a >= 1.0);
            c = vec4<f32>(tf.rgb * alpha, alpha);
        } else if technique == TECHNIQUE_TF2D {
            g = gradient(p);
            g_valid = true;
            let tf = bilinear(
                tf2d,
                vec2<f32>(
                    s * params.tf2d_map.x + params.tf2d_map.y,
                    length(g) * params.tf2d_map.z + params.tf2d_map.w,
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
            var uv = vec2<f32>(
                s_prev * params.value_map.z + params.value_map.w,
                s * params.value_map.z + params.value_map.w,
            );
            if params.flags2.x > 0u {
                crossing = iso_crossing(s_prev, s);
                uv = snap_to_iso_sides(uv);
            }
            c = table_at(uv.x, uv.y);
            if rescale != 1.0 {
                c = rescale_entry(c, rescale);
            }
        }
        if shading_on && c.a > 0.0 {
            if technique == TECHNIQUE_TABLE {
                // A segment: at an iso crossing the gradient there; else the mean of the front
                // and back gradients, the front one kept from the previous sample (a segment
                // after an unshaded one has only its back gradient). One gradient per segment
                // either way: lavapipe runs both sides of a divergent branch, so the position is
                // selected and the gradient taken once.
                let p_prev = p - step * dir;
                let at_iso = crossing.x >= 0.0;
                let q = select(p, mix(p_prev, p, crossing.x), at_iso);
                let g_q = gradient(q);
                var g_shade = g_q;
                if !at_iso {
                    g = g_q;
                    g_valid = true;
                    g_shade = select(g_q, 0.5 * (g_prev + g_q), g_prev_valid);
                }
                c = shade(c, g_shade, to_eye);
            } else {
                // Post, pre and the 2D TF shade at the sample (the 2D TF reuses its gradient).
                if !g_valid {
                    g = gradient(p);
                    g_valid = true;
                }
                c = shade(c, g, to_eye);
            }
        }
        acc = acc + (1.0 - acc.a) * c;
        s_prev = s;
        g_prev = g;
        g_prev_valid = g_valid;
        if acc.a >= OPAQUE_ENOUGH {
            break;
        }
    }
    return acc;
}
