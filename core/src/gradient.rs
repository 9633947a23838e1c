//! Gradients by central differences in physical units, with `numpy.gradient` semantics.
//!
//! Along each axis, with spacing h and voxel values f:
//! interior `(f[i+1] − f[i−1]) / (2h)`, borders `(f[1] − f[0]) / h` and
//! `(f[n−1] − f[n−2]) / h` (numpy's `edge_order=1`), and 0 along an axis of length 1 (where
//! numpy refuses). Everything is computed in f64, as numpy does for integer input (f32 voxels
//! are widened to f64 first, i.e. numpy on `volume.astype(float64)`). The magnitude is
//! `sqrt((gx² + gy²) + gz²)`, summed in that order like `np.sqrt(gx**2 + gy**2 + gz**2)`.
//!
//! **Exactness.** Results are bit-identical to that numpy expression for every spacing: when
//! a spacing is a power of two, dividing by `h` or `2h` is done as a multiplication by the
//! (exact) reciprocal, which rounds identically; other spacings use a true division (slower).
//!
//! A gradient that touches a non-finite voxel is non-finite; histograms skip it. Whole-volume
//! work streams rows and slices: no full float gradient volume exists unless
//! [`magnitude_volume`] is asked for one.

use rayon::prelude::*;

use crate::voxel::Voxel;
use crate::{Cancelled, Progress, Volume, VoxelData, with_voxels};

/// How one axis of a difference is formed at index `i`: `(f[hi] − f[lo]) / divisor`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stencil {
    /// Index of the subtracted-from neighbour.
    pub hi: usize,
    /// Index of the subtracted neighbour.
    pub lo: usize,
    /// `2h` in the interior, `h` at a border (h for a length-1 axis, where `hi == lo`).
    pub divisor: f64,
}

/// The stencil at index `i` of an axis of `n` voxels with spacing `h`.
pub fn stencil(i: usize, n: usize, h: f64) -> Stencil {
    debug_assert!(i < n, "index {i} outside an axis of {n}");
    if n == 1 {
        Stencil {
            hi: 0,
            lo: 0,
            divisor: h,
        }
    } else if i == 0 {
        Stencil {
            hi: 1,
            lo: 0,
            divisor: h,
        }
    } else if i == n - 1 {
        Stencil {
            hi: n - 1,
            lo: n - 2,
            divisor: h,
        }
    } else {
        Stencil {
            hi: i + 1,
            lo: i - 1,
            divisor: 2.0 * h,
        }
    }
}

/// The gradient (∂/∂x, ∂/∂y, ∂/∂z) at voxel (x, y, z), in value units per physical unit.
pub fn gradient_at(volume: &Volume, x: usize, y: usize, z: usize) -> [f64; 3] {
    let [nx, ny, nz] = volume.dims();
    let [sx, sy, sz] = volume.spacing();
    let sx_ = stencil(x, nx, sx);
    let sy_ = stencil(y, ny, sy);
    let sz_ = stencil(z, nz, sz);
    // Along a length-1 axis (hi == lo) the derivative is 0, even at a non-finite voxel.
    let diff = |s: Stencil, hi: f64, lo: f64| {
        if s.hi == s.lo {
            0.0
        } else {
            (hi - lo) / s.divisor
        }
    };
    [
        diff(sx_, volume.value(sx_.hi, y, z), volume.value(sx_.lo, y, z)),
        diff(sy_, volume.value(x, sy_.hi, z), volume.value(x, sy_.lo, z)),
        diff(sz_, volume.value(x, y, sz_.hi), volume.value(x, y, sz_.lo)),
    ]
}

/// `sqrt((gx² + gy²) + gz²)`, in numpy's order of operations.
pub fn magnitude(gradient: [f64; 3]) -> f64 {
    let [gx, gy, gz] = gradient;
    (gx * gx + gy * gy + gz * gz).sqrt()
}

/// Division by a spacing-derived divisor, as the row kernels do it.
///
/// Two strategies give numpy's exact result: multiplying by the reciprocal when the divisor
/// is a power of two (then `d · (1/h) == d / h` bit for bit), dividing otherwise.
pub(crate) trait Divide: Copy + Send + Sync {
    /// `d / divisor`, rounded exactly as the true division.
    fn apply(self, d: f64) -> f64;
}

