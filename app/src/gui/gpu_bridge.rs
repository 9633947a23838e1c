//! The one bridge between egui and the wgpu renderer: an [`egui_wgpu::CallbackTrait`] that
//! ray-casts a viewport's frame in `prepare` and composites it in `paint`.
//!
//! [`install`] puts [`BridgeResources`] into egui-wgpu's `CallbackResources` (eframe's
//! `cc.wgpu_render_state`, or egui_kittest's through `build_eframe`): a blit pipeline for the
//! egui target format and, per viewport id, a [`Renderer`] with what it has uploaded. Each frame
//! the viewport widget hands over a [`ViewportCallback`]: the volume, the scene's tables (by
//! serial number, so only what changed is uploaded), the render parameters and a shared
//! [`FrameReport`] the bridge fills in (errors as text, timings). Nothing here panics on a bad
//! frame: errors go to the report and the viewport shows them.
//!
//! Timing: `encode_ms` is CPU time for uploads plus recording the ray-cast pass; the bridge
//! submits that pass itself and `gpu_ms` is the time from that submission until wgpu runs the
//! queue's `on_submitted_work_done` callback — an upper bound on GPU time, since the callback
//! runs at the next device poll (the bridge polls at the start of every `prepare`).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use voltf_core::Volume;

use super::scene::SceneTables;
use crate::render::{RenderParams, Renderer, Technique};

/// What the bridge learned about a viewport's last frame, shared with the widget.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// Why the last frame could not be drawn (shown as text in the viewport).
    pub error: Option<String>,
    /// Frames encoded so far.
    pub frames: u64,
    /// CPU time of the last encode (uploads + recording), ms.
    pub encode_ms: Option<f64>,
    /// Submission to `on_submitted_work_done` of the last timed frame, ms (an upper bound).
    pub gpu_ms: Option<f64>,
    /// The technique the last frame was drawn with (a fallback may differ from the request).
    pub technique: Option<Technique>,
    /// The document generation of the pre-integrated table in the last frame, if it used one.
    pub table_generation: Option<u64>,
    /// The document generation of the LUT in the last frame.
    pub lut_generation: Option<u64>,
    /// When the last frame was submitted.
    pub submitted_at: Option<Instant>,
    /// The number (see `frames`) of the last frame the GPU reported done, and when that was
    /// noticed.
    pub gpu_done: Option<(u64, Instant)>,
    /// The last few (frame number, done) pairs, oldest first.
    pub gpu_done_log: std::collections::VecDeque<(u64, Instant)>,
    /// The volume texture's downsampling factor (> 1: the volume did not fit the device).
    pub downsample: u32,
    /// `Some(d′/d)` when the last frame rescaled a table computed for another step.
    pub table_rescale: Option<f64>,
    /// CPU time of the last pre-classification upload, ms.
    pub preclassify_ms: Option<f64>,
    /// The size of the last frame, pixels.
    pub size: [u32; 2],
}

/// How many completed frames [`FrameReport::gpu_done_log`] keeps.
const DONE_LOG_LEN: usize = 16;

/// A shared, lockable [`FrameReport`].
pub type SharedReport = Arc<Mutex<FrameReport>>;

/// Reads a shared report (a poisoned lock still holds a usable report).
pub fn read_report(report: &SharedReport) -> FrameReport {
    report
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .clone()
}

fn with_report(report: &SharedReport, f: impl FnOnce(&mut FrameReport)) {
    f(&mut report.lock().unwrap_or_else(PoisonError::into_inner));
}

/// One viewport's frame, as the widget hands it to egui.
pub struct ViewportCallback {
    /// Which viewport (each has its own renderer).
    pub viewport_id: u64,
    /// The volume on screen.
    pub volume: Arc<Volume>,
    /// The scene's tables.
    pub tables: SceneTables,
    /// The frame parameters; `size` is the frame's pixel size.
    pub params: RenderParams,
    /// The rect's top-left corner and size, physical pixels (as egui-wgpu rounds them).
    pub rect_px: [f32; 4],
    /// Filled in by `prepare`.
    pub report: SharedReport,
}

/// The uniform block of `shaders/blit.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct BlitUniforms {
    origin_px: [f32; 4],
    size_px: [f32; 4],
    background: [f32; 4],
    flags: [u32; 4],
}

