//! The ray caster's queries: the visibility histogram (Correa & Ma 2011) against an
//! independent CPU ray march, and the probe on a sphere of known value and radius.
//!
//! The CPU march shares only the ray geometry with the renderer (each pixel centre unprojected
//! through the camera's own matrices, as a ray generator); sampling (trilinear between voxel
//! centres, clamped), the 1D TF look-up (linear between LUT texel centres), opacity correction,
//! front-to-back emission–absorption with early termination at 0.99, and the binning are
//! written here in f64.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use voltf_core::preset::{Preset, Projection};
use voltf_core::tf::{ColorNode, Lut1d, OpacityNode};
use voltf_core::{Volume, VoxelData};
use voltf_render::glam::{DVec3, DVec4};
use voltf_render::passes::query::{ProbeKind, VISIBILITY_BINS};
use voltf_render::scene::camera::world_from_volume;
use voltf_render::{OrbitCamera, Placement, Recipe, RenderParams, Renderer, Technique, View};
use voltf_tests::gpu::test_gpu;

const N: usize = 24;
const SIZE: u32 = 48;

/// A smooth field with a continuum of values: a blob on a gentle ramp, in [0, 1000].
fn blob_volume() -> Volume {
    let mut data = Vec::with_capacity(N * N * N);
    for z in 0..N {
        for y in 0..N {
            for x in 0..N {
                let c = |i: usize| (i as f64 - 11.5) / 6.0;
                let r2 = c(x).powi(2) + c(y).powi(2) + c(z).powi(2);
                let v = 850.0 * (-r2).exp() + 6.0 * x as f64;
                data.push(v as f32);
            }
        }
    }
    Volume::new("blob", [N; 3], [1.0; 3], VoxelData::F32(data)).unwrap()
}

fn post_preset(range: [f64; 2], opacity: Vec<OpacityNode>, unit: f64) -> Preset {
    let mut preset = Preset {
        value_range: Some(range),
        ..Preset::default()
    };
    preset.tf1d.opacity = opacity;
    preset.tf1d.colors = vec![ColorNode {
        x: range[0],
        rgb: [1.0; 3],
    }];
    preset.opacity_unit_distance = unit;
    preset.render.technique = Technique::Post;
    preset.render.shading.enabled = false;
    preset.render.jitter = Some(false);
    preset.render.projection = Projection::Orthographic;
    preset
}

/// The recipe's frame straight along an axis (azimuth 0, elevation 0).
fn axis_view() -> View {
    View {
        camera: OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        },
        size: [SIZE, SIZE],
    }
}

/// Trilinear reconstruction between voxel centres ((i + ½)/n in volume space), clamped.
fn trilinear(volume: &Volume, data: &[f32], p: DVec3) -> f64 {
    let dims = volume.dims();
    let mut i0 = [0usize; 3];
    let mut w = [0.0f64; 3];
    for a in 0..3 {
        let n = dims[a] as f64;
        let f = (p[a] * n - 0.5).clamp(0.0, n - 1.0);
        i0[a] = (f.floor() as usize).min(dims[a] - 1);
        w[a] = f - i0[a] as f64;
    }
    let at = |x: usize, y: usize, z: usize| {
        let x = x.min(dims[0] - 1);
        let y = y.min(dims[1] - 1);
        let z = z.min(dims[2] - 1);
        f64::from(data[(z * dims[1] + y) * dims[0] + x])
    };
    let mut v = 0.0;
    for (dz, wz) in [(0, 1.0 - w[2]), (1, w[2])] {
        for (dy, wy) in [(0, 1.0 - w[1]), (1, w[1])] {
            for (dx, wx) in [(0, 1.0 - w[0]), (1, w[0])] {
                v += wx * wy * wz * at(i0[0] + dx, i0[1] + dy, i0[2] + dz);
            }
        }
    }
    v
}

