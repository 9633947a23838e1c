//! Volumetric shadows and ambient occlusion against hand-derived references: a homogeneous
//! slab dims a lit plane by exp(−σL); a sphere's shadow on a plane has the sphere's centre and
//! radius and leaves the rest of the plane lit; a one-voxel wall, across the light or along it,
//! lets no light through; the bottom of a narrow pit is more occluded than an open floor, and
//! empty space is not occluded at all.
//!
//! Every scene is an emitting plane (white, partly transparent) seen edge-on or from below, with
//! black occluders: a pixel of the plane is its emission times the light reaching it, so the
//! ratio of a frame with shadows to the same frame without is the light's transmittance.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::preset::{Preset, Projection};
use voltf_core::tf::{ColorNode, OpacityNode};
use voltf_core::{Volume, VoxelData};
use voltf_render::glam::{DVec3, DVec4};
use voltf_render::{
    GpuContext, Image, Light, Occlusion, OrbitCamera, Placement, Recipe, RenderParams, Renderer,
    Shadows, Technique, View,
};
use voltf_tests::gpu::{TestGpu, test_gpu};

const SIZE: u32 = 160;

/// Plane voxels.
const PLANE: u8 = 100;
/// Occluder voxels: above the plane's value, so the plane's edge to empty space does not pass
/// through the occluders' opacity.
const OCCLUDER: u8 = 200;

fn volume(dims: [usize; 3], value: impl Fn(usize, usize, usize) -> u8) -> Arc<Volume> {
    let mut data = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                data.push(value(x, y, z));
            }
        }
    }
    Arc::new(Volume::new("shadow scene", dims, [1.0; 3], VoxelData::U8(data)).unwrap())
}

/// Occluders black with opacity `occluder_alpha` per unit distance, the plane white with
/// `plane_alpha`, empty space clear; post-classification at a step of one voxel, no jitter,
/// orthographic.
fn preset(occluder_alpha: f64, plane_alpha: f64) -> Preset {
    let mut preset = Preset {
        value_range: Some([0.0, 255.0]),
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(55.0, 0.0),
        OpacityNode::linear(65.0, plane_alpha),
        OpacityNode::linear(135.0, plane_alpha),
        OpacityNode::linear(145.0, 0.0),
        OpacityNode::linear(155.0, 0.0),
        OpacityNode::linear(165.0, occluder_alpha),
        OpacityNode::linear(255.0, occluder_alpha),
    ];
    preset.tf1d.colors = vec![
        ColorNode {
            x: 0.0,
            rgb: [1.0; 3],
        },
        ColorNode {
            x: 145.0,
            rgb: [1.0; 3],
        },
        ColorNode {
            x: 155.0,
            rgb: [0.0; 3],
        },
        ColorNode {
            x: 255.0,
            rgb: [0.0; 3],
        },
    ];
    preset.render.technique = Technique::Post;
    preset.render.step = 1.0;
    preset.render.jitter = Some(false);
    preset.render.projection = Projection::Orthographic;
    preset
}

/// A plane at y 6–8 across the volume and, with `with_sphere`, a sphere of `radius` voxels
/// around `centre` (voxel indices) above it.
fn sphere_scene(dims: [usize; 3], centre: [f64; 3], radius: f64, with_sphere: bool) -> Arc<Volume> {
    volume(dims, move |x, y, z| {
        let d = DVec3::new(x as f64, y as f64, z as f64) - DVec3::from_array(centre);
        if (6..=8).contains(&y) {
            PLANE
        } else if with_sphere && d.length() <= radius {
            OCCLUDER
        } else {
            0
        }
    })
}

/// Seen from below.
const FROM_BELOW: OrbitCamera = OrbitCamera {
    azimuth_deg: 0.0,
    elevation_deg: -90.0,
    zoom: 2.0,
    pan: [0.0; 2],
};

/// A scene on one renderer: frames with and without shadows.
struct Scene {
    renderer: Renderer,
    volume: Arc<Volume>,
    params: RenderParams,
}

