//! The workbench state and its top-level layout: menu and volume toolbar on top, the status
//! line at the bottom, and between them the dock's panes (viewport, volume information,
//! histograms, library, editors), which the user arranges.

mod balance_job;
mod balance_link;
pub mod budget;
mod channel_planes;
mod channel_view;
pub mod compare;
pub mod compare_tables;
pub mod export;
mod label_map;
mod load;
pub mod loader;
mod menu;
mod panes;
pub mod probe_link;
mod restore;
pub mod session;
pub mod session_keeper;

use std::time::{Duration, Instant};

use super::viewport::gpu_bridge::WindowGpu;

use budget::Budget;
use export::Exporter;
use loader::Loader;
use session_keeper::SessionKeeper;
use voltf_render::{Scene, TableState};

use super::dock::{Dock, PaneBackgrounds};
use super::document::Document;
use super::editors::Editors;
use super::file_dialog::FileDialogs;
use super::library::Library;
use super::loaded::Loaded;
use super::panels::histogram_2d;
use super::viewport::Viewport;

/// Fraction of the voxels "zoom to data" keeps in view.
const ZOOM_FRACTION: f64 = 0.99;

/// How long a toast stays in the status line.
const TOAST_DURATION: Duration = Duration::from_secs(6);
/// Recent volumes kept in the File menu.
const MAX_RECENT: usize = 8;

/// The built-in samples the menu offers.
pub const SAMPLES: [&str; 3] = [
    "sample:hydrogen?size=128",
    "sample:phantom?size=128",
    "sample:marschner-lobb?size=64",
];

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

/// The undo step of a viewport window/level drag.
const WINDOW_LEVEL_EDIT: &str = "window/level of the TF";

/// Everything the workbench window shows, drivable from tests.
pub struct Workbench {
    /// The path field's text.
    pub volume_text: String,
    /// Who paints the background of the dock's panes and of the menu, tool and status bars:
    /// they do (the default: hosts that clear to another colour, such as egui_kittest's
    /// transparent one), or the window's clear colour, the panels' fill
    /// ([`WorkbenchApp`](crate::gui::WorkbenchApp)'s `clear_color`), which saves a
    /// full-window fill per UI frame (tens of milliseconds on lavapipe).
    pub pane_backgrounds: PaneBackgrounds,
    /// The volume on screen.
    loaded: Option<Loaded>,
    /// Show histogram counts as log(1 + count).
    log_scale: bool,
    /// Limit the value axes to the central 99 % of the voxels.
    zoom_to_data: bool,
    /// The last error, shown in the status line.
    error: Option<String>,
    /// The preset being edited, with its undo history.
    pub doc: Document,
    /// The editor panel.
    pub editors: Editors,
    /// The main viewport.
    pub viewport: Viewport,
    /// The main viewport's tables for the document (also the editors' table preview).
    pub scene: Scene,
    /// The window's GPU device and the volumes uploaded to it, shared by the viewports and
    /// the exports (`None` without a wgpu renderer).
    gpu: Option<WindowGpu>,
    /// Compare mode (two or three techniques side by side), when open.
    pub compare: Option<compare::Compare>,
    /// The arrangement of the panes.
    pub dock: Dock,
    /// The preset library.
    pub library: Library,
    /// Recently opened volumes, newest first.
    recent: Vec<String>,
    /// Short messages for the status line.
    toasts: Vec<(String, Instant)>,
    /// The session file: its autosave and the restore of a crashed one.
    pub session: SessionKeeper,
    /// Where quitting stands (the question is asked with unsaved preset changes).
    quit: Quit,
    /// The exports (their path and job).
    pub exporter: Exporter,
    /// Native file dialogs (answered on a later frame).
    dialogs: FileDialogs,
    /// The preset as the viewport's window/level drag found it.
    window_level_base: Option<voltf_core::preset::Preset>,
    /// Opening volumes: the load and a stand-in's streamed statistics.
    loader: Loader,
    histogram_2d_image: histogram_2d::HistogramImage,
    /// The GPU memory budget volumes are opened and uploaded with.
    pub budget: Budget,
    /// The next load reopens the same volume (a new budget): keep the document and camera.
    reload_keeps_view: bool,
    /// The preset the next volume shows instead of its default or restored one (`voltf VOLUME
    /// --preset P`).
    first_preset: Option<voltf_core::preset::Preset>,
    /// The running "Balance" of the 1D editor.
    balancing: Option<balance_job::Balancing>,
    /// The label map being read, and the name of the one drawn.
    label_job: Option<crate::gui::job::Job<(String, std::sync::Arc<voltf_core::labels::LabelMap>)>>,
    label_map_name: Option<String>,
    /// What the viewport draws of a multi-channel image.
    channel_view: channel_view::ChannelView,
    /// The 2D editor's histograms of a multi-channel image's channels.
    channel_planes: channel_planes::ChannelPlanes,
    /// The label the Labels pane highlights (clicked there or in the viewport).
    label_pick: LabelPick,
    /// The label map to open once the first volume is in (`voltf VOLUME --labels PATH`).
    first_labels: Option<String>,
    /// The visibility histogram the feature shares last came from, the document generation
    /// when it arrived, and the shares.
    shares_seen: Option<(
        u64,
        voltf_render::passes::query::VisibilityHistogram,
        Vec<crate::gui::editors::tf1d::overlay::FeatureShare>,
    )>,
}

