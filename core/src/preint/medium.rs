//! The emission–absorption medium along one diagonal of the table: cells, blocks and arbitrary
//! spans, all with the same cell model, so iso-surface pieces and whole segments agree.

use super::composite::{CLEAR, Px, over};
use super::fastmath::exp_neg;
use super::fine::FineIntegrals;
use super::sampled::SampledTf;

/// The medium seen by every segment of diagonal n = |j − i|: each bin is crossed over a ray
/// length d/n, cut into `cells_per_bin` cells.
pub(crate) struct Medium<'a> {
    pub fine: &'a FineIntegrals,
    pub tf: &'a SampledTf<'a>,
    /// d / (n·Δ): converts ∫σ ds over data values into optical depth along the ray.
    pub ray_per_value: f64,
    /// Cells per bin on this diagonal.
    pub cells_per_bin: usize,
    /// Fine grid cells per cell.
    pub fine_per_cell: usize,
    /// Data value of bin 0's centre.
    pub first_center: f64,
    /// Width of one cell in data values.
    pub cell_width: f64,
}

impl<'a> Medium<'a> {
    /// The medium of diagonal `n` of a table over `range` with `size` bins.
    pub fn new(
        fine: &'a FineIntegrals,
        tf: &'a SampledTf<'a>,
        range: [f64; 2],
        size: usize,
        n: usize,
        cells_per_bin: usize,
        step_len_world: f64,
    ) -> Self {
        let bin_width = (range[1] - range[0]) / size as f64;
        Self {
            fine,
            tf,
            ray_per_value: step_len_world / (n as f64 * bin_width),
            cells_per_bin,
            fine_per_cell: fine.cells_per_bin / cells_per_bin,
            first_center: range[0] + 0.5 * bin_width,
            cell_width: bin_width / cells_per_bin as f64,
        }
    }

    /// Cell `t` (counted from bin 0's centre), traversed with increasing (`forward`) or
    /// decreasing scalar.
    #[inline]
    pub fn cell(&self, t: usize, forward: bool) -> Px {
        let a = self.fine.center(0) + t * self.fine_per_cell;
        let b = a + self.fine_per_cell;
        let (depth, emission) = self.fine.between(a, b);
        let (c0, c1) = (self.fine.color[a], self.fine.color[b]);
        if forward {
            self.medium(depth, emission, c0, c1)
        } else {
            self.medium(depth, emission, c1, c0)
        }
    }

    /// Cells `first..first + count` composited in ray order.
    pub fn cells(&self, first: usize, count: usize, forward: bool) -> Px {
        let mut acc = CLEAR;
        if forward {
            for t in first..first + count {
                acc = over(acc, self.cell(t, forward));
            }
        } else {
            for t in (first..first + count).rev() {
                acc = over(acc, self.cell(t, forward));
            }
        }
        acc
    }

    /// The medium between data values `x0` < `x1`, traversed in the given direction: whole
    /// cells where the span covers them, exact partial pieces at its ends.
    pub fn span(&self, x0: f64, x1: f64, forward: bool) -> Px {
        if x1 <= x0 {
            return CLEAR;
        }
        let cell_of =
            |x: f64| ((x - self.first_center) / self.cell_width).floor().max(0.0) as usize;
        let edge = |t: usize| self.first_center + t as f64 * self.cell_width;
        let (t0, t1) = (cell_of(x0), cell_of(x1));
        if t0 == t1 {
            return self.piece(x0, x1, forward);
        }
        let head = self.piece(x0, edge(t0 + 1), forward);
        let middle = self.cells(t0 + 1, t1 - t0 - 1, forward);
        let tail = self.piece(edge(t1), x1, forward);
        if forward {
            over(over(head, middle), tail)
        } else {
            over(over(tail, middle), head)
        }
    }

    /// A piece [x0, x1] inside one cell, integrated exactly.
    fn piece(&self, x0: f64, x1: f64, forward: bool) -> Px {
        if x1 <= x0 {
            return CLEAR;
        }
        let (d0, e0) = self.tf.integral_to(x0);
        let (d1, e1) = self.tf.integral_to(x1);
        let emission = std::array::from_fn(|c| e1[c] - e0[c]);
        let (c0, c1) = (self.tf.optical(x0).color, self.tf.optical(x1).color);
        if forward {
            self.medium(d1 - d0, emission, c0, c1)
        } else {
            self.medium(d1 - d0, emission, c1, c0)
        }
    }

    /// One homogeneous-depth piece: ∫σ ds = `depth`, ∫σc ds = `emission`, colour `entry` where
    /// the ray enters and `exit` where it leaves.
    ///
    /// α = 1 − e^{−τ} with τ = depth·d/(n·Δ). Colour: the extinction-weighted mean c̄ = E/D, plus
    /// the first-order effect of colour changing across the piece (see
    /// [`linear_color_correction`]).
    #[inline]
    fn medium(&self, depth: f64, emission: [f64; 3], entry: [f64; 3], exit: [f64; 3]) -> Px {
        if depth <= 0.0 {
            return CLEAR;
        }
        let tau = self.ray_per_value * depth;
        let e = (-tau).exp();
        let alpha = 1.0 - e;
        let w = alpha / depth;
        let phi = linear_color_correction(tau, e);
        [
            (emission[0] * w + phi * (exit[0] - entry[0])) as f32,
            (emission[1] * w + phi * (exit[1] - entry[1])) as f32,
            (emission[2] * w + phi * (exit[2] - entry[2])) as f32,
            alpha as f32,
        ]
    }
}