impl Scene {
    fn new(gpu: &TestGpu, volume: Arc<Volume>, preset: &Preset, camera: OrbitCamera) -> Self {
        let context = GpuContext::new(
            gpu.device.clone(),
            gpu.queue.clone(),
            voltf_render::RendererOptions::default(),
        );
        let view = View {
            camera,
            size: [SIZE, SIZE],
        };
        let recipe = Recipe::new(&volume, preset, Technique::Post);
        let mut renderer = context.renderer(&volume).unwrap();
        renderer.set_tf_lut(&recipe.lut).unwrap();
        Self {
            renderer,
            volume,
            params: recipe.params(&view),
        }
    }

    fn frame(&mut self, light: [f64; 3], shadows: Option<Shadows>) -> Image {
        self.renderer
            .render(&RenderParams {
                light: Light::Fixed { direction: light },
                shadows,
                ..self.params
            })
            .unwrap()
    }

    /// The pixel showing the voxel-index position `index` (voxel centres at integers).
    fn pixel_of(&self, index: DVec3) -> (u32, u32) {
        let dims = self.volume.dims().map(|d| d as f64);
        let world = index + DVec3::splat(0.5) - DVec3::from_array(dims) * 0.5;
        let frame = self.params.camera.matrices(
            dims,
            &Placement::of(&self.volume),
            1.0,
            self.params.projection,
        );
        let clip = frame.clip_from_view * frame.view_from_world * DVec4::from((world, 1.0));
        let ndc = clip.truncate() / clip.w;
        let x = (ndc.x + 1.0) * 0.5 * f64::from(SIZE);
        let y = (1.0 - ndc.y) * 0.5 * f64::from(SIZE);
        (x.floor() as u32, y.floor() as u32)
    }
}

fn red(image: &Image, (x, y): (u32, u32)) -> f64 {
    f64::from(image.pixel(x, y)[0])
}

const HARD: Shadows = Shadows {
    strength: 1.0,
    softness: 0.0,
};

#[test]
fn a_slab_dims_the_plane_by_its_transmittance() {
    let Some(gpu) = test_gpu("a_slab_dims_the_plane_by_its_transmittance") else {
        return;
    };
    // A plane at y 6–9 across the volume; a slab of 16 voxels at y 30–45 over the half x < 24.
    let (slab_lo, slab_len) = (30usize, 16u32);
    let volume = volume([48, 64, 24], |x, y, _| {
        if (6..=9).contains(&y) {
            PLANE
        } else if x < 24 && (slab_lo..slab_lo + slab_len as usize).contains(&y) {
            OCCLUDER
        } else {
            0
        }
    });
    let a = 0.05;
    // Seen edge-on along −z, lit from straight above.
    let camera = OrbitCamera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        zoom: 1.5,
        pan: [0.0; 2],
    };
    let mut scene = Scene::new(&gpu, volume, &preset(a, 0.08), camera);
    let lit = scene.frame([0.0, -1.0, 0.0], Some(HARD));
    let unlit = scene.frame([0.0, -1.0, 0.0], None);
    // σ = −ln(1 − a) per unit distance, L = 16 world units.
    let sigma = -(1.0f64 - a).ln();
    let expected = (-sigma * f64::from(slab_len)).exp();
    for z in [8.0, 12.0, 16.0] {
        let under = scene.pixel_of(DVec3::new(10.0, 7.5, z));
        let beside = scene.pixel_of(DVec3::new(37.0, 7.5, z));
        let ratio = red(&lit, under) / red(&lit, beside);
        assert!(
            (ratio / expected - 1.0).abs() <= 0.02,
            "the plane under the slab is {ratio:.4} of the plane beside it, expected \
             exp(−σL) = {expected:.4}"
        );
        // Without shadows both halves are alike.
        let off = red(&unlit, under) / red(&unlit, beside);
        assert!(
            (off - 1.0).abs() <= 0.01,
            "unshadowed halves differ: {off:.4}"
        );
    }
}

