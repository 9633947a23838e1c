//! Environment lighting (Engel & Ertl, EG 2002 STAR, §5.3) against hand-derived references.
//!
//! An opaque white sphere, seen orthographically, lit only by an environment read from a file
//! written outside voltf (`tests/data/environment/make_environments.py`). A Lambertian surface
//! of normal n under a map whose hemisphere around the axis a has radiance 1 and the other
//! hemisphere radiance 0 receives the irradiance π (1 + n·a) / 2, so each pixel, whose normal
//! is known analytically from its place on the sphere's disc, must show (1 + n·a) / 2 — with
//! a = up for the blue-over-red map (blue / (red + blue)), and for the left/right map the axis
//! the rotation and the camera lock turn. A mirror-like specular lobe must show blue exactly
//! where the reflection vector points up.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::environment::Prefiltered;
use voltf_core::preset::{EnvironmentLight, Preset, Projection};
use voltf_core::tf::{ColorNode, OpacityNode};
use voltf_core::{Volume, VoxelData};
use voltf_render::glam::{DVec3, DVec4};
use voltf_render::{GpuContext, Image, OrbitCamera, Placement, Recipe, Technique, View};
use voltf_tests::data::test_file;
use voltf_tests::gpu::{TestGpu, test_gpu};

const SIZE: u32 = 96;
const DIMS: usize = 48;
const RADIUS: f64 = 18.0;
/// The sphere fills most of the frame.
const ZOOM: f64 = 2.0;

/// The signed distance to the sphere's surface, positive inside, voxel units.
fn sphere() -> Arc<Volume> {
    let c = (DIMS as f64 - 1.0) / 2.0;
    let mut data = Vec::with_capacity(DIMS * DIMS * DIMS);
    for z in 0..DIMS {
        for y in 0..DIMS {
            for x in 0..DIMS {
                let d = DVec3::new(x as f64, y as f64, z as f64) - DVec3::splat(c);
                data.push((RADIUS - d.length()) as f32);
            }
        }
    }
    Arc::new(Volume::new("sphere", [DIMS; 3], [1.0; 3], VoxelData::F32(data)).unwrap())
}

