//! The pre-integrated table against a dense numerical reference written here: every entry
//! composited from ≥ 2048 homogeneous sub-segments of the same TF, on smooth and sharp TFs.

#![expect(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "tests: a panic is a failure, and some values are exact by construction"
)]

use crate::support;
use voltf_core::Progress;
use voltf_core::preint::{
    GradientWeighting, PreintError, PreintParams, PreintTable, PreintegrationMode, preintegrate,
    preintegrate_with_progress,
};
use voltf_core::tf::{IsoSurface, Lut1d};

/// The TF between texel centres, linear, clamped at the ends (written independently of the
/// library's interpolation).
fn lut_at(lut: &Lut1d, s: f64) -> [f64; 4] {
    let n = lut.rgba.len();
    let [lo, hi] = lut.range;
    let t = (s - lo) / (hi - lo) * n as f64 - 0.5;
    if t <= 0.0 {
        return lut.rgba[0].map(f64::from);
    }
    if t >= (n - 1) as f64 {
        return lut.rgba[n - 1].map(f64::from);
    }
    let k = t.floor() as usize;
    let f = t - k as f64;
    std::array::from_fn(|c| {
        f64::from(lut.rgba[k][c]) * (1.0 - f) + f64::from(lut.rgba[k + 1][c]) * f
    })
}

/// Dense reference for one segment: `samples` homogeneous pieces of the LUT composited front
/// to back.
fn reference(lut: &Lut1d, sf: f64, sb: f64, d: f64, unit: f64, samples: usize) -> [f64; 4] {
    support::dense_segment(|s| lut_at(lut, s), [sf, sb], d, unit, samples)
}

/// A tiny deterministic generator (no dependency, same numbers everywhere).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

fn lut_from(range: [f64; 2], n: usize, f: impl Fn(f64) -> [f32; 4]) -> Lut1d {
    Lut1d {
        range,
        rgba: (0..n)
            .map(|k| f(Lut1d::texel_center(range, n, k)))
            .collect(),
    }
}

fn test_tfs() -> Vec<(&'static str, Lut1d)> {
    let range = [0.0, 255.0];
    let mut rng = Lcg(7);
    let random: Vec<[f32; 4]> = (0..256)
        .map(|_| [rng.next(), rng.next(), rng.next(), rng.next()])
        .collect();
    vec![
        (
            "smooth ramp",
            lut_from(range, 256, |s| {
                let t = (s / 255.0) as f32;
                [t, 1.0 - t, 0.5, 0.6 * t]
            }),
        ),
        (
            "thin peak",
            lut_from(range, 256, |s| {
                let on = (s - 100.5).abs() < 1.0;
                [1.0, 0.8, 0.2, if on { 0.95 } else { 0.0 }]
            }),
        ),
        (
            "step",
            lut_from(range, 256, |s| {
                if s < 128.0 {
                    [1.0, 0.0, 0.0, 0.05]
                } else {
                    [0.0, 0.2, 1.0, 0.8]
                }
            }),
        ),
        (
            "random (Fig. 39)",
            Lut1d {
                range,
                rgba: random,
            },
        ),
        (
            "opaque band",
            lut_from(range, 256, |s| {
                let on = (60.0..70.0).contains(&s);
                [0.3, 0.9, 0.4, if on { 1.0 } else { 0.02 }]
            }),
        ),
    ]
}

fn table(lut: &Lut1d, size: usize, d: f64, mode: PreintegrationMode) -> PreintTable {
    let params = PreintParams {
        mode,
        ..PreintParams::new(size, lut.range, d)
    };
    preintegrate(lut, &[], &params).unwrap()
}

fn texel_width(lut: &Lut1d) -> f64 {
    (lut.range[1] - lut.range[0]) / lut.rgba.len() as f64
}

fn max_error(t: &PreintTable, lut: &Lut1d, samples: usize, stride: usize) -> (f64, usize, usize) {
    let mut worst = (0.0, 0, 0);
    for j in (0..t.size).step_by(stride) {
        for i in (0..t.size).step_by(stride) {
            // The midpoint rule converges slowly where σ = −ln(1 − a) climbs steeply (a → 1
            // inside one texel): at least 64 samples per texel crossed, and `samples` in all.
            let texels = (t.scalar_at(i) - t.scalar_at(j)).abs() / texel_width(lut);
            let samples = samples.max((64.0 * texels) as usize);
            let want = reference(
                lut,
                t.scalar_at(i),
                t.scalar_at(j),
                t.params.step_len_world,
                1.0,
                samples,
            );
            support::track_worst(&mut worst, t.at(i, j), want, i, j);
        }
    }
    worst
}

