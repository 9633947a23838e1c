//! The egui workbench: open a volume (typed path, drag and drop, recent files or a built-in
//! sample), see its metadata and histograms, edit its transfer function (the editors panel) and
//! see it live in the GPU viewport (drawn through the one bridge file, `viewport::gpu_bridge`).
//! Loading, histograms and pre-integrated tables run off the UI thread.
//!
//! Folders by responsibility: `document` (the edited preset and its history), `editors` (the
//! 1D, 2D, iso and pre-integration editors), `panels` (info, histograms, history, help, preset
//! files), `library` (built-in and saved presets as thumbnails), `viewport` (the GPU view widget
//! and its bridge), `dock` (the panes' tiles),
//! `workbench` (the window: menu, scene tables, session, exports, loading, compare mode).

pub mod dock;
pub mod document;
pub mod editors;
pub mod file_dialog;
mod job;
pub mod latency_probe;
pub mod library;
pub mod loaded;
pub mod pane_view;
pub mod panels;
pub mod smoke;
pub mod style;
pub mod viewport;
pub mod workbench;

use std::sync::{Arc, Mutex, PoisonError};

pub use job::{Job, JobState};
pub use loaded::Loaded;
use viewport::gpu_bridge;
pub use workbench::session;
pub use workbench::{Quit, SAMPLES, Workbench};

/// What the workbench opens when started without a volume.
pub const DEFAULT_VOLUME: &str = "sample:phantom?size=128";

/// Opens the workbench window on `volume` and runs until it is closed; `max_texture_bytes` is
/// the command line's GPU memory budget.
pub fn run(launch: Launch<'_>) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("voltf")
            .with_inner_size([1400.0, 860.0])
            .with_drag_and_drop(true),
        // egui's dithering costs a UI frame on lavapipe about a tenth of its time (9 of 86 ms
        // at 1400 × 860); the viewport's image does not go through it.
        dithering: false,
        wgpu_options: wgpu_options(),
        ..Default::default()
    };
    let volume = launch.volume.to_owned();
    let (max_texture_bytes, preset, labels) =
        (launch.max_texture_bytes, launch.preset, launch.labels);
    let failure = Arc::new(Mutex::new(None));
    let app_failure = Arc::clone(&failure);
    eframe::run_native(
        "voltf",
        options,
        Box::new(move |cc| {
            let mut app = WorkbenchApp::new(cc, &volume, max_texture_bytes, preset);
            // eframe clears the window to `clear_color`, the panels' fill.
            app.workbench.pane_backgrounds = dock::PaneBackgrounds::WindowClear;
            app.workbench.set_first_labels(labels);
            app.failure = app_failure;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the workbench window: {e}"))?;
    // The smoke test's failure, reported once eframe has closed the window (and saved the
    // session).
    let failure = failure
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .take();
    match failure {
        Some(error) => Err(anyhow::anyhow!(error)),
        None => Ok(()),
    }
}

pub use smoke::SMOKE_EXIT_VAR;

/// eframe's wgpu set-up (its low-latency surface: one frame in flight) with the renderer's
/// optional features added to its device request where the adapter offers them
/// ([`voltf_render::device::optional_features`]).
fn wgpu_options() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    let base = Arc::clone(&setup.device_descriptor);
    setup.device_descriptor = Arc::new(move |adapter| {
        let mut descriptor = base(adapter);
        descriptor.required_features |= voltf_render::device::optional_features(adapter);
        descriptor
    });
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..eframe::NativeOptions::default().wgpu_options
    }
}

/// What the command line opens the workbench with.
pub struct Launch<'a> {
    /// The volume source.
    pub volume: &'a str,
    /// The GPU memory budget for the volume, bytes (`None`: the default).
    pub max_texture_bytes: Option<u64>,
    /// The preset the first volume shows instead of its default one.
    pub preset: Option<voltf_core::preset::Preset>,
    /// The label map drawn with the first volume.
    pub labels: Option<String>,
}

/// The eframe shell around [`Workbench`]: installs the GPU bridge and opens the first volume.
pub struct WorkbenchApp {
    /// The workbench.
    pub workbench: Workbench,
    /// The edit-to-frame latency probe, when `VOLTF_LATENCY_PROBE` asks for it.
    pub probe: Option<latency_probe::LatencyProbe>,
    /// Why the smoke test ([`SMOKE_EXIT_VAR`]) closed the window, for [`run`] to report.
    pub failure: Arc<Mutex<Option<String>>>,
    /// The smoke exit, when [`SMOKE_EXIT_VAR`] asks for one.
    pub smoke: Option<smoke::Smoke>,
}

impl WorkbenchApp {
    /// Installs the viewport's GPU resources into eframe's (or egui_kittest's) wgpu renderer,
    /// starts the session in the config directory and starts loading `volume`, with the
    /// command line's GPU memory budget and preset when it gave them.
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        volume: &str,
        max_texture_bytes: Option<u64>,
        preset: Option<voltf_core::preset::Preset>,
    ) -> Self {
        let mut workbench = Workbench::default();
        if let Some(bytes) = max_texture_bytes {
            workbench.budget = workbench::budget::Budget::from_command_line(bytes);
        }
        workbench.set_first_preset(preset);
        Self::start(cc, workbench, volume, session::session_path())
    }

    /// [`WorkbenchApp::new`] with the session file at `session_path` (`None`: no session, as
    /// the UI tests run) and the default budget.
    pub fn with_session(
        cc: &eframe::CreationContext<'_>,
        volume: &str,
        session_path: Option<std::path::PathBuf>,
    ) -> Self {
        Self::start(cc, Workbench::default(), volume, session_path)
    }

    fn start(
        cc: &eframe::CreationContext<'_>,
        mut workbench: Workbench,
        volume: &str,
        session_path: Option<std::path::PathBuf>,
    ) -> Self {
        match &cc.wgpu_render_state {
            Some(render_state) => {
                let gpu = gpu_bridge::install(render_state, workbench.budget.options());
                workbench.set_gpu(gpu);
            }
            None => workbench.show_error("no wgpu renderer: the viewport cannot draw"),
        }
        workbench.start_session(session_path);
        workbench.open(&cc.egui_ctx, volume);
        Self {
            workbench,
            probe: latency_probe::LatencyProbe::from_env(),
            failure: Arc::new(Mutex::new(None)),
            smoke: smoke::Smoke::from_env(),
        }
    }
}

impl eframe::App for WorkbenchApp {
    /// The panels' fill, so the dock's panes need not paint it
    /// ([`Workbench::pane_backgrounds`]).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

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
            self.workbench.confirm_quit();
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if let Some(smoke) = &mut self.smoke {
            smoke.step(&mut self.workbench, ui.ctx(), &self.failure);
        }
    }
}
