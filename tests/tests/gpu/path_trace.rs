//! The path tracer against references it must meet whatever its implementation: a Lambertian
//! sphere under a blue-over-red environment shows (1 + n·up)/2 blue (the cosine integral, as
//! the environment-mapped shading), a homogeneous black slab in front of a white background
//! lets exp(−σL) through, an albedo-1 medium under a uniform environment is on average exactly
//! as bright as the environment (the white furnace), the error against a 4096-path reference falls
//! like 1/√N, and an area light lights a Lambertian sphere as the irradiance integral says,
//! through an absorbing slab by the slab's transmittance.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::environment::map::{texel_direction, texel_solid_angle};
use voltf_core::environment::{EnvironmentMap, Prefiltered};
use voltf_core::preset::{AreaLight, Preset, Projection};
use voltf_core::tf::{ColorNode, Domain2d, OpacityNode, Table2d};
use voltf_core::{Volume, VoxelData};
use voltf_render::glam::{DMat3, DVec3, DVec4};
use voltf_render::{
    ClipBox, EnvironmentParams, GpuContext, Image, OrbitCamera, PathTrace, Placement, Recipe,
    RenderParams, Renderer, Technique, View,
};
use voltf_tests::gpu::{TestGpu, test_gpu};

/// A volume of `dims` voxels of unit spacing with `value(centred position)`.
fn volume(dims: usize, value: impl Fn(DVec3) -> f32) -> Arc<Volume> {
    let c = (dims as f64 - 1.0) / 2.0;
    let mut data = Vec::with_capacity(dims * dims * dims);
    for z in 0..dims {
        for y in 0..dims {
            for x in 0..dims {
                data.push(value(
                    DVec3::new(x as f64, y as f64, z as f64) - DVec3::splat(c),
                ));
            }
        }
    }
    Arc::new(Volume::new("scene", [dims; 3], [1.0; 3], VoxelData::F32(data)).unwrap())
}

/// Colour `rgb` everywhere; opacity 0 below the value 0, `alpha` (per world unit) from 0.5 on.
fn preset(rgb: [f64; 3], alpha: f64, background: [f64; 3]) -> Preset {
    let mut preset = Preset {
        value_range: Some([-40.0, 40.0]),
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![
        OpacityNode::linear(-40.0, 0.0),
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(0.5, alpha),
        OpacityNode::linear(40.0, alpha),
    ];
    preset.tf1d.colors = vec![ColorNode { x: 0.0, rgb }];
    preset.render.technique = Technique::Post;
    preset.render.projection = Projection::Orthographic;
    preset.render.background = background;
    preset
}

/// A renderer of `volume` with `preset`'s LUT and the environment `map`, and the frame seen
/// from the front (azimuth 0, elevation 0) at `size` pixels and `zoom`.
fn scene(
    gpu: &TestGpu,
    volume: &Arc<Volume>,
    preset: &Preset,
    map: &EnvironmentMap,
    size: u32,
    zoom: f64,
) -> (Renderer, RenderParams) {
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let recipe = Recipe::new(volume, preset, Technique::Post);
    let mut renderer = context.renderer(volume).unwrap();
    renderer.set_tf_lut(&recipe.lut).unwrap();
    renderer.set_environment(&Prefiltered::new(map)).unwrap();
    let params = recipe.params(&View {
        camera: OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            zoom,
            pan: [0.0; 2],
        },
        size: [size, size],
    });
    (renderer, params)
}

/// The screen radius, pixels, of a sphere of `radius` world units at the centre of a `dims`³
/// box of unit spacing, seen from the front orthographically at `zoom` in `size`² pixels.
fn disc_px(dims: usize, size: u32, zoom: f64, radius: f64) -> f64 {
    let camera = OrbitCamera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        zoom,
        pan: [0.0; 2],
    };
    let m = camera.matrices(
        [dims as f64; 3],
        &Placement::default(),
        1.0,
        Projection::Orthographic,
    );
    let clip = m.clip_from_view * m.view_from_world * DVec4::new(0.0, radius, 0.0, 1.0);
    clip.y / clip.w * 0.5 * f64::from(size)
}

fn trace(samples: u32, max_bounces: u32, seed: u32) -> PathTrace {
    PathTrace {
        samples,
        max_bounces,
        surface_fraction: 0.3,
        seed,
        light: None,
    }
}

