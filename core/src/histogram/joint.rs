//! The 2D histogram and the boundary statistics of an integer volume in one pass over its
//! voxels: per row, one f32 kernel gives each voxel's squared gradient magnitude s, |∇f| = √s
//! and f″ along the gradient (∇fᵀ H ∇f / |∇f|², Kindlmann & Durkin; the report's §6), then one
//! loop counts the 2D histogram and adds the boundary sums of each (value, |∇|) cell.
//!
//! Differences of integer voxels are exact in f32, and s is formed exactly as the f32 kernel
//! of [`super::histogram_2d`] forms it, so its bins come out numpy-exact the same way (a
//! sure f32 bin, else an exact f64 recomputation). |∇f| and f″ carry f32's rounding (a few
//! units of 2⁻²⁴ relative; the tests bound them against the f64 reference), which moves the
//! boundary means by as much and a voxel's |∇| cell only where its |∇f| lies that close to a
//! cell edge. Every path that gives an integer volume's boundary statistics (in memory,
//! streamed, summed from parts) runs this kernel, so they agree up to the order of the sums.
//!
//! Float volumes, and integer ones whose range or spacing would take f32 near its limits,
//! take the separate f64 passes of [`super::histogram_2d`] and [`super::boundary`].

use rayon::prelude::*;

use super::cells::{CELL_GRADIENT_BINS, SumParts, cell_scale};
use super::counter::{Counter, add_counts};
use super::edges::UniformBins;
use super::keys::IntegerKey;
use super::scatter::CellKeys;
use super::two_d::{Plan, WAYS, settle_unsure, value_lut};
use crate::gradient::{exact_squared_at, f32_fast_path_ok, row_neighbours, slab_slices, stencil};
use crate::voxel::{Voxel, VoxelType};
use crate::{Cancelled, Progress, Volume, VoxelData};

/// Whether a volume of `voxel_type` with finite value `range` and `spacing` takes the joint
/// pass: an integer type, and every term of s and of f″'s numerator far inside f32's range.
pub(super) fn eligible(voxel_type: VoxelType, range: [f64; 2], spacing: [f64; 3]) -> bool {
    let integer = matches!(voxel_type, VoxelType::U8 | VoxelType::U16 | VoxelType::I16);
    let ordered = range[0] <= range[1];
    if !integer || !ordered || !f32_fast_path_ok(range, spacing) {
        return false;
    }
    // |∂f/∂a| ≤ d/h, every Hessian entry ≤ 4d/h²: ∇fᵀH∇f ≤ 9 · (d/h)² · 4d/h².
    let d = range[1] - range[0];
    let inv_h = spacing.iter().map(|h| 1.0 / h).fold(0.0, f64::max);
    36.0 * (d * inv_h).powi(2) * d * inv_h * inv_h < 1e36
}

/// A row's f32 scales; 0 along an axis of one voxel, which then contributes nothing.
#[derive(Clone, Copy, Debug)]
struct RowScales {
    /// 1 / span of the x difference: inside the row, at its two ends.
    sx: [f32; 2],
    /// 1 / span of the y and z differences.
    sy: f32,
    sz: f32,
    /// 1 / h² per axis.
    q: [f32; 3],
    /// 1 / (span_x · span_y) and 1 / (span_x · span_z): inside the row, at its ends.
    mxy: [f32; 2],
    mxz: [f32; 2],
    /// 1 / (span_y · span_z).
    myz: f32,
}

impl RowScales {
    fn new(dims: [usize; 3], spacing: [f64; 3], y: usize, z: usize) -> Self {
        let [nx, ny, nz] = dims;
        let [hx, hy, hz] = spacing;
        // Spans are the stencils' divisors (2h inside, h at a border): the 2D kernel's.
        let span_y = (ny >= 2).then(|| stencil(y, ny, hy).divisor);
        let span_z = (nz >= 2).then(|| stencil(z, nz, hz).divisor);
        let span_x = (nx >= 2).then_some([2.0 * hx, hx]);
        let inv = |s: Option<f64>| s.map_or(0.0, |s| (1.0 / s) as f32);
        let mixed = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => (1.0 / (a * b)) as f32,
            _ => 0.0,
        };
        let q = |n: usize, h: f64| if n >= 2 { (1.0 / (h * h)) as f32 } else { 0.0 };
        Self {
            // The 2D kernel's x scales: 0.5/h inside, 1/h at the ends.
            sx: span_x.map_or([0.0; 2], |_| [(0.5 / hx) as f32, (1.0 / hx) as f32]),
            sy: inv(span_y),
            sz: inv(span_z),
            q: [q(nx, hx), q(ny, hy), q(nz, hz)],
            mxy: [0, 1].map(|k| mixed(span_x.map(|s| s[k]), span_y)),
            mxz: [0, 1].map(|k| mixed(span_x.map(|s| s[k]), span_z)),
            myz: mixed(span_y, span_z),
        }
    }
}

