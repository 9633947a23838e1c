//! A volume opened with its histograms and boundary statistics: what every panel, editor and view of the workbench reads.

use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::histogram::boundary::BoundaryStats;
use voltf_core::histogram::{Histogram1d, Histogram2d};

/// A volume with its histograms, ready to show.
pub struct Loaded {
    /// What the user typed to open it.
    pub source: String,
    /// The volume.
    pub volume: Arc<Volume>,
    /// Its 1D value histogram.
    pub histogram_1d: Histogram1d,
    /// Its value × gradient-magnitude histogram.
    pub histogram_2d: Histogram2d,
    /// Its boundary statistics over the 1D histogram's bins (the editors' suggestions).
    pub boundary: BoundaryStats,
    /// The volume stands in for an image too large to load (a coarse level); the viewport
    /// renders the image's bricks, and the histograms are the stand-in's until the
    /// full-resolution ones, streamed meanwhile, replace them.
    pub stand_in: bool,
}
