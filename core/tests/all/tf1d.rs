//! The 1D transfer function against independent, hand-derived values: vtkPiecewiseFunction's
//! midpoint/sharpness curve (with the Hermite case written out again here, in another algebraic
//! arrangement), clamping, the vtk.js Gaussian, extinction, the LUT's texel centres and byte
//! layouts, the colour spaces (RGB, HSV wrap, vtkMath's Lab, Moreland's diverging map),
//! validation messages, rescaling, and the colour-map library against `colorous`.

#![expect(
    clippy::float_cmp,
    reason = "exact comparisons where a value is reproduced bit for bit"
)]
#![allow(
    clippy::unwrap_used,
    reason = "tests panic on failure, helpers included"
)]

use voltf_core::tf::color_space::{
    hsv_to_rgb, lab_to_rgb, rgb_to_hsv, rgb_to_lab, rgb_to_xyz, xyz_to_rgb,
};
use voltf_core::tf::colormap::{self, SAMPLED_STOPS};
use voltf_core::tf::one_d::{TfError, TfItem};
use voltf_core::tf::opacity::opacity_at;
use voltf_core::tf::{
    ColorNode, ColorSpace, Gaussian, Lut1d, MAX_OPACITY, OpacityNode, Tf1d, extinction,
};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[track_caller]
fn assert_close(a: f64, b: f64, tol: f64) {
    assert!(close(a, b, tol), "{a} vs {b} (tolerance {tol})");
}

#[track_caller]
fn assert_rgb_close(a: [f64; 3], b: [f64; 3], tol: f64) {
    assert!(
        a.iter().zip(b).all(|(x, y)| close(*x, y, tol)),
        "{a:?} vs {b:?} (tolerance {tol})"
    );
}

fn node(x: f64, a: f64, midpoint: f64, sharpness: f64) -> OpacityNode {
    OpacityNode {
        x,
        a,
        midpoint,
        sharpness,
    }
}

fn color(x: f64, rgb: [f64; 3]) -> ColorNode {
    ColorNode { x, rgb }
}

