// Volume ray casting, multi-channel images: the march and the intensity projections over every
// drawn channel (CHANNELS > 1). At each sample every channel is classified by its own TF
// (post-classification, its own pre-integrated table for the segment from the previous
// sample, or its own 2D TF over its |∇|, its f″ or another channel's value), shaded with its own gradient (one set of central differences gives all four), and
// the channels combine into one sample — emissions added, opacity 1 − Π(1 − αᵢ) — composited
// front to back as the scalar march composites (Engel & Ertl, EG 2002 STAR, §2.3), leaping
// over bricks no channel colours. A label map (LABELS) is drawn as the scalar march draws it:
// its surfaces where the ray changes label, and the channels inside the labels that show the
// intensity.
//
// imports: raycast/params.wgsl, raycast/classify.wgsl, raycast/shade.wgsl, raycast/channels.wgsl, raycast/labels.wgsl, raycast/label_shading.wgsl

// Front-to-back compositing of every channel from t_enter to t1 (premultiplied RGBA), at the
// samples `march` takes.
fn march_channels(
    origin: vec3<f32>,
    dir: vec3<f32>,
    inv: vec3<f32>,
    dir_world: vec3<f32>,
    t0: f32,
    steps: u32,
) -> vec4<f32> {
    let step = params.step_len_world;
    let exponent = params.step_over_unit;
    let rescale = runtime_f32(params.table_rescale);
    let to_eye = -dir_world;
    var acc = vec4<f32>(0.0);
    var s_prev = sample_channels(origin + dir * t0);
    // The first sample at which to look the brick distances up again (after an occupied brick).
    var look_from = 0u;
    let grid = brick_grid();
    // The label of the previous sample (LABELS pipelines only).
    var label_prev = 0u;
    if LABELS {
        label_prev = label_sample(origin + dir * t0).label;
    }
    for (var k = 0u; k < steps; k = k + 1u) {
        let p = origin + dir * (t0 + f32(k) * step);
        if SKIPPING && k >= look_from {
            // As `march`: a brick no channel colours is leapt to its region's last sample,
            // which is sampled as the front of the next segment.
            let region = empty_region(origin, inv, p, grid);
            let last = min(u32(max(floor((region.x - t0) / step), f32(k))), steps - 1u);
            if region.y == 0.0 {
                look_from = last + 1u;
            } else if LABELS && label_sample(p).label != label_prev {
                // The ray entered another label on this sample: draw the crossing here.
                look_from = k + 1u;
            } else if last + 1u >= steps {
                break;
            } else if last > k {
                k = last;
                s_prev = sample_channels(origin + dir * (t0 + f32(k) * step));
                continue;
            }
        }
        let s = sample_channels(p);
        // Every channel's gradient, when the 2D TFs or the shading read them.
        var g = ChannelGradients(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
        if CLASSIFY == CLASSIFY_TF2D {
            g = channel_gradients(p);
        }
        // Each channel's premultiplied contribution.
        var parts = array<vec4<f32>, 4>(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
        var keep = 1.0;
        for (var i = 0u; i < CHANNELS; i = i + 1u) {
            var c = vec4<f32>(0.0);
            if CLASSIFY == CLASSIFY_TABLE {
                if k > 0u {
                    c = channel_table(s_prev[i], s[i], i);
                    if rescale != 1.0 {
                        c = rescale_entry(c, rescale);
                    }
                }
            } else {
                c = channel_classified(p, s, g, i, exponent);
            }
            parts[i] = c;
            keep = keep * (1.0 - clamp(c.a, 0.0, 1.0));
        }
        s_prev = s;
        if LABELS {
            // The channels inside the labels that show the intensity, and the surfaces of the
            // labels the ray left and entered since the previous sample, composited before
            // this sample, as `march` draws them.
            let here = label_sample(p);
            if runtime_u32(params.label_restrict) != 0u {
                keep = 1.0;
                for (var i = 0u; i < CHANNELS; i = i + 1u) {
                    parts[i] = parts[i] * here.tf_weight;
                    keep = keep * (1.0 - clamp(parts[i].a, 0.0, 1.0));
                }
            }
            let crossed = label_crossing(label_prev, here.label);
            let surface_labels = array<u32, 2>(label_prev, here.label);
            for (var j = 0u; j < 2u; j = j + 1u) {
                if crossed[j].a > 0.0 {
                    let sc = lit_label_surface(crossed[j], p, surface_labels[j], to_eye, SHADING);
                    acc = acc + (1.0 - acc.a) * sc;
                }
            }
            label_prev = here.label;
        }
        let alpha = 1.0 - keep;
        if alpha <= 0.0 {
            continue;
        }
        var lit = vec2<f32>(1.0);
        if SHADOWS || OCCLUSION {
            lit = light_factors(p);
        }
        var rgb = vec3<f32>(0.0);
        if SHADING {
            if CLASSIFY != CLASSIFY_TF2D {
                g = channel_gradients(p);
            }
            for (var i = 0u; i < CHANNELS; i = i + 1u) {
                if parts[i].a > 0.0 {
                    rgb = rgb + shade(parts[i], channel_gradient(g, i), to_eye, lit).rgb;
                }
            }
        } else {
            for (var i = 0u; i < CHANNELS; i = i + 1u) {
                rgb = rgb + parts[i].rgb;
            }
            rgb = rgb * (lit.x * lit.y);
        }
        acc = acc + (1.0 - acc.a) * vec4<f32>(rgb, alpha);
        if acc.a >= OPAQUE_ENOUGH {
            break;
        }
    }
    return acc;
}

// Every channel's largest (MIP), smallest (MinIP) or mean value along the ray through its own
// TF, the channels added (napari's additive blending of per-channel projections): colour
// Σ rgbᵢ·aᵢ, opacity 1 − Π(1 − aᵢ), each aᵢ uncorrected as in the scalar projections.
fn intensity_channels(origin: vec3<f32>, dir: vec3<f32>, t0: f32, steps: u32) -> vec4<f32> {
    let step = params.step_len_world;
    var lowest = vec4<f32>(3.0e38);
    var highest = vec4<f32>(-3.0e38);
    var sum = vec4<f32>(0.0);
    for (var k = 0u; k < steps; k = k + 1u) {
        let s = sample_channels(origin + dir * (t0 + f32(k) * step));
        lowest = min(lowest, s);
        highest = max(highest, s);
        sum = sum + s;
    }
    var v = sum / f32(steps);
    if CLASSIFY == CLASSIFY_MIP {
        v = highest;
    } else if CLASSIFY == CLASSIFY_MINIP {
        v = lowest;
    }
    var rgb = vec3<f32>(0.0);
    var keep = 1.0;
    for (var i = 0u; i < CHANNELS; i = i + 1u) {
        let tf = channel_lut(v[i], i);
        let a = clamp(tf.a, 0.0, 1.0);
        rgb = rgb + tf.rgb * a;
        keep = keep * (1.0 - a);
    }
    return vec4<f32>(rgb, 1.0 - keep);
}
