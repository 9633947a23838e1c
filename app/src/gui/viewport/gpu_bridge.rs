//! The one bridge between egui and voltf-render: an [`egui_wgpu::CallbackTrait`] that draws a
//! viewport's frame in `prepare` ([`ViewportTarget::prepare`]) and composites it in `paint`
//! ([`ViewportTarget::paint`]), as rerun's `re_renderer_callback.rs` does.
//!
//! [`install`] puts [`BridgeResources`] into egui-wgpu's `CallbackResources` (eframe's
//! `cc.wgpu_render_state`, or egui_kittest's through `build_eframe`): the [`GpuContext`] over
//! egui's device (returned to the workbench, whose exports share its uploads), the [`Blit`] for
//! the egui target format and one [`ViewportTarget`] per viewport id. Each frame the viewport
//! widget hands over a [`ViewportCallback`]; the bridge fills in its shared
//! [`FrameReport`](super::report::FrameReport) (errors as text, timings). Nothing here panics
//! on a bad frame.
//!
//! A lost device ([`GpuContext::lost`]: a driver reset, a GPU timeout) is reported in the
//! viewport; the bridge drops its renderers and, as soon as egui hands `prepare` a device other
//! than the lost one, rebuilds its context, blit and renderers there and publishes the new
//! context through [`WindowGpu`] to the workbench's jobs. (egui-wgpu 0.37 does not recreate
//! its own device after a loss; until a host does, the viewport keeps saying so and the jobs
//! render on a fresh headless device.)

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use voltf_render::passes::blit::Blit;
use voltf_render::{
    FrameBudget, GpuContext, QueryWants, RenderParams, RendererOptions, SceneTables, SceneVolume,
    ViewportTarget,
};

use super::report::{DONE_LOG_LEN, SharedReport, Work, read_report, with_report};

/// One viewport's frame, as the widget hands it to egui.
pub struct ViewportCallback {
    /// Which viewport (each has its own renderer).
    pub viewport_id: u64,
    /// The volume on screen.
    pub scene: SceneVolume,
    /// The scene's tables.
    pub tables: SceneTables,
    /// The frame parameters; `size` is the frame's pixel size.
    pub params: RenderParams,
    /// The rect's top-left corner and size, physical pixels (as egui-wgpu rounds them).
    pub rect_px: [f32; 4],
    /// The probe and visibility queries to run on the frame (results arrive in the report on
    /// later frames).
    pub queries: QueryWants,
    /// Ask again for the bricks that failed to load (the user pressed Retry).
    pub retry_bricks: bool,
    /// How much of the frame (and of a light-volume rebuild) to record in this UI frame, the
    /// last finished frame shown meanwhile (`None`: all of it).
    pub budget: Option<FrameBudget>,
    /// Filled in by `prepare`.
    pub report: SharedReport,
}

/// The window's current [`GpuContext`], shared by the bridge (which replaces it after a
/// device loss) and the workbench's jobs.
#[derive(Clone)]
pub struct WindowGpu(Arc<Mutex<Arc<GpuContext>>>);

impl WindowGpu {
    /// The context the viewports draw with now.
    pub fn current(&self) -> Arc<GpuContext> {
        Arc::clone(&self.0.lock().unwrap_or_else(PoisonError::into_inner))
    }

    fn replace(&self, gpu: Arc<GpuContext>) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = gpu;
    }
}

/// Everything the bridge keeps in egui-wgpu's `CallbackResources`.
pub struct BridgeResources {
    gpu: Arc<GpuContext>,
    format: wgpu::TextureFormat,
    blit: Blit,
    viewports: HashMap<u64, ViewportTarget>,
    window: WindowGpu,
}

impl BridgeResources {
    /// The bridge over `device`, compositing into targets of `format`, uploading with
    /// `options`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        options: RendererOptions,
    ) -> Self {
        let gpu = Arc::new(GpuContext::new(device.clone(), queue.clone(), options));
        Self {
            window: WindowGpu(Arc::new(Mutex::new(Arc::clone(&gpu)))),
            blit: Blit::new(device, format),
            gpu,
            format,
            viewports: HashMap::new(),
        }
    }

    /// The handle through which others see the bridge's current context.
    pub fn window_gpu(&self) -> WindowGpu {
        self.window.clone()
    }

    /// How many viewports have a renderer now.
    pub fn viewport_count(&self) -> usize {
        self.viewports.len()
    }

    /// After a device loss: drops the renderers, and rebuilds everything on `device` when it
    /// is not the lost one. `Err` (the viewport's message) while no live device is at hand.
    fn recover(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), String> {
        let Some(why) = self.gpu.lost() else {
            return Ok(());
        };
        self.viewports.clear();
        if *device == self.gpu.device {
            return Err(format!(
                "the GPU device was lost ({why}); the viewport draws again once the window has \
                 a new device (your edits are kept and autosaved)"
            ));
        }
        *self = Self {
            window: self.window.clone(),
            ..Self::new(device, queue, self.format, self.gpu.options())
        };
        self.window.replace(Arc::clone(&self.gpu));
        Ok(())
    }
}

/// Installs the bridge's resources into `render_state` (call once, at start-up) and returns
/// the handle to the window's context, which uploads with `options`.
pub fn install(render_state: &egui_wgpu::RenderState, options: RendererOptions) -> WindowGpu {
    let resources = BridgeResources::new(
        &render_state.device,
        &render_state.queue,
        render_state.target_format,
        options,
    );
    let window = resources.window_gpu();
    render_state
        .renderer
        .write()
        .callback_resources
        .insert(resources);
    window
}

