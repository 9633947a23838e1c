//! The workbench state and its top-level layout.

use std::sync::Arc;

use anyhow::Context as _;
use voltf_core::Volume;
use voltf_core::histogram::{
    Histogram1d, Histogram2d, histogram_1d, histogram_2d, percentile_range,
};
use voltf_core::io::LoadOptions;

use super::job::{Job, JobContext, JobState};
use super::{histogram_1d_view, histogram_2d_view, info_panel};

/// Fraction of the voxels "zoom to data" keeps in view.
const ZOOM_FRACTION: f64 = 0.99;

/// Histogram bins along the value axis.
const VALUE_BINS: usize = 256;
/// Histogram bins along the gradient-magnitude axis.
const GRADIENT_BINS: usize = 128;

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

/// Everything the workbench window shows, drivable from tests.
#[derive(Default)]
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
    job: Option<Job<Loaded>>,
    histogram_2d_image: histogram_2d_view::HistogramImage,
}

impl Workbench {
    /// Starts loading `source` (path, DICOM folder or `sample:…`) in the background.
    pub fn open(&mut self, ctx: &egui::Context, source: &str) {
        source.clone_into(&mut self.volume_text);
        self.log_scale = true;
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

    /// Draws the whole window.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.poll_job();
        self.handle_dropped_files(ui.ctx());

        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui));
        egui::Panel::left("info")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| match &self.loaded {
                Some(loaded) => info_panel::info_ui(ui, loaded),
                None => {
                    ui.label("No volume loaded.");
                }
            });
        egui::CentralPanel::default_margins().show(ui, |ui| {
            let Some(loaded) = &self.loaded else {
                ui.centered_and_justified(|ui| ui.label("Open a volume, or drop a file here."));
                return;
            };
            let height = (ui.available_height() - 24.0) / 2.0;
            let value_range = self
                .zoom_to_data
                .then(|| percentile_range(&loaded.histogram_1d, ZOOM_FRACTION));
            ui.heading("Value histogram");
            histogram_1d_view::histogram_1d_ui(
                ui,
                &loaded.histogram_1d,
                self.log_scale,
                value_range,
                height * 0.8,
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

        if self.job.is_some() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(50));
        }
    }

    fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Volume:");
            let field = ui
                .add(egui::TextEdit::singleline(&mut self.volume_text).desired_width(420.0))
                .on_hover_text("A file (.nrrd .nhdr .mha .mhd .nii .nii.gz .dcm), a DICOM folder or sample:NAME[?size=N]");
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui.button("Open").on_hover_text("Load the volume named in the field").clicked() || enter {
                let text = self.volume_text.trim().to_owned();
                self.open(ui.ctx(), &text);
            }
            ui.menu_button("Samples", |ui| {
                for name in ["sample:phantom?size=128", "sample:hydrogen?size=128", "sample:marschner-lobb?size=64"] {
                    if ui.button(name).clicked() {
                        self.open(ui.ctx(), name);
                        ui.close();
                    }
                }
            });
            ui.separator();
            ui.checkbox(&mut self.log_scale, "log scale")
                .on_hover_text("Show histogram counts as log(1 + count)");
            ui.checkbox(&mut self.zoom_to_data, "zoom to data")
                .on_hover_text("Limit the value axes to the central 99 % of the voxels");
        });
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
        });
    }

    fn poll_job(&mut self) {
        let Some(job) = &self.job else { return };
        match job.poll() {
            JobState::Running => {}
            JobState::Done(result) => {
                self.job = None;
                match result {
                    Ok(loaded) => {
                        self.error = None;
                        self.loaded = Some(loaded);
                    }
                    Err(e) => self.error = Some(format!("{e:#}")),
                }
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
