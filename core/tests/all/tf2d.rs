//! The 2D transfer function against hand-derived values: each shape's coverage in its core, on
//! its hard boundary, in the middle of its soft edge and outside; the combination of
//! overlapping widgets; rasterization against a brute-force loop over `rgba_at`; hit-testing,
//! dragging, validation and the serde round trip.

#![expect(clippy::float_cmp, reason = "tests compare hand-derived exact values")]
#![allow(
    clippy::unwrap_used,
    reason = "tests panic on failure, helpers included"
)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use voltf_core::tf::two_d::{
    Axis, Domain2d, HandleId, HandleKind, Hit, HitTarget, Side, Tf2d, Tf2dError, Widget2d,
    WidgetShape, Window, edge_weight,
};

/// Value 0..100, gradient 0..50: the normalized plane halves gradient lengths relative to
/// value lengths' units, so anisotropy bugs show.
fn domain() -> Domain2d {
    Domain2d::new([0.0, 100.0], [0.0, 50.0])
}

fn assert_close(found: f64, expected: f64, tolerance: f64) {
    assert!(
        (found - expected).abs() <= tolerance,
        "found {found}, expected {expected} (± {tolerance})"
    );
}

/// A small deterministic generator (xorshift64*), so the random tests need no dependency.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

// ---------------------------------------------------------------------------------------------
// Domain and soft edge.

#[test]
fn domain_normalizes_and_back() {
    let d = Domain2d::new([-10.0, 30.0], [0.0, 8.0]);
    assert_eq!(d.to_normalized([-10.0, 0.0]), [0.0, 0.0]);
    assert_eq!(d.to_normalized([30.0, 8.0]), [1.0, 1.0]);
    assert_eq!(d.to_normalized([0.0, 2.0]), [0.25, 0.25]);
    assert_eq!(d.from_normalized([0.25, 0.25]), [0.0, 2.0]);
    assert_eq!(d.extent(), [40.0, 8.0]);
    // A degenerate range normalizes with extent 1 instead of dividing by zero.
    let flat = Domain2d::new([5.0, 5.0], [0.0, 2.0]);
    assert_eq!(flat.to_normalized([6.0, 1.0]), [1.0, 0.5]);
    assert_eq!(d.texel_center(0, 0, 4, 2), [-5.0, 2.0]);
    assert_eq!(d.texel_center(3, 1, 4, 2), [25.0, 6.0]);
}

#[test]
fn edge_weight_is_the_linear_ramp() {
    assert_eq!(edge_weight(0.0, 0.5), 1.0);
    assert_eq!(edge_weight(0.5, 0.5), 1.0);
    assert_eq!(edge_weight(0.75, 0.5), 0.5);
    assert_eq!(edge_weight(1.0, 0.5), 0.0);
    assert_eq!(edge_weight(1.5, 0.5), 0.0);
    assert_eq!(edge_weight(0.0, 1.0), 1.0);
    assert_eq!(edge_weight(0.25, 1.0), 0.75);
    // Hard edge: the boundary is inside.
    assert_eq!(edge_weight(1.0, 0.0), 1.0);
    assert_eq!(edge_weight(1.000_001, 0.0), 0.0);
    assert_eq!(edge_weight(f64::NAN, 0.0), 0.0);
    assert_eq!(edge_weight(f64::INFINITY, 0.3), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Shapes.

#[test]
fn box_core_edge_boundary_outside() {
    // Centre (40, 20), half sizes (20, 10).
    let soft = Widget2d::boxed([20.0, 60.0], [10.0, 30.0]).with_softness(0.5);
    let hard = soft.clone().with_softness(0.0);
    let d = domain();
    assert_eq!(soft.distance([45.0, 22.0], &d), 0.25);
    assert_eq!(soft.weight_at([40.0, 20.0], &d), 1.0);
    assert_eq!(soft.weight_at([45.0, 22.0], &d), 1.0);
    // d = 15/20 = 0.75 → (1 − 0.75)/0.5.
    assert_eq!(soft.weight_at([55.0, 20.0], &d), 0.5);
    // Along the gradient: d = 7.5/10.
    assert_eq!(soft.weight_at([40.0, 12.5], &d), 0.5);
    assert_eq!(soft.weight_at([60.0, 20.0], &d), 0.0);
    assert_eq!(soft.weight_at([70.0, 20.0], &d), 0.0);
    for on_boundary in [
        [60.0, 20.0],
        [20.0, 20.0],
        [40.0, 30.0],
        [40.0, 10.0],
        [60.0, 30.0],
    ] {
        assert_eq!(hard.weight_at(on_boundary, &d), 1.0, "{on_boundary:?}");
        assert!(hard.contains(on_boundary, &d));
    }
    assert_eq!(hard.weight_at([60.001, 20.0], &d), 0.0);
    assert_eq!(hard.weight_at([40.0, 9.999], &d), 0.0);
    assert_eq!(hard.bounds(&d), [[20.0, 60.0], [10.0, 30.0]]);
}

#[test]
fn box_boundary_is_inside_for_awkward_decimals() {
    let d = domain();
    let hard = Widget2d::boxed([0.1, 0.7], [0.3, 2.9]).with_softness(0.0);
    for p in [[0.1, 1.0], [0.7, 1.0], [0.4, 0.3], [0.4, 2.9], [0.7, 2.9]] {
        assert_eq!(hard.weight_at(p, &d), 1.0, "{p:?}");
    }
}

#[test]
fn ellipse_core_edge_boundary_outside() {
    // Normalized centre (0.5, 0.5), normalized radii (0.2, 0.1).
    let soft = Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], 0.0).with_softness(0.5);
    let hard = soft.clone().with_softness(0.0);
    let d = domain();
    assert_eq!(soft.weight_at([50.0, 25.0], &d), 1.0);
    assert_close(soft.distance([60.0, 25.0], &d), 0.5, 1e-12);
    assert_close(soft.weight_at([65.0, 25.0], &d), 0.5, 1e-12);
    assert_close(soft.weight_at([50.0, 28.75], &d), 0.5, 1e-12);
    assert_eq!(soft.weight_at([70.0, 25.0], &d), 0.0);
    for p in [[70.0, 25.0], [30.0, 25.0], [50.0, 30.0], [50.0, 20.0]] {
        assert_eq!(hard.weight_at(p, &d), 1.0, "{p:?}");
    }
    assert_eq!(hard.weight_at([70.01, 25.0], &d), 0.0);
    assert_eq!(hard.weight_at([60.0, 29.5], &d), 0.0); // (0.5)² + (0.9)² > 1
    assert_eq!(hard.weight_at([60.0, 28.0], &d), 1.0); // (0.5)² + (0.6)² < 1
}

