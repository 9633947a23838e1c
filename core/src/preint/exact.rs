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
//! extinction-weighted mean plus the first-order correction for colour changing linearly
//! across it: the colour error of an entry is at most ¼·τ_cell·δc, where τ_cell is the largest
//! optical depth of one cell and δc the largest colour change inside one. Both shrink with the
//! cells per bin k and with the diagonal n (a bin of diagonal n is crossed over d/n of the
//! ray), so the plan ([`CellPlan`]) takes for each diagonal the smallest power of two k with
//! - τ_cell ≤ 1 ([`MAX_CELL_DEPTH`]): k ≥ d·σ_max/n;
//! - τ_cell·δc_cell ≤ 0.2 ([`MAX_DEPTH_TIMES_COLOR_CHANGE`]): with G the largest σ·|dc/ds| of
//!   the TF, τ_cell·δc_cell ≤ d·Δ·G/(n·k²), so k ≥ √(d·Δ·G/(0.2·n));
//! - cells no wider than half a texel of the TF's table, so colour is linear inside a cell.
//!
//! The bound is pessimistic by two orders of magnitude on the reference tests: G is the
//! steepest piece of the whole TF while an entry's error comes from the cells it crosses, and
//! the first-order correction removes most of the rest. At 0.2 the largest error of the
//! reference tests is 4.6·10⁻⁴ (at 0.05 the same; at 0.4, 7.4·10⁻⁴), against a target of 10⁻³. Smooth TFs need one cell per bin on all but the
//! first diagonals; sharp colour edges in dense material refine the near ones. The total work
//! is O(N·k₁·log k₁ + N²) instead of the O(N³) of a naive loop.

use rayon::prelude::*;

use super::batch::{self, BlockLevel};
use super::composite::{CLEAR, Px, WindowScratch, over, sliding_windows};
use super::fine::FineIntegrals;
use super::iso::IsoPaint;
use super::medium::{CellScratch, Level, Medium};
use super::sampled::SampledTf;
use crate::{Cancelled, Progress};

/// The largest optical depth one cell may have.
const MAX_CELL_DEPTH: f64 = 1.0;

/// The largest τ_cell·δc_cell — a cell's optical depth times the largest change of a colour
/// channel across it — on any diagonal (see the error bound above).
const MAX_DEPTH_TIMES_COLOR_CHANGE: f64 = 0.2;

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
    /// d·Δ·G with G the largest σ·|dc/ds| of the TF: a cell of diagonal n cut k to a bin has
    /// τ_cell·δc_cell ≤ this/(n·k²).
    depth_color_n1: f64,
    /// Cells per bin of the fine grid: the most any diagonal uses.
    finest: usize,
}

impl CellPlan {
    fn new(tf: &SampledTf<'_>, range: [f64; 2], size: usize, step_len_world: f64) -> Self {
        // A LUT's cells align with its texels; the TF's own pieces need no alignment (every
        // knot is in the fine grid, and the colour bound below covers a bend inside a cell).
        let texels_per_bin = tf
            .texels_per_value()
            .map_or(0.0, |t| t * (range[1] - range[0]) / size as f64);
        let texel_cells = if texels_per_bin <= 1.0 {
            1
        } else {
            2 * (texels_per_bin.ceil() as usize).next_power_of_two()
        };
        let step_depth = step_len_world * tf.max_sigma();
        let bin_width = (range[1] - range[0]) / size as f64;
        let depth_color_n1 = step_len_world * bin_width * tf.max_sigma_color_slope();
        let cap = MAX_CELLS_PER_BIN
            .min((MAX_GRID_POINTS / size).next_power_of_two() / 2)
            .max(2);
        let mut plan = Self {
            texel_cells,
            step_depth,
            depth_color_n1,
            finest: cap,
        };
        plan.finest = plan.cells_per_bin(1).max(2);
        plan
    }

    /// Cells per bin on diagonal n (a power of two, at most `finest`).
    fn cells_per_bin(&self, n: usize) -> usize {
        let n = n as f64;
        let by_depth = (self.step_depth / (n * MAX_CELL_DEPTH)).ceil() as usize;
        let by_color = (self.depth_color_n1 / (n * MAX_DEPTH_TIMES_COLOR_CHANGE))
            .sqrt()
            .ceil() as usize;
        self.texel_cells
            .max(by_depth.next_power_of_two())
            .max(by_color.next_power_of_two())
            .min(self.finest)
    }
}

/// Buffers one worker reuses from diagonal to diagonal.
#[derive(Default)]
struct Scratch {
    blocks_forward: Vec<Px>,
    blocks_backward: Vec<Px>,
    windows: WindowScratch,
    cells: CellScratch,
}

/// One diagonal's entries: `forward[i]` is entry (i, i+n), `backward[j]` entry (j+n, j).
struct Diagonal {
    n: usize,
    forward: Vec<Px>,
    backward: Vec<Px>,
}

/// What an exact table is computed from.
pub(crate) struct ExactInput<'a> {
    pub tf: &'a SampledTf<'a>,
    pub range: [f64; 2],
    pub size: usize,
    pub step_len_world: f64,
    pub iso: &'a IsoPaint,
}