/// Row indices into the nine neighbour rows: y offset (−1, 0, +1) × z offset (−1, 0, +1).
const fn at(dy: usize, dz: usize) -> usize {
    dy * 3 + dz
}

/// s, |∇f| and f″ along ∇f (0 where s = 0) of every voxel of the row whose nine clamped
/// neighbour rows are `r`.
fn derive_row<T: Voxel>(
    r: &[&[T]; 9],
    k: &RowScales,
    s_out: &mut [f32],
    g_out: &mut [f32],
    h_out: &mut [f32],
) {
    let nx = s_out.len();
    if nx >= 3 {
        interior(
            r,
            k,
            &mut s_out[1..nx - 1],
            &mut g_out[1..nx - 1],
            &mut h_out[1..nx - 1],
        );
    }
    let ends = if nx == 1 { 1 } else { 2 };
    for x in [0, nx - 1].into_iter().take(ends) {
        let (xl, xh) = (x.saturating_sub(1), (x + 1).min(nx - 1));
        [s_out[x], g_out[x], h_out[x]] = end_voxel(r, k, x, [xl, xh]);
    }
}

/// The derivatives of `n` voxels from the nine rows' values at x − 1, x, x + 1.
#[expect(
    clippy::inline_always,
    reason = "the body must inline into the multiversioned kernel to get its target features"
)]
#[inline(always)]
fn derivatives(
    // Centre row at x − 1, x, x + 1; the y and z neighbour rows at x; the y rows at x ± 1;
    // the z rows at x ± 1; the four yz corner rows at x.
    [c_lo, c, c_hi]: [f32; 3],
    [yh, yl, zh, zl]: [f32; 4],
    [yh_hi, yl_hi, yh_lo, yl_lo]: [f32; 4],
    [zh_hi, zl_hi, zh_lo, zl_lo]: [f32; 4],
    [hh, hl, lh, ll]: [f32; 4],
    // 1 / span per axis, 1 / h² per axis, 1 / (span · span) for xy, xz, yz.
    [[sx, sy, sz], [qx, qy, qz], [mxy, mxz, myz]]: [[f32; 3]; 3],
) -> [f32; 3] {
    let gx = (c_hi - c_lo) * sx;
    let gy = (yh - yl) * sy;
    let gz = (zh - zl) * sz;
    // The 2D kernel's s, bit for bit: (gx² + gy²) + gz².
    let s = gx * gx + gy * gy + gz * gz;
    let dxx = (c_hi - 2.0 * c + c_lo) * qx;
    let dyy = (yh - 2.0 * c + yl) * qy;
    let dzz = (zh - 2.0 * c + zl) * qz;
    let dxy = (yh_hi - yl_hi - yh_lo + yl_lo) * mxy;
    let dxz = (zh_hi - zl_hi - zh_lo + zl_lo) * mxz;
    let dyz = (hh - hl - lh + ll) * myz;
    let along = gx * (dxx * gx + dxy * gy + dxz * gz)
        + gy * (dxy * gx + dyy * gy + dyz * gz)
        + gz * (dxz * gx + dyz * gy + dzz * gz);
    let h = if s > 0.0 { along / s } else { 0.0 };
    [s, s.sqrt(), h]
}

