//! The viewport's path-tracing switch: progressive Monte Carlo scattering lit by the
//! environment instead of ray casting, the paths per pixel it converges to, and the area
//! light (on or off, intensity, place seen from the camera, size). Each change is one undo
//! step of the preset's `render.path_tracing`.

use voltf_core::preset::{AreaLight, PathTracing, Preset};

use super::{LightSlider, Viewport};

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
            if let Some(light) = self.area_light_ui(ui, &current.light) {
                edited = Some(PathTracing { light, ..current });
            }
        }
        edited
    }

    /// The area light's controls; returns the edited light, if the user changed it.
    fn area_light_ui(&mut self, ui: &mut egui::Ui, current: &AreaLight) -> Option<AreaLight> {
        let mut edited = None;
        let mut on = current.enabled;
        if ui
            .checkbox(&mut on, "area light")
            .on_hover_text(
                "A disc light beside the environment that keeps its place seen from the camera \
                 (a key light): directional light and soft shadows",
            )
            .changed()
        {
            edited = Some(AreaLight {
                enabled: on,
                ..*current
            });
        }
        if !current.enabled {
            return edited;
        }
        let sliders: [(LightSlider, f64, std::ops::RangeInclusive<f64>, &str, &str); 4] = [
            (
                LightSlider::AreaLightIntensity,
                current.intensity,
                0.0..=8.0,
                "intensity",
                "A white surface facing the light shows this radiance",
            ),
            (
                LightSlider::AreaLightAzimuth,
                current.azimuth_deg,
                -180.0..=180.0,
                "right (deg)",
                "Degrees to the right of the camera's direction, seen from the centre",
            ),
            (
                LightSlider::AreaLightElevation,
                current.elevation_deg,
                -90.0..=90.0,
                "up (deg)",
                "Degrees above the view's horizontal plane",
            ),
            (
                LightSlider::AreaLightSize,
                current.size_deg,
                1.0..=170.0,
                "size (deg)",
                "The disc's angular diameter: larger, softer shadows",
            ),
        ];
        for (which, value, range, text, tip) in sliders {
            if let Some(value) = self.light_slider_ui(ui, which, value, range, text, tip) {
                let mut light = *current;
                match which {
                    LightSlider::AreaLightIntensity => light.intensity = value,
                    LightSlider::AreaLightAzimuth => light.azimuth_deg = value,
                    LightSlider::AreaLightElevation => light.elevation_deg = value,
                    _ => light.size_deg = value,
                }
                edited = Some(light);
            }
        }
        edited
    }
}
