//! The renderer's query passes (see [`crate::passes::query`]): their buffers and targets, the pass's
//! uniforms (the probe's one-pixel frustum), and the read-back, blocking or polled.

use std::sync::{Arc, Mutex, PoisonError};

use bytemuck::Zeroable;

use super::Renderer;
use crate::error::{RenderError, captured};
use crate::passes::query::{
    ProbeFrame, ProbeHit, QueryKind, QueryRecord, VISIBILITY_MAX_SAMPLES, VisibilityHistogram,
    decode_probe, decode_visibility, initial_record, visibility_size,
};
use crate::passes::raycast::RaycastUniforms;
use crate::scene::params::RenderParams;
use crate::target::offscreen::OffscreenTarget;
use crate::volume::texture::VolumeTexture;

/// A query to run on the current tables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QueryRequest {
    /// The visibility histogram of the frame, over `range` (data units, the 1D histogram's
    /// outer edges), at [`visibility_size`] of the frame's size.
    Visibility {
        /// The bins' outer edges, data units.
        range: [f64; 2],
    },
    /// The probe of the ray through `pixel` (frame pixels from the top-left corner, a pixel's
    /// centre at +0.5), without jitter.
    Probe {
        /// The position in the frame, pixels.
        pixel: [f64; 2],
    },
}

impl QueryRequest {
    fn kind(self) -> QueryKind {
        match self {
            Self::Visibility { .. } => QueryKind::Visibility,
            Self::Probe { .. } => QueryKind::Probe,
        }
    }
}

/// A finished query.
#[derive(Clone, Debug, PartialEq)]
pub enum QueryResult {
    /// The visibility histogram.
    Visibility(VisibilityHistogram),
    /// The probe's finding (`None`: the ray met nothing, or an intensity projection).
    Probe(Option<ProbeHit>),
}

/// How a query pass differs from a frame.
pub(super) struct QueryPass {
    /// Which query.
    pub kind: QueryKind,
    /// The pass's target size, pixels.
    pub target_size: [u32; 2],
    /// The request.
    request: QueryRequest,
    /// The frame's size, pixels (the probe's pixel is in it).
    frame_size: [u32; 2],
}

impl QueryPass {
    /// The uniforms of the pass from the frame's: the probe's pass is one pixel whose ray is
    /// the frame's ray through the probed pixel (the clip space shifted by its NDC), unjittered.
    pub fn adjust(&self, uniforms: &mut RaycastUniforms) {
        let QueryRequest::Probe { pixel } = self.request else {
            return;
        };
        let [w, h] = self.frame_size.map(f64::from);
        let ndc = glam::Vec3::new(
            (pixel[0] / w * 2.0 - 1.0) as f32,
            (1.0 - pixel[1] / h * 2.0) as f32,
            0.0,
        );
        let full = glam::Mat4::from_cols_array_2d(&uniforms.world_from_clip);
        uniforms.world_from_clip = (full * glam::Mat4::from_translation(ndc)).to_cols_array_2d();
        uniforms.viewport_px = [1.0, 1.0];
        uniforms.jitter = 0;
    }

    /// The query buffer's starting content.
    pub fn initial_record(&self, texture: &VolumeTexture) -> QueryRecord {
        match self.request {
            QueryRequest::Visibility { range } => initial_record(range, texture.value_per_texel),
            QueryRequest::Probe { .. } => QueryRecord::zeroed(),
        }
    }
}

/// What a slot's result will be decoded with.
#[derive(Clone, Copy, Debug)]
enum Decode {
    Visibility {
        range: [f64; 2],
        size_px: [u32; 2],
    },
    Probe(ProbeFrame),
    /// An intensity projection: nothing to probe or count.
    Nothing,
}

/// A query in flight: its tag, how to decode it, and the read-back's mapping.
struct InFlight {
    tag: u64,
    decode: Decode,
    /// Set by the mapping's callback.
    mapped: MapResult,
}

/// Where a read-back's mapping callback leaves its result.
type MapResult = Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>;

/// One query kind's buffers and target.
pub(super) struct QuerySlot {
    /// The pass's uniform block.
    pub uniforms: wgpu::Buffer,
    /// The query buffer the pass writes (binding 12).
    pub storage: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// The pass's colour target (its colour is not used).
    pub target: Option<OffscreenTarget>,
    in_flight: Option<InFlight>,
}