/// The blit pipeline for one target format.
struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    srgb_target: bool,
}

/// What has been uploaded to one viewport's renderer.
#[derive(Default, PartialEq, Clone, Copy)]
struct Uploaded {
    lut: Option<u64>,
    table: Option<u64>,
    tf2d: Option<u64>,
    preclassified: Option<u64>,
}

/// One viewport's GPU state.
struct ViewportGpu {
    volume: Arc<Volume>,
    renderer: Renderer,
    uploaded: Uploaded,
    uniforms: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
    /// The parameters and uploads of the frame in the target, to skip identical re-renders.
    last_frame: Option<(RenderParams, Uploaded)>,
}

/// Everything the bridge keeps in egui-wgpu's `CallbackResources`.
pub struct BridgeResources {
    blit: Blit,
    viewports: HashMap<u64, ViewportGpu>,
}

/// Installs the bridge's resources into `render_state` (call once, at start-up).
pub fn install(render_state: &egui_wgpu::RenderState) {
    let blit = Blit::new(&render_state.device, render_state.target_format);
    render_state
        .renderer
        .write()
        .callback_resources
        .insert(BridgeResources {
            blit,
            viewports: HashMap::new(),
        });
}

impl Blit {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/blit.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipeline,
            layout,
            sampler,
            srgb_target: format.is_srgb(),
        }
    }
}