#[test]
fn ellipse_rotation_is_in_the_normalized_plane() {
    let d = domain();
    let rotated = Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], FRAC_PI_4).with_softness(0.0);
    // The end of the major axis lies at 45° in the normalized plane: 0.2 along (1, 1)/√2.
    let r = 0.2 * FRAC_PI_4.cos();
    let tip = d.from_normalized([0.5 + r, 0.5 + r]);
    assert_close(rotated.distance(tip, &d), 1.0, 1e-12);
    assert_eq!(rotated.weight_at(tip, &d), 1.0);
    // In data units that is Δv = 100·r but Δg = 50·r: not 45° there.
    assert_close(tip[0] - 50.0, 2.0 * (tip[1] - 25.0), 1e-12);
}

#[test]
fn ellipse_rotated_90_degrees_swaps_normalized_radii() {
    let d = domain();
    // Normalized radii (0.2, 0.1); swapped: (0.1, 0.2) = data (10, 10).
    let rotated = Widget2d::ellipse([40.0, 20.0], [20.0, 5.0], FRAC_PI_2).with_softness(0.3);
    let swapped = Widget2d::ellipse([40.0, 20.0], [10.0, 10.0], 0.0).with_softness(0.3);
    let mut rng = Rng(7);
    for _ in 0..2000 {
        let p = [rng.range(20.0, 60.0), rng.range(5.0, 35.0)];
        assert_close(rotated.distance(p, &d), swapped.distance(p, &d), 1e-12);
        assert_close(rotated.weight_at(p, &d), swapped.weight_at(p, &d), 1e-12);
    }
    let [b1, b2] = [rotated.bounds(&d), swapped.bounds(&d)];
    for axis in 0..2 {
        for end in 0..2 {
            assert_close(b1[axis][end], b2[axis][end], 1e-12);
        }
    }
    assert_close(b2[0][0], 30.0, 1e-12);
    assert_close(b2[1][1], 30.0, 1e-12);
}

#[test]
fn triangle_width_grows_with_gradient() {
    let d = domain();
    let hard = Widget2d::triangle(50.0, 40.0, 10.0).with_softness(0.0);
    for g in [1.0, 5.0, 12.5, 20.0, 33.0, 40.0] {
        // Width at g: half_width · g / gradient_top.
        let width = 10.0 * g / 40.0;
        assert!(hard.contains([50.0 + width, g], &d), "g = {g}");
        assert!(hard.contains([50.0 - width, g], &d), "g = {g}");
        assert_eq!(hard.weight_at([50.0 + width * 0.999, g], &d), 1.0);
        assert_eq!(hard.weight_at([50.0 + width * 1.001, g], &d), 0.0);
        assert_eq!(hard.weight_at([50.0 - width * 1.001, g], &d), 0.0);
    }
    // The apex is a point, on the boundary.
    assert_eq!(hard.weight_at([50.0, 0.0], &d), 1.0);
    assert_eq!(hard.weight_at([50.1, 0.0], &d), 0.0);
    // Above the top edge: nothing.
    assert_eq!(hard.weight_at([50.0, 40.0], &d), 1.0);
    assert_eq!(hard.weight_at([50.0, 40.001], &d), 0.0);
    assert_eq!(hard.bounds(&d), [[40.0, 60.0], [0.0, 40.0]]);
}

