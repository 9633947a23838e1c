//! The pre-integrated table of the TF itself ([`preintegrate_tf`]) against a dense numerical
//! reference written here from `Tf1d::rgba_at` (not from the library's linear pieces): every
//! checked entry within 10⁻³ of the segment's integral, and the diagonal — homogeneous segments
//! at bin centres — equal to its closed form 1 − (1 − a)^(d/u) to float precision, on TFs with
//! 40 random nodes (between bin centres) and with nodes on bin centres.

#![expect(clippy::unwrap_used, reason = "tests: a panic is a failure")]

use crate::support;
use voltf_core::Progress;
use voltf_core::preint::{LinearTf, PreintParams, PreintTable, linear_tf, preintegrate_tf};
use voltf_core::tf::{ColorNode, ColorSpace, Gaussian, OpacityNode, Tf1d};

/// A tiny deterministic generator (no dependency, same numbers everywhere).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64) / (1u64 << 53) as f64
    }
}

const RANGE: [f64; 2] = [0.0, 1000.0];

/// 40 colour and 40 opacity nodes at random places (some shaped by midpoint and sharpness),
/// colour interpolated in `space`, and one Gaussian.
fn random_tf(seed: u64, space: ColorSpace) -> Tf1d {
    let mut rng = Lcg(seed);
    let mut x = || RANGE[0] + (RANGE[1] - RANGE[0]) * rng.next();
    let xs: Vec<f64> = (0..80).map(|_| x()).collect();
    let mut rng = Lcg(seed ^ 0xABCD);
    let mut tf = Tf1d {
        color_space: space,
        colors: xs[..40]
            .iter()
            .map(|&x| ColorNode {
                x,
                rgb: [rng.next(), rng.next(), rng.next()],
            })
            .collect(),
        opacity: xs[40..]
            .iter()
            .enumerate()
            .map(|(k, &x)| OpacityNode {
                x,
                a: 0.9 * rng.next(),
                midpoint: if k % 3 == 0 {
                    0.2 + 0.6 * rng.next()
                } else {
                    0.5
                },
                sharpness: if k % 4 == 0 { rng.next() } else { 0.0 },
            })
            .collect(),
        gaussians: vec![Gaussian::new(617.3, 0.3, 25.0)],
    };
    tf.sort();
    tf
}

/// Nodes exactly on the bin centres of an `n`-bin table over [`RANGE`].
fn on_centres_tf(n: usize) -> Tf1d {
    let bin = (RANGE[1] - RANGE[0]) / n as f64;
    let centre = |i: usize| RANGE[0] + bin * (i as f64 + 0.5);
    let mut tf = Tf1d {
        color_space: ColorSpace::Rgb,
        colors: [3, 17, 40, 41, 90]
            .iter()
            .enumerate()
            .map(|(k, &i)| ColorNode {
                x: centre(i),
                rgb: [k as f64 / 4.0, 1.0 - k as f64 / 4.0, 0.5],
            })
            .collect(),
        opacity: [5, 6, 30, 31, 32, 100]
            .iter()
            .zip([0.0, 0.8, 0.1, 0.9, 0.05, 0.6])
            .map(|(&i, a)| OpacityNode::linear(centre(i), a))
            .collect(),
        gaussians: vec![],
    };
    tf.sort();
    tf
}

fn table(tf: &Tf1d, size: usize, d: f64) -> PreintTable {
    preintegrate_tf(
        tf,
        &[],
        &PreintParams::new(size, RANGE, d),
        &Progress::new(),
    )
    .unwrap()
}

/// The largest difference from the reference over the entries within two of the diagonal and
/// a grid of every `stride`-th row and column.
fn max_error(tf: &Tf1d, t: &PreintTable, stride: usize) -> (f64, usize, usize) {
    let n = t.size;
    let mut entries: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (i.saturating_sub(2)..(i + 3).min(n)).map(move |j| (i, j)))
        .collect();
    entries.extend(
        (0..n)
            .step_by(stride)
            .flat_map(|i| (0..n).step_by(stride).map(move |j| (i, j))),
    );
    let mut worst = (0.0, 0, 0);
    for (i, j) in entries {
        let samples = 1024.max(64 * i.abs_diff(j));
        let want = support::dense_segment(
            |s| tf.rgba_at(s),
            [t.scalar_at(i), t.scalar_at(j)],
            t.params.step_len_world,
            1.0,
            samples,
        );
        support::track_worst(&mut worst, t.at(i, j), want, i, j);
    }
    worst
}

