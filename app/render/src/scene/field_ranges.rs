//! The extents of the fields a 2D TF's vertical or third axis may read besides the value: the
//! table's domain along that axis (the 2D histogram's axis for the same field).

use voltf_core::Volume;
use voltf_core::histogram::second_derivative_range;
use voltf_core::tf::two_d::Axis;

/// The extents a 2D TF table spans along |∇f| and f″ (data units per world unit, per world
/// unit²) and along other channels' values.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldRanges {
    /// The value axis's outer edges (the histograms'; the visibility histogram's bins).
    pub value_range: [f64; 2],
    /// The largest gradient magnitude (the |∇f| axis is `[0, gradient_max]`).
    pub gradient_max: f64,
    /// The f″ axis, normally [`second_derivative_range`] of the volume.
    pub second_derivative: [f64; 2],
    /// Channel c's value range at index c (for an axis that reads another channel).
    pub channels: Vec<[f64; 2]>,
    /// A multi-channel image's channel c's largest gradient magnitude at index c (its own 2D
    /// TF's |∇| axis; 0 or absent: not known, the axis spans [0, 1]).
    pub channel_gradient_max: Vec<f64>,
    /// Channel c's f″ axis at index c (absent: [−1, 1]).
    pub channel_second_derivative: Vec<[f64; 2]>,
}

impl Default for FieldRanges {
    fn default() -> Self {
        Self::gradient(0.0)
    }
}

impl FieldRanges {
    /// Only the gradient's extent known: f″ spans [−1, 1].
    pub fn gradient(gradient_max: f64) -> Self {
        Self {
            value_range: [0.0, 1.0],
            gradient_max,
            second_derivative: [-1.0, 1.0],
            channels: Vec::new(),
            channel_gradient_max: Vec::new(),
            channel_second_derivative: Vec::new(),
        }
    }

    /// The extents for `volume` given its largest gradient magnitude: f″ from
    /// [`second_derivative_range`] (a pass over 24 of its planes).
    pub fn of(volume: &Volume, gradient_max: f64) -> Self {
        Self {
            second_derivative: second_derivative_range(volume),
            ..Self::gradient(gradient_max)
        }
    }

    /// The extent along `axis`: `[0, gradient_max]` (`[0, 1]` for a constant volume), the f″
    /// range, or the channel's range (`[0, 1]` for one not known).
    pub fn range(&self, axis: Axis) -> [f64; 2] {
        match axis {
            Axis::GradientMagnitude => [
                0.0,
                if self.gradient_max > 0.0 {
                    self.gradient_max
                } else {
                    1.0
                },
            ],
            Axis::SecondDerivative => self.second_derivative,
            Axis::Channel(c) => self.channels.get(c).copied().unwrap_or([0.0, 1.0]),
        }
    }

    /// The extents of image channel `c`'s own fields, as [`FieldRanges::range`] reads them for
    /// a one-channel volume.
    pub fn of_channel(&self, c: usize) -> Self {
        Self {
            value_range: self.channels.get(c).copied().unwrap_or([0.0, 1.0]),
            gradient_max: self.channel_gradient_max.get(c).copied().unwrap_or(0.0),
            second_derivative: self
                .channel_second_derivative
                .get(c)
                .copied()
                .unwrap_or([-1.0, 1.0]),
            channels: self.channels.clone(),
            channel_gradient_max: Vec::new(),
            channel_second_derivative: Vec::new(),
        }
    }
}
