//! The 1D value histogram, with `numpy.histogram(values, bins=N, range=(min, max))` semantics.
//!
//! Integer volumes are counted by raw value into a 256- or 65 536-entry table (interleaved
//! sub-tables per thread, see [`super::counter`]), then folded into bins with numpy's exact
//! rule applied once per distinct value. f32 volumes bin each value with a multiply and an
//! exact edge check.

use rayon::prelude::*;

use super::counter::{Counter, add_counts};
use super::edges::UniformBins;
use crate::voxel::Voxel;
use crate::{Cancelled, Progress, Volume, VoxelData};

/// Voxel counts in `counts.len()` equal bins over `range`.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram1d {
    /// The outer bin edges `[first, last]`: the volume's finite range, widened by ½ on each
    /// side when it is a single value (numpy's rule).
    pub range: [f64; 2],
    /// Voxels per bin; NaN/±∞ voxels are not counted.
    pub counts: Vec<u64>,
}

impl Histogram1d {
    /// The number of bins.
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// The `bins + 1` bin edges (`np.linspace(range[0], range[1], bins + 1)`).
    pub fn edges(&self) -> Vec<f64> {
        super::edges::linspace(self.range[0], self.range[1], self.counts.len() + 1)
    }

    /// Voxels counted (the finite ones).
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
}

/// Voxels per parallel work item: big enough to amortize a task, small enough to balance.
const CHUNK_VOXELS: usize = 1 << 20;

/// Sub-tables per thread for raw-value counting.
const WAYS: usize = 4;

/// The 1D histogram of the finite voxels in `bins` bins over [`Volume::range`].
///
/// Equals `numpy.histogram(v, bins, range=(min, max))` for the finite values `v` taken as f64
/// (for f32 volumes numpy itself would place its edges in f32; here they are f64).
/// Progress counts voxels; cancellation is checked between chunks of 2²⁰ voxels.
///
/// # Panics
/// When `bins` is 0.
pub fn histogram_1d(
    volume: &Volume,
    bins: usize,
    progress: &Progress,
) -> Result<Histogram1d, Cancelled> {
    let edges = UniformBins::new(volume.range(), bins);
    progress.set_total(volume.voxel_count() as u64);
    let counts = match volume.data() {
        VoxelData::U8(v) => {
            let raw = count_raw::<256, u8>(v, |x| x as usize, progress)?;
            fold_raw(&raw, &edges, |key| key as f64)
        }
        VoxelData::U16(v) => {
            let raw = count_raw::<65_536, u16>(v, |x| x as usize, progress)?;
            fold_raw(&raw, &edges, |key| key as f64)
        }
        VoxelData::I16(v) => {
            // Key = the bits as u16 with the sign flipped, so keys ascend with the values.
            let raw = count_raw::<65_536, i16>(v, |x| (x as u16 ^ 0x8000) as usize, progress)?;
            fold_raw(&raw, &edges, |key| f64::from(key as i32 - 32_768))
        }
        VoxelData::F32(v) => count_f32(v, &edges, progress)?,
    };
    Ok(Histogram1d {
        range: edges.range(),
        counts,
    })
}

/// Counts every key `key(v) < K` over `values`, in parallel.
fn count_raw<const K: usize, T: Voxel>(
    values: &[T],
    key: impl Fn(T) -> usize + Sync,
    progress: &Progress,
) -> Result<Vec<u64>, Cancelled> {
    values
        .par_chunks(CHUNK_VOXELS)
        .try_fold(
            || Counter::<WAYS>::new(K),
            |mut counter, chunk| {
                progress.check()?;
                let tables = counter.tables(chunk.len());
                count_chunk::<K, T>(chunk, &key, tables);
                progress.advance(chunk.len() as u64);
                Ok(counter)
            },
        )
        .map(|counter| counter.map(Counter::finish))
        .try_reduce(Vec::new, |a, b| Ok(add_counts(a, b)))
}

/// The hot loop: voxel i goes to sub-table i mod 4, so runs of equal values do not serialize
/// on one memory location. Fixed-size tables let the compiler drop the bounds checks.
#[inline]
fn count_chunk<const K: usize, T: Voxel>(
    chunk: &[T],
    key: &impl Fn(T) -> usize,
    tables: [&mut [u32]; WAYS],
) {
    let [t0, t1, t2, t3] = tables;
    let (Ok(t0), Ok(t1), Ok(t2), Ok(t3)) = (
        <&mut [u32; K]>::try_from(t0),
        <&mut [u32; K]>::try_from(t1),
        <&mut [u32; K]>::try_from(t2),
        <&mut [u32; K]>::try_from(t3),
    ) else {
        unreachable!("the counter was made with K bins");
    };
    let mut quads = chunk.chunks_exact(WAYS);
    for q in &mut quads {
        t0[key(q[0]) % K] += 1;
        t1[key(q[1]) % K] += 1;
        t2[key(q[2]) % K] += 1;
        t3[key(q[3]) % K] += 1;
    }
    for &v in quads.remainder() {
        t0[key(v) % K] += 1;
    }
}

/// Folds raw per-key counts into bins: keys ascend with the values, so one forward walk over
/// the edges places every key with numpy's rule.
fn fold_raw(raw: &[u64], edges: &UniformBins, value: impl Fn(usize) -> f64) -> Vec<u64> {
    let n = edges.bins();
    let e = edges.edges();
    let mut counts = vec![0; n];
    let mut bin = 0;
    for (key, &count) in raw.iter().enumerate() {
        if count == 0 {
            continue;
        }
        let x = value(key);
        while bin + 1 < n && x >= e[bin + 1] {
            bin += 1;
        }
        counts[bin] += count;
    }
    counts
}

/// Bins f32 voxels one by one (multiply, then an exact edge check), skipping NaN/±∞.
fn count_f32(
    values: &[f32],
    edges: &UniformBins,
    progress: &Progress,
) -> Result<Vec<u64>, Cancelled> {
    let n = edges.bins();
    values
        .par_chunks(CHUNK_VOXELS)
        .try_fold(
            || Counter::<2>::new(n),
            |mut counter, chunk| {
                progress.check()?;
                let [a, b] = counter.tables(chunk.len());
                let mut pairs = chunk.chunks_exact(2);
                for p in &mut pairs {
                    // Every finite value lies within the edges: they span the finite range.
                    if p[0].is_finite() {
                        a[edges.bin_fast(f64::from(p[0]))] += 1;
                    }
                    if p[1].is_finite() {
                        b[edges.bin_fast(f64::from(p[1]))] += 1;
                    }
                }
                for &v in pairs.remainder() {
                    if v.is_finite() {
                        a[edges.bin_fast(f64::from(v))] += 1;
                    }
                }
                progress.advance(chunk.len() as u64);
                Ok(counter)
            },
        )
        .map(|counter| counter.map(Counter::finish))
        .try_reduce(Vec::new, |a, b| Ok(add_counts(a, b)))
        .map(|counts| {
            if counts.is_empty() {
                vec![0; n]
            } else {
                counts
            }
        })
}
