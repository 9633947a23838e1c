// Volume ray casting, label maps (LABELS): a segmentation on the volume's box drawn with the
// volume. Each label's indicator (1 on its voxels, 0 elsewhere) is interpolated trilinearly, and
// a point belongs to the label whose indicator is largest there — a label-aware filter, so label
// boundaries run smoothly between voxels instead of along their faces (no staircase), and a
// boundary between two labels lies where their indicators are equal. A label's surface is drawn
// where a ray's samples change label, shaded with the gradient of that label's indicator; the
// intensity TF may be restricted to labels (the interpolated indicator of those labels weights
// it, so the cut is smooth too).
//
// imports: raycast/params.wgsl

// The labels (r16uint, one per voxel, 0 the background) and per label two entries of
// label_table (rgba32float, entry e at (e mod 1024, e / 1024)): its surface colour and opacity
// (rgb, a; a = 0: no surface), and x = 1 when the intensity TF is drawn inside it.
@group(2) @binding(5) var labels: texture_3d<u32>;
@group(2) @binding(6) var label_table: texture_2d<f32>;

// Entry e of the label table.
fn label_entry(e: u32) -> vec4<f32> {
    return textureLoad(label_table, vec2<u32>(e % 1024u, e / 1024u), 0);
}

// The label at a point, its indicator there, and the indicator of the labels that show the
// intensity.
struct LabelSample {
    label: u32,
    weight: f32,
    tf_weight: f32,
}

// Label l's surface colour and opacity (0 past the table).
fn label_surface(l: u32) -> vec4<f32> {
    if l >= runtime_u32(params.label_count) {
        return vec4<f32>(0.0);
    }
    return label_entry(2u * l);
}

// 1 when label l shows the intensity TF inside it.
fn label_shows_intensity(l: u32) -> f32 {
    if l >= runtime_u32(params.label_count) {
        return 0.0;
    }
    return label_entry(2u * l + 1u).x;
}

// The label of each of the eight voxels around p (volume space) and its trilinear weight.
struct LabelCorners {
    label: array<u32, 8>,
    weight: array<f32, 8>,
}

fn label_corners(p: vec3<f32>) -> LabelCorners {
    let dims = vec3<i32>(textureDimensions(labels));
    let last = dims - vec3<i32>(1);
    let f = clamp(p * vec3<f32>(dims) - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let i0 = vec3<i32>(floor(f));
    let i1 = min(i0 + vec3<i32>(1), last);
    let w = f - vec3<f32>(i0);
    var out: LabelCorners;
    for (var c = 0u; c < 8u; c = c + 1u) {
        let hi = vec3<bool>((c & 1u) != 0u, (c & 2u) != 0u, (c & 4u) != 0u);
        let idx = select(i0, i1, hi);
        out.label[c] = textureLoad(labels, idx, 0).r;
        let wc = select(vec3<f32>(1.0) - w, w, hi);
        out.weight[c] = wc.x * wc.y * wc.z;
    }
    return out;
}

// The label whose interpolated indicator is largest at p (ties: the lower label).
fn label_sample(p: vec3<f32>) -> LabelSample {
    let corners = label_corners(p);
    // Most samples lie among voxels of one label.
    let first = corners.label[0];
    var uniform = true;
    for (var c = 1u; c < 8u; c = c + 1u) {
        uniform = uniform && corners.label[c] == first;
    }
    if uniform {
        return LabelSample(first, 1.0, label_shows_intensity(first));
    }
    var best = LabelSample(0u, -1.0, 0.0);
    for (var a = 0u; a < 8u; a = a + 1u) {
        let l = corners.label[a];
        var sum = 0.0;
        for (var b = 0u; b < 8u; b = b + 1u) {
            sum = sum + select(0.0, corners.weight[b], corners.label[b] == l);
        }
        if sum > best.weight || (sum == best.weight && l < best.label) {
            best.label = l;
            best.weight = sum;
        }
        best.tf_weight = best.tf_weight + corners.weight[a] * label_shows_intensity(l);
    }
    return best;
}

// Label l's interpolated indicator at p.
fn label_indicator(p: vec3<f32>, l: u32) -> f32 {
    let corners = label_corners(p);
    var sum = 0.0;
    for (var c = 0u; c < 8u; c = c + 1u) {
        sum = sum + select(0.0, corners.weight[c], corners.label[c] == l);
    }
    return sum;
}

// The gradient of label l's indicator at p (central differences, per world unit): the surface
// normal's direction.
fn label_gradient(p: vec3<f32>, l: u32) -> vec3<f32> {
    // A stencil of 1.5 voxels each way: the trilinear indicator of a binary map has a constant
    // gradient per voxel cell, and the wider stencil blends three cells, so the normals turn
    // smoothly across the cells instead of in facets.
    let h = 1.5 / vec3<f32>(textureDimensions(labels));
    let gx = label_indicator(p + vec3<f32>(h.x, 0.0, 0.0), l) - label_indicator(p - vec3<f32>(h.x, 0.0, 0.0), l);
    let gy = label_indicator(p + vec3<f32>(0.0, h.y, 0.0), l) - label_indicator(p - vec3<f32>(0.0, h.y, 0.0), l);
    let gz = label_indicator(p + vec3<f32>(0.0, 0.0, h.z), l) - label_indicator(p - vec3<f32>(0.0, 0.0, h.z), l);
    return vec3<f32>(gx, gy, gz) / (2.0 * h * params.extent_world);
}

// The surfaces a ray crosses between a sample in label `left` and the next in label `entered`
// (premultiplied, `left`'s exit over `entered`'s entry; nothing when they are one label).
fn label_crossing(left: u32, entered: u32) -> array<vec4<f32>, 2> {
    var out = array<vec4<f32>, 2>(vec4<f32>(0.0), vec4<f32>(0.0));
    if left == entered {
        return out;
    }
    let a = label_surface(left);
    let b = label_surface(entered);
    out[0] = vec4<f32>(a.rgb * a.a, a.a);
    out[1] = vec4<f32>(b.rgb * b.a, b.a);
    return out;
}
