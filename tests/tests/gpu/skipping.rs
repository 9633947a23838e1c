//! Empty-space skipping changes the time, never the image: random volumes (u8 on `r8unorm`,
//! i16 and f32 on `r32float`, dimensions no multiple of the brick) under random sparse TFs,
//! iso-surfaces and 2D TFs, from random directions, with both filters, shading on and off,
//! jitter on and off and a clip plane, each rendered with and without skipping: the frames
//! must be byte-identical, and the classification must leave bricks empty (so skipping
//! happened).

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::Progress;
use voltf_core::preset::Preset;
use voltf_core::tf::{ColorNode, IsoSurface, OpacityNode, Widget2d, WidgetShape};
use voltf_core::{Volume, VoxelData};
use voltf_render::{ClipPlane, Filter, OrbitCamera, Recipe, Renderer, Technique, View};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 72;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() % 1_000_000) as f64 / 1e6
    }
}

/// A few random Gaussian blobs over a noisy floor, scaled to `scale`, in the voxel type `kind`.
fn random_volume(rng: &mut Lcg, kind: usize) -> Volume {
    let dims = [
        27 + (rng.next() % 14) as usize,
        21 + (rng.next() % 14) as usize,
        17 + (rng.next() % 12) as usize,
    ];
    let blobs: Vec<([f64; 3], f64)> = (0..3)
        .map(|_| {
            (
                [rng.unit(), rng.unit(), rng.unit()].map(|c| 0.15 + 0.7 * c),
                0.06 + 0.1 * rng.unit(),
            )
        })
        .collect();
    let mut values = Vec::with_capacity(dims.iter().product());
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let p = [x, y, z].map(|c| c as f64);
                let mut v = 0.03 * rng.unit();
                for (centre, radius) in &blobs {
                    let d2: f64 = (0..3)
                        .map(|a| (p[a] / dims[a] as f64 - centre[a]).powi(2))
                        .sum();
                    v += (-d2 / (radius * radius)).exp();
                }
                values.push(v.min(1.0));
            }
        }
    }
    let data = match kind {
        0 => VoxelData::U8(values.iter().map(|v| (v * 255.0) as u8).collect()),
        1 => VoxelData::I16(
            values
                .iter()
                .map(|v| (v * 3000.0 - 1000.0) as i16)
                .collect(),
        ),
        _ => VoxelData::F32(values.iter().map(|v| (v * 2.0 - 0.5) as f32).collect()),
    };
    Volume::new("blobs", dims, [1.0, 0.8, 1.3], data).unwrap()
}

/// A preset with narrow random opacity peaks (most values transparent), an iso-surface and a
/// random 2D box over the steeper gradients, over the volume's range.
fn random_preset(rng: &mut Lcg, range: [f64; 2], gradient_max: f64) -> Preset {
    let at = |f: f64| range[0] + f * (range[1] - range[0]);
    let mut preset = Preset {
        value_range: Some(range),
        ..Preset::default()
    };
    preset.tf1d.colors = vec![
        ColorNode {
            x: range[0],
            rgb: [0.9, 0.3, 0.1],
        },
        ColorNode {
            x: range[1],
            rgb: [0.2, 0.6, 1.0],
        },
    ];
    let mut opacity = vec![OpacityNode::linear(range[0], 0.0)];
    for _ in 0..2 {
        let centre = 0.2 + 0.7 * rng.unit();
        let half = 0.01 + 0.04 * rng.unit();
        opacity.push(OpacityNode::linear(at(centre - half), 0.0));
        opacity.push(OpacityNode::linear(at(centre), 0.3 + 0.6 * rng.unit()));
        opacity.push(OpacityNode::linear(at(centre + half), 0.0));
    }
    opacity.push(OpacityNode::linear(range[1], 0.0));
    opacity.sort_by(|a, b| a.x.total_cmp(&b.x));
    preset.tf1d.opacity = opacity;
    preset.iso = vec![IsoSurface {
        value: at(0.3 + 0.5 * rng.unit()),
        front: [1.0, 0.9, 0.7, 0.8],
        back: [0.3, 0.5, 1.0, 0.6],
        enabled: true,
    }];
    let lo = 0.3 + 0.5 * rng.unit();
    preset.tf2d.widgets = vec![Widget2d {
        shape: WidgetShape::Box {
            value: [at(lo), at(lo + 0.08)],
            // Steep places only: bricks of the right values but gentle slopes stay empty
            // through their gradient bound.
            gradient: [0.25 * gradient_max, 1e9],
        },
        color: [0.8, 0.8, 0.3],
        opacity: 0.7,
        softness: 0.2,
        window: None,
    }];
    preset.render.step = 0.5 + 0.5 * rng.unit();
    preset
}