impl ViewportCallback {
    /// Draws the frame with `resources` on the device egui hands over (recovering from a
    /// device loss first) and reports it; what `prepare` does.
    pub fn prepare_in(
        &self,
        resources: &mut BridgeResources,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) {
        if let Err(error) = self.prepare_frame(resources, device, queue) {
            with_report(&self.report, |r| r.error = Some(error));
        }
    }

    /// Draws the frame into the viewport's target and reports it.
    fn prepare_frame(
        &self,
        resources: &mut BridgeResources,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<(), String> {
        resources.recover(device, queue)?;
        let BridgeResources {
            gpu,
            blit,
            viewports,
            ..
        } = resources;
        let target = match viewports.entry(self.viewport_id) {
            Entry::Occupied(e) if e.get().draws(&self.scene) => e.into_mut(),
            entry => {
                let fresh = ViewportTarget::new(gpu, &self.scene)
                    .map_err(|e| format!("{}: cannot render: {e}", self.scene.volume().name()))?;
                match entry {
                    Entry::Occupied(mut e) => {
                        e.insert(fresh);
                        e.into_mut()
                    }
                    Entry::Vacant(e) => e.insert(fresh),
                }
            }
        };
        if self.retry_bricks {
            target.retry_failed_bricks();
        }
        if self.budget.is_some_and(|b| b.is_idle()) {
            // A UI frame that draws nothing of the volume, to measure the UI's own cost.
            with_report(&self.report, |r| {
                r.prepares += 1;
                r.work = Work {
                    idle: true,
                    ..Work::default()
                };
            });
            return Ok(());
        }
        let prepared = target
            .prepare(
                gpu,
                blit,
                &self.tables,
                &self.params,
                self.rect_px,
                self.budget,
            )
            .map_err(|e| e.to_string())?;
        with_report(&self.report, |r| {
            r.prepares += 1;
            r.work = Work {
                rows: prepared.map_or(0, |f| f.drawn_rows),
                width: self.params.size[0],
                light_passes: prepared.map_or(0, |f| f.light_passes),
                idle: false,
            };
            if prepared.is_none() {
                r.refining = None;
                r.lighting = None;
            } else {
                r.path_samples = prepared.and_then(|f| f.path_samples);
            }
        });
        let brick_failure = target.brick_failure();
        with_report(&self.report, |r| r.brick_failure = brick_failure);
        let news = target
            .run_queries(&self.queries)
            .map_err(|e| format!("query: {e}"))?;
        with_report(&self.report, |r| {
            r.queries_pending = news.pending;
            if news.probe.is_some() {
                r.probe = news.probe;
            }
            if news.visibility.is_some() {
                r.visibility = news.visibility;
            }
        });
        let Some(frame) = prepared.filter(|f| f.drawn_rows > 0) else {
            if let Some(frame) = prepared {
                with_report(&self.report, |r| {
                    r.error = None;
                    r.refining = frame.refining;
                    r.lighting = frame.lighting;
                    // A path-traced view polling its pool draws nothing but sees bricks.
                    if frame.bricks.is_some() {
                        r.bricks = frame.bricks;
                    }
                });
            }
            return Ok(());
        };
        let submitted_at = Instant::now();
        let report = Arc::clone(&self.report);
        let number = read_report(&self.report).frames + 1;
        let mut shares = None;
        with_report(&self.report, |r| {
            let (since, n) = r.shares_since.unwrap_or((submitted_at, 0));
            if frame.refining.is_some() {
                r.shares_since = Some((since, n + 1));
            } else {
                r.shares_since = None;
                shares = Some((since, n + 1));
            }
        });
        gpu.queue.on_submitted_work_done(move || {
            let done_at = Instant::now();
            with_report(&report, |r| {
                if let Some((since, n)) = shares {
                    r.shared_frame = Some((done_at.duration_since(since).as_secs_f64() * 1e3, n));
                }
                r.gpu_ms = Some(done_at.duration_since(submitted_at).as_secs_f64() * 1e3);
                r.gpu_done = Some((number, done_at));
                r.gpu_done_log.push_back((number, done_at));
                if r.gpu_done_log.len() > DONE_LOG_LEN {
                    r.gpu_done_log.pop_front();
                }
            });
        });
        with_report(&self.report, |r| {
            r.error = None;
            r.refining = frame.refining;
            r.lighting = frame.lighting;
            if frame.refining.is_none() {
                r.frames += 1;
                r.shown_size = frame.size;
            }
            r.encode_ms = Some(frame.encode_ms);
            r.technique = Some(frame.technique);
            r.table_generation = frame.table_generation;
            r.lut_generation = frame.lut_generation;
            r.submitted_at = Some(submitted_at);
            r.downsample = frame.downsample;
            r.bricks = frame.bricks;
            r.table_rescale = frame.table_rescale;
            r.empty_bricks = frame.empty_bricks;
            r.size = frame.size;
            if frame.preclassify_ms.is_some() {
                r.preclassify_ms = frame.preclassify_ms;
            }
        });
        Ok(())
    }
}

impl egui_wgpu::CallbackTrait for ViewportCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        // Runs the previous frames' completion callbacks (GPU timing) and device-lost callback.
        let _ = device.poll(wgpu::PollType::Poll);
        match callback_resources.get_mut::<BridgeResources>() {
            Some(resources) => self.prepare_in(resources, device, queue),
            None => with_report(&self.report, |r| {
                r.error = Some("the GPU viewport is not installed in this renderer".to_owned());
            }),
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(resources) = callback_resources.get::<BridgeResources>() else {
            return;
        };
        if let Some(target) = resources.viewports.get(&self.viewport_id) {
            target.paint(&resources.blit, render_pass);
        }
    }
}