/// The derivatives of voxels 1..nx−1 of a row (the outputs are that long). Every input is a
/// slice of the interior's length shifted by its x offset, so the loop indexes without bounds
/// checks and vectorizes; compiled for AVX2 and AVX-512 too, chosen at run time (Rust fuses
/// no multiply-adds, so every target gives the same bits).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn interior<T: Voxel>(
    r: &[&[T]; 9],
    k: &RowScales,
    s_out: &mut [f32],
    g_out: &mut [f32],
    h_out: &mut [f32],
) {
    let n = s_out.len().min(g_out.len()).min(h_out.len());
    let row = |row: usize, dx: usize| &r[row][dx..dx + n];
    let (c_lo, c, c_hi) = (row(at(1, 1), 0), row(at(1, 1), 1), row(at(1, 1), 2));
    let (yh, yl, zh, zl) = (
        row(at(2, 1), 1),
        row(at(0, 1), 1),
        row(at(1, 2), 1),
        row(at(1, 0), 1),
    );
    let (yh_hi, yl_hi, yh_lo, yl_lo) = (
        row(at(2, 1), 2),
        row(at(0, 1), 2),
        row(at(2, 1), 0),
        row(at(0, 1), 0),
    );
    let (zh_hi, zl_hi, zh_lo, zl_lo) = (
        row(at(1, 2), 2),
        row(at(1, 0), 2),
        row(at(1, 2), 0),
        row(at(1, 0), 0),
    );
    let (hh, hl, lh, ll) = (
        row(at(2, 2), 1),
        row(at(2, 0), 1),
        row(at(0, 2), 1),
        row(at(0, 0), 1),
    );
    let (s_out, g_out, h_out) = (&mut s_out[..n], &mut g_out[..n], &mut h_out[..n]);
    let scales = [k.sx[0], k.sy, k.sz];
    let mixed = [k.mxy[0], k.mxz[0], k.myz];
    for i in 0..n {
        let f = |a: &[T]| a[i].to_f32();
        [s_out[i], g_out[i], h_out[i]] = derivatives(
            [f(c_lo), f(c), f(c_hi)],
            [f(yh), f(yl), f(zh), f(zl)],
            [f(yh_hi), f(yl_hi), f(yh_lo), f(yl_lo)],
            [f(zh_hi), f(zl_hi), f(zh_lo), f(zl_lo)],
            [f(hh), f(hl), f(lh), f(ll)],
            [scales, k.q, mixed],
        );
    }
}

/// The derivatives of an end voxel x of a row, its x neighbours `[xl, xh]` clamped.
fn end_voxel<T: Voxel>(r: &[&[T]; 9], k: &RowScales, x: usize, [xl, xh]: [usize; 2]) -> [f32; 3] {
    let f = |row: usize, x: usize| r[row][x].to_f32();
    derivatives(
        [f(at(1, 1), xl), f(at(1, 1), x), f(at(1, 1), xh)],
        [
            f(at(2, 1), x),
            f(at(0, 1), x),
            f(at(1, 2), x),
            f(at(1, 0), x),
        ],
        [
            f(at(2, 1), xh),
            f(at(0, 1), xh),
            f(at(2, 1), xl),
            f(at(0, 1), xl),
        ],
        [
            f(at(1, 2), xh),
            f(at(1, 0), xh),
            f(at(1, 2), xl),
            f(at(1, 0), xl),
        ],
        [
            f(at(2, 2), x),
            f(at(2, 0), x),
            f(at(0, 2), x),
            f(at(0, 0), x),
        ],
        [[k.sx[1], k.sy, k.sz], k.q, [k.mxy[1], k.mxz[1], k.myz]],
    )
}

/// One (value, |∇|) cell's boundary sums.
#[derive(Clone, Copy, Debug, Default)]
struct Cell {
    g: f64,
    h: f64,
    count: u64,
    h_count: u64,
}

/// What one pass needs besides the voxels: the bins, as tables per integer key.
pub(super) struct JointPlan {
    /// The 2D histogram's gradient bins and its value bin per key; `None`: boundary sums only.
    two_d: Option<(Plan, CellKeys)>,
    /// The boundary statistics' value bins, and the bin per key.
    bins: usize,
    cell_lut: Vec<u32>,
    /// |∇| cells per unit of |∇f|.
    g_scale: f32,
}