/// White, opaque from the surface inwards; shaded by the environment `map` alone (no ambient)
/// with the given diffuse and specular weights.
fn preset(map: &str, diffuse: f64, specular: f64, environment: &EnvironmentLight) -> Preset {
    let mut preset = Preset {
        value_range: Some([-30.0, 30.0]),
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![
        OpacityNode::linear(-30.0, 0.0),
        OpacityNode::linear(-0.5, 0.0),
        OpacityNode::linear(0.5, 1.0),
        OpacityNode::linear(30.0, 1.0),
    ];
    preset.tf1d.colors = vec![ColorNode {
        x: 0.0,
        rgb: [1.0; 3],
    }];
    preset.render.technique = Technique::Post;
    preset.render.step = 0.25;
    preset.render.jitter = Some(false);
    preset.render.projection = Projection::Orthographic;
    let shading = &mut preset.render.shading;
    shading.enabled = true;
    shading.ambient = 0.0;
    shading.diffuse = diffuse;
    shading.specular = specular;
    shading.shininess = 4096.0;
    shading.environment = EnvironmentLight {
        enabled: true,
        map: test_file(&format!("environment/{map}"))
            .display()
            .to_string(),
        ..environment.clone()
    };
    preset
}

/// The frame of `preset` seen from `azimuth_deg` (elevation 0), with the environment its
/// recipe names read and pre-filtered.
fn frame(gpu: &TestGpu, volume: &Arc<Volume>, preset: &Preset, azimuth_deg: f64) -> Image {
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let recipe = Recipe::new(volume, preset, Technique::Post);
    let source = recipe
        .environment
        .as_ref()
        .expect("the recipe names the map");
    let mut renderer = context.renderer(volume).unwrap();
    renderer.set_tf_lut(&recipe.lut).unwrap();
    renderer
        .set_environment(&Prefiltered::new(&source.map().unwrap()))
        .unwrap();
    let view = View {
        camera: OrbitCamera {
            azimuth_deg,
            elevation_deg: 0.0,
            zoom: ZOOM,
            pan: [0.0; 2],
        },
        size: [SIZE, SIZE],
    };
    renderer.render(&recipe.params(&view)).unwrap()
}

/// The sphere's centre and radius on screen, pixels.
fn disc(volume: &Volume, azimuth_deg: f64) -> (f64, f64, f64) {
    let camera = OrbitCamera {
        azimuth_deg,
        elevation_deg: 0.0,
        zoom: ZOOM,
        pan: [0.0; 2],
    };
    let dims = volume.dims().map(|d| d as f64);
    let m = camera.matrices(dims, &Placement::of(volume), 1.0, Projection::Orthographic);
    let pixel = |world: DVec3| {
        let clip = m.clip_from_view * m.view_from_world * DVec4::from((world, 1.0));
        let ndc = clip.truncate() / clip.w;
        (
            (ndc.x + 1.0) * 0.5 * f64::from(SIZE),
            (1.0 - ndc.y) * 0.5 * f64::from(SIZE),
        )
    };
    let (cx, cy) = pixel(DVec3::ZERO);
    // A point on the rim, straight above the centre (y is up on screen for elevation 0).
    let (_, top) = pixel(DVec3::new(0.0, RADIUS, 0.0));
    (cx, cy, cy - top)
}

/// Every pixel well inside the disc with its analytic normal in view space (x right, y up,
/// z towards the viewer) and its RGB in [0, 1].
fn normals_and_colours(image: &Image, volume: &Volume, azimuth_deg: f64) -> Vec<(DVec3, [f64; 3])> {
    let (cx, cy, r) = disc(volume, azimuth_deg);
    let mut out = Vec::new();
    for py in 0..SIZE {
        for px in 0..SIZE {
            let x = (f64::from(px) + 0.5 - cx) / r;
            let y = -(f64::from(py) + 0.5 - cy) / r;
            if x * x + y * y < 0.8 * 0.8 {
                let n = DVec3::new(x, y, (1.0 - x * x - y * y).sqrt());
                let p = image.pixel(px, py);
                out.push((n, [0, 1, 2].map(|c| f64::from(p[c]) / 255.0)));
            }
        }
    }
    assert!(out.len() > 1000, "{} pixels inside the disc", out.len());
    out
}

/// Checks `measured(rgb)` against `want(n)` at every pixel of the disc, within `tolerance`.
fn check(
    what: &str,
    samples: &[(DVec3, [f64; 3])],
    measured: impl Fn([f64; 3]) -> f64,
    want: impl Fn(DVec3) -> f64,
    tolerance: f64,
) {
    let mut worst = (0.0, DVec3::ZERO, 0.0, 0.0);
    for &(n, rgb) in samples {
        let (got, expected) = (measured(rgb), want(n));
        if (got - expected).abs() > worst.0 {
            worst = ((got - expected).abs(), n, got, expected);
        }
    }
    let (error, n, got, expected) = worst;
    assert!(
        error <= tolerance,
        "{what}: worst pixel normal {n:.3}: {got:.4}, want {expected:.4}"
    );
}

#[test]
fn a_lambertian_sphere_shows_the_cosine_integral_of_the_environment() {
    let Some(gpu) = test_gpu("a_lambertian_sphere_shows_the_cosine_integral_of_the_environment")
    else {
        return;
    };
    let volume = sphere();
    let blue_ratio = |rgb: [f64; 3]| rgb[2] / (rgb[0] + rgb[2]);
    let scene_fixed = EnvironmentLight::default();
    let image = frame(
        &gpu,
        &volume,
        &preset("blue-over-red.png", 1.0, 0.0, &scene_fixed),
        0.0,
    );
    let samples = normals_and_colours(&image, &volume, 0.0);
    check(
        "blue over red",
        &samples,
        blue_ratio,
        |n| f64::midpoint(1.0, n.y),
        0.03,
    );
    // Red and blue add up to the environment's radiance 1 at every normal.
    check("red + blue", &samples, |rgb| rgb[0] + rgb[2], |_| 1.0, 0.03);

    // White towards +x (the map's right half), black towards −x.
    let left_right = |environment, azimuth| {
        let preset = preset("left-right.png", 1.0, 0.0, &environment);
        let image = frame(&gpu, &volume, &preset, azimuth);
        normals_and_colours(&image, &volume, azimuth)
    };
    let grey = |rgb: [f64; 3]| rgb[1];
    check(
        "lit from +x",
        &left_right(scene_fixed.clone(), 0.0),
        grey,
        |n| f64::midpoint(1.0, n.x),
        0.03,
    );
    let turned = EnvironmentLight {
        rotation_deg: 180.0,
        ..scene_fixed.clone()
    };
    check(
        "turned by 180°",
        &left_right(turned, 0.0),
        grey,
        |n| (1.0 - n.x) / 2.0,
        0.03,
    );
    // A quarter turn counter-clockwise seen from above takes +x to −z, away from the viewer.
    let quarter = EnvironmentLight {
        rotation_deg: 90.0,
        ..scene_fixed.clone()
    };
    check(
        "turned by 90°",
        &left_right(quarter, 0.0),
        grey,
        |n| (1.0 - n.z) / 2.0,
        0.03,
    );
    // From +x the scene's +x faces the viewer; locked to the camera it stays on the right.
    check(
        "seen from +x",
        &left_right(scene_fixed, 90.0),
        grey,
        |n| f64::midpoint(1.0, n.z),
        0.03,
    );
    let locked = EnvironmentLight {
        follow_camera: true,
        ..EnvironmentLight::default()
    };
    check(
        "locked to the camera, seen from +x",
        &left_right(locked, 90.0),
        grey,
        |n| f64::midpoint(1.0, n.x),
        0.03,
    );
}

#[test]
fn a_mirror_like_lobe_reflects_blue_where_the_reflection_points_up() {
    let Some(gpu) = test_gpu("a_mirror_like_lobe_reflects_blue_where_the_reflection_points_up")
    else {
        return;
    };
    let volume = sphere();
    let preset = preset("blue-over-red.png", 0.0, 1.0, &EnvironmentLight::default());
    let samples = normals_and_colours(&frame(&gpu, &volume, &preset, 0.0), &volume, 0.0);
    // The view vector is +z: r = 2 (n·v) n − v has r_y = 2 n_z n_y.
    let far_from_the_horizon: Vec<_> = samples
        .into_iter()
        .filter(|(n, _)| (2.0 * n.z * n.y).abs() > 0.25)
        .collect();
    check(
        "reflection",
        &far_from_the_horizon,
        |rgb| rgb[2] / (rgb[0] + rgb[2]),
        |n| if n.y > 0.0 { 1.0 } else { 0.0 },
        0.1,
    );
}