#[test]
fn triangle_band_and_soft_edges() {
    let d = domain();
    let shape = WidgetShape::Triangle {
        value: 50.0,
        gradient_top: 40.0,
        half_width: 10.0,
        gradient_bottom: 10.0,
    };
    let soft = Widget2d::new(shape).with_softness(0.5);
    let hard = soft.clone().with_softness(0.0);
    // Below the bottom: nothing; on it: inside.
    assert_eq!(hard.weight_at([50.0, 9.99], &d), 0.0);
    assert_eq!(hard.weight_at([50.0, 10.0], &d), 1.0);
    assert_eq!(hard.weight_at([50.0, 0.0], &d), 0.0);
    // Band centre 25, half-height 15. At g = 25 the width is 6.25.
    assert_eq!(soft.distance([50.0, 25.0], &d), 0.0);
    assert_eq!(soft.weight_at([50.0, 25.0], &d), 1.0);
    assert_eq!(soft.distance([50.0 + 0.5 * 6.25, 25.0], &d), 0.5);
    assert_eq!(soft.weight_at([50.0 + 0.75 * 6.25, 25.0], &d), 0.5);
    // The vertical term: d = 11.25/15 = 0.75 near the top and the bottom.
    assert_eq!(soft.weight_at([50.0, 36.25], &d), 0.5);
    assert_eq!(soft.weight_at([50.0, 13.75], &d), 0.5);
    assert_eq!(soft.weight_at([50.0, 40.0], &d), 0.0);
    // Both terms: the larger wins. At g = 20 the width is 5 and the vertical term 1/3.
    assert_eq!(soft.distance([52.0, 20.0], &d), 0.4);
    assert_close(soft.distance([51.0, 20.0], &d), 1.0 / 3.0, 1e-15);
    assert_eq!(hard.bounds(&d), [[40.0, 60.0], [10.0, 40.0]]);
}

/// The square [20, 60] × [10, 30] in data units: [0.2, 0.6]² in the normalized plane, so its
/// inscribed radius there is 0.2.
fn square_polygon() -> Widget2d {
    Widget2d::polygon(vec![[20.0, 10.0], [60.0, 10.0], [60.0, 30.0], [20.0, 30.0]])
}

#[test]
fn polygon_core_edge_boundary_outside() {
    let d = domain();
    let soft = square_polygon().with_softness(0.5);
    let hard = soft.clone().with_softness(0.0);
    assert_close(soft.distance([40.0, 20.0], &d), 0.0, 1e-12);
    assert_eq!(soft.weight_at([40.0, 20.0], &d), 1.0);
    // 0.05 normalized from the left edge (5 data units): d = 1 − 0.05/0.2 = 0.75.
    assert_close(soft.distance([25.0, 20.0], &d), 0.75, 1e-12);
    assert_close(soft.weight_at([25.0, 20.0], &d), 0.5, 1e-12);
    // 0.05 normalized from the bottom edge is 2.5 gradient units: isotropic in the plane.
    assert_close(soft.weight_at([40.0, 12.5], &d), 0.5, 1e-12);
    // 0.05 normalized outside: d = 1.25.
    assert_close(soft.distance([15.0, 20.0], &d), 1.25, 1e-12);
    assert_eq!(soft.weight_at([20.0, 20.0], &d), 0.0);
    for p in [
        [20.0, 20.0],
        [60.0, 20.0],
        [40.0, 10.0],
        [40.0, 30.0],
        [60.0, 30.0],
    ] {
        assert_eq!(hard.weight_at(p, &d), 1.0, "{p:?}");
    }
    assert_eq!(hard.weight_at([19.99, 20.0], &d), 0.0);
    assert_eq!(hard.weight_at([40.0, 30.01], &d), 0.0);
    assert_eq!(hard.bounds(&d), [[20.0, 60.0], [10.0, 30.0]]);
}

#[test]
fn polygon_inradius_of_a_right_triangle() {
    // Normalized legs 0.3 and 0.4, hypotenuse 0.5: inradius (0.3 + 0.4 − 0.5)/2 = 0.1, centre
    // (0.1, 0.1) from the right angle.
    let d = domain();
    let tri = Widget2d::polygon(vec![
        d.from_normalized([0.0, 0.0]),
        d.from_normalized([0.3, 0.0]),
        d.from_normalized([0.0, 0.4]),
    ]);
    assert_close(tri.distance(d.from_normalized([0.1, 0.1]), &d), 0.0, 2e-3);
    // 0.05 from both legs: d = 1 − 0.05/0.1.
    assert_close(tri.distance(d.from_normalized([0.05, 0.05]), &d), 0.5, 2e-3);
    assert!(tri.contains(d.from_normalized([0.29, 0.001]), &d));
    assert!(!tri.contains(d.from_normalized([0.2, 0.2]), &d));
}

#[test]
fn concave_polygon_uses_the_even_odd_inside() {
    let d = Domain2d::new([0.0, 1.0], [0.0, 1.0]);
    // An L: the notch [0.5, 1] × [0.5, 1] is outside.
    let l = Widget2d::polygon(vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 0.5],
        [0.5, 0.5],
        [0.5, 1.0],
        [0.0, 1.0],
    ])
    .with_softness(0.0);
    assert_eq!(l.weight_at([0.25, 0.75], &d), 1.0);
    assert_eq!(l.weight_at([0.75, 0.25], &d), 1.0);
    assert_eq!(l.weight_at([0.75, 0.75], &d), 0.0);
    assert_eq!(l.weight_at([0.5, 0.75], &d), 1.0);
}

// ---------------------------------------------------------------------------------------------
// Combination and rasterization.