/// The label the Labels pane highlights.
#[derive(Clone, Copy, Debug, Default)]
struct LabelPick {
    /// The label selected, if any.
    label: Option<u32>,
    /// It was picked in the viewport: the Labels pane comes to front (after the dock is drawn)
    /// and scrolls to it (when it is drawn next).
    from_viewport: bool,
}

impl Default for Workbench {
    fn default() -> Self {
        Self {
            volume_text: String::new(),
            pane_backgrounds: PaneBackgrounds::Painted,
            loaded: None,
            log_scale: true,
            zoom_to_data: false,
            error: None,
            doc: Document::new(voltf_core::preset::Preset::default()),
            editors: Editors::default(),
            viewport: Viewport::new(0),
            scene: Scene::default(),
            gpu: None,
            compare: None,
            dock: Dock::default(),
            library: Library::default(),
            recent: Vec::new(),
            toasts: Vec::new(),
            session: SessionKeeper::default(),
            quit: Quit::Running,
            exporter: Exporter::default(),
            dialogs: FileDialogs::default(),
            window_level_base: None,
            loader: Loader::default(),
            histogram_2d_image: histogram_2d::HistogramImage::default(),
            budget: Budget::default(),
            reload_keeps_view: false,
            first_preset: None,
            balancing: None,
            label_job: None,
            label_map_name: None,
            channel_view: channel_view::ChannelView::default(),
            channel_planes: channel_planes::ChannelPlanes::default(),
            label_pick: LabelPick::default(),
            first_labels: None,
            shares_seen: None,
        }
    }
}

impl Workbench {
    /// The volume on screen, with its statistics.
    pub fn loaded(&self) -> Option<&Loaded> {
        self.loaded.as_ref()
    }

    /// The error the status line shows, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Shows `message` as the status line's error.
    pub fn show_error(&mut self, message: impl Into<String>) {
        self.error = Some(message.into());
    }

    /// Whether the value axes are limited to the central 99 % of the voxels.
    pub fn zoom_to_data(&self) -> bool {
        self.zoom_to_data
    }

    /// The window's GPU device and its uploaded volumes (`None` without a wgpu renderer).
    pub fn gpu(&self) -> Option<&WindowGpu> {
        self.gpu.as_ref()
    }

    /// The preset the next loaded volume shows, in place of its default one and of what a
    /// session restores for it (the command line's `--preset`).
    pub fn set_first_preset(&mut self, preset: Option<voltf_core::preset::Preset>) {
        self.first_preset = preset;
    }

    /// Gives the workbench the window's GPU device.
    pub fn set_gpu(&mut self, gpu: WindowGpu) {
        self.gpu = Some(gpu);
    }

    /// Recently opened volumes, newest first.
    pub fn recent(&self) -> &[String] {
        &self.recent
    }

    /// Where quitting stands.
    pub fn quit(&self) -> Quit {
        self.quit
    }

    /// Lets the window close without asking (the smoke run and the probes end this way).
    pub fn confirm_quit(&mut self) {
        self.quit = Quit::Confirmed;
    }

    /// Whether a load is in progress.
    pub fn is_busy(&self) -> bool {
        self.loader.is_busy()
    }

    /// Why the streamed full-resolution statistics are paused (Resume or Stop), while they are.
    pub fn statistics_paused(&self) -> Option<String> {
        self.loader.stats_job()?.paused()
    }

    /// Adds a message to the status line.
    pub fn toast(&mut self, text: impl Into<String>) {
        self.toasts.push((text.into(), Instant::now()));
    }

    /// Draws the whole window.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.poll_job();
        if self.loaded.is_some()
            && let Some(path) = self.first_labels.take()
        {
            self.open_label_map(&ui.ctx().clone(), &path);
        }
        self.poll_label_job();
        self.poll_stats_job(&ui.ctx().clone());
        self.poll_export();
        self.poll_balance(&ui.ctx().clone());
        self.request_channel_plane(ui.ctx());
        self.poll_dialogs(ui.ctx());
        self.handle_dropped_files(ui.ctx());
        self.restore_ui(ui.ctx());
        self.quit_ui(ui.ctx());
        self.editors.handle_shortcuts(ui.ctx(), &mut self.doc);
        self.editors.begin_frame(ui.ctx(), &mut self.doc);

