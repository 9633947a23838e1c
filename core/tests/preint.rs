//! The pre-integrated table against a dense numerical reference written here: every entry
//! composited from ≥ 2048 homogeneous sub-segments of the same TF, on smooth and sharp TFs.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "tests: a panic is a failure, and some values are exact by construction"
)]

use voltf_core::preint::{PreintParams, PreintTable, PreintegrationMode, preintegrate};
use voltf_core::tf::Lut1d;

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

/// Dense reference for one segment: `samples` homogeneous pieces composited front to back.
fn reference(lut: &Lut1d, sf: f64, sb: f64, d: f64, unit: f64, samples: usize) -> [f64; 4] {
    let mut acc = [0.0f64; 4];
    let piece = d / samples as f64;
    for k in 0..samples {
        let w = (k as f64 + 0.5) / samples as f64;
        let [r, g, b, a] = lut_at(lut, (1.0 - w) * sf + w * sb);
        let sigma = -(1.0 - a.min(1.0 - 1e-6)).ln() / unit;
        let alpha = 1.0 - (-sigma * piece).exp();
        let t = 1.0 - acc[3];
        acc = [
            acc[0] + t * r * alpha,
            acc[1] + t * g * alpha,
            acc[2] + t * b * alpha,
            acc[3] + t * alpha,
        ];
    }
    acc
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
            let got = t.at(i, j);
            for c in 0..4 {
                let e = (f64::from(got[c]) - want[c]).abs();
                if e > worst.0 {
                    worst = (e, i, j);
                }
            }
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

#[test]
#[ignore = "diagnostic timing; the real figures come from cargo bench"]
fn diag_timing() {
    for (name, lut) in test_tfs() {
        for size in [256, 1024] {
            let lut = lut_from(lut.range, size, |s| {
                let [r, g, b, a] = lut_at(&lut, s);
                [r as f32, g as f32, b as f32, a as f32]
            });
            for mode in [PreintegrationMode::Exact, PreintegrationMode::Fast] {
                let t0 = std::time::Instant::now();
                let reps = 5;
                for _ in 0..reps {
                    std::hint::black_box(table(&lut, size, 1.0, mode));
                }
                let ms = t0.elapsed().as_secs_f64() * 1e3 / f64::from(reps);
                println!("{name} {size} {mode:?}: {ms:.2} ms");
            }
        }
    }
}
