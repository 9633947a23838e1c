//! A frame drawn in bands of rows, each its own submission (`Renderer::encode_rows`, what the
//! workbench does while a still view refines), equals the frame drawn whole, pixel for pixel:
//! with jitter, shading and shadows on (a light grid built by the first band and read by the
//! rest), in bands that do not divide the height; and a band's frame does not replace the one
//! shown before its last band is in.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use voltf_core::tf::Lut1d;
use voltf_core::{Volume, VoxelData};
use voltf_render::{Light, OrbitCamera, RenderParams, Renderer, Shadows, Technique};
use voltf_tests::gpu::test_gpu;

const N: usize = 32;

/// A ball of rising values with a dense core.
fn ball() -> Volume {
    let c = N as f32 / 2.0;
    let mut data = Vec::with_capacity(N * N * N);
    for z in 0..N {
        for y in 0..N {
            for x in 0..N {
                let d = ((x as f32 + 0.5 - c).powi(2)
                    + (y as f32 + 0.5 - c).powi(2)
                    + (z as f32 + 0.5 - c).powi(2))
                .sqrt();
                data.push((14.0 - d).clamp(0.0, 14.0));
            }
        }
    }
    Volume::new("ball", [N; 3], [1.0; 3], VoxelData::F32(data)).unwrap()
}

fn lut() -> Lut1d {
    let range = [0.0, 14.0];
    let n = 256;
    let rgba = (0..n)
        .map(|k| {
            let t = (Lut1d::texel_center(range, n, k) / 14.0) as f32;
            [t, 1.0 - t, 0.5, (t * t * 0.6).min(1.0)]
        })
        .collect();
    Lut1d { range, rgba }
}

#[test]
fn a_frame_in_bands_equals_the_frame_drawn_whole() {
    let Some(gpu) = test_gpu("a_frame_in_bands_equals_the_frame_drawn_whole") else {
        return;
    };
    let volume = ball();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&lut()).unwrap();
    let params = RenderParams {
        size: [72, 61],
        technique: Technique::Post,
        camera: OrbitCamera {
            azimuth_deg: 25.0,
            elevation_deg: 10.0,
            zoom: 1.4,
            ..OrbitCamera::default()
        },
        jitter: true,
        shading: true,
        light: Light::Fixed {
            direction: [0.4, -1.0, 0.3],
        },
        shadows: Some(Shadows {
            strength: 1.0,
            softness: 0.0,
        }),
        ..RenderParams::default()
    };
    let whole = renderer.render(&params).unwrap();
    assert!(
        whole.rgba8.chunks(4).any(|p| p[0] > 40),
        "the reference frame shows nothing"
    );
    for rows in [1, 7, 60, 61] {
        let banded = renderer.render_in_bands(&params, rows).unwrap();
        let differing = whole
            .rgba8
            .iter()
            .zip(&banded.rgba8)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "bands of {rows} rows: {differing} bytes differ"
        );
    }

    // Until the last band is in, `encode` still shows the previous frame (here: the frame
    // from another azimuth, drawn whole first), not a half-drawn one.
    let other = RenderParams {
        camera: OrbitCamera {
            azimuth_deg: 115.0,
            ..params.camera
        },
        ..params
    };
    let before = renderer.render(&other).unwrap();
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let finished = renderer
        .encode_rows(&mut encoder, &params, [0, 30], false)
        .unwrap()
        .is_some();
    assert!(!finished, "a band of 30 of 61 rows finished the frame");
    gpu.queue.submit([encoder.finish()]);
    assert_eq!(
        renderer.read_frame().unwrap().rgba8,
        before.rgba8,
        "half a frame replaced the one shown"
    );
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    assert!(
        renderer
            .encode_rows(&mut encoder, &params, [30, 61], false)
            .unwrap()
            .is_some(),
        "the last band did not finish the frame"
    );
    gpu.queue.submit([encoder.finish()]);
    assert_eq!(renderer.read_frame().unwrap().rgba8, whole.rgba8);
    assert_ne!(before.rgba8, whole.rgba8, "the two views look alike");
}