/// The plane points (x, z) on a grid of `step` voxels within `half` of `centre`, and the ratio
/// of the frame to the reference frame at each.
fn plane_ratios(
    scene: &Scene,
    lit: &Image,
    unlit: &Image,
    plane_y: f64,
    centre: [f64; 2],
    half: f64,
    step: f64,
) -> Vec<([f64; 2], f64)> {
    let n = (2.0 * half / step) as i32;
    let mut out = Vec::new();
    for i in 0..=n {
        for k in 0..=n {
            let x = centre[0] - half + f64::from(i) * step;
            let z = centre[1] - half + f64::from(k) * step;
            let pixel = scene.pixel_of(DVec3::new(x, plane_y, z));
            let off = red(unlit, pixel);
            assert!(
                off > 40.0,
                "the plane at ({x}, {z}) is dark without shadows"
            );
            out.push(([x, z], red(lit, pixel) / off));
        }
    }
    out
}

#[test]
fn a_sphere_casts_its_geometric_shadow() {
    let Some(gpu) = test_gpu("a_sphere_casts_its_geometric_shadow") else {
        return;
    };
    let (centre, radius) = ([32.0, 30.0, 32.0], 6.0);
    let scene_volume = |with_sphere| sphere_scene([64, 48, 64], centre, radius, with_sphere);
    // Seen from below; the light travels along −y.
    let camera = FROM_BELOW;
    let tf = preset(1.0, 0.15);
    let mut scene = Scene::new(&gpu, scene_volume(true), &tf, camera);
    let lit = scene.frame([0.0, -1.0, 0.0], Some(HARD));
    // The plane alone, shadowing only itself.
    let unlit =
        Scene::new(&gpu, scene_volume(false), &tf, camera).frame([0.0, -1.0, 0.0], Some(HARD));
    let step = 0.25;
    let ratios = plane_ratios(
        &scene,
        &lit,
        &unlit,
        7.0,
        [centre[0], centre[2]],
        14.0,
        step,
    );
    let shadowed: Vec<[f64; 2]> = ratios
        .iter()
        .filter(|(_, r)| *r < 0.5)
        .map(|(p, _)| *p)
        .collect();
    let area = shadowed.len() as f64 * step * step;
    let measured_radius = (area / std::f64::consts::PI).sqrt();
    let n = shadowed.len().max(1) as f64;
    let cx = shadowed.iter().map(|p| p[0]).sum::<f64>() / n;
    let cz = shadowed.iter().map(|p| p[1]).sum::<f64>() / n;
    // The sphere's silhouette: the voxels within 6 of the centre, whose surface the TF puts
    // where the trilinear value crosses 160 — 0.2 of a voxel past the last voxel inside.
    let expected_radius = radius + 0.2;
    assert!(
        (measured_radius - expected_radius).abs() <= 1.0,
        "shadow radius {measured_radius:.2} voxels, the sphere's {expected_radius:.2}"
    );
    assert!(
        (cx - centre[0]).hypot(cz - centre[2]) <= 1.0,
        "shadow centre ({cx:.2}, {cz:.2}), the sphere's ({}, {})",
        centre[0],
        centre[2]
    );
    // Outside the shadow (beyond a voxel of its edge plus the edge's interpolation) the plane
    // is unshadowed.
    for ([x, z], ratio) in &ratios {
        let d = (x - centre[0]).hypot(z - centre[2]);
        if d > expected_radius + 1.5 {
            assert!(
                *ratio > 0.97,
                "the plane at ({x}, {z}), {d:.1} voxels from the shadow's centre, gets only \
                 {ratio:.3} of its light"
            );
        }
        if d < expected_radius - 1.5 {
            assert!(*ratio < 0.05, "inside the shadow at ({x}, {z}): {ratio:.3}");
        }
    }
    // Translucency: with forward scattering the light spreads into the shadow's rim and the
    // rim's light spreads out, so just inside the edge is brighter and just outside darker.
    let soft = scene.frame(
        [0.0, -1.0, 0.0],
        Some(Shadows {
            strength: 1.0,
            softness: 1.0,
        }),
    );
    let soft_ratios = plane_ratios(
        &scene,
        &soft,
        &unlit,
        7.0,
        [centre[0], centre[2]],
        14.0,
        step,
    );
    let ring_mean = |ratios: &[([f64; 2], f64)], lo: f64, hi: f64| {
        let ring: Vec<f64> = ratios
            .iter()
            .filter(|([x, z], _)| {
                let d = (x - centre[0]).hypot(z - centre[2]);
                (lo..hi).contains(&d)
            })
            .map(|(_, r)| *r)
            .collect();
        ring.iter().sum::<f64>() / ring.len().max(1) as f64
    };
    let (inside_hard, inside_soft) = (
        ring_mean(&ratios, expected_radius - 2.0, expected_radius - 1.0),
        ring_mean(&soft_ratios, expected_radius - 2.0, expected_radius - 1.0),
    );
    let (outside_hard, outside_soft) = (
        ring_mean(&ratios, expected_radius + 1.0, expected_radius + 2.0),
        ring_mean(&soft_ratios, expected_radius + 1.0, expected_radius + 2.0),
    );
    assert!(
        inside_soft > inside_hard + 0.1,
        "inside the rim: soft {inside_soft:.3}, hard {inside_hard:.3}"
    );
    assert!(
        outside_soft < outside_hard - 0.05,
        "outside the rim: soft {outside_soft:.3}, hard {outside_hard:.3}"
    );
}