#[test]
fn exact_matches_the_dense_reference() {
    for (name, lut) in test_tfs() {
        for (size, d) in [(64, 1.0), (64, 4.0), (256, 1.0)] {
            let t = table(&lut, size, d, PreintegrationMode::Exact);
            // Every entry at N = 64, every 5th row and column at N = 256.
            let stride = if size > 64 { 5 } else { 1 };
            let (e, i, j) = max_error(&t, &lut, 2048, stride);
            assert!(
                e <= 1e-3,
                "{name}, N = {size}, d = {d}: error {e} at ({i}, {j})"
            );
        }
    }
}

/// One homogeneous piece of the reference, from w0 to w1 of a segment of length d.
fn reference_piece(lut: &Lut1d, sf: f64, sb: f64, d: f64, w0: f64, w1: f64) -> [f64; 4] {
    let w = 0.5 * (w0 + w1);
    let [r, g, b, a] = lut_at(lut, (1.0 - w) * sf + w * sb);
    let sigma = -(1.0 - a.min(1.0 - 1e-6)).ln();
    let alpha = 1.0 - (-sigma * d * (w1 - w0)).exp();
    [r * alpha, g * alpha, b * alpha, alpha]
}

fn over(f: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let t = 1.0 - f[3];
    std::array::from_fn(|c| f[c] + t * b[c])
}

/// Dense reference with iso-surfaces: the segment in `samples` pieces, each piece that holds a
/// crossing split there, the surface (premultiplied) composited at its place in ray order.
fn reference_with_iso(
    lut: &Lut1d,
    sf: f64,
    sb: f64,
    d: f64,
    iso: &[IsoSurface],
    samples: usize,
) -> [f64; 4] {
    // Crossings: sf < v <= sb (front colour) or sb < v <= sf (back colour).
    let mut cuts: Vec<(f64, [f64; 4])> = iso
        .iter()
        .filter(|s| s.enabled)
        .filter_map(|s| {
            let v = s.value;
            let rgba = if sf < v && v <= sb {
                s.front
            } else if sb < v && v <= sf {
                s.back
            } else {
                return None;
            };
            let a = rgba[3];
            Some((
                (v - sf) / (sb - sf),
                [rgba[0] * a, rgba[1] * a, rgba[2] * a, a],
            ))
        })
        .collect();
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut acc = [0.0; 4];
    let mut next = 0;
    for k in 0..samples {
        let (mut w0, w1) = (k as f64 / samples as f64, (k + 1) as f64 / samples as f64);
        while next < cuts.len() && cuts[next].0 <= w1 {
            let (w, surface) = cuts[next];
            acc = over(acc, reference_piece(lut, sf, sb, d, w0, w));
            acc = over(acc, surface);
            w0 = w;
            next += 1;
        }
        acc = over(acc, reference_piece(lut, sf, sb, d, w0, w1));
    }
    acc
}

fn iso_surfaces() -> Vec<IsoSurface> {
    vec![
        IsoSurface {
            value: 80.3,
            front: [1.0, 0.9, 0.8, 0.9],
            back: [0.8, 0.2, 0.2, 0.6],
            enabled: true,
        },
        IsoSurface {
            value: 150.0,
            front: [0.1, 0.5, 1.0, 0.5],
            back: [0.0, 1.0, 0.0, 1.0],
            enabled: true,
        },
        IsoSurface {
            value: 151.0,
            front: [0.3, 0.3, 0.3, 0.4],
            back: [1.0, 1.0, 0.0, 0.3],
            enabled: true,
        },
        IsoSurface {
            value: 100.0,
            front: [1.0; 4],
            back: [1.0; 4],
            enabled: false,
        },
    ]
}

fn assert_close(got: [f32; 4], want: [f64; 4], tol: f64, what: &str) {
    for c in 0..4 {
        let e = (f64::from(got[c]) - want[c]).abs();
        assert!(e <= tol, "{what}: channel {c}: got {got:?}, want {want:?}");
    }
}

