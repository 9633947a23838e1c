//! The 2D value × gradient-magnitude histogram, with
//! `numpy.histogram2d(values, gmag, bins=[N, M], range=[[min, max], [0, gmax]])` semantics.
//!
//! Two streaming passes over z slabs, each slab reading its z−1/z+1 neighbour slices straight
//! from the volume (no gradient volume is ever stored):
//! 1. the largest squared gradient magnitude (`gmax` must be known before any bin can be
//!    placed);
//! 2. per row: squared magnitudes s (autovectorized f64), a vectorized f32 first guess of
//!    each gradient bin, then a scalar pass that corrects the guess against exact thresholds
//!    on s (so no f64 sqrt is taken: `√s ≥ e ⇔ s ≥ threshold(e)`), looks the value bin up
//!    (a table for integer voxels) and counts into per-thread interleaved tables.

use rayon::prelude::*;

use super::counter::{Counter, add_counts};
use super::edges::{UniformBins, sqrt_threshold};
use super::keys::IntegerKey;
use super::scatter::CellKeys;
use crate::gradient::{
    exact_squared_at, f32_fast_path_ok, for_each_approx_row, for_each_squared_row, max_squared_in,
    slab_slices,
};
use crate::voxel::Voxel;
use crate::{Cancelled, Progress, Volume, VoxelData};

/// Voxel counts over value bins × gradient-magnitude bins.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram2d {
    /// Outer edges of the value axis (as [`super::Histogram1d::range`]).
    pub value_range: [f64; 2],
    /// Outer edges of the gradient-magnitude axis: `[0, gmax]`, or `[−0.5, 0.5]` when every
    /// gradient is 0 (numpy's degenerate rule).
    pub gradient_range: [f64; 2],
    /// Bins along the value axis (N).
    pub value_bins: usize,
    /// Bins along the gradient axis (M).
    pub gradient_bins: usize,
    /// `counts[g * value_bins + v]`: row g is gradient bin g.
    pub counts: Vec<u64>,
}

impl Histogram2d {
    /// Voxels in value bin `v` and gradient bin `g`.
    pub fn count(&self, v: usize, g: usize) -> u64 {
        assert!(
            v < self.value_bins && g < self.gradient_bins,
            "bin ({v}, {g}) out of range"
        );
        self.counts[g * self.value_bins + v]
    }

    /// Voxels counted: those with a finite value and a finite gradient.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
}

/// Largest accepted bin count per axis: keeps the f32 first guess within one bin.
pub const MAX_BINS: usize = 1 << 20;

/// Largest accepted value bins × gradient bins (4 Mi cells): every counting task holds four u32
/// copies of the table and its u64 totals (24 bytes a cell, about 100 MB here), so the product
/// is bounded, not only each axis.
pub const MAX_CELLS: usize = 1 << 22;

/// The 2D histogram of (value, |∇|) over the voxels whose value and gradient are finite.
///
/// The value axis is [`Volume::range`] and the gradient axis `[0, gmax]` with `gmax` the
/// largest counted magnitude ([`crate::gradient::max_gradient_magnitude`]); the gradient is
/// [`crate::gradient`]'s (`numpy.gradient` in physical units). Equal to `numpy.histogram2d`
/// on those values and magnitudes as f64. Progress counts two units per slice (one per pass);
/// cancellation is checked between slabs.
///
/// # Panics
/// When a bin count is 0 or above [`MAX_BINS`], or their product is above [`MAX_CELLS`].
pub fn histogram_2d(
    volume: &Volume,
    value_bins: usize,
    gradient_bins: usize,
    progress: &Progress,
) -> Result<Histogram2d, Cancelled> {
    check_bins(value_bins, gradient_bins);
    let nz = volume.dims()[2] as u64;
    progress.set_total(2 * nz);
    let max_squared = max_squared_in(volume, progress)?;
    let values = UniformBins::new(volume.range(), value_bins);
    let gradients = UniformBins::new([0.0, max_squared.sqrt()], gradient_bins);
    let plan = Plan::new(&values, &gradients, max_squared);
    let counts = match volume.data() {
        VoxelData::U8(v) => count_integer(volume, v, &values, &plan, progress)?,
        VoxelData::U16(v) => count_integer(volume, v, &values, &plan, progress)?,
        VoxelData::I16(v) => count_integer(volume, v, &values, &plan, progress)?,
        VoxelData::F32(v) => count_2d(volume, v, &plan, progress, |x| {
            // Finite values lie within the edges: they span the finite range.
            x.is_finite().then(|| values.bin_fast(f64::from(x)))
        })?,
    };
    Ok(Histogram2d {
        value_range: values.range(),
        gradient_range: gradients.range(),
        value_bins,
        gradient_bins,
        counts,
    })
}

