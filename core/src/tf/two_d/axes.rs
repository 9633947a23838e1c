//! What the 2D TF's vertical axis and its optional third axis measure, and the third-axis window
//! a widget may carry: Kniss, Kindlmann and Hansen's multi-dimensional TFs (the value, |∇f| and
//! the second derivative along ∇f; Engel & Ertl, EG 2002 STAR, §6), and ParaView's 2D TF over
//! two arrays (another channel's value).

use serde::{Deserialize, Serialize};

/// A field the 2D TF can classify on besides the value (the horizontal axis).
///
/// Serialized as `"gradient_magnitude"`, `"second_derivative"` or `{"channel": C}`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Axis {
    /// |∇f|, data units per world unit (the classic value × |∇| plane).
    #[default]
    GradientMagnitude,
    /// f″ along the gradient, ∇fᵀ H ∇f / |∇f|², data units per world unit²: negative on the
    /// dense side of a boundary, positive on the light side, zero at its middle (Kindlmann &
    /// Durkin).
    SecondDerivative,
    /// The value of channel C of the same image, data units (a joint, two-field TF).
    Channel(usize),
}

impl Axis {
    /// Whether this is the default axis, |∇f| (what a preset need not write).
    pub fn is_gradient_magnitude(&self) -> bool {
        *self == Self::GradientMagnitude
    }

    /// A short label with its unit, for an editor's axis.
    pub fn label(&self) -> String {
        match self {
            Self::GradientMagnitude => "|∇f|".to_owned(),
            Self::SecondDerivative => "f″ along ∇f".to_owned(),
            Self::Channel(c) => format!("channel {c}"),
        }
    }
}

/// A window on the third axis: weight 1 over `range` shrunk by its soft edges, falling linearly
/// to 0 at the range's ends (the same soft edge as a widget's, on one axis).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// [lo, hi] in the third axis's data units.
    pub range: [f64; 2],
    /// Width of each soft edge as a fraction of the half-range, in [0, 1]: 0 is a hard edge.
    #[serde(default)]
    pub softness: f64,
}

impl Window {
    /// A window over `range` with soft edges `softness`.
    pub fn new(range: [f64; 2], softness: f64) -> Self {
        Self { range, softness }
    }
}

#[cfg(test)]
#[allow(
    clippy::float_cmp,
    reason = "weights of 1 and 0 are exact; the ramps are compared with a tolerance"
)]
mod tests {
    use super::*;

    #[test]
    fn a_window_is_one_inside_its_soft_edges_and_ramps_to_zero_at_its_ends() {
        // [0, 10], softness 0.4: half-range 5, ramps of 2 at each end.
        let w = Window::new([0.0, 10.0], 0.4);
        assert_eq!(w.weight(5.0), 1.0);
        assert_eq!(w.weight(2.0), 1.0);
        assert!((w.weight(1.0) - 0.5).abs() < 1e-12);
        assert!((w.weight(9.5) - 0.25).abs() < 1e-12);
        assert_eq!(w.weight(-0.1), 0.0);
        assert_eq!(w.weight(10.1), 0.0);
        let hard = Window::new([0.0, 10.0], 0.0);
        assert_eq!(hard.weight(10.0), 1.0);
        assert_eq!(hard.weight(10.000_001), 0.0);
        let point = Window::new([3.0, 3.0], 0.0);
        assert_eq!(point.weight(3.0), 1.0);
        assert_eq!(point.weight(3.1), 0.0);
    }

    #[test]
    fn axes_serialize_as_the_preset_format_spells_them() {
        let json = |a: Axis| serde_json::to_string(&a).unwrap();
        assert_eq!(json(Axis::GradientMagnitude), "\"gradient_magnitude\"");
        assert_eq!(json(Axis::SecondDerivative), "\"second_derivative\"");
        assert_eq!(json(Axis::Channel(2)), "{\"channel\":2}");
        let back: Axis = serde_json::from_str("{\"channel\":1}").unwrap();
        assert_eq!(back, Axis::Channel(1));
    }
}