/// Each pixel's RGB in [0, 1].
fn rgb(image: &Image) -> Vec<[f64; 3]> {
    image
        .rgba8
        .chunks_exact(4)
        .map(|p| [0, 1, 2].map(|c| f64::from(p[c]) / 255.0))
        .collect()
}

#[test]
fn a_lambertian_sphere_shows_the_cosine_integral_and_a_slab_its_transmittance() {
    let Some(gpu) =
        test_gpu("a_lambertian_sphere_shows_the_cosine_integral_and_a_slab_its_transmittance")
    else {
        return;
    };
    // (a) The opaque white sphere of radius 12 under blue above, red below: binned by the
    // analytic normal's up component, blue / (red + blue) is (1 + n_y)/2.
    let radius = 12.0;
    let sphere = volume(32, |p| (radius - p.length()) as f32);
    let blue_over_red = EnvironmentMap::from_fn(64, 32, |d| {
        if d[1] > 0.0 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        }
    });
    let size = 64;
    let zoom = 2.0;
    let (mut renderer, params) = scene(
        &gpu,
        &sphere,
        &preset([1.0; 3], 1.0, [0.0; 3]),
        &blue_over_red,
        size,
        zoom,
    );
    let image = renderer
        .render_path_traced(&params, &trace(64, 16, 1))
        .unwrap();
    let disc = disc_px(32, size, zoom, radius);
    let centre = f64::from(size) / 2.0;
    let mut bins = [(0.0f64, 0usize); 8];
    for (k, [r, _, b]) in rgb(&image).into_iter().enumerate() {
        let x = ((k % size as usize) as f64 + 0.5 - centre) / disc;
        let y = -((k / size as usize) as f64 + 0.5 - centre) / disc;
        if x * x + y * y < 0.8 * 0.8 && r + b > 0.2 {
            let bin = (((y + 0.8) / 1.6 * 8.0) as usize).min(7);
            bins[bin].0 += b / (r + b);
            bins[bin].1 += 1;
        }
    }
    for (i, (sum, count)) in bins.iter().enumerate() {
        assert!(*count > 20, "bin {i}: {count} pixels");
        let n_y = -0.8 + 1.6 * (i as f64 + 0.5) / 8.0;
        let mean = sum / *count as f64;
        let want = f64::midpoint(1.0, n_y);
        assert!(
            (mean - want).abs() < 0.06,
            "n_y {n_y:.2}: blue share {mean:.3}, want {want:.3}"
        );
    }

    // (b) A homogeneous black slab 16 world units deep, opacity 0.1 per unit, in front of a
    // white background: the mean transmitted light is 0.9^16.
    let slab = volume(16, |_| 10.0);
    let white = EnvironmentMap::from_fn(8, 4, |_| [1.0; 3]);
    let (mut renderer, params) = scene(
        &gpu,
        &slab,
        &preset([0.0; 3], 0.1, [1.0; 3]),
        &white,
        32,
        3.0,
    );
    let image = renderer
        .render_path_traced(&params, &trace(64, 4, 2))
        .unwrap();
    let mean = rgb(&image).iter().map(|p| p[1]).sum::<f64>() / (32.0 * 32.0);
    let want = 0.9f64.powi(16);
    assert!(
        (mean - want).abs() < 0.03 * want + 0.005,
        "transmitted {mean:.4}, want {want:.4}"
    );
    // The clip box the ray caster uses: half the depth clipped away lets 0.9^8 through.
    let clipped = RenderParams {
        clip: ClipBox {
            min: [0.0, 0.0, 0.5],
            max: [1.0; 3],
        },
        ..params
    };
    let image = renderer
        .render_path_traced(&clipped, &trace(64, 4, 3))
        .unwrap();
    let mean = rgb(&image).iter().map(|p| p[1]).sum::<f64>() / (32.0 * 32.0);
    let want = 0.9f64.powi(8);
    assert!(
        (mean - want).abs() < 0.03 * want + 0.005,
        "clipped: transmitted {mean:.4}, want {want:.4}"
    );
}

