//! The 2D TF's other axes against a CPU reference (Kniss's multi-dimensional TFs, Engel & Ertl,
//! EG 2002 STAR, §6): a soft boundary f(z) = ½ + ½·tanh((z − 32)/3) seen straight along z, so
//! f″ along ∇f is negative on the bright side and positive on the dark one. With f″ as the
//! vertical axis, or |∇f| vertical and f″ the third axis of windowed widgets, the rendered
//! centre pixel equals a brute-force ray march that samples where the shader samples
//! (trilinear value, central-difference gradient, second difference along ∇f one voxel either
//! side) and classifies with the TF evaluated exactly ([`Tf2d::rgba_at_3d`], not the table);
//! along the third axis, as the table stores it, linear between the TF at its layers' centres
//! (the exact windows differ from that by the layer spacing, checked within 7 %).

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the pixels compared are printed"
)]

use voltf_core::tf::two_d::{Axis, Domain2d, Tf2d, Widget2d, Window};
use voltf_core::{Volume, VoxelData};
use voltf_render::{FieldRanges, OrbitCamera, Projection, RenderParams, Renderer, Technique};
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 32;
const DIMS: [usize; 3] = [8, 8, 64];
const STEP: f64 = 0.5;
/// The f″ axis: [−M, M]; the profile's f″ peaks near ±0.043 (|∇f| at 1/6).
const M: f64 = 0.08;

fn voxel(i: usize) -> f64 {
    0.5 + 0.5 * ((i as f64 - 31.5) / 3.0).tanh()
}

fn volume() -> Volume {
    let [nx, ny, nz] = DIMS;
    let data = (0..nx * ny * nz)
        .map(|i| voxel(i / (nx * ny)) as f32)
        .collect();
    Volume::new("boundary", DIMS, [1.0; 3], VoxelData::F32(data)).unwrap()
}

/// The trilinear profile at voxel coordinate z (centres at i + ½, clamped at the borders, as
/// the texture reads it).
fn profile(z: f64) -> f64 {
    let f = (z - 0.5).clamp(0.0, (DIMS[2] - 1) as f64);
    let k = (f.floor() as usize).min(DIMS[2] - 2);
    let w = f - k as f64;
    voxel(k) * (1.0 - w) + voxel(k + 1) * w
}

/// The table's layers over the third axis, when the reference reads the TF as they hold it.
type Layers = Option<([f64; 2], usize)>;

/// The TF at (v, y) and third-axis value z: exact, or linear between the layers' centres
/// around z (clamped at the end layers), as the 3D table interpolates.
fn classify(tf: &Tf2d, domain: &Domain2d, [v, y]: [f64; 2], z: f64, layers: Layers) -> [f64; 4] {
    let Some(([lo, hi], depth)) = layers else {
        return tf.rgba_at_3d([v, y], z, domain);
    };
    let f = ((z - lo) / (hi - lo) * depth as f64 - 0.5).clamp(0.0, (depth - 1) as f64);
    let k0 = f.floor() as usize;
    let k1 = (k0 + 1).min(depth - 1);
    let centre = |k: usize| lo + (hi - lo) * (k as f64 + 0.5) / depth as f64;
    let (a, b) = (
        tf.rgba_at_3d([v, y], centre(k0), domain),
        tf.rgba_at_3d([v, y], centre(k1), domain),
    );
    let w = f - k0 as f64;
    std::array::from_fn(|c| a[c] * (1.0 - w) + b[c] * w)
}

/// The reference colour of a ray from +z through the volume: samples every STEP from the
/// entry face, classified by `tf` over `domain` (third axis f″ or |∇f| as the TF says).
fn reference(tf: &Tf2d, domain: &Domain2d, layers: Layers) -> [f64; 3] {
    let nz = DIMS[2] as f64;
    let steps = (nz / STEP).floor() as usize + 1;
    let (mut rgb, mut alpha) = ([0.0; 3], 0.0);
    for k in 0..steps {
        let z = nz - STEP * k as f64;
        let v = profile(z);
        let g = (0.5 * (profile(z + 1.0) - profile(z - 1.0))).abs();
        // Along ∇f (±z) one voxel either side; 0 where the gradient vanishes, as the shader.
        let f2 = if g > 1e-20 {
            profile(z + 1.0) - 2.0 * v + profile(z - 1.0)
        } else {
            0.0
        };
        let field = |axis: Axis| match axis {
            Axis::SecondDerivative => f2,
            _ => g,
        };
        let y = field(tf.axis);
        let c = classify(tf, domain, [v, y], tf.third.map_or(0.0, field), layers);
        let a = 1.0 - (1.0 - c[3]).powf(STEP);
        for (sum, colour) in rgb.iter_mut().zip(&c[..3]) {
            *sum += (1.0 - alpha) * colour * a;
        }
        alpha += (1.0 - alpha) * a;
    }
    rgb
}