/// The LUT's opacity at `value`: linear between texel centres, clamped.
fn lut_alpha(lut: &Lut1d, value: f64) -> f64 {
    let n = lut.rgba.len();
    let u = (value - lut.range[0]) / (lut.range[1] - lut.range[0]);
    let f = (u * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
    let k0 = f.floor() as usize;
    let k1 = (k0 + 1).min(n - 1);
    let t = f - k0 as f64;
    f64::from(lut.rgba[k0][3]) * (1.0 - t) + f64::from(lut.rgba[k1][3]) * t
}

/// The CPU visibility histogram: per bin, Σ α·T over every pixel's samples, divided by the
/// pixel count.
fn cpu_visibility(
    volume: &Volume,
    lut: &Lut1d,
    params: &RenderParams,
    range: [f64; 2],
) -> Vec<f64> {
    let VoxelData::F32(data) = volume.data() else {
        panic!("an f32 volume");
    };
    let extent: [f64; 3] = std::array::from_fn(|a| volume.dims()[a] as f64 * volume.spacing()[a]);
    let [w, h] = params.size;
    let frame = params.camera.matrices(
        extent,
        &Placement::of(volume),
        f64::from(w) / f64::from(h),
        params.projection,
    );
    let world_from_clip = (frame.clip_from_view * frame.view_from_world).inverse();
    let volume_from_world = world_from_volume(extent).inverse();
    let step = params.step_len_world;
    let exponent = step / params.opacity_unit_distance;
    let mut bins = vec![0.0; VISIBILITY_BINS];
    for py in 0..h {
        for px in 0..w {
            let ndc_x = (f64::from(px) + 0.5) / f64::from(w) * 2.0 - 1.0;
            let ndc_y = 1.0 - (f64::from(py) + 0.5) / f64::from(h) * 2.0;
            let near = world_from_clip * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
            let far = world_from_clip * DVec4::new(ndc_x, ndc_y, 1.0, 1.0);
            let origin_world = near.truncate() / near.w;
            let dir_world = (far.truncate() / far.w - origin_world).normalize();
            let origin = volume_from_world.transform_point3(origin_world);
            let dir = volume_from_world.transform_vector3(dir_world);
            // The ray's span inside [0, 1]³.
            let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
            for a in 0..3 {
                if dir[a].abs() < 1e-20 {
                    if !(0.0..=1.0).contains(&origin[a]) {
                        t1 = -1.0;
                    }
                    continue;
                }
                let ta = -origin[a] / dir[a];
                let tb = (1.0 - origin[a]) / dir[a];
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
            }
            if t1 <= t0 {
                continue;
            }
            let steps = ((t1 - t0) / step).floor() as usize + 1;
            let mut opacity = 0.0;
            for k in 0..steps {
                let p = origin + dir * (t0 + k as f64 * step);
                let v = trilinear(volume, data, p);
                let a = lut_alpha(lut, v).clamp(0.0, 1.0);
                let alpha = if a >= 1.0 {
                    1.0
                } else {
                    1.0 - (1.0 - a).powf(exponent)
                };
                let contribution = alpha * (1.0 - opacity);
                let bin = ((v - range[0]) / (range[1] - range[0]) * VISIBILITY_BINS as f64)
                    .floor()
                    .clamp(0.0, (VISIBILITY_BINS - 1) as f64) as usize;
                bins[bin] += contribution;
                opacity += contribution;
                if opacity >= 0.99 {
                    break;
                }
            }
        }
    }
    let pixels = f64::from(w) * f64::from(h);
    bins.iter().map(|b| b / pixels).collect()
}

/// The visibility histogram of an axis-aligned orthographic view of a 24³ blob equals the CPU
/// ray march's: the totals within 1 %, the cumulative sums within 1 % of the total at every
/// bin, and 16-bin groups within 2 % of the largest group (f32 against f64, the fixed point's
/// 2⁻¹⁵ per sample, and samples whose value sits on a bin edge).
#[test]
fn visibility_matches_a_cpu_ray_march() {
    let Some(gpu) = test_gpu("visibility_matches_a_cpu_ray_march") else {
        return;
    };
    let volume = blob_volume();
    let range = volume.range();
    let preset = post_preset(
        [0.0, 1000.0],
        vec![
            OpacityNode::linear(0.0, 0.0),
            OpacityNode::linear(300.0, 0.1),
            OpacityNode::linear(1000.0, 0.9),
        ],
        1.0,
    );
    let recipe = Recipe::new(&volume, &preset, Technique::Post);
    let view = axis_view();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&recipe.lut).unwrap();
    let visibility = renderer.visibility(&recipe.params(&view), range).unwrap();
    assert_eq!(visibility.size_px, [SIZE, SIZE]);
    let cpu = cpu_visibility(&volume, &recipe.lut, &recipe.params(&view), range);
    let total_cpu: f64 = cpu.iter().sum();
    let total_gpu = visibility.total();
    assert!(total_cpu > 0.1, "the view is mostly empty: {total_cpu}");
    assert!(
        (total_gpu - total_cpu).abs() <= 0.01 * total_cpu,
        "total {total_gpu} on the GPU, {total_cpu} on the CPU"
    );
    let (mut cum_gpu, mut cum_cpu) = (0.0, 0.0);
    for (k, (g, c)) in visibility.bins.iter().zip(&cpu).enumerate() {
        cum_gpu += g;
        cum_cpu += c;
        assert!(
            (cum_gpu - cum_cpu).abs() <= 0.01 * total_cpu,
            "cumulative visibility at bin {k}: {cum_gpu} on the GPU, {cum_cpu} on the CPU"
        );
    }
    let group = |bins: &[f64]| -> Vec<f64> { bins.chunks(16).map(|c| c.iter().sum()).collect() };
    let (groups_gpu, groups_cpu) = (group(&visibility.bins), group(&cpu));
    let largest = groups_cpu.iter().copied().fold(0.0, f64::max);
    for (k, (g, c)) in groups_gpu.iter().zip(&groups_cpu).enumerate() {
        assert!(
            (g - c).abs() <= 0.02 * largest,
            "bins {}..{}: {g} on the GPU, {c} on the CPU",
            16 * k,
            16 * k + 16
        );
    }
}

