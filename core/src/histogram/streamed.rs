//! The 1D and 2D histograms, the per-bin boundary statistics and the level-0 brick value
//! ranges of a volume too large for memory, read slab by slab from a [`SlabSource`] (an
//! OME-Zarr level, or an in-memory volume for comparison): the same counts as
//! [`histogram_1d`](super::histogram_1d) and [`histogram_2d`](super::histogram_2d), the same
//! statistics as [`boundary_stats`](super::boundary::boundary_stats) (up to the order of the
//! floating-point sums) and the same ranges as [`BrickRanges::new`] on the whole volume.
//!
//! Two passes, as the in-memory histograms: the finite value range, the largest squared
//! gradient magnitude and the brick ranges, then the counts and the boundary sums over those
//! edges. Each pass reads z slabs of [`SlabSource::slab_depth`] slices in order, one slab
//! ahead and the last slice of the one before kept, so every slice has its z neighbours (the
//! gradient is [`crate::gradient`]'s, numpy's, by its row kernels, one-sided only at the
//! volume's own faces); the slices of a slab are counted in parallel, in the slab's buffer as read (its first and
//! last slice in a copied window of three slices). **Memory bound:** two slabs (the slab and
//! the next one, or the next one and the one being read) of `slab_depth · nx · ny` voxels in
//! their stored type, plus per thread a 2D table of 32 bytes per entry (four u32 copies, their
//! u64 totals and the merged u64 counts) with `value_bins · gradient_bins` entries (65 536 for
//! grids up to 256 × 256 of at least 16 384 cells: see `scatter`), one 1D table and the
//! boundary sums (`bins · 64` cells of 24 bytes), plus 8 bytes per level-0 brick of 30³
//! voxels; nothing else scales with the volume.

use std::ops::Range;
use std::sync::{Mutex, OnceLock, PoisonError};

use rayon::prelude::*;

use super::boundary::{BoundaryStats, CELL_GRADIENT_BINS, SumParts, Sums, cell_scale};
use super::counter::add_counts;
use super::derivatives::{Scratch, row_derivatives};
use super::edges::UniformBins;
use super::joint::{self, JointCounts, JointPlan};
use super::{Histogram1d, Histogram2d, MAX_BINS, MAX_CELLS};
use crate::bricks::BrickRanges;
use crate::bricks::pyramid::{BRICK_EDGE, BRICK_RANGE_MARGIN};
use crate::gradient::{
    approx_squared_row, exact_max_near, f32_fast_path_ok, f32_x_scales, for_each_squared_row,
    row_max, row_neighbours,
};
use crate::voxel::{Voxel, VoxelType};
use crate::{Cancelled, Problem, Progress, Volume, VoxelData, with_voxels};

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
    /// Bytes per voxel of what [`SlabSource::read_slices`] returns (the pass's memory check).
    fn voxel_bytes(&self) -> u64 {
        4
    }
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

    fn voxel_bytes(&self) -> u64 {
        self.0.voxel_type().size_bytes() as u64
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
    /// The per-bin boundary statistics, in the 1D histogram's bins.
    pub boundary: BoundaryStats,
    /// The value range of every level-0 brick of [`BRICK_EDGE`]³ voxels, widened by
    /// [`BRICK_RANGE_MARGIN`]: which bricks a classification can colour.
    pub brick_ranges: BrickRanges,
    /// The finite value range (`[+∞, −∞]` when there is none).
    pub range: [f64; 2],
    /// Non-finite voxels.
    pub nonfinite: u64,
    /// Wall time of each pass, seconds: the range pass, then the counting pass (1D, 2D and
    /// boundary statistics together).
    pub pass_seconds: [f64; 2],
}

/// What pass 1 gathers per slice.
#[derive(Clone, Copy)]
struct Extremes {
    range: [f64; 2],
    nonfinite: u64,
    /// Over voxels whose value and squared gradient are finite (the histograms' rule).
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

/// What pass 2 gathers: 1D counts, 2D counts, boundary sums (and the thread's rows), each
/// allocated at the first slice that needs it (a pass holds several threads' at once).
struct Counts {
    /// A float volume's (empty until its first slice).
    one_d: Vec<u64>,
    two_d: Vec<u64>,
    sums: Option<Sums>,
    scratch: Scratch,
    /// An integer volume's counts and sums, all in one.
    joint: Option<JointCounts>,
}

impl Counts {
    fn new() -> Self {
        Self {
            one_d: Vec::new(),
            two_d: Vec::new(),
            sums: None,
            scratch: Scratch::default(),
            joint: None,
        }
    }

    /// Allocates the float path's tables if still empty.
    fn float_tables(&mut self, bins: usize, cells: usize) {
        if self.one_d.is_empty() {
            self.one_d = vec![0; bins];
            self.two_d = vec![0; cells];
        }
        self.sums.get_or_insert_with(|| Sums::new(bins));
    }

