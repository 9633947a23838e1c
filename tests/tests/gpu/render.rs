//! The volume renderer on lavapipe: a frame shows the volume, is deterministic, keeps the
//! background outside the box, and — the report's central claim in small — pre-integration at
//! one sample per voxel is closer to a finely sampled post-classified reference than
//! post-classification at the same step is.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the measured numbers are printed"
)]

use voltf_core::io::LoadOptions;
use voltf_core::preint::{PreintParams, preintegrate};
use voltf_core::tf::{Domain2d, Lut1d, Table2d};
use voltf_core::{Progress, Volume, VoxelData};
use voltf_render::{
    Filter, Image, RenderParams, Renderer, RendererOptions, Technique, TexelPacking,
};
use voltf_tests::gpu::test_gpu;

const BACKGROUND: [f32; 3] = [0.1, 0.2, 0.3];
const BACKGROUND_RGBA8: [u8; 4] = [26, 51, 77, 255];

fn hydrogen() -> Volume {
    voltf_core::io::load(
        "sample:hydrogen?size=32",
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap()
}

/// A LUT over [0, 255]: colour from `colour(x)`, opacity `opacity(x)`.
fn lut(opacity: impl Fn(f64) -> f64, colour: impl Fn(f64) -> [f64; 3]) -> Lut1d {
    let range = [0.0, 255.0];
    let n = 1024;
    let rgba = (0..n)
        .map(|k| {
            let x = Lut1d::texel_center(range, n, k);
            let [r, g, b] = colour(x);
            [r as f32, g as f32, b as f32, opacity(x) as f32]
        })
        .collect();
    Lut1d { range, rgba }
}

/// A smooth ramp: opacity grows with density, white to orange.
fn ramp_lut() -> Lut1d {
    lut(
        |x| (x / 255.0).powi(2) * 0.5,
        |x| [1.0, 1.0 - 0.5 * x / 255.0, 1.0 - x / 255.0],
    )
}

/// A thin opaque peak at 100 (σ = 1.5 data units, about 0.1 of a voxel's value change at the
/// orbital's flanks): post-classification at one sample per voxel misses it on most rays.
fn thin_peak_lut() -> Lut1d {
    lut(
        |x| 0.9 * (-0.5 * ((x - 100.0) / 1.5).powi(2)).exp(),
        |_| [1.0, 0.8, 0.3],
    )
}

fn step_one_voxel(volume: &Volume) -> f64 {
    volume.min_spacing()
}

fn params(technique: Technique, step: f64) -> RenderParams {
    RenderParams {
        size: [64, 64],
        technique,
        step_len_world: step,
        opacity_unit_distance: 1.0,
        background: BACKGROUND,
        ..RenderParams::default()
    }
}

fn set_table(renderer: &mut Renderer, lut: &Lut1d, step: f64) {
    let table = preintegrate(
        lut,
        &[],
        &PreintParams {
            opacity_unit_distance: 1.0,
            ..PreintParams::new(256, lut.range, step)
        },
    )
    .unwrap();
    renderer.set_preint_table(&table).unwrap();
}

fn rmse(a: &Image, b: &Image) -> f64 {
    assert_eq!(a.size, b.size);
    let sum: f64 = a
        .rgba8
        .iter()
        .zip(&b.rgba8)
        .map(|(&x, &y)| (f64::from(x) - f64::from(y)).powi(2))
        .sum();
    (sum / a.rgba8.len() as f64).sqrt()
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

#[test]
fn frames_show_the_volume_deterministically_on_the_background() {
    let Some(gpu) = test_gpu("frames_show_the_volume_deterministically_on_the_background") else {
        return;
    };
    eprintln!("adapter: {:?}", gpu.info);
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    assert_eq!(renderer.volume_texture().downsample, 1);
    let lut = ramp_lut();
    renderer.set_tf_lut(&lut).unwrap();
    let step = 0.5 * step_one_voxel(&volume);
    set_table(&mut renderer, &lut, step);
    renderer.set_preclassified(&volume, &lut).unwrap();
    for technique in [Technique::Pre, Technique::Post, Technique::Preintegrated] {
        let plain = renderer.render(&params(technique, step)).unwrap();
        let shaded = renderer
            .render(&RenderParams {
                shading: true,
                ..params(technique, step)
            })
            .unwrap();
        assert!(plain != shaded, "{technique:?}: shading changed nothing");
        let jittered = RenderParams {
            jitter: true,
            ..params(technique, step)
        };
        let j1 = renderer.render(&jittered).unwrap();
        assert!(
            j1 == renderer.render(&jittered).unwrap(),
            "jitter is not deterministic"
        );
        assert!(j1 != plain, "{technique:?}: jitter changed nothing");
        for shading in [false, true] {
            let p = RenderParams {
                shading,
                ..params(technique, step)
            };
            let a = renderer.render(&p).unwrap();
            let b = renderer.render(&p).unwrap();
            assert_eq!(a.size, [64, 64]);
            assert_eq!(a.rgba8.len(), 64 * 64 * 4);
            assert!(
                a == b,
                "{technique:?} shading {shading}: two renders differ"
            );
            let content = non_background_pixels(&a);
            eprintln!("{technique:?} shading {shading}: {content} of 4096 pixels show the volume");
            assert!(content > 200, "{technique:?}: only {content} pixels differ");
            for (x, y) in [(0, 0), (63, 0), (0, 63), (63, 63)] {
                let px = a.pixel(x, y);
                // The unorm conversion may round 0.3 · 255 = 76.5 either way.
                assert!(
                    px.iter()
                        .zip(BACKGROUND_RGBA8)
                        .all(|(&g, w)| g.abs_diff(w) <= 1),
                    "{technique:?} corner ({x}, {y}) is {px:?}, not the background"
                );
            }
        }
    }
}

#[test]
fn a_volume_over_budget_is_downsampled_and_still_renders() {
    let Some(gpu) = test_gpu("a_volume_over_budget_is_downsampled_and_still_renders") else {
        return;
    };
    let volume = hydrogen();
    // 32³ u8 is 32 KiB; a 5 KiB budget needs factor 2 (16³ = 4 KiB).
    let options = |max_texture_bytes| RendererOptions {
        max_texture_bytes,
        ..RendererOptions::default()
    };
    let mut renderer =
        Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options(5 << 10)).unwrap();
    let texture = renderer.volume_texture();
    assert_eq!(texture.downsample, 2);
    assert_eq!(texture.dims, [16, 16, 16]);
    assert_eq!(texture.extent_world, [32.0; 3]);
    renderer.set_tf_lut(&ramp_lut()).unwrap();
    let image = renderer.render(&params(Technique::Post, 1.0)).unwrap();
    assert!(non_background_pixels(&image) > 200);
    // Nothing fits a budget below one voxel: an error, not a panic.
    assert!(Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options(0)).is_err());
}