#[test]
fn an_albedo_one_medium_under_a_uniform_sky_is_as_bright_as_it_and_converges() {
    let Some(gpu) =
        test_gpu("an_albedo_one_medium_under_a_uniform_sky_is_as_bright_as_it_and_converges")
    else {
        return;
    };
    // (c) The white furnace: a soft white ball (opacity 0.3 per unit, albedo 1) under a
    // uniform environment of radiance 0.8, on a background of the same radiance.
    let ball = volume(24, |p| (9.0 - p.length()) as f32);
    let uniform = EnvironmentMap::from_fn(8, 4, |_| [0.8; 3]);
    let (mut renderer, params) = scene(
        &gpu,
        &ball,
        &preset([1.0; 3], 0.3, [0.8; 3]),
        &uniform,
        24,
        1.5,
    );
    let image = renderer
        .render_path_traced(&params, &trace(32, 64, 3))
        .unwrap();
    let values: Vec<f64> = rgb(&image).iter().map(|p| p[0]).collect();
    let max = values.iter().copied().fold(0.0, f64::max);
    // The mean over the ball's disc (radius 9 of the box's bounding radius 12√3, zoom 1.5,
    // 12 px half-size: 7.8 px), well inside it.
    let disc: Vec<f64> = values
        .iter()
        .enumerate()
        .filter(|(k, _)| {
            let (x, y) = ((k % 24) as f64 - 11.5, (k / 24) as f64 - 11.5);
            x * x + y * y < 5.0 * 5.0
        })
        .map(|(_, v)| *v)
        .collect();
    assert!(disc.len() > 50, "{} pixels on the disc", disc.len());
    let mean = disc.iter().sum::<f64>() / disc.len() as f64;
    // Nothing absorbs: the expected radiance is the sky's 0.8 everywhere (less what paths cut
    // off after 64 scatterings would have brought). Next-event estimates add up along a path,
    // so one path may bring back more than 0.8; their mean may not.
    assert!(
        (0.785..=0.805).contains(&mean),
        "mean {mean:.4}: the medium makes or loses light"
    );
    assert!(max < 1.0, "brightest pixel {max:.4}");

    // (d) The error against a 4096-path reference falls like 1/√N.
    let sphere = volume(24, |p| (9.0 - p.length()) as f32);
    let blue_over_red = EnvironmentMap::from_fn(64, 32, |d| {
        if d[1] > 0.0 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        }
    });
    let (mut renderer, params) = scene(
        &gpu,
        &sphere,
        &preset([1.0; 3], 1.0, [0.0; 3]),
        &blue_over_red,
        16,
        1.5,
    );
    let reference = rgb(&renderer
        .render_path_traced(&params, &trace(4096, 8, 10))
        .unwrap());
    let mut error = |samples: u32| {
        let image = rgb(&renderer
            .render_path_traced(&params, &trace(samples, 8, 20))
            .unwrap());
        let squares: f64 = image
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a[2] - b[2]).powi(2) + (a[0] - b[0]).powi(2))
            .sum();
        (squares / image.len() as f64).sqrt()
    };
    let (e16, e64, e256) = (error(16), error(64), error(256));
    assert!(
        (1.5..3.0).contains(&(e16 / e64)) && (2.8..6.0).contains(&(e16 / e256)),
        "RMS errors {e16:.4} (16), {e64:.4} (64), {e256:.4} (256): not 1/√N"
    );
}

