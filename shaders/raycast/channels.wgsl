// Volume ray casting, multi-channel images: the channels' reconstruction and classification.
// The volume texture holds up to four channels of one grid in its components (rgba16float, each
// channel's range mapped onto [0, 1]), so one filtered fetch gives every channel at once;
// `lut` holds one row per drawn channel and `table` one n × n block per channel, stacked
// vertically. Each channel is classified by its own TF; a sample's channels combine with their
// emissions added and opacity 1 − Π(1 − αᵢ), so channels interleave in depth along the ray
// instead of lying one image over another.
//
// imports: raycast/params.wgsl, raycast/reconstruct.wgsl, raycast/classify.wgsl

// Every channel at p (volume space), trilinear (the sampler's filtering), clamped at the
// border voxels; each in [0, 1] over its channel's range. A bricked image's pool texels carry
// every channel too: the filtered fetch lands between the eight voxels the page table names
// (inside the slot, whose border makes the blend seamless).
fn sample_channels(p: vec3<f32>) -> vec4<f32> {
    if BRICKED {
        let c = bricked_corner(p);
        let pool = vec3<f32>(textureDimensions(volume));
        return textureSampleLevel(volume, volume_sampler, (vec3<f32>(c.i0) + c.w + 0.5) / pool, 0.0);
    }
    return textureSampleLevel(volume, volume_sampler, p, 0.0);
}

// Central differences of every channel at once (six fetches): the x, y and z differences, each
// a vec4 over the channels, in texel units per world unit (only their directions shade).
struct ChannelGradients {
    x: vec4<f32>,
    y: vec4<f32>,
    z: vec4<f32>,
}

fn channel_gradients(p: vec3<f32>) -> ChannelGradients {
    let h = 1.0 / volume_texels();
    let k = params.inv_two_spacing_world;
    let gx = sample_channels(p + vec3<f32>(h.x, 0.0, 0.0)) - sample_channels(p - vec3<f32>(h.x, 0.0, 0.0));
    let gy = sample_channels(p + vec3<f32>(0.0, h.y, 0.0)) - sample_channels(p - vec3<f32>(0.0, h.y, 0.0));
    let gz = sample_channels(p + vec3<f32>(0.0, 0.0, h.z)) - sample_channels(p - vec3<f32>(0.0, 0.0, h.z));
    return ChannelGradients(gx * k.x, gy * k.y, gz * k.z);
}

// Channel i's gradient.
fn channel_gradient(g: ChannelGradients, i: u32) -> vec3<f32> {
    return vec3<f32>(g.x[i], g.y[i], g.z[i]);
}

// Channel i's 1D TF (non-premultiplied RGBA) at its texel value v, as lut_at on row i.
fn channel_lut(v: f32, i: u32) -> vec4<f32> {
    let u = v * params.channel_lut_scale[i] + params.channel_lut_offset[i];
    let n = i32(textureDimensions(lut).x);
    let f = clamp(u * f32(n) - 0.5, 0.0, f32(n - 1));
    let k0 = i32(floor(f));
    let k1 = min(k0 + 1, n - 1);
    let a = textureLoad(lut, vec2<i32>(k0, i32(i)), 0);
    let b = textureLoad(lut, vec2<i32>(k1, i32(i)), 0);
    return mix(a, b, f - f32(k0));
}

// Channel i's post-classified sample (premultiplied RGBA), opacity corrected by `exponent`.
fn channel_post(v: f32, i: u32, exponent: f32) -> vec4<f32> {
    let tf = channel_lut(v, i);
    let alpha = opacity_corrected(tf.a, exponent);
    return vec4<f32>(tf.rgb * alpha, alpha);
}

// Channel i's pre-integrated segment (premultiplied RGBA) from front texel value v_f to back v_b,
// bilinear in its block of `table` as table_at in the whole texture.
fn channel_table(v_f: f32, v_b: f32, i: u32) -> vec4<f32> {
    let n = i32(textureDimensions(table).x);
    let scale = params.channel_table_scale[i];
    let offset = params.channel_table_offset[i];
    let f = clamp(
        vec2<f32>(v_f * scale + offset, v_b * scale + offset) * f32(n) - 0.5,
        vec2<f32>(0.0),
        vec2<f32>(f32(n - 1)),
    );
    let i0 = vec2<i32>(floor(f));
    let i1 = min(i0 + vec2<i32>(1), vec2<i32>(n - 1));
    let w = f - vec2<f32>(i0);
    let row = i32(i) * n;
    let c00 = textureLoad(table, vec2<i32>(i0.x, row + i0.y), 0);
    let c10 = textureLoad(table, vec2<i32>(i1.x, row + i0.y), 0);
    let c01 = textureLoad(table, vec2<i32>(i0.x, row + i1.y), 0);
    let c11 = textureLoad(table, vec2<i32>(i1.x, row + i1.y), 0);
    return mix(mix(c00, c10, w.x), mix(c01, c11, w.x), w.y);
}