    fn merge(self, o: Self) -> Self {
        Self {
            one_d: add_counts(self.one_d, o.one_d),
            two_d: add_counts(self.two_d, o.two_d),
            sums: match (self.sums, o.sums) {
                (Some(a), Some(b)) => Some(a.merged(&b)),
                (a, b) => a.or(b),
            },
            scratch: self.scratch,
            joint: match (self.joint, o.joint) {
                (Some(a), Some(b)) => Some(a.merge(b)),
                (a, b) => a.or(b),
            },
        }
    }
}

/// The 1D histogram and boundary statistics of `bins` and the 2D histogram of `value_bins ×
/// gradient_bins` of `source`, with its level-0 brick ranges, equal to the in-memory ones of
/// the same volume. Progress counts two units per slice (one per pass); cancellation is
/// checked per slice. A slab that cannot be read pauses the pass where `progress` allows it
/// ([`Progress::allow_pause`]): what was counted stays, and the slab is read again on resume;
/// else it fails the pass.
///
/// The two passes are also public, over any run of slices ([`range_pass`], [`count_pass`]), so
/// that parts of a volume can be counted elsewhere (on a cluster) and added up
/// ([`RangePart::merge`], [`CountPart::merge`], [`finish`]) into the same result.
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
    let dims = source.dims();
    let edges_ok = Bins::new(bins, value_bins, gradient_bins);
    progress.set_total(2 * dims[2] as u64);
    let started = std::time::Instant::now();
    let ranges = range_pass(source, 0..dims[2], progress)?;
    let range_pass_s = started.elapsed().as_secs_f64();
    let edges = Edges::new(&ranges, edges_ok);
    let counts = count_pass(source, 0..dims[2], &edges, progress)?;
    let mut out = finish(dims, ranges, &edges, counts);
    out.pass_seconds = [range_pass_s, started.elapsed().as_secs_f64() - range_pass_s];
    Ok(out)
}

/// Bin counts for the two passes: the 1D histogram's and boundary statistics' `bins`, the 2D
/// histogram's `value_bins × gradient_bins`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bins {
    /// 1D and boundary bins.
    pub bins: usize,
    /// 2D value bins.
    pub value_bins: usize,
    /// 2D gradient bins.
    pub gradient_bins: usize,
}

impl Bins {
    /// The counts, checked.
    ///
    /// # Panics
    /// When a count is 0 or above [`MAX_BINS`], or the 2D product is above [`MAX_CELLS`].
    pub fn new(bins: usize, value_bins: usize, gradient_bins: usize) -> Self {
        assert!(
            (1..=MAX_BINS).contains(&bins)
                && (1..=MAX_BINS).contains(&value_bins)
                && (1..=MAX_BINS).contains(&gradient_bins)
                && value_bins * gradient_bins <= MAX_CELLS,
            "bin counts from 1 to {MAX_BINS}, at most {MAX_CELLS} 2D bins"
        );
        Self {
            bins,
            value_bins,
            gradient_bins,
        }
    }
}

/// What the first pass finds over some slices: the finite value range, the non-finite
/// voxels, the largest squared gradient magnitude, and the brick ranges those slices touch
/// (every level-0 brick of the whole volume, `[+∞, −∞]` where untouched).
#[derive(Clone, Debug, PartialEq)]
pub struct RangePart {
    /// The finite value range (`[+∞, −∞]` when there is none).
    pub range: [f64; 2],
    /// Non-finite voxels.
    pub nonfinite: u64,
    /// The largest finite squared gradient magnitude of a finite value.
    pub max_squared: f64,
    /// Per level-0 brick of the whole volume (x fastest), its widened value range.
    pub brick_ranges: Vec<[f32; 2]>,
}

impl RangePart {
    /// Both parts' findings together (parts of one volume, any order).
    pub fn merge(mut self, other: &Self) -> Self {
        self.range = [
            self.range[0].min(other.range[0]),
            self.range[1].max(other.range[1]),
        ];
        self.nonfinite += other.nonfinite;
        self.max_squared = self.max_squared.max(other.max_squared);
        for (a, b) in self.brick_ranges.iter_mut().zip(&other.brick_ranges) {
            widen(a, *b);
        }
        self
    }
}

/// The bin edges the second pass counts in, from the whole volume's first pass.
#[derive(Clone, Debug)]
pub struct Edges {
    bins: Bins,
    /// The finite value range and the largest squared gradient magnitude.
    value_range: [f64; 2],
    max_squared: f64,
    one: UniformBins,
    values: UniformBins,
    gradients: UniformBins,
    gradient_max: f64,
    g_scale: f64,
}

impl Edges {
    /// The edges for the whole volume's [`RangePart`].
    pub fn new(whole: &RangePart, bins: Bins) -> Self {
        let range = whole.range;
        // The in-memory volume's range when it has no finite voxel.
        let value_range = if range[0] <= range[1] {
            range
        } else {
            [0.0, 0.0]
        };
        let gradient_max = whole.max_squared.sqrt();
        Self {
            bins,
            value_range: range,
            max_squared: whole.max_squared,
            one: UniformBins::new(value_range, bins.bins),
            values: UniformBins::new(value_range, bins.value_bins),
            gradients: UniformBins::new([0.0, gradient_max], bins.gradient_bins),
            gradient_max,
            g_scale: cell_scale(gradient_max),
        }
    }
}