impl JointPlan {
    /// The plan for voxels of type `T`: the boundary sums over `bins` (their value bins, as
    /// the 1D histogram's) with |∇| cells up to `max_squared.sqrt()`, and, when given, the 2D
    /// histogram over `two_d` = (value bins, gradient bins).
    pub(super) fn new<T: IntegerKey>(
        bins: &UniformBins,
        two_d: Option<(&UniformBins, &UniformBins)>,
        max_squared: f64,
    ) -> Self {
        let two_d = two_d.map(|(values, gradients)| {
            (
                Plan::new(values, gradients, max_squared),
                CellKeys::new(
                    value_lut(values, T::KEYS, T::key_value),
                    values.bins(),
                    gradients.bins(),
                ),
            )
        });
        let cell_lut = value_lut(bins, T::KEYS, T::key_value);
        Self {
            two_d,
            bins: bins.bins(),
            cell_lut,
            g_scale: cell_scale(max_squared.sqrt()) as f32,
        }
    }
}

impl JointPlan {
    /// [`JointPlan::new`] for voxels of `voxel_type` (an integer type: see [`eligible`]).
    pub(super) fn for_type(
        voxel_type: VoxelType,
        bins: &UniformBins,
        two_d: Option<(&UniformBins, &UniformBins)>,
        max_squared: f64,
    ) -> Self {
        match voxel_type {
            VoxelType::U8 => Self::new::<u8>(bins, two_d, max_squared),
            VoxelType::U16 => Self::new::<u16>(bins, two_d, max_squared),
            VoxelType::I16 => Self::new::<i16>(bins, two_d, max_squared),
            VoxelType::F32 => unreachable!("the joint pass takes integer volumes"),
        }
    }
}

/// One thread's counts and sums, and its row buffers.
pub(super) struct JointCounts {
    /// The 2D tables, when the plan has a 2D histogram.
    two_d: Option<Counter<WAYS>>,
    /// 2D counts merged in from other threads.
    merged_2d: Vec<u64>,
    /// [`CELL_WAYS`] copies of the (value, |∇|) cells, value bins fastest (see [`add_cells`]).
    cells: Vec<Cell>,
    s: Vec<f32>,
    g: Vec<f32>,
    h: Vec<f32>,
    codes: Vec<u32>,
    cell_of: Vec<u32>,
}

impl JointCounts {
    /// Empty counts for `plan`'s bins.
    pub(super) fn new(plan: &JointPlan) -> Self {
        Self {
            two_d: plan
                .two_d
                .as_ref()
                .map(|(_, keys)| Counter::new(keys.table_len())),
            merged_2d: Vec::new(),
            cells: vec![Cell::default(); CELL_WAYS * plan.bins * CELL_GRADIENT_BINS],
            s: Vec::new(),
            g: Vec::new(),
            h: Vec::new(),
            codes: Vec::new(),
            cell_of: Vec::new(),
        }
    }

    /// Both threads' counts.
    pub(super) fn merge(mut self, other: Self) -> Self {
        let other_2d = add_counts(
            other.two_d.map_or_else(Vec::new, Counter::finish),
            other.merged_2d,
        );
        self.merged_2d = add_counts(std::mem::take(&mut self.merged_2d), other_2d);
        for (a, b) in self.cells.iter_mut().zip(&other.cells) {
            a.g += b.g;
            a.h += b.h;
            a.count += b.count;
            a.h_count += b.h_count;
        }
        self
    }

    /// Counts every row of slice `z` of `volume`, whose voxel type `plan` was made for.
    pub(super) fn add_volume_slice(&mut self, plan: &JointPlan, volume: &Volume, z: usize) {
        let (dims, spacing) = (volume.dims(), volume.spacing());
        match volume.data() {
            VoxelData::U8(v) => self.add_slice(plan, v, dims, spacing, z),
            VoxelData::U16(v) => self.add_slice(plan, v, dims, spacing, z),
            VoxelData::I16(v) => self.add_slice(plan, v, dims, spacing, z),
            VoxelData::F32(_) => unreachable!("the joint pass takes integer volumes"),
        }
    }

