//! Pre-integrated classification (§8 of the report): the table of segment colour and opacity
//! for every (front scalar, back scalar) pair, exact or fast.
//!
//! For a 1D TF (colour c, opacity a per `opacity_unit_distance` u, σ = −ln(1 − min(a, 1−10⁻⁶))/u),
//! a value range [lo, hi], a table size N and a segment length d (world units):
//! - entry (i, j) has front scalar s_f = lo + (hi−lo)(i+½)/N and back scalar
//!   s_b = lo + (hi−lo)(j+½)/N;
//! - α = 1 − exp(−d ∫₀¹ σ(s(w)) dw), C = d ∫₀¹ σ(s(w)) c(s(w)) exp(−d ∫₀^w σ) dw with
//!   s(w) = (1−w)s_f + w·s_b;
//! - premultiplied RGBA, stored row-major with the back index as the row: entry (i, j) at
//!   offset ((j·N) + i)·4.
//!
//! The TF enters as linear pieces ([`LinearTf`]): [`preintegrate_tf`] follows the TF itself
//! (knots at its nodes and at the bin centres, refined to [`linear_tf::TOLERANCE`]), so every
//! entry is within 10⁻³ of the TF's own integral and the diagonal is exact; [`preintegrate`]
//! takes a [`Lut1d`] read linearly between texel centres and is exact *for that function*.
//! `exact` explains the O(N²) method and its error bound; `fast` is the Engel–Kraus–Ertl
//! approximation.

mod batch;
mod composite;
pub mod engine;
mod exact;
mod fast;
mod fastmath;
mod fine;
mod iso;
pub mod linear_tf;
mod medium;
pub mod picture;
mod sampled;

use crate::Progress;
pub use crate::preset::PreintegrationMode;
use crate::tf::{IsoSurface, Lut1d, Tf1d};
pub use linear_tf::LinearTf;

/// The smallest and largest table sizes N.
pub const SIZE_RANGE: std::ops::RangeInclusive<usize> = 2..=4096;

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreintParams {
    /// Table size N (N × N entries).
    pub size: usize,
    /// Data-value range [lo, hi] the table spans.
    pub range: [f64; 2],
    /// Segment length d, world units (the ray-casting step).
    pub step_len_world: f64,
    /// World distance over which an opacity `a` of the TF is reached.
    pub opacity_unit_distance: f64,
    /// Exact or fast.
    pub mode: PreintegrationMode,
    /// Fast mode only: clamp colour channels to α (hides colour bleeding).
    pub clamp_fast: bool,
    /// Scale opacity by the scalar difference across the segment (the report's Fig. 40).
    pub gradient_weighting: Option<GradientWeighting>,
}

impl PreintParams {
    /// Exact mode, no clamping, no weighting.
    pub fn new(size: usize, range: [f64; 2], step_len_world: f64) -> Self {
        Self {
            size,
            range,
            step_len_world,
            opacity_unit_distance: 1.0,
            mode: PreintegrationMode::Exact,
            clamp_fast: false,
            gradient_weighting: None,
        }
    }
}

/// Opacity weighting by directional gradient (the report's Fig. 40): entries far from the
/// diagonal, where the scalar changes a lot over one step, keep their opacity; homogeneous
/// ones near the diagonal are faded.
///
/// weight = w_min + (1 − w_min)·min(1, |s_b − s_f| / full_at); the entry's premultiplied RGBA
/// is multiplied by the weight, so colour ≤ α still holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientWeighting {
    /// Weight of homogeneous segments (s_f = s_b), in [0, 1].
    pub min_weight: f64,
    /// Scalar difference |s_b − s_f| (data units) from which the full weight applies; > 0.
    pub full_at: f64,
}