#[test]
fn an_area_light_lights_a_lambertian_sphere_by_the_cosine_law_and_a_slab_shadows_it() {
    let Some(gpu) = test_gpu(
        "an_area_light_lights_a_lambertian_sphere_by_the_cosine_law_and_a_slab_shadows_it",
    ) else {
        return;
    };
    // (e) The opaque white sphere of radius 12 in a black environment, lit by a disc 10° wide
    // from the camera's right (+x), 20 bounding radii away, intensity 1.
    let (radius, dims) = (12.0, 32);
    let sphere = volume(dims, |p| (radius - p.length()) as f32);
    let black = EnvironmentMap::from_fn(8, 4, |_| [0.0; 3]);
    let (size, zoom) = (64, 2.0);
    // Opaque from the value 0.05 on: paths meet the surface within a twentieth of a voxel.
    let mut sharp = preset([1.0; 3], 1.0, [0.0; 3]);
    sharp.tf1d.opacity[2] = OpacityNode::linear(0.05, 1.0);
    let (mut renderer, params) = scene(&gpu, &sphere, &sharp, &black, size, zoom);
    let light = AreaLight {
        enabled: true,
        intensity: 1.0,
        azimuth_deg: 90.0,
        elevation_deg: 0.0,
        size_deg: 10.0,
        distance: 20.0,
        ..AreaLight::default()
    };
    let lit = PathTrace {
        light: Some(light),
        ..trace(64, 4, 5)
    };
    let image = rgb(&renderer.render_path_traced(&params, &lit).unwrap());
    // The reference: at the surface point p = 12 n, a small disc of radiance L = 1 / sin²5°
    // and radius R at distance d gives E = π L R² / (d² + R²) · cos θ; the surface shows E / π.
    let box_radius = 0.5 * (3.0f64).sqrt() * dims as f64;
    let light_distance = 20.0 * box_radius;
    let half_angle = 5f64.to_radians();
    let light_radius = light_distance * half_angle.tan();
    let radiance = 1.0 / half_angle.sin().powi(2);
    let light_at = DVec3::new(light_distance, 0.0, 0.0);
    let disc = disc_px(dims, size, zoom, radius);
    let centre = f64::from(size) / 2.0;
    // Per bin of n_x: (Σ rendered, Σ reference, pixels).
    let mut bins = [(0.0f64, 0.0f64, 0usize); 8];
    for (k, [r, g, b]) in image.iter().copied().enumerate() {
        let x = ((k % size as usize) as f64 + 0.5 - centre) / disc;
        let y = -((k / size as usize) as f64 + 0.5 - centre) / disc;
        if x * x + y * y >= 0.8 * 0.8 {
            continue;
        }
        assert!(
            (r - g).abs() < 1.5 / 255.0 && (g - b).abs() < 1.5 / 255.0,
            "a white light"
        );
        let n = DVec3::new(x, y, (1.0 - x * x - y * y).sqrt());
        let to_light = light_at - radius * n;
        let d2 = to_light.length_squared();
        let cos = n.dot(to_light.normalize()).max(0.0);
        let want = radiance * light_radius.powi(2) / (d2 + light_radius.powi(2)) * cos;
        let bin = (((x + 0.8) / 1.6 * 8.0) as usize).min(7);
        bins[bin].0 += g;
        bins[bin].1 += want;
        bins[bin].2 += 1;
    }
    for (i, (got, want, count)) in bins.iter().enumerate() {
        assert!(*count > 20, "bin {i}: {count} pixels");
        let (got, want) = (got / *count as f64, want / *count as f64);
        let n_x = -0.8 + 1.6 * (i as f64 + 0.5) / 8.0;
        assert!(
            (got - want).abs() < 0.01 + 0.03 * want,
            "n_x {n_x:.2}: {got:.3}, want {want:.3}"
        );
    }

    // (f) The same light through a black slab (opacity 0.1 per unit) standing between it and
    // a white sphere: the lit side is darkened by the slab's transmittance 0.9^L. The slab is
    // two voxels of 5 among 0s; with trilinear reconstruction and the TF's ramp from 0 to 0.5
    // its opacity spans L = 2 − 1 + 2 · 0.9 + 2 · 0.05 = 2.9 units along x. The sphere is 20 at
    // its surface, rising inwards; the TF is black and 0.1 below 15, white and opaque from 19.
    let dims = 40;
    let with_slab = |slab: bool| {
        volume(dims, move |p| {
            if slab && (14.0..16.0).contains(&p.x) {
                return 5.0;
            }
            (20.0 + 20.0 * (radius - p.length())).clamp(0.0, 40.0) as f32
        })
    };
    let mut two_materials = preset([1.0; 3], 1.0, [0.0; 3]);
    two_materials.tf1d.opacity = vec![
        OpacityNode::linear(-40.0, 0.0),
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(0.5, 0.1),
        OpacityNode::linear(15.0, 0.1),
        OpacityNode::linear(19.0, 1.0),
        OpacityNode::linear(40.0, 1.0),
    ];
    two_materials.tf1d.colors = vec![
        ColorNode {
            x: 15.0,
            rgb: [0.0; 3],
        },
        ColorNode {
            x: 19.0,
            rgb: [1.0; 3],
        },
    ];
    let lit_share = |slab: bool| {
        let (mut renderer, params) = scene(&gpu, &with_slab(slab), &two_materials, &black, 32, 2.5);
        let image = rgb(&renderer.render_path_traced(&params, &lit).unwrap());
        // The lit half of the sphere's disc (n_x from 0.3 to 0.8).
        let disc = disc_px(dims, 32, 2.5, radius);
        let (sum, count) = image
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                let x = ((k % 32) as f64 + 0.5 - 16.0) / disc;
                let y = -((k / 32) as f64 + 0.5 - 16.0) / disc;
                (0.3..0.8).contains(&x) && x * x + y * y < 0.8 * 0.8
            })
            .fold((0.0, 0usize), |(s, c), (_, p)| (s + p[1], c + 1));
        assert!(count > 30, "{count} lit pixels");
        sum / count as f64
    };
    let (open, shadowed) = (lit_share(false), lit_share(true));
    assert!(open > 0.3, "the lit side shows {open:.3}");
    let want = 0.9f64.powf(2.9);
    assert!(
        (shadowed / open - want).abs() < 0.025,
        "behind the slab {shadowed:.3} of {open:.3}: {:.3}, want {want:.3}",
        shadowed / open
    );
}