    /// Counts every row of slice `z` of the voxel array `voxels` of `dims`.
    pub(super) fn add_slice<T: IntegerKey>(
        &mut self,
        plan: &JointPlan,
        voxels: &[T],
        dims: [usize; 3],
        spacing: [f64; 3],
        z: usize,
    ) {
        let [nx, ny, nz] = dims;
        let zeros = vec![<T as bytemuck::Zeroable>::zeroed(); nx];
        for buffer in [&mut self.s, &mut self.g, &mut self.h] {
            buffer.resize(nx, 0.0);
        }
        self.codes.resize(nx, 0);
        self.cell_of.resize(nx, 0);
        let row = |yy: usize, zz: usize| &voxels[nx * (yy + ny * zz)..][..nx];
        let zs = [z.saturating_sub(1), z, (z + 1).min(nz - 1)];
        for y in 0..ny {
            let ys = [y.saturating_sub(1), y, (y + 1).min(ny - 1)];
            let r: [&[T]; 9] = std::array::from_fn(|k| row(ys[k / 3], zs[k % 3]));
            let scales = RowScales::new(dims, spacing, y, z);
            derive_row(&r, &scales, &mut self.s, &mut self.g, &mut self.h);
            let centre = r[at(1, 1)];
            if let Some((two_d, _)) = &plan.two_d {
                let any_unsure = two_d.sure_bins_row(&self.s, &mut self.codes);
                if any_unsure {
                    // Near a bin edge (rare): the exact f64 bin, as the 2D histogram's.
                    let rows = row_neighbours(voxels, &zeros, dims, spacing, y, z);
                    settle_unsure(&mut self.codes, |x| {
                        let s = exact_squared_at(&rows, x, spacing[0]);
                        two_d.gradient_bin(s, two_d.guess(s)) as u32
                    });
                }
            }
            gradient_cells(&self.g, plan.g_scale, plan.bins as u32, &mut self.cell_of);
            if let (Some((_, keys)), Some(counter)) = (&plan.two_d, &mut self.two_d) {
                keys.count_row(counter.tables(centre.len()), &self.codes, centre);
            }
            // A loop of its own: folded into the 2D scatter above it made the pass a third
            // slower (the stores to both tables then wait on each other).
            for (cell, &v) in self.cell_of.iter_mut().zip(centre) {
                *cell += plan.cell_lut[v.key()];
            }
            add_cells(&mut self.cells, &self.cell_of, &self.g, &self.h);
        }
    }

    /// The 2D counts (empty without a 2D histogram in `plan`) and the boundary sums.
    pub(super) fn finish(self, plan: &JointPlan) -> (Vec<u64>, SumParts) {
        let bins = plan.bins;
        let mut two_d = add_counts(
            self.two_d.map_or_else(Vec::new, Counter::finish),
            self.merged_2d,
        );
        if let Some((p, keys)) = &plan.two_d {
            two_d = keys.unpack(two_d);
            if two_d.is_empty() {
                two_d = vec![0; p.value_bins * p.gradient_bins];
            }
        }
        let n = bins * CELL_GRADIENT_BINS;
        let ways: Vec<&[Cell]> = self.cells.chunks_exact(n).collect();
        let cells: Vec<Cell> = (0..n)
            .map(|i| {
                ways.iter().fold(Cell::default(), |sum, way| Cell {
                    g: sum.g + way[i].g,
                    h: sum.h + way[i].h,
                    count: sum.count + way[i].count,
                    h_count: sum.h_count + way[i].h_count,
                })
            })
            .collect();
        let cell = |v: usize, gb: usize| &cells[v + bins * gb];
        let per_bin = |part: fn(&Cell) -> f64| -> Vec<f64> {
            (0..bins)
                .map(|v| (0..CELL_GRADIENT_BINS).map(|gb| part(cell(v, gb))).sum())
                .collect()
        };
        let per_bin_count = |part: fn(&Cell) -> u64| -> Vec<u64> {
            (0..bins)
                .map(|v| (0..CELL_GRADIENT_BINS).map(|gb| part(cell(v, gb))).sum())
                .collect()
        };
        let parts = SumParts {
            bin_g: per_bin(|c| c.g),
            bin_h: per_bin(|c| c.h),
            bin_count: per_bin_count(|c| c.count),
            bin_h_count: per_bin_count(|c| c.h_count),
            cell_h: cells.iter().map(|c| c.h).collect(),
            cell_count: cells.iter().map(|c| c.count).collect(),
            cell_h_count: cells.iter().map(|c| c.h_count).collect(),
        };
        (two_d, parts)
    }
}

