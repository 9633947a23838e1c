//! The library pane: every preset as a thumbnail of the current volume.

use crate::gui::library::LibraryInputs;
use crate::gui::pane_view::PaneView;
use crate::gui::workbench::Workbench;

/// The library pane.
pub struct LibraryPane;

impl PaneView<Workbench> for LibraryPane {
    fn title(&self) -> &'static str {
        "Library"
    }

    fn tooltip(&self) -> &'static str {
        "Built-in and saved presets as thumbnails of the current volume"
    }

    fn ui(&self, ui: &mut egui::Ui, bench: &mut Workbench) {
        let Some(loaded) = &bench.loaded else {
            ui.label("Open a volume: the library shows every preset on it.");
            return;
        };
        let inputs = LibraryInputs {
            volume: &loaded.volume,
            histogram_1d: &loaded.histogram_1d,
            ranges: loaded.field_ranges(),
            camera: bench.viewport.camera,
            scene: &loaded.scene,
            gpu: bench.job_gpu(),
            channels: loaded
                .channels
                .as_ref()
                .map_or_else(Vec::new, |c| c.volumes.clone()),
        };
        if let Some(message) = bench.library.ui(ui, &mut bench.doc, &inputs) {
            bench.toast(message);
        }
    }
}