#[test]
fn iso_surfaces_have_no_holes_at_one_voxel() {
    let Some(gpu) = test_gpu("iso_surfaces_have_no_holes_at_one_voxel") else {
        return;
    };
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let transparent = lut(|_| 0.0, |_| [0.0; 3]);
    let iso = [voltf_core::tf::IsoSurface {
        value: 100.0,
        front: [1.0, 0.9, 0.8, 1.0],
        back: [0.8, 0.2, 0.2, 1.0],
        enabled: true,
    }];
    let coverage = |renderer: &mut Renderer, step: f64| {
        let table = preintegrate(
            &transparent,
            &iso,
            &PreintParams::new(256, transparent.range, step),
        )
        .unwrap();
        renderer.set_preint_table(&table).unwrap();
        let image = renderer.render(&params(Technique::Iso, step)).unwrap();
        non_background_pixels(&image)
    };
    let one = step_one_voxel(&volume);
    let coarse = coverage(&mut renderer, one);
    let fine = coverage(&mut renderer, one / 8.0);
    eprintln!("iso at 100: {coarse} px at 1 voxel, {fine} px at 1/8 voxel");
    assert!(fine > 200);
    // The same silhouette, give or take edge pixels: no holes.
    assert!(coarse.abs_diff(fine) * 50 <= fine, "{coarse} vs {fine}");
}

/// A 256-entry TF over `range`: colour and opacity ramps (opacity 0 to 0.6).
fn channel_ramp_lut(range: [f64; 2]) -> Lut1d {
    let n = 256;
    let rgba = (0..n)
        .map(|k| {
            let t = ((Lut1d::texel_center(range, n, k) - range[0]) / (range[1] - range[0])) as f32;
            [1.0, t, 1.0 - t, 0.6 * t]
        })
        .collect();
    Lut1d { range, rgba }
}

