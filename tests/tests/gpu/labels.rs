//! Label maps against a CPU reference: a ball of label 1 (radius 12 voxels) holding a ball of
//! label 2 (radius 6), seen orthographically along −z. The CPU marches every pixel's ray at the
//! shader's sample positions with the same label-aware filter (the label whose trilinear
//! indicator is largest) and draws the first surface crossed: the GPU's silhouette matches it,
//! and differs clearly from nearest-neighbour labels (the voxel staircase). Hidden labels show
//! nothing, a translucent surface counts on entry and exit, and the intensity TF can be
//! restricted to a label. Label surfaces cast shadows: lit from the side, the ball's far half
//! lies in its own shadow, by the surfaces' opacity.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::labels::LabelMap;
use voltf_core::preset::{LabelStyle, Preset, Projection};
use voltf_core::tf::{ColorNode, OpacityNode};
use voltf_core::{Volume, VoxelData};
use voltf_render::{
    GpuContext, Light, OrbitCamera, Recipe, RenderParams, SceneTables, Shadows, Technique, View,
};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 160;
const N: usize = 40;
const STEP: f64 = 0.5;
const RADII: [f64; 2] = [12.0, 6.0];
const CENTRE: [f64; 3] = [20.3, 19.6, 20.1];

/// Label 1 within RADII[0] of CENTRE, label 2 within RADII[1] (voxel centres at i + ½).
fn label_of_voxel(x: usize, y: usize, z: usize) -> u16 {
    let d = [x, y, z]
        .iter()
        .zip(CENTRE)
        .map(|(&i, c)| (i as f64 + 0.5 - c).powi(2))
        .sum::<f64>()
        .sqrt();
    if d < RADII[1] {
        2
    } else {
        u16::from(d < RADII[0])
    }
}

fn label_volume() -> Volume {
    let data = (0..N * N * N)
        .map(|i| label_of_voxel(i % N, (i / N) % N, i / (N * N)))
        .collect();
    Volume::new("labels", [N; 3], [1.0; 3], VoxelData::U16(data)).unwrap()
}

/// The label-aware filter on the CPU: the label with the largest trilinear weight at p (voxel
/// coordinates), ties to the lower label; or the nearest voxel's label.
fn label_at(p: [f64; 3], nearest: bool) -> u16 {
    let f = p.map(|c| (c - 0.5).clamp(0.0, (N - 1) as f64));
    if nearest {
        let [x, y, z] = p.map(|c| (c.floor().clamp(0.0, (N - 1) as f64)) as usize);
        return label_of_voxel(x, y, z);
    }
    let i0 = f.map(|c| c.floor() as usize);
    let w = [0, 1, 2].map(|a| f[a] - i0[a] as f64);
    let mut sums = [0.0f64; 3];
    for c in 0..8 {
        let hi = [c & 1 != 0, c & 2 != 0, c & 4 != 0];
        let idx = [0, 1, 2].map(|a| if hi[a] { (i0[a] + 1).min(N - 1) } else { i0[a] });
        let weight: f64 = (0..3)
            .map(|a| if hi[a] { w[a] } else { 1.0 - w[a] })
            .product();
        sums[label_of_voxel(idx[0], idx[1], idx[2]) as usize] += weight;
    }
    (0..3)
        .rev()
        .max_by(|&a, &b| sums[a].total_cmp(&sums[b]))
        .unwrap() as u16
}

/// The first label ≠ 0 a pixel's ray enters visibly (`shown`), marching from z = N down.
fn reference_pixel(px: u32, py: u32, shown: [bool; 3], nearest: bool) -> u16 {
    let radius = 0.5 * ((3 * N * N) as f64).sqrt();
    let pixel = 2.0 * radius / 15f64.to_radians().cos() / f64::from(SIZE);
    let half = f64::from(SIZE) / 2.0;
    let x = (f64::from(px) + 0.5 - half) * pixel + N as f64 / 2.0;
    let y = (half - f64::from(py) - 0.5) * pixel + N as f64 / 2.0;
    let steps = (N as f64 / STEP).floor() as usize + 1;
    let mut prev = label_at([x, y, N as f64], nearest);
    for k in 1..steps {
        let here = label_at([x, y, N as f64 - STEP * k as f64], nearest);
        if here != prev && (shown[prev as usize] || shown[here as usize]) {
            return if shown[prev as usize] { prev } else { here };
        }
        prev = here;
    }
    0
}