fn render(renderer: &mut Renderer, tf: &Tf2d, ranges: &FieldRanges) -> [u8; 4] {
    let domain = Domain2d::new([0.0, 1.0], ranges.range(tf.axis));
    let table = match tf.third {
        Some(third) => tf.rasterize_3d(&domain, ranges.range(third), 256, 256, 16),
        None => tf.rasterize(&domain, 256, 256),
    };
    renderer.set_tf2d(&table).unwrap();
    let params = RenderParams {
        size: [SIZE, SIZE],
        camera: OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        },
        technique: Technique::Tf2d,
        step_len_world: STEP,
        opacity_unit_distance: 1.0,
        projection: Projection::Orthographic,
        jitter: false,
        outline: None,
        background: [0.0; 3],
        ..RenderParams::default()
    };
    let image = renderer.render(&params).unwrap();
    image.pixel(SIZE / 2, SIZE / 2)
}

fn assert_matches(got: [u8; 4], want: [f64; 3], what: &str) {
    assert_within(got, want, 3.0, what);
}

fn assert_within(got: [u8; 4], want: [f64; 3], levels: f64, what: &str) {
    let want = want.map(|v| v * 255.0);
    eprintln!("{what}: pixel {got:?}, reference {want:.1?}");
    for k in 0..3 {
        assert!(
            (f64::from(got[k]) - want[k]).abs() <= levels,
            "{what}: pixel {got:?} against the reference {want:.1?}"
        );
    }
}

#[test]
fn second_derivative_axes_classify_as_a_brute_force_march() {
    let Some(gpu) = test_gpu("second_derivative_axes_classify_as_a_brute_force_march") else {
        return;
    };
    let volume = volume();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let ranges = FieldRanges {
        value_range: [0.0, 1.0],
        gradient_max: 0.2,
        second_derivative: [-M, M],
        ..FieldRanges::default()
    };
    let red = [1.0, 0.0, 0.0];
    let green = [0.0, 1.0, 0.0];

    // f″ vertical: red where f″ < 0 (the bright side), green where f″ > 0 (the dark side).
    let by_f2 = Tf2d::new(vec![
        Widget2d::boxed([0.0, 1.0], [-M, -0.1 * M])
            .with_color(red)
            .with_opacity(0.6)
            .with_softness(0.5),
        Widget2d::boxed([0.0, 1.0], [0.1 * M, M])
            .with_color(green)
            .with_opacity(0.6)
            .with_softness(0.5),
    ])
    .with_axis(Axis::SecondDerivative);
    let domain = Domain2d::new([0.0, 1.0], [-M, M]);
    let want = reference(&by_f2, &domain, None);
    assert!(
        want[0] > 0.05 && want[1] > 0.05,
        "the reference sees both sides: {want:?}"
    );
    let got = render(&mut renderer, &by_f2, &ranges);
    assert_matches(got, want, "f″ axis");
    // Seen from +z the ray meets the bright side (f″ < 0, red) first.
    assert!(got[0] > got[1], "the bright side is in front: {got:?}");

    // |∇f| vertical, f″ the third axis: one widget over the whole plane, red windowed on
    // f″ < 0 and green on f″ > 0 (soft windows), so only the third axis tells them apart.
    let windowed = Tf2d::new(vec![
        Widget2d::boxed([0.0, 1.0], [0.0, 0.2])
            .with_color(red)
            .with_opacity(0.5)
            .with_softness(0.0)
            .with_window(Window::new([-M, -0.2 * M], 0.5)),
        Widget2d::boxed([0.0, 1.0], [0.0, 0.2])
            .with_color(green)
            .with_opacity(0.5)
            .with_softness(0.0)
            .with_window(Window::new([0.2 * M, M], 0.5)),
    ])
    .with_third(Axis::SecondDerivative);
    let domain = Domain2d::new([0.0, 1.0], [0.0, 0.2]);
    let layers = Some(([-M, M], 16));
    let want = reference(&windowed, &domain, layers);
    let got = render(&mut renderer, &windowed, &ranges);
    assert_matches(got, want, "|∇f| axis, f″ windows");
    let exact = reference(&windowed, &domain, None);
    assert_within(got, exact, 0.07 * 255.0, "|∇f| axis, exact f″ windows");
    assert!(got[0] > got[1], "the bright side is in front: {got:?}");
    // Without its third axis the same widgets overlap everywhere: yellow, not the windows'.
    let mut flat = windowed.clone();
    flat.third = None;
    let plain = render(&mut renderer, &flat, &ranges);
    let want_plain = reference(&flat, &domain, None);
    assert_matches(plain, want_plain, "the same widgets without windows");
    assert!(
        (i32::from(plain[1]) - i32::from(got[1])).abs() > 20,
        "the windows change the image: {plain:?} against {got:?}"
    );
}
