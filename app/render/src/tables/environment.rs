//! The environment's pre-filtered layers ([`Prefiltered`]) as one `rgba16float` 2D array
//! texture, filtered by a sampler that wraps the longitude and clamps the polar angle: each
//! shading look-up is one filtered fetch (Engel & Ertl, EG 2002 STAR, §5.3). Beside it, the
//! sharpest layer's importance tables ([`Importance`]) in a storage buffer, from which the
//! path tracer draws directions towards the environment's light.

use voltf_core::environment::prefilter::SIZE;
use voltf_core::environment::{Importance, Prefiltered};

use crate::error::{RenderError, captured};

/// The environment on the GPU.
pub struct EnvironmentTexture {
    /// A 2D-array view of every layer.
    pub view: wgpu::TextureView,
    /// How many layers.
    pub layers: u32,
    /// The importance tables ([`Importance::cdf_words`]), f32.
    pub importance: wgpu::Buffer,
    /// The importance tables' map size, texels.
    pub importance_size: [u32; 2],
}

/// Uploads `prefiltered`.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    prefiltered: &Prefiltered,
) -> Result<EnvironmentTexture, RenderError> {
    let layers = prefiltered.layer_count() as u32;
    let texels: Vec<u16> = (0..prefiltered.layer_count())
        .flat_map(|k| prefiltered.layer(k).iter())
        .flat_map(|t| [t[0], t[1], t[2], 1.0])
        // f16 stops at 65504: brighter radiance would become infinite.
        .map(|c| half::f16::from_f32(c.min(65504.0)).to_bits())
        .collect();
    upload_layers(
        device,
        queue,
        [SIZE[0] as u32, SIZE[1] as u32],
        layers,
        &texels,
        prefiltered.importance(),
    )
}

/// A 1 × 1 black layer, bound while no environment is set.
pub fn placeholder(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
) -> Result<EnvironmentTexture, RenderError> {
    upload_layers(
        device,
        queue,
        [1, 1],
        1,
        &[0; 4],
        &Importance::new(&[[0.0; 3]], [1, 1]),
    )
}

/// The sampler: bilinear, u repeating (the longitude wraps), v clamped (the poles).
pub fn sampler(device: &wgpu::Device) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("environment"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}

fn upload_layers(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    [width, height]: [u32; 2],
    layers: u32,
    texels: &[u16],
    importance: &Importance,
) -> Result<EnvironmentTexture, RenderError> {
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: layers,
    };
    let texture = captured(device, || {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("environment"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        })
    })
    .map_err(|e| RenderError::Params(format!("cannot make the environment texture: {e}")))?;
    queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width * 8),
            rows_per_image: Some(height),
        },
        size,
    );
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    let words = importance.cdf_words();
    let buffer = captured(device, || {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("environment importance"),
            size: size_of_val(words) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })
    .map_err(|e| RenderError::Params(format!("cannot make the environment's tables: {e}")))?;
    queue.write_buffer(&buffer, 0, bytemuck::cast_slice(words));
    let [w, h] = importance.size();
    Ok(EnvironmentTexture {
        view,
        layers,
        importance: buffer,
        importance_size: [w as u32, h as u32],
    })
}
