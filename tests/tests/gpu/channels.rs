//! Multi-channel views against a CPU reference: a red slab (channel 0) and a green slab
//! (channel 1) one behind the other along z, seen straight along the axis from either side
//! (orthographic, no jitter). Each sample classifies both channels, adds their emissions and
//! combines their opacities as 1 − Π(1 − αᵢ), composited front to back: the reference does the
//! same at the shader's sample positions, so the nearer slab's colour dominates from either
//! side. A view that laid one channel's image over the other's would look the same from both.
//! Pre-integration (a table per channel) agrees with it, leaping over the bricks no channel
//! colours changes no pixel, and the channels' MIPs add. A label map draws with the channels:
//! an opaque label surface between the slabs hides the far one from either side, and a label
//! that shows the intensity keeps only the channels inside it.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::labels::LabelMap;
use voltf_core::preint::preintegrate_tf;
use voltf_core::preset::{ChannelTf, LabelStyle, Preset, Projection};
use voltf_core::tf::{ColorNode, OpacityNode, Tf1d};
use voltf_core::{Progress, Volume, VoxelData};
use voltf_render::{
    ChannelTables, DrawnChannels, GpuContext, OrbitCamera, Recipe, RenderParams, SceneTables,
    SceneVolume, Technique, View, channel_recipes,
};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 64;
const DIMS: [usize; 3] = [16, 16, 64];
/// The ray's step, voxels (spacing 1, so also world units).
const STEP: f64 = 0.5;
/// Each channel's opacity at value 1, per unit distance.
const ALPHA: f64 = 0.15;
/// The slabs' z extents, voxels: channel 0 (red) and channel 1 (green).
const SLABS: [[usize; 2]; 2] = [[8, 18], [40, 50]];