#[test]
fn a_one_voxel_wall_lets_no_light_through() {
    let Some(gpu) = test_gpu("a_one_voxel_wall_lets_no_light_through") else {
        return;
    };
    // Wall A: one voxel at y = 30 over x < 24, across the light. Wall B: one voxel at x = 30
    // from y = 16 up, along the light's main direction, crossed at a slant.
    let scene_volume = |with_walls: bool| {
        volume([48, 48, 32], move |x, y, _| {
            if (6..=8).contains(&y) {
                PLANE
            } else if with_walls && ((y == 30 && x < 24) || (x == 30 && y >= 16)) {
                OCCLUDER
            } else {
                0
            }
        })
    };
    // Seen edge-on along −z (the walls' own edges, which the plane's value band lines, are at
    // other heights than the plane).
    let camera = OrbitCamera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        zoom: 1.6,
        pan: [0.0; 2],
    };
    let tf = preset(1.0, 0.3);
    let mut scene = Scene::new(&gpu, scene_volume(true), &tf, camera);
    let mut reference = Scene::new(&gpu, scene_volume(false), &tf, camera);
    let plane_y = 7.0;
    for light in [[0.0, -1.0, 0.0], [0.5, -1.0, 0.3]] {
        let lit = scene.frame(light, Some(HARD));
        // The plane alone, shadowing only itself.
        let unlit = reference.frame(light, Some(HARD));
        let d = DVec3::from_array(light);
        // Back from a plane point towards the light to height y: the point there.
        let towards_light = |x: f64, z: f64, y: f64| {
            let t = (y - plane_y) / -d.y;
            (x - t * d.x, z - t * d.z)
        };
        // Whether the light reaching (x, plane_y, z) crosses a wall well inside it: five or
        // more voxels from the geometric shadow's edge, which the sweep's bilinear resampling
        // blurs by about ½·√(slices) texels under a slanted light.
        let behind_wall = |x: f64, z: f64| {
            let (xa, za) = towards_light(x, z, 30.0);
            let behind_a = (6.0..=18.0).contains(&xa) && (0.0..=31.0).contains(&za);
            let behind_b = d.x > 0.0 && {
                let y_cross = plane_y + (x - 30.0) / d.x * -d.y;
                let (_, zb) = towards_light(x, z, y_cross);
                (26.0..=46.0).contains(&y_cross) && (0.0..=31.0).contains(&zb)
            };
            behind_a || behind_b
        };
        let mut checked = 0;
        for i in 2..46 {
            let x = f64::from(i);
            // The edge-on pixel composites the plane from z = 31 back; nearly all of it comes
            // from its first dozen voxels, which must all lie behind a wall.
            if !(20..32).all(|k| behind_wall(x, f64::from(k))) {
                continue;
            }
            let pixel = scene.pixel_of(DVec3::new(x, plane_y, 31.0));
            let (on, off) = (red(&lit, pixel), red(&unlit, pixel));
            assert!(off > 100.0, "the plane at x = {x} is dark without walls");
            // ≤ 1 % of the light, plus one 8-bit level of rounding.
            assert!(
                on <= 0.01 * off + 1.0,
                "light {light:?}: behind the wall at x = {x} the plane keeps {on} of {off} \
                 levels"
            );
            checked += 1;
        }
        assert!(
            checked >= 10,
            "light {light:?}: only {checked} points behind the walls"
        );
    }
}

