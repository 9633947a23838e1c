//! The exact table: the segment integrals with self-attenuation, in O(N²) per table.
//!
//! # Method
//! Entry (i, j) integrates the TF along the straight scalar path from the centre of bin i to
//! the centre of bin j. With n = |j − i| the segment crosses n bins, each over the same length
//! d/n of the ray. Cut every bin into k_n cells; a cell then has the same ray length
//! ℓ_n = d/(n·k_n) on every entry of the diagonal, so its opacity α = 1 − exp(−ℓ_n·σ̄) and
//! colour C = c̄·α are shared by all those entries, where σ̄ is the cell's mean extinction and c̄
//! its extinction-weighted mean colour, both exact differences of prefix sums of ∫σ and ∫σc
//! ([`FineIntegrals`]). Composite each bin's cells into a *block* (front to back, once per
//! direction); an entry of diagonal n is then the composite of n consecutive blocks, which the
//! sliding-window scheme of [`sliding_windows`] gives with three over operations per block and
//! no division by 1 − α. Cost per diagonal: (N−1)·k_n cells + 6N over operations.
//!
//! # Error bound
//! Opacity is exact up to the Simpson rule of the fine integrals: optical depth adds exactly
//! across cells. The only other approximation is colour *inside* one cell, taken as its
//! extinction-weighted mean: because that mean makes the first-order term vanish, the colour
//! error of an entry is at most ¼·τ_cell·δc, where τ_cell is the largest optical depth of one
//! cell and δc the largest colour change inside one. k_n = max(1, K/2^⌊log₂ n⌋) keeps
//! n·k_n ≥ K, so τ_cell ≤ d·σ_max/K on every diagonal: long segments need fewer cells per bin
//! because each bin is crossed over a shorter piece of the ray, and the total work is
//! O(N·K·log K + N²) instead of the O(N³) of a naive loop.

use rayon::prelude::*;

use super::composite::{Rgba, over, sliding_windows};
use super::fine::FineIntegrals;
use super::sampled::SampledTf;

/// Cells per bin on the nearest diagonal for a smooth, moderate TF (K above).
const BASE_CELLS_PER_BIN: usize = 32;

/// The largest optical depth one cell may have, before the rule K/2^⌊log₂ n⌋ is refined.
const MAX_CELL_DEPTH: f64 = 1.0;

/// The most cells per bin on any diagonal, and the most fine grid points, to bound the work for
/// absurd inputs (an opaque TF at a step of hundreds of voxels).
const MAX_CELLS_PER_BIN: usize = 1024;
const MAX_GRID_POINTS: usize = 1 << 21;

/// How finely each diagonal cuts its bins.
struct CellPlan {
    /// Never coarser than this: cells no wider than half a texel of the TF table, and aligned
    /// with its texel centres, so colour is linear inside a cell.
    texel_cells: usize,
    /// d·σ_max: the optical depth of the densest TF value over one step.
    step_depth: f64,
    /// Cells per bin of the fine grid: the most any diagonal uses.
    finest: usize,
}

impl CellPlan {
    fn new(tf: &SampledTf<'_>, range: [f64; 2], size: usize, step_len_world: f64) -> Self {
        let texels_per_bin = tf.texels_per_value() * (range[1] - range[0]) / size as f64;
        let texel_cells = if texels_per_bin <= 1.0 {
            1
        } else {
            2 * (texels_per_bin.ceil() as usize).next_power_of_two()
        };
        let step_depth = step_len_world * tf.max_sigma();
        let cap = MAX_CELLS_PER_BIN
            .min((MAX_GRID_POINTS / size).next_power_of_two() / 2)
            .max(2);
        let mut plan = Self {
            texel_cells,
            step_depth,
            finest: cap,
        };
        plan.finest = plan.cells_per_bin(1).max(2);
        plan
    }

    /// Cells per bin on diagonal n (a power of two, at most `finest`).
    fn cells_per_bin(&self, n: usize) -> usize {
        let by_distance = (BASE_CELLS_PER_BIN >> n.ilog2()).max(1);
        let by_depth = (self.step_depth / (n as f64 * MAX_CELL_DEPTH)).ceil() as usize;
        by_distance
            .max(self.texel_cells)
            .max(by_depth.next_power_of_two())
            .min(self.finest)
    }
}

/// One diagonal's entries: `forward[i]` is entry (i, i+n), `backward[j]` entry (j+n, j).
struct Diagonal {
    forward: Vec<Rgba>,
    backward: Vec<Rgba>,
}

