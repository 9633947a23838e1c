//! The dense numerical reference the pre-integration tests compare tables against.

/// The segment from scalar `sf` to `sb` over `d` world units, composited front to back from
/// `samples` homogeneous pieces (midpoint rule) of the TF `rgba_at` (non-premultiplied, opacity
/// per unit distance `unit`); premultiplied RGBA.
pub fn dense_segment(
    rgba_at: impl Fn(f64) -> [f64; 4],
    [sf, sb]: [f64; 2],
    d: f64,
    unit: f64,
    samples: usize,
) -> [f64; 4] {
    let mut acc = [0.0f64; 4];
    let piece = d / samples as f64;
    for k in 0..samples {
        let w = (k as f64 + 0.5) / samples as f64;
        let [r, g, b, a] = rgba_at((1.0 - w) * sf + w * sb);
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

/// Keeps in `worst` the largest channel difference of entry (i, j) seen so far, with where.
pub fn track_worst(
    worst: &mut (f64, usize, usize),
    got: [f32; 4],
    want: [f64; 4],
    i: usize,
    j: usize,
) {
    for c in 0..4 {
        let e = (f64::from(got[c]) - want[c]).abs();
        if e > worst.0 {
            *worst = (e, i, j);
        }
    }
}
