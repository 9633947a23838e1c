//! A volume uploaded to one device (with its brick ranges for empty-space skipping), shared by
//! every [`Renderer`](crate::Renderer) that draws it there: the viewport, the compare views and
//! the exports read the same textures instead of uploading the volume again. A volume that does
//! not fit one texture is uploaded as a [`BrickPool`] (see [`Bricking`]).

use std::sync::Arc;

use rayon::prelude::*;
use voltf_core::bricks::BrickRanges;
use voltf_core::bricks::pyramid::{BRICK_EDGE, BRICK_RANGE_MARGIN, BrickSource, VolumePyramid};
use voltf_core::{Progress, Volume, VoxelData};

use crate::error::RenderError;
use crate::scene::params::{Bricking, RendererOptions};
use crate::volume::brick_pool::BrickPool;
use crate::volume::channel_bricks::ChannelBricks;
use crate::volume::channel_texture;
use crate::volume::empty_space::BrickGrids;
use crate::volume::gradients::{self, GradientTexture};
use crate::volume::texture::{self, VolumeTexture};

/// The scalar texture and, when it fits the budget, the precomputed gradient texture.
pub struct GpuVolume {
    /// The scalar texture (downsampled when the volume does not fit and is not bricked); for a
    /// bricked volume the pool texture, with the volume's full-resolution dims and spacing.
    pub texture: VolumeTexture,
    /// The precomputed gradients ([`RendererOptions::gradient_texture`]; never for bricks).
    pub gradients: Option<GradientTexture>,
    /// Trilinear reconstruction uses the linear sampler ([`RendererOptions::sampler_filtering`]
    /// on a filterable format).
    pub sampler_trilinear: bool,
    /// The brick ranges empty-space skipping reads.
    pub bricks: BrickGrids,
    /// The brick pool and page table of a bricked volume.
    pub pool: Option<BrickPool>,
    /// How many channels `texture` holds (1: a scalar volume; more: an `rgba16float`
    /// texture, [`channel_texture`]).
    pub channels: u8,
    /// A multi-channel image's brick ranges, one per channel (`bricks` is channel 0's).
    pub channel_bricks: Vec<BrickGrids>,
    /// A multi-channel image's texel mapping per channel: value = lo + texel · span.
    pub channel_texels: Vec<[f64; 2]>,
}

impl GpuVolume {
    /// Uploads `volume` with `options`: one texture when it fits, else bricks
    /// ([`Bricking::WhenTooLarge`]; the pool then keeps a copy of the volume), else
    /// downsampled.
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Volume,
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        if wants_bricks(device, texel_format(volume).1, &[volume], options) {
            return Self::upload_bricks(device, queue, &Arc::new(volume.clone()), options);
        }
        Self::upload_texture(device, queue, volume, options)
    }

    /// [`GpuVolume::upload`] of a shared volume: bricks keep the `Arc`, no copy.
    pub fn upload_shared(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Arc<Volume>,
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        if wants_bricks(device, texel_format(volume).1, &[volume], options) {
            return Self::upload_bricks(device, queue, volume, options);
        }
        Self::upload_texture(device, queue, volume, options)
    }

    /// One texture, downsampled if it exceeds the device's 3D texture size or
    /// `options.max_texture_bytes`.
    fn upload_texture(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Volume,
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        let pack =
            options.pack_neighbours && device.adapter_info().device_type == wgpu::DeviceType::Cpu;
        let texture =
            VolumeTexture::upload(device, queue, volume, options.max_texture_bytes, pack)?;
        let gradient_bytes = texture
            .dims
            .iter()
            .fold(8u64, |acc, &d| acc.saturating_mul(u64::from(d)));
        let gradients = if options.gradient_texture && gradient_bytes <= options.max_texture_bytes {
            Some(gradients::upload(device, queue, volume, &texture)?)
        } else {
            None
        };
        // Packed texels are filtered in the shader from two or four loads.
        let sampler_trilinear = options.sampler_filtering
            && texture.packing == texture::TexelPacking::Single
            && texture.is_filterable(device.features());
        let bricks = BrickGrids::build(volume, &texture);
        Ok(Self {
            texture,
            gradients,
            sampler_trilinear,
            bricks,
            pool: None,
            channels: 1,
            channel_bricks: Vec::new(),
            channel_texels: Vec::new(),
        })
    }

    /// A brick pool of `options.max_texture_bytes` for `volume`'s octree.
    fn upload_bricks(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Arc<Volume>,
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        let (format, bytes_per_texel) = texel_format(volume);
        let slots = pool_slots(device, options, bytes_per_texel, volume.dims())?;
        let progress = Progress::new();
        let (ranges, pyramid) = rayon::join(
            || BrickRanges::new(volume, BRICK_EDGE, BRICK_RANGE_MARGIN, &progress).ok(),
            || VolumePyramid::new(Arc::clone(volume)),
        );
        let source: Arc<dyn BrickSource> = Arc::new(pyramid);
        let pool = BrickPool::new(
            device,
            queue,
            source,
            format,
            slots,
            ranges.into_iter().collect(),
        )?;
        let texture = VolumeTexture::of_pool(
            volume.dims(),
            volume.spacing(),
            crate::scene::placement::Placement::of(volume),
            &pool,
            format,
        );
        let bricks = BrickGrids::build(volume, &texture);
        Ok(Self {
            sampler_trilinear: options.sampler_filtering
                && texture.is_filterable(device.features()),
            texture,
            gradients: None,
            bricks,
            pool: Some(pool),
            channels: 1,
            channel_bricks: Vec::new(),
            channel_texels: Vec::new(),
        })
    }
}

