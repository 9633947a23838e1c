//! Bricked multi-channel images: a pool whose texels carry every channel, behind the page table.
//! A ball (channel 0, red) holds a one-voxel sheet (channel 1, green) across brick borders
//! (bricks of 30 voxels cut the 192 × 192 × 64 grid at 30, 60, 90, …). Bricked at full
//! resolution, every technique that draws channels gives the single texture's image; under a
//! budget that downsamples the single texture by 2 the sheet averages away, while the pool,
//! which refines only the bricks some channel's TF colours, keeps it at full resolution.

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the differences measured are printed"
)]

use std::sync::Arc;

use voltf_core::preset::{ChannelTf, Preset, Projection};
use voltf_core::tf::two_d::{Tf2d, Widget2d};
use voltf_core::tf::{ColorNode, OpacityNode, Tf1d};
use voltf_core::{Progress, Volume, VoxelData};
use voltf_render::volume::brick_pool::BrickStatus;
use voltf_render::{
    Bricking, ChannelTables, DrawnChannels, GpuContext, Image, OrbitCamera, Recipe, RenderParams,
    RendererOptions, SceneTables, SceneVolume, Shadows, Technique, View, channel_fields,
    channel_recipes,
};
use voltf_tests::gpu::test_gpu;

const DIMS: [usize; 3] = [192, 192, 64];
const CENTRE: [f64; 3] = [96.0, 96.0, 32.0];
const BALL_RADIUS: f64 = 20.0;
/// The sheet's voxel layer and half width in x and y.
const SHEET_Z: usize = 33;
const SHEET_HALF: usize = 12;
const SIZE: u32 = 96;
const STEP: f64 = 0.5;

