//! The viewport's environment-lighting controls (Engel & Ertl, EG 2002 STAR, §5.3): on or
//! off, the map (a built-in or a typed path), its strength and rotation, and whether it
//! follows the camera. Each change is one undo step of the preset's
//! `render.shading.environment`.

use voltf_core::environment::Builtin;
use voltf_core::preset::{EnvironmentLight, Preset};

use super::{LightSlider, Viewport};

impl Viewport {
    /// The controls; returns the edited environment settings, if the user changed them.
    pub(super) fn environment_ui(
        &mut self,
        ui: &mut egui::Ui,
        preset: &Preset,
    ) -> Option<EnvironmentLight> {
        let current = &preset.render.shading.environment;
        let mut edited = None;
        let mut on = current.enabled;
        if ui
            .checkbox(&mut on, "environment")
            .on_hover_text(
                "Light from an environment map instead of the headlight: the diffuse map at \
                 each normal, the specular map at the reflection vector (needs shading)",
            )
            .changed()
        {
            edited = Some(EnvironmentLight {
                enabled: on,
                ..current.clone()
            });
        }
        if !current.enabled {
            return edited;
        }
        egui::ComboBox::from_id_salt(("environment map", self.id))
            .selected_text(&current.map)
            .show_ui(ui, |ui| {
                for builtin in Builtin::ALL {
                    let name = builtin.name();
                    if ui.selectable_label(current.map == name, name).clicked()
                        && current.map != name
                    {
                        edited = Some(EnvironmentLight {
                            map: name.to_owned(),
                            ..current.clone()
                        });
                    }
                }
            })
            .response
            .on_hover_text("A built-in environment, or type a file's path beside");
        let path = ui
            .add(
                egui::TextEdit::singleline(&mut self.environment_path)
                    .hint_text(".hdr / .png path")
                    .desired_width(140.0),
            )
            .on_hover_text(
                "An equirectangular Radiance .hdr or PNG environment (Enter to use it; or File, \
                 Open environment map…)",
            );
        if path.lost_focus()
            && ui.input(|i| i.key_pressed(egui::Key::Enter))
            && !self.environment_path.trim().is_empty()
        {
            edited = Some(EnvironmentLight {
                map: self.environment_path.trim().to_owned(),
                ..current.clone()
            });
        }
        if let Some(strength) = self.light_slider_ui(
            ui,
            LightSlider::EnvironmentStrength,
            current.strength,
            0.0..=4.0,
            "strength",
            "The environment's radiance scale",
        ) {
            edited = Some(EnvironmentLight {
                strength,
                ..current.clone()
            });
        }
        if let Some(rotation_deg) = self.light_slider_ui(
            ui,
            LightSlider::EnvironmentRotation,
            current.rotation_deg,
            -180.0..=180.0,
            "turn (deg)",
            "Turns the environment about the up axis",
        ) {
            edited = Some(EnvironmentLight {
                rotation_deg,
                ..current.clone()
            });
        }
        let mut follow = current.follow_camera;
        if ui
            .checkbox(&mut follow, "follow camera")
            .on_hover_text(
                "Fix the environment to the camera (it turns with the view) instead of to the \
                 scene",
            )
            .changed()
        {
            edited = Some(EnvironmentLight {
                follow_camera: follow,
                ..current.clone()
            });
        }
        edited
    }
}
