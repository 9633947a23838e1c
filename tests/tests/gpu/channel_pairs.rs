//! 2D TFs in a multi-channel view against a brute-force march: two soft boundaries along z,
//! channel 0 rising at z = 20 and channel 1 at z = 44, seen straight along z. A TF over the
//! two channels' values (ParaView's 2D TF over two arrays) on channel 0 colours (high, high)
//! red and (high, low) green; channel 1 is hidden, drawn only for the pair, with an opaque
//! blue 1D TF that must not show. Then channel 1 is shown with its own value × |∇| TF (blue on
//! its boundary). The centre pixel equals a march that samples where the shader samples
//! (trilinear values, central-difference gradients), classifies each channel with its TF
//! evaluated exactly ([`Tf2d::rgba_at`], not the table), adds the emissions and combines the
//! opacities as 1 − Π(1 − αᵢ). A window on a third axis (channel 0's value) multiplies channel
//! 1's widget as its layered table says. Leaping over empty bricks changes no pixel.

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the pixels compared are printed"
)]

use std::sync::Arc;

use voltf_core::preset::{ChannelTf, Preset, Projection};
use voltf_core::tf::two_d::{Axis, Domain2d, Tf2d, Widget2d};
use voltf_core::tf::{ColorNode, OpacityNode, Tf1d};
use voltf_core::{Progress, Volume, VoxelData};
use voltf_render::{
    ChannelTables, DrawnChannels, GpuContext, OrbitCamera, Recipe, SceneTables, SceneVolume,
    Technique, View, channel_fields, channel_recipes,
};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 32;
const DIMS: [usize; 3] = [8, 8, 64];
const STEP: f64 = 0.5;
/// Where each channel's boundary lies along z (voxel index), and its width.
const EDGES: [f64; 2] = [20.0, 44.0];
const WIDTH: f64 = 3.0;

fn voxel(channel: usize, i: usize) -> f64 {
    0.5 + 0.5 * ((i as f64 + 0.5 - EDGES[channel]) / WIDTH).tanh()
}

fn channel(c: usize) -> Volume {
    let [nx, ny, nz] = DIMS;
    let data = (0..nx * ny * nz)
        .map(|i| voxel(c, i / (nx * ny)) as f32)
        .collect();
    Volume::new(format!("c{c}"), DIMS, [1.0; 3], VoxelData::F32(data)).unwrap()
}

/// Channel c's trilinear profile at voxel coordinate z (centres at i + ½, clamped).
fn profile(c: usize, z: f64) -> f64 {
    let f = (z - 0.5).clamp(0.0, (DIMS[2] - 1) as f64);
    let k = (f.floor() as usize).min(DIMS[2] - 2);
    let w = f - k as f64;
    voxel(c, k) * (1.0 - w) + voxel(c, k + 1) * w
}

/// Each channel's data range (its voxels' extremes, as the volume reports it).
fn range(c: usize) -> [f64; 2] {
    let values: Vec<f64> = (0..DIMS[2])
        .map(|i| f64::from(voxel(c, i) as f32))
        .collect();
    [
        values.iter().copied().fold(f64::INFINITY, f64::min),
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    ]
}

/// The pair TF on channel 0: red on (high, high), green on (high, low), soft edges (the boxes
/// reach past the values' ends, so their soft edges lie between the plateaus).
fn pair_tf() -> Tf2d {
    Tf2d::new(vec![
        Widget2d::boxed([0.6, 1.4], [0.6, 1.4])
            .with_color([1.0, 0.0, 0.0])
            .with_opacity(0.04)
            .with_softness(0.5),
        Widget2d::boxed([0.6, 1.4], [-0.4, 0.4])
            .with_color([0.0, 1.0, 0.0])
            .with_opacity(0.1)
            .with_softness(0.5),
    ])
    .with_axis(Axis::Channel(1))
}

/// Channel 1's own value × |∇| TF: blue where its gradient is large (on its boundary).
fn boundary_tf(gradient_max: f64) -> Tf2d {
    Tf2d::new(vec![
        Widget2d::boxed([-0.4, 1.4], [0.3 * gradient_max, 1.7 * gradient_max])
            .with_color([0.0, 0.0, 1.0])
            .with_opacity(0.5)
            .with_softness(0.5),
    ])
}

