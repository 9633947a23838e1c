// Volumetric shadows and ambient occlusion (Engel & Ertl, EG 2002 STAR, §5.4): the compute
// passes that fill the light volume and the occlusion volume the ray caster reads (march.wgsl,
// `grid_at` in shade.wgsl). Joined after params, reconstruct and classify, so every sample
// here is reconstructed and classified exactly as the frame's own (`CLASSIFY`, `FILTER`,
// `GRADIENT_TEXTURE`): what the frame shows is what casts shadows, pre-integrated segments and
// iso-surfaces included; what the clip box and planes cut away casts none. A multi-channel
// image's light is every channel's 1D TF together (channels_alpha); a label map that restricts
// the intensity to labels restricts its shadows alike, and its surfaces cast shadows as the
// frame draws them: light that changes label between two points crosses the surface it leaves
// and the one it enters (label_surfaces_keep).
//
// Grids span the volume box with texel centres at (i + ½)/n (volume space), stored x fastest.
//
// The light volume holds per texel the light's transmittance from the box's boundary up to that
// point. It is swept one dispatch per slice across the light's dominant axis, slices in the
// order the light meets them (half-angle slicing's light buffer, Kniss et al., without the
// slices): a texel's light is that of the slice `jump` slices back at the point where the light
// crossed it (bilinear; light entering through a side face is 1) — each bilinear read blurs a
// slanted light's shadow edge, so reading several slices back blurs it √jump times less — times the
// transmittance of the segment between, classified at its ends and at `sub_steps` − 1 points
// between — at most one volume texel apart along the axis and a quarter texel across it, so a
// one-voxel wall is sampled within an eighth of a texel of its centre whatever its slant, and on
// a coarser light grid. Forward scattering
// (Kniss's translucency) blurs the previous slice: the mean of the point and four taps
// `softness` texels beside it, so light spreads into the shadow as it travels.
//
// The occlusion volume holds per texel how open its surroundings are: the light's transmittance
// along 14 directions (the axes and the diagonals) over `ao_radius_world`, averaged, doubled
// and capped at 1 — a point on a flat open surface, half of whose directions the material below
// it blocks, is unoccluded; in a pit or a crease it is darker; in empty space it is 1.
//
// imports: raycast/params.wgsl, raycast/reconstruct.wgsl, raycast/classify.wgsl, raycast/channels.wgsl, raycast/labels.wgsl

struct LightPass {
    // The light grid, texels per axis.
    light_dims: vec3<u32>,
    // Which slice of the sweep this dispatch fills (0: the first the light meets).
    slice: u32,
    // The occlusion grid, texels per axis.
    ao_dims: vec3<u32>,
    // The light's dominant axis (0, 1, 2).
    axis: u32,
    // One slice back along the light, light-grid texels (component `axis` is ±1).
    back_texels: vec3<f32>,
    // Classified points per slice step.
    sub_steps: u32,
    // A sub-step's world length over the opacity unit distance, and over the table's step.
    sub_over_unit: f32,
    sub_over_table_step: f32,
    // How far, light texels, the previous slice is blurred per slice (0: hard shadows).
    softness: f32,
    // Classified points per occlusion direction.
    ao_steps: u32,
    // The occlusion radius, world units.
    ao_radius_world: f32,
    // The pre-integrated table's step, world units.
    table_step_world: f32,
    // How many slices back a texel reads its light from (fewer in the first slices).
    jump: u32,
    pad_2: f32,
}

@group(3) @binding(0) var<uniform> light_pass: LightPass;
@group(3) @binding(1) var<storage, read_write> light_out: array<f32>;
@group(3) @binding(2) var<storage, read_write> occlusion_out: array<f32>;

// The opacity a point classification (the LUT, the classified volume, the 2D TF) gives a
// stretch of `over_unit` opacity unit distances at `point` (value s): corrected for the length;
// 0 where the clip cuts the point away.
fn point_alpha(point: vec3<f32>, s: f32, over_unit: f32) -> f32 {
    if !kept(point) {
        return 0.0;
    }
    if LABELS && runtime_u32(params.label_restrict) != 0u {
        return point_alpha_unrestricted(point, s, over_unit) * label_sample(point).tf_weight;
    }
    return point_alpha_unrestricted(point, s, over_unit);
}

// point_alpha without the label map's restriction of the intensity.
fn point_alpha_unrestricted(point: vec3<f32>, s: f32, over_unit: f32) -> f32 {
    if CHANNELS > 1u {
        return channels_alpha(point, over_unit);
    }
    if CLASSIFY == CLASSIFY_PRE {
        return opacity_corrected(sample_classified(point).a, over_unit);
    } else if CLASSIFY == CLASSIFY_TF2D {
        let tf = tf2d_classify(point, s, gradient(point));
        return opacity_corrected(tf.a, over_unit);
    }
    return opacity_corrected(lut_at(s * params.lut_scale + params.lut_offset).a, over_unit);
}

