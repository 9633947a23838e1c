//! [`Loader`]: opening a volume in the background — the job that reads it and computes both
//! histograms and the boundary statistics, and for an image opened on a stand-in level the
//! streamed pass that replaces them with the full resolution's once its first frame is drawn.

use std::sync::Arc;

use anyhow::Context as _;
use voltf_core::histogram::streamed::StreamedHistograms;
use voltf_core::histogram::{histogram_1d, histogram_2d_and_boundary};
use voltf_core::io::LoadOptions;
use voltf_render::SceneVolume;

use crate::gui::job::{Job, JobContext, JobState};
use crate::gui::loaded::{ImageChannels, Loaded};
use voltf_core::Volume;

/// Histogram bins along the value axis.
pub const VALUE_BINS: usize = 256;
/// Histogram bins along the gradient-magnitude axis.
pub const GRADIENT_BINS: usize = 128;
/// Voxels the value × f'' histogram counts at most (evenly spaced planes beyond).
pub const SECOND_HISTOGRAM_VOXELS: usize = 16 << 20;

/// The load in progress and the streamed statistics of a stand-in.
#[derive(Default)]
pub struct Loader {
    job: Option<Job<Loaded>>,
    /// The full-resolution histograms of a stand-in's image, streamed ([`Loaded::stand_in`]).
    stats: Option<Job<Option<(String, StreamedHistograms)>>>,
    /// A stand-in's source whose full-resolution histograms start after its first frame.
    stats_wanted: Option<String>,
}

impl Loader {
    /// Starts loading `source` (path, DICOM folder, OME-Zarr or `sample:…`) in the background,
    /// an OME-Zarr image larger than `max_texture_bytes` as a stand-in level and its bricks;
    /// stops the load and the streamed pass in progress.
    pub fn open(
        &mut self,
        ctx: &egui::Context,
        source: &str,
        max_texture_bytes: u64,
    ) -> anyhow::Result<()> {
        if let Some(old) = self.job.take() {
            old.cancel();
        }
        if let Some(old) = self.stats.take() {
            old.cancel();
        }
        self.stats_wanted = None;
        let source = source.to_owned();
        self.job = Some(Job::spawn("voltf-load", ctx, move |job| {
            load_with_histograms(&source, max_texture_bytes, job)
        })?);
        Ok(())
    }

    /// Whether a load is in progress.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    /// The load in progress (its stage, progress and cancel).
    pub fn job(&self) -> Option<&Job<Loaded>> {
        self.job.as_ref()
    }

    /// Whether the streamed pass runs and is not paused (its progress is worth repainting).
    pub fn stats_running(&self) -> bool {
        self.stats.as_ref().is_some_and(|j| j.paused().is_none())
    }

    /// The streamed pass in progress.
    pub fn stats_job(&self) -> Option<&Job<Option<(String, StreamedHistograms)>>> {
        self.stats.as_ref()
    }

    /// The finished load, once; `None` while it runs or when none ran.
    pub fn poll(&mut self) -> Option<anyhow::Result<Loaded>> {
        let job = self.job.as_ref()?;
        match job.poll() {
            JobState::Running => None,
            JobState::Done(result) => {
                self.job = None;
                if let Ok(loaded) = &result {
                    // An image too large for the GPU budget opened on a coarse level: its
                    // full-resolution histograms are streamed once its first frame is drawn
                    // (the pass competes for the CPU with the first bricks).
                    self.stats_wanted = loaded.stand_in.then(|| loaded.source.clone());
                }
                Some(result)
            }
        }
    }

    /// Starts the streamed pass of a stand-in once its first frame is `drawn`, and once it is
    /// done gives `loaded` (still that image's stand-in) the full resolution's histograms,
    /// boundary statistics and brick ranges. The error to show, if any.
    pub fn poll_stats(
        &mut self,
        ctx: &egui::Context,
        drawn: bool,
        loaded: Option<&mut Loaded>,
    ) -> Option<String> {
        if drawn && let Some(source) = self.stats_wanted.take() {
            let spawned = Job::spawn("voltf-stats", ctx, move |job| {
                full_resolution_histograms(&source, job)
            });
            self.stats = spawned.ok();
        }
        let (Some(job), Some(loaded)) = (&self.stats, loaded) else {
            return None;
        };
        if !loaded.stand_in {
            return None;
        }
        let JobState::Done(result) = job.poll() else {
            return None;
        };
        self.stats = None;
        match result {
            Ok(Some((source, streamed))) if source == loaded.source => {
                loaded.histogram_1d = streamed.one_d;
                loaded.histogram_2d = streamed.two_d;
                loaded.boundary = streamed.boundary;
                loaded.stand_in = false;
                let bricks = loaded.bricks.as_ref()?;
                bricks
                    .set_ranges(streamed.brick_ranges)
                    .err()
                    .map(|e| format!("{source}: {e}"))
            }
            Ok(_) => None,
            Err(e) => Some(format!("full-resolution histograms: {e:#}")),
        }
    }
}