/// Multiplies by an exact power-of-two reciprocal.
#[derive(Clone, Copy)]
pub(crate) struct ByReciprocal(f64);

/// Divides.
#[derive(Clone, Copy)]
pub(crate) struct ByDivision(f64);

impl Divide for ByReciprocal {
    #[inline]
    fn apply(self, d: f64) -> f64 {
        d * self.0
    }
}

impl Divide for ByDivision {
    #[inline]
    fn apply(self, d: f64) -> f64 {
        d / self.0
    }
}

/// Whether `1/h`, `1/(2h)` are exact normal powers of two, so multiplying by them equals
/// dividing by `h`, `2h`.
pub(crate) fn is_power_of_two(h: f64) -> bool {
    const MANTISSA: u64 = (1 << 52) - 1;
    // Normal, with a bare mantissa, and far enough from the exponent range's ends that
    // 1/h, 2h and 1/(2h) are normal too.
    h.is_normal() && h.to_bits() & MANTISSA == 0 && (1e-300..=1e300).contains(&h)
}

/// The rows of voxels the gradient of row (y, z) needs: the row itself and its y and z
/// stencil neighbours, each `nx` long.
pub(crate) struct RowNeighbours<'a, T> {
    pub centre: &'a [T],
    pub y_hi: &'a [T],
    pub y_lo: &'a [T],
    pub z_hi: &'a [T],
    pub z_lo: &'a [T],
    /// Divisor for the y difference (h or 2h).
    pub y_divisor: f64,
    /// Divisor for the z difference (h or 2h).
    pub z_divisor: f64,
}

/// Gathers the neighbour rows of row (y, z) from the whole voxel array. Along an axis of
/// length 1 both neighbours are `zeros` (an `nx`-long zero row), so that difference is
/// exactly 0 even at a non-finite voxel, as [`gradient_at`] has it.
pub(crate) fn row_neighbours<'a, T>(
    voxels: &'a [T],
    zeros: &'a [T],
    dims: [usize; 3],
    spacing: [f64; 3],
    y: usize,
    z: usize,
) -> RowNeighbours<'a, T> {
    let [nx, ny, nz] = dims;
    let row = |yy: usize, zz: usize| {
        let start = nx * (yy + ny * zz);
        &voxels[start..start + nx]
    };
    let sy = stencil(y, ny, spacing[1]);
    let sz = stencil(z, nz, spacing[2]);
    let (y_hi, y_lo) = if ny == 1 {
        (zeros, zeros)
    } else {
        (row(sy.hi, z), row(sy.lo, z))
    };
    let (z_hi, z_lo) = if nz == 1 {
        (zeros, zeros)
    } else {
        (row(y, sz.hi), row(y, sz.lo))
    };
    RowNeighbours {
        centre: row(y, z),
        y_hi,
        y_lo,
        z_hi,
        z_lo,
        y_divisor: sy.divisor,
        z_divisor: sz.divisor,
    }
}

/// Squared gradient magnitudes `(gx² + gy²) + gz²` of one row into `out` (`nx` long).
///
/// `x` holds the x-axis divisors. Monomorphized per voxel type and division strategy so the
/// interior loop autovectorizes.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
pub(crate) fn squared_magnitude_row<T: Voxel, D: Divide>(
    rows: &RowNeighbours<'_, T>,
    x: [D; 2],
    y: D,
    z: D,
    out: &mut [f64],
) {
    let [x_border, x_interior] = x;
    // A length-1 x axis has gx = 0 exactly, even at a non-finite voxel.
    squared_row(
        rows,
        out,
        T::to_f64,
        [x_border, x_interior, y, z],
        D::apply,
        Some(0.0),
    );
}