#[test]
fn skipping_changes_no_pixel() {
    let Some(gpu) = test_gpu("skipping_changes_no_pixel") else {
        return;
    };
    let mut rng = Lcg(2024);
    let mut frames = 0;
    let mut skipped = 0;
    // Three cases: each voxel type once; every case has both filters, both shadings, jitter
    // and a clip plane. (Each case's renderer compiles its own pipeline variants: on lavapipe
    // the cases are most of the test's time, about 16 s each.)
    for case in 0..3 {
        let volume = Arc::new(random_volume(&mut rng, case % 3));
        let gmax = voltf_core::gradient::max_gradient_magnitude(&volume, &Progress::new()).unwrap();
        let preset = random_preset(&mut rng, volume.range(), gmax);
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
        let camera = OrbitCamera {
            azimuth_deg: 360.0 * rng.unit(),
            elevation_deg: 160.0 * rng.unit() - 80.0,
            ..OrbitCamera::default()
        };
        for technique in [
            Technique::Post,
            Technique::Pre,
            Technique::Preintegrated,
            Technique::Iso,
            Technique::Tf2d,
        ] {
            let view = View {
                camera,
                size: [SIZE, SIZE],
            };
            let recipe = Recipe::new(&volume, &preset, technique);
            renderer.set_tf_lut(&recipe.lut).unwrap();
            match technique {
                Technique::Pre => renderer.set_preclassified(&volume, &recipe.lut).unwrap(),
                Technique::Tf2d => renderer
                    .set_tf2d(&recipe.tf2d(&voltf_render::FieldRanges::gradient(gmax)))
                    .unwrap(),
                Technique::Preintegrated | Technique::Iso => {
                    let spec = recipe.table.as_ref().unwrap();
                    let table = voltf_core::preint::preintegrate_tf(
                        &spec.tf,
                        &spec.iso,
                        &spec.params,
                        &Progress::new(),
                    )
                    .unwrap();
                    renderer.set_preint_table(&table).unwrap();
                    renderer.set_iso_values(&recipe.shaded_iso).unwrap();
                }
                _ => {}
            }
            for variant in 0..4 {
                let mut params = recipe.params(&view);
                params.shading = variant % 2 == 1;
                params.jitter = variant / 2 == 1;
                params.filter = if (case + variant) % 2 == 0 {
                    Filter::Trilinear
                } else {
                    Filter::TricubicBspline
                };
                if variant == 3 {
                    params.clip_planes[0] = ClipPlane {
                        point: [0.4, 0.5, 0.5],
                        normal: [1.0, 0.3, -0.2],
                        enabled: true,
                    };
                }
                params.empty_space_skipping = false;
                let plain = renderer.render(&params).unwrap();
                assert_eq!(renderer.last_frame().empty_bricks, None);
                params.empty_space_skipping = true;
                let skipping = renderer.render(&params).unwrap();
                let empty = renderer.last_frame().empty_bricks.unwrap();
                let differing = plain
                    .rgba8
                    .iter()
                    .zip(&skipping.rgba8)
                    .filter(|(a, b)| a != b)
                    .count();
                assert_eq!(
                    differing,
                    0,
                    "case {case}, {technique:?}, variant {variant} ({:.0} % empty bricks): \
                     {differing} bytes differ",
                    100.0 * empty
                );
                frames += 1;
                if empty >= voltf_render::MIN_EMPTY_FRACTION
                    && plain.rgba8.chunks(4).any(|p| p[..3] != [0, 0, 0])
                {
                    skipped += 1;
                }
            }
        }
    }
    // Most frames had something to show and empty space to leap over.
    assert!(
        skipped * 4 >= frames * 3,
        "{skipped} of {frames} frames skipped visibly"
    );
}