impl GpuVolume {
    /// A brick pool of `options.max_texture_bytes` over `source` (a chunked image read brick
    /// by brick, such as [`ZarrBricks`](voltf_core::io::zarr_bricks::ZarrBricks)), whose
    /// level 0 has voxels `spacing` apart; `like` is the image at any level (the voxel type and
    /// the patient frame). No empty-space skipping; refinement skips what the classification
    /// cannot colour once the source knows its level-0 ranges ([`BrickSource::ranges`]), and
    /// may refine every brick before.
    pub fn upload_source(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        source: Arc<dyn BrickSource>,
        like: &Volume,
        spacing: [f64; 3],
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        let dims = source.dims();
        let (format, bytes_per_texel) = texel_format(like);
        let slots = pool_slots(device, options, bytes_per_texel, dims)?;
        let pool = BrickPool::new(device, queue, source, format, slots, Vec::new())?;
        let texture = VolumeTexture::of_pool(
            dims,
            spacing,
            crate::scene::placement::Placement::of(like),
            &pool,
            format,
        );
        let bricks = BrickGrids::unknown(dims);
        Ok(Self {
            sampler_trilinear: options.sampler_filtering
                && texture.is_filterable(device.features()),
            texture,
            gradients: None,
            bricks,
            pool: Some(pool),
            channels: 1,
            channel_bricks: Vec::new(),
            channel_texels: Vec::new(),
        })
    }
}

impl GpuVolume {
    /// The drawn channels of a multi-channel image (one grid, 2 to
    /// [`MAX_DRAWN_CHANNELS`](voltf_core::preset::MAX_DRAWN_CHANNELS)): one `rgba16float`
    /// texture when it fits, else (as [`GpuVolume::upload`] decides for a scalar volume) a
    /// pool of bricks that carry every channel, else downsampled. No gradient texture (central
    /// differences give every channel's gradient); every channel's brick ranges (a brick is
    /// empty when every channel's classification leaves it empty).
    pub fn upload_channels(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        channels: &[Arc<Volume>],
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        let refs: Vec<&Volume> = channels.iter().map(AsRef::as_ref).collect();
        let (texture, channel_texels, pool) =
            if wants_bricks(device, channel_texture::BYTES_PER_TEXEL, &refs, options) {
                let (texture, texels, pool) =
                    Self::channel_pool(device, queue, channels, &refs, options)?;
                (texture, texels, Some(pool))
            } else {
                let (texture, texels) =
                    channel_texture::upload(device, queue, &refs, options.max_texture_bytes)?;
                (texture, texels, None)
            };
        let channel_bricks: Vec<BrickGrids> = channels
            .iter()
            .map(|c| BrickGrids::build(c, &texture))
            .collect();
        Ok(Self {
            channels: u8::try_from(channels.len()).unwrap_or(u8::MAX),
            bricks: channel_bricks[0].clone(),
            texture,
            gradients: None,
            sampler_trilinear: false,
            pool,
            channel_bricks,
            channel_texels,
        })
    }

