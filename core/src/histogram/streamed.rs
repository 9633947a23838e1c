//! The 1D and 2D histograms of a volume too large for memory, read slab by slab from a
//! [`SlabSource`] (an OME-Zarr level, or an in-memory volume for comparison): the same counts
//! as [`histogram_1d`](super::histogram_1d) and [`histogram_2d`](super::histogram_2d) on the
//! whole volume, bin for bin.
//!
//! Two passes, as the in-memory histograms: the finite value range and the largest squared
//! gradient magnitude, then the counts over those edges. Each pass reads z slabs of
//! [`SlabSource::slab_depth`] slices in order, keeping the slab before and reading the one
//! after ahead, so every slice has its z neighbours (the gradient is [`crate::gradient`]'s,
//! numpy's, one-sided only at the volume's own faces); the slices of a slab are counted in
//! parallel. **Memory bound:** three slabs (previous, current, next) of `slab_depth · nx · ny`
//! voxels in their stored type, plus per thread one 2D table of `value_bins ·
//! gradient_bins` u64 and one 1D table; nothing scales with the volume's depth.

use std::ops::Range;

use rayon::prelude::*;

use super::edges::UniformBins;
use super::{Histogram1d, Histogram2d, MAX_BINS, MAX_CELLS};
use crate::gradient::gradient_at;
use crate::{Cancelled, Problem, Progress, Volume, VoxelData};

/// A volume read a run of z slices at a time.
pub trait SlabSource: Sync {
    /// Voxels along x, y, z.
    fn dims(&self) -> [usize; 3];
    /// The voxel spacing (the gradient's units).
    fn spacing(&self) -> [f64; 3];
    /// The slices per read that suit the storage (a chunk's depth), at least 1.
    fn slab_depth(&self) -> usize;
    /// Slices `z` (x fastest), in the stored voxel type.
    fn read_slices(&self, z: Range<usize>) -> Result<VoxelData, Problem>;
}

/// An in-memory volume as a slab source (the reference the streamed counts are tested
/// against, and small volumes).
pub struct VolumeSlabs<'a>(pub &'a Volume);

impl SlabSource for VolumeSlabs<'_> {
    fn dims(&self) -> [usize; 3] {
        self.0.dims()
    }

    fn spacing(&self) -> [f64; 3] {
        self.0.spacing()
    }

    fn slab_depth(&self) -> usize {
        16
    }

    fn read_slices(&self, z: Range<usize>) -> Result<VoxelData, Problem> {
        let [nx, ny, _] = self.0.dims();
        let span = z.start * nx * ny..z.end * nx * ny;
        Ok(match self.0.data() {
            VoxelData::U8(v) => VoxelData::U8(v[span].to_vec()),
            VoxelData::U16(v) => VoxelData::U16(v[span].to_vec()),
            VoxelData::I16(v) => VoxelData::I16(v[span].to_vec()),
            VoxelData::F32(v) => VoxelData::F32(v[span].to_vec()),
        })
    }
}

/// Why the streamed histograms stopped.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The user cancelled.
    #[error("cancelled")]
    Cancelled(#[from] Cancelled),
    /// A slab could not be read.
    #[error("{0}")]
    Read(#[from] Problem),
}

/// The histograms of a streamed volume and what the first pass found.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamedHistograms {
    /// The 1D histogram.
    pub one_d: Histogram1d,
    /// The 2D value × gradient-magnitude histogram.
    pub two_d: Histogram2d,
    /// The finite value range (`[+∞, −∞]` when there is none).
    pub range: [f64; 2],
    /// Non-finite voxels.
    pub nonfinite: u64,
}

/// What pass 1 gathers per slice.
#[derive(Clone, Copy)]
struct Extremes {
    range: [f64; 2],
    nonfinite: u64,
    max_squared: f64,
}

impl Extremes {
    const NONE: Self = Self {
        range: [f64::INFINITY, f64::NEG_INFINITY],
        nonfinite: 0,
        max_squared: 0.0,
    };

    fn merge(self, o: Self) -> Self {
        Self {
            range: [self.range[0].min(o.range[0]), self.range[1].max(o.range[1])],
            nonfinite: self.nonfinite + o.nonfinite,
            max_squared: self.max_squared.max(o.max_squared),
        }
    }
}

