//! A [`Volume`] as a 3D texture: `r8unorm` for u8 voxels, `r32float` for u16, i16 and f32, box
//! downsampled by an integer factor when it exceeds the device's 3D texture size or the byte
//! budget; on a CPU adapter each texel may hold the voxel's 2 × 2 neighbourhood in the xy plane
//! instead ([`TexelPacking`]).

use voltf_core::{Volume, VoxelData};

use crate::error::RenderError;
use crate::error::captured;
pub use crate::passes::raycast::TexelPacking;

pub use crate::scene::params::DEFAULT_MAX_TEXTURE_BYTES;

/// The bytes a single `write_texture` call uploads at most, so no huge staging copy is made.
const MAX_WRITE_BYTES: usize = 64 << 20;

/// A 3D texture of `format` and `dims` (`bytes_per_texel` each) filled with `bytes` (x
/// fastest): whole slices per `write_texture` call, at most `MAX_WRITE_BYTES` each, so no
/// huge staging copy is made; tight rows (queue writes need no 256-byte row alignment). The
/// volume, the pre-classified volume and the gradient texture are all uploaded by it.
pub fn upload_3d(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    format: wgpu::TextureFormat,
    dims: [u32; 3],
    bytes_per_texel: usize,
    bytes: &[u8],
) -> Result<wgpu::Texture, RenderError> {
    let [w, h, d] = dims;
    let dims_usize = dims.map(|x| x as usize);
    let slice_bytes = w as usize * h as usize * bytes_per_texel;
    if bytes.len() != slice_bytes * d as usize {
        return Err(RenderError::Volume {
            dims: dims_usize,
            why: format!(
                "{label}: {} bytes, not {}",
                bytes.len(),
                slice_bytes * d as usize
            ),
        });
    }
    let Ok(bytes_per_row) = u32::try_from(w as usize * bytes_per_texel) else {
        return Err(RenderError::Volume {
            dims: dims_usize,
            why: format!("{label}: a row exceeds u32 bytes"),
        });
    };
    let create = || {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: d,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let slices_per_write = (MAX_WRITE_BYTES / slice_bytes.max(1)).max(1) as u32;
        let mut z = 0u32;
        while z < d {
            let n = slices_per_write.min(d - z);
            let (from, to) = (z as usize * slice_bytes, (z + n) as usize * slice_bytes);
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x: 0, y: 0, z },
                    aspect: wgpu::TextureAspect::All,
                },
                &bytes[from..to],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(bytes_per_row),
                    rows_per_image: Some(h),
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: n,
                },
            );
            z += n;
        }
        texture
    };
    captured(device, create).map_err(|e| RenderError::Volume {
        dims: dims_usize,
        why: format!("the device refused the {label} texture: {e}"),
    })
}

/// A volume on the GPU.
pub struct VolumeTexture {
    /// The texture.
    pub texture: wgpu::Texture,
    /// A view of all of it.
    pub view: wgpu::TextureView,
    /// The texture's dimensions in voxels (after downsampling).
    pub dims: [u32; 3],
    /// The texture's voxel spacing, world units (the volume's spacing × the factor).
    pub spacing: [f64; 3],
    /// The world extent of the volume's box (the original dims × spacing; unchanged by
    /// downsampling, so the camera frames the same box).
    pub extent_world: [f64; 3],
    /// How the box is turned into the scene the camera orbits (the volume's patient frame).
    pub placement: crate::scene::placement::Placement,
    /// The integer downsampling factor along every axis (1: full resolution).
    pub downsample: u32,
    /// The texel format.
    pub format: wgpu::TextureFormat,
    /// A sampled texel times this is the data value (255 for `r8unorm`, 1 for `r32float`).
    pub value_per_texel: f64,
    /// How texels hold voxels (the shader's `PACKED` reconstruction).
    pub packing: TexelPacking,
    /// (scale, offset): the shader's reconstructed channel c is the texel value c · scale +
    /// offset, the value `value_per_texel` maps to data (1 and 0 except for
    /// [`TexelPacking::ShortPair`]: 255 and the lowest voxel).
    pub unpack: [f32; 2],
}

impl VolumeTexture {
    /// Whether the format can be filtered by a linear sampler on a device with `features`
    /// (`r8unorm`, a multi-channel image's `rgba16float`; `r32float` with
    /// `FLOAT32_FILTERABLE`).
    pub fn is_filterable(&self, features: wgpu::Features) -> bool {
        match self.format {
            wgpu::TextureFormat::R8Unorm | wgpu::TextureFormat::Rgba16Float => true,
            wgpu::TextureFormat::R32Float => features.contains(wgpu::Features::FLOAT32_FILTERABLE),
            _ => false,
        }
    }