// Channel i's second derivative along its own gradient g_i at p (s_i its value there), texel
// units per world unit², as classify.wgsl's second_derivative for the scalar field.
fn channel_second_derivative(p: vec3<f32>, s_i: f32, g_i: vec3<f32>, i: u32) -> f32 {
    if length(g_i) <= 1e-20 {
        return 0.0;
    }
    let step = gradient_step(g_i);
    let ahead = sample_channels(p + step.xyz)[i];
    let behind = sample_channels(p - step.xyz)[i];
    return (ahead - 2.0 * s_i + behind) / (step.w * step.w);
}

// The field a channel 2D TF axis reads for channel i (TF2D_AXIS_*; CHANNEL + j: drawn channel
// j's value), from every channel's values s and gradients g at p.
fn channel_field(p: vec3<f32>, s: vec4<f32>, g: ChannelGradients, i: u32, axis: u32) -> f32 {
    if axis >= TF2D_AXIS_CHANNEL {
        return s[axis - TF2D_AXIS_CHANNEL];
    } else if axis == TF2D_AXIS_SECOND {
        return channel_second_derivative(p, s[i], channel_gradient(g, i), i);
    }
    return length(channel_gradient(g, i));
}

// Channel i's 2D TF (non-premultiplied RGBA) with every channel's values s and gradients g at
// p, its vertical axis `axis` (TF2D_AXIS_*): bilinear in its block of `tf2d` (one block of
// rows per drawn channel, stacked), clamped at the block's edges; with a third axis linear
// between the two layers of the block around its coordinate, as tf2d_classify.
fn channel_tf2d(p: vec3<f32>, s: vec4<f32>, g: ChannelGradients, i: u32, axis: u32) -> vec4<f32> {
    let y = channel_field(p, s, g, i, axis);
    let uv = vec2<f32>(
        s[i] * params.channel_tf2d_u_scale[i] + params.channel_tf2d_u_offset[i],
        y * params.channel_tf2d_v_scale[i] + params.channel_tf2d_v_offset[i],
    );
    let layers = i32(max(runtime_u32(params.tf2d_layers), 1u));
    let block = i32(textureDimensions(tf2d).y) / i32(CHANNELS);
    let rows = block / layers;
    let start = i32(i) * block;
    let third = runtime_u32(params.channel_tf2d_third_axis[i]);
    if third == TF2D_AXIS_NONE {
        return bilinear_rows(tf2d, uv, start, rows);
    }
    let z = channel_field(p, s, g, i, third) * params.channel_tf2d_w_scale[i] + params.channel_tf2d_w_offset[i];
    let fz = clamp(z * f32(layers) - 0.5, 0.0, f32(layers - 1));
    let k0 = i32(floor(fz));
    let k1 = min(k0 + 1, layers - 1);
    let a = bilinear_rows(tf2d, uv, start + k0 * rows, rows);
    let b = bilinear_rows(tf2d, uv, start + k1 * rows, rows);
    return mix(a, b, fz - f32(k0));
}

// Channel i's post-classified sample (premultiplied RGBA) for the frame's classification: its
// 2D TF for CLASSIFY_TF2D when it has one, else its 1D TF; opacity corrected by `exponent`.
fn channel_classified(p: vec3<f32>, s: vec4<f32>, g: ChannelGradients, i: u32, exponent: f32) -> vec4<f32> {
    if CLASSIFY == CLASSIFY_TF2D {
        let axis = runtime_u32(params.channel_tf2d_axis[i]);
        if axis != TF2D_AXIS_NONE {
            let tf = channel_tf2d(p, s, g, i, axis);
            let alpha = opacity_corrected(tf.a, exponent);
            return vec4<f32>(tf.rgb * alpha, alpha);
        }
    }
    return channel_post(s[i], i, exponent);
}

// The opacity every channel's TF together gives a stretch of `over_unit` opacity unit
// distances at p: 1 − Π(1 − αᵢ) (the light passes' classification of a multi-channel image:
// each channel's 1D TF, or its 2D TF for CLASSIFY_TF2D; the diagonal of a pre-integrated table
// is its 1D TF, so a table technique's light uses that).
fn channels_alpha(p: vec3<f32>, over_unit: f32) -> f32 {
    let s = sample_channels(p);
    var g = ChannelGradients(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    if CLASSIFY == CLASSIFY_TF2D {
        g = channel_gradients(p);
    }
    var keep = 1.0;
    for (var i = 0u; i < CHANNELS; i = i + 1u) {
        keep = keep * (1.0 - clamp(channel_classified(p, s, g, i, over_unit).a, 0.0, 1.0));
    }
    return 1.0 - keep;
}