#[test]
fn overlapping_widgets_sum_opacity_and_average_colour() {
    let d = domain();
    let red = Widget2d::boxed([20.0, 60.0], [10.0, 30.0])
        .with_softness(0.0)
        .with_opacity(0.3)
        .with_color([1.0, 0.0, 0.0]);
    let blue = Widget2d::boxed([40.0, 80.0], [0.0, 20.0])
        .with_softness(0.0)
        .with_opacity(0.5)
        .with_color([0.0, 0.0, 1.0]);
    let tf = Tf2d::new(vec![red, blue]);
    let both = tf.rgba_at([50.0, 15.0], &d);
    assert_close(both[0], 0.375, 1e-15);
    assert_eq!(both[1], 0.0);
    assert_close(both[2], 0.625, 1e-15);
    assert_close(both[3], 0.8, 1e-15);
    assert_eq!(tf.rgba_at([30.0, 25.0], &d), [1.0, 0.0, 0.0, 0.3]);
    assert_eq!(tf.rgba_at([70.0, 5.0], &d), [0.0, 0.0, 1.0, 0.5]);
    assert_eq!(tf.rgba_at([90.0, 45.0], &d), [0.0; 4]);
    // Opacity saturates at 1; the order of the widgets does not matter.
    let mut strong = tf.clone();
    strong.widgets[0].opacity = 0.9;
    strong.widgets.reverse();
    let [r, _, b, a] = strong.rgba_at([50.0, 15.0], &d);
    assert_eq!(a, 1.0);
    assert_close(r, 0.9 / 1.4, 1e-15);
    assert_close(b, 0.5 / 1.4, 1e-15);
}

fn random_widget(rng: &mut Rng, d: &Domain2d) -> Widget2d {
    let [v_lo, v_hi] = d.value;
    let [_, g_hi] = d.gradient;
    let kind = (rng.next_f64() * 4.0) as usize;
    let widget = match kind {
        0 => Widget2d::new(WidgetShape::Triangle {
            value: rng.range(v_lo, v_hi),
            gradient_top: rng.range(0.2, 1.1) * g_hi,
            half_width: rng.range(0.02, 0.3) * (v_hi - v_lo),
            gradient_bottom: rng.range(0.0, 0.15) * g_hi,
        }),
        1 => {
            let v = [rng.range(v_lo - 10.0, v_hi), rng.range(v_lo, v_hi + 10.0)];
            let g = [rng.range(-1.0, g_hi), rng.range(0.0, g_hi + 3.0)];
            Widget2d::boxed(v, g)
        }
        2 => Widget2d::ellipse(
            [rng.range(v_lo, v_hi), rng.range(0.0, g_hi)],
            [rng.range(1.0, 40.0), rng.range(0.5, 15.0)],
            rng.range(-3.2, 3.2),
        ),
        _ => {
            let c = [rng.range(v_lo, v_hi), rng.range(0.0, g_hi)];
            let n = 3 + (rng.next_f64() * 5.0) as usize;
            let points = (0..n)
                .map(|k| {
                    let t = std::f64::consts::TAU * (k as f64 + rng.range(0.0, 0.8)) / n as f64;
                    let r = rng.range(0.3, 1.0);
                    [c[0] + 30.0 * r * t.cos(), c[1] + 12.0 * r * t.sin()]
                })
                .collect();
            Widget2d::polygon(points)
        }
    };
    widget
        .with_color([rng.next_f64(), rng.next_f64(), rng.next_f64()])
        .with_opacity(rng.next_f64())
        .with_softness(if kind == 1 { 0.0 } else { rng.next_f64() })
}

#[test]
fn rasterization_equals_rgba_at_texel_centres() {
    let d = Domain2d::new([-10.0, 90.0], [0.0, 40.0]);
    let mut rng = Rng(0x5eed_1234);
    for round in 0..4 {
        let widgets: Vec<_> = (0..8).map(|_| random_widget(&mut rng, &d)).collect();
        let tf = Tf2d::new(widgets);
        tf.validate().unwrap();
        let (width, height) = (67, 43);
        let table = tf.rasterize(&d, width, height);
        assert_eq!(
            (table.width, table.height, table.rgba.len()),
            (width, height, width * height)
        );
        let mut covered = 0;
        for j in 0..height {
            for i in 0..width {
                // The texel centre written out, row 0 at the lowest gradient.
                let v = -10.0 + (90.0 - -10.0) * (i as f64 + 0.5) / width as f64;
                let g = 0.0 + (40.0 - 0.0) * (j as f64 + 0.5) / height as f64;
                let expected = tf.rgba_at([v, g], &d).map(|x| x as f32);
                assert_eq!(
                    table.rgba[j * width + i],
                    expected,
                    "round {round}, texel ({i}, {j})"
                );
                assert_eq!(table.get(i, j), Some(expected));
                covered += usize::from(expected[3] > 0.0);
            }
        }
        assert!(
            covered > 100,
            "round {round}: only {covered} texels covered"
        );
    }
}

