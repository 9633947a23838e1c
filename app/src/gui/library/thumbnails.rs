//! Thumbnails of presets rendered headless on the current volume: one background thread per
//! batch renders them one by one with one renderer (the pipelines compile once), sending each
//! as it is done, so the library fills in progressively; cancelling stops it between two. On a
//! multi-channel image a preset with `channels` draws the channels it shows (their own
//! upload), as the viewport does.

use std::sync::{Arc, mpsc};

use anyhow::Context as _;
use voltf_core::preint::preintegrate_tf;
use voltf_core::preset::Preset;
use voltf_core::{Progress, Volume};
use voltf_render::{
    ChannelTables, DrawnChannels, GpuContext, Image, JobGpu, OrbitCamera, Recipe, RenderParams,
    SceneTables, SceneVolume, Uploaded, View, channel_recipes,
};

/// A thumbnail's side, pixels.
pub const THUMBNAIL_PX: u32 = 112;

/// What one batch renders.
pub struct Batch {
    /// The presets, each with the key its result is sent under.
    pub presets: Vec<(String, Preset)>,
    /// What they draw (the volume, or a large image's bricks).
    pub scene: SceneVolume,
    /// The extents of the 2D TF's axes (the 2D histograms').
    pub ranges: voltf_render::FieldRanges,
    /// The camera.
    pub camera: OrbitCamera,
    /// A multi-channel image's channels (empty for one): a preset with `channels` draws the
    /// ones it shows, as the viewport does.
    pub channels: Vec<Arc<Volume>>,
}

/// A running batch: its results arrive on [`Thumbnails::poll`].
pub struct Thumbnails {
    progress: Progress,
    receiver: mpsc::Receiver<(String, anyhow::Result<Image>)>,
}

impl Thumbnails {
    /// Starts rendering `batch` on `gpu`; `ctx` is repainted after each thumbnail.
    pub fn spawn(batch: Batch, gpu: JobGpu, ctx: &egui::Context) -> anyhow::Result<Self> {
        let progress = Progress::new();
        let (sender, receiver) = mpsc::channel();
        let ctx = ctx.clone();
        let cancel = progress.clone();
        std::thread::Builder::new()
            .name("voltf-thumbnails".to_owned())
            .spawn(move || render_batch(&batch, gpu, &cancel, &sender, &ctx))?;
        Ok(Self { progress, receiver })
    }

    /// The thumbnails finished since the last call; `None` once the batch is over.
    pub fn poll(&self) -> Option<Vec<(String, anyhow::Result<Image>)>> {
        let mut done = Vec::new();
        loop {
            match self.receiver.try_recv() {
                Ok(item) => done.push(item),
                Err(mpsc::TryRecvError::Empty) => return Some(done),
                Err(mpsc::TryRecvError::Disconnected) => {
                    return (!done.is_empty()).then_some(done);
                }
            }
        }
    }

    /// Stops the batch after the thumbnail in progress.
    pub fn cancel(&self) {
        self.progress.cancel();
    }
}

impl Drop for Thumbnails {
    fn drop(&mut self) {
        self.progress.cancel();
    }
}

fn render_batch(
    batch: &Batch,
    gpu: JobGpu,
    progress: &Progress,
    sender: &mpsc::Sender<(String, anyhow::Result<Image>)>,
    ctx: &egui::Context,
) {
    let gpu = match gpu.context() {
        Ok(gpu) => gpu,
        Err(e) => {
            for (key, _) in &batch.presets {
                let _ = sender.send((key.clone(), Err(anyhow::anyhow!("{e:#}"))));
            }
            return;
        }
    };
    let mut renderer = match gpu.renderer(&batch.scene) {
        Ok(r) => r,
        Err(e) => {
            for (key, _) in &batch.presets {
                let _ = sender.send((key.clone(), Err(anyhow::anyhow!("{e}"))));
            }
            return;
        }
    };
    let mut uploaded = Uploaded::default();
    for (serial, (key, preset)) in (1_u64..).zip(&batch.presets) {
        if progress.is_cancelled() {
            return;
        }
        let image = render_one(
            &gpu,
            &mut renderer,
            &mut uploaded,
            batch,
            preset,
            serial,
            progress,
        );
        // The receiver is gone when the library dropped the batch: stop then.
        if sender.send((key.clone(), image)).is_err() {
            return;
        }
        ctx.request_repaint();
    }
}