fn two_colors(space: ColorSpace, a: [f64; 3], b: [f64; 3]) -> Tf1d {
    Tf1d {
        color_space: space,
        colors: vec![color(0.0, a), color(1.0, b)],
        ..Tf1d::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Opacity nodes.

#[test]
fn linear_nodes_interpolate_linearly() {
    let nodes = [
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(10.0, 1.0),
    ];
    assert_eq!(opacity_at(&nodes, 0.0), 0.0);
    assert_eq!(opacity_at(&nodes, 2.5), 0.25);
    assert_eq!(opacity_at(&nodes, 5.0), 0.5);
    assert_eq!(opacity_at(&nodes, 7.5), 0.75);
    assert_eq!(opacity_at(&nodes, 10.0), 1.0);
}

#[test]
fn midpoint_moves_the_half_way_value() {
    // Midpoint 0.25: the curve reaches (y1 + y2)/2 a quarter of the way, linear on each side.
    let nodes = [node(0.0, 0.0, 0.25, 0.0), node(1.0, 1.0, 0.5, 0.0)];
    assert_eq!(opacity_at(&nodes, 0.25), 0.5);
    // s = 0.125 → 0.5·0.125/0.25 = 0.25.
    assert_eq!(opacity_at(&nodes, 0.125), 0.25);
    // s = 0.625 → 0.5 + 0.5·(0.625 − 0.25)/0.75 = 0.75.
    assert_close(opacity_at(&nodes, 0.625), 0.75, 1e-15);
}

#[test]
fn midpoint_belongs_to_the_node_starting_the_interval() {
    // The last node's midpoint is never used; the first interval's shape is node 0's.
    let nodes = [
        node(0.0, 0.0, 0.25, 0.0),
        node(1.0, 1.0, 0.75, 0.0),
        node(2.0, 0.0, 0.5, 0.0),
    ];
    assert_eq!(opacity_at(&nodes, 0.25), 0.5);
    // Second interval, shaped by node 1 (midpoint 0.75): half-way value at x = 1.75.
    assert_eq!(opacity_at(&nodes, 1.75), 0.5);
}

#[test]
fn full_sharpness_is_smooth_as_vtk_9_7_evaluates_it() {
    // VTK 9.7.2's vtkPiecewiseFunction between 0.6 and 0.3 (midpoint 0.5, sharpness 1), read
    // with `GetValue` from its Python wrapping: 0.58016 at s = 0.45, 0.45 at the midpoint,
    // 0.31984 at 0.55 — no step (older VTK and vtk.js give 0.6 | 0.3).
    let nodes = [node(0.0, 0.6, 0.5, 1.0), node(1.0, 0.3, 0.5, 0.0)];
    assert_close(opacity_at(&nodes, 0.45), 0.58016, 5e-6);
    assert_close(opacity_at(&nodes, 0.5), 0.45, 1e-15);
    assert_close(opacity_at(&nodes, 0.55), 0.31984, 5e-6);
    // And the same as the independent Hermite at sharpness 1 across the interval.
    for k in 1..20 {
        let s = f64::from(k) / 20.0;
        assert_close(
            opacity_at(&nodes, s),
            hermite_reference(0.6, 0.3, s, 1.0),
            1e-12,
        );
    }
}

/// VTK's sharpness curve, written independently of the crate: the position is first pushed
/// towards the ends by the power 1 + 10·sharpness, then a cubic Hermite with the same tangent
/// m = (1 − sharpness)(y2 − y1) at both ends, y(s) = y1 + (y2 − y1)(3s² − 2s³) + m(2s³ − 3s² + s).
fn hermite_reference(y1: f64, y2: f64, s_linear: f64, sharpness: f64) -> f64 {
    let k = 1.0 + 10.0 * sharpness;
    let s = if s_linear < 0.5 {
        (2.0 * s_linear).powf(k) / 2.0
    } else if s_linear > 0.5 {
        1.0 - (2.0 - 2.0 * s_linear).powf(k) / 2.0
    } else {
        0.5
    };
    let m = (1.0 - sharpness) * (y2 - y1);
    let v =
        y1 + (y2 - y1) * (3.0 * s * s - 2.0 * s * s * s) + m * (2.0 * s * s * s - 3.0 * s * s + s);
    v.clamp(y1.min(y2), y1.max(y2))
}

#[test]
fn half_sharpness_follows_the_hermite_curve() {
    let nodes = [node(0.0, 0.2, 0.5, 0.5), node(1.0, 0.8, 0.5, 0.0)];
    // By hand: s = 0.3 → 0.5·0.6⁶ = 0.023328; h-terms give 0.2074805590288499.
    assert_close(opacity_at(&nodes, 0.3), 0.207_480_559_028_849_9, 1e-15);
    // s = 0.8 → 1 − 0.5·0.4⁶ = 0.997952 → 0.7993818302803608.
    assert_close(opacity_at(&nodes, 0.8), 0.799_381_830_280_360_8, 1e-15);
    // The midpoint passes through the mean.
    assert_close(opacity_at(&nodes, 0.5), 0.5, 1e-15);
    for i in 0..=100 {
        let x = f64::from(i) / 100.0;
        assert_close(
            opacity_at(&nodes, x),
            hermite_reference(0.2, 0.8, x, 0.5),
            1e-14,
        );
    }
    // Decreasing opacity and other sharpnesses, over a wider interval.
    for sharpness in [0.02, 0.25, 0.75, 0.98] {
        let nodes = [node(10.0, 0.9, 0.5, sharpness), node(30.0, 0.1, 0.5, 0.0)];
        for i in 0..=100 {
            let x = 10.0 + 20.0 * f64::from(i) / 100.0;
            let s = (x - 10.0) / 20.0;
            assert_close(
                opacity_at(&nodes, x),
                hermite_reference(0.9, 0.1, s, sharpness),
                1e-14,
            );
        }
    }
}

#[test]
fn opacity_clamps_outside_the_nodes() {
    let nodes = [OpacityNode::linear(1.0, 0.3), OpacityNode::linear(2.0, 0.7)];
    assert_eq!(opacity_at(&nodes, -100.0), 0.3);
    assert_eq!(opacity_at(&nodes, 1.0), 0.3);
    assert_eq!(opacity_at(&nodes, 2.0), 0.7);
    assert_eq!(opacity_at(&nodes, 1e9), 0.7);
    assert_eq!(opacity_at(&[], 0.5), 0.0);
    assert_eq!(opacity_at(&[OpacityNode::linear(5.0, 0.4)], -3.0), 0.4);
    assert_eq!(opacity_at(&[OpacityNode::linear(5.0, 0.4)], 9.0), 0.4);
}

#[test]
fn interior_node_takes_its_own_value() {
    let nodes = [
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(1.0, 0.6),
        OpacityNode::linear(2.0, 0.2),
    ];
    assert_eq!(opacity_at(&nodes, 1.0), 0.6);
    // Two nodes at one value make a step: left of it the first, right of it the second.
    let step = [
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(1.0, 0.0),
        OpacityNode::linear(1.0, 1.0),
        OpacityNode::linear(2.0, 1.0),
    ];
    assert_eq!(opacity_at(&step, 0.999), 0.0);
    assert_eq!(opacity_at(&step, 1.0), 0.0);
    assert_eq!(opacity_at(&step, 1.001), 1.0);
}

// ---------------------------------------------------------------------------------------------
// Gaussians.

#[test]
fn gaussian_peak_support_and_symmetry() {
    let g = Gaussian::new(50.0, 0.8, 10.0);
    assert_eq!(g.opacity_at(50.0), 0.8);
    assert_eq!(g.opacity_at(60.001), 0.0);
    assert_eq!(g.opacity_at(39.999), 0.0);
    assert_eq!(g.opacity_at(1e6), 0.0);
    assert_eq!(g.opacity_at(f64::NAN), 0.0);
    // exp(−4u²) at u = ±0.5 is exp(−1); at the edge exp(−4).
    assert_close(g.opacity_at(55.0), 0.8 * (-1.0_f64).exp(), 1e-15);
    assert_close(g.opacity_at(60.0), 0.8 * (-4.0_f64).exp(), 1e-15);
    for i in 0..=40 {
        let d = f64::from(i) * 0.25;
        assert_eq!(g.opacity_at(50.0 + d), g.opacity_at(50.0 - d), "d = {d}");
    }
}

#[test]
fn gaussian_y_bias_blends_towards_parabola_and_step() {
    let at = |y_bias: f64, x: f64| {
        Gaussian {
            y_bias,
            ..Gaussian::new(0.0, 0.5, 2.0)
        }
        .opacity_at(x)
    };
    // u = 0.5: Gaussian exp(−1), parabola 0.75, step 1.
    assert_close(at(1.0, 1.0), 0.5 * 0.75, 1e-15);
    assert_close(at(2.0, 1.0), 0.5, 1e-15);
    assert_close(
        at(0.5, 1.0),
        0.5 * (0.5 * 0.75 + 0.5 * (-1.0_f64).exp()),
        1e-15,
    );
    assert_close(at(1.5, 1.0), 0.5 * (0.5 * 0.75 + 0.5), 1e-15);
}

#[test]
fn gaussian_x_bias_moves_the_peak() {
    // x_bias 0.5 of width 4: the peak moves to position + 2, the ends stay at ±width.
    let g = Gaussian {
        x_bias: 0.5,
        ..Gaussian::new(10.0, 1.0, 4.0)
    };
    assert_eq!(g.opacity_at(12.0), 1.0);
    assert!(g.opacity_at(10.0) < 1.0);
    // Right of the peak: u = 0.75 → (0.75 − 0.5)/(1 − 0.5) = 0.5 → exp(−1).
    assert_close(g.opacity_at(13.0), (-1.0_f64).exp(), 1e-15);
    // Left of the peak: u = −0.25 → (0.5 + 0.25)/(1 + 0.5) = 0.5 → exp(−1).
    assert_close(g.opacity_at(9.0), (-1.0_f64).exp(), 1e-15);
    assert_eq!(g.opacity_at(14.5), 0.0);
    assert_eq!(g.opacity_at(5.5), 0.0);
}

#[test]
fn gaussians_add_to_the_nodes_and_clamp() {
    let tf = Tf1d {
        opacity: vec![
            OpacityNode::linear(0.0, 0.2),
            OpacityNode::linear(100.0, 0.2),
        ],
        gaussians: vec![Gaussian::new(30.0, 0.5, 5.0), Gaussian::new(32.0, 0.6, 5.0)],
        ..Tf1d::default()
    };
    assert_eq!(tf.opacity_at(10.0), 0.2);
    let expected = 0.2 + 0.5 * (-4.0_f64 * 0.2 * 0.2).exp() + 0.6 * (-4.0_f64 * 0.2 * 0.2).exp();
    assert_close(tf.opacity_at(31.0), expected.min(1.0), 1e-15);
    assert_eq!(tf.opacity_at(31.0), 1.0);
    let only_gaussian = Tf1d {
        gaussians: vec![Gaussian::new(0.0, 0.25, 1.0)],
        ..Tf1d::default()
    };
    assert_eq!(only_gaussian.opacity_at(0.0), 0.25);
    assert_eq!(only_gaussian.opacity_at(2.0), 0.0);
}

#[test]
fn extinction_is_minus_log_transmittance_per_unit() {
    let tf = Tf1d {
        opacity: vec![OpacityNode::linear(0.0, 0.5)],
        ..Tf1d::default()
    };
    assert_close(tf.extinction_at(0.0, 1.0), 2.0_f64.ln(), 1e-15);
    assert_close(tf.extinction_at(0.0, 0.5), 2.0 * 2.0_f64.ln(), 1e-15);
    assert_eq!(extinction(0.0, 1.0), 0.0);
    // Full opacity is capped so that σ stays finite.
    assert_close(extinction(1.0, 2.0), -(1.0 - MAX_OPACITY).ln() / 2.0, 1e-12);
    assert!(extinction(1.0, 1.0).is_finite());
}

// ---------------------------------------------------------------------------------------------
// Colour spaces.

#[test]
fn rgb_midpoint_is_the_mean() {
    let tf = two_colors(ColorSpace::Rgb, [0.0, 0.2, 1.0], [1.0, 0.4, 0.0]);
    assert_rgb_close(tf.color_at(0.5), [0.5, 0.3, 0.5], 1e-15);
    assert_rgb_close(tf.color_at(0.25), [0.25, 0.25, 0.75], 1e-15);
}

#[test]
fn hsv_without_wrap_goes_through_green() {
    // Red (h = 0) to blue (h = 2/3) with the hue straight in [0, 1]: h = 1/3 half-way, green;
    // a quarter of the way h = 1/6, yellow (ParaView's "Red to Blue Rainbow").
    let tf = two_colors(ColorSpace::HsvLinear, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    assert_rgb_close(tf.color_at(0.5), [0.0, 1.0, 0.0], 1e-12);
    assert_rgb_close(tf.color_at(0.25), [1.0, 1.0, 0.0], 1e-12);
    assert_rgb_close(tf.color_at(0.75), [0.0, 1.0, 1.0], 1e-12);
}

#[test]
fn hsv_takes_the_short_way_round() {
    // Red (h = 0) to blue (h = 2/3): the short way goes down through magenta (h = 5/6).
    let tf = two_colors(ColorSpace::Hsv, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    assert_rgb_close(tf.color_at(0.5), [1.0, 0.0, 1.0], 1e-12);
    // A quarter of the way: h = −1/12 + 1 = 11/12 → (1, 0, 0.5).
    assert_rgb_close(tf.color_at(0.25), [1.0, 0.0, 0.5], 1e-12);
    // Red to green (h = 1/3) goes the direct way, through yellow.
    let tf = two_colors(ColorSpace::Hsv, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    assert_rgb_close(tf.color_at(0.5), [1.0, 1.0, 0.0], 1e-12);
    // HSV conversions round-trip.
    for rgb in [
        [0.2, 0.4, 0.6],
        [0.9, 0.1, 0.3],
        [0.5, 0.5, 0.5],
        [0.0, 0.7, 0.2],
    ] {
        assert_rgb_close(hsv_to_rgb(rgb_to_hsv(rgb)), rgb, 1e-12);
    }
}

#[test]
fn lab_matches_vtkmath() {
    // Pure red, by hand with VTK's constants: XYZ = (0.4124, 0.2126, 0.0193);
    // L = 116·0.2126^(1/3) − 16, a = 500·((0.4124/0.9505)^(1/3) − 0.2126^(1/3)), …
    let lab = rgb_to_lab([1.0, 0.0, 0.0]);
    assert_rgb_close(
        lab,
        [
            53.232_881_785_842_45,
            80.105_327_090_201_8,
            67.222_781_945_436_21,
        ],
        1e-9,
    );
    // … and close to the textbook (53.24, 80.09, 67.20).
    assert_rgb_close(lab, [53.24, 80.09, 67.20], 0.05);
    assert_rgb_close(rgb_to_xyz([1.0, 0.0, 0.0]), [0.4124, 0.2126, 0.0193], 1e-15);
    // White has L ≈ 100 and almost no chroma.
    let white = rgb_to_lab([1.0, 1.0, 1.0]);
    assert_close(white[0], 100.0, 0.01);
    assert!(white[1].abs() < 0.05 && white[2].abs() < 0.05, "{white:?}");
    // Round trips.
    for rgb in [
        [0.2, 0.4, 0.6],
        [0.9, 0.1, 0.3],
        [0.5, 0.5, 0.5],
        [0.01, 0.02, 0.03],
        [1.0, 1.0, 0.0],
    ] {
        assert_rgb_close(lab_to_rgb(rgb_to_lab(rgb)), rgb, 1e-3);
    }
    // Out of gamut, XYZToRGB divides by the largest component and drops negatives.
    let clipped = xyz_to_rgb([2.0, 2.0, 2.0]);
    assert!(
        clipped.iter().all(|c| (0.0..=1.0).contains(c)),
        "{clipped:?}"
    );
}

#[test]
fn lab_interpolation_goes_through_lab() {
    let tf = two_colors(ColorSpace::Lab, [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
    // Mid-way in L between black (L = 0) and white (L ≈ 100) is a mid grey of L ≈ 50, which is
    // sRGB ≈ 0.466 — not the RGB mean 0.5.
    let mid = tf.color_at(0.5);
    // (VTK's four-digit matrices make the Lab → RGB → Lab round trip good to about 10⁻³.)
    assert_close(rgb_to_lab(mid)[0], 0.5 * rgb_to_lab([1.0; 3])[0], 0.01);
    assert_close(mid[0], 0.466, 0.002);
    assert_rgb_close(tf.color_at(0.0), [0.0; 3], 1e-12);
    assert_rgb_close(tf.color_at(1.0), [1.0; 3], 1e-4);
}

#[test]
fn diverging_inserts_white_between_cool_and_warm() {
    // ParaView's "Cool to Warm" end points only: Moreland's interpolation puts its grey of
    // M = 88 in the middle, which is sRGB ≈ 0.865 (the node ParaView lists there).
    let tf = two_colors(
        ColorSpace::Diverging,
        [0.231_372_549_02, 0.298_039_215_686, 0.752_941_176_471],
        [0.705_882_352_941, 0.015_686_274_509_8, 0.149_019_607_843],
    );
    let mid = tf.color_at(0.5);
    assert_rgb_close(mid, [0.865, 0.865, 0.865], 0.01);
    assert_close(rgb_to_lab(mid)[0], 88.0, 0.05);
    assert_rgb_close(
        tf.color_at(0.0),
        [0.231_372_549_02, 0.298_039_215_686, 0.752_941_176_471],
        1e-4,
    );
    // x = 1 ends the interval (s = 1), so VTK takes it through Msh and back too: its rounded
    // matrices leave about 10⁻⁴.
    assert_rgb_close(
        tf.color_at(1.0),
        [0.705_882_352_941, 0.015_686_274_509_8, 0.149_019_607_843],
        5e-4,
    );
    // Each half goes towards the grey: the quarter points are lighter than the ends.
    let q1 = rgb_to_lab(tf.color_at(0.25))[0];
    let q3 = rgb_to_lab(tf.color_at(0.75))[0];
    assert!(q1 > rgb_to_lab(tf.color_at(0.0))[0] && q1 < 88.0, "{q1}");
    assert!(q3 > rgb_to_lab(tf.color_at(1.0))[0] && q3 < 88.0, "{q3}");
}

#[test]
fn colors_clamp_and_default_to_black() {
    let tf = Tf1d {
        colors: vec![color(1.0, [0.1, 0.2, 0.3]), color(2.0, [0.7, 0.8, 0.9])],
        ..Tf1d::default()
    };
    assert_eq!(tf.color_at(-5.0), [0.1, 0.2, 0.3]);
    assert_eq!(tf.color_at(1.0), [0.1, 0.2, 0.3]);
    assert_eq!(tf.color_at(2.0), [0.7, 0.8, 0.9]);
    assert_eq!(tf.color_at(50.0), [0.7, 0.8, 0.9]);
    assert_eq!(Tf1d::default().color_at(0.3), [0.0, 0.0, 0.0]);
    assert_eq!(Tf1d::default().rgba_at(0.3), [0.0; 4]);
}

// ---------------------------------------------------------------------------------------------
// Lookup tables.

fn rich_tf(space: ColorSpace) -> Tf1d {
    Tf1d {
        color_space: space,
        colors: vec![
            color(-50.0, [0.0, 0.0, 0.3]),
            color(0.0, [0.23, 0.3, 0.75]),
            color(40.0, [0.9, 0.9, 0.2]),
            color(40.0, [0.1, 0.8, 0.1]),
            color(100.0, [0.7, 0.02, 0.15]),
        ],
        opacity: vec![
            node(-20.0, 0.0, 0.5, 0.0),
            node(0.0, 0.1, 0.3, 0.5),
            node(20.0, 0.6, 0.5, 1.0),
            node(30.0, 0.2, 0.7, 0.2),
            node(60.0, 0.9, 0.5, 0.0),
            node(90.0, 0.0, 0.5, 0.0),
        ],
        gaussians: vec![
            Gaussian::new(10.0, 0.3, 5.0),
            Gaussian {
                x_bias: -0.3,
                y_bias: 1.4,
                ..Gaussian::new(75.0, 0.5, 8.0)
            },
        ],
    }
}

#[test]
fn lut_samples_texel_centres() {
    let tf = Tf1d {
        opacity: vec![OpacityNode::linear(0.0, 0.0), OpacityNode::linear(8.0, 1.0)],
        colors: vec![color(0.0, [0.0; 3]), color(8.0, [1.0; 3])],
        ..Tf1d::default()
    };
    let lut = tf.lut([0.0, 8.0], 4);
    assert_eq!(lut.len(), 4);
    assert_eq!(lut.range, [0.0, 8.0]);
    let xs: Vec<f64> = (0..4).map(|k| lut.x_at(k)).collect();
    assert_eq!(xs, [1.0, 3.0, 5.0, 7.0]);
    assert_eq!(lut.rgba[0], [0.125, 0.125, 0.125, 0.125]);
    assert_eq!(lut.rgba[3], [0.875, 0.875, 0.875, 0.875]);
    assert_eq!(Lut1d::texel_center([10.0, 20.0], 5, 0), 11.0);
    assert_eq!(Lut1d::texel_center([10.0, 20.0], 5, 4), 19.0);
    assert!(tf.lut([0.0, 1.0], 0).is_empty());
}

#[test]
fn lut_sweep_equals_point_evaluation() {
    for space in ColorSpace::ALL {
        let tf = rich_tf(space);
        for (range, n) in [
            ([-60.0, 110.0], 4096),
            ([0.0, 50.0], 257),
            ([110.0, -60.0], 100),
        ] {
            let lut = tf.lut(range, n);
            assert_eq!(lut.len(), n);
            for (k, px) in lut.rgba.iter().enumerate() {
                let x = lut.x_at(k);
                let expected = tf.rgba_at(x).map(|v| v as f32);
                assert_eq!(*px, expected, "{space:?} texel {k} at x = {x}");
            }
        }
        // The sampler also agrees out of order.
        let mut sampler = tf.sampler();
        for x in [95.0, -30.0, 40.0, 40.0, 39.9, 12.0, f64::NAN, 0.0, -100.0] {
            let (a, b) = (sampler.rgba_at(x), tf.rgba_at(x));
            assert!(
                a.iter()
                    .zip(b)
                    .all(|(p, q)| p == &q || (p.is_nan() && q.is_nan())),
                "{space:?} at {x}: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn lut_bytes_and_rgba8() {
    let lut = Lut1d {
        range: [0.0, 1.0],
        rgba: vec![[0.0, 1.0, 0.5, 0.2], [-0.1, 1.5, f32::NAN, 0.998]],
    };
    assert_eq!(lut.to_rgba8(), vec![[0, 255, 128, 51], [0, 255, 0, 254]]);
    let bytes = lut.to_f32_le_bytes();
    assert_eq!(bytes.len(), 2 * 4 * 4);
    assert_eq!(&bytes[0..4], &0.0_f32.to_le_bytes());
    assert_eq!(&bytes[4..8], &1.0_f32.to_le_bytes());
    assert_eq!(&bytes[8..12], &[0x00, 0x00, 0x00, 0x3f]);
    assert_eq!(&bytes[16..20], &(-0.1_f32).to_le_bytes());
    assert_eq!(&bytes[28..32], &0.998_f32.to_le_bytes());
}

// ---------------------------------------------------------------------------------------------
// Editing and validation.

#[test]
fn sort_is_stable() {
    let mut tf = Tf1d {
        opacity: vec![
            OpacityNode::linear(5.0, 0.1),
            OpacityNode::linear(1.0, 0.2),
            OpacityNode::linear(5.0, 0.3),
            OpacityNode::linear(3.0, 0.4),
        ],
        colors: vec![color(2.0, [1.0; 3]), color(-1.0, [0.0; 3])],
        ..Tf1d::default()
    };
    tf.sort();
    let a: Vec<(f64, f64)> = tf.opacity.iter().map(|n| (n.x, n.a)).collect();
    assert_eq!(a, [(1.0, 0.2), (3.0, 0.4), (5.0, 0.1), (5.0, 0.3)]);
    assert_eq!(tf.colors[0].x, -1.0);
    assert!(tf.is_sorted());
}

#[test]
fn validate_names_the_node_and_field() {
    let good = rich_tf(ColorSpace::Lab);
    assert_eq!(good.validate(), Ok(()));

    let mut tf = good.clone();
    tf.colors[2].rgb[1] = 1.2;
    let err = tf.validate().unwrap_err();
    assert!(matches!(
        err,
        TfError::OutOfRange {
            item: TfItem::ColorNode,
            index: 2,
            field: "rgb[1]",
            ..
        }
    ));
    assert_eq!(
        err.to_string(),
        "colour node 2: rgb[1] = 1.2 is outside [0, 1]"
    );

    let mut tf = good.clone();
    tf.opacity[3].sharpness = -0.5;
    assert_eq!(
        tf.validate().unwrap_err().to_string(),
        "opacity node 3: sharpness = -0.5 is outside [0, 1]"
    );

    let mut tf = good.clone();
    tf.opacity[1].midpoint = f64::NAN;
    assert!(
        tf.validate()
            .unwrap_err()
            .to_string()
            .starts_with("opacity node 1: midpoint = NaN")
    );

    let mut tf = good.clone();
    tf.opacity[0].x = f64::INFINITY;
    assert_eq!(
        tf.validate().unwrap_err().to_string(),
        "opacity node 0: x = inf is not a finite number"
    );

    // Order is left to `sort`, so that a reader can validate before sorting.
    let mut tf = good.clone();
    tf.opacity[4].x = 25.0;
    assert_eq!(tf.validate(), Ok(()));
    assert!(!tf.is_sorted());
    tf.sort();
    assert!(tf.is_sorted());

    let mut tf = good.clone();
    tf.opacity[2].a = 1.01;
    assert!(
        tf.validate()
            .unwrap_err()
            .to_string()
            .starts_with("opacity node 2: a = 1.01")
    );

    let mut tf = good.clone();
    tf.gaussians[1].width = -1.0;
    assert_eq!(
        tf.validate().unwrap_err().to_string(),
        "Gaussian 1: width = -1 is negative"
    );

    let mut tf = good.clone();
    tf.gaussians[0].height = 2.0;
    assert_eq!(
        tf.validate().unwrap_err().to_string(),
        "Gaussian 0: height = 2 is outside [0, 1]"
    );

    let mut tf = good;
    tf.gaussians[0].y_bias = 2.5;
    assert!(
        tf.validate()
            .unwrap_err()
            .to_string()
            .starts_with("Gaussian 0: y_bias")
    );
}

#[test]
fn node_span_covers_both_lists() {
    assert_eq!(Tf1d::default().node_span(), None);
    assert_eq!(rich_tf(ColorSpace::Rgb).node_span(), Some([-50.0, 100.0]));
    let tf = Tf1d {
        opacity: vec![OpacityNode::linear(3.0, 0.0)],
        gaussians: vec![Gaussian::new(100.0, 1.0, 1.0)],
        ..Tf1d::default()
    };
    assert_eq!(tf.node_span(), Some([3.0, 3.0]));
}

#[test]
fn rescaled_maps_positions_and_widths() {
    let tf = rich_tf(ColorSpace::Rgb);
    let scaled = tf.rescaled([-50.0, 100.0], [0.0, 1.0]);
    assert_eq!(scaled.node_span(), Some([0.0, 1.0]));
    assert_close(scaled.opacity[2].x, 70.0 / 150.0, 1e-15);
    assert_close(scaled.gaussians[0].position, 60.0 / 150.0, 1e-15);
    assert_close(scaled.gaussians[0].width, 5.0 / 150.0, 1e-15);
    // The same function in the new coordinates.
    for i in 0..=300 {
        let x = -60.0 + 170.0 * f64::from(i) / 300.0;
        let u = (x + 50.0) / 150.0;
        let (a, b) = (tf.rgba_at(x), scaled.rgba_at(u));
        for c in 0..4 {
            // Away from the step of node 2's full sharpness, where rounding may flip the side.
            if !(24.9..25.1).contains(&x) {
                assert_close(a[c], b[c], 1e-9);
            }
        }
    }
    assert_eq!(tf.rescaled([1.0, 1.0], [0.0, 5.0]), tf);
}

#[test]
fn rescaled_reversed_mirrors_the_function() {
    let tf = Tf1d {
        opacity: vec![
            node(0.0, 0.1, 0.3, 0.4),
            node(10.0, 0.8, 0.7, 0.0),
            node(20.0, 0.3, 0.5, 0.0),
        ],
        colors: vec![color(0.0, [1.0, 0.0, 0.0]), color(20.0, [0.0, 0.0, 1.0])],
        gaussians: vec![Gaussian {
            x_bias: 0.4,
            ..Gaussian::new(5.0, 0.2, 3.0)
        }],
        ..Tf1d::default()
    };
    let flipped = tf.rescaled([0.0, 20.0], [20.0, 0.0]);
    assert!(flipped.validate().is_ok(), "{:?}", flipped.validate());
    assert!(flipped.is_sorted());
    for i in 0..=200 {
        let x = f64::from(i) / 10.0;
        let (a, b) = (tf.rgba_at(x), flipped.rgba_at(20.0 - x));
        for c in 0..4 {
            assert_close(a[c], b[c], 1e-9);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Colour maps.

#[test]
fn library_has_the_named_maps() {
    let names: Vec<&str> = colormap::names().collect();
    for name in [
        "viridis",
        "magma",
        "inferno",
        "plasma",
        "cividis",
        "turbo",
        "grayscale",
        "cool-to-warm",
        "black-body",
        "x-ray",
    ] {
        assert!(names.contains(&name), "{name}");
        assert_eq!(colormap::by_name(name).unwrap().name, name);
    }
    assert_eq!(colormap::all().len(), names.len());
    for alias in ["Cool to Warm", "cool_to_warm", "CoolToWarm", "COOL-TO-WARM"] {
        assert_eq!(
            colormap::by_name(alias).unwrap().name,
            "cool-to-warm",
            "{alias}"
        );
    }
    assert_eq!(
        colormap::by_name("Black-Body Radiation").unwrap().name,
        "black-body"
    );
    assert_eq!(colormap::by_name("X Ray").unwrap().name, "x-ray");
    assert_eq!(colormap::by_name("Viridis").unwrap().name, "viridis");
    assert!(colormap::by_name("no such map").is_none());
}

fn colorous_at(gradient: colorous::Gradient, t: f64) -> [f64; 3] {
    let c = gradient.eval_continuous(t);
    [
        f64::from(c.r) / 255.0,
        f64::from(c.g) / 255.0,
        f64::from(c.b) / 255.0,
    ]
}

#[test]
fn sampled_maps_stay_within_one_level_of_colorous() {
    let maps = [
        ("viridis", colorous::VIRIDIS),
        ("magma", colorous::MAGMA),
        ("inferno", colorous::INFERNO),
        ("plasma", colorous::PLASMA),
        ("cividis", colorous::CIVIDIS),
        ("turbo", colorous::TURBO),
        ("greys", colorous::GREYS),
    ];
    for (name, gradient) in maps {
        let map = colormap::by_name(name).unwrap();
        assert_eq!(map.color_space, ColorSpace::Rgb);
        assert_eq!(map.nodes.len(), SAMPLED_STOPS);
        assert_eq!(map.color_at(0.0), colorous_at(gradient, 0.0), "{name}");
        assert_eq!(map.color_at(1.0), colorous_at(gradient, 1.0), "{name}");
        let tf = Tf1d {
            colors: map.color_nodes([0.0, 1.0]),
            ..Tf1d::default()
        };
        let mut worst = 0.0_f64;
        for i in 0..=4000 {
            let t = f64::from(i) / 4000.0;
            let (ours, theirs) = (tf.color_at(t), colorous_at(gradient, t));
            for c in 0..3 {
                worst = worst.max((ours[c] - theirs[c]).abs());
            }
        }
        // colorous truncates to 8 bits, so one level is as close as any sampling can stay.
        assert!(
            worst <= 1.0 / 255.0 + 1e-9,
            "{name}: {} levels",
            worst * 255.0
        );
    }
}

#[test]
fn paraview_maps_have_their_nodes() {
    let ctw = colormap::by_name("cool-to-warm").unwrap();
    assert_eq!(ctw.color_space, ColorSpace::Diverging);
    // t = 0.5 ends the first interval, which VTK evaluates in Msh (s = 1): close, not exact.
    assert_rgb_close(ctw.color_at(0.5), [0.865, 0.865, 0.865], 1e-4);
    assert_eq!(ctw.nodes[1], (0.5, [0.865, 0.865, 0.865]));
    assert_eq!(
        ctw.color_at(0.0),
        [0.231_372_549_02, 0.298_039_215_686, 0.752_941_176_471]
    );
    let bb = colormap::by_name("black-body").unwrap();
    assert_eq!(bb.color_space, ColorSpace::Rgb);
    assert_eq!(bb.color_at(0.4), [0.901_960_784_314, 0.0, 0.0]);
    assert_rgb_close(
        bb.color_at(0.6),
        [0.901_960_784_314, 0.450_980_392_157, 0.0],
        1e-12,
    );
    let xr = colormap::by_name("x-ray").unwrap();
    assert_eq!(xr.color_at(0.0), [1.0; 3]);
    assert_eq!(xr.color_at(1.0), [0.0; 3]);
    let gray = colormap::by_name("grayscale").unwrap();
    assert_eq!(gray.color_at(0.25), [0.25; 3]);
}

#[test]
fn color_nodes_span_the_range_exactly() {
    let map = colormap::by_name("viridis").unwrap();
    let nodes = map.color_nodes([-1024.0, 3071.0]);
    assert_eq!(nodes.first().unwrap().x, -1024.0);
    assert_eq!(nodes.last().unwrap().x, 3071.0);
    assert!(nodes.windows(2).all(|w| w[0].x < w[1].x));
    let mut tf = rich_tf(ColorSpace::Lab);
    map.apply(&mut tf, [0.0, 10.0]);
    assert_eq!(tf.color_space, ColorSpace::Rgb);
    assert_eq!(tf.colors.len(), SAMPLED_STOPS);
    assert_eq!(tf.color_at(0.0), colorous_at(colorous::VIRIDIS, 0.0));
    assert_eq!(tf.opacity, rich_tf(ColorSpace::Lab).opacity);
}