/// What the second pass counts over some slices: 1D and 2D counts and the boundary sums.
#[derive(Clone, Debug, PartialEq)]
pub struct CountPart {
    /// 1D counts.
    pub one_d: Vec<u64>,
    /// 2D counts, gradient bin g, value bin v at `g · value_bins + v`.
    pub two_d: Vec<u64>,
    /// The boundary sums.
    pub sums: SumParts,
}

impl CountPart {
    /// Both parts' counts and sums added up (parts of one volume, any order).
    ///
    /// # Panics
    /// When the parts were counted with different bins.
    pub fn merge(mut self, other: &Self) -> Self {
        assert!(
            self.one_d.len() == other.one_d.len() && self.two_d.len() == other.two_d.len(),
            "parts counted with different bins"
        );
        let add = |a: &mut [u64], b: &[u64]| a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
        let addf = |a: &mut [f64], b: &[f64]| a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
        add(&mut self.one_d, &other.one_d);
        add(&mut self.two_d, &other.two_d);
        let (s, o) = (&mut self.sums, &other.sums);
        addf(&mut s.bin_g, &o.bin_g);
        addf(&mut s.bin_h, &o.bin_h);
        add(&mut s.bin_count, &o.bin_count);
        add(&mut s.bin_h_count, &o.bin_h_count);
        addf(&mut s.cell_h, &o.cell_h);
        add(&mut s.cell_count, &o.cell_count);
        add(&mut s.cell_h_count, &o.cell_h_count);
        self
    }
}

/// The statistics of a volume of `dims` voxels from its whole first pass, the edges made from
/// it and its whole second pass (`pass_seconds` zero).
///
/// # Panics
/// When `counts` was counted with other bins than `edges`.
pub fn finish(
    dims: [usize; 3],
    ranges: RangePart,
    edges: &Edges,
    counts: CountPart,
) -> StreamedHistograms {
    let sums = Sums::from_parts(&counts.sums).expect("boundary sums of the edges' bins");
    StreamedHistograms {
        one_d: Histogram1d {
            range: edges.one.range(),
            counts: counts.one_d,
        },
        two_d: Histogram2d {
            value_range: edges.values.range(),
            gradient_range: edges.gradients.range(),
            value_bins: edges.bins.value_bins,
            gradient_bins: edges.bins.gradient_bins,
            counts: counts.two_d,
        },
        boundary: sums.finish(edges.one.range(), edges.gradient_max),
        brick_ranges: BrickRanges {
            brick: BRICK_EDGE,
            margin: BRICK_RANGE_MARGIN,
            counts: dims.map(|d| d.div_ceil(BRICK_EDGE)),
            ranges: ranges.brick_ranges,
        },
        range: ranges.range,
        nonfinite: ranges.nonfinite,
        pass_seconds: [0.0, 0.0],
    }
}

/// The first pass over slices `zs` of `source` (their neighbour slices read for the gradient).
/// Progress advances one unit per slice.
pub fn range_pass(
    source: &dyn SlabSource,
    zs: Range<usize>,
    progress: &Progress,
) -> Result<RangePart, StreamError> {
    let dims = source.dims();
    let grid = dims.map(|d| d.div_ceil(BRICK_EDGE));
    let plane = grid[0] * grid[1];
    let brick_ranges = Mutex::new(vec![[f32::INFINITY, f32::NEG_INFINITY]; plane * grid[2]]);
    let extremes = each_slice(
        source,
        zs,
        progress,
        || Extremes::NONE,
        Extremes::merge,
        |e, w, z| {
            let mut e = e;
            let mut ranges = vec![[f32::INFINITY, f32::NEG_INFINITY]; plane];
            let (range, nonfinite) = with_voxels!(w.volume.data(), voxels => {
                slice_brick_ranges(voxels, z - w.first, dims, grid, &mut ranges)
            });
            if let Some([lo, hi]) = range {
                e.range = [e.range[0].min(lo), e.range[1].max(hi)];
            }
            e.nonfinite += nonfinite;
            if let Some(max_squared) = integer_max_squared(w, z) {
                e.max_squared = e.max_squared.max(max_squared);
            } else {
                for_each_row(w, z, |_, values, squared| {
                    for (&v, &s) in values.iter().zip(squared) {
                        if v.is_finite() && s.is_finite() {
                            e.max_squared = e.max_squared.max(s);
                        }
                    }
                });
            }
            let mut all = brick_ranges.lock().unwrap_or_else(PoisonError::into_inner);
            for k in touched_bricks(z, dims[2], grid[2]) {
                let out = &mut all[k * plane..(k + 1) * plane];
                out.iter_mut().zip(&ranges).for_each(|(a, b)| widen(a, *b));
            }
            e
        },
    )?;
    Ok(RangePart {
        range: extremes.range,
        nonfinite: extremes.nonfinite,
        max_squared: extremes.max_squared,
        brick_ranges: brick_ranges
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner),
    })
}