#[test]
fn iso_surfaces_are_painted_at_their_place_in_ray_order() {
    let iso = iso_surfaces();
    let clear = Lut1d {
        range: [0.0, 255.0],
        rgba: vec![[0.5, 0.5, 0.5, 0.0]; 256],
    };
    let (_, random) = test_tfs().remove(3);
    let (_, ramp) = test_tfs().remove(0);
    for (name, lut) in [("DVR off", &clear), ("random", &random), ("ramp", &ramp)] {
        for mode in [PreintegrationMode::Exact] {
            let params = PreintParams {
                mode,
                ..PreintParams::new(64, lut.range, 2.0)
            };
            let t = preintegrate(lut, &iso, &params).unwrap();
            for j in 0..64 {
                for i in 0..64 {
                    let (sf, sb) = (t.scalar_at(i), t.scalar_at(j));
                    let texels = (sf - sb).abs() / texel_width(lut);
                    let samples = 2048.max((64.0 * texels) as usize);
                    let want = reference_with_iso(lut, sf, sb, 2.0, &iso, samples);
                    assert_close(t.at(i, j), want, 1e-3, &format!("{name} ({i}, {j})"));
                }
            }
        }
    }
    // DVR off: a segment crossing only the first surface upwards is that surface's front
    // colour, premultiplied, exactly; downwards its back colour.
    let t = preintegrate(&clear, &iso, &PreintParams::new(64, [0.0, 255.0], 1.0)).unwrap();
    let below = (0..64).find(|&i| t.scalar_at(i) > 70.0).unwrap();
    let above = (0..64).rev().find(|&i| t.scalar_at(i) < 140.0).unwrap();
    assert_close(t.at(below, above), [0.9, 0.81, 0.72, 0.9], 1e-6, "front");
    assert_close(t.at(above, below), [0.48, 0.12, 0.12, 0.6], 1e-6, "back");
    // Both surfaces at 150 and 151 crossed upwards: front(150) over front(151); downwards
    // back(151) over back(150).
    let lo = (0..64).find(|&i| t.scalar_at(i) > 100.0).unwrap();
    let hi = (0..64).find(|&i| t.scalar_at(i) > 160.0).unwrap();
    let front150 = [0.05, 0.25, 0.5, 0.5];
    let front151 = [0.12, 0.12, 0.12, 0.4];
    assert_close(t.at(lo, hi), over(front150, front151), 1e-6, "two fronts");
    let back151 = [0.3, 0.3, 0.0, 0.3];
    let back150 = [0.0, 1.0, 0.0, 1.0];
    assert_close(t.at(hi, lo), over(back151, back150), 1e-6, "two backs");
}

/// The fast mode's own definition, integrated densely: α exact, colour without attenuation.
fn fast_reference(lut: &Lut1d, sf: f64, sb: f64, d: f64, samples: usize) -> [f64; 4] {
    let (mut depth, mut emission) = (0.0, [0.0; 3]);
    for k in 0..samples {
        let w = (k as f64 + 0.5) / samples as f64;
        let [r, g, b, a] = lut_at(lut, (1.0 - w) * sf + w * sb);
        let sigma = -(1.0 - a.min(1.0 - 1e-6)).ln();
        depth += sigma / samples as f64;
        for (e, c) in emission.iter_mut().zip([r, g, b]) {
            *e += sigma * c / samples as f64;
        }
    }
    [
        d * emission[0],
        d * emission[1],
        d * emission[2],
        1.0 - (-d * depth).exp(),
    ]
}

#[test]
fn fast_matches_its_definition_and_counts_bleeding() {
    for (name, lut) in test_tfs() {
        let t = table(&lut, 64, 1.0, PreintegrationMode::Fast);
        for j in 0..64 {
            for i in (0..64).filter(|&i| i != j) {
                let (sf, sb) = (t.scalar_at(i), t.scalar_at(j));
                let texels = (sf - sb).abs() / texel_width(&lut);
                let want = fast_reference(&lut, sf, sb, 1.0, 4096.max((256.0 * texels) as usize));
                assert_close(t.at(i, j), want, 1e-3, &format!("{name} fast ({i}, {j})"));
            }
        }
        let bleeding = t
            .rgba
            .iter()
            .filter(|px| px[..3].iter().any(|&c| c > px[3]))
            .count();
        assert_eq!(t.bleeding_entries, bleeding, "{name}");
        let clamped = preintegrate(
            &lut,
            &[],
            &PreintParams {
                mode: PreintegrationMode::Fast,
                clamp_fast: true,
                ..PreintParams::new(64, lut.range, 1.0)
            },
        )
        .unwrap();
        assert_eq!(
            clamped.bleeding_entries, bleeding,
            "counted before clamping"
        );
        assert!(
            clamped
                .rgba
                .iter()
                .all(|px| px[..3].iter().all(|&c| c <= px[3]))
        );
    }
    // A dense, saturated TF bleeds: colour 1 and opacity 0.9 everywhere, d = 4.
    let dense = Lut1d {
        range: [0.0, 1.0],
        rgba: vec![[1.0, 1.0, 1.0, 0.9]; 64],
    };
    let params = PreintParams {
        mode: PreintegrationMode::Fast,
        ..PreintParams::new(64, [0.0, 1.0], 4.0)
    };
    assert!(preintegrate(&dense, &[], &params).unwrap().bleeding_entries > 0);
}

