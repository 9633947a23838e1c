//! A frame inside a host's window: one viewport's renderer, the tables it has uploaded, and the
//! blit that composites its offscreen frame into the host's render pass. The host (the egui
//! bridge) calls [`ViewportTarget::prepare`] before its pass and [`ViewportTarget::paint`]
//! inside it.

use std::time::Instant;

mod path_traced;

use crate::passes::blit::{Blit, BlitBinding};
use voltf_core::preset::Technique;

use crate::error::RenderError;
use crate::gpu_context::GpuContext;
use crate::passes::query::{ProbeHit, VisibilityHistogram};
use crate::renderer::uploaded::Uploaded;
use crate::renderer::{QueryRequest, QueryResult, Renderer};
use crate::scene::params::RenderParams;
use crate::scene::scene_tables::SceneTables;
use crate::scene::volume::SceneVolume;

/// What a prepared frame was, for the host to report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreparedFrame {
    /// CPU time for uploads plus recording, ms.
    pub encode_ms: f64,
    /// The technique drawn (post-classification while a table is missing).
    pub technique: Technique,
    /// The document generation of the table drawn, if any.
    pub table_generation: Option<u64>,
    /// The document generation of the LUT.
    pub lut_generation: Option<u64>,
    /// The volume texture's downsampling factor.
    pub downsample: u32,
    /// `Some(d′/d)` when a table computed for another step was rescaled.
    pub table_rescale: Option<f64>,
    /// CPU time of a pre-classification done for this frame, ms.
    pub preclassify_ms: Option<f64>,
    /// With empty-space skipping, the fraction of bricks left empty.
    pub empty_bricks: Option<f64>,
    /// The frame's size, pixels.
    pub size: [u32; 2],
    /// A bricked volume's residency at the frame (`None`: one texture). While it has not
    /// converged the host keeps asking for frames: each uploads the bricks loaded meanwhile.
    pub bricks: Option<crate::volume::brick_pool::BrickStatus>,
    /// The rows this call drew: the frame's, one band's, or none (while the light volume
    /// it needs is rebuilt).
    pub drawn_rows: u32,
    /// The light passes this call recorded ([`FrameBudget::light_passes`]).
    pub light_passes: u32,
    /// `Some(fraction of rows drawn)` while a frame drawn in bands is unfinished (the last
    /// finished frame stays shown; the host asks for another UI frame); `None` when the
    /// call finished a frame.
    pub refining: Option<f64>,
    /// `Some(fraction of passes recorded)` while a rebuild of the light or occlusion volume
    /// is under way (the host asks for another UI frame).
    pub lighting: Option<f64>,
    /// A path-traced frame: the paths per pixel shown and wanted.
    pub path_samples: Option<[u32; 2]>,
}

/// How much GPU work one [`ViewportTarget::prepare`] may record, so that no UI frame waits
/// long for the volume: a frame then takes several calls, the last finished frame shown
/// meanwhile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameBudget {
    /// Rows of the frame per call.
    pub rows: u32,
    /// Passes of a light or occlusion volume rebuild per call (a sweep slice, four layers of
    /// the occlusion grid).
    pub light_passes: u32,
    /// Finish a frame of the same size already started in bands before one of newer
    /// parameters (while things move: each frame then shows a recent state, rather than none
    /// finishing).
    pub keep_started: bool,
}

impl FrameBudget {
    /// Nothing this call: the frame in the target stays, a frame in progress waits.
    pub const IDLE: Self = Self {
        rows: 0,
        light_passes: 0,
        keep_started: true,
    };

    /// Whether this budget draws nothing ([`FrameBudget::IDLE`]).
    pub fn is_idle(&self) -> bool {
        self.rows == 0 && self.light_passes == 0
    }
}