#[test]
fn layers_equal_rgba_at_3d_at_their_centres_and_windows_weigh_as_derived_by_hand() {
    let d = Domain2d::new([-10.0, 90.0], [0.0, 40.0]);
    let mut rng = Rng(0x3d3d_0001);
    let widgets: Vec<_> = (0..6)
        .map(|k| {
            let w = random_widget(&mut rng, &d);
            if k % 3 == 2 {
                w
            } else {
                let lo = rng.range(-2.0, 1.0);
                w.with_window(Window::new([lo, lo + rng.range(0.2, 2.0)], rng.next_f64()))
            }
        })
        .collect();
    let tf = Tf2d::new(widgets).with_third(Axis::SecondDerivative);
    tf.validate().unwrap();
    let (width, height, depth) = (31, 17, 9);
    let third = [-2.0, 2.0];
    let table = tf.rasterize_3d(&d, third, width, height, depth);
    assert_eq!(table.rgba.len(), width * height * depth);
    let mut differs = 0;
    for k in 0..depth {
        let z = -2.0 + 4.0 * (k as f64 + 0.5) / depth as f64;
        assert_eq!(table.layer_center(k), z);
        for j in 0..height {
            for i in 0..width {
                let [v, g] = d.texel_center(i, j, width, height);
                let expected = tf.rgba_at_3d([v, g], z, &d).map(|x| x as f32);
                assert_eq!(
                    table.get_3d(i, j, k),
                    Some(expected),
                    "texel ({i}, {j}, {k})"
                );
                differs += usize::from(expected != table.get_3d(i, j, 0).unwrap());
            }
        }
    }
    assert!(
        differs > 50,
        "the windows change only {differs} entries across layers"
    );

    // One hard box of opacity 0.8 windowed on [2, 4] with softness 0.5: half-range 1, so the
    // weight is 1 on [2.5, 3.5] and (1 − |z − 3|)/0.5 beyond; the value × |∇| plane as before.
    let boxed = Widget2d::boxed([0.0, 10.0], [0.0, 10.0])
        .with_softness(0.0)
        .with_opacity(0.8)
        .with_window(Window::new([2.0, 4.0], 0.5));
    let tf = Tf2d::new(vec![boxed]).with_third(Axis::Channel(1));
    let at = |z: f64| tf.rgba_at_3d([5.0, 5.0], z, &d)[3];
    assert_close(at(3.0), 0.8, 1e-15);
    assert_close(at(2.25), 0.8 * 0.5, 1e-15);
    assert_close(at(3.9), 0.8 * 0.2, 1e-12);
    assert_eq!(at(1.99), 0.0);
    // rgba_at, and a TF without a third axis, ignore the windows.
    assert_close(tf.rgba_at([5.0, 5.0], &d)[3], 0.8, 1e-15);
    let mut flat = tf.clone();
    flat.third = None;
    assert_eq!(flat.rgba_at_3d([5.0, 5.0], 0.0, &d)[3], 0.8);
    assert!(
        flat.validate().is_err(),
        "a window without a third axis is refused"
    );
}

#[test]
fn axes_are_validated_and_round_trip_through_json() {
    let tf = Tf2d::new(vec![
        Widget2d::boxed([0.0, 1.0], [-3.0, 3.0]).with_window(Window::new([0.2, 0.6], 0.25)),
    ])
    .with_axis(Axis::SecondDerivative)
    .with_third(Axis::Channel(1));
    tf.validate().unwrap();
    let json = serde_json::to_value(&tf).unwrap();
    assert_eq!(json["axis"], "second_derivative");
    assert_eq!(json["third"]["channel"], 1);
    assert_eq!(json["widgets"][0]["window"]["range"][1], 0.6);
    let back: Tf2d = serde_json::from_value(json).unwrap();
    assert_eq!(back, tf);
    // The default axis is not written, so older presets stay byte-identical.
    let plain = serde_json::to_value(Tf2d::new(vec![])).unwrap();
    assert!(plain.get("axis").is_none() && plain.get("third").is_none());
    let same = Tf2d::new(vec![]).with_third(Axis::GradientMagnitude);
    assert!(matches!(same.validate(), Err(Tf2dError::SameAxes(_))));
    let far = Tf2d::new(vec![]).with_axis(Axis::Channel(16));
    assert!(matches!(far.validate(), Err(Tf2dError::AxisChannel { .. })));
    let mut inverted = tf.clone();
    inverted.widgets[0].window = Some(Window::new([0.6, 0.2], 0.0));
    assert!(inverted.validate().is_err());
}

#[test]
fn rasterization_layout_and_rgba8() {
    let d = Domain2d::new([0.0, 4.0], [0.0, 2.0]);
    // Covers only the texel centred at (0.5, 0.5): column 0, row 0 (lowest gradient).
    let tf = Tf2d::new(vec![
        Widget2d::boxed([0.0, 1.0], [0.0, 1.0])
            .with_softness(0.0)
            .with_opacity(1.0)
            .with_color([1.0, 0.5, 0.0]),
    ]);
    let table = tf.rasterize(&d, 4, 2);
    assert_eq!(table.rgba[0], [1.0, 0.5, 0.0, 1.0]);
    assert!(table.rgba[1..].iter().all(|t| *t == [0.0; 4]));
    let bytes = table.to_rgba8();
    assert_eq!(bytes.len(), 4 * 2 * 4);
    assert_eq!(bytes[..4], [255, 128, 0, 255]);
    assert!(bytes[4..].iter().all(|&b| b == 0));
    assert_eq!(table.get(4, 0), None);
    assert!(tf.rasterize(&d, 0, 5).rgba.is_empty());
}

