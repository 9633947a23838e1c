//! The 2D editor's map between data coordinates (value, |∇|) and screen points.

use egui::{Pos2, Rect, pos2};
use voltf_core::tf::two_d::Domain2d;

use crate::gui::editors::shared::GRAB_RADIUS;

/// The plot's map between data coordinates (value, |∇|) and screen points, as last drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotTransform2d {
    /// The plot area on screen.
    pub rect: Rect,
    /// The plane it shows (value axis in preset positions).
    pub domain: Domain2d,
}

impl PlotTransform2d {
    /// Screen point of data point `p`.
    pub fn screen(&self, p: [f64; 2]) -> Pos2 {
        let [u, w] = self.domain.to_normalized(p);
        pos2(
            self.rect.left() + (u as f32) * self.rect.width(),
            self.rect.bottom() - (w as f32) * self.rect.height(),
        )
    }

    /// Data point at screen point `s`.
    pub fn data(&self, s: Pos2) -> [f64; 2] {
        let u = f64::from((s.x - self.rect.left()) / self.rect.width());
        let w = f64::from((self.rect.bottom() - s.y) / self.rect.height());
        self.domain.from_normalized([u, w])
    }

    /// [`GRAB_RADIUS`] in the normalized plane (the smaller of the two axes' scales).
    pub fn tolerance_normalized(&self) -> f64 {
        f64::from(GRAB_RADIUS / self.rect.width().min(self.rect.height()).max(1.0))
    }
}
