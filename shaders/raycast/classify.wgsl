// Volume ray casting, stage 3 of 6: classification — the 1D TF, the 2D TF and the
// pre-integrated table as the shader reads them, opacity correction for the step, the
// iso-surface helpers of the table lookup (Engel & Ertl, EG 2002 STAR, §4, §6, §8), and what
// the clip box and planes keep.
//
// imports: raycast/params.wgsl, raycast/reconstruct.wgsl

// Opacity correction: an opacity a per opacity unit distance becomes 1 − (1 − a)^exponent over
// a step, exponent = step / unit distance (exactly 1 for a ≥ 1).
fn opacity_corrected(a_unit: f32, exponent: f32) -> f32 {
    let a = clamp(a_unit, 0.0, 1.0);
    return select(1.0 - pow(1.0 - a, exponent), 1.0, a >= 1.0);
}

// The 1D TF (non-premultiplied RGBA) at u ∈ [0, 1], texel centres at (k + ½)/n, linear between
// them and clamped at the ends — the convention the pre-integrator assumes.
fn lut_at(u: f32) -> vec4<f32> {
    return lut_row_at(u, 0);
}

// The 1D TF with its opacity corrected for the frame's step (row 1, written for
// params.step_over_unit): the colour, and the opacity over one step.
fn lut_corrected_at(u: f32) -> vec4<f32> {
    return lut_row_at(u, 1);
}

