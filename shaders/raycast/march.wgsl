// Volume ray casting, stage 6 of 6: marching — the ray through the clip box
// (front to back, early termination at OPAQUE_ENOUGH), the outline of the volume box, and
// compositing: the back edges over the background, the volume over that, the front edges on
// top; a query pipeline also feeds its query (query.wgsl) from the compositing loop.
//
// imports: raycast/params.wgsl, raycast/reconstruct.wgsl, raycast/classify.wgsl, raycast/shade.wgsl, raycast/query.wgsl, raycast/channel_march.wgsl, raycast/labels.wgsl, raycast/label_shading.wgsl

// How much of the pixel an edge of the volume box covers at q (volume space, on the box's
// surface): the second-smallest world distance to a face is the distance to the nearest edge,
// compared with half the outline width in world units at that distance from the eye.
fn edge_coverage(q: vec3<f32>) -> f32 {
    let e = params.extent_world;
    let d = min(q, vec3<f32>(1.0) - q) * e;
    let lo = min(d.x, min(d.y, d.z));
    let hi = max(d.x, max(d.y, d.z));
    let mid = d.x + d.y + d.z - lo - hi;
    let q_world = (q - vec3<f32>(0.5)) * e;
    let pixel_world = params.pixel_world_per_distance * length(q_world - params.eye_world);
    let half_width = 0.5 * params.outline_width_px * pixel_world;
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
    opaque_zero = u32(frag.w < 0.0);
    let background = vec4<f32>(params.background_rgb, 1.0);
    let ray = camera_ray(frag.xy);
    let origin_world = ray.origin_world;
    let dir_world = ray.dir_world;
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
    if runtime_f32(params.outline_width_px) > 0.0 {
        let tv = ray_box(origin, inv, vec3<f32>(0.0), vec3<f32>(1.0));
        if tv.y > max(tv.x, 0.0) {
            if tv.x >= 0.0 {
                front_edge = edge_coverage(origin + dir * tv.x);
            }
            let back_edge = edge_coverage(origin + dir * tv.y);
            back_background = mix(background.rgb, params.outline_rgb, back_edge);
        }
    }

    // The ray marches through the clip box (already inside [0, 1]³) from the near plane on
    // (t = 0), so a camera inside the volume sees from the near plane on.
    let tc = ray_box(origin, inv, params.clip_lo, params.clip_hi);
    var t0 = max(tc.x, 0.0);
    var t1 = tc.y;
    // Each clip plane keeps one side: along the ray dot(n, x) + w = side + t·rate, so t is
    // bounded below where the ray runs into the kept side and above where it runs out (the
    // bound written as the box's (lo − o)·(1/d), so a plane on a box face clips identically).
    for (var i = 0u; i < runtime_u32(params.clip_plane_count); i = i + 1u) {
        let plane = params.clip_planes[i];
        let side = dot(plane.xyz, origin) + plane.w;
        let rate = dot(plane.xyz, dir);
        if rate > 0.0 {
            t0 = max(t0, -side * (1.0 / rate));
        } else if rate < 0.0 {
            t1 = min(t1, -side * (1.0 / rate));
        } else if side < 0.0 {
            t1 = -1.0;
        }
    }
    var acc = vec4<f32>(0.0);
    if t1 > t0 && CHANNELS > 1u {
        let samples = ray_samples(t0, t1, frag.xy);
        if CLASSIFY >= CLASSIFY_MIP {
            acc = intensity_channels(origin, dir, samples.x, u32(samples.y));
        } else {
            acc = march_channels(origin, dir, inv, dir_world, samples.x, u32(samples.y));
        }
    } else if t1 > t0 {
        if CLASSIFY >= CLASSIFY_MIP {
            acc = intensity(origin, dir, t0, t1, frag.xy);
        } else {
            acc = march(origin, dir, inv, dir_world, t0, t1, frag.xy);
        }
    }
    let composited = acc.rgb + (1.0 - acc.a) * back_background;
    return vec4<f32>(mix(composited, params.outline_rgb, front_edge), 1.0);
}