// The opacity the pre-integrated (or iso) table gives the segment from value s_front to s_back,
// `over_table` table steps long, with its middle at `middle` (0 where the clip cuts it away).
fn segment_alpha(middle: vec3<f32>, s_front: f32, s_back: f32, over_table: f32) -> f32 {
    if !kept(middle) {
        return 0.0;
    }
    var uv = vec2<f32>(
        s_front * params.table_scale + params.table_offset,
        s_back * params.table_scale + params.table_offset,
    );
    if runtime_u32(params.iso_count) > 0u {
        uv = snap_to_iso_sides(uv);
    }
    let alpha = opacity_corrected(table_at(uv.x, uv.y).a, over_table);
    if LABELS && runtime_u32(params.label_restrict) != 0u {
        return alpha * label_sample(middle).tf_weight;
    }
    return alpha;
}

// What the label surfaces between two points let through: 1 within one label; else the
// transmittance of the surface of the label left (l_a) and of the label entered (l_b), as
// label_crossing draws them; none where the clip cuts the crossing away.
fn label_surfaces_keep(middle: vec3<f32>, l_a: u32, l_b: u32) -> f32 {
    if l_a == l_b || !kept(middle) {
        return 1.0;
    }
    return (1.0 - label_surface(l_a).a) * (1.0 - label_surface(l_b).a);
}

// The texel of the light grid at integer coordinates `i`.
fn light_index(i: vec3<u32>) -> u32 {
    let n = light_pass.light_dims;
    return (i.z * n.y + i.y) * n.x + i.x;
}

// The light of slice `slice_k` at q (light-grid texel coordinates, centres at i + ½), bilinear
// across the slice; taps outside the grid are 1 (light from outside the box).
fn slice_light(q: vec3<f32>, slice_k: u32) -> f32 {
    let a = light_pass.axis;
    let b = (a + 1u) % 3u;
    let c = (a + 2u) % 3u;
    let n = vec3<i32>(light_pass.light_dims);
    let fb = q[b] - 0.5;
    let fc = q[c] - 0.5;
    let ib = i32(floor(fb));
    let ic = i32(floor(fc));
    let wb = fb - f32(ib);
    let wc = fc - f32(ic);
    var sum = 0.0;
    for (var dc = 0; dc < 2; dc = dc + 1) {
        for (var db = 0; db < 2; db = db + 1) {
            let jb = ib + db;
            let jc = ic + dc;
            var t = 1.0;
            if jb >= 0 && jb < n[b] && jc >= 0 && jc < n[c] {
                var idx = vec3<u32>(0u);
                idx[a] = slice_k;
                idx[b] = u32(jb);
                idx[c] = u32(jc);
                t = light_out[light_index(idx)];
            }
            let w = select(1.0 - wb, wb, db == 1) * select(1.0 - wc, wc, dc == 1);
            sum = sum + w * t;
        }
    }
    return sum;
}

