//! The boundary statistics' (value, |∇|) cell grid and the plain sums they are made of, which
//! parts of a volume (threads, slabs, cluster tasks) add up element by element (Kindlmann &
//! Durkin's histogram volume, reduced to f″; the report's §6).

/// |∇| bins of the boundary statistics' cells.
pub const CELL_GRADIENT_BINS: usize = 64;

/// Cells per unit of |∇|: `g · cell_scale(gradient_max)` truncated is a voxel's |∇| cell.
pub(crate) fn cell_scale(gradient_max: f64) -> f64 {
    if gradient_max > 0.0 {
        CELL_GRADIENT_BINS as f64 / gradient_max
    } else {
        0.0
    }
}

/// The boundary sums as plain arrays: per value bin the sums of |∇f| and f″ and their counts,
/// per (value, |∇|) cell (value fastest, [`CELL_GRADIENT_BINS`] gradient rows) the sum of f″ and
/// the counts. Parts of a volume add up element by element.
#[derive(Clone, Debug, PartialEq)]
pub struct SumParts {
    /// Σ |∇f| per value bin.
    pub bin_g: Vec<f64>,
    /// Σ f″ per value bin.
    pub bin_h: Vec<f64>,
    /// Voxels per value bin.
    pub bin_count: Vec<u64>,
    /// Voxels with a finite f″ per value bin.
    pub bin_h_count: Vec<u64>,
    /// Σ f″ per cell.
    pub cell_h: Vec<f64>,
    /// Voxels per cell.
    pub cell_count: Vec<u64>,
    /// Voxels with a finite f″ per cell.
    pub cell_h_count: Vec<u64>,
}