impl QuerySlot {
    fn new(device: &wgpu::Device, label: &str) -> Self {
        let size = size_of::<QueryRecord>() as u64;
        Self {
            uniforms: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size_of::<RaycastUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            storage: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            target: None,
            in_flight: None,
        }
    }

    /// Records the copy of the query buffer into the read-back buffer.
    pub fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_buffer_to_buffer(&self.storage, 0, &self.readback, 0, None);
    }

    /// The result, once the read-back is mapped; `None` while it is not (or nothing is in
    /// flight).
    fn try_finish(&mut self) -> Option<(u64, Result<QueryResult, RenderError>)> {
        let flight = self.in_flight.as_ref()?;
        let mapped = flight
            .mapped
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()?
            .map_err(|e| RenderError::Readback(e.to_string()));
        let flight = self.in_flight.take()?;
        let result = mapped.and_then(|()| {
            let record = {
                let view = self
                    .readback
                    .slice(..)
                    .get_mapped_range()
                    .map_err(|e| RenderError::Readback(e.to_string()))?;
                bytemuck::pod_read_unaligned::<QueryRecord>(&view)
            };
            self.readback.unmap();
            Ok(match flight.decode {
                Decode::Visibility { range, size_px } => {
                    QueryResult::Visibility(decode_visibility(&record, range, size_px))
                }
                Decode::Probe(frame) => QueryResult::Probe(decode_probe(&record, &frame)),
                Decode::Nothing => QueryResult::Probe(None),
            })
        });
        Some((flight.tag, result))
    }
}

/// The visibility and probe slots.
pub(super) struct QuerySlots {
    visibility: QuerySlot,
    probe: QuerySlot,
}

impl QuerySlots {
    pub fn new(device: &wgpu::Device) -> Self {
        Self {
            visibility: QuerySlot::new(device, "visibility query"),
            probe: QuerySlot::new(device, "probe query"),
        }
    }

    /// The slot of `kind` ([`QueryKind::None`]: the visibility slot, whose buffer normal frames
    /// bind without writing it).
    pub fn slot(&self, kind: QueryKind) -> &QuerySlot {
        match kind {
            QueryKind::Probe => &self.probe,
            QueryKind::Visibility | QueryKind::None => &self.visibility,
        }
    }

    /// [`QuerySlots::slot`], mutable.
    pub fn slot_mut(&mut self, kind: QueryKind) -> &mut QuerySlot {
        match kind {
            QueryKind::Probe => &mut self.probe,
            QueryKind::Visibility | QueryKind::None => &mut self.visibility,
        }
    }
}

impl Renderer {
    /// Whether a query of `request`'s kind is in flight (a new one of that kind must wait).
    pub fn query_in_flight(&self, request: QueryRequest) -> bool {
        self.queries.slot(request.kind()).in_flight.is_some()
    }

