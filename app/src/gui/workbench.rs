//! The workbench state and its top-level layout: menu and volume toolbar on top, volume info and
//! histograms on the left, the live viewport in the centre, the editors on the right, the
//! status line at the bottom.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use voltf_core::Volume;
use voltf_core::histogram::{
    Histogram1d, Histogram2d, histogram_1d, histogram_2d, percentile_range,
};
use voltf_core::io::LoadOptions;

use super::document::Document;
use super::editors::{Editors, TableInfo};
use super::file_dialog::{FileDialogs, Purpose};
use super::job::{Job, JobContext, JobState};
use super::preset_files::FileAction;
use super::scene::TableState;
use super::session::{self, CameraState, Session};
use super::viewport::Viewport;
use super::{compare, default_preset, histogram_1d_view, histogram_2d_view, info_panel};

/// Fraction of the voxels "zoom to data" keeps in view.
const ZOOM_FRACTION: f64 = 0.99;

/// Histogram bins along the value axis.
const VALUE_BINS: usize = 256;
/// Histogram bins along the gradient-magnitude axis.
const GRADIENT_BINS: usize = 128;
/// How long a toast stays in the status line.
const TOAST_DURATION: Duration = Duration::from_secs(6);
/// Recent volumes kept in the File menu.
const MAX_RECENT: usize = 8;
/// How often the session is autosaved (when it changed).
const AUTOSAVE_INTERVAL: Duration = Duration::from_secs(2);

/// The built-in samples the menu offers.
pub const SAMPLES: [&str; 3] = [
    "sample:hydrogen?size=128",
    "sample:phantom?size=128",
    "sample:marschner-lobb?size=64",
];

/// A volume with its histograms, ready to show.
pub struct Loaded {
    /// What the user typed to open it.
    pub source: String,
    /// The volume.
    pub volume: Arc<Volume>,
    /// Its 1D value histogram.
    pub histogram_1d: Histogram1d,
    /// Its value × gradient-magnitude histogram.
    pub histogram_2d: Histogram2d,
}

/// Panel widths, points (remembered between runs by the session).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layout {
    /// The left info panel.
    pub left_width: f32,
    /// The right editors panel.
    pub right_width: f32,
}

impl Default for Layout {
    fn default() -> Self {
        Self {
            left_width: 260.0,
            right_width: 420.0,
        }
    }
}

/// Where quitting stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quit {
    /// No quit asked for (or the question was cancelled).
    Running,
    /// The window was asked to close with unsaved preset changes: the question is shown.
    Asking,
    /// The user confirmed; the window may close.
    Confirmed,
}

/// Everything the workbench window shows, drivable from tests.
pub struct Workbench {
    /// The path field's text.
    pub volume_text: String,
    /// The volume on screen.
    pub loaded: Option<Loaded>,
    /// Show histogram counts as log(1 + count).
    pub log_scale: bool,
    /// Limit the value axes to the central 99 % of the voxels.
    pub zoom_to_data: bool,
    /// The last error, shown in the status line.
    pub error: Option<String>,
    /// The preset being edited, with its undo history.
    pub doc: Document,
    /// The editor panel.
    pub editors: Editors,
    /// The main viewport.
    pub viewport: Viewport,
    /// Compare mode (two or three techniques side by side), when open.
    pub compare: Option<compare::Compare>,
    /// Panel widths.
    pub layout: Layout,
    /// Recently opened volumes, newest first.
    pub recent: Vec<String>,
    /// Short messages for the status line.
    pub toasts: Vec<(String, Instant)>,
    /// Where the session is autosaved; `None` disables the session.
    pub session_path: Option<PathBuf>,
    /// A crashed session the user may restore (shown as a dialog).
    pub restore_offer: Option<Session>,
    /// Where quitting stands (the question is asked with unsaved preset changes).
    pub quit: Quit,
    /// The export path field (screenshot, table).
    pub export_path: String,
    /// Native file dialogs (answered on a later frame).
    pub dialogs: FileDialogs,
    pending_restore: Option<Session>,
    last_autosave: Option<(Instant, Session)>,
    export_job: Option<Job<String>>,
    job: Option<Job<Loaded>>,
    histogram_2d_image: histogram_2d_view::HistogramImage,
}

