//! Importance sampling of an environment layer, for the path tracer's next-event estimation
//! (Pharr, Jakob & Humphreys, *Physically Based Rendering*, 4th ed., §12.5: a piecewise-constant
//! 2D distribution over the texels): a texel is drawn with probability proportional to its
//! radiance (the mean of its channels) times its solid angle — a row by the rows' marginal
//! distribution, then a texel of that row by the row's conditional one — and a direction
//! uniformly in the texel's solid angle, so the density of a direction is its texel's
//! probability over the texel's solid angle. The GPU reads the same cumulative tables
//! ([`Importance::cdf_words`]) and draws the same way.

use crate::environment::map::{direction_of_uv, texel_solid_angle, uv_of_direction};

/// The cumulative distributions of one layer.
#[derive(Clone, Debug, PartialEq)]
pub struct Importance {
    size: [usize; 2],
    /// `height` inclusive cumulative row probabilities (the last 1), then per row `width`
    /// inclusive cumulative texel probabilities within the row (each row's last 1).
    cdf: Vec<f32>,
}

impl Importance {
    /// The distribution of `texels` (rows from the top) of a `size` equirectangular map. An
    /// all-black map (or a row of black texels) samples uniformly by solid angle.
    pub fn new(texels: &[[f32; 3]], size: [usize; 2]) -> Self {
        let [w, h] = size;
        debug_assert_eq!(texels.len(), w * h);
        let mut rows = Vec::with_capacity(h);
        let mut conditional = Vec::with_capacity(w * h);
        for y in 0..h {
            let angle = texel_solid_angle(y, w, h);
            let weights: Vec<f64> = texels[y * w..(y + 1) * w]
                .iter()
                .map(|t| {
                    let mean = (f64::from(t[0]) + f64::from(t[1]) + f64::from(t[2])) / 3.0;
                    if mean.is_finite() { mean.max(0.0) } else { 0.0 }
                })
                .collect();
            let sum: f64 = weights.iter().sum();
            conditional.extend(cumulative(&weights));
            rows.push(sum * angle);
        }
        if rows.iter().all(|&r| r <= 0.0) {
            // Black: by solid angle, every texel of a row alike.
            rows = (0..h).map(|y| texel_solid_angle(y, w, h)).collect();
        }
        let mut cdf = cumulative(&rows);
        cdf.extend(conditional);
        Self { size, cdf }
    }

    /// The map's size, texels.
    pub fn size(&self) -> [usize; 2] {
        self.size
    }

    /// The tables as the GPU reads them: `height` row CDF values, then `height × width`
    /// texel CDF values, row by row.
    pub fn cdf_words(&self) -> &[f32] {
        &self.cdf
    }

    /// The probability of texel (x, y).
    pub fn probability(&self, x: usize, y: usize) -> f64 {
        let [w, h] = self.size;
        let step = |cdf: &[f32], k: usize| {
            f64::from(cdf[k]) - if k == 0 { 0.0 } else { f64::from(cdf[k - 1]) }
        };
        let row = &self.cdf[h + y * w..h + (y + 1) * w];
        step(&self.cdf[..h], y) * step(row, x)
    }

    /// The density (per steradian) of drawing direction `d`.
    pub fn pdf(&self, d: [f64; 3]) -> f64 {
        let [w, h] = self.size;
        let [u, v] = uv_of_direction(d);
        let x = ((u * w as f64).floor() as i64).rem_euclid(w as i64) as usize;
        let y = ((v * h as f64).floor().max(0.0) as usize).min(h - 1);
        self.probability(x, y) / texel_solid_angle(y, w, h)
    }

    /// A direction drawn from four uniform numbers in [0, 1), and its density.
    pub fn sample(&self, r: [f64; 4]) -> ([f64; 3], f64) {
        let [w, h] = self.size;
        let y = search(&self.cdf[..h], r[0]);
        let x = search(&self.cdf[h + y * w..h + (y + 1) * w], r[1]);
        // Uniform in the texel's solid angle: φ uniform, cos θ uniform between its rows.
        let u = (x as f64 + r[2]) / w as f64;
        let (c0, c1) = (
            (std::f64::consts::PI * y as f64 / h as f64).cos(),
            (std::f64::consts::PI * (y + 1) as f64 / h as f64).cos(),
        );
        let v = (c0 + r[3] * (c1 - c0)).clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
        let d = direction_of_uv(u, v);
        (d, self.probability(x, y) / texel_solid_angle(y, w, h))
    }
}