// One slice of the sweep: invocation (x, y) is the texel at lateral coordinates (x, y) of slice
// `light_pass.slice`.
@compute @workgroup_size(8, 8, 1)
fn sweep(@builtin(global_invocation_id) id: vec3<u32>) {
    opaque_zero = u32(id.x == 0xffffffffu);
    let a = light_pass.axis;
    let b = (a + 1u) % 3u;
    let c = (a + 2u) % 3u;
    let n = light_pass.light_dims;
    if id.x >= n[b] || id.y >= n[c] {
        return;
    }
    let back = light_pass.back_texels;
    // The light travels towards +axis when one slice back is −1.
    let forward = back[a] < 0.0;
    let k = select(n[a] - 1u - light_pass.slice, light_pass.slice, forward);
    var idx = vec3<u32>(0u);
    idx[a] = k;
    idx[b] = id.x;
    idx[c] = id.y;
    if runtime_u32(light_pass.slice) == 0u {
        light_out[light_index(idx)] = 1.0;
        return;
    }
    let pos = vec3<f32>(idx) + vec3<f32>(0.5);
    let jump = min(light_pass.jump, light_pass.slice);
    let q = pos + back * f32(jump);
    let prev_k = select(k + jump, k - jump, forward);
    var t = slice_light(q, prev_k);
    if runtime_f32(light_pass.softness) > 0.0 {
        // The blur's variance grows with the distance travelled: √jump per read.
        let r = light_pass.softness * sqrt(f32(jump));
        var e_b = vec3<f32>(0.0);
        e_b[b] = r;
        var e_c = vec3<f32>(0.0);
        e_c[c] = r;
        let spread = slice_light(q + e_b, prev_k) + slice_light(q - e_b, prev_k)
            + slice_light(q + e_c, prev_k) + slice_light(q - e_c, prev_k);
        t = (t + spread) / 5.0;
    }
    // The segment from q to pos in sub_steps stretches: the table reads each stretch's two
    // ends; a point classification takes half of each stretch from either end (the
    // trapezoid rule), so both the previous slice's point and this one are classified.
    let nf = vec3<f32>(n);
    let from_vol = q / nf;
    let to_vol = pos / nf;
    let m = runtime_u32(max(light_pass.sub_steps, 1u) * jump);
    var x_a = from_vol;
    var s_a = sample_volume(x_a);
    let half_unit = 0.5 * light_pass.sub_over_unit;
    var keep_a = 1.0 - point_alpha(x_a, s_a, half_unit);
    var l_a = 0u;
    if LABELS {
        l_a = label_sample(x_a).label;
    }
    for (var j = 0u; j < m; j = j + 1u) {
        let x_b = mix(from_vol, to_vol, f32(j + 1u) / f32(m));
        let s_b = sample_volume(x_b);
        if CLASSIFY == CLASSIFY_TABLE && CHANNELS == 1u {
            t = t * (1.0 - segment_alpha(0.5 * (x_a + x_b), s_a, s_b, light_pass.sub_over_table_step));
        } else {
            let keep_b = 1.0 - point_alpha(x_b, s_b, half_unit);
            t = t * keep_a * keep_b;
            keep_a = keep_b;
        }
        if LABELS {
            let l_b = label_sample(x_b).label;
            t = t * label_surfaces_keep(0.5 * (x_a + x_b), l_a, l_b);
            l_a = l_b;
        }
        x_a = x_b;
        s_a = s_b;
    }
    light_out[light_index(idx)] = t;
}

// Occlusion direction d of 14: the three axes both ways (0–5), then the eight diagonals
// (computed, not read from a constant array, which some drivers copy per invocation).
fn ao_direction(d: u32) -> vec3<f32> {
    if d < 6u {
        var axis = vec3<f32>(0.0);
        axis[d / 2u] = select(1.0, -1.0, (d & 1u) == 1u);
        return axis;
    }
    let m = d - 6u;
    return vec3<f32>(
        select(1.0, -1.0, (m & 1u) != 0u),
        select(1.0, -1.0, (m & 2u) != 0u),
        select(1.0, -1.0, (m & 4u) != 0u),
    ) * 0.57735026;
}

// One texel of the occlusion grid per invocation; a pass fills the four layers from
// `light_pass.slice` on.
@compute @workgroup_size(4, 4, 4)
fn occlusion(@builtin(global_invocation_id) global_id: vec3<u32>) {
    opaque_zero = u32(global_id.x == 0xffffffffu);
    let n = light_pass.ao_dims;
    let id = global_id + vec3<u32>(0u, 0u, runtime_u32(light_pass.slice));
    if any(id >= n) {
        return;
    }
    let p = (vec3<f32>(id) + vec3<f32>(0.5)) / vec3<f32>(n);
    let steps = runtime_u32(max(light_pass.ao_steps, 1u));
    let h_world = light_pass.ao_radius_world / f32(steps);
    let over_unit = h_world / params.step_len_world * params.step_over_unit;
    let over_table = h_world / light_pass.table_step_world;
    let s_p = sample_volume(p);
    var l_p = 0u;
    if LABELS {
        l_p = label_sample(p).label;
    }
    var open = 0.0;
    for (var d = 0u; d < 14u; d = d + 1u) {
        let delta = ao_direction(d) * h_world / params.extent_world;
        var t = 1.0;
        var s_prev = s_p;
        var l_prev = l_p;
        for (var j = 1u; j <= steps; j = j + 1u) {
            let x = p + delta * f32(j);
            let s = sample_volume(x);
            if CLASSIFY == CLASSIFY_TABLE && CHANNELS == 1u {
                t = t * (1.0 - segment_alpha(x - 0.5 * delta, s_prev, s, over_table));
            } else {
                t = t * (1.0 - point_alpha(x, s, over_unit));
            }
            if LABELS {
                let l = label_sample(x).label;
                t = t * label_surfaces_keep(x - 0.5 * delta, l_prev, l);
                l_prev = l;
            }
            s_prev = s;
        }
        open = open + t;
    }
    occlusion_out[(id.z * n.y + id.y) * n.x + id.x] = min(2.0 * open / 14.0, 1.0);
}
