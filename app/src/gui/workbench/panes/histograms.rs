//! The histograms pane: the value histogram above the value × |∇| histogram.

use voltf_core::histogram::percentile_range;

use crate::gui::pane_view::PaneView;
use crate::gui::panels::{histogram_1d, histogram_2d};
use crate::gui::workbench::{Workbench, ZOOM_FRACTION};

/// Height of the value histogram in its pane, points (the 2D histogram takes the rest).
const HISTOGRAM_1D_HEIGHT: f32 = 140.0;

/// The histograms pane.
pub struct HistogramsPane;

impl PaneView<Workbench> for HistogramsPane {
    fn title(&self) -> &'static str {
        "Histograms"
    }

    fn tooltip(&self) -> &'static str {
        "The value histogram and the value × gradient-magnitude histogram"
    }

    fn ui(&self, ui: &mut egui::Ui, bench: &mut Workbench) {
        let Some(loaded) = &bench.loaded else {
            ui.label("No volume loaded.");
            return;
        };
        let value_range = bench
            .zoom_to_data
            .then(|| percentile_range(&loaded.histogram_1d, ZOOM_FRACTION));
        ui.strong("Value histogram");
        histogram_1d::histogram_1d_ui(
            ui,
            &loaded.histogram_1d,
            bench.log_scale,
            value_range,
            HISTOGRAM_1D_HEIGHT,
        );
        ui.strong("Value × gradient magnitude");
        bench
            .histogram_2d_image
            .update(ui.ctx(), &loaded.histogram_2d);
        histogram_2d::histogram_2d_ui(
            ui,
            &loaded.histogram_2d,
            &bench.histogram_2d_image,
            value_range,
        );
    }
}