/// The second pass over slices `zs` of `source`, in `edges` (the whole volume's). Progress
/// advances one unit per slice.
pub fn count_pass(
    source: &dyn SlabSource,
    zs: Range<usize>,
    edges: &Edges,
    progress: &Progress,
) -> Result<CountPart, StreamError> {
    let Edges {
        bins,
        one,
        values,
        gradients,
        g_scale,
        ..
    } = edges;
    let (value_bins, g_scale) = (bins.value_bins, *g_scale);
    let cells = value_bins * bins.gradient_bins;
    // An integer volume's plan for the joint pass, made at its first slab (its voxel type).
    let joint_plan = OnceLock::new();
    let counts = each_slice(
        source,
        zs,
        progress,
        Counts::new,
        Counts::merge,
        |mut c, w, z| {
            let local = z - w.first;
            let voxel_type = w.volume.voxel_type();
            let plan = joint_plan.get_or_init(|| {
                joint::eligible(voxel_type, edges.value_range, source.spacing()).then(|| {
                    JointPlan::for_type(
                        voxel_type,
                        one,
                        Some((values, gradients)),
                        edges.max_squared,
                    )
                })
            });
            if let Some(plan) = plan {
                c.joint
                    .get_or_insert_with(|| JointCounts::new(plan))
                    .add_volume_slice(plan, &w.volume, local);
                return c;
            }
            c.float_tables(bins.bins, cells);
            for_each_row(w, z, |y, row, squared| {
                for (&v, &s) in row.iter().zip(squared) {
                    // Finite values lie within the edges of the finite range.
                    if !v.is_finite() {
                        continue;
                    }
                    c.one_d[one.bin_fast(v)] += 1;
                    // Finite squared gradients of finite values are at most `max_squared`.
                    if s.is_finite() {
                        let gb = gradients.bin_fast(s.sqrt());
                        c.two_d[gb * value_bins + values.bin_fast(v)] += 1;
                    }
                }
                let Counts {
                    sums: Some(sums),
                    scratch,
                    ..
                } = &mut c
                else {
                    unreachable!("the float tables were allocated above")
                };
                row_derivatives(&w.volume, y, local, scratch, |x, _, g, h| {
                    let v = row[x];
                    if v.is_finite() {
                        let g_bin = ((g * g_scale) as usize).min(CELL_GRADIENT_BINS - 1);
                        sums.add(one.bin_fast(v), g_bin, g, h);
                    }
                });
            });
            c
        },
    )?;
    if let (Some(joint), Some(Some(plan))) = (counts.joint, joint_plan.get()) {
        // Every voxel of an integer volume is finite: the 1D counts are the boundary bins'.
        let (two_d, sums) = joint.finish(plan);
        return Ok(CountPart {
            one_d: sums.bin_count.clone(),
            two_d,
            sums,
        });
    }
    // No slice counted leaves the tables empty: zeros.
    let zeros = |n: usize, counts: Vec<u64>| {
        if counts.is_empty() {
            vec![0; n]
        } else {
            counts
        }
    };
    Ok(CountPart {
        one_d: zeros(bins.bins, counts.one_d),
        two_d: zeros(cells, counts.two_d),
        sums: counts
            .sums
            .unwrap_or_else(|| Sums::new(bins.bins))
            .into_parts(),
    })
}

/// Widens `a` to hold `b`.
fn widen(a: &mut [f32; 2], b: [f32; 2]) {
    a[0] = a[0].min(b[0]);
    a[1] = a[1].max(b[1]);
}

/// The bricks along an axis of `n` voxels in `count` bricks whose widened span holds voxel
/// `i`: brick j spans `[j·B − m, (j + 1)·B + m)`.
fn touched_bricks(i: usize, n: usize, count: usize) -> std::ops::RangeInclusive<usize> {
    debug_assert!(i < n);
    let first = i.saturating_sub(BRICK_RANGE_MARGIN) / BRICK_EDGE;
    let last = ((i + BRICK_RANGE_MARGIN) / BRICK_EDGE).min(count - 1);
    first..=last
}