#[test]
fn sampler_filtering_matches_the_shaders_trilinear() {
    let Some(gpu) = test_gpu("sampler_filtering_matches_the_shaders_trilinear") else {
        return;
    };
    // u8 (r8unorm) and u16 (r32float: filtered where the device has FLOAT32_FILTERABLE).
    let phantom = voltf_core::io::load(
        "sample:phantom?size=64",
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap();
    let float_filterable = gpu
        .device
        .features()
        .contains(wgpu::Features::FLOAT32_FILTERABLE);
    for (volume, filterable) in [(hydrogen(), true), (phantom, float_filterable)] {
        let lut = channel_ramp_lut(volume.range());
        let render = |sampler_filtering| {
            // Packed texels take neither path.
            let options = RendererOptions {
                sampler_filtering,
                pack_neighbours: false,
                ..RendererOptions::default()
            };
            let mut renderer =
                Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
            assert_eq!(
                renderer.tricubic_uses_sampler(),
                sampler_filtering && filterable,
                "{}",
                volume.name()
            );
            renderer.set_tf_lut(&lut).unwrap();
            renderer.render(&params(Technique::Post, 0.5)).unwrap()
        };
        let manual = render(false);
        let sampled = render(true);
        let err = rmse(&manual, &sampled);
        let content = non_background_pixels(&sampled);
        eprintln!(
            "{}: sampler vs shader trilinear: RMSE {err:.3} levels, {content} px",
            volume.name()
        );
        assert!(content > 500, "{content} px");
        // The sampler's filter weights may be quantized (8 bits on many GPUs).
        assert!(err < 2.0, "RMSE {err}");
    }
}

#[test]
fn packed_neighbourhoods_match_the_shaders_trilinear() {
    let Some(gpu) = test_gpu("packed_neighbourhoods_match_the_shaders_trilinear") else {
        return;
    };
    let cpu = gpu.info.device_type == wgpu::DeviceType::Cpu;
    let load =
        |spec: &str| voltf_core::io::load(spec, &LoadOptions::default(), &Progress::new()).unwrap();
    // u8, u16, and i16 with negative values (the phantom shifted down), odd sizes so that
    // the clamped last row and column are seen.
    let phantom = load("sample:phantom?size=33");
    let VoxelData::U16(values) = phantom.data() else {
        panic!("the phantom is u16");
    };
    let shifted = values
        .iter()
        .map(|&v| (i32::from(v) - 30_000) as i16)
        .collect();
    let signed = Volume::new(
        "i16",
        phantom.dims(),
        phantom.spacing(),
        VoxelData::I16(shifted),
    )
    .unwrap();
    let cases = [
        (load("sample:hydrogen?size=31"), TexelPacking::Neighbourhood),
        (phantom, TexelPacking::ShortPair),
        (signed, TexelPacking::ShortPair),
    ];
    for (volume, packing) in cases {
        let lut = channel_ramp_lut(volume.range());
        let step = 0.5 * step_one_voxel(&volume);
        let filters = [Filter::Trilinear, Filter::TricubicBspline];
        // One renderer per packing draws both filters.
        let render = |pack_neighbours| {
            let options = RendererOptions {
                sampler_filtering: false,
                pack_neighbours,
                ..RendererOptions::default()
            };
            let mut renderer =
                Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
            let texture = renderer.volume_texture();
            let expected = if pack_neighbours && cpu {
                packing
            } else {
                TexelPacking::Single
            };
            assert_eq!(texture.packing, expected, "{}", volume.name());
            renderer.set_tf_lut(&lut).unwrap();
            filters.map(|filter| {
                let shaded = RenderParams {
                    shading: true,
                    filter,
                    ..params(Technique::Post, step)
                };
                renderer.render(&shaded).unwrap()
            })
        };
        let (loads, packed) = (render(false), render(true));
        for ((filter, loads), packed) in filters.iter().zip(&loads).zip(&packed) {
            let err = rmse(loads, packed);
            let largest = loads
                .rgba8
                .iter()
                .zip(&packed.rgba8)
                .map(|(a, b)| a.abs_diff(*b))
                .max()
                .unwrap_or(0);
            let content = non_background_pixels(packed);
            eprintln!(
                "{} {filter:?}: packed vs eight loads: RMSE {err:.4} levels, largest {largest}, \
                 {content} px",
                volume.name()
            );
            assert!(content > 500, "{content} px");
            // The same weights in another order of the blends: rounding only.
            assert!(err < 0.05 && largest <= 2, "RMSE {err}, largest {largest}");
        }
    }
}

#[test]
fn float_and_u16_volumes_render_through_r32float() {
    let Some(gpu) = test_gpu("float_and_u16_volumes_render_through_r32float") else {
        return;
    };
    // marschner-lobb is f32 in [0, 1]; the phantom is u16 with spacing (1, 1, 2).
    for spec in ["sample:marschner-lobb?size=24", "sample:phantom?size=24"] {
        let volume = voltf_core::io::load(spec, &LoadOptions::default(), &Progress::new()).unwrap();
        let options = RendererOptions {
            pack_neighbours: false,
            ..RendererOptions::default()
        };
        let mut renderer =
            Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
        assert_eq!(
            renderer.volume_texture().format,
            wgpu::TextureFormat::R32Float
        );
        let range = volume.range();
        let span = range[1] - range[0];
        let n = 256;
        let rgba = (0..n)
            .map(|k| {
                let t = ((Lut1d::texel_center(range, n, k) - range[0]) / span) as f32;
                [1.0, t, 0.5, 0.3 * t]
            })
            .collect();
        renderer.set_tf_lut(&Lut1d { range, rgba }).unwrap();
        let step = 0.5 * step_one_voxel(&volume);
        let image = renderer.render(&params(Technique::Post, step)).unwrap();
        let content = non_background_pixels(&image);
        eprintln!("{spec}: {content} px");
        assert!(content > 200, "{spec}: {content} px");
        // From inside the volume the frame still renders and covers the whole view: zoom 8 puts
        // the eye at 0.48 of the bounding sphere's radius from the centre, inside the box.
        let inside = RenderParams {
            camera: voltf_render::OrbitCamera {
                zoom: 8.0,
                pan: [0.0; 2],
                ..Default::default()
            },
            ..params(Technique::Post, step)
        };
        let image = renderer.render(&inside).unwrap();
        let content = non_background_pixels(&image);
        eprintln!("{spec} from inside: {content} px");
        assert!(content > 3000, "{spec} from inside: {content} px");
    }
}

#[test]
fn a_2d_tf_constant_along_the_gradient_is_the_1d_tf() {
    let Some(gpu) = test_gpu("a_2d_tf_constant_along_the_gradient_is_the_1d_tf") else {
        return;
    };
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let lut = ramp_lut();
    renderer.set_tf_lut(&lut).unwrap();
    let rows = 4;
    let table = |row_opacity: &dyn Fn(usize) -> f32| Table2d {
        domain: Domain2d {
            value: lut.range,
            gradient: [0.0, 40.0],
        },
        width: lut.len(),
        height: rows,
        depth: 1,
        third_range: [0.0, 1.0],
        axis: voltf_core::tf::two_d::Axis::GradientMagnitude,
        third: None,
        rgba: (0..rows)
            .flat_map(|j| {
                let scale = row_opacity(j);
                lut.rgba
                    .iter()
                    .map(move |&[r, g, b, a]| [r, g, b, a * scale])
            })
            .collect(),
    };
    renderer.set_tf2d(&table(&|_| 1.0)).unwrap();
    let post = renderer.render(&params(Technique::Post, 0.5)).unwrap();
    let tf2d = renderer.render(&params(Technique::Tf2d, 0.5)).unwrap();
    let err = rmse(&post, &tf2d);
    eprintln!("2D TF constant along |∇| vs 1D TF: RMSE {err:.3} levels");
    assert!(err < 0.5, "RMSE {err}");
    // Opacity only at low or only at high gradient magnitude: different images.
    renderer
        .set_tf2d(&table(&|j| if j == 0 { 1.0 } else { 0.0 }))
        .unwrap();
    let low = renderer.render(&params(Technique::Tf2d, 0.5)).unwrap();
    renderer
        .set_tf2d(&table(&|j| if j + 1 == rows { 1.0 } else { 0.0 }))
        .unwrap();
    let high = renderer.render(&params(Technique::Tf2d, 0.5)).unwrap();
    let (n_low, n_high) = (non_background_pixels(&low), non_background_pixels(&high));
    eprintln!("low-gradient TF: {n_low} px, high-gradient TF: {n_high} px");
    assert!(n_low > 100 && n_high > 100, "{n_low} / {n_high}");
    assert!(rmse(&low, &high) > 1.0);
}

#[test]
fn the_2d_tf_gradient_axis_is_in_data_units_per_world_unit() {
    let Some(gpu) = test_gpu("the_2d_tf_gradient_axis_is_in_data_units_per_world_unit") else {
        return;
    };
    // f = x index with spacing 0.5 along x: |∇f| = 2 data units per world unit everywhere
    // (f32, so the r32float path; 1 along x would mean the spacing was ignored, 0.5 inverted).
    let dims = [16, 12, 8];
    let data: Vec<f32> = (0..dims[0] * dims[1] * dims[2])
        .map(|i| (i % dims[0]) as f32)
        .collect();
    let volume = Volume::new("ramp", dims, [0.5, 1.0, 1.0], VoxelData::F32(data)).unwrap();
    for gradient_texture in [false, true] {
        let options = RendererOptions {
            gradient_texture,
            ..RendererOptions::default()
        };
        let mut renderer =
            Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
        assert_eq!(renderer.has_gradient_texture(), gradient_texture);
        gradient_axis_check(&mut renderer, gradient_texture);
    }
}

fn gradient_axis_check(renderer: &mut Renderer, gradient_texture: bool) {
    // Eight rows over [0, 8]: row centres 0.5, 1.5, …, 7.5.
    let table = |rows: &[usize]| Table2d {
        domain: Domain2d {
            value: [0.0, 15.0],
            gradient: [0.0, 8.0],
        },
        width: 2,
        height: 8,
        depth: 1,
        third_range: [0.0, 1.0],
        axis: voltf_core::tf::two_d::Axis::GradientMagnitude,
        third: None,
        rgba: (0..8)
            .flat_map(|j| {
                let a = if rows.contains(&j) { 0.3 } else { 0.0 };
                [[1.0, 0.5, 0.2, a]; 2]
            })
            .collect(),
    };
    // Ray marching stays off the x faces, where central differences are one-sided.
    let p = RenderParams {
        camera: voltf_render::OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            zoom: 1.0,
            pan: [0.0; 2],
        },
        ..params(Technique::Tf2d, 0.25)
    };
    let mut render = |rows: &[usize]| {
        renderer.set_tf2d(&table(rows)).unwrap();
        renderer.render(&p).unwrap()
    };
    let all = render(&[0, 1, 2, 3, 4, 5, 6, 7]);
    // |∇| = 2 lies between the centres of rows 1 and 2: both opaque gives the full image.
    let at_two = render(&[1, 2]);
    let elsewhere = render(&[0, 3, 4, 5, 6, 7]);
    // The box (8 × 12 world units) covers about columns 17..47 and rows 10..54; within one
    // voxel of its faces the clamped central differences are smaller, so compare the middle.
    let middle = |image: &Image| Image {
        size: [16, 32],
        rgba8: (16..48)
            .flat_map(|y| (24..40).flat_map(move |x| image.pixel(x, y)))
            .collect(),
    };
    let (all, at_two, elsewhere) = (middle(&all), middle(&at_two), middle(&elsewhere));
    let (err_two, content_else) = (rmse(&all, &at_two), non_background_pixels(&elsewhere));
    eprintln!(
        "gradient texture {gradient_texture}: middle 16×32 px: |∇| = 2 rows vs all rows: RMSE \
         {err_two:.3}; other rows show {content_else} px"
    );
    assert_eq!(non_background_pixels(&all), 16 * 32);
    assert!(err_two < 1.0, "RMSE {err_two}");
    assert_eq!(content_else, 0);
}