/// The first cell of each voxel's |∇| row: `bins · ⌊|∇f| · g_scale⌋`, |∇f| at or past the
/// largest in the top row. A loop of its own, so it vectorizes (AVX-512 and AVX2 versions
/// chosen at run time).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn gradient_cells(g: &[f32], g_scale: f32, bins: u32, out: &mut [u32]) {
    let top = (CELL_GRADIENT_BINS - 1) as f32;
    for (o, &g) in out.iter_mut().zip(g) {
        let q = (g * g_scale).min(top);
        // ⌊q⌋ for q in [0, 2²²) without a float-to-int conversion (which does not vectorize
        // on x86-64): adding 2²³ rounds q into the low mantissa bits, and one comparison
        // turns rounding into floor (as `two_d::sure_bins` does).
        let shifted = q + 8_388_608.0;
        let over = shifted - 8_388_608.0 > q;
        *o = bins * ((shifted.to_bits() & 0x007F_FFFF) - u32::from(over));
    }
}

/// Copies of the cell table a thread adds to (voxel x to copy x mod 2): two break the chain
/// of neighbours in one cell waiting on each other's stores as well as four did, in half the
/// memory (a streamed pass holds several threads' tables under its memory bound).
const CELL_WAYS: usize = 2;

/// Adds a row's voxels to their cells: voxel x to copy x mod [`CELL_WAYS`] of the cell table
/// (`ways` holds the copies one after the other), so that neighbours in one cell (a
/// material's voxels, most of a volume) do not each wait for the one before to be stored.
fn add_cells(ways: &mut [Cell], cell_of: &[u32], g: &[f32], h: &[f32]) {
    let (a, b) = ways.split_at_mut(ways.len() / CELL_WAYS);
    let pairs = cell_of
        .chunks_exact(2)
        .zip(g.chunks_exact(2))
        .zip(h.chunks_exact(2));
    for ((k, g), h) in pairs {
        add(a, k[0], g[0], h[0]);
        add(b, k[1], g[1], h[1]);
    }
    if let (Some(&k), Some(&g), Some(&h)) = (
        cell_of.chunks_exact(2).remainder().first(),
        g.chunks_exact(2).remainder().first(),
        h.chunks_exact(2).remainder().first(),
    ) {
        add(a, k, g, h);
    }
}

/// Adds a voxel (|∇f| `g`, f″ `h`) to `cell` of `table`.
#[inline]
fn add(table: &mut [Cell], cell: u32, g: f32, h: f32) {
    let c = &mut table[cell as usize];
    c.g += f64::from(g);
    c.h += f64::from(h);
    c.count += 1;
    c.h_count += u64::from(g > 0.0);
}

/// The joint pass over a whole in-memory volume: 2D counts (empty without one in `plan`) and
/// the boundary sums. Progress advances one unit per slice; cancellation is checked between
/// slabs.
pub(super) fn joint_pass(
    volume: &Volume,
    bins: &UniformBins,
    two_d: Option<(&UniformBins, &UniformBins)>,
    max_squared: f64,
    progress: &Progress,
) -> Result<(Vec<u64>, SumParts), Cancelled> {
    let plan = JointPlan::for_type(volume.voxel_type(), bins, two_d, max_squared);
    let dims = volume.dims();
    let nz = dims[2];
    let slab = slab_slices(dims);
    let items = nz.div_ceil(slab);
    // A few items per task: each task's tables (about 2 MB at 256 bins) are zeroed and added up
    // once, not once per slab.
    let per_task = (items / (4 * rayon::current_num_threads())).max(1);
    let counts = (0..items)
        .into_par_iter()
        .with_min_len(per_task)
        .try_fold(
            || JointCounts::new(&plan),
            |mut counts, item| {
                progress.check()?;
                let z_range = item * slab..((item + 1) * slab).min(nz);
                let slices = z_range.len() as u64;
                for z in z_range {
                    counts.add_volume_slice(&plan, volume, z);
                }
                progress.advance(slices);
                Ok(counts)
            },
        )
        .try_reduce(|| JointCounts::new(&plan), |a, b| Ok(a.merge(b)))?;
    Ok(counts.finish(&plan))
}

#[cfg(test)]
mod tests {
    use super::*;
    // The f64 voxel-by-voxel reference of the f64 rows.
    use crate::histogram::derivatives::tests::derivatives;

