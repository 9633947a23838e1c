//! One device and the volumes uploaded to it: every renderer made through a [`GpuContext`]
//! shares one upload per volume, so the viewport, the compare views and the exports of the
//! workbench upload a volume once.

use std::sync::{Arc, Mutex, PoisonError, Weak};

use voltf_core::Volume;
use voltf_core::bricks::pyramid::BrickSource;

use crate::device::{AdapterPreference, headless_gpu};
use crate::device_health::DeviceHealth;
use crate::error::RenderError;
use crate::gpu_volume::GpuVolume;
use crate::offscreen::Image;
use crate::params::{RenderParams, RendererOptions};
use crate::renderer::Renderer;
use crate::scene_tables::{SceneTables, Uploaded};

/// The options [`GpuContext::volume`] uploads with: the session's texture budget and bricking
/// (`voltf --max-texture-mib`), one setting for every context of the process, so a context
/// rebuilt after a device loss keeps it.
static SESSION_OPTIONS: Mutex<Option<RendererOptions>> = Mutex::new(None);

/// Sets the options later uploads of [`GpuContext::volume`] use (uploads made already keep
/// theirs).
pub fn set_session_options(options: RendererOptions) {
    *SESSION_OPTIONS
        .lock()
        .unwrap_or_else(PoisonError::into_inner) = Some(options);
}

/// Whether [`set_session_options`] has been called (by the command line, say).
pub fn has_session_options() -> bool {
    SESSION_OPTIONS
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .is_some()
}

/// The options [`GpuContext::volume`] uploads with ([`RendererOptions::default`] unless
/// [`set_session_options`] said otherwise).
pub fn session_options() -> RendererOptions {
    SESSION_OPTIONS
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .unwrap_or_default()
}

/// A volume's bricks from elsewhere: [`GpuContext::volume`] uploads a volume registered here
/// as a pool over `source` (full resolution, `spacing` apart) instead of its own voxels, which
/// then only stand in (a coarse level of a large image).
struct RegisteredBricks {
    volume: Weak<Volume>,
    source: Arc<dyn BrickSource>,
    spacing: [f64; 3],
}

/// The registered stand-ins, held weakly.
static REGISTERED_BRICKS: Mutex<Vec<RegisteredBricks>> = Mutex::new(Vec::new());

/// Makes every later [`GpuContext::volume`] of `volume` a brick pool over `source`, whose
/// level 0 has voxels `spacing` apart (see [`GpuVolume::upload_source`]).
pub fn register_bricks(volume: &Arc<Volume>, source: Arc<dyn BrickSource>, spacing: [f64; 3]) {
    let mut registered = REGISTERED_BRICKS
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    registered.retain(|r| r.volume.strong_count() > 0);
    registered.push(RegisteredBricks {
        volume: Arc::downgrade(volume),
        source,
        spacing,
    });
}

/// The bricks registered for `volume`.
fn registered_bricks(volume: &Arc<Volume>) -> Option<(Arc<dyn BrickSource>, [f64; 3])> {
    REGISTERED_BRICKS
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .iter()
        .find(|r| std::ptr::eq(r.volume.as_ptr(), Arc::as_ptr(volume)))
        .map(|r| (Arc::clone(&r.source), r.spacing))
}

/// A device, its queue and the volumes uploaded to it (held weakly: an upload lives as long
/// as a renderer uses it).
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Its loss and uncaught errors.
    pub health: DeviceHealth,
    uploads: Mutex<Vec<(Weak<Volume>, Weak<GpuVolume>)>>,
}

impl GpuContext {
    /// A context over a host's device (egui-wgpu's, say); watches the device
    /// ([`DeviceHealth::watch`]), so its uncaught errors are recorded instead of panicking.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue) -> Self {
        let health = DeviceHealth::watch(&device);
        Self::with_health(device, queue, health)
    }

    fn with_health(device: wgpu::Device, queue: wgpu::Queue, health: DeviceHealth) -> Self {
        Self {
            device,
            queue,
            health,
            uploads: Mutex::new(Vec::new()),
        }
    }

    /// A context over a headless device on the preferred adapter.
    pub fn headless(preference: AdapterPreference) -> Result<Self, RenderError> {
        let gpu = headless_gpu(preference)?;
        Ok(Self::with_health(gpu.device, gpu.queue, gpu.health))
    }

    /// Why the device was lost, once it has been (its renderers then fail with
    /// [`RenderError::DeviceLost`]; make a new context).
    pub fn lost(&self) -> Option<String> {
        self.health.lost()
    }

    /// `volume` on this device with the [`session_options`]: the upload another renderer
    /// already uses, else a new one.
    pub fn volume(&self, volume: &Arc<Volume>) -> Result<Arc<GpuVolume>, RenderError> {
        self.health.check()?;
        let mut uploads = self.uploads.lock().unwrap_or_else(PoisonError::into_inner);
        uploads.retain(|(v, g)| v.strong_count() > 0 && g.strong_count() > 0);
        let found = uploads
            .iter()
            .find(|(v, _)| std::ptr::eq(v.as_ptr(), Arc::as_ptr(volume)))
            .and_then(|(_, g)| g.upgrade());
        if let Some(gpu) = found {
            return Ok(gpu);
        }
        let gpu = Arc::new(match registered_bricks(volume) {
            Some((source, spacing)) => GpuVolume::upload_source(
                &self.device,
                &self.queue,
                source,
                volume,
                spacing,
                &session_options(),
            )?,
            None => {
                GpuVolume::upload_shared(&self.device, &self.queue, volume, &session_options())?
            }
        });
        uploads.push((Arc::downgrade(volume), Arc::downgrade(&gpu)));
        Ok(gpu)
    }

    /// A renderer of `volume` on the shared upload.
    pub fn renderer(&self, volume: &Arc<Volume>) -> Result<Renderer, RenderError> {
        Renderer::for_volume(&self.device, &self.queue, self.volume(volume)?)
    }

    /// Renders one frame of `volume` with `tables` and reads it back (exports, compare's
    /// difference); blocks until the frame is read, so call it off the UI thread.
    pub fn render_image(
        &self,
        volume: &Arc<Volume>,
        tables: &SceneTables,
        params: &RenderParams,
    ) -> Result<Image, RenderError> {
        let mut renderer = self.renderer(volume)?;
        let synced = Uploaded::default().sync(&mut renderer, volume, tables, params.technique)?;
        let image = renderer.render(&RenderParams {
            technique: synced.technique,
            ..*params
        });
        // A loss or an uncaught error during the frame outranks what the read-back says.
        self.health.take_error()?;
        image
    }
}
