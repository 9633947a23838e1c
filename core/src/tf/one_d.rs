//! The 1D transfer function: colour nodes, opacity nodes and Gaussian primitives over data values.

use serde::{Deserialize, Serialize};

use super::{ColorSpace, Gaussian};

/// A colour node: colour `rgb` (linear, in [0, 1]) at data value `x`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColorNode {
    /// Data value.
    pub x: f64,
    /// Red, green, blue in [0, 1].
    pub rgb: [f64; 3],
}

fn default_midpoint() -> f64 {
    0.5
}

fn is_default_midpoint(m: &f64) -> bool {
    (*m - 0.5).abs() < f64::EPSILON
}

fn is_zero(s: &f64) -> bool {
    *s == 0.0
}

/// An opacity node: opacity `a` at data value `x`, and the shape of the curve from this node to
/// the next (vtkPiecewiseFunction's `midpoint` and `sharpness`; 0.5 and 0 mean linear).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpacityNode {
    /// Data value.
    pub x: f64,
    /// Opacity in [0, 1] per `opacity_unit_distance`.
    pub a: f64,
    /// Where, as a fraction of the interval to the next node, the curve reaches the mean of the
    /// two opacities; in [0, 1], default 0.5.
    #[serde(default = "default_midpoint", skip_serializing_if = "is_default_midpoint")]
    pub midpoint: f64,
    /// 0 = linear, 1 = a step at the midpoint; in [0, 1], default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sharpness: f64,
}

impl OpacityNode {
    /// A node with linear interpolation to the next one.
    pub fn linear(x: f64, a: f64) -> Self {
        Self {
            x,
            a,
            midpoint: 0.5,
            sharpness: 0.0,
        }
    }
}

/// The 1D transfer function: non-premultiplied colour and opacity as functions of the data value.
///
/// Node lists are kept sorted by `x`. Outside the nodes the first/last value holds (VTK's
/// clamping). Opacity is the node curve plus the Gaussians, clamped to [0, 1].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tf1d {
    /// Space in which colours are interpolated.
    #[serde(default)]
    pub color_space: ColorSpace,
    /// Colour nodes, sorted by `x`.
    #[serde(default)]
    pub colors: Vec<ColorNode>,
    /// Opacity nodes, sorted by `x`.
    #[serde(default)]
    pub opacity: Vec<OpacityNode>,
    /// Gaussian opacity primitives, added to the node opacity.
    #[serde(default)]
    pub gaussians: Vec<Gaussian>,
}
