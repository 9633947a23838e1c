//! What the 1D editor draws over its plot from the viewport's queries: the visibility
//! histogram (Correa & Ma, IEEE TVCG 2011: per value bin, Σ α·T of its samples in the current
//! view) as a second curve over the value histogram — "what you see" over "what there is" —
//! normalised to its largest bin, each feature's share of it as a bar, and the probed value as
//! a vertical line.

use egui::{Align2, Color32, FontId, Painter, Shape, Stroke, pos2};
use voltf_render::passes::query::VisibilityHistogram;

use super::transform::PlotTransform1d;
use crate::gui::style::PROBE_COLOR;

/// The visibility curve's colour.
pub const VISIBILITY_COLOR: Color32 = Color32::from_rgb(255, 170, 40);

/// The viewport's findings the 1D editor shows (set by the workbench each frame).
#[derive(Clone, Debug, Default)]
pub struct Overlay1d {
    /// Show the visibility histogram (the toolbar's checkbox; the viewport computes it while
    /// this is on).
    pub show_visibility: bool,
    /// The last visibility histogram of the main viewport.
    pub visibility: Option<VisibilityHistogram>,
    /// The value under the viewport's pointer (data units).
    pub probe_value: Option<f64>,
    /// Each 1D TF feature's share of the visibility histogram (set with it).
    pub shares: Vec<FeatureShare>,
}

/// One feature of the 1D TF (a run of positive opacity) and its share of what the view shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureShare {
    /// Its value range, data units.
    pub range: [f64; 2],
    /// Its bins' share of the visibility histogram, in [0, 1].
    pub share: f64,
}

/// The share bars' colour.
pub const SHARE_COLOR: Color32 = Color32::from_rgba_premultiplied(120, 80, 20, 120);

/// Draws `overlay` over the plot of `t`.
pub fn overlay_ui(painter: &Painter, t: &PlotTransform1d, overlay: &Overlay1d) {
    if overlay.show_visibility
        && let Some(v) = &overlay.visibility
    {
        // The bars first: the curve's legend stays readable over them.
        shares_ui(painter, t, &overlay.shares);
        visibility_ui(painter, t, v);
    }
    if let Some(value) = overlay.probe_value {
        let x = t.screen_x(value);
        let rect = t.rect;
        painter.line_segment(
            [pos2(x, rect.top()), pos2(x, rect.bottom())],
            Stroke::new(1.5, PROBE_COLOR),
        );
        painter.text(
            pos2(x + 3.0, rect.bottom() - 2.0),
            Align2::LEFT_BOTTOM,
            format!("probe {value:.4}"),
            FontId::proportional(11.0),
            PROBE_COLOR,
        );
    }
}

/// The visibility curve (a step per bin, its largest bin at the plot's top) and its legend: the
/// largest bin's share of the whole visibility (of Σ α·T over every bin, the view's mean
/// opacity).
fn visibility_ui(painter: &Painter, t: &PlotTransform1d, v: &VisibilityHistogram) {
    let rect = t.rect;
    let max = v.max();
    let total = v.total();
    if max <= 0.0 || v.bins.is_empty() {
        painter.text(
            pos2(rect.right() - 4.0, rect.top() + 2.0),
            Align2::RIGHT_TOP,
            "visibility: nothing visible",
            FontId::proportional(11.0),
            VISIBILITY_COLOR,
        );
        return;
    }
    let [lo, hi] = v.range;
    let bin_width = (hi - lo) / v.bins.len() as f64;
    let mut points = Vec::with_capacity(2 * v.bins.len());
    for (k, &b) in v.bins.iter().enumerate() {
        let y = rect.bottom() - (b / max) as f32 * rect.height();
        let x0 = t.screen_x(lo + bin_width * k as f64);
        let x1 = t.screen_x(lo + bin_width * (k + 1) as f64);
        points.push(pos2(x0, y));
        points.push(pos2(x1, y));
    }
    painter.add(Shape::line(points, Stroke::new(1.5, VISIBILITY_COLOR)));
    painter.text(
        pos2(rect.right() - 4.0, rect.top() + 2.0),
        Align2::RIGHT_TOP,
        format!("visibility, peak bin {:.0} %", 100.0 * max / total),
        FontId::proportional(11.0),
        VISIBILITY_COLOR,
    );
}

/// Each feature's share as a bar along its value range at the plot's top (its height the share
/// of a third of the plot) with the percentage.
fn shares_ui(painter: &Painter, t: &PlotTransform1d, shares: &[FeatureShare]) {
    let rect = t.rect;
    for f in shares {
        let (x0, x1) = (t.screen_x(f.range[0]), t.screen_x(f.range[1]));
        let top = rect.top() + 16.0;
        let height = (f.share as f32 * rect.height() / 3.0).max(1.0);
        painter.rect_filled(
            egui::Rect::from_min_max(pos2(x0, top), pos2(x1, top + height)),
            0.0,
            SHARE_COLOR,
        );
        painter.text(
            pos2(0.5 * (x0 + x1), top + height + 1.0),
            Align2::CENTER_TOP,
            format!("{:.0} %", 100.0 * f.share),
            FontId::proportional(11.0),
            VISIBILITY_COLOR,
        );
    }
}