/// One viewport's GPU state.
pub struct ViewportTarget {
    scene: SceneVolume,
    renderer: Renderer,
    uploaded: Uploaded,
    binding: BlitBinding,
    /// The parameters and uploads of the frame in the target, to skip identical re-renders.
    last_frame: Option<(RenderParams, Uploaded)>,
    /// The frame being drawn in bands and the first row not drawn yet.
    refining: Option<((RenderParams, Uploaded), u32)>,
    /// The frame in the target was drawn with light grids older than its parameters (while
    /// they were rebuilt): drawn again once they are in.
    stale_light: bool,
    /// The frame and request of the last visibility and probe queries started.
    visibility_for: Option<(RenderParams, Uploaded, [f64; 2])>,
    probe_for: Option<(RenderParams, Uploaded, [f64; 2])>,
    /// Tags of the queries started: the probe's fraction of the frame by tag.
    probe_tags: Vec<(u64, [f64; 2])>,
    next_tag: u64,
    /// The path-traced view's progress.
    path: Option<path_traced::PathProgress>,
}

/// The queries a host wants on the frame in the target ([`ViewportTarget::run_queries`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QueryWants {
    /// The probe at this point of the frame, as fractions of its width and height from the
    /// top-left corner.
    pub probe_at: Option<[f64; 2]>,
    /// The visibility histogram over this value range (data units).
    pub visibility_range: Option<[f64; 2]>,
}

/// Queries that finished since the last call.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QueryNews {
    /// A probe: the point it was asked at (see [`QueryWants::probe_at`]) and its finding.
    pub probe: Option<([f64; 2], Option<ProbeHit>)>,
    /// A visibility histogram.
    pub visibility: Option<VisibilityHistogram>,
    /// Whether a query is still in flight (poll again on a later frame).
    pub pending: bool,
}

impl ViewportTarget {
    /// A target drawing `scene` (its upload shared with the context's other renderers).
    pub fn new(gpu: &GpuContext, scene: &SceneVolume) -> Result<Self, RenderError> {
        Ok(Self {
            scene: scene.clone(),
            renderer: gpu.renderer(scene)?,
            uploaded: Uploaded::default(),
            binding: BlitBinding::new(&gpu.device),
            last_frame: None,
            refining: None,
            stale_light: false,
            visibility_for: None,
            probe_for: None,
            probe_tags: Vec::new(),
            next_tag: 0,
            path: None,
        })
    }

    /// Why the last brick that failed to load failed, while any stays failed (a bricked
    /// volume's frames show coarser bricks in its place).
    pub fn brick_failure(&self) -> Option<String> {
        self.renderer.gpu_volume().pool.as_ref()?.failure()
    }

    /// Asks again for the bricks that failed to load, from the next frame on.
    pub fn retry_failed_bricks(&mut self) {
        if let Some(pool) = &self.renderer.gpu_volume().pool {
            pool.retry_failed();
            self.last_frame = None;
        }
    }

    /// Whether this target draws `scene`'s volume (or the same channels of it).
    pub fn draws(&self, scene: &SceneVolume) -> bool {
        self.scene.same_as(scene)
    }

