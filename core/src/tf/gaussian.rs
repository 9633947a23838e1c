//! Gaussian opacity primitives with the vtk.js PiecewiseGaussianWidget parameters.

use serde::{Deserialize, Serialize};

/// A Gaussian opacity bump that is moved and shaped as one object.
///
/// Parameters as vtk.js's PiecewiseGaussianWidget has them, but `position` and `width` in data
/// values instead of the widget's normalized [0, 1] axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gaussian {
    /// Data value of the peak.
    pub position: f64,
    /// Opacity at the peak, in [0, 1].
    pub height: f64,
    /// Half-width in data values: the bump is zero beyond `position ± width`.
    pub width: f64,
    /// Skews the bump sideways, in [−1, 1] of `width` (vtk.js `xBias`).
    #[serde(default)]
    pub x_bias: f64,
    /// Flattens the top (> 0) or sharpens it, in [0, 2] (vtk.js `yBias`).
    #[serde(default)]
    pub y_bias: f64,
}