#[test]
fn a_missing_or_mismatched_table_is_an_error() {
    let Some(gpu) = test_gpu("a_missing_or_mismatched_table_is_an_error") else {
        return;
    };
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    assert!(renderer.render(&params(Technique::Post, 1.0)).is_err());
    assert!(
        renderer
            .render(&params(Technique::Preintegrated, 1.0))
            .is_err()
    );
    let lut = ramp_lut();
    set_table(&mut renderer, &lut, 1.0);
    let err = renderer
        .render(&params(Technique::Preintegrated, 0.5))
        .unwrap_err();
    assert!(err.to_string().contains("recompute"), "{err}");
    assert!(
        renderer
            .render(&params(Technique::Preintegrated, 1.0))
            .is_ok()
    );
    let other_unit = RenderParams {
        opacity_unit_distance: 2.0,
        ..params(Technique::Preintegrated, 1.0)
    };
    assert!(renderer.render(&other_unit).is_err());
}

#[test]
fn preintegration_at_one_voxel_is_closer_to_the_fine_reference() {
    let Some(gpu) = test_gpu("preintegration_at_one_voxel_is_closer_to_the_fine_reference") else {
        return;
    };
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let lut = thin_peak_lut();
    renderer.set_tf_lut(&lut).unwrap();
    let step = step_one_voxel(&volume);
    set_table(&mut renderer, &lut, step);

    let reference = renderer
        .render(&params(Technique::Post, step / 16.0))
        .unwrap();
    let post = renderer.render(&params(Technique::Post, step)).unwrap();
    let preint = renderer
        .render(&params(Technique::Preintegrated, step))
        .unwrap();
    renderer.set_preclassified(&volume, &lut).unwrap();
    let pre = renderer.render(&params(Technique::Pre, step)).unwrap();
    let pre_err = rmse(&pre, &reference);
    let content = non_background_pixels(&reference);
    let post_err = rmse(&post, &reference);
    let preint_err = rmse(&preint, &reference);
    let ratio = post_err / preint_err.max(1e-9);
    eprintln!(
        "thin peak, 64×64: reference shows {content} px; RMSE vs post@1/16 voxel (8-bit levels): \
         pre@1 voxel {pre_err:.3}, post@1 voxel {post_err:.3}, preintegrated@1 voxel \
         {preint_err:.3}, post/preintegrated {ratio:.2}"
    );
    assert!(content > 200, "the reference shows only {content} pixels");
    // Pre-classification cannot show a peak between voxel values better than pre-integration.
    assert!(
        pre_err > preint_err,
        "pre {pre_err}, preintegrated {preint_err}"
    );
    assert!(
        ratio >= RATIO_MARGIN,
        "pre-integration should be at least {RATIO_MARGIN}× closer: post {post_err}, \
         preintegrated {preint_err}"
    );
}

/// The asserted margin: lavapipe measured 4.98 (post 20.47, pre-integrated 4.11 levels RMSE);
/// the issue asks for at least 2×, and 2.5 leaves room for other adapters' rounding.
const RATIO_MARGIN: f64 = 2.5;

/// A 32³ f32 cone around the box centre: f = 10 − r (voxels), so the iso-surface f = 0 is a
/// sphere of radius 10 world units centred at the origin of world space.
fn sphere_field() -> Volume {
    let n = 32;
    let data: Vec<f32> = (0..n * n * n)
        .map(|i| {
            let c = |k: usize| k as f64 + 0.5 - n as f64 / 2.0;
            let (x, y, z) = (c(i % n), c((i / n) % n), c(i / (n * n)));
            (10.0 - (x * x + y * y + z * z).sqrt()) as f32
        })
        .collect();
    Volume::new("sphere", [n; 3], [1.0; 3], VoxelData::F32(data)).unwrap()
}

/// The camera on +z looking at the origin, no tilt.
fn front_camera() -> voltf_render::OrbitCamera {
    voltf_render::OrbitCamera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        zoom: 1.0,
        pan: [0.0; 2],
    }
}

/// The world-space ray (origin, unit direction) through pixel (x, y) of a `size` image, as the
/// shader unprojects it.
fn pixel_ray(
    camera: &voltf_render::OrbitCamera,
    extent: [f64; 3],
    size: [u32; 2],
    x: u32,
    y: u32,
) -> (voltf_render::glam::DVec3, voltf_render::glam::DVec3) {
    let f = camera.matrices(
        extent,
        &voltf_render::Placement::default(),
        f64::from(size[0]) / f64::from(size[1]),
        voltf_render::Projection::Perspective,
    );
    let world_from_clip = (f.clip_from_view * f.view_from_world).inverse();
    let ndc_x = (f64::from(x) + 0.5) / f64::from(size[0]) * 2.0 - 1.0;
    let ndc_y = 1.0 - (f64::from(y) + 0.5) / f64::from(size[1]) * 2.0;
    let near = world_from_clip.project_point3(voltf_render::glam::DVec3::new(ndc_x, ndc_y, 0.0));
    let far = world_from_clip.project_point3(voltf_render::glam::DVec3::new(ndc_x, ndc_y, 1.0));
    (near, (far - near).normalize())
}

