//! The egui workbench. For now: open a volume (typed path, drag and drop, or the built-in
//! sample), see its metadata and its 1D and 2D histograms. Loading and histograms run off the
//! UI thread with a progress bar and can be cancelled.

pub mod document;
pub mod editors;
pub mod help_panel;
mod histogram_1d_view;
mod histogram_2d_view;
pub mod history_panel;
pub mod tf1d_details;
pub mod tf1d_editor;
pub mod tf1d_transform;
mod info_panel;
mod job;
mod workbench;

pub use job::{Job, JobState};
pub use workbench::{Loaded, Workbench};

/// What the workbench opens when started without a volume.
pub const DEFAULT_VOLUME: &str = "sample:phantom?size=128";

/// Opens the workbench window on `volume` and runs until it is closed.
pub fn run(volume: &str) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("voltf")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    let volume = volume.to_owned();
    eframe::run_native(
        "voltf",
        options,
        Box::new(move |cc| {
            let mut workbench = Workbench::default();
            workbench.open(&cc.egui_ctx, &volume);
            Ok(Box::new(WorkbenchApp { workbench }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the workbench window: {e}"))
}

/// Set to `1` to close the window once the first volume and its histograms are on screen (exit
/// code 0) or loading failed (exit code 1): the end-to-end test of the real window under Xvfb.
pub const SMOKE_EXIT_VAR: &str = "VOLTF_SMOKE_EXIT";

/// The eframe shell around [`Workbench`].
struct WorkbenchApp {
    workbench: Workbench,
}

impl eframe::App for WorkbenchApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.workbench.ui(ui);
        if std::env::var(SMOKE_EXIT_VAR).is_ok_and(|v| v == "1") && !self.workbench.is_busy() {
            if let Some(error) = &self.workbench.error {
                #[expect(clippy::print_stderr, reason = "smoke-test diagnostics")]
                {
                    eprintln!("error: {error}");
                }
                std::process::exit(1);
            }
            if self.workbench.loaded.is_some() {
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }
}
