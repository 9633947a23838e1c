//! Opening a volume: the background job that reads it and computes both histograms, and
//! installing the result (a fresh document, scene and camera).

use std::sync::Arc;

use anyhow::Context as _;
use voltf_core::histogram::boundary::boundary_stats;
use voltf_core::histogram::{histogram_1d, histogram_2d};
use voltf_core::io::LoadOptions;
use voltf_core::preset::default_preset;

use super::scene::Scene;
use super::{GRADIENT_BINS, MAX_RECENT, VALUE_BINS, Workbench};
use crate::gui::document::Document;
use crate::gui::job::{Job, JobContext, JobState};
use crate::gui::loaded::Loaded;

impl Workbench {
    /// Starts loading `source` (path, DICOM folder or `sample:…`) in the background.
    pub fn open(&mut self, ctx: &egui::Context, source: &str) {
        source.clone_into(&mut self.volume_text);
        if let Some(old) = self.job.take() {
            old.cancel();
        }
        if let Some(old) = self.stats_job.take() {
            old.cancel();
        }
        self.stats_wanted = None;
        let source = source.to_owned();
        match Job::spawn("voltf-load", ctx, move |job| {
            load_with_histograms(&source, job)
        }) {
            Ok(job) => self.job = Some(job),
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    /// Starts streaming a stand-in's full-resolution histograms once the viewport has drawn
    /// (or cannot draw), and replaces the stand-in's with them once they are done.
    pub(super) fn poll_stats_job(&mut self, ctx: &egui::Context) {
        let report = self.viewport.report();
        let drawn = report.frames > 0 || report.error.is_some() || self.gpu.is_none();
        if drawn && let Some(source) = self.stats_wanted.take() {
            let spawned = Job::spawn("voltf-stats", ctx, move |job| {
                full_resolution_histograms(&source, job)
            });
            self.stats_job = spawned.ok();
        }
        let (Some(job), Some(loaded)) = (&self.stats_job, &mut self.loaded) else {
            return;
        };
        if !loaded.stand_in {
            return;
        }
        match job.poll() {
            JobState::Running => {}
            JobState::Done(result) => {
                self.stats_job = None;
                match result {
                    Ok(Some((source, streamed))) if source == loaded.source => {
                        loaded.histogram_1d = streamed.one_d;
                        loaded.histogram_2d = streamed.two_d;
                        loaded.boundary = streamed.boundary;
                        loaded.stand_in = false;
                        if let Some(bricks) = &loaded.bricks
                            && let Err(e) = bricks.set_ranges(streamed.brick_ranges)
                        {
                            self.error = Some(format!("{source}: {e}"));
                        }
                    }
                    Ok(_) => {}
                    Err(e) => self.error = Some(format!("full-resolution histograms: {e:#}")),
                }
            }
        }
    }

    pub(super) fn poll_job(&mut self) {
        let Some(job) = &self.job else { return };
        match job.poll() {
            JobState::Running => {}
            JobState::Done(result) => {
                self.job = None;
                match result {
                    Ok(loaded) => {
                        // An image too large for the GPU budget opened on a coarse level: its
                        // full-resolution histograms are streamed once its first frame is
                        // drawn (the pass competes for the CPU with the first bricks).
                        self.stats_wanted = loaded.stand_in.then(|| loaded.source.clone());
                        self.install_loaded(loaded);
                    }
                    Err(e) => self.error = Some(format!("{e:#}")),
                }
            }
        }
    }

    /// Shows a freshly loaded volume: a new default preset unless the current one has unsaved
    /// edits, fresh tables, the source in the recent list.
    pub(super) fn install_loaded(&mut self, loaded: Loaded) {
        self.error = None;
        let same = self.loaded.as_ref().map(|l| l.source.as_str()) == Some(loaded.source.as_str());
        if std::mem::take(&mut self.reload_keeps_view) && same {
            // The same volume again (a new GPU budget): the document and the view stay.
            self.scene = Scene::default();
            self.loaded = Some(loaded);
            return;
        }
        let restore = self
            .pending_restore
            .take()
            .filter(|r| r.volume.as_deref() == Some(loaded.source.as_str()));
        if let Some(restore) = &restore {
            if let Some(preset) = restore.preset() {
                if restore.preset_dirty {
                    // Still unsaved: one undo step away from the volume's default preset.
                    self.doc = Document::new(default_preset(
                        &loaded.histogram_1d,
                        loaded.volume.diagonal_world(),
                    ));
                    self.doc.replace("restored session", preset);
                } else {
                    self.doc = Document::new(preset);
                }
            }
            match restore.camera {
                Some(camera) => self.viewport.camera = camera.camera(),
                None => self.viewport.reset_view(&loaded.volume),
            }
        } else {
            // A new volume starts from its default view (anterior for a patient volume).
            self.viewport.reset_view(&loaded.volume);
        }
        if restore.is_none() && !self.doc.is_dirty() {
            let preset = default_preset(&loaded.histogram_1d, loaded.volume.diagonal_world());
            self.doc = Document::new(preset);
        }
        self.scene = Scene::default();
        self.recent.retain(|s| s != &loaded.source);
        self.recent.insert(0, loaded.source.clone());
        self.recent.truncate(MAX_RECENT);
        self.loaded = Some(loaded);
    }

    pub(super) fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()));
        if let Some(path) = dropped {
            self.open(ctx, &path.to_string_lossy());
        }
    }
}