fn lut_row_at(u: f32, row: i32) -> vec4<f32> {
    let n = i32(textureDimensions(lut).x);
    let f = clamp(u * f32(n) - 0.5, 0.0, f32(n - 1));
    let k0 = i32(floor(f));
    let k1 = min(k0 + 1, n - 1);
    let a = textureLoad(lut, vec2<i32>(k0, row), 0);
    let b = textureLoad(lut, vec2<i32>(k1, row), 0);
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

// Rows row0 to row0 + rows − 1 of a table (one layer of a stacked 2D TF) at uv ∈ [0, 1]²,
// bilinear between texel centres, clamped at the layer's edges.
fn bilinear_rows(t: texture_2d<f32>, uv: vec2<f32>, row0: i32, rows: i32) -> vec4<f32> {
    let n = vec2<i32>(i32(textureDimensions(t).x), rows);
    let last = n - vec2<i32>(1);
    let f = clamp(uv * vec2<f32>(n) - 0.5, vec2<f32>(0.0), vec2<f32>(last));
    let i0 = vec2<i32>(floor(f));
    let i1 = min(i0 + vec2<i32>(1), last);
    let w = f - vec2<f32>(i0);
    let c00 = textureLoad(t, vec2<i32>(i0.x, row0 + i0.y), 0);
    let c10 = textureLoad(t, vec2<i32>(i1.x, row0 + i0.y), 0);
    let c01 = textureLoad(t, vec2<i32>(i0.x, row0 + i1.y), 0);
    let c11 = textureLoad(t, vec2<i32>(i1.x, row0 + i1.y), 0);
    return mix(mix(c00, c10, w.x), mix(c01, c11, w.x), w.y);
}

// The fields a 2D TF's vertical or third axis reads (params.tf2d_axis, tf2d_third_axis).
const TF2D_AXIS_GRADIENT: u32 = 0u;
const TF2D_AXIS_SECOND: u32 = 1u;
const TF2D_AXIS_NONE: u32 = 3u;
// A multi-channel image's 2D TF axis reading drawn channel j's value: TF2D_AXIS_CHANNEL + j.
const TF2D_AXIS_CHANNEL: u32 = 4u;

// f″ along the gradient at p (Kindlmann & Durkin; the report's §6), texel units per world unit²:
// the second difference of the reconstructed field one smallest voxel spacing either side of p
// along ∇f's direction (s the value at p, g its gradient); 0 where the gradient vanishes.
fn second_derivative(p: vec3<f32>, s: f32, g: vec3<f32>) -> f32 {
    if length(g) <= 1e-20 {
        return 0.0;
    }
    let step = gradient_step(g);
    let h_world = step.w;
    return (sample_volume(p + step.xyz) - 2.0 * s + sample_volume(p - step.xyz)) / (h_world * h_world);
}

// The second difference's step along a non-zero gradient g (world units per axis, along the
// volume's axes): xyz the offset in volume space, one smallest voxel spacing long; w that
// length in world units.
fn gradient_step(g: vec3<f32>) -> vec4<f32> {
    let k = params.inv_two_spacing_world;
    let h_world = 0.5 / max(max(k.x, k.y), k.z);
    return vec4<f32>(normalize(g) * h_world / params.extent_world, h_world);
}

// The field `axis` names at p (value s, gradient g), texel units.
fn tf2d_field(axis: u32, p: vec3<f32>, s: f32, g: vec3<f32>) -> f32 {
    if axis == TF2D_AXIS_SECOND {
        return second_derivative(p, s, g);
    }
    return length(g);
}

// The 2D TF (non-premultiplied RGBA) at p with value s and gradient g: bilinear in the
// (value, vertical axis) plane, and with a third axis linear between the two layers around
// its coordinate (Kniss's 3D TF, the report's §6), clamped at the ends.
fn tf2d_classify(p: vec3<f32>, s: f32, g: vec3<f32>) -> vec4<f32> {
    let y_field = tf2d_field(runtime_u32(params.tf2d_axis), p, s, g);
    let uv = vec2<f32>(
        s * params.tf2d_value_scale + params.tf2d_value_offset,
        y_field * params.tf2d_gradient_scale + params.tf2d_gradient_offset,
    );
    let third = runtime_u32(params.tf2d_third_axis);
    if third == TF2D_AXIS_NONE {
        return bilinear(tf2d, uv);
    }
    let layers = i32(max(runtime_u32(params.tf2d_layers), 1u));
    let rows = i32(textureDimensions(tf2d).y) / layers;
    let z = tf2d_field(third, p, s, g) * params.tf2d_third_scale + params.tf2d_third_offset;
    let fz = clamp(z * f32(layers) - 0.5, 0.0, f32(layers - 1));
    let k0 = i32(floor(fz));
    let k1 = min(k0 + 1, layers - 1);
    let a = bilinear_rows(tf2d, uv, k0 * rows, rows);
    let b = bilinear_rows(tf2d, uv, k1 * rows, rows);
    return mix(a, b, fz - f32(k0));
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

// Where the segment from s_f to s_b (texel units) first crosses one of the iso values: x the
// fraction of the segment (−1 when it crosses none), y that iso value.
fn iso_crossing(s_f: f32, s_b: f32) -> vec2<f32> {
    let count = runtime_u32(params.iso_count);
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
    for (var i = 0u; i < runtime_u32(params.iso_count); i = i + 1u) {
        let u_iso = params.iso_values[i] * params.table_scale + params.table_offset;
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
    let a2 = opacity_corrected(a, r);
    return vec4<f32>(c.rgb * (a2 / a), a2);
}

// Whether p (volume space) is kept by the clip box and the enabled clip planes.
fn kept(p: vec3<f32>) -> bool {
    if any(p < params.clip_lo) || any(p > params.clip_hi) {
        return false;
    }
    for (var i = 0u; i < runtime_u32(params.clip_plane_count); i = i + 1u) {
        let plane = params.clip_planes[i];
        if dot(plane.xyz, p) + plane.w < 0.0 {
            return false;
        }
    }
    return true;
}

// Ray–box intersection with [lo, hi] (volume space): (t entry, t exit); empty when exit ≤ entry.
fn ray_box(origin: vec3<f32>, inv: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    let t_a = (lo - origin) * inv;
    let t_b = (hi - origin) * inv;
    let t_lo = min(t_a, t_b);
    let t_hi = max(t_a, t_b);
    return vec2<f32>(max(max(t_lo.x, t_lo.y), t_lo.z), min(min(t_hi.x, t_hi.y), t_hi.z));
}

// The brick grid in volume space: bricks per unit along each axis, and one brick's size (the
// two taken once per ray, so the leap's look-up divides nothing).
struct BrickGrid {
    per_unit: vec3<f32>,
    size: vec3<f32>,
}

fn brick_grid() -> BrickGrid {
    let texels = volume_texels();
    return BrickGrid(texels / params.brick_voxels, params.brick_voxels / texels);
}

// The region of empty space around p: (t where the ray leaves it, 1) when p's brick is at
// distance d > 0 from every brick the classification may colour — so the cube of bricks within
// d − 1 of it is empty — else (t where the ray leaves p's brick, 0).
fn empty_region(origin: vec3<f32>, inv: vec3<f32>, p: vec3<f32>, grid: BrickGrid) -> vec2<f32> {
    let counts = vec3<i32>(textureDimensions(brick_distance));
    let brick = clamp(vec3<i32>(floor(p * grid.per_unit)), vec3<i32>(0), counts - vec3<i32>(1));
    let d = i32(textureLoad(brick_distance, brick, 0).r);
    let reach = vec3<i32>(max(d - 1, 0));
    let lo = vec3<f32>(brick - reach) * grid.size;
    let hi = vec3<f32>(brick + reach + vec3<i32>(1)) * grid.size;
    return vec2<f32>(ray_box(origin, inv, lo, hi).y, select(0.0, 1.0, d > 0));
}

// The camera ray through `pixel` (framebuffer coordinates, y down): its origin on the near
// plane (world space) and its unit direction (world space).
struct CameraRay {
    origin_world: vec3<f32>,
    dir_world: vec3<f32>,
}

fn camera_ray(pixel: vec2<f32>) -> CameraRay {
    let ndc = vec2<f32>(
        pixel.x / params.viewport_px.x * 2.0 - 1.0,
        1.0 - pixel.y / params.viewport_px.y * 2.0,
    );
    let near_h = params.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far_h = params.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let origin_world = near_h.xyz / near_h.w;
    return CameraRay(origin_world, normalize(far_h.xyz / far_h.w - origin_world));
}
