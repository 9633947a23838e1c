//! The boundary width σ from the local slope of f″/f′ across the (value, |∇|) cells.
//!
//! Under the blurred-step model of [`super::boundary`] the ratio q = f″/f′ = −x/σ² falls
//! linearly with the signed distance x from a boundary's centre, and the value changes by
//! |∇f| = g per world unit along it, so in a row of cells (fixed g) ∂q/∂v = −1/(σ²·g): each
//! cell with populated neighbours estimates σ² = −1/(g·∂q/∂v) from its own row, whatever the
//! boundary's contrast. The slope is taken between the nearest filled value bins on each side,
//! over the row and the rows next to it (a steep stretch of an arc crosses rows). The estimate is the voxel-weighted median of those, taken again over
//! the cells near a centre (|q|·σ ≤ [`CENTRE_Q_SIGMA`]) where the model's line fits best.
//!
//! Kindlmann & Durkin's σ = g_max/(√e·h_max) needs the extremes of the per-value means, and on a
//! scan those come from sparsely filled bins (one voxel of a noisy tail sets h_max): on the VTK
//! head CT it gives 0.38 mm on 3.2 mm voxels, where the slope gives 1.7 mm, the blur the arcs'
//! widths show (Δ/(g_max·√(2π)) of the air–skin arc: 1.4 mm).

/// Cells need at least this many voxels, and so do the value bins their slope is taken to
/// (over the three rows).
pub const MIN_SLOPE_VOXELS: u64 = 3;
/// Rows below this fraction of the 99th percentile of |∇| are left out: their voxels are mostly
/// a material's noise, whose q follows the noise's correlation length, not a boundary's blur.
pub const MIN_SLOPE_GRADIENT: f64 = 0.1;
/// A cell's slope is taken to the nearest filled value bins at most this far on each side.
pub const MAX_GAP_BINS: usize = 4;
/// A cell is near a centre when |q|·σ is at most this (|x| ≤ ½σ).
pub const CENTRE_Q_SIGMA: f64 = 0.5;

/// The (value, |∇|) cells the estimate reads: value bins fastest, `gradient_bins` rows over
/// [0, `gradient_max`] (the boundary statistics' cells).
#[derive(Clone, Copy, Debug)]
pub struct CellView<'a> {
    /// Voxels per cell.
    pub counts: &'a [u64],
    /// Mean f″ along ∇f per cell.
    pub h: &'a [f64],
    /// Rows.
    pub gradient_bins: usize,
    /// The largest gradient magnitude, data units per world unit.
    pub gradient_max: f64,
}

/// One cell's estimate of σ² with its voxels and q.
struct Estimate {
    sigma2: f64,
    voxels: u64,
    q: f64,
}

/// σ in world units from `cells` over `value_range` (0 when no cell gives an estimate); with
/// `only`, from the cells it accepts (by cell index) alone.
pub fn slope_sigma(
    cells: CellView<'_>,
    value_range: [f64; 2],
    only: Option<&dyn Fn(usize) -> bool>,
) -> f64 {
    let estimates = estimates(cells, value_range, only);
    let Some(mut sigma) =
        weighted_median(estimates.iter().map(|e| (e.sigma2, e.voxels))).map(f64::sqrt)
    else {
        return 0.0;
    };
    for _ in 0..3 {
        let near = estimates
            .iter()
            .filter(|e| e.q.abs() * sigma <= CENTRE_Q_SIGMA)
            .map(|e| (e.sigma2, e.voxels));
        match weighted_median(near) {
            Some(s2) => sigma = s2.sqrt(),
            None => break,
        }
    }
    sigma
}

fn estimates(
    cells: CellView<'_>,
    value_range: [f64; 2],
    only: Option<&dyn Fn(usize) -> bool>,
) -> Vec<Estimate> {
    let ng = cells.gradient_bins;
    let nv = cells.counts.len().checked_div(ng).unwrap_or(0);
    let [lo, hi] = value_range;
    if nv < 3 || cells.gradient_max <= 0.0 || hi <= lo {
        return Vec::new();
    }
    let dv = (hi - lo) / nv as f64;
    let dg = cells.gradient_max / ng as f64;
    let floor = MIN_SLOPE_GRADIENT * gradient_percentile(cells, nv, 0.99);
    let mut out = Vec::new();
    for j in 0..ng {
        let g = (j as f64 + 0.5) * dg;
        if g < floor {
            continue;
        }
        let rows = j.saturating_sub(1)..(j + 2).min(ng);
        // The count-weighted mean q of value bin `i` over the rows next to row `j` (each
        // row's h over its own gradient).
        let band_q = |i: usize| {
            let (mut sum, mut n) = (0.0, 0_u64);
            for r in rows.clone() {
                let c = cells.counts[r * nv + i];
                sum += c as f64 * cells.h[r * nv + i] / ((r as f64 + 0.5) * dg);
                n += c;
            }
            (n >= MIN_SLOPE_VOXELS).then(|| sum / n as f64)
        };
        // The nearest filled bin on each side within MAX_GAP_BINS (an 8-bit scan over more
        // bins than it has values leaves every other bin empty), with its q.
        let nearest = |i: usize, step: isize| {
            (1..=MAX_GAP_BINS).find_map(|d| {
                let b = i
                    .checked_add_signed(step * d as isize)
                    .filter(|&b| b < nv)?;
                band_q(b).map(|q| (b, q))
            })
        };
        for i in 0..nv {
            let k = j * nv + i;
            if cells.counts[k] < MIN_SLOPE_VOXELS || only.is_some_and(|accept| !accept(k)) {
                continue;
            }
            let (Some((l, left)), Some((r, right))) = (nearest(i, -1), nearest(i, 1)) else {
                continue;
            };
            let slope = (right - left) / ((r - l) as f64 * dv);
            if slope < 0.0 {
                let sigma2 = -1.0 / (g * slope);
                if sigma2.is_finite() {
                    out.push(Estimate {
                        sigma2,
                        voxels: cells.counts[k],
                        q: cells.h[k] / g,
                    });
                }
            }
        }
    }
    out
}

/// The gradient magnitude below which `fraction` of the voxels lie (the upper edge of the row
/// where the cumulative count crosses it).
pub fn gradient_percentile(cells: CellView<'_>, nv: usize, fraction: f64) -> f64 {
    let ng = cells.gradient_bins;
    let rows: Vec<u64> = (0..ng)
        .map(|j| cells.counts[j * nv..(j + 1) * nv].iter().sum())
        .collect();
    let total: u64 = rows.iter().sum();
    let mut seen = 0;
    for (j, n) in rows.iter().enumerate() {
        seen += n;
        if seen as f64 >= fraction * total as f64 {
            return (j + 1) as f64 * cells.gradient_max / ng as f64;
        }
    }
    cells.gradient_max
}

/// The weighted median of (value, weight) pairs; `None` when the weights sum to 0.
fn weighted_median(pairs: impl Iterator<Item = (f64, u64)>) -> Option<f64> {
    let mut pairs: Vec<(f64, u64)> = pairs.filter(|p| p.1 > 0).collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: u64 = pairs.iter().map(|p| p.1).sum();
    let mut seen = 0;
    for (value, weight) in pairs {
        seen += weight;
        if 2 * seen >= total {
            return Some(value);
        }
    }
    None
}