/// Computes the exact N × N table (premultiplied RGBA) into `out` (row = back index j):
/// [`batch`]ed diagonals without iso-surfaces, one diagonal at a time with them.
pub(crate) fn exact_table(
    input: &ExactInput<'_>,
    progress: &Progress,
) -> Result<Vec<Px>, Cancelled> {
    exact_table_by(input, progress, input.iso.is_empty())
}

/// [`exact_table`], batched (`batched`, iso-surfaces not supported) or per diagonal.
pub(crate) fn exact_table_by(
    input: &ExactInput<'_>,
    progress: &Progress,
    batched: bool,
) -> Result<Vec<Px>, Cancelled> {
    let ExactInput {
        tf,
        range,
        size,
        step_len_world,
        iso,
    } = *input;
    let bin_width = (range[1] - range[0]) / size as f64;
    let plan = CellPlan::new(tf, range, size, step_len_world);
    // One level per distinct cells-per-bin; diagonals share them.
    let mut per_bin: Vec<usize> = (1..size).map(|n| plan.cells_per_bin(n)).collect();
    per_bin.sort_unstable();
    per_bin.dedup();
    let groups = if batched {
        debug_assert!(iso.is_empty());
        batch::groups(size, |n| {
            let k = plan.cells_per_bin(n);
            per_bin.partition_point(|&p| p < k)
        })
    } else {
        Vec::new()
    };
    // The table is cleared (a memset of N²·16 bytes) and cut into the groups' runs on one
    // core while the other integrates the TF.
    let mut table = Vec::new();
    let table_ref = &mut table;
    let ((runs, diagonal_slots), (fine, diagonal_entries)) = rayon::join(
        || {
            *table_ref = vec![CLEAR; size * size];
            batch::split_rows(table_ref, size, &groups)
        },
        || {
            let fine = FineIntegrals::new(tf, range, size, plan.finest);
            let entries: Vec<Px> = (0..size)
                .map(|i| homogeneous(tf, range[0] + bin_width * (i as f64 + 0.5), step_len_world))
                .collect();
            (fine, entries)
        },
    );
    progress.set_total(size as u64);
    for (slot, px) in diagonal_slots.into_iter().zip(diagonal_entries) {
        *slot = px;
    }
    progress.advance(1);
    if batched {
        // Groups of few diagonals with several cells per bin (the nearest diagonals) waste
        // most lanes; they go one diagonal at a time, from the per-diagonal cell levels.
        let uses = |i: usize, narrow: bool| {
            groups
                .iter()
                .any(|g| g.level == i && batch::is_narrow(g) == narrow)
        };
        // The full groups' levels here, in sequence (a few hundred cells each: cheaper than
        // waking the pool); the narrow groups' levels by the first narrow task that needs
        // them, in parallel with the full groups.
        let levels: Vec<Option<BlockLevel>> = per_bin
            .iter()
            .enumerate()
            .map(|(i, &k)| uses(i, false).then(|| BlockLevel::new(&fine, size, k)))
            .collect();
        let narrow: Vec<std::sync::OnceLock<Level>> =
            per_bin.iter().map(|_| std::sync::OnceLock::new()).collect();
        let shared = batch::Shared {
            levels: &levels,
            ray_per_value_n1: step_len_world / bin_width,
            size,
            progress,
        };
        let one = |n: usize| {
            let k = plan.cells_per_bin(n);
            let i = per_bin.iter().position(|&p| p == k)?;
            let level = narrow[i].get_or_init(|| Level::new(&fine, size, k));
            let medium = Medium::new(&fine, tf, range, size, n, k, step_len_world);
            let d = diagonal(&medium, level, n, iso, &mut Scratch::default());
            Some((d.forward, d.backward))
        };
        batch::run_groups(&shared, &groups, runs, &one);
        progress.check()?;
        return Ok(table);
    }
    let levels: Vec<Level> = per_bin
        .par_iter()
        .map(|&k| Level::new(&fine, size, k))
        .collect();
    let level_of = |k: usize| levels.iter().find(|l| l.cells_per_bin == k);
    let diagonals: Vec<Option<Diagonal>> = (1..size)
        .into_par_iter()
        .map_init(Scratch::default, |scratch, n| {
            if progress.is_cancelled() {
                return None;
            }
            let k = plan.cells_per_bin(n);
            let level = level_of(k)?;
            let medium = Medium::new(&fine, tf, range, size, n, k, step_len_world);
            let d = diagonal(&medium, level, n, iso, scratch);
            progress.advance(1);
            Some(d)
        })
        .collect();
    progress.check()?;
    let diagonals: Vec<Diagonal> = diagonals.into_iter().flatten().collect();
    if diagonals.len() != size - 1 {
        return Err(Cancelled);
    }
    drop(runs);
    scatter(&diagonals, size, &mut table);
    Ok(table)
}

/// Rows of the table per scatter tile: the 64 rows' current cache lines stay in L1 while every
/// diagonal writes its run of entries into them.
const SCATTER_ROWS: usize = 64;