/// Computes the exact N × N table (premultiplied RGBA) into `out` (row = back index j).
pub(crate) fn exact_table(
    tf: &SampledTf<'_>,
    range: [f64; 2],
    size: usize,
    step_len_world: f64,
    out: &mut [Rgba],
) {
    debug_assert_eq!(out.len(), size * size);
    let plan = CellPlan::new(tf, range, size, step_len_world);
    let fine = FineIntegrals::new(tf, range, size, plan.finest);
    let bin_width = (range[1] - range[0]) / size as f64;
    for i in 0..size {
        let s = range[0] + bin_width * (i as f64 + 0.5);
        out[i * size + i] = homogeneous(tf, s, step_len_world);
    }
    let diagonals: Vec<(usize, Diagonal)> = (1..size)
        .into_par_iter()
        .map(|n| {
            let cells = plan.cells_per_bin(n);
            (
                n,
                diagonal(
                    &fine,
                    size,
                    n,
                    cells,
                    step_len_world / (n as f64 * bin_width),
                ),
            )
        })
        .collect();
    for (n, d) in diagonals {
        for (i, &v) in d.forward.iter().enumerate() {
            out[(i + n) * size + i] = v;
        }
        for (j, &v) in d.backward.iter().enumerate() {
            out[j * size + j + n] = v;
        }
    }
}

/// A segment of constant scalar s: α = 1 − exp(−σ(s)·d), C = c(s)·α — the opacity-corrected TF.
pub(crate) fn homogeneous(tf: &SampledTf<'_>, s: f64, step_len_world: f64) -> Rgba {
    let o = tf.optical(s);
    let alpha = -(-o.sigma * step_len_world).exp_m1();
    [
        o.color[0] * alpha,
        o.color[1] * alpha,
        o.color[2] * alpha,
        alpha,
    ]
}

/// Diagonal n: `ray_per_value` = d / (n·Δ) converts ∫σ ds over data values into optical depth
/// along the ray.
fn diagonal(
    fine: &FineIntegrals,
    size: usize,
    n: usize,
    cells_per_bin: usize,
    ray_per_value: f64,
) -> Diagonal {
    let fine_per_cell = fine.cells_per_bin / cells_per_bin;
    let blocks = size - 1;
    let mut forward_blocks = Vec::with_capacity(blocks);
    let mut backward_blocks = Vec::with_capacity(blocks);
    let mut forward_cells: Vec<Rgba> = Vec::with_capacity(cells_per_bin);
    let mut backward_cells: Vec<Rgba> = Vec::with_capacity(cells_per_bin);
    for b in 0..blocks {
        forward_cells.clear();
        backward_cells.clear();
        let start = fine.center(b);
        for c in 0..cells_per_bin {
            let a = start + c * fine_per_cell;
            let (depth, emission) = fine.between(a, a + fine_per_cell);
            let tau = ray_per_value * depth;
            let alpha = -(-tau).exp_m1();
            if depth <= 0.0 {
                forward_cells.push([0.0; 4]);
                backward_cells.push([0.0; 4]);
                continue;
            }
            let w = alpha / depth;
            let mean = [emission[0] * w, emission[1] * w, emission[2] * w];
            let (c0, c1) = (fine.color[a], fine.color[a + fine_per_cell]);
            let phi = linear_color_correction(tau);
            forward_cells.push(std::array::from_fn(|k| {
                if k == 3 {
                    alpha
                } else {
                    mean[k] + phi * (c1[k] - c0[k])
                }
            }));
            backward_cells.push(std::array::from_fn(|k| {
                if k == 3 {
                    alpha
                } else {
                    mean[k] + phi * (c0[k] - c1[k])
                }
            }));
        }
        forward_blocks.push(forward_cells.iter().fold([0.0; 4], |acc, &c| over(acc, c)));
        backward_blocks.push(
            backward_cells
                .iter()
                .rev()
                .fold([0.0; 4], |acc, &c| over(acc, c)),
        );
    }
    let mut forward = Vec::new();
    let mut backward = Vec::new();
    sliding_windows(&forward_blocks, n, false, &mut forward);
    sliding_windows(&backward_blocks, n, true, &mut backward);
    Diagonal { forward, backward }
}

/// The first-order effect of colour changing across a cell of optical depth τ: with colour
/// c̄ + δ(t − ½) along the cell (t from entry to exit) and uniform extinction,
/// C = c̄·α + δ·φ(τ) with φ(τ) = (1 − e^{−τ}(1 + τ))/τ − α/2 = −τ²/12 + τ³/24 − …: the front
/// of the cell, seen through less of it, counts more.
fn linear_color_correction(tau: f64) -> f64 {
    if tau < 1e-3 {
        return tau * tau * (-1.0 / 12.0 + tau / 24.0);
    }
    let e = (-tau).exp();
    (1.0 - e * (1.0 + tau)) / tau - 0.5 * (1.0 - e)
}