struct Scene {
    context: GpuContext,
    volume: Arc<Volume>,
    map: LabelMap,
}

impl Scene {
    /// A frame of the scene's volume (`intensity`: a faint grey everywhere, else transparent)
    /// with the label map drawn as `styles` say.
    fn render(&self, styles: &[LabelStyle], intensity: bool) -> voltf_render::Image {
        self.render_with(styles, intensity, |_| {})
    }

    /// [`Scene::render`] with `edit` applied to the frame's parameters.
    fn render_with(
        &self,
        styles: &[LabelStyle],
        intensity: bool,
        edit: impl Fn(&mut RenderParams),
    ) -> voltf_render::Image {
        let mut preset = Preset {
            value_range: Some([0.0, 1.0]),
            ..Preset::default()
        };
        preset.tf1d.colors = vec![ColorNode {
            x: 0.0,
            rgb: [1.0; 3],
        }];
        let a = if intensity { 0.05 } else { 0.0 };
        preset.tf1d.opacity = vec![OpacityNode::linear(0.0, a), OpacityNode::linear(1.0, a)];
        preset.render.technique = Technique::Post;
        preset.render.step = STEP;
        preset.render.projection = Projection::Orthographic;
        preset.render.jitter = Some(false);
        preset.render.shading.enabled = false;
        let recipe = Recipe::new(&self.volume, &preset, Technique::Post);
        let tables =
            SceneTables::of_recipe(&recipe, &voltf_render::FieldRanges::default(), None, 1);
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
        let (mut renderer, params) = self
            .context
            .prepared(&self.volume, &tables, &params)
            .unwrap();
        renderer.set_labels(&self.map).unwrap();
        renderer.set_label_styles(styles).unwrap();
        renderer.render(&params).unwrap()
    }
}

fn scene(test: &str) -> Option<Scene> {
    let gpu = test_gpu(test)?;
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let volume = Arc::new(
        Volume::new(
            "ones",
            [N; 3],
            [1.0; 3],
            VoxelData::F32(vec![1.0; N * N * N]),
        )
        .unwrap(),
    );
    let map = LabelMap::from_volume(&label_volume()).unwrap();
    Some(Scene {
        context,
        volume,
        map,
    })
}

const RED: [f64; 3] = [1.0, 0.0, 0.0];
const GREEN: [f64; 3] = [0.0, 1.0, 0.0];

#[test]
fn label_surfaces_follow_the_smooth_label_field() {
    let Some(scene) = scene("label_surfaces_follow_the_smooth_label_field") else {
        return;
    };
    let image = scene.render(&[LabelStyle::new(1, RED)], false);
    let (mut smooth_misses, mut staircase_misses, mut disc) = (0, 0, 0);
    for py in 0..SIZE {
        for px in 0..SIZE {
            let got = image.pixel(px, py);
            let red = got[0] > 127;
            assert!(got[1] == 0 && got[2] == 0, "({px}, {py}): {got:?}");
            let smooth = reference_pixel(px, py, [false, true, false], false) == 1;
            let staircase = reference_pixel(px, py, [false, true, false], true) == 1;
            disc += usize::from(smooth);
            smooth_misses += usize::from(red != smooth);
            staircase_misses += usize::from(red != staircase);
        }
    }
    // The disc of radius 12 voxels, 27 pixels of 0.45 voxels: about 2250 pixels, its edge
    // about 170.
    assert!(disc > 2000, "{disc} pixels in the disc");
    assert!(
        smooth_misses <= 4,
        "{smooth_misses} pixels differ from the smooth reference"
    );
    assert!(
        staircase_misses >= 20,
        "only {staircase_misses} pixels differ from nearest-neighbour labels"
    );
}

