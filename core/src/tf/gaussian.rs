//! Gaussian opacity primitives with the vtk.js `PiecewiseGaussianWidget` parameters.
//!
//! The shape is a port of `computeOpacities` in vtk.js's
//! `Sources/Interaction/Widgets/PiecewiseGaussianWidget/index.js`, for one Gaussian. vtk.js works
//! on a normalized [0, 1] axis with `xBias` in the same units as `width`; voltf keeps `position`
//! and `width` in data values and `x_bias` as a fraction of `width`, so that the formula runs on
//! u = (x − position)/width with the widget's width 1. vtk.js takes the maximum over its
//! Gaussians; voltf adds them (see [`super::Tf1d::opacity_at`]).

use serde::{Deserialize, Serialize};

/// A Gaussian opacity bump that is moved and shaped as one object.
///
/// Parameters as vtk.js's `PiecewiseGaussianWidget` has them, but `position` and `width` in data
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

impl Gaussian {
    /// A symmetric Gaussian (both biases 0) of `height` at `position`, zero beyond ± `width`.
    pub fn new(position: f64, height: f64, width: f64) -> Self {
        Self {
            position,
            height,
            width,
            x_bias: 0.0,
            y_bias: 0.0,
        }
    }

    /// The opacity this Gaussian contributes at data value `x`: `height` at the peak, 0 beyond
    /// `position ± width`. A width of 0 (or less) leaves only the peak itself, as vtk.js's
    /// smallest width does at its sampling.
    #[expect(
        clippy::float_cmp,
        reason = "vtk.js singles out these exact values (a bias of ±width, x on the skewed peak)"
    )]
    pub fn opacity_at(&self, x: f64) -> f64 {
        let (p, w) = (self.position, self.width);
        // vtk.js clamps the bump to position ± width before anything else; the `!` keeps NaN out.
        let inside = x >= p - w && x <= p + w;
        if !inside {
            return 0.0;
        }
        if w <= 0.0 {
            return self.height;
        }
        let u = (x - p) / w;
        let b = self.x_bias;

        // Move u according to the bias so that the peak sits at u = b and both sides still reach
        // ±1 at the ends: vtk.js's x0, here already divided by the width (its x1).
        //
        // One deliberate difference: vtk.js leaves x unchanged when it lies exactly on the skewed
        // peak (`x === position + xBias`), which gives exp(−4b²)·height at the one point where
        // both neighbouring branches tend to the full height. That is a hole in the curve, not
        // a shape anyone asked for, so here the peak takes the limit (x1 = 0) like its
        // neighbours; with no bias both agree.
        let x1 = if b == 0.0 {
            u
        } else if u == b {
            0.0
        } else if u > b {
            if b == 1.0 { 0.0 } else { (u - b) / (1.0 - b) }
        } else if b == -1.0 {
            0.0
        } else {
            -(u - b) / (1.0 + b)
        };

        // Blend a Gaussian and a parabola for y_bias in [0, 1], a parabola and a step for
        // y_bias in [1, 2].
        let gaussian = (-(4.0 * x1 * x1)).exp();
        let parabola = 1.0 - x1 * x1;
        let step = 1.0;
        let yb = self.y_bias;
        let shape = if yb < 1.0 {
            yb * parabola + (1.0 - yb) * gaussian
        } else {
            (2.0 - yb) * parabola + (yb - 1.0) * step
        };
        self.height * shape
    }

    /// The data values outside which this Gaussian is zero: `[position − width, position + width]`.
    pub fn support(&self) -> [f64; 2] {
        [self.position - self.width, self.position + self.width]
    }
}