/// Widens the ranges of one slice's bricks (`ranges`, x fastest) by the finite values of
/// slice `z` of `voxels` (a volume of `dims[0] · dims[1]` voxels a slice); returns the
/// slice's finite range and its non-finite voxels.
fn slice_brick_ranges<T: Voxel>(
    voxels: &[T],
    z: usize,
    dims: [usize; 3],
    grid: [usize; 3],
    ranges: &mut [[f32; 2]],
) -> (Option<[f64; 2]>, u64) {
    let [nx, ny, _] = dims;
    let slice = &voxels[z * nx * ny..(z + 1) * nx * ny];
    let mut range: Option<[f64; 2]> = None;
    let mut nonfinite = 0;
    for (y, row) in slice.chunks_exact(nx).enumerate() {
        for i in 0..grid[0] {
            let start = (i * BRICK_EDGE).saturating_sub(BRICK_RANGE_MARGIN);
            let end = ((i + 1) * BRICK_EDGE + BRICK_RANGE_MARGIN).min(nx);
            let (extremes, _) = T::finite_extremes(&row[start..end]);
            let Some([lo, hi]) = extremes else {
                continue;
            };
            // The spans cover the row: their extremes are the row's.
            let (lo, hi) = (lo.to_f64(), hi.to_f64());
            range = Some(range.map_or([lo, hi], |r| [r[0].min(lo), r[1].max(hi)]));
            // Exact: every voxel type's values are f32s.
            let r = [lo as f32, hi as f32];
            for j in touched_bricks(y, dims[1], grid[1]) {
                widen(&mut ranges[j * grid[0] + i], r);
            }
        }
        if T::TYPE == VoxelType::F32 {
            nonfinite += T::finite_extremes(row).1;
        }
    }
    (range, nonfinite)
}

/// A window of consecutive slices around the ones being visited: a volume of slices
/// `first..first + depth` (the slab and up to one neighbour slice on each side).
struct Window {
    volume: Volume,
    first: usize,
}

/// For an integer window whose type's whole span passes [`f32_fast_path_ok`]: the exact
/// largest squared gradient magnitude of slice `z` (a global index inside `window`): f32
/// magnitudes per row, then [`exact_max_near`], as `gradient::max_squared_in`. `None` for
/// other windows.
fn integer_max_squared(window: &Window, z: usize) -> Option<f64> {
    let local = z - window.first;
    let (dims, spacing) = (window.volume.dims(), window.volume.spacing());
    let span = match window.volume.voxel_type() {
        VoxelType::U8 => [0.0, 255.0],
        VoxelType::U16 => [0.0, 65_535.0],
        VoxelType::I16 => [-32_768.0, 32_767.0],
        VoxelType::F32 => return None,
    };
    if !f32_fast_path_ok(span, spacing) {
        return None;
    }
    Some(with_voxels!(window.volume.data(), voxels => {
        typed_max_squared(voxels, dims, spacing, local)
    }))
}

fn typed_max_squared<T: Voxel>(voxels: &[T], dims: [usize; 3], spacing: [f64; 3], z: usize) -> f64 {
    let [nx, ny, _] = dims;
    let zeros = vec![<T as bytemuck::Zeroable>::zeroed(); nx];
    let x_scales = f32_x_scales(spacing);
    let mut approx = vec![0.0f32; nx];
    let maxima: Vec<f32> = (0..ny)
        .map(|y| {
            let rows = row_neighbours(voxels, &zeros, dims, spacing, y, z);
            approx_squared_row(&rows, x_scales, &mut approx);
            row_max(&approx)
        })
        .collect();
    exact_max_near(voxels, dims, spacing, &maxima, z)
}

/// Calls `visit(y, values, squared gradient magnitudes)` for every row of slice `z` (a global
/// index inside `window`), values widened to f64; the gradient's z stencil sees the window's
/// slices, which hold the volume's neighbours of `z` (or `z` is on the volume's face).
fn for_each_row(window: &Window, z: usize, mut visit: impl FnMut(usize, &[f64], &[f64])) {
    let local = z - window.first;
    let (dims, spacing) = (window.volume.dims(), window.volume.spacing());
    let mut values = Vec::with_capacity(dims[0]);
    with_voxels!(window.volume.data(), voxels => {
        for_each_squared_row(voxels, dims, spacing, local..local + 1, |y, _, row, squared| {
            values.clear();
            values.extend(row.iter().map(|v| v.to_f64()));
            visit(y, &values, squared);
        });
    });
}