#[test]
fn hidden_labels_translucent_surfaces_and_restricted_intensity() {
    let Some(scene) = scene("hidden_labels_translucent_surfaces_and_restricted_intensity") else {
        return;
    };
    let c = SIZE / 2;
    // Label 1 hidden, label 2 green: the small disc only (label 2 begins 6 voxels out).
    let hidden = LabelStyle {
        visible: false,
        ..LabelStyle::new(1, RED)
    };
    let image = scene.render(&[hidden.clone(), LabelStyle::new(2, GREEN)], false);
    assert_eq!(image.pixel(c, c)[..3], [0, 255, 0]);
    let radius = 0.5 * ((3 * N * N) as f64).sqrt();
    let pixel = 2.0 * radius / 15f64.to_radians().cos() / f64::from(SIZE);
    let at_nine = c + (9.0 / pixel) as u32;
    assert_eq!(image.pixel(at_nine, c)[..3], [0, 0, 0], "label 1 is hidden");
    // Label 1 at half opacity alone: its entry and its exit, 0.5 + 0.5·0.5 of red.
    let half = LabelStyle {
        opacity: 0.5,
        ..LabelStyle::new(1, RED)
    };
    let image = scene.render(&[half], false);
    let got = image.pixel(at_nine, c);
    assert!(
        got[0].abs_diff(191) <= 2 && got[1] == 0,
        "a translucent shell: {got:?} against [191, 0, 0]"
    );
    // The faint intensity everywhere, restricted to label 1 (no surface): grey inside the
    // disc, nothing beside it; unrestricted, grey there too.
    let inside = LabelStyle {
        visible: false,
        show_intensity: true,
        ..LabelStyle::new(1, RED)
    };
    let beside = c + (15.0 / pixel) as u32;
    let restricted = scene.render(&[inside], true);
    let open = scene.render(&[hidden], true);
    assert!(
        restricted.pixel(c, c)[0] > 20,
        "{:?}",
        restricted.pixel(c, c)
    );
    assert_eq!(restricted.pixel(beside, c)[..3], [0, 0, 0]);
    assert!(open.pixel(beside, c)[0] > 20, "{:?}", open.pixel(beside, c));
}

/// Lit along x with hard shadows, the opaque ball of label 1 shadows its own far half: the
/// light reaching it has crossed the lit half's surface (opacity 1: nothing passes; 0.5: half
/// of it). Without shadows, or across the lit half, the surface keeps its full colour.
#[test]
fn label_surfaces_cast_shadows() {
    let Some(scene) = scene("label_surfaces_cast_shadows") else {
        return;
    };
    let c = SIZE / 2;
    let radius = 0.5 * ((3 * N * N) as f64).sqrt();
    let pixel = 2.0 * radius / 15f64.to_radians().cos() / f64::from(SIZE);
    let off = (0.6 * RADII[0] / pixel) as u32;
    let lit = |shadows: Option<Shadows>, opacity: f64| {
        let style = LabelStyle {
            opacity,
            ..LabelStyle::new(1, RED)
        };
        let image = scene.render_with(&[style], false, |p| {
            p.light = Light::Fixed {
                direction: [-1.0, 0.0, 0.0],
            };
            p.shadows = shadows;
        });
        [image.pixel(c - off, c)[0], image.pixel(c + off, c)[0]]
    };
    let hard = Some(Shadows {
        strength: 1.0,
        softness: 0.0,
    });
    let unlit = lit(None, 1.0);
    assert_eq!(
        unlit,
        [255, 255],
        "no shadows: the full colour on both halves"
    );
    let [a, b] = lit(hard, 1.0);
    let (dark, bright) = (a.min(b), a.max(b));
    assert!(
        dark < 40 && bright > 200,
        "an opaque surface shadows its far half: {a}, {b}"
    );
    // At half opacity the far half's surface gets the half the lit surface lets through. (The
    // lit half reads a little of the shadow behind its surface, as the light grid's texels
    // straddle it: 10 % here.)
    let [a, b] = lit(hard, 0.5);
    let (dark, bright) = (f64::from(a.min(b)), f64::from(a.max(b)));
    eprintln!("half opacity, shadows: {a}, {b}");
    assert!(
        bright > 0.85 * 191.0 && (dark / bright - 0.5).abs() < 0.12,
        "a translucent surface lets half the light through: {a}, {b}"
    );
}