/// The inclusive cumulative sums of `weights` over their total, the last exactly 1; uniform
/// when the total is 0.
fn cumulative(weights: &[f64]) -> Vec<f32> {
    let total: f64 = weights.iter().sum();
    let n = weights.len();
    let mut sum = 0.0;
    let mut out: Vec<f32> = weights
        .iter()
        .map(|w| {
            sum += if total > 0.0 {
                w / total
            } else {
                1.0 / n as f64
            };
            sum as f32
        })
        .collect();
    if let Some(last) = out.last_mut() {
        *last = 1.0;
    }
    out
}

/// The first index whose cumulative value exceeds `r` (the last when none does).
fn search(cdf: &[f32], r: f64) -> usize {
    cdf.partition_point(|&c| f64::from(c) <= r)
        .min(cdf.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::map::texel_direction;

    /// A 16 × 8 map, black but for a bright texel and a dimmer row.
    fn map() -> Vec<[f32; 3]> {
        let mut t = vec![[0.0f32; 3]; 16 * 8];
        t[2 * 16 + 5] = [30.0, 30.0, 30.0];
        for x in 0..16 {
            t[6 * 16 + x] = [0.0, 0.0, 3.0];
        }
        t
    }

    #[test]
    fn the_density_integrates_to_one_and_follows_radiance_times_solid_angle() {
        let importance = Importance::new(&map(), [16, 8]);
        let mut total = 0.0;
        for y in 0..8 {
            for x in 0..16 {
                let d = texel_direction(x, y, 16, 8);
                total += importance.pdf(d) * texel_solid_angle(y, 16, 8);
            }
        }
        assert!((total - 1.0).abs() < 1e-5, "{total}");
        // The bright texel against one of the dim row: 30 · Ω₂ against 1 · Ω₆.
        let ratio = importance.probability(5, 2) / importance.probability(0, 6);
        let want = 30.0 * texel_solid_angle(2, 16, 8) / texel_solid_angle(6, 16, 8);
        assert!((ratio / want - 1.0).abs() < 1e-5, "{ratio} vs {want}");
        assert!(
            importance.probability(0, 0) <= 0.0,
            "a black texel is never drawn"
        );
    }

    #[test]
    fn draws_land_in_proportion_and_report_their_density() {
        let importance = Importance::new(&map(), [16, 8]);
        // A low-discrepancy grid of draws: the share in the bright texel is its probability.
        let n = 64;
        let (mut bright, mut count) = (0usize, 0usize);
        for a in 0..n {
            for b in 0..n {
                let r = [
                    (a as f64 + 0.5) / n as f64,
                    (b as f64 + 0.5) / n as f64,
                    (((a * 7 + b * 3) % n) as f64 + 0.5) / n as f64,
                    (((a * 5 + b * 11) % n) as f64 + 0.5) / n as f64,
                ];
                let (d, pdf) = importance.sample(r);
                assert!(
                    (pdf - importance.pdf(d)).abs() < 1e-6 * pdf.max(1.0),
                    "{d:?}"
                );
                let [u, v] = uv_of_direction(d);
                if (u * 16.0) as usize == 5 && (v * 8.0) as usize == 2 {
                    bright += 1;
                }
                count += 1;
            }
        }
        let share = bright as f64 / count as f64;
        let want = importance.probability(5, 2);
        assert!((share - want).abs() < 0.02, "{share} vs {want}");
    }

    #[test]
    fn a_black_map_samples_by_solid_angle() {
        let importance = Importance::new(&[[0.0; 3]; 16 * 8], [16, 8]);
        for y in 0..8 {
            let d = texel_direction(3, y, 16, 8);
            assert!((importance.pdf(d) - 1.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-6);
        }
    }
}