/// The background part of opening a volume: read it (an OME-Zarr image larger than
/// `max_texture_bytes` as a stand-in level and its bricks), then both histograms and the
/// boundary statistics.
fn load_with_histograms(
    source: &str,
    max_texture_bytes: u64,
    job: &JobContext,
) -> anyhow::Result<Loaded> {
    job.set_stage("loading");
    let bricked = crate::large_image::open_bricked(
        source,
        voltf_render::Bricking::WhenTooLarge,
        max_texture_bytes,
        false,
        &job.progress,
    )?;
    let (volume, bricks, others) = if let Some((stand_in, image)) = bricked {
        (stand_in, Some(image), Vec::new())
    } else {
        let mut channels = load_every_channel(source, &job.progress)?.into_iter();
        let first = channels
            .next()
            .ok_or_else(|| anyhow::anyhow!("{source}: the image has no channel"))?;
        (first, None, channels.collect())
    };
    job.set_stage("1D histogram");
    let histogram_1d = histogram_1d(&volume, VALUE_BINS, &job.progress).context("1D histogram")?;
    job.set_stage("2D histogram and boundary statistics");
    let (histogram_2d, boundary) =
        histogram_2d_and_boundary(&volume, VALUE_BINS, GRADIENT_BINS, &job.progress)
            .context("2D histogram and boundary statistics")?;
    job.set_stage("value × f'' histogram");
    let second_derivative_range = voltf_core::histogram::second_derivative_range(&volume);
    let plane_stride = volume.voxel_count().div_ceil(SECOND_HISTOGRAM_VOXELS);
    let histogram_second = voltf_core::histogram::histogram_2d_second_derivative(
        &volume,
        second_derivative_range,
        VALUE_BINS,
        GRADIENT_BINS,
        plane_stride,
        &job.progress,
    )
    .context("value × f'' histogram")?;
    let volume = Arc::new(volume);
    let channels = if others.is_empty() {
        None
    } else {
        job.set_stage("channel histograms");
        let volumes: Vec<Arc<Volume>> = std::iter::once(Arc::clone(&volume))
            .chain(others.into_iter().map(Arc::new))
            .collect();
        let mut histograms = vec![histogram_1d.clone()];
        let mut gradient_max = vec![histogram_2d.gradient_range[1]];
        let mut second_derivative = vec![second_derivative_range];
        for (c, channel) in volumes.iter().enumerate().skip(1) {
            histograms.push(
                voltf_core::histogram::histogram_1d(channel, VALUE_BINS, &job.progress)
                    .with_context(|| format!("channel {c}'s histogram"))?,
            );
            gradient_max.push(
                voltf_core::gradient::max_gradient_magnitude(channel, &job.progress)
                    .with_context(|| format!("channel {c}'s gradients"))?,
            );
            second_derivative.push(voltf_core::histogram::second_derivative_range(channel));
        }
        Some(ImageChannels {
            volumes,
            histograms,
            gradient_max,
            second_derivative,
        })
    };
    let scene = match &bricks {
        Some(image) => image.scene_volume(&volume),
        None => SceneVolume::InMemory(Arc::clone(&volume)),
    };
    Ok(Loaded {
        source: source.to_owned(),
        volume,
        scene,
        histogram_1d,
        histogram_2d,
        boundary,
        stand_in: bricks.is_some(),
        bricks: bricks.map(|b| b.source),
        channels,
        second_derivative_range,
        histogram_second,
    })
}

/// Every channel of `source` (one for a scalar volume), as [`voltf_core::io::load_channels`]
/// reads them.
fn load_every_channel(
    source: &str,
    progress: &voltf_core::Progress,
) -> anyhow::Result<Vec<Volume>> {
    let image = voltf_core::io::load_channels(source, &LoadOptions::default(), progress)?;
    Ok(image.into_channels())
}

/// The full-resolution histograms of an OME-Zarr image the loader opened on a stand-in (too
/// large for the GPU budget), streamed slab by slab (`None` when stopped).
fn full_resolution_histograms(
    source: &str,
    job: &JobContext,
) -> anyhow::Result<Option<(String, StreamedHistograms)>> {
    use voltf_core::io::zarr;
    let parsed = zarr::Source::parse(source).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    if parsed.level.is_some() {
        return Ok(None);
    }
    let image = zarr::open(&parsed).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let reader = image
        .level_reader(0)
        .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    job.set_stage("full-resolution histograms");
    // A slab the network fails to deliver (past its retries) pauses the pass until the user
    // resumes or stops it; what was counted is kept.
    job.progress.allow_pause();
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