    /// Uploads `volume`, downsampling by the smallest integer factor that makes every dimension
    /// fit `max_texture_dimension_3d` and the texture fit `max_bytes`. Non-finite voxels are
    /// uploaded as the volume's lowest finite value. With `pack`, integer voxels that fit at
    /// full resolution are packed with their neighbours ([`TexelPacking`]).
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Volume,
        max_bytes: u64,
        pack: bool,
    ) -> Result<Self, RenderError> {
        let dims = volume.dims();
        if dims.contains(&0) {
            return Err(RenderError::Volume {
                dims,
                why: "a dimension is zero".to_owned(),
            });
        }
        let max_dim = u64::from(device.limits().max_texture_dimension_3d);
        if let Some((packing, unpack)) = packing_of(volume).filter(|_| pack)
            && downsample_factor(dims, 4, max_dim, max_bytes) == Some(1)
            && let Some(dims32) = dims_u32(dims)
        {
            let format = wgpu::TextureFormat::Rgba8Unorm;
            let bytes = packed_bytes(volume);
            let texture = upload_3d(device, queue, volume.name(), format, dims32, 4, &bytes)?;
            let mut out = Self::of_texture(volume, texture, dims32, 1, format);
            out.packing = packing;
            out.unpack = unpack;
            return Ok(out);
        }
        let format = match volume.data() {
            VoxelData::U8(_) => wgpu::TextureFormat::R8Unorm,
            _ => wgpu::TextureFormat::R32Float,
        };
        let bytes_per_voxel: u64 = if format == wgpu::TextureFormat::R8Unorm {
            1
        } else {
            4
        };
        let Some(factor) = downsample_factor(dims, bytes_per_voxel, max_dim, max_bytes) else {
            return Err(RenderError::Volume {
                dims,
                why: format!(
                    "no downsampling factor fits {max_dim} texels per side and {max_bytes} bytes"
                ),
            });
        };
        let out_dims = reduced_dims(dims, factor);
        let lo = volume.range()[0];
        let bytes: Vec<u8> = match volume.data() {
            VoxelData::U8(v) if factor == 1 => v.clone(),
            VoxelData::U8(v) => box_average(v, dims, factor)
                .into_iter()
                .map(|x| x.round().clamp(0.0, 255.0) as u8)
                .collect(),
            VoxelData::F32(v) if factor == 1 && volume.nonfinite() == 0 => {
                bytemuck::cast_slice(v).to_vec()
            }
            VoxelData::F32(v) => {
                let clean: Vec<f32> = v
                    .iter()
                    .map(|&x| if x.is_finite() { x } else { lo as f32 })
                    .collect();
                f32_bytes(&box_average(&clean, dims, factor))
            }
            VoxelData::U16(v) => f32_bytes(&box_average(v, dims, factor)),
            VoxelData::I16(v) => f32_bytes(&box_average(v, dims, factor)),
        };
        let Some(dims32) = dims_u32(out_dims) else {
            return Err(RenderError::Volume {
                dims,
                why: "dimensions exceed u32".to_owned(),
            });
        };
        let texture = upload_3d(
            device,
            queue,
            volume.name(),
            format,
            dims32,
            bytes_per_voxel as usize,
            &bytes,
        )?;
        Ok(Self::of_texture(volume, texture, dims32, factor, format))
    }

    /// The uploaded `texture` of `volume` (`dims` texels, downsampled by `factor`), one
    /// voxel per texel.
    fn of_texture(
        volume: &Volume,
        texture: wgpu::Texture,
        dims: [u32; 3],
        factor: u32,
        format: wgpu::TextureFormat,
    ) -> Self {
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let spacing = volume.spacing();
        let full = volume.dims();
        let f = f64::from(factor);
        Self {
            texture,
            view,
            dims,
            spacing: spacing.map(|s| s * f),
            extent_world: std::array::from_fn(|a| full[a] as f64 * spacing[a]),
            placement: crate::scene::placement::Placement::of(volume),
            downsample: factor,
            format,
            value_per_texel: if matches!(volume.data(), VoxelData::U8(_)) {
                255.0
            } else {
                1.0
            },
            packing: TexelPacking::Single,
            unpack: [1.0, 0.0],
        }
    }
}

/// Dimensions as u32, `None` past it.
fn dims_u32(dims: [usize; 3]) -> Option<[u32; 3]> {
    let [Ok(w), Ok(h), Ok(d)] = dims.map(u32::try_from) else {
        return None;
    };
    Some([w, h, d])
}

