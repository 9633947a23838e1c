//! Boundary statistics after Kindlmann & Durkin ("Semi-automatic generation of transfer
//! functions for direct volume rendering", IEEE VolVis 1998), the basis of the report's
//! semi-automatic TF generation (Engel & Ertl, EG 2002 STAR, §6).
//!
//! A boundary between two materials is modelled as a step blurred by a Gaussian of width σ:
//! along its normal f(x) = v₁ + (v₂ − v₁)·Φ(x/σ), so f′ = (v₂ − v₁)/(σ√(2π))·e^(−x²/2σ²) and
//! f″ = −x/σ²·f′. Per value bin this module averages g(v) = |∇f| and h(v) = f″ along the
//! gradient (∇fᵀ H ∇f / |∇f|²) over the voxels with that value; then
//! - σ = g_max / (√e · h_max), since |f″| peaks at x = ±σ with f′(σ) = f′(0)·e^(−½) (exact on
//!   a clean boundary; on a scan the extremes come from its sparsest bins, so the suggestions
//!   use [`BoundaryStats::blur_sigma`] instead, the slope of f″/f′ across the cells);
//! - the position function p(v) = −σ²·h(v)/g(v) is the signed distance x from the boundary's
//!   centre of the voxels with value v;
//! - a boundary-emphasis opacity α(v) = b(p(v)) with b a tent around 0 makes the boundaries
//!   opaque and the materials between them clear.
//!
//! Derivatives are central differences in world units (one-sided at the borders, as
//! `numpy.gradient`; second derivatives with the border voxel repeated); bins follow the 1D
//! histogram's rule over [`Volume::range`]. Voxels whose gradient is 0 count in g but not in h.

use rayon::prelude::*;

pub(crate) use super::cells::cell_scale;
pub use super::cells::{CELL_GRADIENT_BINS, SumParts};
use super::derivatives::{Scratch, plane_derivatives};
use super::edges::UniformBins;
use super::two_d::{Histogram2d, check_bins, histogram_2d};
use crate::{Cancelled, Progress, Volume};

/// Per value bin means of |∇f| and of f″ along ∇f.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryStats {
    /// Outer edges of the value axis, as the 1D histogram's.
    pub value_range: [f64; 2],
    /// Mean gradient magnitude per bin, data units per world unit (0 for an empty bin).
    pub g: Vec<f64>,
    /// Mean second directional derivative along the gradient per bin, data units per world
    /// unit² (0 for a bin without a voxel of non-zero gradient).
    pub h: Vec<f64>,
    /// Finite voxels per bin.
    pub counts: Vec<u64>,
    /// The same statistics per (value bin, |∇| bin) cell, which keep apart the boundaries
    /// whose value spans overlap (Kindlmann & Durkin's histogram volume, reduced to h).
    pub cells: Cells,
}

/// Per (value, |∇|) cell: voxel counts and mean f″ along ∇f, value bins fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Cells {
    /// |∇| bins over [0, `gradient_max`].
    pub gradient_bins: usize,
    /// The largest gradient magnitude, data units per world unit.
    pub gradient_max: f64,
    /// Voxels per cell (index `value_bin + bins · gradient_bin`).
    pub counts: Vec<u64>,
    /// Mean f″ along ∇f per cell (0 where no voxel had a non-zero gradient).
    pub h: Vec<f64>,
}

/// Bins whose mean gradient is below this fraction of the largest carry no boundary: the
/// position function is undefined there (homogeneous material, noise).
pub const MIN_BOUNDARY_GRADIENT: f64 = 0.05;

impl Cells {
    /// The cells as the σ estimate reads them.
    pub fn view(&self) -> super::blur::CellView<'_> {
        super::blur::CellView {
            counts: &self.counts,
            h: &self.h,
            gradient_bins: self.gradient_bins,
            gradient_max: self.gradient_max,
        }
    }
}

impl BoundaryStats {
    /// Bins.
    pub fn bins(&self) -> usize {
        self.g.len()
    }

    /// Bin centres, data units.
    pub fn centres(&self) -> Vec<f64> {
        let [lo, hi] = self.value_range;
        let n = self.bins() as f64;
        (0..self.bins())
            .map(|k| lo + (hi - lo) * (k as f64 + 0.5) / n)
            .collect()
    }