/// A channel that is 1 on the voxels with z in `slab`, else 0.
fn slab(name: &str, [z0, z1]: [usize; 2]) -> Volume {
    let [nx, ny, nz] = DIMS;
    let data = (0..nx * ny * nz)
        .map(|i| {
            if (z0..z1).contains(&(i / (nx * ny))) {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    Volume::new(name, DIMS, [1.0; 3], VoxelData::F32(data)).unwrap()
}

/// Channel 0's profile along z at voxel coordinate z, trilinear (centres at i + ½, clamped).
fn profile(slab: [usize; 2], z: f64) -> f64 {
    let at = |i: usize| f64::from(u8::from((slab[0]..slab[1]).contains(&i)));
    let f = (z - 0.5).clamp(0.0, (DIMS[2] - 1) as f64);
    let k = (f.floor() as usize).min(DIMS[2] - 2);
    let w = f - k as f64;
    at(k) * (1.0 - w) + at(k + 1) * w
}

/// A channel's TF: one colour, opacity 0 up to value 0.2, rising linearly to ALPHA at 0.8
/// (so the zeros around the slabs are empty, and bricks of them can be leapt).
fn tf(rgb: [f64; 3]) -> Tf1d {
    Tf1d {
        colors: vec![ColorNode { x: 0.0, rgb }],
        opacity: vec![
            OpacityNode::linear(0.2, 0.0),
            OpacityNode::linear(0.8, ALPHA),
        ],
        ..Tf1d::default()
    }
}

/// The TF's opacity at value v.
fn opacity(v: f64) -> f64 {
    ALPHA * ((v - 0.2) / 0.6).clamp(0.0, 1.0)
}

fn preset(technique: Technique) -> Preset {
    let mut preset = Preset {
        channels: vec![
            ChannelTf {
                value_range: Some([0.0, 1.0]),
                ..ChannelTf::new(0, tf([1.0, 0.0, 0.0]))
            },
            ChannelTf {
                value_range: Some([0.0, 1.0]),
                ..ChannelTf::new(1, tf([0.0, 1.0, 0.0]))
            },
        ],
        ..Preset::default()
    };
    preset.render.technique = technique;
    preset.render.step = STEP;
    preset.render.projection = Projection::Orthographic;
    preset.render.jitter = Some(false);
    preset
}

/// The two-channel frame seen from azimuth `azimuth_deg` (0: from +z; 180: from −z), with
/// what the renderer reports of it.
fn render(
    context: &GpuContext,
    technique: Technique,
    azimuth_deg: f64,
    skipping: bool,
) -> (voltf_render::Image, voltf_render::FrameInfo) {
    render_labelled(context, technique, azimuth_deg, skipping, None)
}

/// [`render`] with a label map drawn as `styles` say.
fn render_labelled(
    context: &GpuContext,
    technique: Technique,
    azimuth_deg: f64,
    skipping: bool,
    labels: Option<(&LabelMap, &[LabelStyle])>,
) -> (voltf_render::Image, voltf_render::FrameInfo) {
    let preset = preset(technique);
    let image = vec![slab("red", SLABS[0]), slab("green", SLABS[1])];
    let drawn = DrawnChannels::of_preset(image, &preset).unwrap();
    let first = Arc::clone(&drawn.channels()[0].1);
    let recipe = Recipe::new(&first, &preset, technique);
    let mut tables = ChannelTables::default();
    let fields = voltf_render::FieldRanges::default();
    for channel in channel_recipes(&preset, &drawn, technique, &fields) {
        if let Some(spec) = &channel.table {
            let table = preintegrate_tf(&spec.tf, &spec.iso, &spec.params, &Progress::new());
            tables.tables.push(table.unwrap());
        }
        tables.luts.push(channel.lut);
    }
    let tables = SceneTables::of_recipe(&recipe, &voltf_render::FieldRanges::default(), None, 1)
        .with_channels(tables, 2);
    let view = View {
        camera: OrbitCamera {
            azimuth_deg,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        },
        size: [SIZE, SIZE],
    };
    let params = RenderParams {
        empty_space_skipping: skipping,
        ..recipe.params(&view)
    };
    let (mut renderer, params) = context
        .prepared(SceneVolume::Channels(drawn), &tables, &params)
        .unwrap();
    assert_eq!(
        params.technique, technique,
        "the channels' tables were not used"
    );
    if let Some((map, styles)) = labels {
        renderer.set_labels(map).unwrap();
        renderer.set_label_styles(styles).unwrap();
    }
    let image = renderer.render(&params).unwrap();
    (image, renderer.last_frame())
}

/// The reference colour at the image's centre: the shader's samples every STEP from the
/// entry face, both channels classified, combined and composited front to back.
fn reference(from_plus_z: bool) -> [f64; 3] {
    reference_of(from_plus_z, [true; 2], |_| true).0
}

/// [`reference`] of the `shown` channels at the samples `keep_z` keeps; with the opacity.
fn reference_of(
    from_plus_z: bool,
    shown: [bool; 2],
    keep_z: impl Fn(f64) -> bool,
) -> ([f64; 3], f64) {
    let nz = DIMS[2] as f64;
    let steps = (nz / STEP).floor() as usize + 1;
    let mut rgb = [0.0; 3];
    let mut alpha = 0.0;
    for k in 0..steps {
        let t = STEP * k as f64;
        let z = if from_plus_z { nz - t } else { t };
        if !keep_z(z) {
            continue;
        }
        let mut keep = 1.0;
        let mut sample = [0.0; 3];
        for (channel, colour) in [(0, 0), (1, 1)] {
            if !shown[channel] {
                continue;
            }
            let a_unit = opacity(profile(SLABS[channel], z));
            let a = 1.0 - (1.0 - a_unit).powf(STEP);
            sample[colour] += a;
            keep *= 1.0 - a;
        }
        let a = 1.0 - keep;
        for c in 0..3 {
            rgb[c] += (1.0 - alpha) * sample[c];
        }
        alpha += (1.0 - alpha) * a;
    }
    (rgb, alpha)
}

#[test]
fn channels_interleave_in_depth_from_either_side() {
    let Some(gpu) = test_gpu("channels_interleave_in_depth_from_either_side") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let c = SIZE / 2;
    for (azimuth, from_plus_z) in [(0.0, true), (180.0, false)] {
        let want = reference(from_plus_z).map(|v| v * 255.0);
        for technique in [Technique::Post, Technique::Preintegrated] {
            let (image, info) = render(&context, technique, azimuth, true);
            let got = image.pixel(c, c);
            for k in 0..3 {
                assert!(
                    (f64::from(got[k]) - want[k]).abs() <= 2.5,
                    "{technique:?} from azimuth {azimuth}: pixel {got:?} against {want:.1?}"
                );
            }
            // The nearer slab dominates: green (z 40–50) from +z, red (z 8–18) from −z.
            let (near, far) = if from_plus_z { (1, 0) } else { (0, 1) };
            assert!(
                f64::from(got[near]) > 1.5 * f64::from(got[far]),
                "from azimuth {azimuth}: {got:?} does not show the nearer channel in front"
            );
            // Leaping over the bricks no channel colours changes nothing.
            let empty = info.empty_bricks.unwrap();
            assert!(empty > 0.4, "{empty} of the bricks empty");
            let (unskipped, _) = render(&context, technique, azimuth, false);
            assert_eq!(
                image.rgba8, unskipped.rgba8,
                "{technique:?}: skipping changed the frame"
            );
        }
    }
}

#[test]
fn channel_mips_add_their_colours() {
    let Some(gpu) = test_gpu("channel_mips_add_their_colours") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    // Both channels peak at 1 on the ray: red and green at ALPHA each, opacity 1 − (1 − ALPHA)²
    // over a black background, whichever side the ray comes from.
    let want = ALPHA * 255.0;
    for azimuth in [0.0, 180.0] {
        let (image, _) = render(&context, Technique::Mip, azimuth, true);
        let got = image.pixel(SIZE / 2, SIZE / 2);
        assert!(
            (f64::from(got[0]) - want).abs() <= 1.0
                && (f64::from(got[1]) - want).abs() <= 1.0
                && got[2] == 0,
            "from azimuth {azimuth}: {got:?} against [{want:.1}, {want:.1}, 0]"
        );
    }
}

/// Label 1 on the voxels with z below LABEL_Z (the red slab's side), 0 beyond.
const LABEL_Z: usize = 30;

fn half_label_map() -> LabelMap {
    let [nx, ny, nz] = DIMS;
    let data = (0..nx * ny * nz)
        .map(|i| u16::from(i / (nx * ny) < LABEL_Z))
        .collect();
    LabelMap::from_volume(&Volume::new("half", DIMS, [1.0; 3], VoxelData::U16(data)).unwrap())
        .unwrap()
}

#[test]
fn a_label_map_draws_with_the_channels() {
    let Some(gpu) = test_gpu("a_label_map_draws_with_the_channels") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let map = half_label_map();
    let c = SIZE / 2;
    let close = |got: [u8; 4], want: [f64; 3], what: &str| {
        let want = want.map(|v| v * 255.0);
        for k in 0..3 {
            assert!(
                (f64::from(got[k]) - want[k]).abs() <= 3.0,
                "{what}: pixel {got:?} against {want:.1?}"
            );
        }
    };
    // The label's indicator crosses ½ at z = LABEL_Z (the voxel faces between the labels).
    let boundary = LABEL_Z as f64;
    for technique in [Technique::Post, Technique::Preintegrated] {
        // An opaque blue surface between the slabs: from +z green, then blue over red; from
        // −z red, then blue over green.
        let blue = LabelStyle::new(1, [0.0, 0.0, 1.0]);
        for (azimuth, from_plus_z) in [(0.0, true), (180.0, false)] {
            let (image, _) = render_labelled(
                &context,
                technique,
                azimuth,
                true,
                Some((&map, std::slice::from_ref(&blue))),
            );
            let in_front = |z: f64| {
                if from_plus_z {
                    z > boundary
                } else {
                    z < boundary
                }
            };
            let (rgb, alpha) = reference_of(from_plus_z, [true; 2], in_front);
            let want = [rgb[0], rgb[1], rgb[2] + (1.0 - alpha)];
            close(
                image.pixel(c, c),
                want,
                &format!("{technique:?} from {azimuth}: surface"),
            );
        }
        // The label shows the intensity, no surface: only the red slab (inside it) is drawn.
        let inside = LabelStyle {
            visible: false,
            show_intensity: true,
            ..LabelStyle::new(1, [0.0, 0.0, 1.0])
        };
        let (image, _) = render_labelled(
            &context,
            technique,
            0.0,
            true,
            Some((&map, std::slice::from_ref(&inside))),
        );
        let (red_only, _) = reference_of(true, [true, false], |_| true);
        close(
            image.pixel(c, c),
            red_only,
            &format!("{technique:?}: restricted"),
        );
        let (unskipped, _) = render_labelled(
            &context,
            technique,
            0.0,
            false,
            Some((&map, std::slice::from_ref(&inside))),
        );
        assert_eq!(image.rgba8, unskipped.rgba8, "skipping changed the frame");
    }
}