    /// The channels (`refs` the same, borrowed) as a pool of `options.max_texture_bytes` over
    /// their octrees: the pool texture, each channel's texel mapping and the pool.
    fn channel_pool(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        channels: &[Arc<Volume>],
        refs: &[&Volume],
        options: &RendererOptions,
    ) -> Result<(VolumeTexture, Vec<[f64; 2]>, BrickPool), RenderError> {
        let first = channel_texture::check_channels(refs)?;
        let dims = first.dims();
        let slots = pool_slots(device, options, channel_texture::BYTES_PER_TEXEL, dims)?;
        let progress = Progress::new();
        let (ranges, pyramids): (Vec<Option<BrickRanges>>, Vec<VolumePyramid>) = channels
            .par_iter()
            .map(|c| {
                rayon::join(
                    || BrickRanges::new(c, BRICK_EDGE, BRICK_RANGE_MARGIN, &progress).ok(),
                    || VolumePyramid::new(Arc::clone(c)),
                )
            })
            .unzip();
        let texels: Vec<[f64; 2]> = channels
            .iter()
            .map(|c| channel_texture::texel_mapping(c))
            .collect();
        let ranges: Option<Vec<BrickRanges>> = ranges.into_iter().collect();
        let sources: Vec<Arc<dyn BrickSource>> = pyramids
            .into_iter()
            .map(|p| Arc::new(p) as Arc<dyn BrickSource>)
            .collect();
        let source =
            ChannelBricks::new(sources, texels.clone()).ok_or_else(|| RenderError::Volume {
                dims,
                why: "the channels do not make one brick source".to_owned(),
            })?;
        let format = wgpu::TextureFormat::Rgba16Float;
        let pool = BrickPool::new(
            device,
            queue,
            Arc::new(source),
            format,
            slots,
            ranges.unwrap_or_default(),
        )?;
        let texture = VolumeTexture::of_pool(
            dims,
            first.spacing(),
            crate::scene::placement::Placement::of(first),
            &pool,
            format,
        );
        Ok((texture, texels, pool))
    }
}

/// The slots per axis of a pool within `options.max_texture_bytes` on `device`.
fn pool_slots(
    device: &wgpu::Device,
    options: &RendererOptions,
    bytes_per_texel: u64,
    dims: [usize; 3],
) -> Result<[u32; 3], RenderError> {
    let max_dim = device.limits().max_texture_dimension_3d;
    BrickPool::slots_for(options.max_texture_bytes, bytes_per_texel, max_dim).ok_or_else(|| {
        RenderError::Volume {
            dims,
            why: format!(
                "a brick pool of {} bytes holds fewer than 9 bricks",
                options.max_texture_bytes
            ),
        }
    })
}

/// The texel format of `volume`'s texture and its bytes per texel.
fn texel_format(volume: &Volume) -> (wgpu::TextureFormat, u64) {
    match volume.data() {
        VoxelData::U8(_) => (wgpu::TextureFormat::R8Unorm, 1),
        _ => (wgpu::TextureFormat::R32Float, 4),
    }
}

/// Whether `options` make `volumes` (one, or the channels of one grid at `bytes_per_texel`) a
/// brick pool.
fn wants_bricks(
    device: &wgpu::Device,
    bytes_per_texel: u64,
    volumes: &[&Volume],
    options: &RendererOptions,
) -> bool {
    let Some(first) = volumes.first() else {
        return false;
    };
    match options.bricking {
        Bricking::Never => false,
        Bricking::Always => true,
        Bricking::WhenTooLarge => {
            let max_dim = device.limits().max_texture_dimension_3d;
            let fits = texture::downsample_factor(
                first.dims(),
                bytes_per_texel,
                u64::from(max_dim),
                options.max_texture_bytes,
            ) == Some(1);
            let pool = BrickPool::slots_for(options.max_texture_bytes, bytes_per_texel, max_dim);
            !fits && pool.is_some()
        }
    }
}
