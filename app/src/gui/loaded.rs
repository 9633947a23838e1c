//! A volume opened with its histograms and boundary statistics: what every panel, editor and view of the workbench reads.

use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::histogram::boundary::BoundaryStats;
use voltf_core::histogram::{Histogram1d, Histogram2d};
use voltf_core::io::zarr_bricks::ZarrBricks;
use voltf_render::{FieldRanges, SceneVolume};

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
    /// The bricks of the image the volume stands in for, when it is too large to load (the
    /// volume is then a coarse level): the viewport renders them.
    pub bricks: Option<Arc<ZarrBricks>>,
    /// What the viewports, exports and thumbnails draw: the volume, or the image's bricks
    /// with the volume standing in.
    pub scene: SceneVolume,
    /// The histograms and boundary statistics are still the stand-in's: the full-resolution
    /// ones, streamed meanwhile, replace them (and give the bricks their ranges).
    pub stand_in: bool,
    /// Every channel of a multi-channel image (`volume` is channel 0); `None` for one channel.
    pub channels: Option<ImageChannels>,
    /// The f″ axis of its 2D TFs ([`voltf_core::histogram::second_derivative_range`]).
    pub second_derivative_range: [f64; 2],
    /// Its value × f″ histogram over that axis (the 2D editor's background for an f″ axis),
    /// from every plane up to 16 M voxels, else evenly spaced planes.
    pub histogram_second: Histogram2d,
}

impl Loaded {
    /// The extents the 2D TF's axes span: the 2D histogram's |∇f| axis, the f″ range, each
    /// channel's value range.
    pub fn field_ranges(&self) -> FieldRanges {
        let channels = match &self.channels {
            Some(c) => c.volumes.iter().map(|v| v.range()).collect(),
            None => vec![self.volume.range()],
        };
        FieldRanges {
            value_range: self.histogram_2d.value_range,
            gradient_max: self.histogram_2d.gradient_range[1],
            second_derivative: self.second_derivative_range,
            channels,
            channel_gradient_max: self
                .channels
                .as_ref()
                .map_or_else(Vec::new, |c| c.gradient_max.clone()),
            channel_second_derivative: self
                .channels
                .as_ref()
                .map_or_else(Vec::new, |c| c.second_derivative.clone()),
        }
    }
}

/// The channels of a multi-channel image, each with its 1D histogram (the Channels pane's and
/// the 1D editor's when it edits that channel).
pub struct ImageChannels {
    /// The channels, in the image's order, on one grid.
    pub volumes: Vec<Arc<Volume>>,
    /// Each channel's value histogram.
    pub histograms: Vec<Histogram1d>,
    /// Each channel's largest gradient magnitude (its 2D TF's |∇| axis).
    pub gradient_max: Vec<f64>,
    /// Each channel's f″ axis ([`voltf_core::histogram::second_derivative_range`]).
    pub second_derivative: Vec<[f64; 2]>,
}