    /// The boundary width σ, world units: g_max / (√e · h_max) over the bins (0 when the volume
    /// has no gradient).
    pub fn sigma(&self) -> f64 {
        let g_max = self.g.iter().copied().fold(0.0, f64::max);
        let h_max = self.h.iter().map(|h| h.abs()).fold(0.0, f64::max);
        if g_max > 0.0 && h_max > 0.0 {
            g_max / (std::f64::consts::E.sqrt() * h_max)
        } else {
            0.0
        }
    }

    /// The boundary width σ of a scan, world units: the voxel-weighted median of the cells' local
    /// estimates σ² = −1/(g·∂q/∂v), q = f″/f′ (`blur.rs`), robust to noise and sparse bins where
    /// [`BoundaryStats::sigma`] is not; [`BoundaryStats::sigma`] where no cell gives an estimate
    /// (a noise-free boundary fills only its arc's cells).
    pub fn blur_sigma(&self) -> f64 {
        let slope = super::blur::slope_sigma(self.cells.view(), self.value_range, None);
        if slope > 0.0 { slope } else { self.sigma() }
    }

    /// The position function p(v) = −σ²·h(v)/g(v) per bin, world units from the nearest
    /// boundary's centre; `None` where the bin holds no boundary (its mean gradient is below
    /// [`MIN_BOUNDARY_GRADIENT`] of the largest, or it is empty).
    pub fn position(&self) -> Vec<Option<f64>> {
        let sigma = self.sigma();
        let g_max = self.g.iter().copied().fold(0.0, f64::max);
        self.g
            .iter()
            .zip(&self.h)
            .zip(&self.counts)
            .map(|((&g, &h), &count)| {
                (count > 0 && g > 0.0 && g >= MIN_BOUNDARY_GRADIENT * g_max)
                    .then(|| -sigma * sigma * h / g)
            })
            .collect()
    }

    /// The boundary-emphasis opacity per bin: b(p(v)) with b a tent of `height` at 0 falling to
    /// 0 at ±`width` world units (0 where [`BoundaryStats::position`] is `None`).
    pub fn emphasis(&self, width: f64, height: f64) -> Vec<f64> {
        self.position()
            .into_iter()
            .map(|p| p.map_or(0.0, |p| height * (1.0 - p.abs() / width).max(0.0)))
            .collect()
    }
}

/// The boundary statistics of `volume` in `bins` value bins. Progress counts slices (twice: the
/// largest gradient for the cells' axis, then the statistics);
/// cancellation is checked between slices. An integer volume's derivatives are the f32 ones of
/// the joint pass ([`histogram_2d_and_boundary`]), a float volume's f64.
///
/// # Panics
/// When `bins` is 0.
pub fn boundary_stats(
    volume: &Volume,
    bins: usize,
    progress: &Progress,
) -> Result<BoundaryStats, Cancelled> {
    let edges = UniformBins::new(volume.range(), bins);
    let nz = volume.dims()[2];
    if super::joint::eligible(volume.voxel_type(), volume.range(), volume.spacing()) {
        // An integer volume's: the joint pass's f32 kernel, as every other path takes it.
        progress.set_total(2 * nz as u64);
        let max_squared = crate::gradient::max_squared_in(volume, progress)?;
        let (_, parts) = super::joint::joint_pass(volume, &edges, None, max_squared, progress)?;
        let sums = Sums::from_parts(&parts).expect("sums over the edges' bins");
        return Ok(sums.finish(edges.range(), max_squared.sqrt()));
    }
    // The |∇| axis of the cells (the central differences of `gradient`, the same rule).
    let gradient_max = crate::gradient::max_gradient_magnitude(volume, progress)?;
    progress.set_total(nz as u64);
    let g_scale = cell_scale(gradient_max);
    let value_bins = ValueBins::new(volume, &edges);
    let sums = (0..nz)
        .into_par_iter()
        .try_fold(
            || (Sums::new(bins), Scratch::default()),
            |(mut sums, mut scratch), z| {
                progress.check()?;
                plane_derivatives(volume, z, &mut scratch, |_, _, v, g, h| {
                    if !v.is_finite() {
                        return;
                    }
                    // Finite values lie within the edges of the finite range.
                    let bin = value_bins.bin(v);
                    let g_bin = ((g * g_scale) as usize).min(CELL_GRADIENT_BINS - 1);
                    sums.add(bin, g_bin, g, h);
                });
                progress.advance(1);
                Ok((sums, scratch))
            },
        )
        .map(|r| r.map(|(sums, _)| sums))
        .try_reduce(|| Sums::new(bins), |a, b| Ok(a.merged(&b)))?;
    Ok(sums.finish(edges.range(), gradient_max))
}