#[test]
fn a_small_sun_in_the_environment_lights_a_lambertian_sphere_by_the_cosine_law() {
    let Some(gpu) =
        test_gpu("a_small_sun_in_the_environment_lights_a_lambertian_sphere_by_the_cosine_law")
    else {
        return;
    };
    // (g) A black sky but for a sun 20° across, of radiance 1 / sin²10°: the white Lambertian
    // sphere shows E(n) / π, the irradiance summed over the map's texels by brute force (about
    // n·sun). Drawing directions towards the sun (next-event estimation) is what makes 16
    // paths per pixel enough. First the sun towards +x on the horizon; then 40° up, the map
    // turned by −90° about up, which brings it in front (+z): the drawn directions must be
    // turned back into the scene as the look-ups are.
    let half_angle = 10f64.to_radians();
    let radiance = (1.0 / half_angle.sin().powi(2)) as f32;
    let (radius, dims, size, zoom) = (12.0, 32, 48, 2.0);
    let sphere = volume(dims, |p| (radius - p.length()) as f32);
    let mut sharp = preset([1.0; 3], 1.0, [0.0; 3]);
    sharp.tf1d.opacity[2] = OpacityNode::linear(0.05, 1.0);
    let disc = disc_px(dims, size, zoom, radius);
    let centre = f64::from(size) / 2.0;
    for (sun_at, rotation_deg) in [(DVec3::X, 0.0), (DVec3::new(0.766, 0.643, 0.0), -90.0)] {
        let sun = EnvironmentMap::from_fn(256, 128, |d| {
            if DVec3::from_array(d).normalize().dot(sun_at) > half_angle.cos() {
                [radiance; 3]
            } else {
                [0.0; 3]
            }
        });
        let (mut renderer, params) = scene(&gpu, &sphere, &sharp, &sun, size, zoom);
        let params = RenderParams {
            environment: Some(EnvironmentParams {
                strength: 1.0,
                rotation_deg,
                follow_camera: false,
            }),
            ..params
        };
        let image = rgb(&renderer
            .render_path_traced(&params, &trace(16, 4, 6))
            .unwrap());
        // The map's texels as the scene sees them: turned by the rotation about up.
        let turn = DMat3::from_rotation_y(rotation_deg.to_radians());
        let sun_texels: Vec<(DVec3, f64)> = (0..128)
            .flat_map(|y| (0..256).map(move |x| (x, y)))
            .filter(|&(x, y)| sun.texel(x, y)[0] > 0.0)
            .map(|(x, y)| {
                (
                    turn * DVec3::from_array(texel_direction(x, y, 256, 128)),
                    f64::from(radiance) * texel_solid_angle(y, 256, 128),
                )
            })
            .collect();
        let shows = |n: DVec3| {
            sun_texels
                .iter()
                .map(|(d, power)| power * n.dot(*d).max(0.0))
                .sum::<f64>()
                / std::f64::consts::PI
        };
        // Per bin of the reference in [0.2, 0.8): (Σ rendered, Σ reference, pixels).
        let mut bins = [(0.0f64, 0.0f64, 0usize); 6];
        let mut squares = 0.0;
        for (k, [_, g, _]) in image.iter().copied().enumerate() {
            let x = ((k % size as usize) as f64 + 0.5 - centre) / disc;
            let y = -((k / size as usize) as f64 + 0.5 - centre) / disc;
            if x * x + y * y >= 0.8 * 0.8 {
                continue;
            }
            let want = shows(DVec3::new(x, y, (1.0 - x * x - y * y).sqrt()));
            if !(0.2..0.8).contains(&want) {
                continue;
            }
            let bin = (((want - 0.2) / 0.1) as usize).min(5);
            bins[bin].0 += g;
            bins[bin].1 += want;
            bins[bin].2 += 1;
            squares += (g - want).powi(2);
        }
        let pixels: usize = bins.iter().map(|b| b.2).sum();
        for (got, want, count) in bins {
            assert!(count > 5, "turned {rotation_deg}°: {count} pixels");
            let (got, want) = (got / count as f64, want / count as f64);
            assert!(
                (got - want).abs() < 0.01 + 0.02 * want,
                "turned {rotation_deg}°: shows {got:.3}, want {want:.3}"
            );
        }
        // Each pixel near its value already. Without drawing towards the sun a scattering
        // finds it once in 30 tries: 16 paths leave clipped fireflies on black, and the bins
        // come out a quarter too dark.
        let rms = (squares / pixels as f64).sqrt();
        assert!(
            rms < 0.08,
            "turned {rotation_deg}°: RMS error per pixel {rms:.3} at 16 paths"
        );
    }
}

