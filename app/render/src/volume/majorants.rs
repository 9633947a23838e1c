//! The path tracer's majorants: per brick of the distance texture's grid, an extinction no
//! point the brick's trilinear (or tricubic) reconstruction reaches exceeds — the largest TF
//! opacity over the brick's value range (widened by the filter's footprint,
//! [`BrickRanges`]), as −ln(1 − a) per opacity unit distance. Delta tracking then takes
//! tentative collisions at each brick's own rate, and none in empty bricks.

use voltf_core::bricks::BrickRanges;

use crate::error::RenderError;
use crate::volume::texture;

/// Opacity is capped just below 1, so the extinction stays finite.
pub const MAX_OPACITY: f64 = 0.9999;

/// Per value column of a table: the largest opacity in it, over the value range the columns'
/// centres span (the 1D TF: one entry per column; the 2D TF: the largest over its gradient
/// axis).
#[derive(Clone, Debug, PartialEq)]
pub struct OpacityColumns {
    /// The data-value range of the columns' centres.
    pub range: [f64; 2],
    /// The largest opacity per column.
    pub alpha: Vec<f32>,
}

impl OpacityColumns {
    /// The columns of a table of `width` columns (RGBA rows of `width`, any number of rows).
    pub fn of_rows(range: [f64; 2], width: usize, rgba: &[[f32; 4]]) -> Self {
        let mut alpha = vec![0.0f32; width];
        for row in rgba.chunks_exact(width.max(1)) {
            for (a, c) in alpha.iter_mut().zip(row) {
                *a = a.max(c[3]);
            }
        }
        Self { range, alpha }
    }

    /// The largest opacity anywhere.
    pub fn max(&self) -> f32 {
        self.alpha.iter().copied().fold(0.0, f32::max)
    }

    /// An upper bound of the opacity over the values [lo, hi]: the largest of the columns
    /// whose linear interpolation reaches into it (the columns around each end included).
    pub fn max_over(&self, [lo, hi]: [f32; 2]) -> f32 {
        let n = self.alpha.len();
        if n == 0 {
            return 0.0;
        }
        let [a, b] = self.range;
        let span = b - a;
        let column = |v: f32| {
            let u = (f64::from(v) - a) / span * n as f64 - 0.5;
            if u.is_nan() {
                0.0
            } else {
                u.clamp(0.0, (n - 1) as f64)
            }
        };
        let first = column(lo).floor() as usize;
        let last = column(hi).ceil() as usize;
        self.alpha[first.min(n - 1)..=last.min(n - 1)]
            .iter()
            .copied()
            .fold(0.0, f32::max)
    }
}

/// The extinction per world unit of opacity `a` per `unit_world`.
pub fn extinction(a: f32, unit_world: f64) -> f64 {
    -(1.0 - f64::from(a).clamp(0.0, MAX_OPACITY)).ln() / unit_world
}

/// The majorant per brick of `bricks` (x fastest) for `columns` at `unit_world`.
pub fn majorants(bricks: &BrickRanges, columns: &OpacityColumns, unit_world: f64) -> Vec<f32> {
    bricks
        .ranges
        .iter()
        .map(|&range| extinction(columns.max_over(range), unit_world) as f32)
        .collect()
}

/// The majorants as an `r32float` texture of one texel per brick.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    counts: [usize; 3],
    majorants: &[f32],
) -> Result<wgpu::TextureView, RenderError> {
    let texture = texture::upload_3d(
        device,
        queue,
        "path tracer majorants",
        wgpu::TextureFormat::R32Float,
        counts.map(|c| c as u32),
        4,
        bytemuck::cast_slice(majorants),
    )?;
    Ok(texture.create_view(&wgpu::TextureViewDescriptor::default()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_covers_the_interpolated_opacity_over_any_range() {
        // Opacity 0 except one column in the middle; any range reaching its interpolation
        // sees it, a range well away does not.
        let mut alpha = vec![0.0; 10];
        alpha[5] = 0.8;
        let columns = OpacityColumns {
            range: [0.0, 100.0],
            alpha,
        };
        // Column 5's centre is at 55; it interpolates to 0 at 45 and 65.
        assert!((columns.max_over([50.0, 52.0]) - 0.8).abs() < 1e-6);
        assert!((columns.max_over([60.0, 64.0]) - 0.8).abs() < 1e-6);
        assert!((columns.max_over([46.0, 47.0]) - 0.8).abs() < 1e-6);
        assert!(columns.max_over([0.0, 30.0]) < 1e-9);
        assert!(columns.max_over([80.0, 1e9]) < 1e-9);
        assert!((columns.max_over([f32::NEG_INFINITY, f32::INFINITY]) - 0.8).abs() < 1e-6);
        // A brute-force check on a random table: the bound is never below the true maximum.
        let mut state = 12345u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / 16_777_216.0
        };
        let alpha: Vec<f32> = (0..32).map(|_| next()).collect();
        let columns = OpacityColumns {
            range: [-5.0, 20.0],
            alpha: alpha.clone(),
        };
        let at = |v: f64| {
            let u = ((v + 5.0) / 25.0 * 32.0 - 0.5).clamp(0.0, 31.0);
            let k = u.floor() as usize;
            let k1 = (k + 1).min(31);
            let f = (u - k as f64) as f32;
            alpha[k] * (1.0 - f) + alpha[k1] * f
        };
        for _ in 0..200 {
            let (a, b) = (next() * 30.0 - 8.0, next() * 30.0 - 8.0);
            let (lo, hi) = (a.min(b), a.max(b));
            let truth = (0..=100)
                .map(|i| at(f64::from(lo) + f64::from(hi - lo) * f64::from(i) / 100.0))
                .fold(0.0, f32::max);
            assert!(columns.max_over([lo, hi]) >= truth - 1e-6, "[{lo}, {hi}]");
        }
    }

    #[test]
    fn extinction_is_the_opacity_correction_per_unit() {
        // exp(−σ · u) = 1 − a.
        let sigma = extinction(0.3, 2.0);
        assert!(((-sigma * 2.0).exp() - 0.7).abs() < 1e-6);
        assert!(extinction(1.0, 1.0).is_finite());
        assert!(extinction(0.0, 1.0).abs() < 1e-12);
    }
}
