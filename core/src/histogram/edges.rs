//! Uniform bin edges and the bin rule, exactly as numpy computes them.
//!
//! numpy's `histogram`/`histogram2d` with `bins=N, range=(lo, hi)`:
//! - the outer edges are `(lo, hi)`, or `(lo − 0.5, hi + 0.5)` when `lo == hi`;
//! - the edges are `np.linspace(lo, hi, N + 1)`: `e[j] = j·step + lo` with
//!   `step = (hi − lo)/N`, and `e[N] = hi` exactly;
//! - a value x lands in the bin j with `e[j] ≤ x < e[j+1]` (numpy's `searchsorted(…,
//!   side='right') − 1`), except that `x == e[N]` lands in the last bin; values outside
//!   `[e[0], e[N]]` and NaN are not counted.
//!
//! All of it is f64, as numpy does for integer input.

/// The outer edges numpy uses for `range=(lo, hi)`: widened by ½ on each side when `lo == hi`.
pub fn outer_edges(range: [f64; 2]) -> [f64; 2] {
    let [lo, hi] = range;
    #[expect(
        clippy::float_cmp,
        reason = "exact comparison on purpose: numpy widens only an exactly empty range"
    )]
    if lo == hi {
        [lo - 0.5, hi + 0.5]
    } else {
        [lo, hi]
    }
}

/// `np.linspace(lo, hi, n)` (endpoint included), reproducing numpy's arithmetic.
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => return Vec::new(),
        1 => return vec![lo],
        _ => {}
    }
    let div = (n - 1) as f64;
    let delta = hi - lo;
    let step = delta / div;
    let mut edges: Vec<f64> = if step == 0.0 {
        // numpy's special case for a step that underflows (gh-5437).
        (0..n).map(|j| (j as f64 / div) * delta + lo).collect()
    } else {
        (0..n).map(|j| j as f64 * step + lo).collect()
    };
    edges[n - 1] = hi;
    edges
}

/// `bins` uniform bins over a range, with numpy's edges and bin rule.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformBins {
    edges: Vec<f64>,
    /// Bins per unit of value, for the first guess of [`UniformBins::bin_fast`].
    per_unit: f64,
}

impl UniformBins {
    /// Bins over `range` (numpy's degenerate-range rule applied).
    ///
    /// # Panics
    /// When `bins` is 0 (numpy raises too) or the range is not finite.
    pub fn new(range: [f64; 2], bins: usize) -> Self {
        assert!(bins > 0, "a histogram needs at least one bin");
        let [lo, hi] = outer_edges(range);
        assert!(
            lo.is_finite() && hi.is_finite(),
            "histogram range {range:?} is not finite"
        );
        Self {
            edges: linspace(lo, hi, bins + 1),
            per_unit: bins as f64 / (hi - lo),
        }
    }

    /// The `bins + 1` edges.
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// The number of bins.
    pub fn bins(&self) -> usize {
        self.edges.len() - 1
    }

    /// `[first edge, last edge]`.
    pub fn range(&self) -> [f64; 2] {
        [self.edges[0], self.edges[self.bins()]]
    }

    /// The bin of `x` by binary search (the reference rule), `None` outside the edges or NaN.
    pub fn bin(&self, x: f64) -> Option<usize> {
        let n = self.bins();
        if !(x >= self.edges[0] && x <= self.edges[n]) {
            return None;
        }
        let count = self.edges.partition_point(|&e| e <= x);
        Some((count - 1).min(n - 1))
    }

    /// The same bin as [`UniformBins::bin`] for an `x` already known to lie within the edges:
    /// a multiply for the guess, then steps to the exact bin (rarely more than one).
    #[inline]
    pub fn bin_fast(&self, x: f64) -> usize {
        let n = self.bins();
        let e = &self.edges;
        // `as` saturates, so any rounding of the guess stays an index.
        let mut j = (((x - e[0]) * self.per_unit) as usize).min(n - 1);
        while j > 0 && x < e[j] {
            j -= 1;
        }
        while j + 1 < n && x >= e[j + 1] {
            j += 1;
        }
        j
    }
}

/// The smallest `s ≥ 0` whose square root (correctly rounded, as `f64::sqrt`) is `≥ edge`, so
/// that `s.sqrt() >= edge` exactly when `s >= threshold(edge)`: bins of √s without a sqrt.
pub fn sqrt_threshold(edge: f64) -> f64 {
    if edge.is_nan() {
        return f64::INFINITY;
    }
    if edge <= 0.0 {
        return 0.0;
    }
    let mut s = edge * edge;
    if !s.is_finite() {
        return f64::INFINITY;
    }
    // e² is within an ulp or two of the answer: walk to it. sqrt is monotonic, so the set of
    // s with sqrt(s) ≥ edge is an upward-closed interval and the walk ends at its start.
    while s > 0.0 && f64::from_bits(s.to_bits() - 1).sqrt() >= edge {
        s = f64::from_bits(s.to_bits() - 1);
    }
    while s.sqrt() < edge {
        s = f64::from_bits(s.to_bits() + 1);
    }
    s
}

#[cfg(test)]
#[expect(clippy::float_cmp, reason = "exact results are the point")]
mod tests {
    use super::*;

    #[test]
    fn numpy_linspace_and_rule() {
        // np.linspace(0, 1, 4) == [0, 1/3, 2/3, 1]
        assert_eq!(
            linspace(0.0, 1.0, 4),
            [0.0, 1.0 / 3.0, 2.0 * (1.0 / 3.0), 1.0]
        );
        let b = UniformBins::new([0.0, 10.0], 5);
        assert_eq!(b.bin(0.0), Some(0));
        assert_eq!(b.bin(2.0), Some(1));
        assert_eq!(b.bin(10.0), Some(4));
        assert_eq!(b.bin(10.5), None);
        assert_eq!(b.bin(f64::NAN), None);
        for i in 0..=1000 {
            let x = f64::from(i) / 100.0;
            assert_eq!(Some(b.bin_fast(x)), b.bin(x), "{x}");
        }
        let d = UniformBins::new([3.0, 3.0], 2);
        assert_eq!(d.range(), [2.5, 3.5]);
        assert_eq!(d.bin(3.0), Some(1));
    }

    #[test]
    fn thresholds_match_sqrt() {
        for edge in [1e-3, 0.1, 0.3, 1.0, 2.0, 7.77, 123.456, 1e10] {
            let t = sqrt_threshold(edge);
            assert!(t.sqrt() >= edge);
            assert!(f64::from_bits(t.to_bits() - 1).sqrt() < edge);
        }
        assert_eq!(sqrt_threshold(0.0), 0.0);
        assert_eq!(sqrt_threshold(-0.5), 0.0);
    }
}
