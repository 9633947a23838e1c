//! The 1D value histogram as a filled step plot.

use egui_plot::{Line, Plot, PlotPoints};
use voltf_core::histogram::{Histogram1d, log_normalized};

/// Draws `histogram` (optionally log-scaled) at `height` points tall; `value_range` limits the
/// value axis ("zoom to data").
pub fn histogram_1d_ui(
    ui: &mut egui::Ui,
    histogram: &Histogram1d,
    log_scale: bool,
    value_range: Option<[f64; 2]>,
    height: f32,
) {
    let [lo, hi] = histogram.range;
    let bins = histogram.counts.len().max(1);
    let width = (hi - lo) / bins as f64;
    let heights: Vec<f64> = if log_scale {
        log_normalized(&histogram.counts)
            .into_iter()
            .map(f64::from)
            .collect()
    } else {
        histogram.counts.iter().map(|&c| c as f64).collect()
    };
    // A step outline: each bin contributes its left and right edge at its height.
    let points: PlotPoints<'_> = heights
        .iter()
        .enumerate()
        .flat_map(|(i, &h)| {
            let x0 = lo + width * i as f64;
            [[x0, h], [x0 + width, h]]
        })
        .collect();
    Plot::new("histogram_1d")
        .height(height.max(80.0))
        .allow_scroll(false)
        .x_axis_label("value")
        .y_axis_label(if log_scale {
            "log(1 + count), normalized"
        } else {
            "voxels"
        })
        .show(ui, |plot_ui| {
            if let Some([lo, hi]) = value_range {
                plot_ui.set_plot_bounds_x(lo..=hi);
            }
            plot_ui.line(Line::new("voxels", points).fill(0.0));
        });
}
