//! The viewport pane: the live rendering (or compare mode's views) with its controls.

use crate::gui::pane_view::PaneView;
use crate::gui::workbench::Workbench;

/// The viewport pane.
pub struct ViewportPane;

impl PaneView<Workbench> for ViewportPane {
    fn title(&self) -> &'static str {
        "Viewport"
    }

    fn tooltip(&self) -> &'static str {
        "The live rendering: drag to orbit, Ctrl+drag to window/level the TF"
    }

    fn ui(&self, ui: &mut egui::Ui, bench: &mut Workbench) {
        let Some(loaded) = &bench.loaded else {
            ui.centered_and_justified(|ui| ui.label("Open a volume, or drop a file here."));
            return;
        };
        let edits = bench
            .viewport
            .controls_ui(ui, bench.doc.preset(), &loaded.volume);
        for edit in edits {
            bench.doc.edit(&edit.description(), |p| edit.apply(p));
        }
        let job_gpu = bench.job_gpu();
        if let Some(compare) = &mut bench.compare {
            // The main scene stays current for the editors' table preview and the status line.
            let preset = bench.doc.preset();
            let technique = bench.viewport.technique(preset);
            bench.scene.update(
                preset,
                bench.doc.generation(),
                &loaded.volume,
                &loaded.field_ranges(),
                technique,
            );
            let labels = bench.scene.shared_label_map();
            // The columns draw what the main view would: a multi-channel image's channels.
            match bench
                .channel_view
                .view_of(loaded, bench.doc.preset(), bench.doc.generation())
            {
                Ok(view) => compare.ui(
                    ui,
                    &mut bench.viewport,
                    loaded,
                    (&view.scene, view.preset.as_deref()),
                    &bench.doc,
                    &job_gpu,
                    labels.as_ref(),
                ),
                Err(e) => {
                    ui.centered_and_justified(|ui| {
                        ui.colored_label(ui.visuals().error_fg_color, format!("Channels: {e}"))
                    });
                }
            }
        } else {
            let generation = bench.doc.generation();
            // A multi-channel image: the channels the preset shows.
            match bench
                .channel_view
                .view_of(loaded, bench.doc.preset(), generation)
            {
                Ok(view) => {
                    let preset = view.preset.as_deref().unwrap_or(bench.doc.preset());
                    bench.viewport.view_ui(
                        ui,
                        &mut bench.scene,
                        &view.scene,
                        &loaded.field_ranges(),
                        preset,
                        generation,
                    );
                }
                Err(e) => {
                    ui.centered_and_justified(|ui| {
                        ui.colored_label(ui.visuals().error_fg_color, format!("Channels: {e}"))
                    });
                }
            }
        }
        bench.apply_window_level();
        // The viewport's probe and visibility histogram (probe_link.rs).
        bench.link_probe();
        // Its feature shares and "Balance" (balance_link.rs).
        bench.link_balance();
    }
}
