//! Integrals of the TF over a fine grid of cells, as prefix sums, so that any run of cells has
//! its optical depth and emission in O(1).

use super::sampled::SampledTf;

/// Prefix sums over fine cells of width `h` = Δ / `cells_per_bin`, where Δ is the table's bin
/// width. Grid point k is at lo + k·h, so bin centre i (lo + Δ(i + ½)) is grid point
/// i·cells_per_bin + cells_per_bin/2 (`cells_per_bin` is even).
///
/// `depth[k]` = ∫ σ ds and `emission[k]` = ∫ σ c ds from grid point 0 to grid point k, in
/// (per world unit) × (data units), exact for the interpolated TF ([`SampledTf::integral_to`]);
/// in `f64`, so a difference of two prefix sums keeps ~1e-12 absolute accuracy.
pub(crate) struct FineIntegrals {
    /// Fine cells per table bin (even).
    pub cells_per_bin: usize,
    /// Prefix ∫ σ ds, one more entry than cells.
    pub depth: Vec<f64>,
    /// Prefix ∫ σ c ds per colour channel.
    pub emission: Vec<[f64; 3]>,
    /// The TF's colour at each grid point.
    pub color: Vec<[f64; 3]>,
}

impl FineIntegrals {
    /// Integrates `tf` over `bins` table bins spanning `range`.
    pub fn new(tf: &SampledTf<'_>, range: [f64; 2], bins: usize, cells_per_bin: usize) -> Self {
        debug_assert!(cells_per_bin >= 2 && cells_per_bin.is_multiple_of(2));
        let [lo, hi] = range;
        let cells = bins * cells_per_bin;
        let grid = tf.grid_integrals(lo, (hi - lo) / cells as f64, cells);
        Self {
            cells_per_bin,
            depth: grid.depth,
            emission: grid.emission,
            color: grid.color,
        }
    }

    /// Grid index of bin `i`'s centre.
    pub fn center(&self, i: usize) -> usize {
        i * self.cells_per_bin + self.cells_per_bin / 2
    }

    /// ∫ σ ds and ∫ σ c ds between grid points `a` ≤ `b`.
    pub fn between(&self, a: usize, b: usize) -> (f64, [f64; 3]) {
        let ea = self.emission[a];
        let eb = self.emission[b];
        (
            self.depth[b] - self.depth[a],
            [eb[0] - ea[0], eb[1] - ea[1], eb[2] - ea[2]],
        )
    }
}
