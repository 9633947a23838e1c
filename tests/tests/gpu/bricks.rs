//! Bricked rendering (the brick pool and page table): seamless against the single texture,
//! full resolution where a downsampled copy loses a one-voxel sheet, and a volume longer than
//! the device's 3D texture size.

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the measured numbers are printed"
)]

use voltf_core::io::LoadOptions;
use voltf_core::preint::{PreintParams, preintegrate};
use voltf_core::tf::{Domain2d, Lut1d, Table2d};
use voltf_core::{Progress, Volume, VoxelData};
use voltf_render::{
    Bricking, ClipPlane, Image, OrbitCamera, RenderParams, Renderer, RendererOptions, Shadows,
    Technique,
};
use voltf_tests::gpu::test_gpu;

const BACKGROUND: [f32; 3] = [0.1, 0.2, 0.3];
const BACKGROUND_RGBA8: [u8; 4] = [26, 51, 77, 255];

/// A LUT over `range`: opacity `opacity(x)`, colour varying with x.
fn lut(range: [f64; 2], opacity: impl Fn(f64) -> f64) -> Lut1d {
    let n = 1024;
    let rgba = (0..n)
        .map(|k| {
            let x = Lut1d::texel_center(range, n, k);
            let u = ((x - range[0]) / (range[1] - range[0])) as f32;
            [1.0, 1.0 - 0.5 * u, 1.0 - u, opacity(x) as f32]
        })
        .collect();
    Lut1d { range, rgba }
}

fn params(technique: Technique, step: f64) -> RenderParams {
    RenderParams {
        size: [96, 96],
        technique,
        step_len_world: step,
        opacity_unit_distance: 1.0,
        background: BACKGROUND,
        ..RenderParams::default()
    }
}

fn options(bricking: Bricking, max_texture_bytes: u64) -> RendererOptions {
    RendererOptions {
        bricking,
        max_texture_bytes,
        // Bricks reconstruct gradients by central differences, and samples from eight
        // textureLoads in their slot; so must the reference (the sampler's 8-bit weights on
        // r8unorm move a one-voxel sheet's pixels by tens of levels).
        gradient_texture: false,
        sampler_filtering: false,
        pack_neighbours: false,
    }
}