// ---------------------------------------------------------------------------------------------
// Hit-testing, handles, drags, outlines.

#[test]
fn hit_test_prefers_handles_then_topmost() {
    let d = domain();
    let bottom = Widget2d::boxed([20.0, 60.0], [10.0, 30.0]);
    let top = Widget2d::boxed([40.0, 80.0], [20.0, 40.0]);
    let tf = Tf2d::new(vec![bottom, top]);
    let tol = 0.02;
    // Inside both bodies, far from handles: the topmost body.
    assert_eq!(
        tf.hit_test([50.0, 25.0], &d, tol),
        Some(Hit {
            widget: 1,
            target: HitTarget::Body
        })
    );
    // The bottom widget's top-right corner lies inside the top widget's body: handle wins.
    let hit = tf.hit_test([60.5, 30.2], &d, tol).unwrap();
    assert_eq!(
        hit,
        Hit {
            widget: 0,
            target: HitTarget::Handle(HandleId::Corner {
                value_hi: true,
                gradient_hi: true
            })
        }
    );
    // Only in the bottom widget.
    assert_eq!(
        tf.hit_test([25.0, 12.0], &d, tol),
        Some(Hit {
            widget: 0,
            target: HitTarget::Body
        })
    );
    assert_eq!(tf.hit_test([95.0, 45.0], &d, tol), None);
    // Two handles at the same place: the topmost widget's.
    let same = Tf2d::new(vec![
        Widget2d::boxed([20.0, 60.0], [10.0, 30.0]),
        Widget2d::boxed([20.0, 60.0], [10.0, 30.0]),
    ]);
    assert_eq!(same.hit_test([20.0, 10.0], &d, tol).unwrap().widget, 1);
    // The tolerance is normalized: 0.02 is 2 value units but only 1 gradient unit.
    assert!(tf.hit_test([21.9, 5.0], &d, tol).is_none());
    assert!(matches!(
        tf.hit_test([40.0, 9.1], &d, tol).unwrap().target,
        HitTarget::Handle(HandleId::Edge {
            side: Side::GradientLo
        })
    ));
    assert!(tf.hit_test([40.0, 8.9], &d, tol).is_none());
}

#[test]
fn handles_sit_on_the_shapes() {
    let d = domain();
    let shapes = [
        Widget2d::triangle(50.0, 40.0, 10.0),
        Widget2d::boxed([20.0, 60.0], [10.0, 30.0]),
        Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], 0.7),
        square_polygon(),
    ];
    for w in &shapes {
        let handles = w.handles(&d);
        assert!(!handles.is_empty());
        for h in &handles {
            if h.kind == HandleKind::Rotate {
                // 0.05 normalized beyond the second axis.
                assert!(!w.contains(h.pos, &d));
            } else {
                assert_close(w.distance(h.pos, &d), 1.0, 1e-9);
            }
        }
    }
    let tri = shapes[0].handles(&d);
    assert_eq!(tri[1].id, HandleId::TopWidth { right: true });
    assert_eq!(tri[1].pos, [60.0, 40.0]);
    assert_eq!(tri[3].id, HandleId::BottomGradient);
    assert_eq!(tri[3].pos, [50.0, 0.0]);
    assert_eq!(shapes[1].handles(&d).len(), 8);
    assert_eq!(shapes[2].handles(&d).len(), 5);
    assert_eq!(shapes[3].handles(&d)[2].id, HandleId::Vertex { index: 2 });
}

#[test]
fn dragging_the_body_moves_the_bounds() {
    let d = domain();
    let delta = [7.5, -3.25];
    let from = [40.0, 20.0];
    let to = [from[0] + delta[0], from[1] + delta[1]];
    for w in [
        Widget2d::boxed([20.0, 60.0], [10.0, 30.0]),
        Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], 0.7),
        square_polygon(),
        Widget2d::triangle(50.0, 40.0, 10.0),
    ] {
        let before = w.bounds(&d);
        let mut moved = w.clone();
        assert!(moved.drag(HitTarget::Body, from, to, &d));
        let after = moved.bounds(&d);
        // The triangle's apex stays at |∇| = 0: it moves along the value axis only.
        let is_triangle = matches!(w.shape, WidgetShape::Triangle { .. });
        let step = [delta[0], if is_triangle { 0.0 } else { delta[1] }];
        for axis in 0..2 {
            for end in 0..2 {
                assert_close(after[axis][end], before[axis][end] + step[axis], 1e-12);
            }
        }
    }
}