fn render_one(
    gpu: &GpuContext,
    renderer: &mut voltf_render::Renderer,
    uploaded: &mut Uploaded,
    batch: &Batch,
    preset: &Preset,
    serial: u64,
    progress: &Progress,
) -> anyhow::Result<Image> {
    if !preset.channels.is_empty() && batch.channels.len() > 1 {
        return render_channels(gpu, batch, preset, serial, progress);
    }
    let volume = batch.scene.volume();
    let recipe = Recipe::new(volume, preset, preset.render.technique);
    let table = recipe
        .table
        .as_ref()
        .map(|spec| {
            preintegrate_tf(&spec.tf, &spec.iso, &spec.params, progress)
                .with_context(|| format!("{}: cannot pre-integrate", preset.name))
        })
        .transpose()?;
    let tables = SceneTables::of_recipe(&recipe, &batch.ranges, table, serial)
        .with_recipe_environment(&recipe, serial)?;
    let synced = uploaded.sync(renderer, volume, &tables, recipe.technique())?;
    let params = RenderParams {
        technique: synced.technique,
        ..recipe.params(&View {
            camera: batch.camera,
            size: [THUMBNAIL_PX, THUMBNAIL_PX],
        })
    };
    Ok(renderer.render(&params)?)
}

/// A preset with `channels` on a multi-channel image: the channels it shows drawn together
/// (their own upload), or the one it shows alone as a scalar volume with its TF.
fn render_channels(
    gpu: &GpuContext,
    batch: &Batch,
    preset: &Preset,
    serial: u64,
    progress: &Progress,
) -> anyhow::Result<Image> {
    let drawn = DrawnChannels::of_shared(&batch.channels, preset)
        .map_err(|e| anyhow::anyhow!("{}: {e}", preset.name))?;
    let (scene, preset, ranges) = match drawn.channels() {
        [(c, volume)] => (
            SceneVolume::InMemory(Arc::clone(volume)),
            preset
                .channel_preset(*c)
                .with_context(|| format!("{}: channel {c} is not listed", preset.name))?,
            batch.ranges.of_channel(*c),
        ),
        _ => (
            SceneVolume::Channels(drawn.clone()),
            preset.clone(),
            batch.ranges.clone(),
        ),
    };
    let technique = preset.render.technique;
    let recipe = Recipe::new(scene.volume(), &preset, technique);
    let table = match (&scene, &recipe.table) {
        (SceneVolume::InMemory(_), Some(spec)) => Some(
            preintegrate_tf(&spec.tf, &spec.iso, &spec.params, progress)
                .with_context(|| format!("{}: cannot pre-integrate", preset.name))?,
        ),
        _ => None,
    };
    let mut tables = SceneTables::of_recipe(&recipe, &ranges, table, serial)
        .with_recipe_environment(&recipe, serial)?;
    if let SceneVolume::Channels(drawn) = &scene {
        let recipes = channel_recipes(&preset, drawn, technique, &ranges);
        let (channel_tables, failed) = ChannelTables::build(recipes, technique, progress);
        if let Some(e) = failed {
            anyhow::bail!("{}: {e}", preset.name);
        }
        tables = tables.with_channels(channel_tables, serial);
    }
    let params = recipe.params(&View {
        camera: batch.camera,
        size: [THUMBNAIL_PX, THUMBNAIL_PX],
    });
    let (mut renderer, params) = gpu.prepared(&scene, &tables, &params)?;
    Ok(renderer.render(&params)?)
}
