//! 2D histograms over the other vertical axes a 2D TF can take (Engel & Ertl, EG 2002 STAR,
//! §6): value × f″ along ∇f (Kindlmann & Durkin's second derivative, from the same central
//! differences as the boundary statistics), and one channel's value × another's (the joint
//! histogram of a two-field TF, as ParaView's 2D TF over two arrays).

use rayon::prelude::*;

use super::derivatives::{Scratch, plane_derivatives};
use super::edges::UniformBins;
use super::two_d::{Histogram2d, check_bins};
use crate::voxel::Voxel;
use crate::{Cancelled, Progress, Volume, with_voxels};

/// The fraction of |f″| values the f″ axis spans: the rest (noise spikes, the rims of
/// saturated regions) would squeeze every boundary into the middle rows.
pub const SECOND_DERIVATIVE_QUANTILE: f64 = 0.995;

/// Planes the f″ range is estimated from, at most: evenly spaced, enough for a quantile.
const RANGE_PLANES: usize = 24;

/// The f″ axis of `volume`: `[−m, m]` with m the [`SECOND_DERIVATIVE_QUANTILE`] of |f″| over
/// up to 24 evenly spaced planes (f″ counts as 0 where the gradient vanishes), or `[−1, 1]` where
/// that is 0 (a volume without curvature). World units: data units per world unit².
pub fn second_derivative_range(volume: &Volume) -> [f64; 2] {
    let nz = volume.dims()[2];
    let planes: Vec<usize> = if nz <= RANGE_PLANES {
        (0..nz).collect()
    } else {
        (0..RANGE_PLANES)
            .map(|k| (k * (nz - 1)) / (RANGE_PLANES - 1))
            .collect()
    };
    let mut magnitudes: Vec<f64> = planes
        .par_iter()
        .map_init(Scratch::default, |scratch, &z| {
            let mut out = Vec::new();
            plane_derivatives(volume, z, scratch, |_, _, f, _, h| {
                if f.is_finite() {
                    let h = h.unwrap_or(0.0);
                    if h.is_finite() {
                        out.push(h.abs());
                    }
                }
            });
            out
        })
        .flatten()
        .collect();
    if magnitudes.is_empty() {
        return [-1.0, 1.0];
    }
    let k = ((magnitudes.len() - 1) as f64 * SECOND_DERIVATIVE_QUANTILE).round() as usize;
    let (_, m, _) = magnitudes.select_nth_unstable_by(k, f64::total_cmp);
    let m = *m;
    if m > 0.0 { [-m, m] } else { [-1.0, 1.0] }
}

/// The 2D histogram of (value, f″ along ∇f) over [`Volume::range`] × `f_range` (normally
/// [`second_derivative_range`]): voxels whose value is finite, f″ counted as 0 where the gradient
/// vanishes, those whose f″ lies outside `f_range` left out. Bins as numpy's (edges included).
/// Only every `plane_stride`-th plane is counted (z = 0, stride, 2·stride, …; 1 counts all): an
/// editor's background of a large volume needs its shape, not every voxel. Progress counts one
/// unit per counted plane; cancellation is checked between planes.
///
/// # Panics
/// When a bin count is 0 or above [`super::MAX_BINS`], or their product above
/// [`super::MAX_CELLS`].
pub fn histogram_2d_second_derivative(
    volume: &Volume,
    f_range: [f64; 2],
    value_bins: usize,
    f_bins: usize,
    plane_stride: usize,
    progress: &Progress,
) -> Result<Histogram2d, Cancelled> {
    check_bins(value_bins, f_bins);
    let planes: Vec<usize> = (0..volume.dims()[2]).step_by(plane_stride.max(1)).collect();
    progress.set_total(planes.len() as u64);
    let values = UniformBins::new(volume.range(), value_bins);
    let rows = UniformBins::new(f_range, f_bins);
    let [lo, hi] = rows.range();
    let counts = planes
        .into_par_iter()
        .try_fold(
            || (vec![0_u64; value_bins * f_bins], Scratch::default()),
            |(mut counts, mut scratch), z| {
                progress.check()?;
                plane_derivatives(volume, z, &mut scratch, |_, _, f, _, h| {
                    let h = h.unwrap_or(0.0);
                    if f.is_finite() && h >= lo && h <= hi {
                        counts[rows.bin_fast(h) * value_bins + values.bin_fast(f)] += 1;
                    }
                });
                progress.advance(1);
                Ok((counts, scratch))
            },
        )
        .map(|r| r.map(|(counts, _)| counts))
        .try_reduce(
            || vec![0_u64; value_bins * f_bins],
            |mut a, b| {
                a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                Ok(a)
            },
        )?;
    Ok(Histogram2d {
        value_range: values.range(),
        gradient_range: rows.range(),
        value_bins,
        gradient_bins: f_bins,
        counts,
    })
}

/// Voxels per parallel task of the joint histogram.
const JOINT_CHUNK: usize = 1 << 16;

/// The joint histogram of two channels of one grid: `x`'s value (the histogram's value axis,
/// over `x`'s range) × `y`'s value (its vertical axis, over `y`'s range), voxels where both are
/// finite. Bins as numpy's `histogram2d`. Progress counts one unit per chunk of voxels.
///
/// # Panics
/// When the two volumes differ in voxel count, or a bin count is out of bounds (as
/// [`histogram_2d_second_derivative`]).
pub fn histogram_2d_channels(
    x: &Volume,
    y: &Volume,
    x_bins: usize,
    y_bins: usize,
    progress: &Progress,
) -> Result<Histogram2d, Cancelled> {
    check_bins(x_bins, y_bins);
    assert_eq!(
        x.voxel_count(),
        y.voxel_count(),
        "the two channels of a joint histogram share one grid"
    );
    let columns = UniformBins::new(x.range(), x_bins);
    let rows = UniformBins::new(y.range(), y_bins);
    let chunks = x.voxel_count().div_ceil(JOINT_CHUNK);
    progress.set_total(chunks as u64);
    let counts = with_voxels!(x.data(), xs => {
        with_voxels!(y.data(), ys => {
            joint_counts(xs, ys, &columns, &rows, progress)
        })
    })?;
    Ok(Histogram2d {
        value_range: columns.range(),
        gradient_range: rows.range(),
        value_bins: x_bins,
        gradient_bins: y_bins,
        counts,
    })
}

fn joint_counts<A: Voxel, B: Voxel>(
    xs: &[A],
    ys: &[B],
    columns: &UniformBins,
    rows: &UniformBins,
    progress: &Progress,
) -> Result<Vec<u64>, Cancelled> {
    let width = columns.bins();
    let cells = width * rows.bins();
    xs.par_chunks(JOINT_CHUNK)
        .zip(ys.par_chunks(JOINT_CHUNK))
        .try_fold(
            || vec![0_u64; cells],
            |mut counts, (a, b)| {
                progress.check()?;
                for (&va, &vb) in a.iter().zip(b) {
                    let (va, vb) = (va.to_f64(), vb.to_f64());
                    // Finite values lie within their channel's range, hence the edges.
                    if va.is_finite() && vb.is_finite() {
                        counts[rows.bin_fast(vb) * width + columns.bin_fast(va)] += 1;
                    }
                }
                progress.advance(1);
                Ok(counts)
            },
        )
        .try_reduce(
            || vec![0_u64; cells],
            |mut a, b| {
                a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                Ok(a)
            },
        )
}