/// Panics unless both bin counts are from 1 to [`MAX_BINS`] and their product at most
/// [`MAX_CELLS`] (the 2D histograms' rule).
pub(super) fn check_bins(value_bins: usize, gradient_bins: usize) {
    assert!(
        (1..=MAX_BINS).contains(&value_bins) && (1..=MAX_BINS).contains(&gradient_bins),
        "bin counts must be from 1 to {MAX_BINS}"
    );
    assert!(
        value_bins * gradient_bins <= MAX_CELLS,
        "at most {MAX_CELLS} bins in all"
    );
}

/// Value bin of every integer key (keys ascending with the values), for table lookups.
pub(super) fn value_lut(
    values: &UniformBins,
    keys: usize,
    value: impl Fn(usize) -> f64,
) -> Vec<u32> {
    let [lo, hi] = values.range();
    let e = values.edges();
    let n = values.bins();
    let mut bin = 0;
    (0..keys)
        .map(|key| {
            let x = value(key);
            if x < lo || x > hi {
                // No voxel has this value (the range spans them all): any bin will do.
                return 0;
            }
            while bin + 1 < n && x >= e[bin + 1] {
                bin += 1;
            }
            bin as u32
        })
        .collect()
}

/// Everything the gradient-bin computation needs, derived once from `gmax`.
pub(super) struct Plan {
    pub(super) value_bins: usize,
    pub(super) gradient_bins: usize,
    /// `thresholds[j]`: the smallest s with `√s ≥ edge[j]`; `thresholds[M] = ∞` closes the
    /// last bin (every counted s has `√s ≤ gmax = edge[M]`).
    thresholds: Vec<f64>,
    /// First guess of a gradient bin: `base + ⌊√(f32(s · scale)) · bins_f32⌋`.
    scale: f64,
    bins_f32: f32,
    base: usize,
}

impl Plan {
    pub(super) fn new(values: &UniformBins, gradients: &UniformBins, max_squared: f64) -> Self {
        let m = gradients.bins();
        let mut thresholds: Vec<f64> = gradients
            .edges()
            .iter()
            .map(|&e| sqrt_threshold(e))
            .collect();
        thresholds[m] = f64::INFINITY;
        let degenerate = max_squared <= 0.0;
        Self {
            value_bins: values.bins(),
            gradient_bins: m,
            thresholds,
            // In the degenerate case every counted s is 0: its bin is fixed.
            scale: if degenerate { 0.0 } else { 1.0 / max_squared },
            bins_f32: if degenerate { 0.0 } else { m as f32 },
            base: if degenerate {
                gradients.bin(0.0).unwrap_or(0)
            } else {
                0
            },
        }
    }

    /// Vectorizable exact gradient bins from f32 squared magnitudes (within 8 ulps of the
    /// exact ones): the bin, or [`UNSURE`] when the f32 error could cross an edge.
    ///
    /// q = √(s·scale)·M carries a relative error below 7·2⁻²⁴, so below M·2⁻²¹ absolute,
    /// while edge j sits at q = j within M·2⁻⁵⁰; a fraction of q further than
    /// `margin = M·2⁻¹⁹` from an integer therefore fixes the bin. s = 0 is exact in f32.
    #[inline]
    pub(super) fn sure_bins_row(&self, approx: &[f32], codes: &mut [u32]) -> bool {
        let m = self.gradient_bins as u32;
        if self.bins_f32 == 0.0 {
            // Degenerate: every gradient is exactly 0, in bin `base`.
            codes.fill(self.base as u32);
            return false;
        }
        sure_bins(approx, codes, self.scale as f32, self.bins_f32, m)
    }

    /// The first guess for one squared magnitude (the scalar twin of `guess_row`).
    #[inline]
    pub(super) fn guess(&self, s: f64) -> u32 {
        (((s * self.scale) as f32).sqrt() * self.bins_f32) as u32
    }

    /// Vectorizable first guesses for a row of squared magnitudes (exact within a bin).
    #[inline]
    fn guess_row(&self, squared: &[f64], guesses: &mut [u32]) {
        let (scale, bins) = (self.scale, self.bins_f32);
        for (g, &s) in guesses.iter_mut().zip(squared) {
            // `as` saturates (NaN → 0); the caller skips non-finite s anyway.
            *g = (((s * scale) as f32).sqrt() * bins) as u32;
        }
    }