/// The 1D histogram of `bins` and the 2D histogram of `value_bins × gradient_bins` of
/// `source`, equal to the in-memory ones of the same volume. Progress counts two units per
/// slice (one per pass); cancellation is checked per slice.
///
/// # Panics
/// When a bin count is 0 or above [`MAX_BINS`], or the 2D product is above [`MAX_CELLS`].
pub fn histograms(
    source: &dyn SlabSource,
    bins: usize,
    value_bins: usize,
    gradient_bins: usize,
    progress: &Progress,
) -> Result<StreamedHistograms, StreamError> {
    assert!(
        bins >= 1
            && (1..=MAX_BINS).contains(&value_bins)
            && (1..=MAX_BINS).contains(&gradient_bins)
            && value_bins * gradient_bins <= MAX_CELLS,
        "bin counts from 1 to {MAX_BINS}, at most {MAX_CELLS} 2D bins"
    );
    let nz = source.dims()[2];
    progress.set_total(2 * nz as u64);
    let extremes = each_slice(source, progress, Extremes::NONE, Extremes::merge, |w, z| {
        let mut e = Extremes::NONE;
        for_each_voxel(w, z, |v, s| {
            if v.is_finite() {
                e.range = [e.range[0].min(v), e.range[1].max(v)];
            } else {
                e.nonfinite += 1;
            }
            if s.is_finite() {
                e.max_squared = e.max_squared.max(s);
            }
        });
        e
    })?;
    let range = extremes.range;
    // The in-memory volume's range when it has no finite voxel.
    let value_range = if range[0] <= range[1] {
        range
    } else {
        [0.0, 0.0]
    };
    let one = UniformBins::new(value_range, bins);
    let values = UniformBins::new(value_range, value_bins);
    let gradients = UniformBins::new([0.0, extremes.max_squared.sqrt()], gradient_bins);
    let cells = value_bins * gradient_bins;
    let zero = || (vec![0u64; bins], vec![0u64; cells]);
    let add = |(mut a1, mut a2): (Vec<u64>, Vec<u64>), (b1, b2): (Vec<u64>, Vec<u64>)| {
        a1.iter_mut().zip(b1).for_each(|(a, b)| *a += b);
        a2.iter_mut().zip(b2).for_each(|(a, b)| *a += b);
        (a1, a2)
    };
    let (counts_1d, counts_2d) = each_slice(source, progress, zero(), add, |w, z| {
        let (mut c1, mut c2) = zero();
        for_each_voxel(w, z, |v, s| {
            if let Some(b) = one.bin(v) {
                c1[b] += 1;
            }
            let Some(vb) = values.bin(v) else {
                return;
            };
            if s.is_finite()
                && let Some(gb) = gradients.bin(s.sqrt())
            {
                c2[gb * value_bins + vb] += 1;
            }
        });
        (c1, c2)
    })?;
    Ok(StreamedHistograms {
        one_d: Histogram1d {
            range: one.range(),
            counts: counts_1d,
        },
        two_d: Histogram2d {
            value_range: values.range(),
            gradient_range: gradients.range(),
            value_bins,
            gradient_bins,
            counts: counts_2d,
        },
        range,
        nonfinite: extremes.nonfinite,
    })
}

/// A window of consecutive slices around the ones being visited: a volume of slices
/// `first..first + depth` (the slab and up to one neighbour slice on each side).
struct Window {
    volume: Volume,
    first: usize,
}

/// Calls `visit(value, squared gradient magnitude)` for every voxel of slice `z` (a global
/// index inside `window`); the gradient's z stencil sees the window's slices, which hold the
/// volume's neighbours of `z` (or `z` is on the volume's face).
fn for_each_voxel(window: &Window, z: usize, mut visit: impl FnMut(f64, f64)) {
    let [nx, ny, _] = window.volume.dims();
    let local = z - window.first;
    for y in 0..ny {
        for x in 0..nx {
            let v = window.volume.value(x, y, local);
            let g = gradient_at(&window.volume, x, y, local);
            // (gx² + gy²) + gz²: the squared magnitude the in-memory histogram bins by.
            visit(v, (g[0] * g[0] + g[1] * g[1]) + g[2] * g[2]);
        }
    }
}