/// The 2D histogram of `value_bins × gradient_bins` and the boundary statistics over
/// `value_bins`: [`histogram_2d`] and [`boundary_stats`] of the volume, the boundary means up
/// to f32's rounding of the derivatives, in one pass over an integer volume's voxels after
/// the largest gradient's (the separate passes for a float volume). Progress counts two units
/// per slice; cancellation is checked between slabs.
///
/// # Panics
/// As [`histogram_2d`]: when a bin count, or their product, is past its bounds.
pub fn histogram_2d_and_boundary(
    volume: &Volume,
    value_bins: usize,
    gradient_bins: usize,
    progress: &Progress,
) -> Result<(Histogram2d, BoundaryStats), Cancelled> {
    if !super::joint::eligible(volume.voxel_type(), volume.range(), volume.spacing()) {
        let two_d = histogram_2d(volume, value_bins, gradient_bins, progress)?;
        return Ok((two_d, boundary_stats(volume, value_bins, progress)?));
    }
    check_bins(value_bins, gradient_bins);
    progress.set_total(2 * volume.dims()[2] as u64);
    let max_squared = crate::gradient::max_squared_in(volume, progress)?;
    let values = UniformBins::new(volume.range(), value_bins);
    let gradients = UniformBins::new([0.0, max_squared.sqrt()], gradient_bins);
    let (counts, sums) = super::joint::joint_pass(
        volume,
        &values,
        Some((&values, &gradients)),
        max_squared,
        progress,
    )?;
    let boundary = Sums::from_parts(&sums)
        .expect("sums over the plan's bins")
        .finish(values.range(), max_squared.sqrt());
    let two_d = Histogram2d {
        value_range: values.range(),
        gradient_range: gradients.range(),
        value_bins,
        gradient_bins,
        counts,
    };
    Ok((two_d, boundary))
}

/// A finite value's bin: looked up per integer value for 8- and 16-bit voxels (the same
/// [`UniformBins::bin_fast`], computed once per value instead of once per voxel: its edge
/// checks were a fifth of the statistics' time), computed for f32.
struct ValueBins<'a> {
    edges: &'a UniformBins,
    /// The lowest finite value, and the bin of each integer from it.
    table: Option<(f64, Vec<u16>)>,
}

impl<'a> ValueBins<'a> {
    fn new(volume: &Volume, edges: &'a UniformBins) -> Self {
        use crate::voxel::VoxelType;
        let [lo, hi] = volume.range();
        let integer = matches!(
            volume.voxel_type(),
            VoxelType::U8 | VoxelType::U16 | VoxelType::I16
        );
        let table = if integer && lo.is_finite() && hi >= lo && hi - lo < 65_536.0 {
            let n = (hi - lo) as usize + 1;
            (0..n)
                .map(|k| u16::try_from(edges.bin_fast(lo + k as f64)).ok())
                .collect::<Option<Vec<u16>>>()
                .map(|bins| (lo, bins))
        } else {
            None
        };
        Self { edges, table }
    }

    fn bin(&self, v: f64) -> usize {
        if let Some((lo, bins)) = &self.table
            && let Some(&bin) = bins.get((v - lo) as usize)
        {
            return usize::from(bin);
        }
        self.edges.bin_fast(v)
    }
}

/// One value bin's sums.
#[derive(Clone, Copy, Default)]
struct BinSums {
    g: f64,
    h: f64,
    count: u64,
    h_count: u64,
}

/// One (value, |∇|) cell's sums.
#[derive(Clone, Copy, Default)]
struct CellSums {
    h: f64,
    count: u64,
    h_count: u64,
}

/// Voxels in a row that fall in the same cell, summed in registers before they are added to
/// the tables (neighbouring voxels mostly share a cell: the tables are then touched once per
/// run instead of once per voxel, which was most of the statistics' time).
#[derive(Clone, Copy)]
struct Run {
    bin: usize,
    g_bin: usize,
    sums: BinSums,
}

/// Running sums per bin (shared with the streamed statistics). Bins and cells are arrays of
/// structs: one voxel touches one of each.
pub(crate) struct Sums {
    bins: Vec<BinSums>,
    cells: Vec<CellSums>,
    run: Option<Run>,
}

impl Sums {
    pub(crate) fn new(bins: usize) -> Self {
        Self {
            bins: vec![BinSums::default(); bins],
            cells: vec![CellSums::default(); bins * CELL_GRADIENT_BINS],
            run: None,
        }
    }