/// The body of both row kernels: squared magnitudes `(gx² + gy²) + gz²` of one row into `out`
/// (`nx` long) in the float type `F` of `value`, each axis's difference `hi − lo` scaled by
/// `scale(s, hi − lo)` with `s` from `scales` (x at the borders, x inside, y, z). `flat_x`,
/// when given, is gx along a length-1 x axis instead of the scaled difference of a voxel with
/// itself.
#[expect(
    clippy::inline_always,
    reason = "the body must inline into each multiversioned kernel to get its target features; \
              as a call it would run at the baseline ISA"
)]
#[inline(always)]
fn squared_row<T: Copy, F, S: Copy>(
    rows: &RowNeighbours<'_, T>,
    out: &mut [F],
    value: impl Fn(T) -> F,
    scales: [S; 4],
    scale: impl Fn(S, F) -> F,
    flat_x: Option<F>,
) where
    F: Copy + std::ops::Add<Output = F> + std::ops::Sub<Output = F> + std::ops::Mul<Output = F>,
{
    let nx = out.len();
    let [x_border, x_interior, y, z] = scales;
    let f = value;
    let (c, yh, yl, zh, zl) = (
        &rows.centre[..nx],
        &rows.y_hi[..nx],
        &rows.y_lo[..nx],
        &rows.z_hi[..nx],
        &rows.z_lo[..nx],
    );
    let edge = |i: usize, hi: usize, lo: usize| {
        let gx = match flat_x {
            Some(flat) if hi == lo => flat,
            _ => scale(x_border, f(c[hi]) - f(c[lo])),
        };
        let gy = scale(y, f(yh[i]) - f(yl[i]));
        let gz = scale(z, f(zh[i]) - f(zl[i]));
        gx * gx + gy * gy + gz * gz
    };
    if nx == 1 {
        out[0] = edge(0, 0, 0);
        return;
    }
    out[0] = edge(0, 1, 0);
    out[nx - 1] = edge(nx - 1, nx - 1, nx - 2);
    if nx < 3 {
        return;
    }
    // Interior: every slice trimmed to the same length m so the bounds checks vanish and
    // LLVM vectorizes the loop.
    let m = nx - 2;
    let (c_hi, c_lo) = (&c[2..2 + m], &c[..m]);
    let (yh, yl, zh, zl) = (&yh[1..=m], &yl[1..=m], &zh[1..=m], &zl[1..=m]);
    let out = &mut out[1..=m];
    for i in 0..m {
        let gx = scale(x_interior, f(c_hi[i]) - f(c_lo[i]));
        let gy = scale(y, f(yh[i]) - f(yl[i]));
        let gz = scale(z, f(zh[i]) - f(zl[i]));
        out[i] = gx * gx + gy * gy + gz * gz;
    }
}

/// Calls `visit(y, z, squared_magnitudes)` for every row of slices `z_range`, in order, with
/// the division strategy chosen from the spacing (see the module docs).
pub(crate) fn for_each_squared_row<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    spacing: [f64; 3],
    z_range: std::ops::Range<usize>,
    mut visit: impl FnMut(usize, usize, &[T], &[f64]),
) {
    let [nx, ny, _] = dims;
    let mut out = vec![0.0; nx];
    let zeros = vec![<T as bytemuck::Zeroable>::zeroed(); nx];
    if spacing.iter().all(|&h| is_power_of_two(h)) {
        let x = [
            ByReciprocal(1.0 / spacing[0]),
            ByReciprocal(0.5 / spacing[0]),
        ];
        for z in z_range {
            for y in 0..ny {
                let rows = row_neighbours(voxels, &zeros, dims, spacing, y, z);
                let (yk, zk) = (
                    ByReciprocal(1.0 / rows.y_divisor),
                    ByReciprocal(1.0 / rows.z_divisor),
                );
                squared_magnitude_row(&rows, x, yk, zk, &mut out);
                visit(y, z, rows.centre, &out);
            }
        }
    } else {
        let x = [ByDivision(spacing[0]), ByDivision(2.0 * spacing[0])];
        for z in z_range {
            for y in 0..ny {
                let rows = row_neighbours(voxels, &zeros, dims, spacing, y, z);
                let (yk, zk) = (ByDivision(rows.y_divisor), ByDivision(rows.z_divisor));
                squared_magnitude_row(&rows, x, yk, zk, &mut out);
                visit(y, z, rows.centre, &out);
            }
        }
    }
}