#[test]
fn shaded_iso_surfaces_match_an_analytic_sphere_under_either_light() {
    let Some(gpu) = test_gpu("shaded_iso_surfaces_match_an_analytic_sphere_under_either_light")
    else {
        return;
    };
    let volume = sphere_field();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let range = volume.range();
    let transparent = Lut1d {
        range,
        rgba: vec![[0.0; 4]; 256],
    };
    let grey = 0.8;
    let iso = [voltf_core::tf::IsoSurface {
        value: 0.0,
        front: [grey, grey, grey, 1.0],
        back: [grey, grey, grey, 1.0],
        enabled: true,
    }];
    let step = 0.5;
    let table = preintegrate(&transparent, &iso, &PreintParams::new(512, range, step)).unwrap();
    renderer.set_preint_table(&table).unwrap();
    let lighting = voltf_render::BlinnPhong {
        ambient: 0.2,
        diffuse: 0.7,
        specular: 0.0,
        shininess: 1.0,
    };
    let size = [64, 64];
    let camera = voltf_render::OrbitCamera {
        zoom: 1.8,
        pan: [0.0; 2],
        ..front_camera()
    };
    let extent = [32.0; 3];
    // The light travels along +x: it comes from the viewer's left.
    let from_left = voltf_render::Light::Fixed {
        direction: [1.0, 0.0, 0.0],
    };
    let mut mean_with_iso = f64::INFINITY;
    for (light, iso_values) in [
        (voltf_render::Light::Headlight, vec![0.0]),
        (from_left, vec![0.0]),
        (from_left, vec![]),
    ] {
        renderer.set_iso_values(&iso_values).unwrap();
        let image = renderer
            .render(&RenderParams {
                size,
                camera,
                shading: true,
                lighting,
                light,
                background: [0.0; 3],
                ..params(Technique::Iso, step)
            })
            .unwrap();
        // The analytic sphere of radius 10, lit the same way.
        let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
        let (mut left, mut right) = (0.0, 0.0);
        for y in 0..size[1] {
            for x in 0..size[0] {
                let (o, d) = pixel_ray(&camera, extent, size, x, y);
                let b = o.dot(d);
                let disc = b * b - (o.length_squared() - 100.0);
                if disc <= 0.0 {
                    continue;
                }
                let hit = o + d * (-b - disc.sqrt());
                let n = hit / 10.0;
                let v = -d;
                // Away from the silhouette, where a pixel straddles the edge.
                if n.dot(v) < 0.4 {
                    continue;
                }
                let l = match light {
                    voltf_render::Light::Headlight => v,
                    voltf_render::Light::Fixed { direction } => {
                        -voltf_render::glam::DVec3::from_array(direction).normalize()
                    }
                };
                let lit = grey * (0.2 + 0.7 * n.dot(l).max(0.0));
                let got = f64::from(image.pixel(x, y)[0]);
                let err = (got - 255.0 * lit).abs();
                sum += err;
                worst = worst.max(err);
                count += 1;
                if x < size[0] / 2 {
                    left += got;
                } else {
                    right += got;
                }
            }
        }
        let mean = sum / f64::from(count);
        eprintln!(
            "{light:?}, iso values {iso_values:?}: {count} px, |rendered − analytic| mean \
             {mean:.2}, max {worst:.1} levels; left/right brightness {:.2}",
            left / right
        );
        assert!(count > 800, "{count} px");
        if light == from_left {
            assert!(left > 1.5 * right, "lit from the left: {left} vs {right}");
        }
        if iso_values.is_empty() {
            // Without the iso values, segments ending within one table entry of the surface
            // blend crossing and non-crossing entries: the surface lets some of the back
            // surface (lit differently by the side light) through.
            assert!(mean > 1.5 * mean_with_iso, "{mean} vs {mean_with_iso}");
        } else {
            assert!(mean < 1.0 && worst < 6.0, "mean {mean}, max {worst}");
            mean_with_iso = mean;
        }
    }
}

#[test]
fn a_clip_box_removes_what_lies_outside_it() {
    let Some(gpu) = test_gpu("a_clip_box_removes_what_lies_outside_it") else {
        return;
    };
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&ramp_lut()).unwrap();
    let base = RenderParams {
        camera: front_camera(),
        ..params(Technique::Post, 0.5)
    };
    let full = renderer.render(&base).unwrap();
    let whole = renderer
        .render(&RenderParams {
            clip: voltf_render::ClipBox {
                min: [-1.0; 3],
                max: [2.0; 3],
            },
            ..base
        })
        .unwrap();
    assert!(
        full == whole,
        "a clip box around the volume changed the frame"
    );
    // Keep x ≥ ½: the camera sits on the plane x = ½, so rays through the right half of the
    // image stay at x > ½ and see exactly what they saw before; the left half sees nothing.
    let right = renderer
        .render(&RenderParams {
            clip: voltf_render::ClipBox {
                min: [0.5, 0.0, 0.0],
                max: [1.0; 3],
            },
            ..base
        })
        .unwrap();
    let half = |image: &Image, columns: std::ops::Range<u32>| Image {
        size: [columns.len() as u32, 64],
        rgba8: (0..64)
            .flat_map(|y| columns.clone().flat_map(move |x| image.pixel(x, y)))
            .collect(),
    };
    let left_content = non_background_pixels(&half(&right, 0..32));
    let err = rmse(&half(&right, 32..64), &half(&full, 32..64));
    eprintln!("clip x ≥ ½: left half {left_content} px; right half vs unclipped RMSE {err:.3}");
    assert_eq!(left_content, 0);
    assert!(non_background_pixels(&half(&full, 32..64)) > 200);
    assert!(err < 0.5, "RMSE {err}");
    // An empty box is an error, not a blank frame.
    let empty = RenderParams {
        clip: voltf_render::ClipBox {
            min: [0.6, 0.0, 0.0],
            max: [0.4, 1.0, 1.0],
        },
        ..base
    };
    assert!(renderer.render(&empty).is_err());
}

/// A plane on a box face clips exactly as the box does: keeping x ≥ ½ by the plane through
/// (½, ½, ½) with normal +x gives the frame of the clip box x ∈ [½, 1], bit for bit; the
/// flipped plane (any normal length) keeps the other half; a disabled plane changes nothing; a
/// plane that keeps nothing gives the background; a zero normal is an error.
#[test]
fn clip_planes_keep_the_side_their_normal_points_to() {
    let Some(gpu) = test_gpu("clip_planes_keep_the_side_their_normal_points_to") else {
        return;
    };
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&ramp_lut()).unwrap();
    let base = RenderParams {
        camera: front_camera(),
        ..params(Technique::Post, 0.5)
    };
    let plane = |point: [f64; 3], normal: [f64; 3]| {
        let mut planes = [voltf_render::ClipPlane::default(); voltf_render::MAX_CLIP_PLANES];
        planes[2] = voltf_render::ClipPlane {
            point,
            normal,
            enabled: true,
        };
        planes
    };
    let boxed = |min: [f64; 3], max: [f64; 3]| RenderParams {
        clip: voltf_render::ClipBox { min, max },
        ..base
    };
    let planed = |planes| RenderParams {
        clip_planes: planes,
        ..base
    };
    let by_box_right = renderer.render(&boxed([0.5, 0.0, 0.0], [1.0; 3])).unwrap();
    let by_box_left = renderer.render(&boxed([0.0; 3], [0.5, 1.0, 1.0])).unwrap();
    let right = renderer
        .render(&planed(plane([0.5; 3], [1.0, 0.0, 0.0])))
        .unwrap();
    assert!(
        right == by_box_right,
        "the plane x ≥ ½ differs from the box"
    );
    let left = renderer
        .render(&planed(plane([0.5; 3], [-2.0, 0.0, 0.0])))
        .unwrap();
    assert!(left == by_box_left, "the plane x ≤ ½ differs from the box");
    // Disabled planes change nothing.
    let mut disabled = plane([0.5; 3], [1.0, 0.0, 0.0]);
    disabled[2].enabled = false;
    let unclipped = renderer.render(&base).unwrap();
    assert!(renderer.render(&planed(disabled)).unwrap() == unclipped);
    // Everything on the far side of a plane outside the volume: nothing is left.
    let none = renderer
        .render(&planed(plane([2.0, 0.5, 0.5], [1.0, 0.0, 0.0])))
        .unwrap();
    assert_eq!(non_background_pixels(&none), 0);
    assert!(non_background_pixels(&right) > 200);
    // A zero normal is an error, not a frame.
    assert!(renderer.render(&planed(plane([0.5; 3], [0.0; 3]))).is_err());
}

