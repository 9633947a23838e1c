//! Orthographic projection: a box seen face-on is exactly its cross-section (sizes derived by
//! hand from the camera's framing), while the perspective view of the same box is larger (its
//! near face is closer than the centre).

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::preset::{Preset, Projection};
use voltf_core::tf::{ColorNode, OpacityNode};
use voltf_core::{Volume, VoxelData};
use voltf_render::{GpuContext, OrbitCamera, Technique, View};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 96;

/// The number of non-background pixels along the middle row.
fn middle_row_width(context: &GpuContext, volume: &Arc<Volume>, projection: Projection) -> u32 {
    let mut preset = Preset {
        value_range: Some([0.0, 255.0]),
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![
        OpacityNode::linear(0.0, 1.0),
        OpacityNode::linear(255.0, 1.0),
    ];
    preset.tf1d.colors = vec![ColorNode {
        x: 0.0,
        rgb: [1.0; 3],
    }];
    preset.render.technique = Technique::Post;
    preset.render.projection = projection;
    preset.render.background = [0.0; 3];
    let image = voltf_tests::gpu::render_with_lut(
        context,
        volume,
        &preset,
        Technique::Post,
        &View {
            // Straight along −z, onto the box's x–y face.
            camera: OrbitCamera {
                azimuth_deg: 0.0,
                elevation_deg: 0.0,
                ..OrbitCamera::default()
            },
            size: [SIZE, SIZE],
        },
    );
    (0..SIZE)
        .filter(|&x| image.pixel(x, SIZE / 2)[..3].iter().any(|&c| c > 40))
        .count() as u32
}

#[test]
fn an_orthographic_box_is_its_cross_section() {
    let Some(gpu) = test_gpu("an_orthographic_box_is_its_cross_section") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    // 16 × 16 × 32 world units, every voxel opaque white.
    let volume = Arc::new(
        Volume::new(
            "box",
            [16, 16, 32],
            [1.0; 3],
            VoxelData::U8(vec![200; 16 * 16 * 32]),
        )
        .unwrap(),
    );
    // Hand-derived framing: bounding radius r = ½·√(16² + 16² + 32²), visible half height
    // r / sin 15° · tan 15° = r / cos 15°, so the 16-unit face covers 16 / (2·r / cos 15°) of
    // the 96 pixels.
    let radius = 0.5 * (16.0f64 * 16.0 + 16.0 * 16.0 + 32.0 * 32.0).sqrt();
    let half_height = radius / 15f64.to_radians().cos();
    let expected = 16.0 / (2.0 * half_height) * f64::from(SIZE);
    let ortho = middle_row_width(&context, &volume, Projection::Orthographic);
    assert!(
        (f64::from(ortho) - expected).abs() <= 1.5,
        "orthographic width {ortho} px, expected {expected:.2}"
    );
    // With perspective the near face (16 units nearer than the centre, at r / sin 15°) is
    // magnified by d / (d − 16).
    let d = radius / 15f64.to_radians().sin();
    let near_face = expected * d / (d - 16.0);
    let perspective = middle_row_width(&context, &volume, Projection::Perspective);
    assert!(
        (f64::from(perspective) - near_face).abs() <= 1.5,
        "perspective width {perspective} px, expected {near_face:.2}"
    );
}