#[test]
fn invariants_hold_in_both_modes() {
    for (name, lut) in test_tfs() {
        for mode in [PreintegrationMode::Exact, PreintegrationMode::Fast] {
            for d in [0.5, 3.0] {
                let t = table(&lut, 128, d, mode);
                for j in 0..128 {
                    for i in 0..128 {
                        let px = t.at(i, j);
                        assert!((0.0..=1.0).contains(&px[3]), "{name} α {px:?}");
                        if mode == PreintegrationMode::Exact {
                            for c in 0..3 {
                                assert!(px[c] >= -1e-6 && px[c] <= px[3] + 1e-6, "{name} {px:?}");
                            }
                        }
                        let a_ji = t.at(j, i)[3];
                        assert!((px[3] - a_ji).abs() <= 2e-6, "{name} α symmetric {i} {j}");
                    }
                    // The diagonal is the opacity-corrected TF: α = 1 − (1 − a)^(d/u), C = c·α.
                    let [r, g, b, a] = lut_at(&lut, t.scalar_at(j));
                    let alpha = 1.0 - (1.0 - a.min(1.0 - 1e-6)).powf(d);
                    assert_close(
                        t.at(j, j),
                        [r * alpha, g * alpha, b * alpha, alpha],
                        1e-6,
                        name,
                    );
                }
            }
        }
    }
}

#[test]
fn gradient_weighting_scales_by_the_documented_formula() {
    let (_, lut) = test_tfs().remove(3);
    let plain = table(&lut, 64, 1.0, PreintegrationMode::Exact);
    let w = GradientWeighting {
        min_weight: 0.2,
        full_at: 40.0,
    };
    let weighted = preintegrate(
        &lut,
        &[],
        &PreintParams {
            gradient_weighting: Some(w),
            ..PreintParams::new(64, lut.range, 1.0)
        },
    )
    .unwrap();
    for j in 0..64 {
        for i in 0..64 {
            let diff = (plain.scalar_at(i) - plain.scalar_at(j)).abs();
            let k = 0.2 + 0.8 * (diff / 40.0).min(1.0);
            let want = plain.at(i, j).map(|v| f64::from(v) * k);
            assert_close(weighted.at(i, j), want, 1e-6, "weighted");
        }
    }
    let bad = PreintParams {
        gradient_weighting: Some(GradientWeighting {
            min_weight: 1.5,
            full_at: 1.0,
        }),
        ..PreintParams::new(64, lut.range, 1.0)
    };
    assert!(preintegrate(&lut, &[], &bad).is_err());
}

#[test]
fn extreme_parameters_give_a_finite_table_or_an_error() {
    // Inputs that once produced NaN or infinite entries with Ok: each must now be refused or
    // give a table whose every entry is finite (α → 1 is a valid limit).
    for (_, lut) in test_tfs() {
        let cases = [
            (
                PreintParams {
                    opacity_unit_distance: 1e-39,
                    ..PreintParams::new(32, lut.range, 1.0)
                },
                PreintegrationMode::Exact,
            ),
            (
                PreintParams::new(32, lut.range, 1e300),
                PreintegrationMode::Exact,
            ),
            (
                PreintParams::new(32, lut.range, 1e39),
                PreintegrationMode::Fast,
            ),
            (
                PreintParams::new(32, [-1e308, 1e308], 1.0),
                PreintegrationMode::Exact,
            ),
        ];
        for (params, mode) in cases {
            let params = PreintParams { mode, ..params };
            match preintegrate(&lut, &[], &params) {
                Ok(t) => assert!(
                    t.rgba.iter().flatten().all(|c| c.is_finite()),
                    "{params:?}: non-finite entries"
                ),
                Err(e) => assert!(
                    matches!(e, PreintError::NotFinite { .. } | PreintError::Range(..)),
                    "{params:?}: {e}"
                ),
            }
        }
    }
    // A range with finite ends but an infinite width is refused up front.
    let (_, lut) = test_tfs().remove(0);
    assert!(matches!(
        preintegrate(&lut, &[], &PreintParams::new(8, [-1e308, 1e308], 1.0)),
        Err(PreintError::Range(..))
    ));
}