fn opaque_blue() -> Tf1d {
    Tf1d {
        colors: vec![ColorNode {
            x: 0.0,
            rgb: [0.0, 0.0, 1.0],
        }],
        opacity: vec![OpacityNode::linear(0.0, 1.0), OpacityNode::linear(1.0, 1.0)],
        ..Tf1d::default()
    }
}

fn preset(second: ChannelTf) -> Preset {
    let mut first = ChannelTf {
        value_range: Some([0.0, 1.0]),
        ..ChannelTf::new(0, Tf1d::default())
    };
    first.tf2d = pair_tf();
    let mut preset = Preset {
        channels: vec![first, second],
        ..Preset::default()
    };
    preset.render.technique = Technique::Tf2d;
    preset.render.step = STEP;
    preset.render.projection = Projection::Orthographic;
    preset.render.jitter = Some(false);
    preset
}

/// The two-channel view from +z, drawn through the recipe, the channel tables and the renderer
/// as the CLI draws it, leaping over empty bricks or not.
fn render_image(context: &GpuContext, preset: &Preset, skipping: bool) -> voltf_render::Image {
    let drawn = DrawnChannels::of_preset(vec![channel(0), channel(1)], preset).unwrap();
    assert_eq!(
        drawn.channel_numbers(),
        [0, 1],
        "the paired channel is drawn"
    );
    let first = Arc::clone(&drawn.channels()[0].1);
    let recipe = Recipe::new(&first, preset, Technique::Tf2d);
    let fields = channel_fields(preset, &drawn, &Progress::new()).unwrap();
    let mut tables = ChannelTables::default();
    for one in channel_recipes(preset, &drawn, Technique::Tf2d, &fields) {
        tables.luts.push(one.lut);
        tables.tf2d.push(one.tf2d);
    }
    let tables = SceneTables::of_recipe(&recipe, &voltf_render::FieldRanges::default(), None, 1)
        .with_channels(tables, 2);
    let view = View {
        camera: OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        },
        size: [SIZE, SIZE],
    };
    let mut params = recipe.params(&view);
    params.outline = None;
    params.background = [0.0; 3];
    params.empty_space_skipping = skipping;
    let (mut renderer, params) = context
        .prepared(SceneVolume::Channels(drawn), &tables, &params)
        .unwrap();
    assert_eq!(params.technique, Technique::Tf2d, "the 2D TFs were used");
    renderer.render(&params).unwrap()
}

/// The centre pixel of [`render_image`]; leaping over the bricks no channel colours changes no
/// pixel of the frame.
fn render(context: &GpuContext, preset: &Preset) -> [u8; 4] {
    let image = render_image(context, preset, true);
    let unskipped = render_image(context, preset, false);
    assert_eq!(image.rgba8, unskipped.rgba8, "skipping changed the frame");
    image.pixel(SIZE / 2, SIZE / 2)
}

/// The march from +z: each sample classified by channel 0's pair TF and, when given,
/// channel 1's |∇| TF over [0, `gradient_max`].
fn reference(boundary: Option<(&Tf2d, f64)>) -> [f64; 3] {
    let pair = pair_tf();
    let pair_domain = Domain2d::new([0.0, 1.0], range(1));
    let nz = DIMS[2] as f64;
    let steps = (nz / STEP).floor() as usize + 1;
    let (mut rgb, mut alpha) = ([0.0; 3], 0.0);
    for k in 0..steps {
        let z = nz - STEP * k as f64;
        let [a, b] = [profile(0, z), profile(1, z)];
        let mut parts = vec![pair.rgba_at([a, b], &pair_domain)];
        if let Some((tf, gradient_max)) = boundary {
            let g = (0.5 * (profile(1, z + 1.0) - profile(1, z - 1.0))).abs();
            let domain = Domain2d::new(range(1), [0.0, gradient_max]);
            parts.push(if tf.has_windows() {
                layered(tf, [b, g], a, &domain, range(0))
            } else {
                tf.rgba_at([b, g], &domain)
            });
        }
        let (mut sample, mut keep) = ([0.0; 3], 1.0);
        for c in parts {
            let a = 1.0 - (1.0 - c[3]).powf(STEP);
            for (s, colour) in sample.iter_mut().zip(&c[..3]) {
                *s += colour * a;
            }
            keep *= 1.0 - a;
        }
        let a = 1.0 - keep;
        for (sum, s) in rgb.iter_mut().zip(sample) {
            *sum += (1.0 - alpha) * s;
        }
        alpha += (1.0 - alpha) * a;
    }
    rgb
}

