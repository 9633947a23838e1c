//! The workbench's menu bar: File (open, recent, samples, presets, dialogs), Edit, Export and
//! View menus, the native file dialogs' results, and the quit confirmation.

use voltf_render::{JobGpu, RenderParams};

use super::export::ViewExport;
use super::{Quit, SAMPLES, Workbench, compare};
use crate::gui::dock::{Dock, Pane, PaneHost};
use crate::gui::file_dialog::Purpose;
use crate::gui::panels::preset_files::FileAction;
use crate::gui::viewport::gpu_bridge::WindowGpu;

impl Workbench {
    pub(super) fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                self.dialog_menu_ui(ui);
                ui.separator();
                ui.menu_button("Samples", |ui| {
                    for name in SAMPLES {
                        if ui
                            .button(name)
                            .on_hover_text("Open this built-in volume")
                            .clicked()
                        {
                            self.open(ui.ctx(), name);
                            ui.close();
                        }
                    }
                });
                ui.menu_button("Recent", |ui| {
                    if self.recent.is_empty() {
                        ui.label("(none yet)");
                    }
                    for source in self.recent.clone() {
                        if ui.button(&source).on_hover_text("Open again").clicked() {
                            self.open(ui.ctx(), &source);
                            ui.close();
                        }
                    }
                });
                ui.separator();
                self.editors.menu_ui(ui, &mut self.doc);
                ui.separator();
                self.export_menu_ui(ui);
            });
            ui.menu_button("View", |ui| {
                let mut comparing = self.compare.is_some();
                if ui
                    .checkbox(&mut comparing, "Compare techniques")
                    .on_hover_text(
                        "Two or three techniques side by side at the same camera and step, with \
                         their difference image and RMSE",
                    )
                    .changed()
                {
                    self.compare = comparing.then(compare::Compare::default);
                }
                ui.menu_button("Show pane", |ui| {
                    for pane in Pane::ALL {
                        let Some(view) = <Self as PaneHost>::view(pane) else {
                            continue;
                        };
                        if ui
                            .button(view.title())
                            .on_hover_text(view.tooltip())
                            .clicked()
                        {
                            self.dock.show(pane);
                            ui.close();
                        }
                    }
                });
                if let Some(mib) = self.budget.menu_ui(ui) {
                    self.apply_budget(ui.ctx(), mib);
                }
                ui.checkbox(&mut self.viewport.show_debug, "Debug overlay")
                    .on_hover_text("Frame times, table state and edit-to-frame latency");
                if ui
                    .button("Reset layout")
                    .on_hover_text("Every pane back to its default place and size")
                    .clicked()
                {
                    self.dock = Dock::default();
                    ui.ctx().memory_mut(|m| *m = egui::Memory::default());
                    ui.close();
                }
            });
        });
    }

    /// The File menu's native-dialog items; each keeps a typed-path route too (the volume
    /// field, the preset path window, the export field) for machines without a portal.
    pub(super) fn dialog_menu_ui(&mut self, ui: &mut egui::Ui) {
        let idle = !self.dialogs.is_open();
        let items = [
            (
                Purpose::OpenVolume,
                "Open volume…",
                "Choose a volume file in a native dialog",
            ),
            (
                Purpose::OpenDicomFolder,
                "Open folder of slices (DICOM or TIFF)…",
                "Choose a folder of DICOM or TIFF slices in a native dialog",
            ),
            (
                Purpose::OpenPreset,
                "Open / import preset (dialog)…",
                "Choose a voltf, ParaView, Slicer, Voreen, Inviwo or Tuvok preset in a native dialog",
            ),
            (
                Purpose::SavePreset,
                "Save / export preset (dialog)…",
                "Choose where to save; the extension picks the format (.json native, .1dt Tuvok)",
            ),
            (
                Purpose::ExportPath,
                "Choose export path…",
                "Choose the file the view and table exports write to",
            ),
            (
                Purpose::OpenEnvironment,
                "Open environment map…",
                "Light the view by an equirectangular Radiance .hdr or PNG map (one undo step)",
            ),
            (
                Purpose::OpenLabels,
                "Open label map…",
                "Draw a segmentation (an integer volume on the volume's grid or placed in its \
                 patient frame) with the volume; the Labels pane styles its labels",
            ),
        ];
        for (purpose, label, tip) in items {
            if ui
                .add_enabled(idle, egui::Button::new(label))
                .on_hover_text(tip)
                .clicked()
            {
                self.dialogs.open(ui.ctx(), purpose);
                ui.close();
            }
        }
    }

    /// Acts on a native dialog's answer.
    pub(super) fn poll_dialogs(&mut self, ctx: &egui::Context) {
        let Some((purpose, answer)) = self.dialogs.poll() else {
            return;
        };
        let Some(path) = answer else {
            self.toast(
                "no file chosen (without a desktop portal, type the path in the field instead)",
            );
            return;
        };
        match purpose {
            Purpose::OpenVolume | Purpose::OpenDicomFolder => {
                self.open(ctx, &path.to_string_lossy());
            }
            Purpose::OpenPreset => {
                self.editors
                    .files
                    .run(&mut self.doc, FileAction::Open, &path, None);
            }
            Purpose::SavePreset => {
                self.editors
                    .files
                    .run(&mut self.doc, FileAction::Save, &path, None);
            }
            Purpose::ExportPath => self.exporter.path = path.to_string_lossy().into_owned(),
            Purpose::OpenLabels => self.open_label_map(ctx, &path.to_string_lossy()),
            Purpose::OpenEnvironment => {
                let map = path.to_string_lossy().into_owned();
                self.doc.edit("environment map", |p| {
                    let shading = &mut p.render.shading;
                    shading.enabled = true;
                    shading.environment.enabled = true;
                    shading.environment.map = map;
                });
            }
        }
    }

    /// The device a job renders on: the window's, else a headless one with the budget.
    pub fn job_gpu(&self) -> JobGpu {
        JobGpu {
            window: self.gpu.as_ref().map(WindowGpu::current),
            options: self.budget.options(),
        }
    }

    /// The main viewport's technique (the one its last frame drew with) and size (its rect at
    /// full resolution; 512² before its first layout): what a job rendering "the current view"
    /// draws.
    pub(super) fn main_view(&self) -> (voltf_render::Technique, [u32; 2]) {
        let report = self.viewport.report();
        let technique = report
            .technique
            .unwrap_or_else(|| self.viewport.technique(self.doc.preset()));
        // The viewport at full resolution, not the last frame's size: that one is coarser
        // while the view refines or moves.
        let size = if self.viewport.full_size_px[0] > 0 {
            self.viewport.full_size_px
        } else if report.size[0] > 0 {
            report.size
        } else {
            [512, 512]
        };
        (technique, size)
    }

    /// Writes the current view to the export path as a PNG, in the background.
    pub fn export_view(&mut self, ctx: &egui::Context) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        let (technique, size) = self.main_view();
        let Some(params) = self.scene.render_params(self.viewport.camera, size) else {
            return;
        };
        let view = ViewExport {
            gpu: self.job_gpu(),
            scene: loaded.scene.clone(),
            tables: self.scene.tables().clone(),
            params: RenderParams {
                technique,
                ..params
            },
        };
        if let Err(e) = self.exporter.export_view(ctx, view) {
            self.error = Some(format!("{e:#}"));
        }
    }

    /// Whether an export is running.
    pub fn is_exporting(&self) -> bool {
        self.exporter.is_busy()
    }

    /// Shows a finished export's message or error.
    pub(super) fn poll_export(&mut self) {
        match self.exporter.poll() {
            Some(Ok(message)) => self.toast(message),
            Some(Err(e)) => self.error = Some(format!("export: {e:#}")),
            None => {}
        }
    }

    pub(super) fn export_menu_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Export to:");
        ui.add(egui::TextEdit::singleline(&mut self.exporter.path).desired_width(260.0))
            .on_hover_text("File path for the exports below (written atomically)");
        let busy = self.exporter.is_busy();
        let have_volume = self.loaded.is_some();
        if ui
            .add_enabled(
                !busy && have_volume,
                egui::Button::new("Export view as PNG"),
            )
            .on_hover_text("Render the current view at its size with read-back and write a PNG")
            .clicked()
        {
            self.export_view(ui.ctx());
            ui.close();
        }
        let table = self.scene.tables().table.clone();
        if ui
            .add_enabled(
                !busy && table.is_some(),
                egui::Button::new("Export pre-integrated table"),
            )
            .on_hover_text(
                "The current table: PNG if the path ends in .png, else raw little-endian f32 \
                 premultiplied RGBA (as voltf preintegrate)",
            )
            .clicked()
            && let Some(table) = table
        {
            if let Err(e) = self.exporter.export_table(ui.ctx(), table.value) {
                self.error = Some(format!("{e:#}"));
            }
            ui.close();
        }
    }

    pub(super) fn quit_ui(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested())
            && self.doc.is_dirty()
            && self.quit != Quit::Confirmed
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.quit = Quit::Asking;
        }
        if self.quit != Quit::Asking {
            return;
        }
        egui::Window::new("Quit with unsaved preset changes?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label("The preset has changes that are not saved to a file.");
                ui.horizontal(|ui| {
                    if ui
                        .button("Quit without saving")
                        .on_hover_text("Close voltf; the changes stay in the session file")
                        .clicked()
                    {
                        self.quit = Quit::Confirmed;
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                    if ui
                        .button("Cancel")
                        .on_hover_text("Keep working (save the preset from the File menu)")
                        .clicked()
                    {
                        self.quit = Quit::Running;
                    }
                });
            });
    }
}
