//! The viewport's path-tracing switch: progressive Monte Carlo scattering lit by the
//! environment instead of ray casting, and the paths per pixel it converges to. Each change
//! is one undo step of the preset's `render.path_tracing`.

use voltf_core::preset::{PathTracing, Preset};

use super::Viewport;

/// The paths-per-pixel choices.
const SAMPLES: [u32; 6] = [16, 64, 256, 1024, 4096, 16384];

impl Viewport {
    /// The controls; returns the edited settings, if the user changed them.
    pub(super) fn path_tracing_ui(
        &mut self,
        ui: &mut egui::Ui,
        preset: &Preset,
    ) -> Option<PathTracing> {
        let current = preset.render.path_tracing;
        let mut edited = None;
        let mut on = current.enabled;
        if ui
            .checkbox(&mut on, "path trace")
            .on_hover_text(
                "Progressive path tracing: light scattered through the classified volume from \
                 the environment (the studio unless one is chosen), refined while the view is \
                 still and restarted by any change",
            )
            .changed()
        {
            edited = Some(PathTracing {
                enabled: on,
                ..current
            });
        }
        if current.enabled {
            egui::ComboBox::from_id_salt(("path samples", self.id))
                .selected_text(format!("{} paths", current.samples))
                .show_ui(ui, |ui| {
                    for samples in SAMPLES {
                        if ui
                            .selectable_label(
                                current.samples == samples,
                                format!("{samples} paths"),
                            )
                            .clicked()
                            && current.samples != samples
                        {
                            edited = Some(PathTracing { samples, ..current });
                        }
                    }
                })
                .response
                .on_hover_text("Paths per pixel of the converged image");
        }
        edited
    }
}