/// Whether the f32 fast kernels are safe for an integer volume with this value range and
/// spacing: every nonzero squared term stays far inside f32's normal range, so the f32
/// squared magnitude is within 8 ulps (relative) of the exact one. Callers then correct the
/// rare results the error could affect (see `histogram::two_d` and [`max_gradient_magnitude`]).
pub(crate) fn f32_fast_path_ok(range: [f64; 2], spacing: [f64; 3]) -> bool {
    let largest_difference = range[1] - range[0];
    let largest_scale = spacing.iter().map(|h| 1.0 / h).fold(0.0, f64::max);
    let smallest_scale = spacing
        .iter()
        .map(|h| 0.5 / h)
        .fold(f64::INFINITY, f64::min);
    largest_difference < f64::from(1u32 << 24)
        && 3.0 * (largest_difference * largest_scale).powi(2) < 1e30
        && smallest_scale.powi(2) > 1e-30
}

/// The x-axis scales of the f32 kernel: `[1/h, 1/(2h)]`.
pub(crate) fn f32_x_scales(spacing: [f64; 3]) -> [f32; 2] {
    [(1.0 / spacing[0]) as f32, (0.5 / spacing[0]) as f32]
}

/// Approximate squared magnitudes of one row in f32 (relative error ≤ 8 ulps under
/// [`f32_fast_path_ok`]): four to sixteen voxels per instruction where f64 does two to eight.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
pub(crate) fn approx_squared_row<T: Voxel>(
    rows: &RowNeighbours<'_, T>,
    x_scales: [f32; 2],
    out: &mut [f32],
) {
    let [x_border, x_interior] = x_scales;
    let y = (1.0 / rows.y_divisor) as f32;
    let z = (1.0 / rows.z_divisor) as f32;
    squared_row(
        rows,
        out,
        T::to_f32,
        [x_border, x_interior, y, z],
        |s, d| d * s,
        None,
    );
}

/// The exact squared magnitude of voxel `x` of a row (numpy's formula with true divisions,
/// which equal the kernels' reciprocal multiplications for power-of-two spacings).
pub(crate) fn exact_squared_at<T: Voxel>(rows: &RowNeighbours<'_, T>, x: usize, hx: f64) -> f64 {
    let c = rows.centre;
    let sx = stencil(x, c.len(), hx);
    let gx = if sx.hi == sx.lo {
        0.0
    } else {
        (c[sx.hi].to_f64() - c[sx.lo].to_f64()) / sx.divisor
    };
    let gy = (rows.y_hi[x].to_f64() - rows.y_lo[x].to_f64()) / rows.y_divisor;
    let gz = (rows.z_hi[x].to_f64() - rows.z_lo[x].to_f64()) / rows.z_divisor;
    gx * gx + gy * gy + gz * gz
}

/// Calls `visit(rows, approx)` for every row of slices `z_range` with the f32 squared
/// magnitudes of [`approx_squared_row`].
pub(crate) fn for_each_approx_row<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    spacing: [f64; 3],
    z_range: std::ops::Range<usize>,
    mut visit: impl FnMut(&RowNeighbours<'_, T>, &[f32]),
) {
    let [nx, ny, _] = dims;
    let mut out = vec![0.0f32; nx];
    let zeros = vec![<T as bytemuck::Zeroable>::zeroed(); nx];
    let x_scales = f32_x_scales(spacing);
    for z in z_range {
        for y in 0..ny {
            let rows = row_neighbours(voxels, &zeros, dims, spacing, y, z);
            approx_squared_row(&rows, x_scales, &mut out);
            visit(&rows, &out);
        }
    }
}

/// Largest of a row of non-negative f32 values, in a shape that vectorizes.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
pub(crate) fn row_max(values: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 16];
    let mut chunks = values.chunks_exact(16);
    for chunk in &mut chunks {
        for (lane, &v) in lanes.iter_mut().zip(chunk) {
            *lane = if v > *lane { v } else { *lane };
        }
    }
    let tail = chunks.remainder().iter().copied().fold(0.0, f32::max);
    lanes.iter().copied().fold(tail, f32::max)
}