/// The largest and the mean channel difference of two images.
fn difference(a: &Image, b: &Image) -> (u8, f64) {
    assert_eq!(a.size, b.size);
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

fn non_background_pixels(image: &Image) -> usize {
    image
        .rgba8
        .chunks_exact(4)
        .filter(|p| {
            p.iter()
                .zip(BACKGROUND_RGBA8)
                .any(|(&a, b)| a.abs_diff(b) > 2)
        })
        .count()
}

/// Every technique that classifies through the page table, on the phantom (64³ u16: bricks
/// of 30 cut it at 30 and 60 on every axis), bricked at full resolution and as one texture:
/// the same image within 2 levels per channel (the sample positions and weights are the same;
/// only the local coordinate's rounding differs), and mean difference below 0.05 levels.
#[test]
fn bricks_render_the_single_texture_image_without_seams() {
    let Some(gpu) = test_gpu("bricks_render_the_single_texture_image_without_seams") else {
        return;
    };
    let volume = voltf_core::io::load(
        "sample:phantom?size=64",
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap();
    let range = volume.range();
    let tf = lut(range, |x| {
        let u = (x - range[0]) / (range[1] - range[0]);
        (0.6 * (-0.5 * ((u - 0.55) / 0.06).powi(2)).exp()).max(0.15 * u)
    });
    let step = 0.5;
    let table = preintegrate(
        &tf,
        &[],
        &PreintParams {
            opacity_unit_distance: 1.0,
            ..PreintParams::new(256, tf.range, step)
        },
    )
    .unwrap();
    let gmax = voltf_core::gradient::max_gradient_magnitude(&volume, &Progress::new()).unwrap();
    let rows = 32;
    let tf2d = Table2d {
        domain: Domain2d {
            value: range,
            gradient: [0.0, gmax],
        },
        width: 64,
        height: rows,
        depth: 1,
        third_range: [0.0, 1.0],
        axis: voltf_core::tf::two_d::Axis::GradientMagnitude,
        third: None,
        rgba: (0..rows)
            .flat_map(|j| {
                (0..64).map(move |i| {
                    let g = (j as f32 + 0.5) / rows as f32;
                    [1.0, i as f32 / 64.0, g, 0.6 * g]
                })
            })
            .collect(),
    };
    let mut clipped = params(Technique::Post, step);
    clipped.clip_planes[0] = ClipPlane {
        point: [0.5, 0.5, 0.5],
        normal: [1.0, 0.3, -0.2],
        enabled: true,
    };
    let frames: Vec<(&str, RenderParams)> = vec![
        ("post", params(Technique::Post, step)),
        ("post, clipped", clipped),
        ("pre-integrated", params(Technique::Preintegrated, step)),
        (
            "pre-integrated, shaded, shadows",
            RenderParams {
                shading: true,
                shadows: Some(Shadows {
                    strength: 0.8,
                    softness: 0.0,
                }),
                ..params(Technique::Preintegrated, step)
            },
        ),
        (
            "2D TF, shaded",
            RenderParams {
                shading: true,
                ..params(Technique::Tf2d, step)
            },
        ),
        ("MIP", params(Technique::Mip, step)),
        (
            "post, tricubic",
            RenderParams {
                filter: voltf_render::Filter::TricubicBspline,
                ..params(Technique::Post, step)
            },
        ),
    ];
    let renderer = |bricking, sampler_filtering| {
        let options = RendererOptions {
            sampler_filtering,
            ..options(bricking, 1 << 30)
        };
        let mut r = Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
        r.set_tf_lut(&tf).unwrap();
        r.set_preint_table(&table).unwrap();
        r.set_tf2d(&tf2d).unwrap();
        r
    };
    // Both reconstructions: eight textureLoads, and the linear sampler (in the texture, or
    // inside the brick's slot).
    for sampler in [false, true] {
        let mut single = renderer(Bricking::Never, sampler);
        let mut bricked = renderer(Bricking::Always, sampler);
        assert!(single.gpu_volume().pool.is_none());
        assert!(bricked.gpu_volume().pool.is_some());
        assert_eq!(bricked.tricubic_uses_sampler(), sampler);
        for (name, p) in &frames {
            let a = single.render(p).unwrap();
            let b = bricked.render(p).unwrap();
            let status = bricked.last_frame().bricks.unwrap();
            assert!(status.converged(), "{name}: {status:?}");
            // 3³ level-0 bricks where the classification may colour them.
            assert!(status.wanted_full_resolution > 0, "{name}: {status:?}");
            let (max, mean) = difference(&a, &b);
            eprintln!(
                "{name}, sampler {sampler}: bricked vs single texture: max {max}, mean \
                 {mean:.4} levels"
            );
            assert!(
                non_background_pixels(&a) > 1000,
                "{name}: an empty reference"
            );
            assert!(max <= 2 && mean < 0.05, "{name}: max {max}, mean {mean}");
        }
    }
}

/// A volume four times the pool where the TF shows only a one-voxel sheet: a 2× downsampled
/// copy averages the sheet to half its value, below the TF's threshold, and shows nothing;
/// the pool refines only the bricks the sheet is in and renders it at full resolution, the
/// image of the single full-resolution texture.
#[test]
fn a_one_voxel_sheet_renders_at_full_resolution_from_a_quarter_size_pool() {
    let Some(gpu) =
        test_gpu("a_one_voxel_sheet_renders_at_full_resolution_from_a_quarter_size_pool")
    else {
        return;
    };
    let n = 256;
    let sheet_z = 128;
    let mut voxels = vec![0u8; n * n * n];
    voxels[sheet_z * n * n..(sheet_z + 1) * n * n].fill(200);
    let volume = Volume::new("sheet", [n; 3], [1.0; 3], VoxelData::U8(voxels)).unwrap();
    let volume_bytes = (n * n * n) as u64;
    let budget = volume_bytes / 4;
    // Opaque from 150 up: the sheet's 200 shows, its 2× average (100) does not.
    let tf = lut([0.0, 255.0], |x| if x >= 150.0 { 0.9 } else { 0.0 });
    let p = RenderParams {
        camera: OrbitCamera {
            azimuth_deg: 20.0,
            elevation_deg: 50.0,
            ..OrbitCamera::default()
        },
        size: [128, 128],
        ..params(Technique::Post, 0.5)
    };
    let render = |options: RendererOptions| {
        let mut r = Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
        r.set_tf_lut(&tf).unwrap();
        let image = r.render(&p).unwrap();
        (image, r)
    };
    let (downsampled, r) = render(options(Bricking::Never, budget));
    assert_eq!(r.volume_texture().downsample, 2);
    assert_eq!(non_background_pixels(&downsampled), 0);
    let (bricked, r) = render(options(Bricking::WhenTooLarge, budget));
    let pool = r.gpu_volume().pool.as_ref().unwrap();
    assert!(
        (pool.slot_count() * 32 * 32 * 32) as u64 <= budget,
        "the pool exceeds the budget"
    );
    let status = r.last_frame().bricks.unwrap();
    assert!(status.converged(), "{status:?}");
    // The sheet's 9 × 9 level-0 bricks.
    assert_eq!(status.wanted_full_resolution, 81, "{status:?}");
    let (reference, _) = render(options(Bricking::Never, 1 << 30));
    let shown = non_background_pixels(&bricked);
    let (max, mean) = difference(&bricked, &reference);
    eprintln!(
        "sheet: {shown} px shown, {} slots of {}³ for a {n}³ volume; vs full texture max {max}, \
         mean {mean:.4}",
        pool.slot_count(),
        32
    );
    assert!(shown > 2000, "{shown} px");
    assert!(max <= 2 && mean < 0.05, "max {max}, mean {mean}");
}

/// A volume longer than `max_texture_dimension_3d` along x: one texture must halve it and
/// loses the one-voxel sheet; bricks keep every voxel.
#[test]
fn a_volume_longer_than_the_texture_limit_renders_at_full_resolution() {
    let Some(gpu) = test_gpu("a_volume_longer_than_the_texture_limit_renders_at_full_resolution")
    else {
        return;
    };
    let limit = gpu.device.limits().max_texture_dimension_3d as usize;
    let dims = [limit + 100, 48, 8];
    let sheet_z = 4;
    let mut voxels = vec![0u8; dims.iter().product()];
    let slice = dims[0] * dims[1];
    voxels[sheet_z * slice..(sheet_z + 1) * slice].fill(200);
    let volume = Volume::new("long", dims, [1.0; 3], VoxelData::U8(voxels)).unwrap();
    let tf = lut([0.0, 255.0], |x| if x >= 150.0 { 0.9 } else { 0.0 });
    let p = RenderParams {
        camera: OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            zoom: 10.0,
            ..OrbitCamera::default()
        },
        size: [128, 64],
        ..params(Technique::Post, 0.5)
    };
    let render = |bricking| {
        let mut r = Renderer::with_options(
            &gpu.device,
            &gpu.queue,
            &volume,
            &options(bricking, 1 << 30),
        )
        .unwrap();
        r.set_tf_lut(&tf).unwrap();
        let image = r.render(&p).unwrap();
        (image, r)
    };
    let (halved, r) = render(Bricking::Never);
    assert_eq!(r.volume_texture().downsample, 2);
    assert_eq!(non_background_pixels(&halved), 0);
    let (bricked, r) = render(Bricking::WhenTooLarge);
    assert!(r.gpu_volume().pool.is_some());
    assert_eq!(r.volume_texture().dims[0] as usize, dims[0]);
    assert!(r.last_frame().bricks.unwrap().converged());
    let shown = non_background_pixels(&bricked);
    eprintln!("long volume ({dims:?}, limit {limit}): {shown} px shown");
    assert!(shown > 500, "{shown} px");
}

/// An OME-Zarr image written by zarr-python (32 × 24 × 16: two level-0 bricks under a root read
/// from its second dataset), rendered from its bricks read level by level
/// ([`voltf_core::io::zarr_bricks::ZarrBricks`]), is the image of the same level read whole into
/// one texture (every level-0 brick resident: the coarser datasets only fill in while loading).
#[test]
fn zarr_bricks_render_the_image_of_the_level_read_whole() {
    let Some(gpu) = test_gpu("zarr_bricks_render_the_image_of_the_level_read_whole") else {
        return;
    };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/formats/ome-v04.zarr");
    let spec = root.to_str().unwrap();
    let source = voltf_core::io::zarr::Source::parse(spec).unwrap();
    let image = voltf_core::io::zarr::open(&source).unwrap();
    let progress = Progress::new();
    let whole = image
        .read_level(0, "whole", &voltf_core::Limits::default(), &progress)
        .unwrap();
    let bricks = voltf_core::io::zarr_bricks::ZarrBricks::new(
        &image,
        &voltf_core::Limits::default(),
        &progress,
    )
    .unwrap();
    let range = whole.range();
    let tf = lut(range, |x| 0.4 * (x - range[0]) / (range[1] - range[0]));
    let p = params(Technique::Post, 0.25);
    let mut single = Renderer::with_options(
        &gpu.device,
        &gpu.queue,
        &whole,
        &options(Bricking::Never, 1 << 30),
    )
    .unwrap();
    let gpu_volume = voltf_render::GpuVolume::upload_source(
        &gpu.device,
        &gpu.queue,
        std::sync::Arc::new(bricks),
        &whole,
        whole.spacing(),
        &options(Bricking::Always, 1 << 26),
    )
    .unwrap();
    let mut bricked =
        Renderer::for_volume(&gpu.device, &gpu.queue, std::sync::Arc::new(gpu_volume)).unwrap();
    single.set_tf_lut(&tf).unwrap();
    bricked.set_tf_lut(&tf).unwrap();
    let a = single.render(&p).unwrap();
    let b = bricked.render(&p).unwrap();
    let status = bricked.last_frame().bricks.unwrap();
    let level0: usize = voltf_core::bricks::pyramid::brick_grid(whole.dims(), 0)
        .iter()
        .product();
    assert!(
        status.converged() && status.wanted_full_resolution == level0,
        "{status:?}"
    );
    let (max, mean) = difference(&a, &b);
    eprintln!("zarr bricks vs whole level: max {max}, mean {mean:.4}");
    assert!(non_background_pixels(&a) > 1000);
    assert!(max <= 2 && mean < 0.05, "max {max}, mean {mean}");
}

/// The path tracer brings the pool's bricks in as the ray caster does: the one-voxel sheet
/// that a downsampled texture loses shows from a quarter-size pool, as bright as from one
/// full texture.
#[test]
fn a_path_traced_frame_reads_the_sheet_from_the_brick_pool() {
    let Some(gpu) = test_gpu("a_path_traced_frame_reads_the_sheet_from_the_brick_pool") else {
        return;
    };
    let n = 256;
    let mut voxels = vec![0u8; n * n * n];
    voxels[128 * n * n..129 * n * n].fill(200);
    let volume = Volume::new("sheet", [n; 3], [1.0; 3], VoxelData::U8(voxels)).unwrap();
    let budget = (n * n * n) as u64 / 4;
    let tf = lut([0.0, 255.0], |x| if x >= 150.0 { 0.9 } else { 0.0 });
    let white = voltf_core::environment::EnvironmentMap::from_fn(8, 4, |_| [1.0; 3]);
    let p = RenderParams {
        camera: OrbitCamera {
            azimuth_deg: 20.0,
            elevation_deg: 50.0,
            ..OrbitCamera::default()
        },
        size: [64, 64],
        shading: true,
        ..params(Technique::Post, 0.5)
    };
    let trace = voltf_render::PathTrace {
        samples: 8,
        max_bounces: 2,
        surface_fraction: 0.1,
        seed: 1,
        light: None,
    };
    let render = |options: RendererOptions| {
        let mut r = Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
        r.set_tf_lut(&tf).unwrap();
        r.set_environment(&voltf_core::environment::Prefiltered::new(&white))
            .unwrap();
        let image = r.render_path_traced(&p, &trace).unwrap();
        (image, r)
    };
    let (downsampled, r) = render(options(Bricking::Never, budget));
    assert_eq!(r.volume_texture().downsample, 2);
    assert_eq!(non_background_pixels(&downsampled), 0);
    let (bricked, r) = render(options(Bricking::WhenTooLarge, budget));
    let status = r.path_bricks().unwrap();
    assert!(
        status.converged() && status.wanted_full_resolution == 81,
        "{status:?}"
    );
    let (reference, _) = render(options(Bricking::Never, 1 << 30));
    let shown = non_background_pixels(&bricked);
    let brightness = |image: &Image| {
        image
            .rgba8
            .chunks_exact(4)
            .map(|p| f64::from(p[0]))
            .sum::<f64>()
            / (64.0 * 64.0)
    };
    let (b, r) = (brightness(&bricked), brightness(&reference));
    eprintln!("path-traced sheet: {shown} px shown; mean red {b:.2} bricked, {r:.2} one texture");
    assert!(shown > 500, "{shown} px");
    assert!(
        (b - r).abs() < 0.03 * r,
        "mean red {b:.2} bricked, {r:.2} from one texture"
    );
}
