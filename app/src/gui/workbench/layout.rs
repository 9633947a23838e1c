//! The window's panel widths, remembered between runs by the session.

/// Panel widths, points (remembered between runs by the session).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layout {
    /// The left info panel.
    pub left_width: f32,
    /// The right editors panel.
    pub right_width: f32,
}

impl Default for Layout {
    fn default() -> Self {
        Self {
            left_width: 260.0,
            right_width: 420.0,
        }
    }
}