    /// Every voxel of integer volumes with flat axes and non-uniform spacing: |∇f| and f″
    /// within f32's rounding of the f64 reference (relative to the row's largest terms: f″ is
    /// a difference of products), and s is the 2D kernel's, bit for bit.
    #[test]
    fn the_f32_rows_follow_the_f64_reference() {
        for dims in [
            [13, 11, 9],
            [7, 1, 5],
            [1, 6, 4],
            [9, 8, 1],
            [2, 2, 2],
            [3, 3, 3],
        ] {
            let n = dims.iter().product::<usize>();
            let data: Vec<u16> = (0..n)
                .map(|i| (((i * 7919) % 101) * 37 + (i % 13) * 500) as u16)
                .collect();
            let volume = Volume::new("t", dims, [0.7, 1.0, 2.5], VoxelData::U16(data)).unwrap();
            let VoxelData::U16(voxels) = volume.data() else {
                unreachable!()
            };
            let [nx, ny, nz] = dims;
            let (mut s, mut g, mut h) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; nx]);
            let mut approx = vec![0.0f32; nx];
            let zeros = vec![0u16; nx];
            let x_scales = crate::gradient::f32_x_scales(volume.spacing());
            for z in 0..nz {
                let zs = [z.saturating_sub(1), z, (z + 1).min(nz - 1)];
                for y in 0..ny {
                    let ys = [y.saturating_sub(1), y, (y + 1).min(ny - 1)];
                    let r: [&[u16]; 9] =
                        std::array::from_fn(|k| &voxels[nx * (ys[k / 3] + ny * zs[k % 3])..][..nx]);
                    let k = RowScales::new(dims, volume.spacing(), y, z);
                    derive_row(&r, &k, &mut s, &mut g, &mut h);
                    let rows = row_neighbours(voxels, &zeros, dims, volume.spacing(), y, z);
                    crate::gradient::approx_squared_row(&rows, x_scales, &mut approx);
                    for x in 0..nx {
                        assert_eq!(s[x].to_bits(), approx[x].to_bits(), "{dims:?} s at {x}");
                        let (rg, rh) = derivatives(&volume, [x, y, z], volume.spacing());
                        let rh = rh.unwrap_or(0.0);
                        let tol = 2e-6 * rg.max(1.0);
                        assert!(
                            (f64::from(g[x]) - rg).abs() <= tol,
                            "{dims:?} {x} {y} {z}: |∇f| {} {rg}",
                            g[x]
                        );
                        // f″'s terms are up to |H| ≤ 4·65535/h² each.
                        let tol_h = 1e-5 * (4.0 * 65_535.0 / 0.49);
                        assert!(
                            (f64::from(h[x]) - rh).abs() <= tol_h,
                            "{dims:?} {x} {y} {z}: f″ {} {rh}",
                            h[x]
                        );
                    }
                }
            }
        }
    }

    #[test]
    #[expect(
        clippy::float_cmp,
        reason = "sums of quarters and integers are exact in any order"
    )]
    fn cells_sum_what_their_voxels_sum_whatever_the_copy() {
        let cell_of = [0, 0, 2, 2, 2, 0, 1];
        let g = [0.5, 0.0, 1.0, 2.0, 0.25, 3.0, 4.0];
        let h = [1.0, 0.0, -1.0, 2.0, 5.0, 7.0, -3.0];
        let mut ways = vec![Cell::default(); CELL_WAYS * 3];
        add_cells(&mut ways, &cell_of, &g, &h);
        for cell in 0..3 {
            let of = |k: usize| cell_of[k] as usize == cell;
            let sum: Cell = ways.chunks_exact(3).fold(Cell::default(), |s, w| Cell {
                g: s.g + w[cell].g,
                h: s.h + w[cell].h,
                count: s.count + w[cell].count,
                h_count: s.h_count + w[cell].h_count,
            });
            let voxels: Vec<usize> = (0..7).filter(|&k| of(k)).collect();
            assert_eq!(sum.count, voxels.len() as u64);
            assert_eq!(
                sum.h_count,
                voxels.iter().filter(|&&k| g[k] > 0.0).count() as u64
            );
            assert_eq!(sum.g, voxels.iter().map(|&k| f64::from(g[k])).sum::<f64>());
            assert_eq!(sum.h, voxels.iter().map(|&k| f64::from(h[k])).sum::<f64>());
        }
    }
}