// The first sample's t (jittered by a per-pixel fraction of the step when asked) and the
// number of samples from there to t1, at most max_steps: every technique samples there.
fn ray_samples(t_enter: f32, t1: f32, pixel: vec2<f32>) -> vec2<f32> {
    let step = params.step_len_world;
    var t0 = t_enter;
    if runtime_u32(params.jitter) != 0u {
        t0 = t0 + step * pixel_hash(pixel);
    }
    let span = max(t1 - t0, 0.0);
    let steps = min(u32(floor(span / step)) + 1u, u32(params.max_steps));
    return vec2<f32>(t0, f32(steps));
}

// The largest (MIP), smallest (MinIP) or mean (average) value of the samples from t0 to t1, at
// the positions `march` samples, through the 1D TF: its colour, and its opacity uncorrected (a
// window on the value, not an extinction) as the pixel's alpha. Premultiplied RGBA.
fn intensity(
    origin: vec3<f32>,
    dir: vec3<f32>,
    t_enter: f32,
    t1: f32,
    pixel: vec2<f32>,
) -> vec4<f32> {
    let step = params.step_len_world;
    let samples = ray_samples(t_enter, t1, pixel);
    let t0 = samples.x;
    let steps = u32(samples.y);
    var lowest = 3.0e38;
    var highest = -3.0e38;
    var sum = 0.0;
    for (var k = 0u; k < steps; k = k + 1u) {
        let s = sample_volume(origin + dir * (t0 + f32(k) * step));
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
    let tf = lut_at(v * params.lut_scale + params.lut_offset);
    let a = clamp(tf.a, 0.0, 1.0);
    return vec4<f32>(tf.rgb * a, a);
}

// Front-to-back compositing from t0 to t1 (volume-space ray parameter): premultiplied RGBA.
// With SKIPPING, a sample in an empty region jumps to the region's last sample: every sample
// (or segment) in between adds exactly nothing, the samples keep their positions t0 + k·step,
// and the jump's target is sampled as the front of the next segment, so the image is the
// same as without skipping.
fn march(
    origin: vec3<f32>,
    dir: vec3<f32>,
    inv: vec3<f32>,
    dir_world: vec3<f32>,
    t_enter: f32,
    t1: f32,
    pixel: vec2<f32>,
) -> vec4<f32> {
    let step = params.step_len_world;
    let samples = ray_samples(t_enter, t1, pixel);
    let t0 = samples.x;
    let steps = u32(samples.y);
    let exponent = params.step_over_unit;
    let rescale = runtime_f32(params.table_rescale);
    let classify = CLASSIFY;
    let shading_on = SHADING;
    let to_eye = -dir_world;

    var acc = vec4<f32>(0.0);
    var s_prev = sample_volume(origin + dir * t0);
    // The gradient at the previous sample, when it was computed there.
    var g_prev = vec3<f32>(0.0);
    var g_prev_valid = false;
    // The first sample at which to look the brick distances up again (after an occupied brick).
    var look_from = 0u;
    let grid = brick_grid();
    // The probe's finding (QUERY_PROBE pipelines only).
    var probe = ProbeState(PROBE_NONE, 0.0, vec3<f32>(0.0), 0.0, 0.0);
    // The label of the previous sample (LABELS pipelines only).
    var label_prev = 0u;
    if LABELS {
        label_prev = label_sample(origin + dir * t0).label;
    }
    for (var k = 0u; k < steps; k = k + 1u) {
        let p = origin + dir * (t0 + f32(k) * step);
        if SKIPPING && k >= look_from {
            let region = empty_region(origin, inv, p, grid);
            // The last sample inside the region (or the brick).
            let last = min(u32(max(floor((region.x - t0) / step), f32(k))), steps - 1u);
            if region.y == 0.0 {
                look_from = last + 1u;
            } else if LABELS && label_sample(p).label != label_prev {
                // The ray entered another label on this sample: draw the crossing here, leap
                // from the next sample on.
                look_from = k + 1u;
            } else if last + 1u >= steps {
                break;
            } else if last > k {
                k = last;
                if classify != CLASSIFY_PRE {
                    s_prev = sample_volume(origin + dir * (t0 + f32(k) * step));
                }
                g_prev = vec3<f32>(0.0);
                g_prev_valid = false;
                continue;
            }
        }
        var s = s_prev;
        if k > 0u && classify != CLASSIFY_PRE {
            s = sample_volume(p);
        }
        var c = vec4<f32>(0.0);
        var g = vec3<f32>(0.0);
        var g_valid = false;
        var crossing = vec2<f32>(-1.0, 0.0);
        if classify == CLASSIFY_POST {
            // The opacity already corrected for the step (the table's row 1).
            let tf = lut_corrected_at(s * params.lut_scale + params.lut_offset);
            c = vec4<f32>(tf.rgb * tf.a, tf.a);
        } else if classify == CLASSIFY_TF2D {
            g = gradient(p);
            g_valid = true;
            let tf = tf2d_classify(p, s, g);
            let alpha = opacity_corrected(tf.a, exponent);
            c = vec4<f32>(tf.rgb * alpha, alpha);
        } else if classify == CLASSIFY_PRE {
            let rgba = sample_classified(p);
            let a = clamp(rgba.a, 0.0, 1.0);
            let alpha = opacity_corrected(a, exponent);
            var colour = vec3<f32>(0.0);
            if a > 0.0 {
                colour = rgba.rgb / a;
            }
            c = vec4<f32>(colour * alpha, alpha);
        } else if k > 0u {
            // The segment from the previous sample (front) to this one (back).
            var uv = vec2<f32>(
                s_prev * params.table_scale + params.table_offset,
                s * params.table_scale + params.table_offset,
            );
            if runtime_u32(params.iso_count) > 0u {
                crossing = iso_crossing(s_prev, s);
                uv = snap_to_iso_sides(uv);
            }
            c = table_at(uv.x, uv.y);
            if rescale != 1.0 {
                c = rescale_entry(c, rescale);
            }
        }
        if LABELS {
            // The label map: the intensity inside the labels that show it, and the surfaces of
            // the labels the ray left and entered since the previous sample, composited before
            // this sample (they lie between the two).
            let here = label_sample(p);
            if runtime_u32(params.label_restrict) != 0u {
                c = c * here.tf_weight;
            }
            let crossed = label_crossing(label_prev, here.label);
            let surface_labels = array<u32, 2>(label_prev, here.label);
            for (var j = 0u; j < 2u; j = j + 1u) {
                if crossed[j].a > 0.0 {
                    let sc = lit_label_surface(crossed[j], p, surface_labels[j], to_eye, shading_on);
                    if QUERY == QUERY_PROBE {
                        // A label's surface is what a click on it points at.
                        probe = probe_step(probe, s, p, sc.a * (1.0 - acc.a), acc.a + (1.0 - acc.a) * sc.a);
                    }
                    acc = acc + (1.0 - acc.a) * sc;
                }
            }
            label_prev = here.label;
        }
        // Where the sample's light is read: the iso crossing of a crossing segment, else the
        // sample.
        var lit = vec2<f32>(1.0);
        if (SHADOWS || OCCLUSION) && c.a > 0.0 {
            var p_lit = p;
            if classify == CLASSIFY_TABLE && crossing.x >= 0.0 {
                p_lit = mix(p - step * dir, p, crossing.x);
            }
            lit = light_factors(p_lit);
            if !shading_on {
                c = vec4<f32>(c.rgb * (lit.x * lit.y), c.a);
            }
        }
        if shading_on && c.a > 0.0 {
            if classify == CLASSIFY_TABLE {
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
                c = shade(c, g_shade, to_eye, lit);
            } else {
                // Post, pre and the 2D TF shade at the sample (the 2D TF reuses its gradient).
                if !g_valid {
                    g = gradient(p);
                    g_valid = true;
                }
                c = shade(c, g, to_eye, lit);
            }
        }
        if QUERY == QUERY_VISIBILITY && c.a > 0.0 {
            // A segment (pre-integrated) counts at its mean value, a sample at its own.
            let s_bin = select(s, 0.5 * (s_prev + s), classify == CLASSIFY_TABLE);
            visibility_add(s_bin, c.a * (1.0 - acc.a));
        }
        if QUERY == QUERY_PROBE {
            probe = probe_step(probe, s, p, c.a * (1.0 - acc.a), acc.a + (1.0 - acc.a) * c.a);
        }
        acc = acc + (1.0 - acc.a) * c;
        s_prev = s;
        g_prev = g;
        g_prev_valid = g_valid;
        if acc.a >= OPAQUE_ENOUGH {
            break;
        }
    }
    if QUERY == QUERY_PROBE {
        probe_write(probe);
    }
    return acc;
}