/// Copies the diagonals into the row-major table (row = back index j), in parallel tiles of
/// rows, reading each diagonal in contiguous runs.
fn scatter(diagonals: &[Diagonal], size: usize, out: &mut [Px]) {
    out.par_chunks_mut(size * SCATTER_ROWS)
        .enumerate()
        .for_each(|(tile, rows)| {
            let j0 = tile * SCATTER_ROWS;
            let j1 = j0 + rows.len() / size;
            for d in diagonals {
                let n = d.n;
                // Forward entries (i, i+n) live in row j = i+n; backward (j+n, j) in row j.
                for j in j0.max(n)..j1 {
                    rows[(j - j0) * size + j - n] = d.forward[j - n];
                }
                for j in j0..j1.min(size - n) {
                    rows[(j - j0) * size + j + n] = d.backward[j];
                }
            }
        });
}

/// A segment of constant scalar s: α = 1 − exp(−σ(s)·d), C = c(s)·α — the opacity-corrected TF.
pub(crate) fn homogeneous(tf: &SampledTf<'_>, s: f64, step_len_world: f64) -> Px {
    let o = tf.optical(s);
    let alpha = -(-o.sigma * step_len_world).exp_m1();
    [
        (o.color[0] * alpha) as f32,
        (o.color[1] * alpha) as f32,
        (o.color[2] * alpha) as f32,
        alpha as f32,
    ]
}

/// Diagonal n: blocks (one per pair of neighbouring bins, both directions), windows of n
/// blocks, then the iso-surface crossings repainted.
fn diagonal(
    medium: &Medium<'_>,
    level: &Level,
    n: usize,
    iso: &IsoPaint,
    scratch: &mut Scratch,
) -> Diagonal {
    let k = medium.cells_per_bin;
    let Scratch {
        blocks_forward,
        blocks_backward,
        windows,
        cells,
    } = scratch;
    level.cells(medium.ray_per_value, cells);
    blocks_forward.clear();
    blocks_backward.clear();
    if k == 1 {
        blocks_forward.extend_from_slice(&cells.forward);
        blocks_backward.extend_from_slice(&cells.backward);
    } else {
        for (f, r) in cells
            .forward
            .chunks_exact(k)
            .zip(cells.backward.chunks_exact(k))
        {
            // Backward composites run from the block's far end: bwd = cell over bwd.
            blocks_forward.push(f.iter().fold(CLEAR, |acc, &c| over(acc, c)));
            blocks_backward.push(r.iter().rev().fold(CLEAR, |acc, &c| over(acc, c)));
        }
    }
    let mut forward = Vec::new();
    let mut backward = Vec::new();
    sliding_windows(
        blocks_forward,
        blocks_backward,
        n,
        windows,
        &mut forward,
        &mut backward,
    );
    iso.paint(
        medium,
        n,
        blocks_forward,
        blocks_backward,
        &mut forward,
        &mut backward,
    );
    Diagonal {
        n,
        forward,
        backward,
    }
}

#[cfg(test)]
mod tests {
    use super::super::iso::IsoPaint;
    use super::super::sampled::SampledTf;
    use super::{ExactInput, exact_table_by};
    use crate::Progress;
    use crate::tf::Lut1d;

    fn lut(n: usize, seed: u64) -> Lut1d {
        let mut x = seed;
        let mut next = move || {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((x >> 40) as f32) / (1u64 << 24) as f32
        };
        Lut1d {
            range: [0.0, 1.0],
            rgba: (0..n).map(|_| [next(), next(), next(), next()]).collect(),
        }
    }

    /// The batched table equals the per-diagonal one up to f32 rounding, for sizes around the
    /// group width, several cell resolutions (LUT finer than the table, long steps) and
    /// every lane count.
    #[test]
    fn batched_matches_per_diagonal() {
        for (size, lut_len, step) in [
            (2, 2, 1.0),
            (3, 7, 0.5),
            (17, 17, 1.0),
            (33, 130, 3.0),
            (70, 70, 0.2),
            (64, 256, 4.0),
        ] {
            let lut = super::super::linear_tf::LinearTf::from_lut(&lut(lut_len, size as u64));
            let tf = SampledTf::new(&lut, 1.0);
            let range = [-0.05, 1.1];
            let width = (range[1] - range[0]) / size as f64;
            let centers = (0..size)
                .map(|i| range[0] + width * (i as f64 + 0.5))
                .collect();
            let iso = IsoPaint::new(&[], centers);
            let input = ExactInput {
                tf: &tf,
                range,
                size,
                step_len_world: step,
                iso: &iso,
            };
            let a = exact_table_by(&input, &Progress::new(), false).unwrap();
            let b = exact_table_by(&input, &Progress::new(), true).unwrap();
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                for c in 0..4 {
                    assert!(
                        (x[c] - y[c]).abs() <= 2e-6,
                        "N {size}: entry ({}, {}) channel {c}: {} vs {}",
                        k % size,
                        k / size,
                        x[c],
                        y[c]
                    );
                }
            }
        }
    }
}