/// How `volume` packs (u8: 2 × 2 neighbourhoods; u16 and i16: +x pairs; f32: not) and its
/// `unpack`.
fn packing_of(volume: &Volume) -> Option<(TexelPacking, [f32; 2])> {
    match volume.data() {
        VoxelData::U8(_) => Some((TexelPacking::Neighbourhood, [1.0, 0.0])),
        VoxelData::U16(_) | VoxelData::I16(_) => Some((
            TexelPacking::ShortPair,
            [255.0, lowest_integer(volume) as f32],
        )),
        VoxelData::F32(_) => None,
    }
}

/// The lowest voxel of a u16 or i16 volume (0 for other types): its range's low end, exact for
/// integer voxels.
fn lowest_integer(volume: &Volume) -> i32 {
    match volume.data() {
        VoxelData::U16(_) | VoxelData::I16(_) => volume.range()[0] as i32,
        _ => 0,
    }
}

/// The `rgba8unorm` texels of a packed texture (x fastest; [`TexelPacking`]): u8 voxels as
/// their 2 × 2 neighbourhood, 16-bit ones as the pair (x, y), (x + 1, y) of offsets from the
/// lowest voxel (every offset fits a u16), low byte first.
fn packed_bytes(volume: &Volume) -> Vec<u8> {
    let dims = volume.dims();
    let lo = lowest_integer(volume);
    // The voxel's and its +x neighbour's offsets, low byte first.
    let pair = |v: i32, x1: i32| {
        let ([a, b], [c, d]) = (
            ((v - lo) as u16).to_le_bytes(),
            ((x1 - lo) as u16).to_le_bytes(),
        );
        [a, b, c, d]
    };
    match volume.data() {
        VoxelData::U8(v) => texels(v, dims, |s, i, x1, y1| [s[i], s[x1], s[y1], s[x1 + y1 - i]]),
        VoxelData::U16(v) => texels(v, dims, |s, i, x1, _| {
            pair(i32::from(s[i]), i32::from(s[x1]))
        }),
        VoxelData::I16(v) => texels(v, dims, |s, i, x1, _| {
            pair(i32::from(s[i]), i32::from(s[x1]))
        }),
        VoxelData::F32(_) => Vec::new(),
    }
}

/// One four-byte texel per voxel from `texel(slice, i, x1, y1)`: the slice's values and the
/// indices of the voxel, its +x and its +y neighbour (clamped at the edge); slices in parallel.
fn texels<T: Copy + Sync>(
    values: &[T],
    dims: [usize; 3],
    texel: impl Fn(&[T], usize, usize, usize) -> [u8; 4] + Sync,
) -> Vec<u8> {
    use rayon::prelude::*;
    let [w, h, _] = dims;
    let mut out = vec![0u8; values.len() * 4];
    out.par_chunks_mut(w * h * 4)
        .zip(values.par_chunks(w * h))
        .for_each(|(bytes, slice)| {
            for (y, row) in bytes.chunks_exact_mut(w * 4).enumerate() {
                let above = (y + 1).min(h - 1) * w;
                for (x, out) in row.chunks_exact_mut(4).enumerate() {
                    let i = y * w + x;
                    let x1 = y * w + (x + 1).min(w - 1);
                    out.copy_from_slice(&texel(slice, i, x1, above + x));
                }
            }
        });
    out
}

impl VolumeTexture {
    /// A bricked volume's stand-in: the pool's texture and view with the volume's
    /// full-resolution `dims`, `spacing` and extent (the shader reads through the page table).
    pub fn of_pool(
        dims: [usize; 3],
        spacing: [f64; 3],
        placement: crate::scene::placement::Placement,
        pool: &crate::volume::brick_pool::BrickPool,
        format: wgpu::TextureFormat,
    ) -> Self {
        Self {
            texture: pool.texture().clone(),
            view: pool.view.clone(),
            dims: dims.map(|d| u32::try_from(d).unwrap_or(u32::MAX)),
            spacing,
            extent_world: std::array::from_fn(|a| dims[a] as f64 * spacing[a]),
            placement,
            downsample: 1,
            format,
            value_per_texel: if format == wgpu::TextureFormat::R8Unorm {
                255.0
            } else {
                1.0
            },
            packing: TexelPacking::Single,
            unpack: [1.0, 0.0],
        }
    }
}