#[test]
fn dragging_handles_keeps_shapes_valid() {
    let d = domain();
    // Box corner dragged past the opposite corner stops there.
    let mut b = Widget2d::boxed([20.0, 60.0], [10.0, 30.0]);
    let corner = HitTarget::Handle(HandleId::Corner {
        value_hi: true,
        gradient_hi: false,
    });
    assert!(b.drag(corner, [60.0, 10.0], [65.0, 12.0], &d));
    assert_eq!(
        b.shape,
        WidgetShape::Box {
            value: [20.0, 65.0],
            gradient: [12.0, 30.0]
        }
    );
    b.drag(corner, [65.0, 12.0], [0.0, 50.0], &d);
    assert_eq!(
        b.shape,
        WidgetShape::Box {
            value: [20.0, 20.0],
            gradient: [30.0, 30.0]
        }
    );
    b.validate().unwrap();
    let edge = HitTarget::Handle(HandleId::Edge {
        side: Side::ValueLo,
    });
    b.drag(edge, [20.0, 30.0], [10.0, 0.0], &d);
    assert_eq!(
        b.shape,
        WidgetShape::Box {
            value: [10.0, 20.0],
            gradient: [30.0, 30.0]
        }
    );

    // Triangle: the top cannot go below the bottom, the bottom not below 0 or above the top,
    // the half-width not below 0.
    let mut t = Widget2d::new(WidgetShape::Triangle {
        value: 50.0,
        gradient_top: 40.0,
        half_width: 10.0,
        gradient_bottom: 10.0,
    });
    t.drag(
        HitTarget::Handle(HandleId::TopGradient),
        [50.0, 40.0],
        [50.0, 0.0],
        &d,
    );
    assert!(matches!(t.shape, WidgetShape::Triangle { gradient_top, .. } if gradient_top == 10.0));
    t.drag(
        HitTarget::Handle(HandleId::TopWidth { right: false }),
        [40.0, 10.0],
        [35.0, 30.0],
        &d,
    );
    assert!(matches!(
        t.shape,
        WidgetShape::Triangle { gradient_top, half_width, .. } if gradient_top == 30.0 && half_width == 15.0
    ));
    t.drag(
        HitTarget::Handle(HandleId::TopWidth { right: true }),
        [65.0, 30.0],
        [20.0, 30.0],
        &d,
    );
    assert!(matches!(t.shape, WidgetShape::Triangle { half_width, .. } if half_width == 0.0));
    t.drag(
        HitTarget::Handle(HandleId::BottomGradient),
        [50.0, 10.0],
        [50.0, 99.0],
        &d,
    );
    assert!(
        matches!(t.shape, WidgetShape::Triangle { gradient_bottom, .. } if gradient_bottom == 30.0)
    );
    t.drag(
        HitTarget::Handle(HandleId::BottomGradient),
        [50.0, 30.0],
        [50.0, -5.0],
        &d,
    );
    assert!(
        matches!(t.shape, WidgetShape::Triangle { gradient_bottom, .. } if gradient_bottom == 0.0)
    );
    t.validate().unwrap();

    // Ellipse: a radius handle follows its own axis; the rotation handle sets the angle.
    let mut e = Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], 0.0);
    let radius0 = HitTarget::Handle(HandleId::Radius {
        axis: 0,
        negative: false,
    });
    // Across the axis the radius does not change; along it, it does.
    e.drag(radius0, [70.0, 25.0], [80.0, 40.0], &d);
    let WidgetShape::Ellipse { radii, .. } = e.shape else {
        unreachable!()
    };
    assert_close(radii[0], 30.0, 1e-12);
    assert_close(radii[1], 5.0, 1e-12);
    e.drag(radius0, [80.0, 25.0], [0.0, 25.0], &d);
    let WidgetShape::Ellipse { radii, .. } = e.shape else {
        unreachable!()
    };
    assert_eq!(radii[0], 0.0);
    let mut e = Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], 0.0);
    let rotate = e
        .handles(&d)
        .into_iter()
        .find(|h| h.id == HandleId::Rotate)
        .unwrap();
    // The handle starts straight above the centre (normalized distance 0.15); move it to the
    // normalized direction (−1, 1)/√2: a further 45° counter-clockwise.
    let s = 0.15 * FRAC_PI_4.sin();
    let target = d.from_normalized([0.5 - s, 0.5 + s]);
    e.drag(HitTarget::Handle(HandleId::Rotate), rotate.pos, target, &d);
    let WidgetShape::Ellipse { rotation, .. } = e.shape else {
        unreachable!()
    };
    assert_close(rotation, FRAC_PI_4, 1e-12);

    // Polygon vertex.
    let mut p = square_polygon();
    p.drag(
        HitTarget::Handle(HandleId::Vertex { index: 2 }),
        [60.0, 30.0],
        [70.0, 35.0],
        &d,
    );
    let WidgetShape::Polygon { points } = &p.shape else {
        unreachable!()
    };
    assert_eq!(points[2], [70.0, 35.0]);
    // A handle of another shape, or a vertex that does not exist, changes nothing.
    let before = p.clone();
    assert!(!p.drag(HitTarget::Handle(HandleId::Rotate), [0.0; 2], [1.0; 2], &d));
    assert!(!p.drag(
        HitTarget::Handle(HandleId::Vertex { index: 9 }),
        [0.0; 2],
        [1.0; 2],
        &d
    ));
    assert_eq!(p, before);
}