#[test]
fn the_outline_draws_front_edges_over_and_back_edges_behind_the_volume() {
    let Some(gpu) = test_gpu("the_outline_draws_front_edges_over_and_back_edges_behind_the_volume")
    else {
        return;
    };
    // A constant volume: with an opaque TF it is an opaque cube.
    let volume = Volume::new("cube", [16; 3], [2.0; 3], VoxelData::F32(vec![1.0; 4096])).unwrap();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let flat = |a: f32| Lut1d {
        range: [0.0, 2.0],
        rgba: vec![[0.2, 0.2, 0.9, a]; 4],
    };
    let outline = [1.0, 1.0, 0.0];
    let base = RenderParams {
        camera: front_camera(),
        background: [0.0; 3],
        ..params(Technique::Post, 0.5)
    };
    let mut frame = |a: f32, outline: Option<[f32; 3]>| {
        renderer.set_tf_lut(&flat(a)).unwrap();
        renderer.render(&RenderParams { outline, ..base }).unwrap()
    };
    let bare_empty = frame(0.0, None);
    let lines_empty = frame(0.0, Some(outline));
    let bare_opaque = frame(1.0, None);
    let lines_opaque = frame(1.0, Some(outline));
    let bare_thin = frame(0.02, None);
    let lines_thin = frame(0.02, Some(outline));
    // Along the middle row the box's vertical edges cross: the outer pair belong to the front
    // face, the inner pair to the back face (perspective makes the far face smaller).
    let y = 32;
    let lit: Vec<u32> = (0..64)
        .filter(|&x| lines_empty.pixel(x, y)[0] > 100 && bare_empty.pixel(x, y)[0] < 10)
        .collect();
    let mut runs: Vec<Vec<u32>> = Vec::new();
    for &x in &lit {
        match runs.last_mut() {
            Some(run) if run.last() == Some(&(x - 1)) => run.push(x),
            _ => runs.push(vec![x]),
        }
    }
    eprintln!("outline runs on row {y} of the empty box: {runs:?}");
    assert_eq!(runs.len(), 4, "{runs:?}");
    let (front, back): (Vec<u32>, Vec<u32>) = (
        [runs[0].clone(), runs[3].clone()].concat(),
        [runs[1].clone(), runs[2].clone()].concat(),
    );
    let red = |image: &Image, xs: &[u32]| {
        xs.iter()
            .map(|&x| f64::from(image.pixel(x, y)[0]))
            .sum::<f64>()
            / xs.len() as f64
    };
    // Opaque material hides the back edges and not the front ones.
    for &x in &back {
        assert_eq!(lines_opaque.pixel(x, y), bare_opaque.pixel(x, y), "x {x}");
    }
    assert!(red(&lines_opaque, &front) > 100.0 + red(&bare_opaque, &front));
    // Thin material dims them: between hidden and fully shown.
    let (thin, empty) = (
        red(&lines_thin, &back) - red(&bare_thin, &back),
        red(&lines_empty, &back),
    );
    eprintln!("back edges: red {empty:.1} through nothing, {thin:.1} more through thin material");
    assert!(thin > 5.0 && thin < 0.9 * empty, "{thin} vs {empty}");
}

#[test]
fn a_rescaled_table_is_exact_for_constant_segments_and_reported() {
    let Some(gpu) = test_gpu("a_rescaled_table_is_exact_for_constant_segments_and_reported") else {
        return;
    };
    let table_for = |lut: &Lut1d, step: f64| {
        preintegrate(
            lut,
            &[],
            &PreintParams {
                opacity_unit_distance: 1.0,
                ..PreintParams::new(256, lut.range, step)
            },
        )
        .unwrap()
    };
    // On the table: α′ = 1 − (1 − α)^(d′/d), C′ = C·α′/α, against the table computed at d′.
    for (name, lut) in [("ramp", ramp_lut()), ("thin peak", thin_peak_lut())] {
        for (d, d2) in [(1.0, 0.5), (1.0, 2.0)] {
            let (coarse, fine) = (table_for(&lut, d), table_for(&lut, d2));
            let r = d2 / d;
            let rescale = |e: [f32; 4]| {
                let a = f64::from(e[3]).clamp(0.0, 1.0);
                let a2 = 1.0 - (1.0 - a).powf(r);
                let k = if a > 0.0 { a2 / a } else { r };
                [
                    f64::from(e[0]) * k,
                    f64::from(e[1]) * k,
                    f64::from(e[2]) * k,
                    a2,
                ]
            };
            let (mut diag, mut off, mut off_sq, mut off_n) = (0.0f64, 0.0f64, 0.0, 0);
            let mut off_alpha = 0.0f64;
            for j in 0..coarse.size {
                for i in 0..coarse.size {
                    let got = rescale(coarse.at(i, j));
                    let want = fine.at(i, j);
                    off_alpha = off_alpha.max((got[3] - f64::from(want[3])).abs());
                    let err = (0..4)
                        .map(|c| (got[c] - f64::from(want[c])).abs())
                        .fold(0.0, f64::max);
                    if i == j {
                        diag = diag.max(err);
                    } else {
                        off = off.max(err);
                        off_sq += err * err;
                        off_n += 1;
                    }
                }
            }
            let off_rms = (off_sq / f64::from(off_n)).sqrt();
            eprintln!(
                "{name} table rescaled d {d} → {d2} vs computed at {d2}: diagonal max \
                 {diag:.2e}; off-diagonal max {off:.2e}, RMS {off_rms:.2e} (α alone: max \
                 {off_alpha:.2e})"
            );
            assert!(diag < 1e-4, "diagonal error {diag}");
            assert!(
                off > 10.0 * diag,
                "the rescale should be approximate off the diagonal"
            );
        }
    }
    let lut = ramp_lut();
    let table_at = |step: f64| table_for(&lut, step);
    let (d, d2) = (1.0, 0.5);
    let r = d2 / d;
    let (coarse, fine) = (table_at(d), table_at(d2));

    // In the renderer: refused unless allowed, then reported; on a constant volume every
    // segment is on the diagonal, so the rescaled frame is the exactly computed one.
    let constant = Volume::new("c", [16; 3], [1.0; 3], VoxelData::U8(vec![100; 4096])).unwrap();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &constant).unwrap();
    renderer.set_preint_table(&coarse).unwrap();
    let frame = params(Technique::Preintegrated, d2);
    let err = renderer.render(&frame).unwrap_err();
    assert!(
        matches!(err, voltf_render::RenderError::StepMismatch { .. }),
        "{err}"
    );
    let allowed = RenderParams {
        allow_table_rescale: true,
        ..frame
    };
    let rescaled = renderer.render(&allowed).unwrap();
    assert_eq!(renderer.last_frame().table_rescale, Some(r));
    renderer.set_preint_table(&fine).unwrap();
    let exact = renderer.render(&allowed).unwrap();
    assert_eq!(renderer.last_frame().table_rescale, None);
    let err_constant = rmse(&rescaled, &exact);
    assert!(non_background_pixels(&exact) > 500);
    // On the hydrogen orbital, with segments off the diagonal: the approximation's size.
    let volume = hydrogen();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let step = step_one_voxel(&volume);
    renderer.set_preint_table(&table_at(step)).unwrap();
    let frame = RenderParams {
        allow_table_rescale: true,
        ..params(Technique::Preintegrated, 0.5 * step)
    };
    let rescaled = renderer.render(&frame).unwrap();
    renderer.set_preint_table(&table_at(0.5 * step)).unwrap();
    let exact = renderer.render(&frame).unwrap();
    let err_hydrogen = rmse(&rescaled, &exact);
    eprintln!(
        "rescaled frame vs exact table: constant volume RMSE {err_constant:.3}, hydrogen (ramp TF, \
         1 → ½ voxel) RMSE {err_hydrogen:.3} levels"
    );
    assert!(err_constant < 0.5, "RMSE {err_constant}");
    assert!(err_hydrogen > err_constant);
}