/// Folds `per_slice(accumulator, window, z)` over slices `zs`, slabs read in order (one ahead,
/// so a window has its next slice; the slices just outside `zs` are read as neighbours), the
/// slices of a slab in parallel.
fn each_slice<A: Send>(
    source: &dyn SlabSource,
    zs: Range<usize>,
    progress: &Progress,
    init: impl Fn() -> A + Sync + Send,
    merge: impl Fn(A, A) -> A + Sync + Send,
    per_slice: impl Fn(A, &Window, usize) -> A + Sync + Send,
) -> Result<A, StreamError> {
    let [nx, ny, nz] = source.dims();
    let slice = nx * ny;
    let depth = source.slab_depth().max(1);
    // A failed read pauses the pass where the watcher allows it (the accumulators stay), and
    // is tried again on resume.
    let read = |z: Range<usize>| -> Result<Option<VoxelData>, StreamError> {
        if z.start >= z.end {
            return Ok(None);
        }
        loop {
            match source.read_slices(z.clone()) {
                Ok(data) => return Ok(Some(data)),
                Err(problem) if progress.can_pause() => progress.pause(&problem.to_string())?,
                Err(problem) => return Err(problem.into()),
            }
        }
    };
    // What the pass holds at once per voxel of a slab: the slab counted and the next one as
    // read, and the window's f32 copy. Refused in one line before any is read when it cannot
    // be allocated.
    crate::memory::check(
        (depth.min(nz) * slice) as u64 * (2 * source.voxel_bytes() + 4),
        0,
    )?;
    let zs = zs.start.min(nz)..zs.end.min(nz);
    let slabs = zs.len().div_ceil(depth);
    // Slab k of the run; the one past the last is the neighbour slice after the run (if any).
    let slab = |k: usize| -> Range<usize> {
        match k.cmp(&slabs) {
            std::cmp::Ordering::Less => {
                let start = zs.start + k * depth;
                start..(start + depth).min(zs.end)
            }
            std::cmp::Ordering::Equal => zs.end..(zs.end + 1).min(nz),
            std::cmp::Ordering::Greater => nz..nz,
        }
    };
    let mut acc = init();
    let mut previous: Option<VoxelData> = match zs.start {
        0 => None,
        z if z < zs.end => read(z - 1..z)?,
        _ => None,
    };
    let mut current = read(slab(0))?;
    let mut next = read(slab(1))?;
    for k in 0..slabs {
        progress.check()?;
        let Some(data) = current.take() else {
            break;
        };
        let z = slab(k);
        let last = slice_of(&data, z.len() - 1, slice);
        let windows = SlabWindows::new(
            previous.as_ref(),
            data,
            next.as_ref(),
            [nx, ny],
            source.spacing(),
            z.clone(),
        )?;
        previous = Some(last);
        let part = z
            .clone()
            .into_par_iter()
            .try_fold(&init, |acc, zz| {
                progress.check()?;
                let acc = per_slice(acc, windows.holding(zz), zz);
                progress.advance(1);
                Ok(acc)
            })
            .try_reduce(&init, |a, b| Ok(merge(a, b)))
            .map_err(|c: Cancelled| StreamError::Cancelled(c))?;
        drop(windows);
        acc = merge(acc, part);
        let after = read(slab(k + 2))?;
        current = next;
        next = after;
    }
    Ok(acc)
}

/// The windows that give every slice of a slab its z neighbours: the slab itself (its
/// buffer as read, not copied) for the slices inside it and at the volume's faces, and a
/// copied window of up to three slices for its first (last) slice when the slab before
/// (after) holds that slice's neighbour.
struct SlabWindows {
    slab: Window,
    first: Option<Window>,
    last: Option<Window>,
}

impl SlabWindows {
    /// The windows of slab `z` (`data`), `previous` the slice before it and `next` the slab
    /// after it, when those exist.
    fn new(
        previous: Option<&VoxelData>,
        data: VoxelData,
        next: Option<&VoxelData>,
        [nx, ny]: [usize; 2],
        spacing: [f64; 3],
        z: Range<usize>,
    ) -> Result<Self, Problem> {
        let slice = nx * ny;
        let depth = z.len();
        let window = |data: VoxelData, first: usize| -> Result<Window, Problem> {
            let depth = data.len() / slice.max(1);
            let volume = Volume::new("slab", [nx, ny, depth], spacing, data)
                .map_err(|e| Problem::Header(format!("slices {z:?}: {e}")))?;
            Ok(Window { volume, first })
        };
        // The window around slice `i` of the slab, when a neighbour lies outside it.
        let border = |i: usize| -> Result<Option<Window>, Problem> {
            let before = if i == 0 {
                previous.map(|p| slice_of(p, (p.len() / slice.max(1)).saturating_sub(1), slice))
            } else {
                Some(slice_of(&data, i - 1, slice))
            };
            let after = if i + 1 == depth {
                next.map(|n| slice_of(n, 0, slice))
            } else {
                Some(slice_of(&data, i + 1, slice))
            };
            let outside = (i == 0 && previous.is_some()) || (i + 1 == depth && next.is_some());
            if !outside {
                return Ok(None);
            }
            let first = z.start + i - usize::from(before.is_some());
            let parts: Vec<VoxelData> = before
                .into_iter()
                .chain([slice_of(&data, i, slice)])
                .chain(after)
                .collect();
            window(concat(parts), first).map(Some)
        };
        let first = border(0)?;
        let last = if depth > 1 { border(depth - 1)? } else { None };
        Ok(Self {
            slab: window(data, z.start)?,
            first,
            last,
        })
    }

    /// The window to visit slice `z` (a global index inside the slab) in.
    fn holding(&self, z: usize) -> &Window {
        let i = z - self.slab.first;
        let depth = self.slab.volume.dims()[2];
        match (&self.first, &self.last) {
            (Some(w), _) if i == 0 => w,
            (_, Some(w)) if i + 1 == depth => w,
            _ => &self.slab,
        }
    }
}

/// A copy of slice `k` (`slice` voxels) of `data`.
fn slice_of(data: &VoxelData, k: usize, slice: usize) -> VoxelData {
    macro_rules! copy {
        ($variant:ident, $d:expr) => {
            VoxelData::$variant($d[k * slice..(k + 1) * slice].to_vec())
        };
    }
    match data {
        VoxelData::U8(d) => copy!(U8, d),
        VoxelData::U16(d) => copy!(U16, d),
        VoxelData::I16(d) => copy!(I16, d),
        VoxelData::F32(d) => copy!(F32, d),
    }
}

