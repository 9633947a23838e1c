//! The viewport's probe in the 2D editor: a cross at the probed sample's (value, |∇|).

use egui::{Painter, Stroke, vec2};

use super::transform::PlotTransform2d;
use crate::gui::style::PROBE_COLOR;

/// Draws a cross at `point` (editor coordinates: preset value position, |∇|) over the plot.
pub fn probe_cross_ui(painter: &Painter, t: &PlotTransform2d, point: [f64; 2]) {
    let c = t.screen(point);
    let stroke = Stroke::new(2.0, PROBE_COLOR);
    for d in [vec2(6.0, 6.0), vec2(6.0, -6.0)] {
        painter.line_segment([c - d, c + d], stroke);
    }
    painter.circle_stroke(c, 9.0, Stroke::new(1.0, PROBE_COLOR));
}
