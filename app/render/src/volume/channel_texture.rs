//! A multi-channel image as one `rgba16float` 3D texture: drawn channel i in component i, its
//! values mapped from the channel's range onto [0, 1] (unused components 0), so one filtered
//! fetch of the sampler reconstructs every channel (`shaders/raycast/channels.wgsl`). Half
//! floats keep 11 significant bits: a value lands within 1/4096 of its channel's range. Box
//! downsampled by an integer factor, as a scalar volume, when it exceeds the device's 3D
//! texture size or the byte budget.

use voltf_core::Volume;
use voltf_core::preset::MAX_DRAWN_CHANNELS;

use crate::error::RenderError;
use crate::volume::texture::{self, VolumeTexture};

/// Bytes per texel of the channel texture (and of a channel pool's).
pub const BYTES_PER_TEXEL: u64 = 8;

/// Channel `volume`'s texel mapping `[lo, span]`: value = lo + texel · span over its range.
pub fn texel_mapping(volume: &Volume) -> [f64; 2] {
    let [lo, hi] = volume.range();
    [lo, if hi > lo { hi - lo } else { 1.0 }]
}

/// The first of `channels` when they can be drawn together: 2 to [`MAX_DRAWN_CHANNELS`] of
/// one grid, none of size zero.
pub fn check_channels<'a>(channels: &[&'a Volume]) -> Result<&'a Volume, RenderError> {
    let count = channels.len();
    let Some(&first) = channels.first() else {
        return Err(RenderError::Params("no channel to draw".to_owned()));
    };
    let dims = first.dims();
    if count < 2 {
        return Err(RenderError::Volume {
            dims,
            why: "one channel is drawn as a scalar volume, not as a channel image".to_owned(),
        });
    }
    if count > MAX_DRAWN_CHANNELS {
        return Err(RenderError::Volume {
            dims,
            why: format!("{count} channels to draw; one view draws at most {MAX_DRAWN_CHANNELS}"),
        });
    }
    if let Some(other) = channels.iter().find(|c| c.dims() != dims) {
        return Err(RenderError::Volume {
            dims: other.dims(),
            why: format!(
                "its channels differ in size ({:?} and {dims:?}); channels share one grid",
                other.dims()
            ),
        });
    }
    if dims.contains(&0) {
        return Err(RenderError::Volume {
            dims,
            why: "a dimension is zero".to_owned(),
        });
    }
    Ok(first)
}

/// Uploads 2 to [`MAX_DRAWN_CHANNELS`] channels of one grid; with the texture, each channel's
/// data value at texel 0 and the span texel 1 adds (value = lo + texel · span).
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    channels: &[&Volume],
    max_bytes: u64,
) -> Result<(VolumeTexture, Vec<[f64; 2]>), RenderError> {
    let first = check_channels(channels)?;
    let dims = first.dims();
    let max_dim = u64::from(device.limits().max_texture_dimension_3d);
    let Some(factor) = texture::downsample_factor(dims, BYTES_PER_TEXEL, max_dim, max_bytes) else {
        return Err(RenderError::Volume {
            dims,
            why: format!(
                "no downsampling factor fits {max_dim} texels per side and {max_bytes} bytes"
            ),
        });
    };
    let out_dims = texture::reduced_dims(dims, factor);
    let values: Vec<Vec<f32>> = channels
        .iter()
        .map(|c| texture::values_f32(c, factor))
        .collect();
    let texels = out_dims.iter().product::<usize>();
    let mut rgba = vec![half::f16::ZERO; texels * 4];
    let mut mapping = Vec::with_capacity(channels.len());
    for (i, (channel, volume)) in values.iter().zip(channels).enumerate() {
        let [lo, span] = texel_mapping(volume);
        mapping.push([lo, span]);
        let (lo, inv) = (lo as f32, (1.0 / span) as f32);
        for (k, &v) in channel.iter().enumerate() {
            rgba[k * 4 + i] = half::f16::from_f32((v - lo) * inv);
        }
    }
    let size = out_dims.map(|d| u32::try_from(d).unwrap_or(u32::MAX));
    let uploaded = texture::upload_3d(
        device,
        queue,
        first.name(),
        wgpu::TextureFormat::Rgba16Float,
        size,
        BYTES_PER_TEXEL as usize,
        bytemuck::cast_slice(&rgba),
    )?;
    let view = uploaded.create_view(&wgpu::TextureViewDescriptor::default());
    let spacing = first.spacing();
    let texture = VolumeTexture {
        texture: uploaded,
        view,
        dims: size,
        spacing: spacing.map(|s| s * f64::from(factor)),
        extent_world: std::array::from_fn(|a| dims[a] as f64 * spacing[a]),
        placement: crate::scene::placement::Placement::of(first),
        downsample: factor,
        format: wgpu::TextureFormat::Rgba16Float,
        value_per_texel: 1.0,
        packing: texture::TexelPacking::Single,
        unpack: [1.0, 0.0],
    };
    Ok((texture, mapping))
}