    pub(crate) fn add(&mut self, bin: usize, g_bin: usize, g: f64, h: Option<f64>) {
        let run = match &mut self.run {
            Some(run) if run.bin == bin && run.g_bin == g_bin => run,
            other => {
                if let Some(done) = other.take() {
                    self.flush(done);
                }
                self.run.insert(Run {
                    bin,
                    g_bin,
                    sums: BinSums::default(),
                })
            }
        };
        run.sums.g += g;
        run.sums.count += 1;
        if let Some(h) = h {
            run.sums.h += h;
            run.sums.h_count += 1;
        }
    }

    /// Adds a run's sums to its bin and cell.
    fn flush(&mut self, run: Run) {
        let cells = self.bins.len();
        let b = &mut self.bins[run.bin];
        b.g += run.sums.g;
        b.h += run.sums.h;
        b.count += run.sums.count;
        b.h_count += run.sums.h_count;
        let c = &mut self.cells[run.bin + cells * run.g_bin];
        c.h += run.sums.h;
        c.count += run.sums.count;
        c.h_count += run.sums.h_count;
    }

    /// The tables with the run in progress added.
    fn settled(mut self) -> Self {
        if let Some(run) = self.run.take() {
            self.flush(run);
        }
        self
    }

    pub(crate) fn merged(self, other: &Self) -> Self {
        let mut out = self.settled();
        if let Some(run) = other.run {
            out.flush(run);
        }
        for (a, b) in out.bins.iter_mut().zip(&other.bins) {
            a.g += b.g;
            a.h += b.h;
            a.count += b.count;
            a.h_count += b.h_count;
        }
        for (a, b) in out.cells.iter_mut().zip(&other.cells) {
            a.h += b.h;
            a.count += b.count;
            a.h_count += b.h_count;
        }
        out
    }

    /// The tables as plain arrays, for partial statistics computed elsewhere (another process)
    /// and added up.
    pub(crate) fn into_parts(self) -> SumParts {
        let sums = self.settled();
        SumParts {
            bin_g: sums.bins.iter().map(|b| b.g).collect(),
            bin_h: sums.bins.iter().map(|b| b.h).collect(),
            bin_count: sums.bins.iter().map(|b| b.count).collect(),
            bin_h_count: sums.bins.iter().map(|b| b.h_count).collect(),
            cell_h: sums.cells.iter().map(|c| c.h).collect(),
            cell_count: sums.cells.iter().map(|c| c.count).collect(),
            cell_h_count: sums.cells.iter().map(|c| c.h_count).collect(),
        }
    }

    /// The tables of [`Sums::into_parts`] again; `None` when the arrays' lengths do not fit
    /// `bins` value bins.
    pub(crate) fn from_parts(parts: &SumParts) -> Option<Self> {
        let bins = parts.bin_g.len();
        let cells = bins * CELL_GRADIENT_BINS;
        let lengths_fit = [&parts.bin_h, &parts.bin_g].iter().all(|v| v.len() == bins)
            && parts.bin_count.len() == bins
            && parts.bin_h_count.len() == bins
            && parts.cell_h.len() == cells
            && parts.cell_count.len() == cells
            && parts.cell_h_count.len() == cells;
        if !lengths_fit {
            return None;
        }
        let bin_sums = (0..bins)
            .map(|i| BinSums {
                g: parts.bin_g[i],
                h: parts.bin_h[i],
                count: parts.bin_count[i],
                h_count: parts.bin_h_count[i],
            })
            .collect();
        let cell_sums = (0..cells)
            .map(|i| CellSums {
                h: parts.cell_h[i],
                count: parts.cell_count[i],
                h_count: parts.cell_h_count[i],
            })
            .collect();
        Some(Self {
            bins: bin_sums,
            cells: cell_sums,
            run: None,
        })
    }

    pub(crate) fn finish(self, value_range: [f64; 2], gradient_max: f64) -> BoundaryStats {
        let sums = self.settled();
        let mean = |sum: f64, count: u64| if count > 0 { sum / count as f64 } else { 0.0 };
        let cells = Cells {
            gradient_bins: CELL_GRADIENT_BINS,
            gradient_max,
            h: sums.cells.iter().map(|c| mean(c.h, c.h_count)).collect(),
            counts: sums.cells.iter().map(|c| c.count).collect(),
        };
        BoundaryStats {
            cells,
            value_range,
            g: sums.bins.iter().map(|b| mean(b.g, b.count)).collect(),
            h: sums.bins.iter().map(|b| mean(b.h, b.h_count)).collect(),
            counts: sums.bins.iter().map(|b| b.count).collect(),
        }
    }
}
