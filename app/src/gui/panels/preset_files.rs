//! Preset files from the workbench: open and save native presets, import and export the
//! interchange formats, through core's `preset::files` (atomic writes). What a format could not
//! carry over is shown to the user as notes.
//!
//! [`open_preset`] and [`save_preset`] take plain paths, for tests and scripts; the File menu
//! ([`PresetFiles::menu_ui`]) asks for a path in a small window (no native dialog crate is a
//! dependency of the app yet).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use voltf_core::preset::{PresetFormat, files};

use crate::gui::document::Document;

/// What a successful open or save reports.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileReport {
    /// The preset's name.
    pub name: String,
    /// The format used.
    pub format: Option<PresetFormat>,
    /// One sentence per thing the file had (import) or the format cannot hold (export) that was
    /// dropped.
    pub dropped: Vec<String>,
}

/// Opens the preset `name` (or the first) of `path` into `doc` as one undoable step ("open
/// preset …"); `format` `None` detects it. A native preset counts as saved (its file is the
/// document's file); an imported one is dirty until saved as native.
pub fn open_preset(
    doc: &mut Document,
    path: &Path,
    format: Option<PresetFormat>,
    name: Option<&str>,
) -> anyhow::Result<FileReport> {
    let detected = if let Some(f) = format {
        f
    } else {
        let text = voltf_core::preset::format::read_text(path)?;
        voltf_core::preset::format::detect(path, &text)
            .map_err(|p| voltf_core::preset::PresetError::new(path, p))?
    };
    let imported = files::load(path, Some(detected), name)?;
    let preset = imported
        .preset
        .normalized()
        .map_err(|p| voltf_core::preset::PresetError::new(path, p))
        .context("the preset is not valid")?;
    let name = preset.name.clone();
    let verb = if detected == PresetFormat::Native {
        "open"
    } else {
        "import"
    };
    doc.replace(&format!("{verb} preset {name}"), preset);
    if detected == PresetFormat::Native {
        doc.mark_saved();
    }
    Ok(FileReport {
        name,
        format: Some(detected),
        dropped: imported.dropped,
    })
}

/// Writes the document's preset to `path` atomically; `format` `None` picks it by extension
/// (`.xml`, `.vp.json`, `.tfi`, `.itf`, `.1dt`; otherwise native). Saving as native marks the
/// document saved.
pub fn save_preset(
    doc: &mut Document,
    path: &Path,
    format: Option<PresetFormat>,
) -> anyhow::Result<FileReport> {
    let format = files::format_for_writing(path, format);
    let dropped = files::write_file(path, doc.preset(), format)?;
    if format == PresetFormat::Native {
        doc.mark_saved();
    }
    Ok(FileReport {
        name: doc.preset().name.clone(),
        format: Some(format),
        dropped,
    })
}

/// Which file window is open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileAction {
    /// Open a native preset or import any format.
    Open,
    /// Save or export.
    Save,
}

/// The File menu's preset items, their path window and the last result.
#[derive(Default)]
pub struct PresetFiles {
    /// The open path window, if any.
    pub action: Option<FileAction>,
    /// The path typed in the window.
    pub path_text: String,
    /// The chosen format; `None` detects (open) or goes by extension (save).
    pub format: Option<PresetFormat>,
    /// The file the document was last opened from or saved to (native), for "Save".
    pub current_path: Option<PathBuf>,
    /// The last result: a report to show, or an error.
    pub last: Option<Result<(FileAction, FileReport), String>>,
}

impl PresetFiles {
    /// The preset items of the File menu.
    pub fn menu_ui(&mut self, ui: &mut egui::Ui, doc: &mut Document) {
        if ui
            .button("Open / import preset…")
            .on_hover_text("A voltf preset, or ParaView, Slicer, Voreen, Inviwo or Tuvok files")
            .clicked()
        {
            self.action = Some(FileAction::Open);
            self.format = None;
            ui.close();
        }
        let save_label = match &self.current_path {
            Some(path) => format!("Save preset ({})", short_name(path)),
            None => "Save preset".to_owned(),
        };
        if ui
            .add_enabled(self.current_path.is_some(), egui::Button::new(save_label))
            .on_hover_text("Save the preset to the native file it came from")
            .clicked()
            && let Some(path) = self.current_path.clone()
        {
            self.run(doc, FileAction::Save, &path, Some(PresetFormat::Native));
            ui.close();
        }
        if ui
            .button("Save / export preset as…")
            .on_hover_text("Native (.json), ParaView (.json) or Tuvok (.1dt); saved atomically")
            .clicked()
        {
            self.action = Some(FileAction::Save);
            self.format = Some(PresetFormat::Native);
            ui.close();
        }
    }

    /// Opens or saves `path` and records the result for [`PresetFiles::windows_ui`].
    pub fn run(
        &mut self,
        doc: &mut Document,
        action: FileAction,
        path: &Path,
        format: Option<PresetFormat>,
    ) {
        let result = match action {
            FileAction::Open => open_preset(doc, path, format, None),
            FileAction::Save => save_preset(doc, path, format),
        };
        self.last = Some(match result {
            Ok(report) => {
                if report.format == Some(PresetFormat::Native) {
                    self.current_path = Some(path.to_owned());
                }
                Ok((action, report))
            }
            Err(e) => Err(format!("{e:#}")),
        });
    }

