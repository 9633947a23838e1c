//! Where things of the 1D editor are on screen: the map between (data value, opacity) and
//! screen points, and the map between data values and a preset's positions.

use egui::{Pos2, Rect, pos2};
use voltf_core::preset::{Positions, Preset};

/// The smallest opacity the log scale shows; lower opacities sit on the bottom edge.
pub const LOG_OPACITY_FLOOR: f64 = 1e-3;

/// Maps a preset's positions to data values: the identity for absolute presets, the domain's
/// affine map for relative ones (fractions of the value range).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionMap {
    /// The value range the preset spans (data values).
    pub domain: [f64; 2],
    /// Whether positions are fractions of `domain`.
    pub relative: bool,
}

impl PositionMap {
    /// The map for `preset` on a volume whose values span `volume_range`.
    pub fn new(preset: &Preset, volume_range: [f64; 2]) -> Self {
        Self {
            domain: preset.domain(volume_range),
            relative: preset.positions == Positions::Relative,
        }
    }

    /// The data value of preset position `p`.
    pub fn to_data(&self, p: f64) -> f64 {
        if self.relative {
            let [lo, hi] = self.domain;
            (1.0 - p) * lo + p * hi
        } else {
            p
        }
    }

    /// The preset position of data value `x`.
    pub fn from_data(&self, x: f64) -> f64 {
        let [lo, hi] = self.domain;
        if self.relative && (hi - lo).abs() > 0.0 {
            (x - lo) / (hi - lo)
        } else {
            x
        }
    }

    /// A preset-position length (a Gaussian width) for a data-value length `dx`.
    pub fn length_from_data(&self, dx: f64) -> f64 {
        let [lo, hi] = self.domain;
        if self.relative && (hi - lo).abs() > 0.0 {
            dx / (hi - lo).abs()
        } else {
            dx
        }
    }

    /// The data-value length of a preset-position length `dp`.
    pub fn length_to_data(&self, dp: f64) -> f64 {
        let [lo, hi] = self.domain;
        if self.relative {
            dp * (hi - lo).abs()
        } else {
            dp
        }
    }
}

/// The plot's map between (data value, opacity) and screen points, as last drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotTransform1d {
    /// The plot area on screen.
    pub rect: Rect,
    /// The data values at the left and right edges.
    pub view: [f64; 2],
    /// Whether opacity is on a log scale (from [`LOG_OPACITY_FLOOR`] to 1).
    pub log_opacity: bool,
}

impl PlotTransform1d {
    /// Screen x of data value `x`.
    pub fn screen_x(&self, x: f64) -> f32 {
        let [lo, hi] = self.view;
        let t = (x - lo) / (hi - lo);
        self.rect.left() + (t as f32) * self.rect.width()
    }

    /// Data value at screen x.
    pub fn value_at(&self, screen_x: f32) -> f64 {
        let [lo, hi] = self.view;
        let t = f64::from((screen_x - self.rect.left()) / self.rect.width());
        lo + t * (hi - lo)
    }

    /// Screen y of opacity `a`.
    pub fn screen_y(&self, a: f64) -> f32 {
        let t = if self.log_opacity {
            let floor = LOG_OPACITY_FLOOR.log10();
            ((a.max(LOG_OPACITY_FLOOR).log10() - floor) / -floor).clamp(0.0, 1.0)
        } else {
            a.clamp(0.0, 1.0)
        };
        self.rect.bottom() - (t as f32) * self.rect.height()
    }

    /// Opacity at screen y, clamped to [0, 1] (the log scale's bottom edge is 0).
    pub fn opacity_at(&self, screen_y: f32) -> f64 {
        let t = f64::from((self.rect.bottom() - screen_y) / self.rect.height()).clamp(0.0, 1.0);
        if self.log_opacity {
            if t <= 0.0 {
                return 0.0;
            }
            let floor = LOG_OPACITY_FLOOR.log10();
            10f64.powf(floor + t * -floor).clamp(0.0, 1.0)
        } else {
            t
        }
    }

    /// The screen point of (data value `x`, opacity `a`).
    pub fn point(&self, x: f64, a: f64) -> Pos2 {
        pos2(self.screen_x(x), self.screen_y(a))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screen_and_data_round_trip() {
        for log_opacity in [false, true] {
            let t = PlotTransform1d {
                rect: Rect::from_min_max(pos2(10.0, 20.0), pos2(410.0, 220.0)),
                view: [-5.0, 15.0],
                log_opacity,
            };
            assert!((t.screen_x(-5.0) - 10.0).abs() < 1e-4);
            assert!((t.screen_x(15.0) - 410.0).abs() < 1e-4);
            assert!((t.screen_x(5.0) - 210.0).abs() < 1e-4);
            assert!((t.value_at(t.screen_x(3.25)) - 3.25).abs() < 1e-4);
            assert!((t.screen_y(1.0) - 20.0).abs() < 1e-4);
            for a in [0.01, 0.3, 0.9] {
                assert!((t.opacity_at(t.screen_y(a)) - a).abs() < 1e-5 * a.max(0.01) * 100.0);
            }
        }
        let linear = PlotTransform1d {
            rect: Rect::from_min_max(pos2(0.0, 0.0), pos2(100.0, 100.0)),
            view: [0.0, 1.0],
            log_opacity: false,
        };
        assert!((linear.screen_y(0.25) - 75.0).abs() < 1e-4);
        // Log scale: 1e-3 at the bottom, 1e-2 a third of the way up, 1 at the top.
        let log = PlotTransform1d {
            log_opacity: true,
            ..linear
        };
        assert!((log.screen_y(1e-2) - (100.0 - 100.0 / 3.0)).abs() < 1e-3);
        assert!((log.screen_y(0.0) - 100.0).abs() < 1e-4);
    }

    #[test]
    fn relative_positions_map_onto_the_domain() {
        let map = PositionMap {
            domain: [100.0, 300.0],
            relative: true,
        };
        assert!((map.to_data(0.25) - 150.0).abs() < 1e-12);
        assert!((map.from_data(150.0) - 0.25).abs() < 1e-12);
        assert!((map.length_from_data(50.0) - 0.25).abs() < 1e-12);
        assert!((map.length_to_data(0.25) - 50.0).abs() < 1e-12);
        let absolute = PositionMap {
            relative: false,
            ..map
        };
        assert!((absolute.to_data(0.25) - 0.25).abs() < 1e-15);
    }
}