    /// Uploads what changed and, unless the frame would be identical to the one in the target,
    /// records and submits it — whole, or with a `budget` a share of it: first the light and
    /// occlusion passes it needs rebuilt, then bands of rows, the frame in the target shown
    /// until the last band is in (a new frame starts over; while the parameters allow the
    /// lighting to lag, frames are drawn with the last complete grids during a rebuild, and
    /// again once it is in). `rect_px` is the rect in the host's framebuffer (x, y, width,
    /// height). A table computed for another step is rescaled meanwhile (reported). Returns
    /// `None` when nothing was left to do.
    pub fn prepare(
        &mut self,
        gpu: &GpuContext,
        blit: &Blit,
        tables: &SceneTables,
        params: &RenderParams,
        rect_px: [f32; 4],
        budget: Option<FrameBudget>,
    ) -> Result<Option<PreparedFrame>, RenderError> {
        let start = Instant::now();
        gpu.health.check()?;
        let result = (|| {
            let (device, queue) = (&gpu.device, &gpu.queue);
            self.binding
                .write_uniforms(queue, &blit.uniforms(rect_px, params.background));
            let synced = self.uploaded.sync(
                &mut self.renderer,
                self.scene.volume(),
                tables,
                params.technique,
            )?;
            let params = RenderParams {
                technique: synced.technique,
                allow_table_rescale: synced.table_generation.is_some(),
                ..*params
            };
            let key = (params, synced.used);
            let settled = self
                .renderer
                .last_frame()
                .bricks
                .is_none_or(|b| b.settled());
            let drawn = self.last_frame == Some(key) && self.binding.has_frame() && settled;
            // A frame drawn again in bands once its light grids are in is drawn to the end.
            let redrawing = self.refining.is_some_and(|(k, _)| k == key);
            let mut frame = PreparedFrame {
                encode_ms: 0.0,
                technique: params.technique,
                table_generation: synced.table_generation,
                lut_generation: tables.lut.as_ref().map(|l| l.generation),
                downsample: self.renderer.volume_texture().downsample,
                table_rescale: None,
                preclassify_ms: synced.preclassify_ms,
                empty_bricks: None,
                size: params.size,
                bricks: None,
                drawn_rows: 0,
                light_passes: 0,
                refining: None,
                lighting: None,
                path_samples: None,
            };
            if let Some(trace) = params.path_trace {
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("viewport path trace"),
                });
                let rows = budget.map_or(params.size[1], |b| b.rows);
                let Some(band) = path_traced::next_band(
                    &mut self.path,
                    &mut self.renderer,
                    &mut encoder,
                    &key,
                    &trace,
                    rows,
                )?
                else {
                    return Ok(None);
                };
                frame.encode_ms = start.elapsed().as_secs_f64() * 1e3;
                queue.submit([encoder.finish()]);
                gpu.health.take_error()?;
                if band.ended_pass {
                    if let Some(view) = self.renderer.frame_view() {
                        self.binding.bind_frame(device, blit, view);
                    }
                    self.last_frame = Some(key);
                }
                let progress = self.path.expect("next_band keeps its progress");
                frame.drawn_rows = band.rows;
                frame.bricks = self.renderer.path_bricks();
                frame.path_samples = Some([progress.passes, trace.samples]);
                frame.refining = (progress.passes < trace.samples).then(|| {
                    (f64::from(progress.passes)
                        + f64::from(progress.next_row) / f64::from(params.size[1]))
                        / f64::from(trace.samples)
                });
                return Ok(Some(frame));
            }
            self.path = None;
            if drawn && !self.stale_light && !redrawing {
                return Ok(None);
            }
            let height = params.size[1];
            let mut draw_with_built_lighting = false;
            if let Some(budget) = budget {
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("viewport lighting"),
                });
                if let Some(light) =
                    self.renderer
                        .encode_lighting(&mut encoder, &params, budget.light_passes)?
                {
                    if light.passes > 0 {
                        queue.submit([encoder.finish()]);
                        gpu.health.take_error()?;
                    }
                    frame.light_passes = light.passes;
                    frame.lighting = light.pending;
                    draw_with_built_lighting = true;
                    let can_draw =
                        light.ready && (light.pending.is_none() || params.lighting_may_lag);
                    if !can_draw || (drawn && light.pending.is_some()) {
                        frame.refining = Some(0.0);
                        frame.encode_ms = start.elapsed().as_secs_f64() * 1e3;
                        return Ok(Some(frame));
                    }
                    self.stale_light = light.pending.is_some();
                }
            }
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("viewport frame"),
            });
            let keep_started = budget.is_some_and(|b| b.keep_started);
            let started = self
                .refining
                .filter(|(k, _)| *k == key || keep_started && k.0.size == params.size);
            let (drawn_rows, refining, drawn_key) = if let Some(rows) = budget.map(|b| b.rows) {
                let ((draw_params, used), first) = started.unwrap_or((key, 0));
                let draw_height = draw_params.size[1];
                let end = first.saturating_add(rows.max(1)).min(draw_height);
                let finished = self.renderer.encode_rows(
                    &mut encoder,
                    &draw_params,
                    [first, end],
                    draw_with_built_lighting,
                )?;
                if let Some(view) = finished {
                    self.binding.bind_frame(device, blit, view);
                    self.refining = None;
                    // A newer frame is still to come when this one was started earlier.
                    let newer = (draw_params, used) != key;
                    (end - first, newer.then_some(0.0), (draw_params, used))
                } else {
                    self.refining = Some(((draw_params, used), end));
                    let done = f64::from(end) / f64::from(draw_height);
                    (end - first, Some(done), (draw_params, used))
                }
            } else {
                let view = self.renderer.encode(&mut encoder, &params)?;
                self.binding.bind_frame(device, blit, view);
                self.refining = None;
                (height, None, key)
            };
            frame.encode_ms = start.elapsed().as_secs_f64() * 1e3;
            queue.submit([encoder.finish()]);
            gpu.health.take_error()?;
            if self.refining.is_none() {
                self.last_frame = Some(drawn_key);
            }
            let info = self.renderer.last_frame();
            frame.table_rescale = info.table_rescale;
            frame.empty_bricks = info.empty_bricks;
            frame.bricks = info.bricks;
            frame.drawn_rows = drawn_rows;
            frame.refining = refining;
            Ok(Some(frame))
        })();
        if result.is_err() {
            self.binding.clear();
            self.last_frame = None;
            self.refining = None;
            self.stale_light = false;
        }
        result
    }

    /// Picks up the queries finished by now (never waits: the host polls the device each
    /// frame) and starts those `wants` asks for on the frame in the target, unless the same
    /// was asked on the same frame already; one whose kind is in flight, or whose pipeline is
    /// still compiling (on a worker thread), is started on a later call. Call after
    /// [`ViewportTarget::prepare`].
    pub fn run_queries(&mut self, wants: &QueryWants) -> Result<QueryNews, RenderError> {
        let mut news = QueryNews::default();
        for (tag, result) in self.renderer.poll_queries() {
            match result? {
                QueryResult::Visibility(v) => news.visibility = Some(v),
                QueryResult::Probe(hit) => {
                    if let Some(&(_, at)) = self.probe_tags.iter().find(|(t, _)| *t == tag) {
                        news.probe = Some((at, hit));
                    }
                    self.probe_tags.retain(|(t, _)| *t > tag);
                }
            }
        }
        // A wanted query not started yet (one of its kind in flight, or its pipeline
        // compiling): the host keeps polling.
        let mut deferred = false;
        if let Some((params, used)) = self.last_frame {
            if let Some(range) = wants.visibility_range {
                let key = Some((params, used, range));
                let request = QueryRequest::Visibility { range };
                if self.visibility_for != key {
                    if self.renderer.start_query(&params, request, self.next_tag)? {
                        self.visibility_for = key;
                        self.next_tag += 1;
                    } else {
                        deferred = true;
                    }
                }
            }
            if let Some(at) = wants.probe_at {
                let key = Some((params, used, at));
                let pixel = [
                    at[0] * f64::from(params.size[0]),
                    at[1] * f64::from(params.size[1]),
                ];
                let request = QueryRequest::Probe { pixel };
                if self.probe_for != key {
                    if self.renderer.start_query(&params, request, self.next_tag)? {
                        self.probe_for = key;
                        self.probe_tags.push((self.next_tag, at));
                        self.next_tag += 1;
                    } else {
                        deferred = true;
                    }
                }
            }
        }
        news.pending = deferred
            || [
                QueryRequest::Visibility { range: [0.0, 1.0] },
                QueryRequest::Probe { pixel: [0.0; 2] },
            ]
            .into_iter()
            .any(|r| self.renderer.query_in_flight(r));
        Ok(news)
    }

    /// Composites the last frame into the host's pass (nothing before the first frame).
    pub fn paint(&self, blit: &Blit, render_pass: &mut wgpu::RenderPass<'_>) {
        blit.draw(render_pass, &self.binding);
    }
}
