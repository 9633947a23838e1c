//! One device, the options its uploads use and the volumes uploaded to it: every renderer made
//! through a [`GpuContext`] shares one upload per volume, so the viewport, the compare views and
//! the exports of the workbench upload a volume once.

use std::sync::{Arc, Mutex, PoisonError, Weak};

use voltf_core::Volume;

use crate::device::headless::{AdapterPreference, headless_gpu};
use crate::device::health::DeviceHealth;
use crate::error::RenderError;
use crate::renderer::Renderer;
use crate::renderer::offscreen::Image;
use crate::renderer::uploaded::Uploaded;
use crate::scene::params::{RenderParams, RendererOptions};
use crate::scene::scene_tables::SceneTables;
use crate::scene::volume::SceneVolume;
use crate::volume::gpu_volume::GpuVolume;

/// A device, its queue and the volumes uploaded to it (held weakly: an upload lives as long
/// as a renderer uses it).
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Its loss and uncaught errors.
    pub health: DeviceHealth,
    /// What later uploads use (the texture budget, bricking).
    options: Mutex<RendererOptions>,
    uploads: Mutex<Vec<(Weak<Volume>, Weak<GpuVolume>)>>,
}

impl GpuContext {
    /// A context over a host's device (egui-wgpu's, say) whose uploads use `options`; watches
    /// the device ([`DeviceHealth::watch`]), so its uncaught errors are recorded instead of
    /// panicking.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue, options: RendererOptions) -> Self {
        let health = DeviceHealth::watch(&device);
        Self::with_health(device, queue, health, options)
    }

    fn with_health(
        device: wgpu::Device,
        queue: wgpu::Queue,
        health: DeviceHealth,
        options: RendererOptions,
    ) -> Self {
        Self {
            device,
            queue,
            health,
            options: Mutex::new(options),
            uploads: Mutex::new(Vec::new()),
        }
    }

    /// A context over a headless device on the preferred adapter whose uploads use `options`.
    pub fn headless(
        preference: AdapterPreference,
        options: RendererOptions,
    ) -> Result<Self, RenderError> {
        let gpu = headless_gpu(preference)?;
        Ok(Self::with_health(
            gpu.device, gpu.queue, gpu.health, options,
        ))
    }

    /// The options later uploads use.
    pub fn options(&self) -> RendererOptions {
        *self.options.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Makes `options` those of later uploads (uploads made already keep theirs).
    pub fn set_options(&self, options: RendererOptions) {
        *self.options.lock().unwrap_or_else(PoisonError::into_inner) = options;
    }

    /// Why the device was lost, once it has been (its renderers then fail with
    /// [`RenderError::DeviceLost`]; make a new context).
    pub fn lost(&self) -> Option<String> {
        self.health.lost()
    }

    /// `scene`'s volume on this device with the context's [`options`](Self::options): the
    /// upload another renderer already uses, else a new one (a bricked image as a pool over
    /// its bricks).
    pub fn volume(&self, scene: impl Into<SceneVolume>) -> Result<Arc<GpuVolume>, RenderError> {
        let scene = scene.into();
        let volume = scene.volume();
        self.health.check()?;
        let mut uploads = self.uploads.lock().unwrap_or_else(PoisonError::into_inner);
        uploads.retain(|(v, g)| v.strong_count() > 0 && g.strong_count() > 0);
        let channels = match &scene {
            SceneVolume::Channels(drawn) => drawn.channels().len(),
            _ => 1,
        };
        // Channels are uploaded for each set drawn (another set may begin with the same one).
        let found = uploads
            .iter()
            .filter(|_| channels == 1)
            .filter(|(v, _)| std::ptr::eq(v.as_ptr(), Arc::as_ptr(volume)))
            .filter_map(|(_, g)| g.upgrade())
            .find(|g| usize::from(g.channels) == channels);
        if let Some(gpu) = found {
            return Ok(gpu);
        }
        let options = self.options();
        let gpu = Arc::new(match &scene {
            SceneVolume::Bricked(image) => GpuVolume::upload_source(
                &self.device,
                &self.queue,
                Arc::clone(&image.source),
                volume,
                image.spacing,
                &options,
            )?,
            SceneVolume::InMemory(_) => {
                GpuVolume::upload_shared(&self.device, &self.queue, volume, &options)?
            }
            SceneVolume::Channels(drawn) => {
                let channels: Vec<Arc<Volume>> = drawn
                    .channels()
                    .iter()
                    .map(|(_, v)| Arc::clone(v))
                    .collect();
                GpuVolume::upload_channels(&self.device, &self.queue, &channels, &options)?
            }
        });
        uploads.push((Arc::downgrade(volume), Arc::downgrade(&gpu)));
        Ok(gpu)
    }

    /// A renderer of `scene` on the shared upload.
    pub fn renderer(&self, scene: impl Into<SceneVolume>) -> Result<Renderer, RenderError> {
        Renderer::for_volume(&self.device, &self.queue, self.volume(scene)?)
    }

    /// A renderer of `scene` with what `params`' technique reads of `tables` uploaded, and the
    /// parameters to draw with (post-classification while a pre-integrated table is missing).
    pub fn prepared(
        &self,
        scene: impl Into<SceneVolume>,
        tables: &SceneTables,
        params: &RenderParams,
    ) -> Result<(Renderer, RenderParams), RenderError> {
        let scene = scene.into();
        let mut renderer = self.renderer(&scene)?;
        let synced =
            Uploaded::default().sync(&mut renderer, scene.volume(), tables, params.technique)?;
        let params = RenderParams {
            technique: synced.technique,
            ..*params
        };
        Ok((renderer, params))
    }

    /// Renders one frame of `scene` with `tables` and reads it back (`voltf render`, exports,
    /// compare's difference); blocks until the frame is read, so call it off the UI thread.
    pub fn render_image(
        &self,
        scene: impl Into<SceneVolume>,
        tables: &SceneTables,
        params: &RenderParams,
    ) -> Result<Image, RenderError> {
        let (mut renderer, params) = self.prepared(scene, tables, params)?;
        let image = renderer.render(&params);
        self.finish(image)
    }

    /// `result`, unless the device was lost or recorded an uncaught error meanwhile (which
    /// outranks what a read-back says).
    pub fn finish<T>(&self, result: Result<T, RenderError>) -> Result<T, RenderError> {
        self.health.take_error()?;
        result
    }
}

/// The device an off-screen render of a job uses (exports, compare, thumbnails): the window's
/// while it lives (sharing the viewports' uploads), else a headless one with `options` (a host
/// without a wgpu renderer, or one whose device was lost).
#[derive(Clone)]
pub struct JobGpu {
    /// The window's context, when the host has one.
    pub window: Option<Arc<GpuContext>>,
    /// What a headless context uploads with.
    pub options: RendererOptions,
}

impl JobGpu {
    /// The window's context while it lives, else a new headless one.
    pub fn context(self) -> Result<Arc<GpuContext>, RenderError> {
        match self.window.filter(|gpu| gpu.lost().is_none()) {
            Some(gpu) => Ok(gpu),
            None => Ok(Arc::new(GpuContext::headless(
                AdapterPreference::Hardware,
                self.options,
            )?)),
        }
    }
}