#[test]
fn bad_parameters_and_cancellation_are_errors() {
    let (_, lut) = test_tfs().remove(0);
    for params in [
        PreintParams::new(1, lut.range, 1.0),
        PreintParams::new(5000, lut.range, 1.0),
        PreintParams::new(64, [1.0, 1.0], 1.0),
        PreintParams::new(64, [0.0, f64::NAN], 1.0),
        PreintParams::new(64, lut.range, 0.0),
        PreintParams::new(64, lut.range, f64::INFINITY),
    ] {
        assert!(preintegrate(&lut, &[], &params).is_err(), "{params:?}");
    }
    let bad_iso = [IsoSurface {
        value: f64::NAN,
        front: [1.0; 4],
        back: [1.0; 4],
        enabled: true,
    }];
    assert!(preintegrate(&lut, &bad_iso, &PreintParams::new(64, lut.range, 1.0)).is_err());
    let progress = Progress::new();
    progress.cancel();
    let r = preintegrate_with_progress(
        &lut,
        &[],
        &PreintParams::new(256, lut.range, 1.0),
        &progress,
    );
    assert_eq!(r.unwrap_err(), PreintError::Cancelled);
    // N = 2, the smallest table.
    let t = preintegrate(&lut, &[], &PreintParams::new(2, lut.range, 1.0)).unwrap();
    assert_eq!(t.rgba.len(), 4);
}

/// The entries next to the diagonal, every one of them at N = 256 (the test above samples them
/// sparsely there): short segments crossing a sharp colour and opacity change, where one cell
/// per bin is not enough (a step TF at d = 4 was 1.5·10⁻³ off before the cell plan counted
/// colour change, `exact::MAX_DEPTH_TIMES_COLOR_CHANGE`).
#[test]
fn near_diagonals_match_the_dense_reference() {
    for (name, lut) in test_tfs() {
        for d in [0.25, 1.0, 4.0] {
            let t = table(&lut, 256, d, PreintegrationMode::Exact);
            let mut worst = (0.0, 0, 0);
            for n in 1..=9usize {
                for i in 0..256 - n {
                    for (a, b) in [(i, i + n), (i + n, i)] {
                        let samples = 2048.max(64 * n);
                        let want = reference(&lut, t.scalar_at(a), t.scalar_at(b), d, 1.0, samples);
                        let got = t.at(a, b);
                        for c in 0..4 {
                            let e = (f64::from(got[c]) - want[c]).abs();
                            if e > worst.0 {
                                worst = (e, a, b);
                            }
                        }
                    }
                }
            }
            let (e, i, j) = worst;
            assert!(e <= 1e-3, "{name}, d = {d}: error {e} at ({i}, {j})");
        }
    }
}

/// A ramp TF with a peak, so that every entry of its table differs.
fn ramp_with_peak_table(size: usize) -> PreintTable {
    let n = 64;
    let rgba = (0..n)
        .map(|k| {
            let x = (k as f32 + 0.5) / n as f32;
            [x, 1.0 - x, (x * 7.0).sin().abs(), 0.2 + 0.6 * x * x]
        })
        .collect();
    let lut = Lut1d {
        range: [0.0, 1.0],
        rgba,
    };
    preintegrate(&lut, &[], &PreintParams::new(size, [0.0, 1.0], 0.5)).unwrap()
}

/// The f32 upload bytes keep the documented layout: entry (i, j) at entry index j·N + i, its
/// four channels R, G, B, A as little-endian f32 next to each other, bit for bit.
#[test]
fn f32_bytes_keep_the_layout() {
    let t = ramp_with_peak_table(64);
    let n = t.size;
    let bytes = t.to_f32_le_bytes();
    assert_eq!(bytes.len(), n * n * 16);
    for j in 0..n {
        for i in 0..n {
            let entry = t.at(i, j);
            let k = j * n + i;
            for (c, v) in entry.into_iter().enumerate() {
                let off = 16 * k + 4 * c;
                let stored = f32::from_le_bytes(bytes[off..off + 4].try_into().unwrap());
                assert_eq!(stored.to_bits(), v.to_bits(), "({i}, {j}) channel {c}");
            }
        }
    }
    // Not all the same: the layout test means something.
    assert_ne!(t.at(1, 0), t.at(0, 1));
}