impl Default for Workbench {
    fn default() -> Self {
        Self {
            volume_text: String::new(),
            loaded: None,
            log_scale: true,
            zoom_to_data: false,
            error: None,
            doc: Document::new(voltf_core::preset::Preset::default()),
            editors: Editors::default(),
            viewport: Viewport::new(0),
            compare: None,
            layout: Layout::default(),
            recent: Vec::new(),
            toasts: Vec::new(),
            session_path: None,
            restore_offer: None,
            quit: Quit::Running,
            export_path: "voltf-view.png".to_owned(),
            dialogs: FileDialogs::default(),
            pending_restore: None,
            last_autosave: None,
            export_job: None,
            job: None,
            histogram_2d_image: histogram_2d_view::HistogramImage::default(),
        }
    }
}

impl Workbench {
    /// Starts loading `source` (path, DICOM folder or `sample:…`) in the background.
    pub fn open(&mut self, ctx: &egui::Context, source: &str) {
        source.clone_into(&mut self.volume_text);
        if let Some(old) = self.job.take() {
            old.cancel();
        }
        let source = source.to_owned();
        match Job::spawn("voltf-load", ctx, move |job| {
            load_with_histograms(&source, job)
        }) {
            Ok(job) => self.job = Some(job),
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    /// Whether a load is in progress.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    /// Adds a message to the status line.
    pub fn toast(&mut self, text: impl Into<String>) {
        self.toasts.push((text.into(), Instant::now()));
    }

    /// Draws the whole window.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.poll_job();
        self.poll_export();
        self.poll_dialogs(ui.ctx());
        self.handle_dropped_files(ui.ctx());
        self.restore_ui(ui.ctx());
        self.quit_ui(ui.ctx());
        self.editors.handle_shortcuts(ui.ctx(), &mut self.doc);

        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui));
        let left = egui::Panel::left("info")
            .resizable(true)
            .default_size(self.layout.left_width)
            .show(ui, |ui| self.info_ui(ui));
        self.layout.left_width = left.response.rect.width();
        let right = egui::Panel::right("editors")
            .resizable(true)
            .default_size(self.layout.right_width)
            .show(ui, |ui| self.editors_ui(ui));
        self.layout.right_width = right.response.rect.width();
        egui::CentralPanel::default_margins().show(ui, |ui| self.central_ui(ui));