/// Builds the light volumes of `params` a few passes per submission
/// (`Renderer::encode_lighting`); returns how many submissions it took.
fn build_lighting_in_steps(
    gpu: &voltf_tests::gpu::TestGpu,
    renderer: &mut Renderer,
    params: &RenderParams,
    passes: u32,
) -> u32 {
    for calls in 1..=10_000 {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        let outcome = renderer
            .encode_lighting(&mut encoder, params, passes)
            .unwrap()
            .expect("the frame is lit");
        gpu.queue.submit([encoder.finish()]);
        assert!(
            outcome.passes <= passes,
            "{} passes recorded",
            outcome.passes
        );
        if outcome.pending.is_none() {
            assert!(outcome.ready);
            return calls;
        }
    }
    panic!("the light volume never finished");
}

/// Draws `params` whole, reading the light grids as they stand.
fn frame_with_built_lighting(
    gpu: &voltf_tests::gpu::TestGpu,
    renderer: &mut Renderer,
    params: &RenderParams,
) -> Vec<u8> {
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let finished = renderer
        .encode_rows(&mut encoder, params, [0, params.size[1]], true)
        .unwrap()
        .is_some();
    assert!(finished);
    gpu.queue.submit([encoder.finish()]);
    renderer.read_frame().unwrap().rgba8
}

#[test]
fn light_volumes_built_a_few_passes_at_a_time_equal_those_built_at_once() {
    let Some(gpu) =
        test_gpu("light_volumes_built_a_few_passes_at_a_time_equal_those_built_at_once")
    else {
        return;
    };
    let volume = ball();
    let params = RenderParams {
        size: [64, 48],
        technique: Technique::Post,
        shading: true,
        light: Light::Fixed {
            direction: [0.4, -1.0, 0.3],
        },
        shadows: Some(Shadows {
            strength: 1.0,
            softness: 0.2,
        }),
        occlusion: Some(voltf_render::Occlusion {
            radius_world: 4.0,
            strength: 0.8,
        }),
        ..RenderParams::default()
    };
    let turned = RenderParams {
        light: Light::Fixed {
            direction: [-1.0, 0.2, 0.5],
        },
        ..params
    };
    // The reference: every pass in the frame's own submission.
    let mut reference = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    reference.set_tf_lut(&lut()).unwrap();
    let whole = reference.render(&params).unwrap().rgba8;
    let lagging = reference
        .render(&RenderParams {
            lighting_may_lag: true,
            ..turned
        })
        .unwrap()
        .rgba8;
    let whole_turned = reference.render(&turned).unwrap().rgba8;
    assert_ne!(whole, whole_turned, "the light's direction changes nothing");
    assert_ne!(
        lagging, whole_turned,
        "the lagging frame used the new light"
    );

    let mut stepped = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    stepped.set_tf_lut(&lut()).unwrap();
    // 32 sweep slices and 8 occlusion layers, three passes at a time.
    let calls = build_lighting_in_steps(&gpu, &mut stepped, &params, 3);
    assert_eq!(calls, 40_u32.div_ceil(3), "{calls} submissions");
    assert_eq!(
        frame_with_built_lighting(&gpu, &mut stepped, &params),
        whole
    );

    // A rebuild for the turned light under way: frames that may lag read the complete grids.
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let outcome = stepped
        .encode_lighting(&mut encoder, &turned, 2)
        .unwrap()
        .unwrap();
    gpu.queue.submit([encoder.finish()]);
    assert!(outcome.ready && outcome.pending.is_some(), "{outcome:?}");
    let during = RenderParams {
        lighting_may_lag: true,
        ..turned
    };
    assert_eq!(
        frame_with_built_lighting(&gpu, &mut stepped, &during),
        lagging
    );
    let calls = build_lighting_in_steps(&gpu, &mut stepped, &turned, 5);
    assert!(calls > 1, "the rest of the rebuild took {calls} submission");
    assert_eq!(
        frame_with_built_lighting(&gpu, &mut stepped, &turned),
        whole_turned
    );
}
