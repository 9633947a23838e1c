//! A volume uploaded to one device (with its brick ranges for empty-space skipping), shared by every [`Renderer`](crate::Renderer) that draws
//! it there: the viewport, the compare views and the exports read the same textures instead
//! of uploading the volume again.

use voltf_core::Volume;

use crate::empty_space::BrickGrids;
use crate::error::RenderError;
use crate::gradient_texture::{self, GradientTexture};
use crate::params::RendererOptions;
use crate::volume_texture::VolumeTexture;

/// The scalar texture and, when it fits the budget, the precomputed gradient texture.
pub struct GpuVolume {
    /// The scalar texture (downsampled when the volume does not fit).
    pub texture: VolumeTexture,
    /// The precomputed gradients ([`RendererOptions::gradient_texture`]).
    pub gradients: Option<GradientTexture>,
    /// Trilinear reconstruction uses the linear sampler ([`RendererOptions::sampler_filtering`]
    /// on a filterable format).
    pub sampler_trilinear: bool,
    /// The brick ranges empty-space skipping reads.
    pub bricks: BrickGrids,
}

impl GpuVolume {
    /// Uploads `volume` with `options` (downsampled if it exceeds the device's 3D texture size
    /// or `options.max_texture_bytes`).
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Volume,
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        let texture = VolumeTexture::upload(device, queue, volume, options.max_texture_bytes)?;
        let gradient_bytes = texture
            .dims
            .iter()
            .fold(8u64, |acc, &d| acc.saturating_mul(u64::from(d)));
        let gradients = if options.gradient_texture && gradient_bytes <= options.max_texture_bytes {
            Some(gradient_texture::upload(device, queue, volume, &texture)?)
        } else {
            None
        };
        let sampler_trilinear = options.sampler_filtering && texture.is_filterable();
        let bricks = BrickGrids::build(volume, &texture);
        Ok(Self {
            texture,
            gradients,
            sampler_trilinear,
            bricks,
        })
    }
}
