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
        .encode_rows(&mut encoder, &params, [0, 30])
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
            .encode_rows(&mut encoder, &params, [30, 61])
            .unwrap()
            .is_some(),
        "the last band did not finish the frame"
    );
    gpu.queue.submit([encoder.finish()]);
    assert_eq!(renderer.read_frame().unwrap().rgba8, whole.rgba8);
    assert_ne!(before.rgba8, whole.rgba8, "the two views look alike");
}
