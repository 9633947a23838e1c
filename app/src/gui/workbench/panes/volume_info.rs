//! The volume pane: the loaded volume's metadata.

use crate::gui::pane_view::PaneView;
use crate::gui::panels::info;
use crate::gui::workbench::Workbench;

/// The volume pane.
pub struct VolumePane;

impl PaneView<Workbench> for VolumePane {
    fn title(&self) -> &'static str {
        "Volume"
    }

    fn tooltip(&self) -> &'static str {
        "The volume's size, spacing, type, range and orientation"
    }

    fn ui(&self, ui: &mut egui::Ui, bench: &mut Workbench) {
        let Some(loaded) = &bench.loaded else {
            ui.label("No volume loaded.");
            return;
        };
        egui::ScrollArea::vertical()
            .id_salt("volume")
            .show(ui, |ui| info::info_ui(ui, loaded));
    }
}