/// A 32³ volume: `value` inside the sphere of radius 8 voxels about the centre, 0 outside.
fn sphere_volume(value: f32) -> Volume {
    let n = 32usize;
    let mut data = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let d = |i: usize| i as f64 - 15.5;
                let r = (d(x).powi(2) + d(y).powi(2) + d(z).powi(2)).sqrt();
                data.push(if r <= 8.0 { value } else { 0.0 });
            }
        }
    }
    Volume::new("sphere", [n; 3], [1.0; 3], VoxelData::F32(data)).unwrap()
}

/// The probe through the view's centre finds the sphere's value on its near surface (within a
/// voxel of radius 8); a ray past the sphere finds nothing; a TF too faint to reach ½ reports
/// the most contributing sample, inside the sphere.
#[test]
fn the_probe_finds_a_sphere_of_known_value() {
    let Some(gpu) = test_gpu("the_probe_finds_a_sphere_of_known_value") else {
        return;
    };
    let value = 1000.0f32;
    let volume = sphere_volume(value);
    let opaque = post_preset(
        [0.0, 1000.0],
        vec![
            OpacityNode::linear(0.0, 0.0),
            OpacityNode::linear(900.0, 0.0),
            OpacityNode::linear(1000.0, 1.0),
        ],
        0.05,
    );
    let mut view = axis_view();
    view.size = [64, 64];
    let mut preset = opaque.clone();
    preset.render.projection = Projection::Perspective;
    let recipe = Recipe::new(&volume, &preset, Technique::Post);
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&recipe.lut).unwrap();
    let hit = renderer
        .probe(&recipe.params(&view), [32.0, 32.0])
        .unwrap()
        .expect("the centre ray meets the sphere");
    assert_eq!(hit.kind, ProbeKind::HalfOpacity);
    assert!(
        (hit.value - f64::from(value)).abs() <= 0.1 * f64::from(value),
        "probed value {} (the sphere's is {value})",
        hit.value
    );
    let centre = DVec3::splat(15.5);
    let voxel = DVec3::from_array(hit.voxel);
    let radius = (voxel - centre).length();
    assert!(
        (radius - 8.0).abs() <= 1.0,
        "probe at voxel {voxel} is {radius} voxels from the centre, the surface at 8"
    );
    // On the near side: nearer the eye than the centre is.
    let frame = recipe.params(&view).camera.matrices(
        [32.0; 3],
        &Placement::of(&volume),
        1.0,
        recipe.params(&view).projection,
    );
    let eye = frame.eye_world;
    let world = DVec3::from_array(hit.world);
    assert!(
        (world - eye).length() < eye.length(),
        "probe at {world} is behind the centre seen from {eye}"
    );
    assert!(
        hit.accumulated_opacity >= 0.5,
        "opacity {} at the probe",
        hit.accumulated_opacity
    );
    assert!(
        renderer
            .probe(&recipe.params(&view), [1.0, 1.0])
            .unwrap()
            .is_none(),
        "the corner ray misses the sphere"
    );

    // Every pixel of the middle row: the probe reaches ½ exactly where the image (white on
    // black, unshaded, so grey = opacity) is at least half white.
    let image = renderer.render(&recipe.params(&view)).unwrap();
    let mut disagree = 0;
    for x in 0..64u32 {
        let probed = renderer
            .probe(&recipe.params(&view), [f64::from(x) + 0.5, 32.5])
            .unwrap()
            .is_some_and(|h| h.kind == ProbeKind::HalfOpacity);
        let bright = image.pixel(x, 32)[0] >= 128;
        disagree += usize::from(probed != bright);
    }
    assert!(
        disagree <= 1,
        "{disagree} pixels of the middle row disagree with the image"
    );

    // Faint: 0.02 per unit distance never reaches ½ through 16 voxels.
    let faint = post_preset(
        [0.0, 1000.0],
        vec![
            OpacityNode::linear(0.0, 0.0),
            OpacityNode::linear(900.0, 0.0),
            OpacityNode::linear(1000.0, 0.02),
        ],
        1.0,
    );
    let recipe = Recipe::new(&volume, &faint, Technique::Post);
    renderer.set_tf_lut(&recipe.lut).unwrap();
    let hit = renderer
        .probe(&recipe.params(&view), [32.0, 32.0])
        .unwrap()
        .expect("the faint sphere still contributes");
    assert_eq!(hit.kind, ProbeKind::MostContributing);
    assert!(hit.accumulated_opacity < 0.5);
    let radius = (DVec3::from_array(hit.voxel) - centre).length();
    assert!(
        radius <= 8.5,
        "the most contributing sample is {radius} voxels out"
    );
}

