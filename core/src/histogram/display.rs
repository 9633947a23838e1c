//! Helpers for showing histograms: log scaling and "zoom to data" ranges.

use super::one_d::Histogram1d;

/// Counts mapped to `[0, 1]` by `ln(1 + c) / ln(1 + max)` (all 0 when every count is 0):
/// counts span many decades, and a log scale shows the small ones.
pub fn log_normalized(counts: &[u64]) -> Vec<f32> {
    let max = counts.iter().copied().max().unwrap_or(0);
    if max == 0 {
        return vec![0.0; counts.len()];
    }
    let denominator = (max as f64).ln_1p();
    counts
        .iter()
        .map(|&c| ((c as f64).ln_1p() / denominator) as f32)
        .collect()
}

/// The value range holding the central `fraction` of the counted voxels, widened to whole
/// bins: `(1 − fraction)/2` of the voxels may lie below it and as many above.
///
/// `0.99` drops the sparsest half-percent tails on each side ("zoom to data"). Returns the
/// histogram's whole range when it counted nothing; `fraction` is clamped to `[0, 1]`.
pub fn percentile_range(histogram: &Histogram1d, fraction: f64) -> [f64; 2] {
    let total = histogram.total();
    if total == 0 || histogram.counts.is_empty() {
        return histogram.range;
    }
    let fraction = if fraction.is_nan() {
        1.0
    } else {
        fraction.clamp(0.0, 1.0)
    };
    let tail = (1.0 - fraction) / 2.0 * total as f64;
    let counts = &histogram.counts;
    let first = first_past(counts.iter(), tail);
    let last = counts.len() - 1 - first_past(counts.iter().rev(), tail);
    let (first, last) = if first <= last {
        (first, last)
    } else {
        (last, first)
    };
    let edges = histogram.edges();
    [edges[first], edges[last + 1]]
}

/// Index of the first bin at which the running total exceeds `tail`.
fn first_past<'a>(counts: impl Iterator<Item = &'a u64>, tail: f64) -> usize {
    let mut running = 0u64;
    let mut last_index = 0;
    for (i, &c) in counts.enumerate() {
        running += c;
        last_index = i;
        if running as f64 > tail {
            return i;
        }
    }
    last_index
}

#[cfg(test)]
#[expect(clippy::float_cmp, reason = "exact results are the point")]
mod tests {
    use super::*;

    #[test]
    fn log_scale() {
        assert_eq!(log_normalized(&[0, 0]), [0.0, 0.0]);
        let l = log_normalized(&[0, 1, 3]);
        assert_eq!(l[0], 0.0);
        assert!((l[1] - 0.5).abs() < 1e-6);
        assert_eq!(l[2], 1.0);
    }

    #[test]
    fn percentiles() {
        let mut counts = vec![0u64; 10];
        counts[0] = 1;
        counts[4] = 98;
        counts[9] = 1;
        let h = Histogram1d {
            range: [0.0, 10.0],
            counts,
        };
        assert_eq!(percentile_range(&h, 1.0), [0.0, 10.0]);
        assert_eq!(percentile_range(&h, 0.98), [4.0, 5.0]);
        assert_eq!(percentile_range(&h, 0.99), [0.0, 10.0]);
        assert_eq!(percentile_range(&h, 0.0), [4.0, 5.0]);
    }
}
