//! The workbench as the dock's [`PaneHost`]: what each pane draws.

use voltf_core::histogram::percentile_range;

use super::{Workbench, ZOOM_FRACTION};
use crate::gui::dock::{Pane, PaneHost};
use crate::gui::editors::{EditorInputs, TableInfo};
use crate::gui::library::LibraryInputs;
use crate::gui::panels::{histogram_1d, histogram_2d, info};

/// Height of the value histogram in its pane, points (the 2D histogram takes the rest).
const HISTOGRAM_1D_HEIGHT: f32 = 140.0;

impl PaneHost for Workbench {
    fn pane_ui(&mut self, ui: &mut egui::Ui, pane: Pane) {
        egui::Frame::central_panel(ui.style()).show(ui, |ui| {
            ui.set_min_size(ui.available_size());
            match pane {
                Pane::Viewport => self.central_ui(ui),
                Pane::Volume => self.volume_ui(ui),
                Pane::Histograms => self.histograms_ui(ui),
                Pane::Library => self.library_ui(ui),
                Pane::Editor(tab) => self.editor_pane_ui(ui, tab),
            }
        });
    }

    fn pane_focused(&mut self, pane: Pane) {
        if let Pane::Editor(tab) = pane {
            self.editors.tab = tab;
        }
    }
}

impl Workbench {
    fn volume_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &self.loaded else {
            ui.label("No volume loaded.");
            return;
        };
        egui::ScrollArea::vertical()
            .id_salt("volume")
            .show(ui, |ui| info::info_ui(ui, loaded));
    }

    fn histograms_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &self.loaded else {
            ui.label("No volume loaded.");
            return;
        };
        let value_range = self
            .zoom_to_data
            .then(|| percentile_range(&loaded.histogram_1d, ZOOM_FRACTION));
        ui.strong("Value histogram");
        histogram_1d::histogram_1d_ui(
            ui,
            &loaded.histogram_1d,
            self.log_scale,
            value_range,
            HISTOGRAM_1D_HEIGHT,
        );
        ui.strong("Value × gradient magnitude");
        self.histogram_2d_image
            .update(ui.ctx(), &loaded.histogram_2d);
        histogram_2d::histogram_2d_ui(
            ui,
            &loaded.histogram_2d,
            &self.histogram_2d_image,
            value_range,
        );
    }

    fn editor_pane_ui(&mut self, ui: &mut egui::Ui, tab: crate::gui::editors::Tab) {
        let Some(loaded) = &self.loaded else {
            ui.label("Open a volume to edit its transfer function.");
            return;
        };
        let inputs = EditorInputs {
            histogram_1d: &loaded.histogram_1d,
            histogram_2d: &loaded.histogram_2d,
            boundary: Some(&loaded.boundary),
            table: TableInfo {
                table: self.scene.tables().table.as_ref().map(|t| t.value.as_ref()),
                compute_ms: self.scene.compute_ms(),
                pending: self.scene.is_pending(),
            },
        };
        self.editors.pane_ui(ui, tab, &mut self.doc, &inputs);
    }
}

impl Workbench {
    fn library_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &self.loaded else {
            ui.label("Open a volume: the library shows every preset on it.");
            return;
        };
        let inputs = LibraryInputs {
            volume: &loaded.volume,
            histogram_1d: &loaded.histogram_1d,
            gradient_max: loaded.histogram_2d.gradient_range[1],
            camera: self.viewport.camera,
            scene: &loaded.scene,
            gpu: self.job_gpu(),
        };
        if let Some(message) = self.library.ui(ui, &mut self.doc, &inputs) {
            self.toast(message);
        }
    }
}
