//! Colour interpolation spaces: the `ColorSpace` values ParaView presets carry.

use serde::{Deserialize, Serialize};

/// The space in which colours are interpolated between two colour nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorSpace {
    /// Straight linear interpolation of r, g, b.
    #[default]
    Rgb,
    /// CIELAB (via XYZ, D65 white, as `vtkMath::RGBToLab`).
    Lab,
    /// Moreland's diverging interpolation in Msh space.
    Diverging,
    /// HSV, hue taking the shorter way round (VTK's default, HSVWrap on).
    Hsv,
}