impl ViewportCallback {
    /// Uploads what changed and renders the frame; the error as text when it cannot.
    fn prepare_frame(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        resources: &mut BridgeResources,
    ) -> Result<(), String> {
        let start = Instant::now();
        let gpu = match resources.viewports.entry(self.viewport_id) {
            std::collections::hash_map::Entry::Occupied(e)
                if Arc::ptr_eq(&e.get().volume, &self.volume) =>
            {
                e.into_mut()
            }
            entry => {
                let renderer = Renderer::new(device, queue, &self.volume)
                    .map_err(|e| format!("{}: cannot render: {e}", self.volume.name()))?;
                let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("blit uniforms"),
                    size: size_of::<BlitUniforms>() as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let fresh = ViewportGpu {
                    volume: Arc::clone(&self.volume),
                    renderer,
                    uploaded: Uploaded::default(),
                    uniforms,
                    bind_group: None,
                    last_frame: None,
                };
                match entry {
                    std::collections::hash_map::Entry::Occupied(mut e) => {
                        e.insert(fresh);
                        e.into_mut()
                    }
                    std::collections::hash_map::Entry::Vacant(e) => e.insert(fresh),
                }
            }
        };
        let bg = self.params.background;
        let blit_uniforms = BlitUniforms {
            origin_px: [self.rect_px[0], self.rect_px[1], 0.0, 0.0],
            size_px: [self.rect_px[2], self.rect_px[3], 0.0, 0.0],
            background: [bg[0], bg[1], bg[2], 1.0],
            flags: [u32::from(resources.blit.srgb_target), 0, 0, 0],
        };
        queue.write_buffer(&gpu.uniforms, 0, bytemuck::bytes_of(&blit_uniforms));

        let mut params = self.params;
        let mut preclassify_ms = None;
        let t = &self.tables;
        if let Some(lut) = &t.lut
            && gpu.uploaded.lut != Some(lut.serial)
        {
            gpu.renderer
                .set_tf_lut(&lut.value)
                .map_err(|e| e.to_string())?;
            gpu.uploaded.lut = Some(lut.serial);
        }
        if params.technique == Technique::Pre
            && let Some(lut) = &t.lut
            && gpu.uploaded.preclassified != Some(lut.serial)
        {
            let t0 = Instant::now();
            gpu.renderer
                .set_preclassified(&self.volume, &lut.value)
                .map_err(|e| e.to_string())?;
            preclassify_ms = Some(t0.elapsed().as_secs_f64() * 1e3);
            gpu.uploaded.preclassified = Some(lut.serial);
        }
        if let Some(tf2d) = &t.tf2d
            && gpu.uploaded.tf2d != Some(tf2d.serial)
        {
            gpu.renderer
                .set_tf2d(&tf2d.value)
                .map_err(|e| e.to_string())?;
            gpu.uploaded.tf2d = Some(tf2d.serial);
        }
        let mut table_generation = None;
        if matches!(params.technique, Technique::Preintegrated | Technique::Iso) {
            // A table for another step (the new one is being computed) cannot be used: show
            // post-classification meanwhile; a stale table for this step is shown until the new
            // one arrives.
            match &t.table {
                Some(table) => {
                    if gpu.uploaded.table != Some(table.serial) {
                        gpu.renderer
                            .set_preint_table(&table.value)
                            .map_err(|e| e.to_string())?;
                        gpu.renderer
                            .set_iso_values(&t.table_iso)
                            .map_err(|e| e.to_string())?;
                        gpu.uploaded.table = Some(table.serial);
                    }
                    // A table for another step (the new one is being computed) is rescaled by
                    // the renderer meanwhile: an approximation, reported in the viewport.
                    params.allow_table_rescale = true;
                    table_generation = Some(table.generation);
                }
                None => params.technique = Technique::Post,
            }
        }

        // Only the tables the technique reads decide whether the frame changed.
        let mut used = gpu.uploaded;
        match params.technique {
            Technique::Post => (used.table, used.tf2d, used.preclassified) = (None, None, None),
            Technique::Pre => (used.lut, used.table, used.tf2d) = (None, None, None),
            Technique::Preintegrated | Technique::Iso => {
                (used.lut, used.tf2d, used.preclassified) = (None, None, None);
            }
            Technique::Tf2d => (used.lut, used.table, used.preclassified) = (None, None, None),
        }
        let frame_key = (params, used);
        let unchanged = gpu.last_frame == Some(frame_key) && gpu.bind_group.is_some();
        if !unchanged {
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("viewport frame"),
            });
            let view = gpu
                .renderer
                .encode(&mut encoder, &params)
                .map_err(|e| e.to_string())?;
            gpu.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &resources.blit.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: gpu.uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&resources.blit.sampler),
                    },
                ],
            }));
            let encode_ms = start.elapsed().as_secs_f64() * 1e3;
            queue.submit([encoder.finish()]);
            let submitted_at = Instant::now();
            let report = Arc::clone(&self.report);
            let frame = read_report(&self.report).frames + 1;
            queue.on_submitted_work_done(move || {
                let done_at = Instant::now();
                let gpu_ms = done_at.duration_since(submitted_at).as_secs_f64() * 1e3;
                with_report(&report, |r| {
                    r.gpu_ms = Some(gpu_ms);
                    r.gpu_done = Some((frame, done_at));
                    r.gpu_done_log.push_back((frame, done_at));
                    if r.gpu_done_log.len() > DONE_LOG_LEN {
                        r.gpu_done_log.pop_front();
                    }
                });
            });
            gpu.last_frame = Some(frame_key);
            let downsample = gpu.renderer.volume_texture().downsample;
            let table_rescale = gpu.renderer.last_frame().table_rescale;
            with_report(&self.report, |r| {
                r.error = None;
                r.frames += 1;
                r.encode_ms = Some(encode_ms);
                r.technique = Some(params.technique);
                r.table_generation = table_generation;
                r.lut_generation = t.lut.as_ref().map(|l| l.generation);
                r.submitted_at = Some(submitted_at);
                r.downsample = downsample;
                r.table_rescale = table_rescale;
                r.size = params.size;
                if preclassify_ms.is_some() {
                    r.preclassify_ms = preclassify_ms;
                }
            });
        }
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
        // Runs the previous frames' completion callbacks (GPU timing).
        let _ = device.poll(wgpu::PollType::Poll);
        let Some(resources) = callback_resources.get_mut::<BridgeResources>() else {
            with_report(&self.report, |r| {
                r.error = Some("the GPU viewport is not installed in this renderer".to_owned());
            });
            return Vec::new();
        };
        if let Err(error) = self.prepare_frame(device, queue, resources) {
            if let Some(gpu) = resources.viewports.get_mut(&self.viewport_id) {
                gpu.bind_group = None;
                gpu.last_frame = None;
            }
            with_report(&self.report, |r| r.error = Some(error));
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
        let Some(bind_group) = resources
            .viewports
            .get(&self.viewport_id)
            .and_then(|gpu| gpu.bind_group.as_ref())
        else {
            return;
        };
        render_pass.set_pipeline(&resources.blit.pipeline);
        render_pass.set_bind_group(0, bind_group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}