/// The built occlusion grid, read back.
fn occlusion_grid(gpu: &TestGpu, renderer: &Renderer) -> (Vec<f32>, [u32; 3]) {
    let (buffer, dims) = renderer.lighting().occlusion_grid().unwrap();
    read_grid(gpu, buffer, dims)
}

fn read_grid(gpu: &TestGpu, buffer: &wgpu::Buffer, dims: [u32; 3]) -> (Vec<f32>, [u32; 3]) {
    let size = buffer.size();
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("occlusion readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    gpu.queue.submit([encoder.finish()]);
    staging
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.unwrap());
    gpu.wait();
    let values =
        bytemuck::cast_slice::<u8, f32>(&staging.slice(..).get_mapped_range().unwrap()).to_vec();
    (values, dims)
}

#[test]
fn a_pit_is_more_occluded_than_an_open_floor() {
    let Some(gpu) = test_gpu("a_pit_is_more_occluded_than_an_open_floor") else {
        return;
    };
    // A floor below y = 12 with a pit 4 × 4 voxels wide and 8 deep at its centre.
    let pit = |x: usize, z: usize| (22..26).contains(&x) && (22..26).contains(&z);
    let floor = volume([48, 32, 48], |x, y, z| {
        if y < 12 && !(pit(x, z) && y >= 4) {
            OCCLUDER
        } else {
            0
        }
    });
    let empty = volume([48, 32, 48], |_, _, _| 0);
    let occlusion = Occlusion {
        radius_world: 6.0,
        strength: 1.0,
    };
    let mut openness = Vec::new();
    for volume in [floor, empty] {
        let mut scene = Scene::new(&gpu, volume, &preset(1.0, 0.3), OrbitCamera::default());
        scene
            .renderer
            .render(&RenderParams {
                occlusion: Some(occlusion),
                ..scene.params
            })
            .unwrap();
        openness.push(occlusion_grid(&gpu, &scene.renderer));
    }
    let (floor_grid, dims) = &openness[0];
    assert_eq!(
        *dims,
        [48, 32, 48],
        "the grid is at the volume's resolution"
    );
    let at = |grid: &[f32], [x, y, z]: [u32; 3]| grid[((z * dims[1] + y) * dims[0] + x) as usize];
    // The empty voxels just above the pit's bottom and just above the open floor.
    let bottom = at(floor_grid, [23, 4, 23]);
    let open = at(floor_grid, [8, 12, 8]);
    assert!(
        open >= 0.99,
        "a voxel on the open floor is occluded: openness {open}"
    );
    assert!(
        bottom < 0.5 * open,
        "the pit's bottom (openness {bottom}) is not darker than the open floor ({open})"
    );
    let (empty_grid, _) = &openness[1];
    let darkest = empty_grid.iter().copied().fold(f32::INFINITY, f32::min);
    assert!(
        darkest >= 1.0,
        "empty space is occluded: openness down to {darkest}"
    );
}