    /// The exact gradient bin of squared magnitude `s` from its guess.
    #[inline]
    pub(super) fn gradient_bin(&self, s: f64, guess: u32) -> usize {
        let t = &self.thresholds;
        let mut g = (guess as usize).min(self.gradient_bins - 1) + self.base;
        while g > 0 && s < t[g] {
            g -= 1;
        }
        while s >= t[g + 1] {
            g += 1;
        }
        g
    }
}

/// The loop of [`Plan::sure_bins_row`]; returns whether any bin is [`UNSURE`]. Compiled for
/// AVX-512 and AVX2 as well, picked at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
#[expect(
    clippy::needless_bitwise_bool,
    reason = "branch-free `&`/`|` so the loop vectorizes (see the comment in the body)"
)]
fn sure_bins(approx: &[f32], codes: &mut [u32], scale: f32, bins: f32, m: u32) -> bool {
    let margin = bins / 524_288.0;
    // Bitwise `&`/`|` and a counter rather than `&&`/`||` and a flag: branch-free, so the loop
    // vectorizes.
    let mut unsure = 0u32;
    for (code, &s) in codes.iter_mut().zip(approx) {
        let q = (s * scale).sqrt() * bins;
        // ⌊q⌋ without a float-to-int conversion (which does not vectorize on baseline
        // x86-64): adding 2²³ rounds q to an integer in the low mantissa bits
        // (0 ≤ q < 2²² since M ≤ 2²⁰), and one comparison turns rounding into floor.
        let shifted = q + 8_388_608.0;
        let rounded = shifted - 8_388_608.0;
        let over = rounded > q;
        let whole = (shifted.to_bits() & 0x007F_FFFF) - u32::from(over);
        let floor = if over { rounded - 1.0 } else { rounded };
        let fraction = q - floor;
        let sure = ((fraction > margin) & (fraction < 1.0 - margin) & (whole < m)) | (s == 0.0);
        unsure += u32::from(!sure);
        *code = if sure { whole } else { UNSURE };
    }
    unsure > 0
}

/// Marks a gradient bin the f32 fast path could not settle.
pub(super) const UNSURE: u32 = u32::MAX;

/// Replaces every [`UNSURE`] code of a row by `exact(x)`. Blocks of 16 codes are tested
/// first by a loop that vectorizes; voxels are visited only in a block holding an unsure one
/// (a row holds a few at most).
pub(super) fn settle_unsure(codes: &mut [u32], mut exact: impl FnMut(usize) -> u32) {
    for (b, block) in codes.chunks_mut(16).enumerate() {
        // A count, not `any`/`||`: branch-free, so the test vectorizes.
        if block.iter().map(|&c| u32::from(c == UNSURE)).sum::<u32>() > 0 {
            for (i, code) in block.iter_mut().enumerate() {
                if *code == UNSURE {
                    *code = exact(16 * b + i);
                }
            }
        }
    }
}

/// Pass 2 for integer volumes: f32 kernels settle nearly every gradient bin; the rest (near
/// an edge) are recomputed exactly. Falls back to [`count_2d`] when f32 could over- or
/// underflow.
fn count_integer<T: IntegerKey>(
    volume: &Volume,
    voxels: &[T],
    values: &UniformBins,
    plan: &Plan,
    progress: &Progress,
) -> Result<Vec<u64>, Cancelled> {
    let dims = volume.dims();
    let spacing = volume.spacing();
    let value_bin = value_lut(values, T::KEYS, T::key_value);
    if !f32_fast_path_ok(volume.range(), spacing) {
        return count_2d(volume, voxels, plan, progress, |v| {
            Some(value_bin[v.key()] as usize)
        });
    }
    let keys = CellKeys::new(value_bin, plan.value_bins, plan.gradient_bins);
    let nz = dims[2];
    let slab = slab_slices(dims);
    let cells = plan.value_bins * plan.gradient_bins;
    let counts = (0..nz.div_ceil(slab))
        .into_par_iter()
        .try_fold(
            || (Counter::<WAYS>::new(keys.table_len()), vec![0u32; dims[0]]),
            |(mut counter, mut codes), item| {
                progress.check()?;
                let z_range = item * slab..((item + 1) * slab).min(nz);
                let slices = z_range.len() as u64;
                for_each_approx_row(voxels, dims, spacing, z_range, |rows, approx| {
                    let row = rows.centre;
                    if plan.sure_bins_row(approx, &mut codes) {
                        // Rare (near a bin edge): settle each unsure bin exactly, in place, so
                        // the row still takes the fast scatter below. (A whole-row scalar
                        // fallback here cost ~40 % of rows on the 512³ phantom.)
                        settle_unsure(&mut codes, |x| {
                            let s = exact_squared_at(rows, x, spacing[0]);
                            plan.gradient_bin(s, plan.guess(s)) as u32
                        });
                    }
                    keys.count_row(counter.tables(row.len()), &codes, row);
                });
                progress.advance(slices);
                Ok((counter, codes))
            },
        )
        .map(|state| state.map(|(counter, _)| counter.finish()))
        .try_reduce(Vec::new, |a, b| Ok(add_counts(a, b)))?;
    let counts = keys.unpack(counts);
    Ok(if counts.is_empty() {
        vec![0; cells]
    } else {
        counts
    })
}

