//! Jittered ray starts turn wood-grain rings into fine noise: a smooth sphere under a TF with a
//! thin opacity peak (a shell), post-classified at a step of one voxel, against the same frame at an
//! eighth of a voxel (the reference). Without jitter the error is rings: a peak in the error's
//! power spectrum. With jitter it is per-pixel noise spread over all frequencies: the power at
//! the rings' frequency (the 3 × 3 bins around the peak) must drop at least fivefold.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use voltf_core::tf::Lut1d;
use voltf_core::{Volume, VoxelData};
use voltf_render::{OrbitCamera, RenderParams, Renderer, Technique};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 128;
const N: usize = 48;

fn sphere() -> Volume {
    let c = N as f32 / 2.0;
    let mut data = Vec::with_capacity(N * N * N);
    for z in 0..N {
        for y in 0..N {
            for x in 0..N {
                let d = ((x as f32 + 0.5 - c).powi(2)
                    + (y as f32 + 0.5 - c).powi(2)
                    + (z as f32 + 0.5 - c).powi(2))
                .sqrt();
                data.push((20.0 - d).clamp(-4.0, 20.0));
            }
        }
    }
    Volume::new("sphere", [N; 3], [1.0; 3], VoxelData::F32(data)).unwrap()
}

/// A thin peak of opacity at 4 (a shell about one voxel thick, 16 voxels from the centre),
/// colour changing with the value.
fn lut() -> Lut1d {
    let range = [-4.0, 20.0];
    let n = 1024;
    let rgba = (0..n)
        .map(|k| {
            let v = Lut1d::texel_center(range, n, k) as f32;
            let a = (1.0 - (v - 4.0).abs() / 0.6).max(0.0) * 0.8;
            let t = (v / 20.0).clamp(0.0, 1.0);
            [1.0 - t, 0.5 + 0.5 * t, t, a]
        })
        .collect();
    Lut1d { range, rgba }
}

/// Luminance per pixel.
fn grey(image: &voltf_render::Image) -> Vec<f64> {
    image
        .rgba8
        .chunks(4)
        .map(|p| (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0)
        .collect()
}

/// The power spectrum |DFT|² of `frame − reference` (separable DFT, `SIZE`² bins, index
/// ky·SIZE + kx).
fn error_spectrum(frame: &[f64], reference: &[f64]) -> Vec<f64> {
    let n = SIZE as usize;
    let twiddle: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let t = -2.0 * std::f64::consts::PI * k as f64 / n as f64;
            (t.cos(), t.sin())
        })
        .collect();
    let dft = |input: &[(f64, f64)]| -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                input
                    .iter()
                    .enumerate()
                    .fold((0.0, 0.0), |(re, im), (j, &(a, b))| {
                        let (c, s) = twiddle[(j * k) % n];
                        (re + a * c - b * s, im + a * s + b * c)
                    })
            })
            .collect()
    };
    let mut rows: Vec<(f64, f64)> = Vec::with_capacity(n * n);
    for y in 0..n {
        let row: Vec<(f64, f64)> = (0..n)
            .map(|x| (frame[y * n + x] - reference[y * n + x], 0.0))
            .collect();
        rows.extend(dft(&row));
    }
    let mut power = vec![0.0; n * n];
    for kx in 0..n {
        let column: Vec<(f64, f64)> = (0..n).map(|y| rows[y * n + kx]).collect();
        for (ky, (re, im)) in dft(&column).into_iter().enumerate() {
            power[ky * n + kx] = re * re + im * im;
        }
    }
    power
}

/// The bin of the largest power away from the lowest frequencies (the shape of the sphere and
/// the mean bias live there), and the power in its 3 × 3 neighbourhood.
fn ring_peak(power: &[f64]) -> (usize, usize) {
    let n = SIZE as usize;
    let wrapped = |k: usize| k.min(n - k);
    (0..n * n)
        .filter(|&i| wrapped(i % n).max(wrapped(i / n)) > 4)
        .map(|i| (i % n, i / n))
        .max_by(|&(ax, ay), &(bx, by)| power[ay * n + ax].total_cmp(&power[by * n + bx]))
        .unwrap_or((0, 0))
}

fn band_power(power: &[f64], (kx, ky): (usize, usize)) -> f64 {
    let n = SIZE as usize;
    let mut sum = 0.0;
    for dy in [n - 1, 0, 1] {
        for dx in [n - 1, 0, 1] {
            sum += power[((ky + dy) % n) * n + (kx + dx) % n];
        }
    }
    sum
}

#[test]
fn jitter_removes_the_rings() {
    let Some(gpu) = test_gpu("jitter_removes_the_rings") else {
        return;
    };
    let volume = sphere();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&lut()).unwrap();
    let params = RenderParams {
        size: [SIZE, SIZE],
        technique: Technique::Post,
        camera: OrbitCamera {
            azimuth_deg: 20.0,
            elevation_deg: 15.0,
            zoom: 1.5,
            ..OrbitCamera::default()
        },
        step_len_world: 1.0,
        opacity_unit_distance: 1.0,
        ..RenderParams::default()
    };
    let reference = grey(
        &renderer
            .render(&RenderParams {
                step_len_world: 0.125,
                ..params
            })
            .unwrap(),
    );
    let rings_image = renderer.render(&params).unwrap();
    let rings = grey(&rings_image);
    let jittered = grey(
        &renderer
            .render(&RenderParams {
                jitter: true,
                ..params
            })
            .unwrap(),
    );
    let shown = reference.iter().filter(|&&g| g >= 8.0).count();
    assert!(shown > 2000, "{shown} pixels show the sphere");
    let plain = error_spectrum(&rings, &reference);
    let noisy = error_spectrum(&jittered, &reference);
    let peak = ring_peak(&plain);
    let (ring, noise) = (band_power(&plain, peak), band_power(&noisy, peak));
    let mean = plain.iter().sum::<f64>() / plain.len() as f64;
    // The rings stand out: their 9 bins hold more than 4× the error's mean power per 9 bins
    // (seen: 8.8×); with jitter they sink to about the mean (seen: a drop of 8.2×).
    assert!(
        ring > 4.0 * 9.0 * mean,
        "no rings to remove: {ring:.3e} at {peak:?}, mean {mean:.3e}"
    );
    assert!(
        ring >= 5.0 * noise,
        "ring frequency {peak:?}: power {ring:.3e} without jitter, {noise:.3e} with"
    );
}