/// A linear ramp along x (value = 8 · x index) as u8 and as f32: the same field through
/// `r8unorm` (the B-spline's fetches use the linear sampler) and `r32float` (textureLoads).
fn ramp_volumes() -> [Volume; 2] {
    let dims = [24, 16, 16];
    let values: Vec<u32> = (0..dims[0] * dims[1] * dims[2])
        .map(|i| 8 * (i % dims[0]) as u32)
        .collect();
    let u8s = values.iter().map(|&v| v as u8).collect();
    let f32s = values.iter().map(|&v| v as f32).collect();
    [
        Volume::new("ramp u8", dims, [1.0; 3], VoxelData::U8(u8s)).unwrap(),
        Volume::new("ramp f32", dims, [1.0; 3], VoxelData::F32(f32s)).unwrap(),
    ]
}

#[test]
fn the_tricubic_b_spline_reproduces_a_linear_ramp() {
    let Some(gpu) = test_gpu("the_tricubic_b_spline_reproduces_a_linear_ramp") else {
        return;
    };
    // Colour follows the value, opacity constant: the image is a weighted mean of the values
    // along each ray, which a filter that reproduces linear functions leaves unchanged.
    let lut = lut(|_| 0.05, |x| [x / 255.0, 1.0 - x / 255.0, 0.5]);
    let base = RenderParams {
        camera: front_camera(),
        ..params(Technique::Post, 0.5)
    };
    let mut images = Vec::new();
    for volume in ramp_volumes() {
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
        renderer.set_tf_lut(&lut).unwrap();
        let linear = renderer.render(&base).unwrap();
        let cubic = renderer
            .render(&RenderParams {
                filter: Filter::TricubicBspline,
                ..base
            })
            .unwrap();
        assert_eq!(
            renderer.tricubic_uses_sampler(),
            renderer
                .volume_texture()
                .is_filterable(gpu.device.features())
        );
        // Away from the x faces, where both filters clamp (the B-spline one voxel further in).
        let middle = |image: &Image| Image {
            size: [16, 32],
            rgba8: (16..48)
                .flat_map(|y| (24..40).flat_map(move |x| image.pixel(x, y)))
                .collect(),
        };
        let err = rmse(&middle(&linear), &middle(&cubic));
        eprintln!(
            "{}: tricubic vs trilinear on a ramp, middle 16×32 px: RMSE {err:.3} levels",
            volume.name()
        );
        assert!(non_background_pixels(&middle(&cubic)) == 16 * 32);
        assert!(err < 1.0, "RMSE {err}");
        images.push(cubic);
    }
    // The sampler's fetches and the shader's own trilinear give the same B-spline.
    let err = rmse(&images[0], &images[1]);
    eprintln!("tricubic through the sampler vs through textureLoad: RMSE {err:.3} levels");
    assert!(err < 2.0, "RMSE {err}");
}