#[test]
fn shadows_off_reproduce_the_unshadowed_frame() {
    let Some(gpu) = test_gpu("shadows_off_reproduce_the_unshadowed_frame") else {
        return;
    };
    // Strength 0 takes nothing away: the frame equals the one without shadows (to rounding of
    // the two expressions), while strength 1 changes it.
    let volume = volume([40, 40, 40], |x, y, z| {
        let d = DVec3::new(x as f64, y as f64, z as f64) - DVec3::splat(20.0);
        if y < 8 {
            PLANE
        } else if d.length() < 8.0 {
            OCCLUDER
        } else {
            0
        }
    });
    let mut scene = Scene::new(&gpu, volume, &preset(0.5, 0.2), OrbitCamera::default());
    let light = [0.3, -1.0, 0.2];
    let off = scene.frame(light, None);
    let zero = scene.frame(
        light,
        Some(Shadows {
            strength: 0.0,
            softness: 0.0,
        }),
    );
    let full = scene.frame(light, Some(HARD));
    let worst = |a: &Image, b: &Image| {
        a.rgba8
            .iter()
            .zip(&b.rgba8)
            .map(|(p, q)| p.abs_diff(*q))
            .max()
            .unwrap_or(0)
    };
    assert!(worst(&off, &zero) <= 1, "strength 0 changed the frame");
    assert!(
        worst(&off, &full) > 40,
        "strength 1 did not darken the plane"
    );
}

#[test]
fn pre_classification_and_iso_surfaces_cast_shadows_too() {
    let Some(gpu) = test_gpu("pre_classification_and_iso_surfaces_cast_shadows_too") else {
        return;
    };
    // The sphere scene seen from below, the light along −y. Pre-classification with an
    // opaque occluder; then pre-integration where the occluder has no opacity of its own and
    // only an opaque iso-surface at 150 (crossed by the sphere's edge, not by the plane's)
    // stops the light.
    let (centre, radius) = ([24.0, 26.0, 24.0], 6.0);
    let scene_volume = |with_sphere| sphere_scene([48, 40, 48], centre, radius, with_sphere);
    let camera = FROM_BELOW;
    let iso = [voltf_core::tf::IsoSurface {
        value: 150.0,
        front: [0.0, 0.0, 0.0, 1.0],
        back: [0.0, 0.0, 0.0, 1.0],
        enabled: true,
    }];
    for technique in [Technique::Pre, Technique::Preintegrated] {
        let tf = preset(
            if technique == Technique::Pre {
                1.0
            } else {
                0.0
            },
            0.15,
        );
        let mut frames = Vec::new();
        for with_sphere in [true, false] {
            let mut scene = Scene::new(&gpu, scene_volume(with_sphere), &tf, camera);
            let lut = Recipe::new(&scene.volume, &tf, technique).lut;
            if technique == Technique::Pre {
                let volume = Arc::clone(&scene.volume);
                scene.renderer.set_preclassified(&volume, &lut).unwrap();
            } else {
                let table = voltf_core::preint::preintegrate(
                    &lut,
                    &iso,
                    &voltf_core::preint::PreintParams::new(
                        256,
                        lut.range,
                        scene.params.step_len_world,
                    ),
                )
                .unwrap();
                scene.renderer.set_preint_table(&table).unwrap();
                scene.renderer.set_iso_values(&[150.0]).unwrap();
            }
            scene.params.technique = technique;
            frames.push((scene.frame([0.0, -1.0, 0.0], Some(HARD)), scene));
        }
        let (lit, scene) = &frames[0];
        let (reference, _) = &frames[1];
        let ratio = |x: f64, z: f64| {
            let pixel = scene.pixel_of(DVec3::new(x, 7.0, z));
            red(lit, pixel) / red(reference, pixel).max(1.0)
        };
        let under = ratio(centre[0], centre[2]);
        let beside = ratio(centre[0] + radius + 4.0, centre[2]);
        assert!(
            under < 0.05,
            "{technique:?}: under the sphere {under:.3} of the light"
        );
        assert!(
            beside > 0.97,
            "{technique:?}: beside the sphere {beside:.3} of the light"
        );
    }
}