fn ball() -> Volume {
    let [nx, ny, nz] = DIMS;
    let data = (0..nx * ny * nz)
        .map(|i| {
            let p = [i % nx, (i / nx) % ny, i / (nx * ny)];
            let r = (0..3)
                .map(|a| (p[a] as f64 + 0.5 - CENTRE[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            (1000.0 * ((BALL_RADIUS - r) / 4.0 + 0.5).clamp(0.0, 1.0)).round() as u16
        })
        .collect();
    Volume::new("ball", DIMS, [1.0; 3], VoxelData::U16(data)).unwrap()
}

fn sheet() -> Volume {
    let [nx, ny, nz] = DIMS;
    let inside = |v: usize, c: f64| (v as f64 + 0.5 - c).abs() < SHEET_HALF as f64;
    let data = (0..nx * ny * nz)
        .map(|i| {
            let [x, y, z] = [i % nx, (i / nx) % ny, i / (nx * ny)];
            f32::from(u8::from(
                z == SHEET_Z && inside(x, CENTRE[0]) && inside(y, CENTRE[1]),
            ))
        })
        .collect();
    Volume::new("sheet", DIMS, [1.0; 3], VoxelData::F32(data)).unwrap()
}

fn tf(rgb: [f64; 3], from: f64, to: f64, alpha: f64) -> Tf1d {
    Tf1d {
        colors: vec![ColorNode { x: 0.0, rgb }],
        opacity: vec![
            OpacityNode::linear(from, 0.0),
            OpacityNode::linear(to, alpha),
        ],
        ..Tf1d::default()
    }
}

fn preset(technique: Technique) -> Preset {
    let mut red = ChannelTf {
        value_range: Some([0.0, 1000.0]),
        ..ChannelTf::new(0, tf([1.0, 0.2, 0.1], 300.0, 1000.0, 0.05))
    };
    // Channel 0's own value × |∇| TF for the 2D TF technique: a box on the ball's skin.
    red.tf2d = Tf2d::new(vec![
        Widget2d::boxed([200.0, 900.0], [60.0, 400.0])
            .with_color([1.0, 0.6, 0.0])
            .with_opacity(0.3)
            .with_softness(0.4),
    ]);
    let green = ChannelTf {
        value_range: Some([0.0, 1.0]),
        ..ChannelTf::new(1, tf([0.1, 1.0, 0.2], 0.6, 0.9, 0.9))
    };
    let mut preset = Preset {
        channels: vec![red, green],
        ..Preset::default()
    };
    preset.render.technique = technique;
    preset.render.step = STEP;
    preset.render.projection = Projection::Orthographic;
    preset.render.jitter = Some(false);
    preset
}

/// The two channels through the recipe and the channel tables, as the CLI draws them, from
/// `context` (its bricking and budget); `edit` adjusts the parameters. With the pool's state.
fn render(
    context: &GpuContext,
    technique: Technique,
    edit: impl Fn(&mut RenderParams),
) -> (Image, Option<BrickStatus>) {
    let preset = preset(technique);
    let drawn = DrawnChannels::of_preset(vec![ball(), sheet()], &preset).unwrap();
    let first = Arc::clone(&drawn.channels()[0].1);
    let recipe = Recipe::new(&first, &preset, technique);
    let fields = channel_fields(&preset, &drawn, &Progress::new()).unwrap();
    let recipes = channel_recipes(&preset, &drawn, technique, &fields);
    let (tables, failed) = ChannelTables::build(recipes, technique, &Progress::new());
    assert!(failed.is_none(), "{failed:?}");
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
    edit(&mut params);
    let (mut renderer, params) = context
        .prepared(SceneVolume::Channels(drawn), &tables, &params)
        .unwrap();
    assert_eq!(
        params.technique, technique,
        "the channels' tables were not used"
    );
    let image = renderer.render(&params).unwrap();
    (image, renderer.last_frame().bricks)
}

fn context(
    gpu: &voltf_tests::gpu::TestGpu,
    bricking: Bricking,
    max_texture_bytes: u64,
) -> GpuContext {
    GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        RendererOptions {
            bricking,
            max_texture_bytes,
            ..RendererOptions::default()
        },
    )
}

/// The largest and the mean channel difference of two images.
fn difference(a: &Image, b: &Image) -> (u8, f64) {
    let diffs: Vec<u8> = a
        .rgba8
        .iter()
        .zip(&b.rgba8)
        .map(|(&x, &y)| x.abs_diff(y))
        .collect();
    let max = diffs.iter().copied().max().unwrap_or(0);
    let mean = diffs.iter().map(|&d| f64::from(d)).sum::<f64>() / diffs.len() as f64;
    (max, mean)
}

/// A change to a case's render parameters.
type Edit = dyn Fn(&mut RenderParams);

#[test]
fn bricked_channels_render_the_single_texture_image() {
    let Some(gpu) = test_gpu("bricked_channels_render_the_single_texture_image") else {
        return;
    };
    let single = context(&gpu, Bricking::Never, 1 << 30);
    let bricked = context(&gpu, Bricking::Always, 1 << 30);
    let shaded = |p: &mut RenderParams| {
        p.shading = true;
        p.shadows = Some(Shadows {
            strength: 0.8,
            softness: 0.0,
        });
    };
    let cases: [(&str, Technique, &Edit); 3] = [
        ("post", Technique::Post, &|_| {}),
        (
            "pre-integrated, shaded, shadows",
            Technique::Preintegrated,
            &shaded,
        ),
        ("2D TF, shaded", Technique::Tf2d, &|p| p.shading = true),
    ];
    for (name, technique, edit) in cases {
        let (a, none) = render(&single, technique, edit);
        let (b, status) = render(&bricked, technique, edit);
        assert!(none.is_none(), "{name}: the single texture has a pool");
        let status = status.unwrap();
        assert!(
            status.converged() && status.wanted_full_resolution > 0,
            "{name}: {status:?}"
        );
        let (max, mean) = difference(&a, &b);
        eprintln!("{name}: bricked vs single texture: max {max}, mean {mean:.4} levels");
        let centre = a.pixel(SIZE / 2, SIZE / 2);
        assert!(
            centre[0] > 40 && centre[1] > 40,
            "{name}: centre {centre:?}"
        );
        assert!(max <= 2 && mean < 0.05, "{name}: max {max}, mean {mean}");
    }
}

#[test]
fn a_channel_pool_keeps_full_resolution_where_the_texture_is_downsampled() {
    let Some(gpu) =
        test_gpu("a_channel_pool_keeps_full_resolution_where_the_texture_is_downsampled")
    else {
        return;
    };
    // 192 · 192 · 64 texels of 8 bytes are 18 MiB: 8 MiB downsample one texture by 2, and hold
    // 27 slots of 32³ texels (3 per axis), more than the bricks around the ball need.
    let budget = 8 << 20;
    let (full, _) = render(
        &context(&gpu, Bricking::Never, 1 << 30),
        Technique::Post,
        |_| {},
    );
    let (halved, none) = render(
        &context(&gpu, Bricking::Never, budget),
        Technique::Post,
        |_| {},
    );
    let (pooled, status) = render(
        &context(&gpu, Bricking::WhenTooLarge, budget),
        Technique::Post,
        |_| {},
    );
    assert!(none.is_none());
    let status = status.unwrap();
    eprintln!("pool: {status:?}");
    assert!(status.converged() && status.slots == 27, "{status:?}");
    // Only the bricks the ball and sheet reach are refined to full resolution (8 of 147).
    assert!(
        (1..=12).contains(&status.wanted_full_resolution),
        "{status:?}"
    );
    let c = SIZE / 2;
    let [g_full, g_halved, g_pooled] = [&full, &halved, &pooled].map(|i| i.pixel(c, c)[1]);
    eprintln!("centre green: full {g_full}, halved {g_halved}, pool {g_pooled}");
    assert!(
        g_full > 100,
        "the sheet shows green at full resolution: {g_full}"
    );
    assert!(
        f64::from(g_halved) < 0.5 * f64::from(g_full),
        "the halved texture averages the sheet away: {g_halved} against {g_full}"
    );
    let (max, mean) = difference(&full, &pooled);
    eprintln!("pool vs full-resolution texture: max {max}, mean {mean:.4} levels");
    assert!(max <= 2 && mean < 0.05, "max {max}, mean {mean}");
}