/// The bind groups are kept per update rate: a frame that changes nothing makes none (a probe
/// in between, with its own uniforms and query buffer, evicts nothing the frame binds); a new
/// LUT remakes the classification group only, and the frame then shows the new LUT exactly as
/// a fresh renderer does.
#[test]
fn bind_groups_are_remade_only_when_what_they_bind_changes() {
    let Some(gpu) = test_gpu("bind_groups_are_remade_only_when_what_they_bind_changes") else {
        return;
    };
    let volume = blob_volume();
    let ramp = |top: f64| {
        vec![
            OpacityNode::linear(0.0, 0.0),
            OpacityNode::linear(1000.0, top),
        ]
    };
    let faint = Recipe::new(
        &volume,
        &post_preset([0.0, 1000.0], ramp(0.1), 1.0),
        Technique::Post,
    );
    let dense = Recipe::new(
        &volume,
        &post_preset([0.0, 1000.0], ramp(0.9), 1.0),
        Technique::Post,
    );
    let params = faint.params(&axis_view());
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    renderer.set_tf_lut(&faint.lut).unwrap();
    let first = renderer.render(&params).unwrap();
    // The frame's uniforms, its tables and its light grids and query buffer.
    assert_eq!(renderer.last_frame().bind_groups_made, 3);
    assert_eq!(renderer.render(&params).unwrap(), first);
    assert_eq!(renderer.last_frame().bind_groups_made, 0);
    renderer.probe(&params, [24.0, 24.0]).unwrap();
    renderer.render(&params).unwrap();
    assert_eq!(renderer.last_frame().bind_groups_made, 0);

    renderer.set_tf_lut(&dense.lut).unwrap();
    let changed = renderer.render(&params).unwrap();
    assert_eq!(renderer.last_frame().bind_groups_made, 1);
    let mut fresh = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    fresh.set_tf_lut(&dense.lut).unwrap();
    assert_eq!(changed, fresh.render(&params).unwrap());
    assert_ne!(changed, first, "the two LUTs draw the same frame");
}
