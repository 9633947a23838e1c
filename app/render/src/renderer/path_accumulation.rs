//! The accumulation buffer of a path-traced view: per pixel the radiance of its paths summed
//! and counted, and the pass uniforms that go with it; and what the majorant grid was made
//! for.

use crate::error::{RenderError, captured};
use crate::passes::path_trace::PathPassUniforms;
use crate::volume::brick_pool::BrickStatus;

/// What the majorant grid was made for: the tables, the classification, the filter and the
/// opacity unit distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MajorantKey {
    /// The renderer's tables generation.
    pub tables_generation: u64,
    /// The 2D TF (else the 1D TF).
    pub tf2d: bool,
    /// The tricubic filter's brick ranges (else trilinear's).
    pub tricubic: bool,
    /// The opacity unit distance's bits.
    pub unit_bits: u64,
}

/// The accumulation of the view being path-traced.
pub(crate) struct PathAccumulation {
    /// The frame size, pixels.
    pub size: [u32; 2],
    /// Per pixel the radiance summed and the paths counted.
    pub sums: wgpu::Buffer,
    /// The pass uniforms.
    pub uniforms: wgpu::Buffer,
    /// Full passes (one path per pixel each) accumulated.
    pub samples: u32,
    /// A bricked volume's pool as the passes saw it (`None`: one texture, or no pass yet).
    pub bricks: Option<BrickStatus>,
}

/// A zeroed accumulation of `size` pixels and its pass uniforms.
pub(crate) fn new(device: &wgpu::Device, size: [u32; 2]) -> Result<PathAccumulation, RenderError> {
    let bytes = u64::from(size[0]) * u64::from(size[1]) * 16;
    let limit = device.limits().max_storage_buffer_binding_size;
    if bytes > limit {
        return Err(RenderError::Params(format!(
            "path tracing {}×{} px needs {bytes} bytes of accumulation; the device binds at most \
             {limit}",
            size[0], size[1]
        )));
    }
    captured(device, || PathAccumulation {
        size,
        sums: device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("path trace accumulation"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        }),
        uniforms: device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("path trace pass"),
            size: size_of::<PathPassUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }),
        samples: 0,
        bricks: None,
    })
    .map_err(|e| RenderError::Params(format!("cannot make the path tracer's buffers: {e}")))
}