/// Exact largest squared magnitude of an integer volume via the f32 kernel: the f32 maximum
/// of every row first, then [`exact_max_near`].
fn max_squared_integer_fast<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    spacing: [f64; 3],
    progress: &Progress,
) -> Result<f64, Cancelled> {
    let [_, ny, nz] = dims;
    let slab = slab_slices(dims);
    let mut row_maxima = vec![0.0f32; ny * nz];
    row_maxima
        .par_chunks_mut(slab * ny)
        .enumerate()
        .try_for_each(|(item, maxima)| {
            progress.check()?;
            let z_range = item * slab..((item + 1) * slab).min(nz);
            let slices = z_range.len() as u64;
            let mut next = maxima.iter_mut();
            for_each_approx_row(voxels, dims, spacing, z_range, |_, approx| {
                if let Some(m) = next.next() {
                    *m = row_max(approx);
                }
            });
            progress.advance(slices);
            Ok(())
        })?;
    Ok(exact_max_near(voxels, dims, spacing, &row_maxima, 0))
}

/// The exact largest squared magnitude of rows whose f32 maxima ([`row_max`] of
/// [`approx_squared_row`]) are `row_maxima`, row k being (y, z) = (k mod ny, `first_z` + k div
/// ny): f64 over the few rows whose f32 maximum comes within 2⁻¹⁸ of the largest (no other row
/// can hold the exact maximum: the f32 error is below 2⁻²⁰). Requires [`f32_fast_path_ok`].
pub(crate) fn exact_max_near<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    spacing: [f64; 3],
    row_maxima: &[f32],
    first_z: usize,
) -> f64 {
    let ny = dims[1];
    let largest = row_maxima.iter().copied().fold(0.0f32, f32::max);
    if largest == 0.0 {
        // Every nonzero term is ≥ 10⁻³⁰ in f32: all gradients are exactly 0.
        return 0.0;
    }
    let cut = largest * (1.0 - 1.0 / 262_144.0);
    let mut out = vec![0.0; dims[0]];
    let zeros = vec![<T as bytemuck::Zeroable>::zeroed(); dims[0]];
    let mut best = 0.0f64;
    for (row, _) in row_maxima.iter().enumerate().filter(|&(_, &m)| m >= cut) {
        let (y, z) = (row % ny, first_z + row / ny);
        let rows = row_neighbours(voxels, &zeros, dims, spacing, y, z);
        for (x, o) in out.iter_mut().enumerate() {
            *o = exact_squared_at(&rows, x, spacing[0]);
        }
        best = out.iter().copied().fold(best, f64::max);
    }
    best
}

/// Slices per parallel work item in whole-volume passes: enough work to amortize a task,
/// few enough items to balance two to a few dozen threads.
pub(crate) fn slab_slices(dims: [usize; 3]) -> usize {
    let slice = (dims[0] * dims[1]).max(1);
    // About 256 Ki voxels per slab.
    (262_144 / slice).clamp(1, dims[2].max(1))
}

/// Gradient magnitudes of slice `z` into `out` (`nx · ny` long, x fastest), in f64.
///
/// The streaming building block: a caller can walk the slices (in parallel if it likes)
/// without ever holding a whole gradient volume.
pub fn magnitude_slice(volume: &Volume, z: usize, out: &mut [f64]) {
    let [nx, ny, _] = volume.dims();
    assert_eq!(out.len(), nx * ny, "out must hold one slice");
    with_voxels!(volume.data(), v => {
        for_each_squared_row(v, volume.dims(), volume.spacing(), z..z + 1, |y, _, _, s| {
            for (o, &s) in out[y * nx..(y + 1) * nx].iter_mut().zip(s) {
                *o = s.sqrt();
            }
        });
    });
}

/// The largest gradient magnitude over the voxels that histograms count: those whose value
/// and gradient are both finite (0 when there are none).
///
/// Reports one progress unit per slice and stops between slabs once cancelled.
pub fn max_gradient_magnitude(volume: &Volume, progress: &Progress) -> Result<f64, Cancelled> {
    progress.set_total(volume.dims()[2] as u64);
    Ok(max_squared_in(volume, progress)?.sqrt())
}

