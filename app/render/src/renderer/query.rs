//! The renderer's query passes (see [`crate::passes::query`]): their buffers and targets, the pass's
//! uniforms (the probe's one-pixel frustum), and the read-back, blocking or polled.

use std::sync::{Arc, Mutex, PoisonError};

use bytemuck::Zeroable;

use crate::error::RenderError;
use crate::passes::query::{
    ProbeFrame, ProbeHit, QueryKind, QueryRecord, VisibilityHistogram, decode_probe,
    decode_visibility, initial_record,
};
use crate::passes::raycast::RaycastUniforms;
use crate::renderer::offscreen::OffscreenTarget;
use crate::volume::texture::VolumeTexture;

/// A query to run on the current tables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QueryRequest {
    /// The visibility histogram of the frame, over `range` (data units, the 1D histogram's
    /// outer edges), at [`visibility_size`](crate::passes::query::visibility_size) of the
    /// frame's size.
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
    pub(super) fn kind(self) -> QueryKind {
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
    pub(super) request: QueryRequest,
    /// The frame's size, pixels (the probe's pixel is in it).
    pub(super) frame_size: [u32; 2],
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
pub(super) enum Decode {
    Visibility {
        range: [f64; 2],
        size_px: [u32; 2],
    },
    Probe(ProbeFrame),
    /// An intensity projection: nothing to probe or count.
    Nothing,
}

/// A query in flight: its tag, how to decode it, and the read-back's mapping.
pub(super) struct InFlight {
    pub(super) tag: u64,
    pub(super) decode: Decode,
    /// Set by the mapping's callback.
    pub(super) mapped: MapResult,
}

/// Where a read-back's mapping callback leaves its result.
pub(super) type MapResult = Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>;

/// One query kind's buffers and target.
pub(super) struct QuerySlot {
    /// The pass's uniform block.
    pub uniforms: wgpu::Buffer,
    /// The query buffer the pass writes (group 3, binding 2).
    pub storage: wgpu::Buffer,
    pub(super) readback: wgpu::Buffer,
    /// The pass's colour target (its colour is not used).
    pub target: Option<OffscreenTarget>,
    pub(super) in_flight: Option<InFlight>,
}

impl QuerySlot {
    pub(super) fn new(device: &wgpu::Device, label: &str) -> Self {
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
    pub(super) fn try_finish(&mut self) -> Option<(u64, Result<QueryResult, RenderError>)> {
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
    pub(super) visibility: QuerySlot,
    pub(super) probe: QuerySlot,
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