/// A TF with third-axis windows as its table of TF2D_LAYERS layers over `third_range` reads
/// at third coordinate z: exact at the two layer centres around it, linear between (clamped to
/// the first and last layer).
fn layered(tf: &Tf2d, p: [f64; 2], z: f64, domain: &Domain2d, third_range: [f64; 2]) -> [f64; 4] {
    let layers = voltf_render::TF2D_LAYERS;
    let [lo, hi] = third_range;
    let f = ((z - lo) / (hi - lo) * layers as f64 - 0.5).clamp(0.0, (layers - 1) as f64);
    let k0 = f.floor() as usize;
    let k1 = (k0 + 1).min(layers - 1);
    let at = |k: usize| tf.rgba_at_3d(p, lo + (k as f64 + 0.5) / layers as f64 * (hi - lo), domain);
    let (a, b, w) = (at(k0), at(k1), f - k0 as f64);
    std::array::from_fn(|c| a[c] * (1.0 - w) + b[c] * w)
}

fn assert_matches(got: [u8; 4], want: [f64; 3], what: &str) {
    let want = want.map(|v| v * 255.0);
    eprintln!("{what}: pixel {got:?}, reference {want:.1?}");
    for k in 0..3 {
        assert!(
            (f64::from(got[k]) - want[k]).abs() <= 3.0,
            "{what}: pixel {got:?} against the reference {want:.1?}"
        );
    }
}

#[test]
fn two_channel_and_gradient_tfs_classify_as_a_brute_force_march() {
    let Some(gpu) = test_gpu("two_channel_and_gradient_tfs_classify_as_a_brute_force_march") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );

    // Channel 1 hidden: only the pair TF colours, red in front (both high), green behind.
    let hidden = ChannelTf {
        visible: false,
        ..ChannelTf::new(1, opaque_blue())
    };
    let want = reference(None);
    assert!(
        want[0] > 0.05 && want[1] > 0.05,
        "the reference sees both: {want:?}"
    );
    let got = render(&context, &preset(hidden));
    assert_matches(got, want, "pair TF, channel 1 hidden");
    assert!(got[0] > got[1], "(high, high) is in front: {got:?}");
    assert_eq!(got[2], 0, "the hidden channel adds no colour: {got:?}");

    // Channel 1 shown with its own value × |∇| TF: blue on its boundary, between the two.
    let gradient_max =
        voltf_core::gradient::max_gradient_magnitude(&channel(1), &Progress::new()).unwrap();
    let mut shown = ChannelTf::new(1, opaque_blue());
    shown.tf2d = boundary_tf(gradient_max);
    let boundary = boundary_tf(gradient_max);
    let want = reference(Some((&boundary, gradient_max)));
    assert!(
        want[2] > 0.05,
        "the reference sees channel 1's boundary: {want:?}"
    );
    let got = render(&context, &preset(shown));
    assert_matches(got, want, "pair TF and channel 1's |∇| TF");

    // Its widget windowed on a third axis, channel 0's value (Kniss's 3D TF): where channel 1's
    // boundary lies channel 0 is near 1, on the window's soft lower edge, so part of the blue
    // goes.
    let mut windowed = ChannelTf::new(1, opaque_blue());
    let mut tf = boundary_tf(gradient_max).with_third(Axis::Channel(0));
    tf.widgets[0] = tf.widgets[0]
        .clone()
        .with_window(voltf_core::tf::two_d::Window::new([0.8, 1.8], 1.0));
    windowed.tf2d = tf.clone();
    let want_windowed = reference(Some((&tf, gradient_max)));
    assert!(
        want_windowed[2] > 0.02 && want_windowed[2] < 0.8 * want[2],
        "the window takes part of the blue: {want_windowed:?} against {want:?}"
    );
    let got = render(&context, &preset(windowed));
    assert_matches(
        got,
        want_windowed,
        "channel 1's |∇| TF windowed on channel 0",
    );
}
