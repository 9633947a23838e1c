//! The egui workbench: open a volume (typed path, drag and drop, recent files or a built-in
//! sample), see its metadata and histograms, edit its transfer function (the editors panel) and
//! see it live in the GPU viewport (drawn through the one bridge file, [`gpu_bridge`]).
//! Loading, histograms and pre-integrated tables run off the UI thread.

pub mod compare;
pub mod compare_tables;
pub mod default_preset;
pub mod document;
pub mod editors;
pub mod file_dialog;
pub mod gpu_bridge;
pub mod help_panel;
mod histogram_1d_view;
mod histogram_2d_view;
pub mod history_panel;
mod info_panel;
pub mod iso_table;
mod job;
pub mod preint_panel;
pub mod preset_files;
pub mod scene;
pub mod session;
pub mod tf1d_details;
pub mod tf1d_editor;
pub mod tf1d_transform;
pub mod tf2d_editor;
pub mod tf2d_paint;
pub mod viewport;
pub mod viewport_latency;
mod workbench;

pub use job::{Job, JobState};
pub use workbench::{Layout, Loaded, Quit, SAMPLES, Workbench};

/// What the workbench opens when started without a volume.
pub const DEFAULT_VOLUME: &str = "sample:phantom?size=128";

/// Opens the workbench window on `volume` and runs until it is closed.
pub fn run(volume: &str) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("voltf")
            .with_inner_size([1400.0, 860.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    let volume = volume.to_owned();
    eframe::run_native(
        "voltf",
        options,
        Box::new(move |cc| Ok(Box::new(WorkbenchApp::new(cc, &volume)))),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the workbench window: {e}"))
}

/// Set to `1` to close the window once the first volume, its histograms and a viewport frame
/// are on screen (exit code 0) or loading or rendering failed (exit code 1): the end-to-end
/// test of the real window under Xvfb.
pub const SMOKE_EXIT_VAR: &str = "VOLTF_SMOKE_EXIT";

/// The eframe shell around [`Workbench`]: installs the GPU bridge and opens the first volume.
pub struct WorkbenchApp {
    /// The workbench.
    pub workbench: Workbench,
    /// The edit-to-frame latency probe, when `VOLTF_LATENCY_PROBE` asks for it.
    pub probe: Option<viewport_latency::LatencyProbe>,
}

impl WorkbenchApp {
    /// Installs the viewport's GPU resources into eframe's (or egui_kittest's) wgpu renderer,
    /// starts the session in the config directory and starts loading `volume`.
    pub fn new(cc: &eframe::CreationContext<'_>, volume: &str) -> Self {
        Self::with_session(cc, volume, session::session_path())
    }

    /// [`WorkbenchApp::new`] with the session file at `session_path` (`None`: no session, as
    /// the UI tests run).
    pub fn with_session(
        cc: &eframe::CreationContext<'_>,
        volume: &str,
        session_path: Option<std::path::PathBuf>,
    ) -> Self {
        let mut workbench = Workbench::default();
        match &cc.wgpu_render_state {
            Some(render_state) => gpu_bridge::install(render_state),
            None => workbench.error = Some("no wgpu renderer: the viewport cannot draw".to_owned()),
        }
        workbench.start_session(session_path);
        workbench.open(&cc.egui_ctx, volume);
        Self {
            workbench,
            probe: viewport_latency::LatencyProbe::from_env(),
        }
    }
}

impl eframe::App for WorkbenchApp {
    fn on_exit(&mut self) {
        self.workbench.save_session(true);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.workbench.ui(ui);
        if let Some(probe) = &mut self.probe
            && probe.step(&mut self.workbench, ui.ctx())
        {
            #[expect(clippy::print_stderr, reason = "the probe's report")]
            {
                eprintln!("{}", probe.summary());
            }
            self.probe = None;
            self.workbench.quit = Quit::Confirmed;
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if std::env::var(SMOKE_EXIT_VAR).is_ok_and(|v| v == "1") && !self.workbench.is_busy() {
            let report = self.workbench.viewport.report();
            let error = self.workbench.error.clone().or(report.error);
            if let Some(error) = error {
                #[expect(clippy::print_stderr, reason = "smoke-test diagnostics")]
                {
                    eprintln!("error: {error}");
                }
                std::process::exit(1);
            }
            if self.workbench.loaded.is_some() && report.frames > 0 && report.gpu_ms.is_some() {
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            } else {
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(50));
            }
        }
    }
}