        // The bars' frame, without its fill where the window's clear colour is that fill.
        let mut bar = egui::Frame::side_top_panel(ui.style());
        if self.pane_backgrounds == PaneBackgrounds::WindowClear {
            bar = bar.fill(egui::Color32::TRANSPARENT);
        }
        egui::Panel::top("menu")
            .frame(bar)
            .show(ui, |ui| self.menu_ui(ui));
        self.editors.windows_ui(ui.ctx(), &mut self.doc);
        egui::Panel::top("toolbar")
            .frame(bar)
            .show(ui, |ui| self.toolbar_ui(ui));
        egui::Panel::bottom("status")
            .frame(bar)
            .show(ui, |ui| self.status_ui(ui));
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let mut dock = std::mem::take(&mut self.dock);
            dock.ui(ui, self);
            self.dock = dock;
            if self.label_pick.from_viewport && !self.dock.is_shown(crate::gui::dock::Pane::Labels)
            {
                self.dock.show(crate::gui::dock::Pane::Labels);
                ui.ctx().request_repaint();
            }
        });

        if self.loader.is_busy() {
            ui.ctx().request_repaint_after(Duration::from_millis(50));
        } else if self.loader.stats_running() {
            // The streamed pass's progress (and a pause) show within a few tenths of a second.
            ui.ctx().request_repaint_after(Duration::from_millis(250));
        }
        self.toasts.retain(|(_, at)| at.elapsed() < TOAST_DURATION);
        self.autosave();
    }

    /// The label the Labels pane highlights (a click on its row, or on its surface in the
    /// viewport).
    pub fn selected_label(&self) -> Option<u32> {
        self.label_pick.label
    }

    /// The 2D editor's histogram of image channel `channel` over `axis`, once computed (it is
    /// asked for while the editor edits that channel's 2D TF over that axis).
    pub fn channel_plane(
        &self,
        channel: usize,
        axis: voltf_core::tf::two_d::Axis,
    ) -> Option<&voltf_core::histogram::Histogram2d> {
        self.channel_planes.plane(channel, axis)
    }

    /// Asks for the histogram the 2D editor shows when it edits a channel's TF (computed once
    /// per channel and axis, on a background thread).
    fn request_channel_plane(&mut self, ctx: &egui::Context) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        let Some(channels) = &loaded.channels else {
            return;
        };
        let target = self.editors.tf1d.target;
        let Some(c) = target.channel(self.doc.preset()) else {
            return;
        };
        let axis = target.tf2d(self.doc.preset()).axis;
        self.channel_planes
            .request(ctx, channels, &channels.second_derivative, c, axis);
    }

    fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Volume:");
            let field = ui
                .add(egui::TextEdit::singleline(&mut self.volume_text).desired_width(420.0))
                .on_hover_text("A file (.nrrd .nhdr .mha .mhd .nii .nii.gz .dcm .tif .tiff), a folder of DICOM or TIFF slices or sample:NAME[?size=N]; or drop a file on the window");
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

    /// Applies the viewport's Ctrl+drag window/level to the document: one undo step per drag,
    /// always from the preset as the drag found it.
    fn apply_window_level(&mut self) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        if let Some(wl) = self.viewport.window_level {
            let base = self
                .window_level_base
                .get_or_insert_with(|| self.doc.preset().clone());
            let leveled = wl.apply(base, loaded.volume.range());
            self.doc.edit_merging(WINDOW_LEVEL_EDIT, |p| *p = leveled);
        }
        if self.viewport.take_window_level_end() {
            self.window_level_base = None;
            self.doc.end_gesture();
        }
    }

    fn status_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if let Some(job) = self.loader.job() {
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
                if let Some(job) = self.loader.stats_job() {
                    ui.separator();
                    ui.label(job.stage()).on_hover_text(
                        "The histograms shown are the coarse stand-in level's until the full \
                         resolution's, read chunk by chunk, replace them",
                    );
                    ui.add(
                        egui::ProgressBar::new(job.fraction())
                            .desired_width(160.0)
                            .show_percentage(),
                    );
                    let paused = job.paused();
                    if paused.is_some()
                        && ui
                            .button("Resume")
                            .on_hover_text("Read the slab again and go on")
                            .clicked()
                    {
                        job.resume();
                    }
                    if ui
                        .button("Stop")
                        .on_hover_text("Keep the stand-in's histograms")
                        .clicked()
                    {
                        job.cancel();
                    }
                    if let Some(why) = paused {
                        // Last, and cut to the line: the buttons stay in reach.
                        ui.add(
                            egui::Label::new(
                                egui::RichText::new(format!("paused: {why}"))
                                    .color(ui.visuals().error_fg_color),
                            )
                            .truncate(),
                        )
                        .on_hover_text(why);
                    }
                }
            } else {
                ui.label("Ready");
            }
            ui.separator();
            match &self.scene.table_state {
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
            if self.loaded.is_some() && self.viewport.show_timings {
                ui.separator();
                ui.label(crate::gui::viewport::frame_time_text(
                    &self.viewport.report(),
                ))
                .on_hover_text(
                    "The viewport's last frame: CPU encode, and submission until the GPU \
                         reported the work done (an upper bound: noticed at the next poll)",
                );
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
}