/// Folds `per_slice` over every slice with slabs read in order (one read ahead), slices of a
/// slab in parallel.
fn each_slice<A: Send + Clone + Sync>(
    source: &dyn SlabSource,
    progress: &Progress,
    init: A,
    merge: impl Fn(A, A) -> A + Sync + Send,
    per_slice: impl Fn(&Window, usize) -> A + Sync + Send,
) -> Result<A, StreamError> {
    let [nx, ny, nz] = source.dims();
    let depth = source.slab_depth().max(1);
    let read = |z: Range<usize>| -> Result<Option<VoxelData>, Problem> {
        if z.start >= z.end {
            return Ok(None);
        }
        source.read_slices(z).map(Some)
    };
    let slab = |k: usize| k * depth..((k + 1) * depth).min(nz);
    let slabs = nz.div_ceil(depth);
    let mut acc = init.clone();
    let mut previous: Option<VoxelData> = None;
    let mut current = read(slab(0))?;
    for k in 0..slabs {
        progress.check()?;
        let next = read(slab(k + 1))?;
        let Some(data) = current.take() else {
            break;
        };
        let z = slab(k);
        let window = window_of(
            previous.as_ref(),
            &data,
            next.as_ref(),
            [nx, ny],
            source.spacing(),
            z.clone(),
        )?;
        let part = z
            .clone()
            .into_par_iter()
            .map(|zz| {
                progress.check()?;
                let out = per_slice(&window, zz);
                progress.advance(1);
                Ok(out)
            })
            .try_reduce(|| init.clone(), |a, b| Ok(merge(a, b)))
            .map_err(|c: Cancelled| StreamError::Cancelled(c))?;
        acc = merge(acc, part);
        previous = Some(data);
        current = next;
    }
    Ok(acc)
}

/// The window of slab `z`: its slices with the previous slab's last slice before them and the
/// next slab's first after them, when those exist.
fn window_of(
    previous: Option<&VoxelData>,
    data: &VoxelData,
    next: Option<&VoxelData>,
    [nx, ny]: [usize; 2],
    spacing: [f64; 3],
    z: Range<usize>,
) -> Result<Window, Problem> {
    let slice = nx * ny;
    macro_rules! join {
        ($variant:ident, $d:expr) => {{
            let mut out = Vec::with_capacity($d.len() + 2 * slice);
            if let Some(VoxelData::$variant(p)) = previous {
                out.extend_from_slice(&p[p.len() - slice..]);
            }
            out.extend_from_slice($d);
            if let Some(VoxelData::$variant(n)) = next {
                out.extend_from_slice(&n[..slice]);
            }
            VoxelData::$variant(out)
        }};
    }
    let joined = match data {
        VoxelData::U8(d) => join!(U8, d),
        VoxelData::U16(d) => join!(U16, d),
        VoxelData::I16(d) => join!(I16, d),
        VoxelData::F32(d) => join!(F32, d),
    };
    let first = z.start - usize::from(previous.is_some());
    let depth = joined.len() / slice.max(1);
    let volume = Volume::new("slab", [nx, ny, depth], spacing, joined)
        .map_err(|e| Problem::Header(format!("slices {z:?}: {e}")))?;
    Ok(Window { volume, first })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::histogram::{histogram_1d, histogram_2d};

    /// A blob with noise and a NaN: streamed in slabs of 16 it counts what the whole volume
    /// counts, for every voxel type's path.
    #[test]
    fn slabs_count_what_the_whole_volume_counts() {
        let dims = [23, 17, 41];
        let n = dims.iter().product::<usize>();
        let value = |i: usize| {
            let (x, y, z) = (i % 23, (i / 23) % 17, i / (23 * 17));
            let r2 =
                (x as f64 - 11.0).powi(2) + (y as f64 - 8.0).powi(2) + (z as f64 - 20.0).powi(2);
            1000.0 * (-r2 / 60.0).exp() + ((i * 7919) % 97) as f64
        };
        let volumes = [
            Volume::new(
                "u16",
                dims,
                [1.0, 0.7, 2.5],
                VoxelData::U16((0..n).map(|i| value(i) as u16).collect()),
            )
            .unwrap(),
            Volume::new(
                "f32",
                dims,
                [0.5, 0.5, 0.5],
                VoxelData::F32(
                    (0..n)
                        .map(|i| if i == 4000 { f32::NAN } else { value(i) as f32 })
                        .collect(),
                ),
            )
            .unwrap(),
        ];
        for volume in &volumes {
            let progress = Progress::new();
            let streamed = histograms(&VolumeSlabs(volume), 64, 48, 40, &progress).unwrap();
            assert_eq!(
                streamed.one_d,
                histogram_1d(volume, 64, &progress).unwrap(),
                "{}",
                volume.name()
            );
            assert_eq!(
                streamed.two_d,
                histogram_2d(volume, 48, 40, &progress).unwrap(),
                "{}",
                volume.name()
            );
            assert_eq!(streamed.nonfinite, volume.nonfinite());
        }
    }
}