/// The largest finite squared gradient magnitude over voxels with a finite value (see
/// [`max_gradient_magnitude`]; sqrt is monotonic, so its root is the largest magnitude).
/// Advances `progress` by one unit per slice without setting its total.
pub(crate) fn max_squared_in(volume: &Volume, progress: &Progress) -> Result<f64, Cancelled> {
    let (dims, spacing) = (volume.dims(), volume.spacing());
    let fast = f32_fast_path_ok(volume.range(), spacing);
    match volume.data() {
        VoxelData::U8(v) if fast => max_squared_integer_fast(v, dims, spacing, progress),
        VoxelData::U16(v) if fast => max_squared_integer_fast(v, dims, spacing, progress),
        VoxelData::I16(v) if fast => max_squared_integer_fast(v, dims, spacing, progress),
        data => with_voxels!(data, v => max_squared_typed(v, dims, spacing, progress)),
    }
}

fn max_squared_typed<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    spacing: [f64; 3],
    progress: &Progress,
) -> Result<f64, Cancelled> {
    let nz = dims[2];
    let slab = slab_slices(dims);
    let integer = T::TYPE != crate::VoxelType::F32;
    (0..nz.div_ceil(slab))
        .into_par_iter()
        .try_fold(
            || 0.0f64,
            |best, item| {
                progress.check()?;
                let z_range = item * slab..((item + 1) * slab).min(nz);
                let slices = z_range.len() as u64;
                let mut best = best;
                for_each_squared_row(voxels, dims, spacing, z_range, |_, _, values, squared| {
                    if integer {
                        // Integer volumes have no non-finite values: a plain max vectorizes.
                        best = squared.iter().copied().fold(best, f64::max);
                    } else {
                        for (&v, &s) in values.iter().zip(squared) {
                            // `s < ∞` is false for NaN too.
                            if v.is_finite() && s < f64::INFINITY && s > best {
                                best = s;
                            }
                        }
                    }
                });
                progress.advance(slices);
                Ok(best)
            },
        )
        .try_reduce(|| 0.0, |a, b| Ok(a.max(b)))
}

/// The whole gradient-magnitude volume as f32 (x fastest), for callers that ask for one
/// (e.g. to upload as a texture). Non-finite gradients stay non-finite.
pub fn magnitude_volume(volume: &Volume, progress: &Progress) -> Result<Vec<f32>, Cancelled> {
    let [nx, ny, nz] = volume.dims();
    progress.set_total(nz as u64);
    let mut out = vec![0.0f32; nx * ny * nz];
    with_voxels!(volume.data(), v => {
        out.par_chunks_mut(nx * ny).enumerate().try_for_each(|(z, slice)| {
            progress.check()?;
            for_each_squared_row(v, volume.dims(), volume.spacing(), z..z + 1, |y, _, _, s| {
                for (o, &s) in slice[y * nx..(y + 1) * nx].iter_mut().zip(s) {
                    *o = s.sqrt() as f32;
                }
            });
            progress.advance(1);
            Ok(())
        })
    })?;
    Ok(out)
}

#[cfg(test)]
#[expect(clippy::float_cmp, reason = "exact results are the point")]
mod tests {
    use super::*;
    use crate::VoxelData;

    #[test]
    fn numpy_stencils() {
        let data = VoxelData::U8(vec![0, 1, 4, 9, 16]);
        let v = Volume::new("t", [5, 1, 1], [0.5, 1.0, 1.0], data).unwrap();
        // np.gradient([0, 1, 4, 9, 16], 0.5) == [2, 4, 8, 12, 14]
        let gx: Vec<f64> = (0..5).map(|x| gradient_at(&v, x, 0, 0)[0]).collect();
        assert_eq!(gx, [2.0, 4.0, 8.0, 12.0, 14.0]);
        assert_eq!(gradient_at(&v, 2, 0, 0)[1..], [0.0, 0.0]);
        let mut slice = [0.0; 5];
        magnitude_slice(&v, 0, &mut slice);
        assert_eq!(slice, [2.0, 4.0, 8.0, 12.0, 14.0]);
        let max = max_gradient_magnitude(&v, &Progress::new()).unwrap();
        assert_eq!(max, 14.0);
    }

    #[test]
    fn power_of_two_detection() {
        assert!(is_power_of_two(1.0) && is_power_of_two(0.25) && is_power_of_two(2.0));
        assert!(!is_power_of_two(1.5) && !is_power_of_two(0.3) && !is_power_of_two(0.0));
        assert!(!is_power_of_two(f64::INFINITY) && !is_power_of_two(f64::MIN_POSITIVE / 4.0));
    }
}