/// Interleaved sub-tables per thread for the 2D scatter.
pub(super) const WAYS: usize = 4;

/// Pass 2 over all slabs in parallel; `value_bin(v)` is `None` for voxels not counted.
fn count_2d<T: Voxel>(
    volume: &Volume,
    voxels: &[T],
    plan: &Plan,
    progress: &Progress,
    value_bin: impl Fn(T) -> Option<usize> + Sync,
) -> Result<Vec<u64>, Cancelled> {
    let dims = volume.dims();
    let spacing = volume.spacing();
    let nz = dims[2];
    let slab = slab_slices(dims);
    let cells = plan.value_bins * plan.gradient_bins;
    let counts = (0..nz.div_ceil(slab))
        .into_par_iter()
        .try_fold(
            || (Counter::<WAYS>::new(cells), vec![0u32; dims[0]]),
            |(mut counter, mut guesses), item| {
                progress.check()?;
                let z_range = item * slab..((item + 1) * slab).min(nz);
                let slices = z_range.len() as u64;
                for_each_squared_row(voxels, dims, spacing, z_range, |_, _, row, squared| {
                    plan.guess_row(squared, &mut guesses);
                    let [a, b, ..] = counter.tables(row.len());
                    let cell = |x: usize| {
                        let s = squared[x];
                        let v = value_bin(row[x])?;
                        // s ≥ 0, so this skips exactly the gradients touching NaN/±∞.
                        if !s.is_finite() {
                            return None;
                        }
                        Some(plan.gradient_bin(s, guesses[x]) * plan.value_bins + v)
                    };
                    let pairs = row.len() / 2;
                    for i in 0..pairs {
                        if let Some(c) = cell(2 * i) {
                            a[c] += 1;
                        }
                        if let Some(c) = cell(2 * i + 1) {
                            b[c] += 1;
                        }
                    }
                    if row.len() % 2 == 1
                        && let Some(c) = cell(row.len() - 1)
                    {
                        a[c] += 1;
                    }
                });
                progress.advance(slices);
                Ok((counter, guesses))
            },
        )
        .map(|state| state.map(|(counter, _)| counter.finish()))
        .try_reduce(Vec::new, |a, b| Ok(add_counts(a, b)))?;
    Ok(if counts.is_empty() {
        vec![0; cells]
    } else {
        counts
    })
}

#[cfg(test)]
#[allow(clippy::float_cmp, reason = "exact results are the point")]
mod tests {
    use super::*;

    #[test]
    fn guesses_are_close() {
        let v = crate::sample::generate(crate::sample::SampleKind::Phantom, 64);
        let ms = max_squared_in(&v, &Progress::new()).unwrap();
        let values = UniformBins::new(v.range(), 256);
        let gradients = UniformBins::new([0.0, ms.sqrt()], 256);
        let plan = Plan::new(&values, &gradients, ms);
        let mut worst = 0i64;
        for s in [0.0, ms * 0.001, ms * 0.25, ms * 0.5, ms] {
            let mut g = [0u32];
            plan.guess_row(&[s], &mut g);
            let exact = plan.gradient_bin(s, g[0]);
            eprintln!(
                "s {s} guess {} exact {exact} bin {:?}",
                g[0],
                gradients.bin(s.sqrt())
            );
            worst = worst.max((i64::from(g[0]) - exact as i64).abs());
        }
        assert!(worst <= 1);
    }
}