    /// The path window and the result window (import notes, export notes, errors).
    pub fn windows_ui(&mut self, ctx: &egui::Context, doc: &mut Document) {
        if let Some(action) = self.action {
            let mut open = true;
            let mut go = false;
            let title = match action {
                FileAction::Open => "Open or import a preset",
                FileAction::Save => "Save or export the preset",
            };
            egui::Window::new(title)
                .open(&mut open)
                .collapsible(false)
                .resizable(false)
                .show(ctx, |ui| {
                    ui.horizontal(|ui| {
                        let label = ui.label("path");
                        let response = ui
                            .add(
                                egui::TextEdit::singleline(&mut self.path_text)
                                    .desired_width(320.0),
                            )
                            .labelled_by(label.id)
                            .on_hover_text("The preset file's path");
                        go |=
                            response.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    });
                    // Eight choices: wrapped to the path field's width, not past the screen.
                    ui.horizontal_wrapped(|ui| {
                        ui.label("format");
                        let formats = PresetFormat::ALL;
                        let auto = match action {
                            FileAction::Open => "detect",
                            FileAction::Save => "by extension",
                        };
                        ui.selectable_value(&mut self.format, None, auto)
                            .on_hover_text("Detect from the extension and the contents");
                        for f in formats {
                            ui.selectable_value(&mut self.format, Some(f), f.name())
                                .on_hover_text(format_tooltip(f));
                        }
                    });
                    let verb = match action {
                        FileAction::Open => "Open",
                        FileAction::Save => "Save",
                    };
                    go |= ui
                        .add_enabled(!self.path_text.trim().is_empty(), egui::Button::new(verb))
                        .on_hover_text(match action {
                            FileAction::Open => "Open or import: one step you can undo",
                            FileAction::Save => "Saves are atomic: a temporary file, then a rename",
                        })
                        .clicked();
                });
            if go {
                let path = PathBuf::from(self.path_text.trim());
                self.run(doc, action, &path, self.format);
                self.action = None;
            } else if !open {
                self.action = None;
            }
        }
        let mut dismiss = false;
        if let Some(last) = &self.last {
            egui::Window::new("Preset file")
                .collapsible(false)
                .resizable(false)
                .show(ctx, |ui| {
                    match last {
                        Ok((action, report)) => {
                            let verb = match action {
                                FileAction::Open => "Opened",
                                FileAction::Save => "Saved",
                            };
                            let format = report.format.map_or("?", PresetFormat::name);
                            ui.label(format!("{verb} \"{}\" ({format}).", report.name));
                            if report.dropped.is_empty() {
                                ui.label("Nothing was lost.");
                            } else {
                                ui.label("Not carried over:");
                                for note in &report.dropped {
                                    ui.label(format!("- {note}"));
                                }
                            }
                        }
                        Err(message) => {
                            ui.colored_label(ui.visuals().error_fg_color, message);
                        }
                    }
                    dismiss = ui
                        .button("OK")
                        .on_hover_text("Close this message")
                        .clicked();
                });
        }
        if dismiss {
            self.last = None;
        }
    }
}

fn format_tooltip(format: PresetFormat) -> &'static str {
    match format {
        PresetFormat::Native => "voltf's own JSON: keeps everything",
        PresetFormat::Paraview => "ParaView colour map / opacity JSON (no 2D TF, no iso-surfaces)",
        PresetFormat::SlicerXml => "3D Slicer presets.xml: 1D TF in RGB, shading",
        PresetFormat::SlicerVpJson => {
            "3D Slicer .vp.json volume property: 1D TF in RGB, shading, unit distance"
        }
        PresetFormat::Voreen => "Voreen .tfi: 1D TF as RGBA keys in bytes",
        PresetFormat::Inviwo => "Inviwo .itf: 1D TF as RGBA points",
        PresetFormat::Tuvok1dt => "Tuvok / ImageVis3D .1dt: a 1D table only",
    }
}

fn short_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use voltf_core::preset::Preset;
    use voltf_core::tf::{ColorNode, Gaussian, OpacityNode};

    fn sample_preset() -> Preset {
        let mut p = Preset {
            name: "round trip".into(),
            ..Preset::default()
        };
        p.tf1d.opacity = vec![
            OpacityNode::linear(0.0, 0.0),
            OpacityNode::linear(10.0, 0.7),
        ];
        p.tf1d.colors = vec![
            ColorNode {
                x: 0.0,
                rgb: [0.0, 0.2, 1.0],
            },
            ColorNode {
                x: 10.0,
                rgb: [1.0, 0.5, 0.0],
            },
        ];
        p.tf1d.gaussians = vec![Gaussian::new(5.0, 0.4, 2.0)];
        p
    }

    #[test]
    fn native_save_then_open_round_trips_and_tracks_dirty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        let mut doc = Document::new(sample_preset());
        doc.edit("tweak", |p| p.opacity_unit_distance = 2.5);
        assert!(doc.is_dirty());
        let report = save_preset(&mut doc, &path, None).unwrap();
        assert_eq!(report.format, Some(PresetFormat::Native));
        assert!(report.dropped.is_empty());
        assert!(!doc.is_dirty());
        let saved = doc.preset().clone();

        let mut other = Document::new(Preset::default());
        let report = open_preset(&mut other, &path, None, None).unwrap();
        assert_eq!(report.name, "round trip");
        assert_eq!(other.preset(), &saved);
        assert!(!other.is_dirty());
        assert!(other.undo(), "opening is one undoable step");
        assert_eq!(other.preset(), &Preset::default());
    }

    #[test]
    fn a_broken_file_is_an_error_not_a_panic() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.json");
        std::fs::write(&path, "{ not json").unwrap();
        let mut doc = Document::new(Preset::default());
        let err = open_preset(&mut doc, &path, None, None).unwrap_err();
        assert!(format!("{err:#}").contains("bad.json"), "{err:#}");
        assert!(!doc.can_undo(), "nothing changed");
        let missing = open_preset(&mut doc, &dir.path().join("none.json"), None, None);
        assert!(missing.is_err());
    }
}