/// Why a table could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PreintError {
    /// N outside [`SIZE_RANGE`].
    #[error("table size {0} is outside 2..=4096")]
    Size(usize),
    /// The range is not finite with lo < hi.
    #[error("value range [{0}, {1}] is not finite with low < high")]
    Range(f64, f64),
    /// The step or unit distance is not a positive number.
    #[error("{what} {value} is not a positive length")]
    Length {
        /// Which length.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The TF table is empty.
    #[error("the transfer function table is empty")]
    EmptyTf,
    /// Gradient weighting parameters out of range.
    #[error(
        "gradient weighting: min_weight {min_weight} must be in [0, 1] and full_at {full_at} positive"
    )]
    Weighting {
        /// The minimum weight given.
        min_weight: f64,
        /// The full-weight difference given.
        full_at: f64,
    },
    /// An iso-surface is not finite or has a colour outside [0, 1].
    #[error("{0}")]
    Iso(crate::tf::iso::IsoError),
    /// The inputs overflow the arithmetic (an extreme step, unit distance or range): refused
    /// rather than written with NaN or infinite entries.
    #[error(
        "the table would not be finite (step {step} world units, opacity unit distance {unit}, \
         range [{lo}, {hi}]): the numbers are too extreme"
    )]
    NotFinite {
        /// The step length.
        step: f64,
        /// The opacity unit distance.
        unit: f64,
        /// The range's low end.
        lo: f64,
        /// The range's high end.
        hi: f64,
    },
    /// The caller cancelled the computation.
    #[error("cancelled")]
    Cancelled,
}

impl From<crate::Cancelled> for PreintError {
    fn from(_: crate::Cancelled) -> Self {
        Self::Cancelled
    }
}

/// A pre-integrated table: N × N premultiplied RGBA, row = back index.
#[derive(Clone, Debug, PartialEq)]
pub struct PreintTable {
    /// N.
    pub size: usize,
    /// The parameters it was computed with.
    pub params: PreintParams,
    /// Entry (i, j) at index j·N + i.
    pub rgba: Vec<[f32; 4]>,
    /// Fast mode: entries whose colour exceeded α on some channel (before clamping); 0 in
    /// exact mode.
    pub bleeding_entries: usize,
}

impl PreintTable {
    /// Entry with front index `i` and back index `j`.
    pub fn at(&self, i: usize, j: usize) -> [f32; 4] {
        self.rgba[j * self.size + i]
    }

    /// The front or back scalar of index `i`: lo + (hi − lo)(i + ½)/N.
    pub fn scalar_at(&self, i: usize) -> f64 {
        let [lo, hi] = self.params.range;
        lo + (hi - lo) * (i as f64 + 0.5) / self.size as f64
    }

    /// N·N·4 little-endian `f32`, in the documented layout.
    pub fn to_f32_le_bytes(&self) -> Vec<u8> {
        self.rgba
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect()
    }
}

/// Computes the table for `lut` (opacities per `params.opacity_unit_distance`) with the enabled
/// `iso` surfaces painted in; `lut` is read linearly between its texel centres.
pub fn preintegrate(
    lut: &Lut1d,
    iso: &[IsoSurface],
    params: &PreintParams,
) -> Result<PreintTable, PreintError> {
    preintegrate_with_progress(lut, iso, params, &Progress::new())
}

/// [`preintegrate`], reporting progress to `progress` and stopping with
/// [`PreintError::Cancelled`] soon after it is cancelled.
pub fn preintegrate_with_progress(
    lut: &Lut1d,
    iso: &[IsoSurface],
    params: &PreintParams,
    progress: &Progress,
) -> Result<PreintTable, PreintError> {
    if lut.is_empty() {
        return Err(PreintError::EmptyTf);
    }
    preintegrate_linear(&LinearTf::from_lut(lut), iso, params, progress)
}

/// Computes the table for the TF itself: [`LinearTf::from_tf1d`] over the table's range with a
/// knot at each bin centre, then the pieces' integrals (what the CLI and the workbench use).
pub fn preintegrate_tf(
    tf: &Tf1d,
    iso: &[IsoSurface],
    params: &PreintParams,
    progress: &Progress,
) -> Result<PreintTable, PreintError> {
    check_params(params)?;
    let pieces = LinearTf::from_tf1d(tf, params.range, params.size);
    preintegrate_linear(&pieces, iso, params, progress)
}