        if self.job.is_some() {
            ui.ctx().request_repaint_after(Duration::from_millis(50));
        }
        self.toasts.retain(|(_, at)| at.elapsed() < TOAST_DURATION);
        self.autosave();
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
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
                ui.checkbox(&mut self.viewport.show_debug, "Debug overlay")
                    .on_hover_text("Frame times, table state and edit-to-frame latency");
                if ui
                    .button("Reset layout")
                    .on_hover_text("Panel widths back to their defaults")
                    .clicked()
                {
                    self.layout = Layout::default();
                    ui.ctx().memory_mut(|m| *m = egui::Memory::default());
                    ui.close();
                }
            });
        });
    }

    /// The File menu's native-dialog items; each keeps a typed-path route too (the volume
    /// field, the preset path window, the export field) for machines without a portal.
    fn dialog_menu_ui(&mut self, ui: &mut egui::Ui) {
        let idle = !self.dialogs.is_open();
        let items = [
            (
                Purpose::OpenVolume,
                "Open volume…",
                "Choose a volume file in a native dialog",
            ),
            (
                Purpose::OpenDicomFolder,
                "Open DICOM folder…",
                "Choose a folder of DICOM slices in a native dialog",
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
    fn poll_dialogs(&mut self, ctx: &egui::Context) {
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
            Purpose::ExportPath => self.export_path = path.to_string_lossy().into_owned(),
        }
    }

    fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Volume:");
            let field = ui
                .add(egui::TextEdit::singleline(&mut self.volume_text).desired_width(420.0))
                .on_hover_text("A file (.nrrd .nhdr .mha .mhd .nii .nii.gz .dcm), a DICOM folder or sample:NAME[?size=N]; or drop a file on the window");
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui.button("Open").on_hover_text("Load the volume named in the field").clicked() || enter {
                let text = self.volume_text.trim().to_owned();
                self.open(ui.ctx(), &text);
            }
            ui.menu_button("Samples", |ui| {
                for name in SAMPLES {
                    if ui.button(name).on_hover_text("Open this built-in volume").clicked() {
                        self.open(ui.ctx(), name);
                        ui.close();
                    }
                }
            })
            .response
            .on_hover_text("Built-in volumes");
            ui.separator();
            ui.checkbox(&mut self.log_scale, "log scale")
                .on_hover_text("Show histogram counts as log(1 + count)");
            ui.checkbox(&mut self.zoom_to_data, "zoom to data")
                .on_hover_text("Limit the value axes to the central 99 % of the voxels");
        });
    }

    fn info_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &self.loaded else {
            ui.label("No volume loaded.");
            return;
        };
        egui::ScrollArea::vertical().show(ui, |ui| {
            info_panel::info_ui(ui, loaded);
            let value_range = self
                .zoom_to_data
                .then(|| percentile_range(&loaded.histogram_1d, ZOOM_FRACTION));
            ui.add_space(8.0);
            ui.heading("Value histogram");
            histogram_1d_view::histogram_1d_ui(
                ui,
                &loaded.histogram_1d,
                self.log_scale,
                value_range,
                140.0,
            );
            ui.heading("Value × gradient magnitude");
            self.histogram_2d_image
                .update(ui.ctx(), &loaded.histogram_2d);
            histogram_2d_view::histogram_2d_ui(
                ui,
                &loaded.histogram_2d,
                &self.histogram_2d_image,
                value_range,
            );
        });
    }

    fn editors_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &self.loaded else {
            ui.label("Open a volume to edit its transfer function.");
            return;
        };
        let table = TableInfo {
            table: self
                .viewport
                .scene
                .tables()
                .table
                .as_ref()
                .map(|t| t.value.as_ref()),
            compute_ms: self.viewport.scene.compute_ms(),
            pending: self.viewport.scene.is_pending(),
        };
        self.editors.ui(
            ui,
            &mut self.doc,
            &loaded.histogram_1d,
            &loaded.histogram_2d,
            &table,
        );
    }

    fn central_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &self.loaded else {
            ui.centered_and_justified(|ui| ui.label("Open a volume, or drop a file here."));
            return;
        };
        let edits = self
            .viewport
            .controls_ui(ui, self.doc.preset(), &loaded.volume);
        for edit in edits {
            self.doc.edit(&edit.description(), |p| edit.apply(p));
        }
        if let Some(compare) = &mut self.compare {
            // The main scene stays current for the editors' table preview and the status line.
            let preset = self.doc.preset();
            let technique = self.viewport.technique(preset);
            self.viewport.scene.update(
                preset,
                self.doc.generation(),
                &loaded.volume,
                &loaded.histogram_2d,
                technique,
            );
            compare.ui(ui, &mut self.viewport, loaded, &self.doc);
        } else {
            let generation = self.doc.generation();
            self.viewport.view_ui(
                ui,
                &loaded.volume,
                &loaded.histogram_2d,
                self.doc.preset(),
                generation,
            );
        }
    }

    fn status_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if let Some(job) = &self.job {
                ui.label(job.stage());
                ui.add(
                    egui::ProgressBar::new(job.fraction())
                        .desired_width(240.0)
                        .show_percentage(),
                );
                if ui.button("Cancel").on_hover_text("Stop loading").clicked() {
                    job.cancel();
                }
            } else if let Some(error) = &self.error {
                ui.colored_label(ui.visuals().error_fg_color, error);
            } else if let Some(loaded) = &self.loaded {
                ui.label(format!("Loaded {}", loaded.source));
            } else {
                ui.label("Ready");
            }
            ui.separator();
            match &self.viewport.scene.table_state {
                TableState::NotNeeded => {}
                TableState::Pending(fraction) => {
                    ui.label("pre-integrated table:");
                    ui.add(
                        egui::ProgressBar::new(fraction.unwrap_or(0.0))
                            .desired_width(120.0)
                            .animate(true),
                    );
                }
                TableState::Ready {
                    compute_ms,
                    from_cache,
                } => {
                    ui.label(if *from_cache {
                        "table from cache".to_owned()
                    } else if !self.viewport.show_timings {
                        "table ready".to_owned()
                    } else {
                        format!("table {compute_ms:.0} ms")
                    })
                    .on_hover_text(
                        "Time the table engine took for the current pre-integrated table",
                    );
                }
                TableState::Failed(e) => {
                    ui.colored_label(ui.visuals().error_fg_color, format!("table: {e}"));
                }
            }
            if self.doc.is_dirty() {
                ui.label("unsaved preset changes")
                    .on_hover_text("The preset differs from the last saved or loaded one");
            }
            for (text, _) in &self.toasts {
                ui.separator();
                ui.label(text);
            }
        });
    }

    fn poll_job(&mut self) {
        let Some(job) = &self.job else { return };
        match job.poll() {
            JobState::Running => {}
            JobState::Done(result) => {
                self.job = None;
                match result {
                    Ok(loaded) => self.install_loaded(loaded),
                    Err(e) => self.error = Some(format!("{e:#}")),
                }
            }
        }
    }

    /// Shows a freshly loaded volume: a new default preset unless the current one has unsaved
    /// edits, fresh tables, the source in the recent list.
    fn install_loaded(&mut self, loaded: Loaded) {
        self.error = None;
        let restore = self
            .pending_restore
            .take()
            .filter(|r| r.volume.as_deref() == Some(loaded.source.as_str()));
        if let Some(restore) = &restore {
            if let Some(preset) = restore.preset() {
                if restore.preset_dirty {
                    // Still unsaved: one undo step away from the volume's default preset.
                    self.doc = Document::new(default_preset::default_preset(
                        &loaded.histogram_1d,
                        diagonal_world(&loaded.volume),
                    ));
                    self.doc.replace("restored session", preset);
                } else {
                    self.doc = Document::new(preset);
                }
            }
            if let Some(camera) = restore.camera {
                self.viewport.camera = camera.camera();
            }
        } else if !self.doc.is_dirty() {
            let preset = default_preset::default_preset(
                &loaded.histogram_1d,
                diagonal_world(&loaded.volume),
            );
            self.doc = Document::new(preset);
        }
        self.viewport.scene = super::scene::Scene::default();
        self.recent.retain(|s| s != &loaded.source);
        self.recent.insert(0, loaded.source.clone());
        self.recent.truncate(MAX_RECENT);
        self.loaded = Some(loaded);
    }

    /// Reads the session at `path` (layout and recent volumes apply at once; a session that did
    /// not end cleanly is offered for restoring) and marks it running.
    pub fn start_session(&mut self, path: Option<PathBuf>) {
        self.session_path = path;
        let Some(path) = &self.session_path else {
            return;
        };
        match session::load(path) {
            Ok(previous) => {
                self.layout = previous.layout;
                self.recent.clone_from(&previous.recent);
                if previous.worth_restoring() {
                    self.restore_offer = Some(previous);
                }
            }
            Err(e) => self.toast(format!("session not restored: {e:#}")),
        }
        self.save_session(false);
    }

    /// What the session file would hold now.
    pub fn session_snapshot(&self, clean_exit: bool) -> Session {
        Session {
            volume: self.loaded.as_ref().map(|l| l.source.clone()),
            preset_json: self
                .loaded
                .as_ref()
                .and_then(|_| session::preset_json(self.doc.preset())),
            preset_dirty: self.doc.is_dirty(),
            camera: Some(CameraState::new(self.viewport.camera)),
            layout: self.layout,
            recent: self.recent.clone(),
            clean_exit,
        }
    }

    /// Writes the session now (`clean_exit` true when the window closes normally).
    pub fn save_session(&mut self, clean_exit: bool) {
        let Some(path) = self.session_path.clone() else {
            return;
        };
        let snapshot = self.session_snapshot(clean_exit);
        if let Err(e) = session::save(&path, &snapshot) {
            self.toast(format!("session not saved: {e:#}"));
        }
        self.last_autosave = Some((Instant::now(), snapshot));
    }

    fn autosave(&mut self) {
        if self.session_path.is_none() || self.restore_offer.is_some() {
            return;
        }
        if let Some((at, saved)) = &self.last_autosave
            && (at.elapsed() < AUTOSAVE_INTERVAL || *saved == self.session_snapshot(false))
        {
            return;
        }
        self.save_session(false);
    }

    /// Restores `previous`: opens its volume, then applies its preset and camera when loaded.
    pub fn restore(&mut self, ctx: &egui::Context, previous: Session) {
        if let Some(volume) = previous.volume.clone() {
            self.pending_restore = Some(previous);
            self.open(ctx, &volume);
        }
    }

    fn restore_ui(&mut self, ctx: &egui::Context) {
        let Some(offer) = &self.restore_offer else {
            return;
        };
        let volume = offer.volume.clone().unwrap_or_default();
        let mut choice = None;
        egui::Window::new("Restore the last session?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label(format!(
                    "voltf did not close normally last time. Restore {volume} with its preset{} \
                     and camera?",
                    if offer.preset_dirty {
                        " (unsaved changes)"
                    } else {
                        ""
                    }
                ));
                ui.horizontal(|ui| {
                    if ui
                        .button("Restore")
                        .on_hover_text("Open that volume with its preset and camera")
                        .clicked()
                    {
                        choice = Some(true);
                    }
                    if ui
                        .button("Discard")
                        .on_hover_text("Start fresh; the old session is forgotten")
                        .clicked()
                    {
                        choice = Some(false);
                    }
                });
            });
        match choice {
            Some(true) => {
                if let Some(offer) = self.restore_offer.take() {
                    self.restore(ctx, offer);
                }
            }
            Some(false) => self.restore_offer = None,
            None => {}
        }
    }

    fn quit_ui(&mut self, ctx: &egui::Context) {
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

    fn export_menu_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Export to:");
        ui.add(egui::TextEdit::singleline(&mut self.export_path).desired_width(260.0))
            .on_hover_text("File path for the exports below (written atomically)");
        let busy = self.export_job.is_some();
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
        let table = self.viewport.scene.tables().table.clone();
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
            let path = PathBuf::from(self.export_path.trim());
            self.spawn_export(ui.ctx(), move || {
                session::export_table(&path, &table.value)?;
                Ok(format!("table written to {}", path.display()))
            });
            ui.close();
        }
    }

    /// Writes the current view to the export path as a PNG, in the background.
    pub fn export_view(&mut self, ctx: &egui::Context) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        let report = self.viewport.report();
        let technique = report
            .technique
            .unwrap_or_else(|| self.viewport.technique(self.doc.preset()));
        let size = if report.size[0] > 0 {
            report.size
        } else {
            [512, 512]
        };
        let params = crate::render::RenderParams {
            size,
            ..super::scene::render_params(
                self.doc.preset(),
                &loaded.volume,
                self.viewport.camera,
                technique,
            )
        };
        let tables = self.viewport.scene.tables().clone();
        let volume = Arc::clone(&loaded.volume);
        let path = PathBuf::from(self.export_path.trim());
        self.spawn_export(ctx, move || {
            session::export_screenshot(&path, &volume, &tables, &params)?;
            Ok(format!("view written to {}", path.display()))
        });
    }

    fn spawn_export(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce() -> anyhow::Result<String> + Send + 'static,
    ) {
        match Job::spawn("voltf-export", ctx, move |_| work()) {
            Ok(job) => self.export_job = Some(job),
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    /// Whether an export is running.
    pub fn is_exporting(&self) -> bool {
        self.export_job.is_some()
    }

    fn poll_export(&mut self) {
        let Some(job) = &self.export_job else { return };
        if let JobState::Done(result) = job.poll() {
            self.export_job = None;
            match result {
                Ok(message) => self.toast(message),
                Err(e) => self.error = Some(format!("export: {e:#}")),
            }
        }
    }

    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()));
        if let Some(path) = dropped {
            self.open(ctx, &path.to_string_lossy());
        }
    }
}

/// The length of the volume box's diagonal, world units.
pub fn diagonal_world(volume: &Volume) -> f64 {
    let d = volume.dims();
    let s = volume.spacing();
    (0..3)
        .map(|i| (d[i] as f64 * s[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The background part of opening a volume: read it, then both histograms.
fn load_with_histograms(source: &str, job: &JobContext) -> anyhow::Result<Loaded> {
    job.set_stage("loading");
    let volume = voltf_core::io::load(source, &LoadOptions::default(), &job.progress)?;
    job.set_stage("1D histogram");
    let histogram_1d = histogram_1d(&volume, VALUE_BINS, &job.progress).context("1D histogram")?;
    job.set_stage("2D histogram");
    let histogram_2d =
        histogram_2d(&volume, VALUE_BINS, GRADIENT_BINS, &job.progress).context("2D histogram")?;
    Ok(Loaded {
        source: source.to_owned(),
        volume: Arc::new(volume),
        histogram_1d,
        histogram_2d,
    })
}