/// The cells of every bin at one resolution (`cells_per_bin` per bin), shared by all diagonals
/// that use it: depth ∫σ ds, extinction-weighted mean colour and colour change across the cell,
/// in f32 structure-of-arrays so that a diagonal's cells cost a few vector operations each.
pub(crate) struct Level {
    /// Cells per bin.
    pub cells_per_bin: usize,
    depth: Vec<f32>,
    mean: Vec<[f32; 3]>,
    delta: Vec<[f32; 3]>,
}

impl Level {
    /// The cells between bin 0's centre and bin N−1's centre at `cells_per_bin` per bin.
    pub fn new(fine: &FineIntegrals, size: usize, cells_per_bin: usize) -> Self {
        let f = fine.cells_per_bin / cells_per_bin;
        let count = (size - 1) * cells_per_bin;
        let base = fine.center(0);
        let mut depth = vec![0.0; count];
        let mut mean = vec![[0.0; 3]; count];
        let mut delta = vec![[0.0; 3]; count];
        let cells = depth.iter_mut().zip(mean.iter_mut().zip(delta.iter_mut()));
        for (t, (dp, (m, dc))) in cells.enumerate() {
            let a = base + t * f;
            let b = a + f;
            let (d, e) = fine.between(a, b);
            *dp = d as f32;
            let inv = if d > 0.0 { 1.0 / d } else { 0.0 };
            *m = std::array::from_fn(|c| (e[c] * inv) as f32);
            let (ca, cb) = (fine.color[a], fine.color[b]);
            *dc = std::array::from_fn(|c| (cb[c] - ca[c]) as f32);
        }
        Self {
            cells_per_bin,
            depth,
            mean,
            delta,
        }
    }

    /// Every cell of the diagonal whose ray length per data value is `ray_per_value`, in both
    /// directions: `scratch.forward[t]`, `scratch.backward[t]`.
    pub fn cells(&self, ray_per_value: f64, scratch: &mut CellScratch) {
        level_cells(self, ray_per_value, scratch);
    }
}

/// The body of [`Level::cells`], compiled for AVX-512 and AVX2 as well and picked at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn level_cells(level: &Level, ray_per_value: f64, scratch: &mut CellScratch) {
    let CellScratch { forward, backward } = scratch;
    let k = ray_per_value as f32;
    let count = level.depth.len();
    // Sized once, then written through iterators: no capacity checks in the loop, so it
    // compiles to straight-line vector code.
    forward.resize(count, CLEAR);
    backward.resize(count, CLEAR);
    let cells = forward
        .iter_mut()
        .zip(backward.iter_mut())
        .zip(level.depth.iter().zip(level.mean.iter().zip(&level.delta)));
    for ((f, b), (&d, (m, dc))) in cells {
        let x = k * d;
        let e = exp_neg(x);
        let alpha = 1.0 - e;
        let phi = linear_color_correction_f32(x, e);
        *f = [
            m[0] * alpha + phi * dc[0],
            m[1] * alpha + phi * dc[1],
            m[2] * alpha + phi * dc[2],
            alpha,
        ];
        *b = [
            m[0] * alpha - phi * dc[0],
            m[1] * alpha - phi * dc[1],
            m[2] * alpha - phi * dc[2],
            alpha,
        ];
    }
}

/// Buffers for [`Level::cells`], reused across diagonals.
#[derive(Default)]
pub(crate) struct CellScratch {
    /// Cells traversed with increasing scalar.
    pub forward: Vec<Px>,
    /// Cells traversed with decreasing scalar.
    pub backward: Vec<Px>,
}

/// [`linear_color_correction`] in f32; the series takes over where the closed form would lose
/// digits to cancellation.
#[inline]
pub(crate) fn linear_color_correction_f32(tau: f32, e: f32) -> f32 {
    linear_color_correction_inv_f32(tau, e, 1.0 / tau.max(1e-30))
}

/// [`linear_color_correction_f32`] given 1/τ (`inv_tau`; any value where τ < 0.05), so that
/// vector loops need no division.
#[inline]
pub(crate) fn linear_color_correction_inv_f32(tau: f32, e: f32, inv_tau: f32) -> f32 {
    let series = tau * tau * (-1.0 / 12.0 + tau * (1.0 / 24.0 - tau / 80.0));
    let closed = (1.0 - e * (1.0 + tau)) * inv_tau - 0.5 * (1.0 - e);
    if tau < 0.05 { series } else { closed }
}

/// The first-order effect of colour changing across a piece of optical depth τ (e = e^{−τ}):
/// with colour c̄ + δ(t − ½) along it (t from entry to exit) and uniform extinction,
/// C = c̄·α + δ·φ(τ) with φ(τ) = (1 − e^{−τ}(1 + τ))/τ − α/2 = −τ²/12 + τ³/24 − …: the front
/// of the piece, seen through less of it, counts more.
#[inline]
fn linear_color_correction(tau: f64, e: f64) -> f64 {
    if tau < 1e-3 {
        return tau * tau * (-1.0 / 12.0 + tau / 24.0);
    }
    (1.0 - e * (1.0 + tau)) / tau - 0.5 * (1.0 - e)
}