#[test]
fn every_entry_follows_the_tf_itself() {
    for (name, tf) in [
        ("random RGB", random_tf(1, ColorSpace::Rgb)),
        ("random Lab", random_tf(2, ColorSpace::Lab)),
        ("random Diverging", random_tf(3, ColorSpace::Diverging)),
        ("on bin centres", on_centres_tf(128)),
    ] {
        for (size, d) in [(256, 0.5), (128, 2.0)] {
            let t = table(&tf, size, d);
            let (e, i, j) = max_error(&tf, &t, 9);
            assert!(
                e <= 1e-3,
                "{name}, N = {size}, d = {d}: error {e} at ({i}, {j})"
            );
        }
    }
}

#[test]
fn the_diagonal_is_the_closed_form() {
    for tf in [random_tf(4, ColorSpace::Rgb), on_centres_tf(256)] {
        let d = 0.5;
        let t = table(&tf, 256, d);
        for i in 0..t.size {
            let [r, g, b, a] = tf.rgba_at(t.scalar_at(i));
            let alpha = 1.0 - (1.0 - a.min(1.0 - 1e-6)).powf(d);
            let got = t.at(i, i).map(f64::from);
            let want = [r * alpha, g * alpha, b * alpha, alpha];
            for c in 0..4 {
                // f32 storage: half an ulp of values ≤ 1.
                assert!(
                    (got[c] - want[c]).abs() <= 1e-7,
                    "entry ({i}, {i}) channel {c}: {} against {}",
                    got[c],
                    want[c]
                );
            }
        }
    }
}

/// The pieces follow the TF within twice their tolerance (it is checked at each piece's quarter
/// points) everywhere: on exactly linear stretches
/// (taken without probing), next to a Gaussian's support ends (where it jumps) and next to
/// coincident nodes (a jump in colour and in opacity).
#[test]
fn the_pieces_follow_the_tf_next_to_its_jumps() {
    let mut jumpy = random_tf(7, ColorSpace::Rgb);
    for node in &mut jumpy.opacity {
        node.midpoint = 0.5;
        node.sharpness = 0.0;
    }
    let (cx, ox) = (jumpy.colors[10].x, jumpy.opacity[20].x);
    jumpy.colors.push(ColorNode {
        x: cx,
        rgb: [1.0, 0.0, 1.0],
    });
    jumpy.opacity.push(OpacityNode::linear(ox, 0.95));
    jumpy.sort();
    for tf in [random_tf(1, ColorSpace::Rgb), jumpy] {
        let pieces = LinearTf::from_tf1d(&tf, RANGE, 128);
        let jumps: Vec<f64> = tf
            .gaussians
            .iter()
            .flat_map(Gaussian::support)
            .chain([cx, ox])
            .collect();
        for k in 0..100_000 {
            let s = RANGE[0] + (RANGE[1] - RANGE[0]) * (k as f64 + 0.37) / 100_000.0;
            if jumps.iter().any(|j| (s - j).abs() < 1e-6) {
                continue;
            }
            let (got, want) = (pieces.at(s), tf.rgba_at(s));
            for c in 0..3 {
                assert!(
                    (got[c] - want[c]).abs() <= 2.0 * linear_tf::TOLERANCE,
                    "colour {c} at {s}: {} vs {}",
                    got[c],
                    want[c]
                );
            }
            assert!(
                (got[3] - want[3]).abs() <= 2.0 * linear_tf::TOLERANCE * (1.0 - want[3]).max(1e-3),
                "opacity at {s}: {} vs {}",
                got[3],
                want[3]
            );
        }
    }
}
