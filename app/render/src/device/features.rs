//! The optional device features the renderer uses when the adapter offers them.

/// What voltf asks of a device beyond WebGPU's core: `FLOAT32_FILTERABLE`, so `r32float`
/// volumes (16-bit and float data) are filtered by the linear sampler, one fetch per sample
/// instead of eight `textureLoad`s. Every device that lacks it still renders, through the
/// shader's own trilinear filter.
pub fn optional_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    adapter.features() & wgpu::Features::FLOAT32_FILTERABLE
}