/// Whether every channel of `rgba` is finite: a branch-free test of the exponent bits, which
/// vectorizes, over parallel chunks.
fn all_finite(rgba: &[[f32; 4]]) -> bool {
    use rayon::prelude::*;
    const EXPONENT: u32 = 0x7f80_0000;
    rgba.par_chunks(1 << 14).all(|chunk| {
        !chunk
            .as_flattened()
            .iter()
            .fold(false, |bad, v| bad | (v.to_bits() & EXPONENT == EXPONENT))
    })
}

/// Refuses parameters no table can be computed for.
fn check_params(params: &PreintParams) -> Result<(), PreintError> {
    let size = params.size;
    if !SIZE_RANGE.contains(&size) {
        return Err(PreintError::Size(size));
    }
    let [lo, hi] = params.range;
    // The span too must be finite: [−1e308, 1e308] has finite ends and an infinite width.
    if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
        return Err(PreintError::Range(lo, hi));
    }
    Ok(())
}

/// Computes the table for `tf`'s linear pieces ([`preintegrate_tf`] and [`preintegrate`] both
/// end here).
pub fn preintegrate_linear(
    tf: &LinearTf,
    iso: &[IsoSurface],
    params: &PreintParams,
    progress: &Progress,
) -> Result<PreintTable, PreintError> {
    check_params(params)?;
    let size = params.size;
    let [lo, hi] = params.range;
    for (what, value) in [
        ("step length", params.step_len_world),
        ("opacity unit distance", params.opacity_unit_distance),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(PreintError::Length { what, value });
        }
    }
    if tf.is_empty() {
        return Err(PreintError::EmptyTf);
    }
    if let Some(w) = params.gradient_weighting
        && !((0.0..=1.0).contains(&w.min_weight) && w.full_at.is_finite() && w.full_at > 0.0)
    {
        return Err(PreintError::Weighting {
            min_weight: w.min_weight,
            full_at: w.full_at,
        });
    }
    crate::tf::IsoTable::new(iso.to_vec()).map_err(PreintError::Iso)?;
    progress.check()?;
    let tf = sampled::SampledTf::new(tf, params.opacity_unit_distance);
    let bin_width = (hi - lo) / size as f64;
    let centers: Vec<f64> = (0..size)
        .map(|i| lo + bin_width * (i as f64 + 0.5))
        .collect();
    let iso = iso::IsoPaint::new(iso, centers);
    let (mut rgba, bleeding_entries) = match params.mode {
        PreintegrationMode::Exact => {
            let input = exact::ExactInput {
                tf: &tf,
                range: params.range,
                size,
                step_len_world: params.step_len_world,
                iso: &iso,
            };
            (exact::exact_table(&input, progress)?, 0)
        }
        PreintegrationMode::Fast => {
            let input = fast::FastInput {
                tf: &tf,
                range: params.range,
                size,
                step_len_world: params.step_len_world,
                iso: &iso,
                clamp: params.clamp_fast,
            };
            fast::fast_table(&input)
        }
    };
    if let Some(w) = params.gradient_weighting {
        apply_gradient_weighting(&mut rgba, size, bin_width, w);
    }
    // A last guard for inputs whose arithmetic overflows (a step of 1e300, a unit distance of
    // 1e-39): no caller ever receives NaN or infinite entries.
    if !all_finite(&rgba) {
        return Err(PreintError::NotFinite {
            step: params.step_len_world,
            unit: params.opacity_unit_distance,
            lo,
            hi,
        });
    }
    Ok(PreintTable {
        size,
        params: *params,
        rgba,
        bleeding_entries,
    })
}

/// Multiplies entry (i, j)'s premultiplied RGBA by
/// w_min + (1 − w_min)·min(1, |i − j|·Δ / full_at).
fn apply_gradient_weighting(
    rgba: &mut [[f32; 4]],
    size: usize,
    bin_width: f64,
    w: GradientWeighting,
) {
    let weights: Vec<f32> = (0..size)
        .map(|n| {
            let t = (n as f64 * bin_width / w.full_at).min(1.0);
            (w.min_weight + (1.0 - w.min_weight) * t) as f32
        })
        .collect();
    for (j, row) in rgba.chunks_exact_mut(size).enumerate() {
        for (i, px) in row.iter_mut().enumerate() {
            let k = weights[i.abs_diff(j)];
            *px = px.map(|v| v * k);
        }
    }
}