#[test]
fn the_2d_tf_classifies_path_traced_frames() {
    let Some(gpu) = test_gpu("the_2d_tf_classifies_path_traced_frames") else {
        return;
    };
    // (h) The soft white ball under the blue-over-red sky, classified by the 1D TF and by a 2D
    // TF whose every gradient row is that TF: the same picture up to the paths' noise. A 2D TF
    // opaque only where |∇| > 2 (the ball's gradient is 1 everywhere) shows nothing.
    let ball = volume(24, |p| (9.0 - p.length()) as f32);
    let blue_over_red = EnvironmentMap::from_fn(64, 32, |d| {
        if d[1] > 0.0 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        }
    });
    let soft = preset([1.0; 3], 0.3, [0.0; 3]);
    let (mut renderer, params) = scene(&gpu, &ball, &soft, &blue_over_red, 24, 1.5);
    let lut = Recipe::new(&ball, &soft, Technique::Post).lut;
    let rows = |opaque_above: f64| Table2d {
        domain: Domain2d {
            value: lut.range,
            gradient: [0.0, 4.0],
        },
        width: lut.len(),
        height: 8,
        depth: 1,
        third_range: [0.0, 1.0],
        axis: voltf_core::tf::two_d::Axis::GradientMagnitude,
        third: None,
        rgba: (0..8)
            .flat_map(|j| {
                let g = 0.5 * (j as f64 + 0.5);
                lut.rgba
                    .iter()
                    .map(move |t| [t[0], t[1], t[2], if g > opaque_above { t[3] } else { 0.0 }])
            })
            .collect(),
    };
    let mean = |image: &Image| {
        let p = rgb(image);
        let n = p.len() as f64;
        [0, 2].map(|c| p.iter().map(|v| v[c]).sum::<f64>() / n)
    };
    let trace = trace(64, 8, 4);
    let one_d = mean(&renderer.render_path_traced(&params, &trace).unwrap());
    let tf2d = RenderParams {
        technique: Technique::Tf2d,
        ..params
    };
    renderer.set_tf2d(&rows(-1.0)).unwrap();
    let two_d = mean(&renderer.render_path_traced(&tf2d, &trace).unwrap());
    for c in 0..2 {
        assert!(
            one_d[c] > 0.05 && (one_d[c] - two_d[c]).abs() < 0.04 * one_d[c],
            "channel {c}: 1D TF {:.4}, 2D TF {:.4}",
            one_d[c],
            two_d[c]
        );
    }
    renderer.set_tf2d(&rows(2.0)).unwrap();
    let steep_only = mean(&renderer.render_path_traced(&tf2d, &trace).unwrap());
    assert!(
        steep_only.iter().all(|&v| v < 1e-3),
        "a 2D TF opaque only above |∇| = 2 shows {steep_only:?}"
    );
}