/// The volume's values as f32 at the resolution of a texture downsampled by `factor` (box
/// averages), non-finite voxels as the lowest finite value: what the texture holds, in data
/// units.
pub fn values_f32(volume: &Volume, factor: u32) -> Vec<f32> {
    let dims = volume.dims();
    let lo = volume.range()[0] as f32;
    match volume.data() {
        VoxelData::U8(v) => box_average(v, dims, factor),
        VoxelData::U16(v) => box_average(v, dims, factor),
        VoxelData::I16(v) => box_average(v, dims, factor),
        VoxelData::F32(v) if volume.nonfinite() == 0 => box_average(v, dims, factor),
        VoxelData::F32(v) => {
            let clean: Vec<f32> = v
                .iter()
                .map(|&x| if x.is_finite() { x } else { lo })
                .collect();
            box_average(&clean, dims, factor)
        }
    }
}

/// ceil(dims / factor) per axis.
pub fn reduced_dims(dims: [usize; 3], factor: u32) -> [usize; 3] {
    dims.map(|d| d.div_ceil(factor as usize))
}

/// The smallest factor ≥ 1 with every reduced dimension ≤ `max_dim` and the texture ≤
/// `max_bytes`; `None` if even one voxel does not fit.
pub fn downsample_factor(
    dims: [usize; 3],
    bytes_per_voxel: u64,
    max_dim: u64,
    max_bytes: u64,
) -> Option<u32> {
    let largest = dims.iter().copied().max()?;
    for factor in 1..=u32::try_from(largest).unwrap_or(u32::MAX) {
        let r = reduced_dims(dims, factor);
        let fits_dim = r.iter().all(|&d| d as u64 <= max_dim);
        let bytes = r
            .iter()
            .try_fold(bytes_per_voxel, |acc, &d| acc.checked_mul(d as u64));
        if fits_dim && bytes.is_some_and(|b| b <= max_bytes) {
            return Some(factor);
        }
    }
    None
}

/// A voxel type the box filter reads.
trait Scalar: Copy {
    fn to_f32(self) -> f32;
}
impl Scalar for u8 {
    fn to_f32(self) -> f32 {
        f32::from(self)
    }
}
impl Scalar for u16 {
    fn to_f32(self) -> f32 {
        f32::from(self)
    }
}
impl Scalar for i16 {
    fn to_f32(self) -> f32 {
        f32::from(self)
    }
}
impl Scalar for f32 {
    fn to_f32(self) -> f32 {
        self
    }
}

/// Box-averages `factor`³ blocks (partial blocks at the far edges average what they hold);
/// factor 1 converts to f32. x fastest.
fn box_average<T: Scalar>(values: &[T], dims: [usize; 3], factor: u32) -> Vec<f32> {
    if factor == 1 {
        return values.iter().map(|v| v.to_f32()).collect();
    }
    let f = factor as usize;
    let [ow, oh, od] = reduced_dims(dims, factor);
    let mut out = Vec::with_capacity(ow * oh * od);
    for oz in 0..od {
        for oy in 0..oh {
            for ox in 0..ow {
                let mut sum = 0.0f64;
                let mut count = 0u32;
                for z in oz * f..((oz + 1) * f).min(dims[2]) {
                    for y in oy * f..((oy + 1) * f).min(dims[1]) {
                        let row = (z * dims[1] + y) * dims[0];
                        for x in ox * f..((ox + 1) * f).min(dims[0]) {
                            sum += f64::from(values[row + x].to_f32());
                            count += 1;
                        }
                    }
                }
                out.push((sum / f64::from(count.max(1))) as f32);
            }
        }
    }
    out
}

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    bytemuck::cast_slice(values).to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factor_fits_dimension_and_bytes() {
        assert_eq!(downsample_factor([100, 50, 10], 4, 2048, u64::MAX), Some(1));
        assert_eq!(downsample_factor([300, 50, 10], 4, 256, u64::MAX), Some(2));
        assert_eq!(
            downsample_factor([64, 64, 64], 1, 2048, 16 * 16 * 16),
            Some(4)
        );
        assert_eq!(downsample_factor([4, 4, 4], 4, 2048, 2), None);
    }

    #[test]
    fn box_average_handles_partial_blocks() {
        let v: Vec<u8> = (0..27).collect();
        let out = box_average(&v, [3, 3, 3], 2);
        assert_eq!(out.len(), 8);
        // Block (0,0,0): x,y,z ∈ {0,1}: mean of 0,1,3,4,9,10,12,13 = 6.5.
        assert!((out[0] - 6.5).abs() < 1e-6);
        // The far corner holds one voxel, 26.
        assert!((out[7] - 26.0).abs() < 1e-6);
    }
}