/// `parts` (of one voxel type) one after the other.
fn concat(parts: Vec<VoxelData>) -> VoxelData {
    let mut parts = parts.into_iter();
    let mut out = parts.next().unwrap_or(VoxelData::U8(Vec::new()));
    for part in parts {
        match (&mut out, part) {
            (VoxelData::U8(o), VoxelData::U8(p)) => o.extend(p),
            (VoxelData::U16(o), VoxelData::U16(p)) => o.extend(p),
            (VoxelData::I16(o), VoxelData::I16(p)) => o.extend(p),
            (VoxelData::F32(o), VoxelData::F32(p)) => o.extend(p),
            _ => unreachable!("one source reads one voxel type"),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::histogram::boundary::boundary_stats;
    use crate::histogram::{histogram_1d, histogram_2d};

    /// Equal counts; means equal up to the order of their sums.
    #[expect(
        clippy::float_cmp,
        reason = "the edges and the largest gradient come from the same values in any order"
    )]
    pub(crate) fn assert_close(a: &BoundaryStats, b: &BoundaryStats) {
        assert_eq!(a.counts, b.counts);
        assert_eq!(a.cells.counts, b.cells.counts);
        assert_eq!(a.value_range, b.value_range);
        assert_eq!(a.cells.gradient_max, b.cells.gradient_max);
        let close = |x: &[f64], y: &[f64]| {
            x.len() == y.len()
                && x.iter()
                    .zip(y)
                    .all(|(p, q)| (p - q).abs() <= 1e-9 * p.abs().max(q.abs()).max(1e-300))
        };
        assert!(close(&a.g, &b.g), "g {:?} vs {:?}", a.g, b.g);
        assert!(close(&a.h, &b.h), "h");
        assert!(close(&a.cells.h, &b.cells.h), "cell h");
    }

    /// A blob with noise and a NaN: streamed in slabs of 16 it counts what the whole volume
    /// counts, for every voxel type's path, with the same boundary statistics and brick ranges.
    #[test]
    fn slabs_count_what_the_whole_volume_counts() {
        // Three bricks along x (the last short), two along y and z.
        let dims = [67, 33, 41];
        let n = dims.iter().product::<usize>();
        let value = |i: usize| {
            let (x, y, z) = (i % 67, (i / 67) % 33, i / (67 * 33));
            let r2 =
                (x as f64 - 31.0).powi(2) + (y as f64 - 15.0).powi(2) + (z as f64 - 20.0).powi(2);
            1000.0 * (-r2 / 160.0).exp() + ((i * 7919) % 97) as f64 + 300.0 * (x / 45) as f64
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
                        .map(|i| {
                            if i == 40_000 {
                                f32::NAN
                            } else {
                                value(i) as f32
                            }
                        })
                        .collect(),
                ),
            )
            .unwrap(),
        ];
        // Slabs of one and two slices: a slice's both neighbours, or one, in other slabs.
        for (volume, depth) in volumes.iter().flat_map(|v| [(v, 1), (v, 2), (v, 16)]) {
            let progress = Progress::new();
            let slabs = Depth(VolumeSlabs(volume), depth);
            let streamed = histograms(&slabs, 64, 48, 40, &progress).unwrap();
            assert_eq!(
                streamed.one_d,
                histogram_1d(volume, 64, &progress).unwrap(),
                "{} in slabs of {depth}",
                volume.name()
            );
            assert_eq!(
                streamed.two_d,
                histogram_2d(volume, 48, 40, &progress).unwrap(),
                "{}",
                volume.name()
            );
            assert_eq!(streamed.nonfinite, volume.nonfinite());
            assert_eq!(
                streamed.brick_ranges,
                BrickRanges::new(volume, BRICK_EDGE, BRICK_RANGE_MARGIN, &progress).unwrap()
            );
            assert_close(
                &streamed.boundary,
                &boundary_stats(volume, 64, &progress).unwrap(),
            );
        }
        // A grid whose cells take 16-bit keys (`scatter`), counted over many slabs and both
        // threads, then unpacked once.
        for volume in &volumes {
            let progress = Progress::new();
            let streamed = histograms(&Depth(VolumeSlabs(volume), 2), 64, 256, 128, &progress);
            assert_eq!(
                streamed.unwrap().two_d,
                histogram_2d(volume, 256, 128, &progress).unwrap(),
                "{} at 256 × 128",
                volume.name()
            );
        }
    }

    /// A slab source read `.1` slices at a time.
    struct Depth<'a>(VolumeSlabs<'a>, usize);

    impl SlabSource for Depth<'_> {
        fn dims(&self) -> [usize; 3] {
            self.0.dims()
        }
        fn spacing(&self) -> [f64; 3] {
            self.0.spacing()
        }
        fn slab_depth(&self) -> usize {
            self.1
        }
        fn read_slices(&self, z: Range<usize>) -> Result<VoxelData, Problem> {
            self.0.read_slices(z)
        }
    }

    /// Runs of slices counted apart (as cluster workers count them), in any order and of any
    /// length, add up to the whole pass: equal counts and brick ranges, boundary means up to
    /// the order of their sums.
    #[test]
    fn runs_of_slices_counted_apart_add_up_to_the_whole() {
        let dims = [23, 19, 37];
        let n = dims.iter().product::<usize>();
        let data = (0..n)
            .map(|i| {
                let (x, y, z) = (i % 23, (i / 23) % 19, i / (23 * 19));
                (((x * x + 2 * y * y + 3 * z * z) % 4000) as u16) + ((i * 7919) % 53) as u16
            })
            .collect();
        let volume = Volume::new("runs", dims, [0.8, 1.0, 1.7], VoxelData::U16(data)).unwrap();
        let source = VolumeSlabs(&volume);
        let progress = Progress::new();
        let whole = histograms(&source, 50, 30, 20, &progress).unwrap();
        // Runs of 1, 7, 16 and 13 slices, the last first.
        let runs = [24..37, 0..1, 1..8, 8..24];
        let ranges = runs
            .iter()
            .map(|r| range_pass(&source, r.clone(), &progress).unwrap())
            .reduce(|a, b| a.merge(&b))
            .unwrap();
        let edges = Edges::new(&ranges, Bins::new(50, 30, 20));
        let counts = runs
            .iter()
            .map(|r| count_pass(&source, r.clone(), &edges, &progress).unwrap())
            .reduce(|a, b| a.merge(&b))
            .unwrap();
        let parts = finish(dims, ranges, &edges, counts);
        assert_eq!(parts.one_d, whole.one_d);
        assert_eq!(parts.two_d, whole.two_d);
        assert_eq!(parts.brick_ranges, whole.brick_ranges);
        assert_eq!(
            (parts.range, parts.nonfinite),
            (whole.range, whole.nonfinite)
        );
        assert_close(&parts.boundary, &whole.boundary);
    }

    /// Slabs of a volume whose reads fail a set number of times (a server that goes away).
    struct Flaky<'a> {
        slabs: VolumeSlabs<'a>,
        failures_left: std::sync::atomic::AtomicUsize,
    }

    impl SlabSource for Flaky<'_> {
        fn dims(&self) -> [usize; 3] {
            self.slabs.dims()
        }
        fn spacing(&self) -> [f64; 3] {
            self.slabs.spacing()
        }
        fn slab_depth(&self) -> usize {
            8
        }
        fn read_slices(&self, z: Range<usize>) -> Result<VoxelData, Problem> {
            use std::sync::atomic::Ordering;
            // Every read from the third on fails while failures are left.
            if z.start >= 16
                && self
                    .failures_left
                    .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1))
                    .is_ok()
            {
                return Err(Problem::Header(format!("slices {z:?}: connection reset")));
            }
            self.slabs.read_slices(z)
        }
    }

    /// A pass that may pause waits at the failed slab and, resumed, counts what an unbroken
    /// pass counts; cancelled while paused it stops; not allowed to pause, it fails.
    #[test]
    fn a_paused_pass_resumes_where_it_stopped() {
        let dims = [20, 18, 40];
        let n = dims.iter().product::<usize>();
        let data = (0..n).map(|i| ((i * 7919) % 997) as u16).collect();
        let volume = Volume::new("flaky", dims, [1.0; 3], VoxelData::U16(data)).unwrap();
        let flaky = |failures: usize| Flaky {
            slabs: VolumeSlabs(&volume),
            failures_left: failures.into(),
        };
        let whole = histograms(&VolumeSlabs(&volume), 32, 16, 8, &Progress::new()).unwrap();

        let failing = Progress::new();
        let err = histograms(&flaky(1), 32, 16, 8, &failing).unwrap_err();
        assert!(matches!(err, StreamError::Read(_)), "{err}");

        for cancel in [false, true] {
            let progress = Progress::new();
            progress.allow_pause();
            let source = flaky(2);
            let outcome = std::thread::scope(|scope| {
                let pass = scope.spawn(|| histograms(&source, 32, 16, 8, &progress));
                // Two failures: two pauses, each resumed (or the first cancelled).
                for _ in 0..if cancel { 1 } else { 2 } {
                    while progress.paused().is_none() {
                        std::thread::yield_now();
                    }
                    assert!(progress.paused().unwrap().contains("connection reset"));
                    assert!(progress.fraction() > 0.0 && progress.fraction() < 1.0);
                    if cancel {
                        progress.cancel();
                    } else {
                        progress.resume();
                    }
                }
                pass.join().unwrap()
            });
            if cancel {
                assert!(matches!(outcome, Err(StreamError::Cancelled(_))));
            } else {
                let resumed = outcome.unwrap();
                assert!(resumed.one_d == whole.one_d && resumed.two_d == whole.two_d);
                assert!(resumed.brick_ranges == whole.brick_ranges);
                assert_close(&resumed.boundary, &whole.boundary);
            }
        }
    }
}
