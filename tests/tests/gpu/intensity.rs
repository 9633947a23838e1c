//! Intensity projections against a CPU reference: an orthographic view straight along −z of a
//! volume made of 4 × 4 columns of blocks, each column a random profile along z. At a block's
//! centre the ray reads that column alone, so MIP and MinIP equal its largest and smallest
//! voxel (each set on two neighbouring slices, so a sample between them reads it exactly) and
//! the average equals the mean of the trilinear profile at the ray's sample positions.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::preset::{Preset, Projection};
use voltf_core::tf::{ColorNode, OpacityNode};
use voltf_core::{Volume, VoxelData};
use voltf_render::{GpuContext, OrbitCamera, Technique, View};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 96;
const DIMS: [usize; 3] = [32, 32, 24];
const BLOCK: usize = 8;
/// The ray's step, voxels.
const STEP: f64 = 0.5;

/// Column profiles (one per block) with their largest and smallest values on two slices each.
fn profiles() -> Vec<Vec<u8>> {
    let mut state = 0x1234_5678_u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize
    };
    (0..16)
        .map(|_| {
            let mut p: Vec<u8> = (0..DIMS[2]).map(|_| 40 + (next() % 170) as u8).collect();
            let (hi, lo) = (2 + next() % 9, 13 + next() % 9);
            p[hi] = 230;
            p[hi + 1] = 230;
            p[lo] = 20;
            p[lo + 1] = 20;
            p
        })
        .collect()
}

fn volume(profiles: &[Vec<u8>]) -> Volume {
    let [nx, ny, nz] = DIMS;
    let mut data = vec![0u8; nx * ny * nz];
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                data[(z * ny + y) * nx + x] = profiles[(y / BLOCK) * 4 + x / BLOCK][z];
            }
        }
    }
    Volume::new("columns", DIMS, [1.0; 3], VoxelData::U8(data)).unwrap()
}

/// The trilinear profile at voxel coordinate z (voxel i's centre at i + ½, clamped at the
/// ends), as the texture sampler reads it.
fn profile_at(p: &[u8], z: f64) -> f64 {
    let f = (z - 0.5).clamp(0.0, (p.len() - 1) as f64);
    let k = (f.floor() as usize).min(p.len() - 2);
    let w = f - k as f64;
    f64::from(p[k]) * (1.0 - w) + f64::from(p[k + 1]) * w
}

fn render(context: &GpuContext, volume: &Arc<Volume>, technique: Technique) -> voltf_render::Image {
    let mut preset = Preset {
        value_range: Some([0.0, 255.0]),
        ..Preset::default()
    };
    preset.tf1d.colors = vec![
        ColorNode {
            x: 0.0,
            rgb: [0.0; 3],
        },
        ColorNode {
            x: 255.0,
            rgb: [1.0; 3],
        },
    ];
    preset.tf1d.opacity = vec![
        OpacityNode::linear(0.0, 1.0),
        OpacityNode::linear(255.0, 1.0),
    ];
    preset.render.technique = technique;
    preset.render.step = STEP;
    preset.render.projection = Projection::Orthographic;
    // The reference samples at fixed positions along the ray.
    preset.render.jitter = Some(false);
    voltf_tests::gpu::render_with_lut(
        context,
        volume,
        &preset,
        technique,
        &View {
            camera: OrbitCamera {
                azimuth_deg: 0.0,
                elevation_deg: 0.0,
                ..OrbitCamera::default()
            },
            size: [SIZE, SIZE],
        },
    )
}

#[test]
fn mip_minip_and_average_match_the_cpu_reference() {
    let Some(gpu) = test_gpu("mip_minip_and_average_match_the_cpu_reference") else {
        return;
    };
    let profiles = profiles();
    let volume = Arc::new(volume(&profiles));
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    // The orthographic framing (see projection.rs): half height r / cos 15°.
    let radius = 0.5 * DIMS.iter().map(|&d| (d * d) as f64).sum::<f64>().sqrt();
    let pixel = 2.0 * radius / 15f64.to_radians().cos() / f64::from(SIZE);
    let half = f64::from(SIZE) / 2.0;
    // The ray enters at the z = 24 face and samples every half voxel down to z = 0.
    let steps = (DIMS[2] as f64 / STEP).floor() as usize + 1;
    let images = [Technique::Mip, Technique::Minip, Technique::Average]
        .map(|t| render(&context, &volume, t));
    for (b, p) in profiles.iter().enumerate() {
        let centre = [(b % 4) as f64 * 8.0 + 4.0, (b / 4) as f64 * 8.0 + 4.0];
        let px = ((centre[0] - 16.0) / pixel + half).floor() as u32;
        let py = (half - (centre[1] - 16.0) / pixel).floor() as u32;
        // The pixel's ray stays inside the block (one voxel from its edges).
        let x = (f64::from(px) + 0.5 - half) * pixel + 16.0;
        let y = (half - f64::from(py) - 0.5) * pixel + 16.0;
        assert!((x - centre[0]).abs() < 3.0 && (y - centre[1]).abs() < 3.0);
        let mean = (0..steps)
            .map(|k| profile_at(p, DIMS[2] as f64 - STEP * k as f64))
            .sum::<f64>()
            / steps as f64;
        for (image, (name, want)) in
            images
                .iter()
                .zip([("MIP", 230.0), ("MinIP", 20.0), ("average", mean)])
        {
            let got = f64::from(image.pixel(px, py)[0]);
            assert!(
                (got - want).abs() <= 1.0,
                "{name}, block {b}: {got} against {want:.2}"
            );
        }
    }
    // Outside the volume the projections leave the background.
    for image in &images {
        assert_eq!(image.pixel(0, 0)[..3], [0, 0, 0]);
    }
}