#[test]
fn the_tricubic_b_spline_on_marschner_lobb() {
    let Some(gpu) = test_gpu("the_tricubic_b_spline_on_marschner_lobb") else {
        return;
    };
    // The classic 41³ sampling, and the analytic signal on a 3× finer grid with the same
    // geometry (coarse voxel centre i at signal coordinate −1 + 2i/40).
    let n = 41;
    let coarse = voltf_core::io::load(
        &format!("sample:marschner-lobb?size={n}"),
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap();
    let k = 3;
    let fine_n = n * k;
    let coordinate = |i: usize| {
        let coarse_index = (i as f64 + 0.5) / k as f64 - 0.5;
        -1.0 + 2.0 * coarse_index / (n - 1) as f64
    };
    let fine_data: Vec<f32> = (0..fine_n * fine_n * fine_n)
        .map(|i| {
            let (x, y, z) = (i % fine_n, (i / fine_n) % fine_n, i / (fine_n * fine_n));
            voltf_core::sample::marschner_lobb::signal(coordinate(x), coordinate(y), coordinate(z))
                as f32
        })
        .collect();
    let spacing = 1.0 / k as f64;
    let fine = Volume::new(
        "ml fine",
        [fine_n; 3],
        [spacing; 3],
        VoxelData::F32(fine_data),
    )
    .unwrap();
    let iso = [voltf_core::tf::IsoSurface {
        value: 0.5,
        front: [0.9, 0.9, 0.9, 1.0],
        back: [0.9, 0.6, 0.4, 1.0],
        enabled: true,
    }];
    let range = [0.0, 1.0];
    let transparent = Lut1d {
        range,
        rgba: vec![[0.0; 4]; 256],
    };
    let step = 0.5;
    let frame = RenderParams {
        shading: true,
        camera: voltf_render::OrbitCamera {
            azimuth_deg: 20.0,
            elevation_deg: 35.0,
            zoom: 1.2,
            pan: [0.0; 2],
        },
        ..params(Technique::Iso, step)
    };
    let render = |volume: &Volume, filter| {
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, volume).unwrap();
        let table = preintegrate(&transparent, &iso, &PreintParams::new(256, range, step)).unwrap();
        renderer.set_preint_table(&table).unwrap();
        renderer.set_iso_values(&[0.5]).unwrap();
        renderer.render(&RenderParams { filter, ..frame }).unwrap()
    };
    let reference = render(&fine, Filter::Trilinear);
    let linear = render(&coarse, Filter::Trilinear);
    let cubic = render(&coarse, Filter::TricubicBspline);
    // Roughness: the mean absolute Laplacian of the red channel over pixels showing the surface.
    let roughness = |image: &Image| {
        let [w, h] = image.size;
        let r = |x: u32, y: u32| f64::from(image.pixel(x, y)[0]);
        let (mut sum, mut count) = (0.0, 0);
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let around = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)];
                if around
                    .iter()
                    .chain(&[(x, y)])
                    .all(|&(a, b)| image.pixel(a, b) != BACKGROUND_RGBA8)
                {
                    let lap = around.iter().map(|&(a, b)| r(a, b)).sum::<f64>() - 4.0 * r(x, y);
                    sum += lap.abs();
                    count += 1;
                }
            }
        }
        sum / f64::from(count.max(1))
    };
    let (err_linear, err_cubic) = (rmse(&linear, &reference), rmse(&cubic, &reference));
    let (rough_ref, rough_linear, rough_cubic) =
        (roughness(&reference), roughness(&linear), roughness(&cubic));
    eprintln!(
        "Marschner–Lobb 41³, iso 0.5 shaded, 64×64: RMSE vs the analytic signal (3× finer): \
         trilinear {err_linear:.2}, tricubic B-spline {err_cubic:.2} levels; roughness (mean \
         |Laplacian|): reference {rough_ref:.2}, trilinear {rough_linear:.2}, tricubic \
         {rough_cubic:.2}"
    );
    // Smoother, not closer: the B-spline approximates (it damps the ripples near Nyquist), so
    // its error against the signal is not lower; only the roughness is asserted.
    assert!(rough_cubic < rough_linear);
    assert!(rmse(&linear, &cubic) > 1.0, "the filter changed nothing");
}

#[test]
fn a_translucent_iso_surface_is_composited_once_per_crossing() {
    let Some(gpu) = test_gpu("a_translucent_iso_surface_is_composited_once_per_crossing") else {
        return;
    };
    // Every central ray enters the sphere (front: blue, α ½) and leaves it (back: red, α ½)
    // through an otherwise transparent volume: blue ½ · 255, red ½ · ½ · 255, whatever the step.
    let volume = sphere_field();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let range = volume.range();
    let transparent = Lut1d {
        range,
        rgba: vec![[0.0; 4]; 256],
    };
    let iso = [voltf_core::tf::IsoSurface {
        value: 0.0,
        front: [0.0, 0.0, 1.0, 0.5],
        back: [1.0, 0.0, 0.0, 0.5],
        enabled: true,
    }];
    let want = [0.25 * 255.0, 0.0, 0.5 * 255.0];
    for (step, iso_values) in [(1.0, vec![0.0]), (0.25, vec![0.0]), (0.25, vec![])] {
        let table = preintegrate(&transparent, &iso, &PreintParams::new(256, range, step)).unwrap();
        renderer.set_preint_table(&table).unwrap();
        renderer.set_iso_values(&iso_values).unwrap();
        let image = renderer
            .render(&RenderParams {
                camera: voltf_render::OrbitCamera {
                    zoom: 1.8,
                    pan: [0.0; 2],
                    ..front_camera()
                },
                background: [0.0; 3],
                ..params(Technique::Iso, step)
            })
            .unwrap();
        let worst = (24..40)
            .flat_map(|y| (24..40).map(move |x| (x, y)))
            .map(|(x, y)| {
                let p = image.pixel(x, y);
                (0..3)
                    .map(|c| (f64::from(p[c]) - want[c]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        eprintln!(
            "translucent iso, step {step}, iso values {iso_values:?}: largest deviation \
             {worst:.1} levels over the central 16×16 px"
        );
        if iso_values.is_empty() {
            // Without the values the bilinear lookup blends crossing and non-crossing entries.
            assert!(worst > 4.0, "{worst}");
        } else {
            assert!(worst <= 1.0, "{worst}");
        }
    }
}

#[test]
fn the_gradient_texture_matches_central_differences() {
    let Some(gpu) = test_gpu("the_gradient_texture_matches_central_differences") else {
        return;
    };
    // Both estimate the same gradient: trilinear between voxel central differences against
    // central differences of the trilinear field, so close but not equal.
    let volume = hydrogen();
    let lut = ramp_lut();
    let step = 0.5;
    let gmax = voltf_core::gradient::max_gradient_magnitude(&volume, &Progress::new()).unwrap();
    let rows = 32;
    let tf2d = Table2d {
        domain: Domain2d {
            value: lut.range,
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
                    [1.0, i as f32 / 64.0, g, 0.8 * g]
                })
            })
            .collect(),
    };
    let frames = |gradient_texture| {
        let options = RendererOptions {
            gradient_texture,
            ..RendererOptions::default()
        };
        let mut renderer =
            Renderer::with_options(&gpu.device, &gpu.queue, &volume, &options).unwrap();
        renderer.set_tf_lut(&lut).unwrap();
        renderer.set_tf2d(&tf2d).unwrap();
        [
            renderer
                .render(&RenderParams {
                    shading: true,
                    ..params(Technique::Post, step)
                })
                .unwrap(),
            renderer.render(&params(Technique::Tf2d, step)).unwrap(),
        ]
    };
    let [post_cd, tf2d_cd] = frames(false);
    let [post_tex, tf2d_tex] = frames(true);
    let (err_post, err_tf2d) = (rmse(&post_cd, &post_tex), rmse(&tf2d_cd, &tf2d_tex));
    let content = non_background_pixels(&tf2d_tex);
    eprintln!(
        "gradient texture vs central differences: shaded post RMSE {err_post:.2}, 2D TF RMSE \
         {err_tf2d:.2} levels ({content} px)"
    );
    assert!(content > 500);
    assert!(err_post < 4.0 && err_tf2d < 4.0, "{err_post} / {err_tf2d}");
    assert!(post_cd != post_tex, "the gradient source changed nothing");
}