#[test]
fn outlines_are_closed_boundaries() {
    let d = domain();
    let b = Widget2d::boxed([20.0, 60.0], [10.0, 30.0]).outline(&d, 64);
    assert_eq!(
        b,
        vec![
            [20.0, 10.0],
            [60.0, 10.0],
            [60.0, 30.0],
            [20.0, 30.0],
            [20.0, 10.0]
        ]
    );
    let t = Widget2d::triangle(50.0, 40.0, 10.0).outline(&d, 64);
    assert_eq!(
        t,
        vec![[50.0, 0.0], [60.0, 40.0], [40.0, 40.0], [50.0, 0.0]]
    );
    let trapezoid = Widget2d::new(WidgetShape::Triangle {
        value: 50.0,
        gradient_top: 40.0,
        half_width: 10.0,
        gradient_bottom: 20.0,
    })
    .outline(&d, 64);
    assert_eq!(trapezoid[..2], [[45.0, 20.0], [55.0, 20.0]]);
    let ellipse = Widget2d::ellipse([50.0, 25.0], [20.0, 5.0], 1.1);
    let e = ellipse.outline(&d, 48);
    assert_eq!(e.len(), 49);
    assert_eq!(e.first(), e.last());
    for p in &e {
        assert_close(ellipse.distance(*p, &d), 1.0, 1e-12);
    }
    assert_eq!(square_polygon().outline(&d, 3).len(), 5);
}

// ---------------------------------------------------------------------------------------------
// Validation and serde.

#[test]
fn validation_names_the_problem_and_the_widget() {
    let ok = Widget2d::boxed([0.0, 1.0], [0.0, 1.0]);
    ok.validate().unwrap();
    let bad_color = ok.clone().with_color([0.0, 1.5, 0.0]);
    assert_eq!(
        bad_color.validate(),
        Err(Tf2dError::OutsideUnitRange {
            field: "color[1]".into(),
            found: 1.5
        })
    );
    assert!(matches!(
        ok.clone().with_opacity(f64::NAN).validate(),
        Err(Tf2dError::NonFinite { .. })
    ));
    assert!(matches!(
        ok.clone().with_softness(-0.1).validate(),
        Err(Tf2dError::OutsideUnitRange { .. })
    ));
    let inverted = Widget2d::new(WidgetShape::Box {
        value: [2.0, 1.0],
        gradient: [0.0, 1.0],
    });
    assert!(matches!(
        inverted.validate(),
        Err(Tf2dError::Inverted { .. })
    ));
    assert_eq!(
        Widget2d::polygon(vec![[0.0, 0.0], [1.0, 1.0]]).validate(),
        Err(Tf2dError::TooFewPoints { count: 2 })
    );
    assert!(matches!(
        Widget2d::ellipse([0.0, 0.0], [1.0, -1.0], 0.0).validate(),
        Err(Tf2dError::Negative { .. })
    ));
    let upside_down = Widget2d::new(WidgetShape::Triangle {
        value: 0.0,
        gradient_top: 1.0,
        half_width: 1.0,
        gradient_bottom: 2.0,
    });
    assert!(matches!(
        upside_down.validate(),
        Err(Tf2dError::Inverted { .. })
    ));
    assert!(matches!(
        Widget2d::triangle(0.0, 1.0, -1.0).validate(),
        Err(Tf2dError::Negative { .. })
    ));
    assert!(matches!(
        Widget2d::polygon(vec![[0.0, 0.0], [1.0, f64::INFINITY], [1.0, 0.0]]).validate(),
        Err(Tf2dError::NonFinite { .. })
    ));
    let tf = Tf2d::new(vec![ok.clone(), ok, bad_color]);
    let err = tf.validate().unwrap_err();
    assert!(matches!(&err, Tf2dError::Widget { index: 2, .. }));
    assert_eq!(
        err.to_string(),
        "2D TF widget 2: color[1] = 1.5 is outside [0, 1]"
    );
}

#[test]
fn serde_round_trip_of_every_shape() {
    let tf = Tf2d::new(vec![
        Widget2d::new(WidgetShape::Triangle {
            value: 12.5,
            gradient_top: 30.0,
            half_width: 4.0,
            gradient_bottom: 2.0,
        })
        .with_color([0.1, 0.2, 0.3]),
        Widget2d::boxed([1.0, 2.0], [3.0, 4.0]).with_opacity(0.7),
        Widget2d::ellipse([5.0, 6.0], [7.0, 8.0], 0.123_456_789).with_softness(0.9),
        Widget2d::polygon(vec![[0.0, 0.0], [1.0, 0.1], [0.3, 0.9], [-0.2, 0.4]]),
    ]);
    for w in &tf.widgets {
        let json = serde_json::to_string(w).unwrap();
        let back: Widget2d = serde_json::from_str(&json).unwrap();
        assert_eq!(&back, w, "{json}");
    }
    let json = serde_json::to_string_pretty(&tf).unwrap();
    let back: Tf2d = serde_json::from_str(&json).unwrap();
    assert_eq!(back, tf);
    let round_trip: Domain2d =
        serde_json::from_str(&serde_json::to_string(&domain()).unwrap()).unwrap();
    assert_eq!(round_trip, domain());
    // The defaults the serialized form may omit.
    let short: Widget2d = serde_json::from_str(
        r#"{"shape": {"kind": "triangle", "value": 1, "gradient_top": 2, "half_width": 3},
            "color": [1, 1, 1], "opacity": 0.5}"#,
    )
    .unwrap();
    assert_eq!(short, Widget2d::triangle(1.0, 2.0, 3.0).with_softness(0.0));
}