    /// Records and submits `request` for the frame `params` would draw, and starts mapping
    /// its read-back; never waits. `tag` comes back with the result from
    /// [`Renderer::poll_queries`]. `Ok(false)` when that kind's previous query is still in
    /// flight or its pipeline is still compiling on a worker thread (nothing is started; ask
    /// again later). An intensity projection answers an empty probe and
    /// visibility histogram.
    pub fn start_query(
        &mut self,
        params: &RenderParams,
        request: QueryRequest,
        tag: u64,
    ) -> Result<bool, RenderError> {
        let kind = request.kind();
        if self.queries.slot(kind).in_flight.is_some() {
            return Ok(false);
        }
        let (pass_params, target_size, decode) = match request {
            QueryRequest::Visibility { range } => {
                if !(range[0].is_finite() && range[1].is_finite() && range[0] < range[1]) {
                    return Err(RenderError::Params(format!(
                        "visibility histogram range [{}, {}] is not finite with low < high",
                        range[0], range[1]
                    )));
                }
                let size_px = visibility_size(params.size);
                let diagonal = glam::DVec3::from_array(self.gpu.texture.extent_world).length();
                if diagonal / params.step_len_world > VISIBILITY_MAX_SAMPLES {
                    return Err(RenderError::Params(format!(
                        "step {} world units: more than {VISIBILITY_MAX_SAMPLES} samples per \
                         ray could overflow the visibility histogram",
                        params.step_len_world
                    )));
                }
                (
                    RenderParams {
                        size: size_px,
                        ..*params
                    },
                    size_px,
                    Decode::Visibility { range, size_px },
                )
            }
            QueryRequest::Probe { pixel } => {
                if !(pixel[0].is_finite() && pixel[1].is_finite()) {
                    return Err(RenderError::Params(format!(
                        "probe pixel {pixel:?} is not finite"
                    )));
                }
                let t = &self.gpu.texture;
                let frame = ProbeFrame {
                    extent_world: t.extent_world,
                    spacing_world: t.spacing.map(|s| s / f64::from(t.downsample)),
                    value_per_texel: t.value_per_texel,
                };
                (*params, [1, 1], Decode::Probe(frame))
            }
        };
        let decode = if params.technique.is_intensity_projection() {
            match decode {
                Decode::Visibility { .. } => decode,
                _ => Decode::Nothing,
            }
        } else {
            decode
        };
        let pass = QueryPass {
            kind,
            target_size,
            request,
            frame_size: params.size,
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raycast query"),
            });
        if !self.encode_pass(&mut encoder, &pass_params, Some(&pass), false)? {
            // Its pipeline is compiling (on a worker thread): ask again on a later frame.
            return Ok(false);
        }
        captured(&self.device, || self.queue.submit([encoder.finish()]))
            .map_err(|e| RenderError::Params(format!("the device refused the query: {e}")))?;
        let mapped = MapResult::default();
        let sender = Arc::clone(&mapped);
        let slot = self.queries.slot_mut(kind);
        slot.readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                *sender.lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
            });
        slot.in_flight = Some(InFlight {
            tag,
            decode,
            mapped,
        });
        Ok(true)
    }

    /// The queries whose read-back is mapped by now, with their tags; never waits (the
    /// mapping callbacks run when the device is polled, e.g. by the host each frame).
    pub fn poll_queries(&mut self) -> Vec<(u64, Result<QueryResult, RenderError>)> {
        [&mut self.queries.visibility, &mut self.queries.probe]
            .into_iter()
            .filter_map(QuerySlot::try_finish)
            .collect()
    }

    /// Runs `request` and waits for it (the CLI and the tests).
    fn query_blocking(
        &mut self,
        params: &RenderParams,
        request: QueryRequest,
    ) -> Result<QueryResult, RenderError> {
        let kind = request.kind();
        // A query of this kind still in flight is waited for and dropped first.
        if self.queries.slot(kind).in_flight.is_some() {
            self.wait()?;
            let _ = self.queries.slot_mut(kind).try_finish();
        }
        // The first query of a variant waits here for its pipeline's worker thread.
        while !self.start_query(params, request, 0)? {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        self.wait()?;
        match self.queries.slot_mut(kind).try_finish() {
            Some((_, result)) => result,
            None => Err(RenderError::Readback(
                "the query's read-back did not finish".to_owned(),
            )),
        }
    }

    fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| RenderError::Readback(e.to_string()))
    }

    /// The visibility histogram of the frame `params` draws, over `range` (data units), and
    /// waits for it (see [`QueryRequest::Visibility`]).
    pub fn visibility(
        &mut self,
        params: &RenderParams,
        range: [f64; 2],
    ) -> Result<VisibilityHistogram, RenderError> {
        match self.query_blocking(params, QueryRequest::Visibility { range })? {
            QueryResult::Visibility(v) => Ok(v),
            QueryResult::Probe(_) => Err(RenderError::Readback("not a visibility result".into())),
        }
    }

    /// The probe of the ray through `pixel` of the frame `params` draws, and waits for it
    /// (see [`QueryRequest::Probe`]).
    pub fn probe(
        &mut self,
        params: &RenderParams,
        pixel: [f64; 2],
    ) -> Result<Option<ProbeHit>, RenderError> {
        match self.query_blocking(params, QueryRequest::Probe { pixel })? {
            QueryResult::Probe(p) => Ok(p),
            QueryResult::Visibility(_) => Err(RenderError::Readback("not a probe result".into())),
        }
    }
}
