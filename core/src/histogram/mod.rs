//! 1D and 2D histograms of a volume, with numpy's exact bin semantics.
//!
//! - [`histogram_1d`]: value counts (`numpy.histogram`);
//! - [`histogram_2d`]: value × gradient-magnitude counts (`numpy.histogram2d`), the plane a
//!   2D transfer function is drawn on (Kniss et al.; Kindlmann & Durkin);
//! - [`boundary::boundary_stats`]: per value bin, Kindlmann & Durkin's mean |∇f| and f″ along
//!   the gradient, the position function and the boundary-emphasis opacity they give;
//! - [`histogram_2d_and_boundary`]: both of the last two, in one pass over an integer volume;
//! - [`log_normalized`] and [`percentile_range`] for display.
//!
//! [`edges`] holds the bin rule both share; `counter` the per-thread counting tables.
//! Counts are exact u64. Both histograms run in parallel (rayon), report progress and stop
//! between chunks once cancelled.

mod axes;
pub mod blur;
pub mod boundary;
mod cells;
mod counter;
mod derivatives;
mod display;
pub mod edges;
mod joint;
mod keys;
mod one_d;
mod scatter;
pub mod streamed;
mod two_d;

pub use axes::{
    SECOND_DERIVATIVE_QUANTILE, histogram_2d_channels, histogram_2d_second_derivative,
    second_derivative_range,
};
pub use boundary::histogram_2d_and_boundary;
pub use display::{log_normalized, percentile_range};
pub use one_d::{Histogram1d, histogram_1d};
pub use two_d::{Histogram2d, MAX_BINS, MAX_CELLS, histogram_2d};