/// The background part of opening a volume: read it, then both histograms and the boundary
/// statistics.
fn load_with_histograms(source: &str, job: &JobContext) -> anyhow::Result<Loaded> {
    job.set_stage("loading");
    let budget = voltf_render::gpu_context::session_options().max_texture_bytes;
    let bricked = crate::large_image::open_bricked(
        source,
        voltf_render::Bricking::WhenTooLarge,
        budget,
        false,
        &job.progress,
    )?;
    let (volume, bricks) = match bricked {
        Some((stand_in, image)) => (stand_in, Some(image)),
        None => (
            voltf_core::io::load(source, &LoadOptions::default(), &job.progress)?,
            None,
        ),
    };
    job.set_stage("1D histogram");
    let histogram_1d = histogram_1d(&volume, VALUE_BINS, &job.progress).context("1D histogram")?;
    job.set_stage("2D histogram");
    let histogram_2d =
        histogram_2d(&volume, VALUE_BINS, GRADIENT_BINS, &job.progress).context("2D histogram")?;
    job.set_stage("boundary statistics");
    let boundary =
        boundary_stats(&volume, VALUE_BINS, &job.progress).context("boundary statistics")?;
    let volume = Arc::new(volume);
    if let Some(image) = &bricks {
        voltf_render::gpu_context::register_bricks(
            &volume,
            Arc::clone(&image.source) as Arc<dyn voltf_core::bricks::pyramid::BrickSource>,
            image.spacing,
        );
    }
    Ok(Loaded {
        source: source.to_owned(),
        volume,
        histogram_1d,
        histogram_2d,
        boundary,
        stand_in: bricks.is_some(),
        bricks: bricks.map(|b| b.source),
    })
}

/// The full-resolution histograms of an OME-Zarr image too large for the GPU budget, streamed
/// slab by slab (`None` for an image that fits: it is loaded whole).
fn full_resolution_histograms(
    source: &str,
    job: &JobContext,
) -> anyhow::Result<Option<(String, voltf_core::histogram::streamed::StreamedHistograms)>> {
    use voltf_core::io::zarr;
    let parsed = zarr::Source::parse(source).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    if parsed.level.is_some() {
        return Ok(None);
    }
    let image = zarr::open(&parsed).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let reader = image
        .level_reader(0)
        .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let bytes = reader.dims.iter().product::<u64>() * if reader.is_u8() { 1 } else { 4 };
    if bytes <= voltf_render::gpu_context::session_options().max_texture_bytes {
        return Ok(None);
    }
    job.set_stage("full-resolution histograms");
    let streamed = match voltf_core::histogram::streamed::histograms(
        &reader,
        VALUE_BINS,
        VALUE_BINS,
        GRADIENT_BINS,
        &job.progress,
    ) {
        Ok(streamed) => streamed,
        // Stopped: the stand-in's histograms stay.
        Err(voltf_core::histogram::streamed::StreamError::Cancelled(_)) => return Ok(None),
        Err(e) => anyhow::bail!("{source}: {e}"),
    };
    Ok(Some((source.to_owned(), streamed)))
}
