//! Precomputed gradients for the 2D TF and shading: central differences of the volume texture's
//! voxels (clamped at the border, as the shader's on-the-fly differences are), in texel units
//! per world unit, divided by their largest magnitude and stored as an `rgba16float` 3D texture
//! that the linear sampler filters (trilinear between voxel gradients).
//!
//! Against the on-the-fly central differences (six reconstructions of the scalar per sample)
//! this is one filtered fetch per sample for eight bytes per voxel of memory; which is faster
//! is measured in `docs/PERFORMANCE.md`.

use voltf_core::Volume;

use crate::error::RenderError;
use half::f16;

use crate::volume::empty_space::brick_voxels_for;
use crate::volume::texture::{VolumeTexture, upload_3d, values_f32};

/// The gradients on the GPU.
pub struct GradientTexture {
    /// The texture (`rgba16float`, the volume texture's dimensions; xyz the gradient / `scale`).
    pub texture: wgpu::Texture,
    /// A view of it.
    pub view: wgpu::TextureView,
    /// A sampled xyz times this is the gradient in texel units per world unit.
    pub scale: f32,
    /// The largest gradient magnitude the texture holds in each brick of
    /// [`brick_voxels_for`]³ texels widened by one (what trilinear samples inside it read), data
    /// units per world unit, x fastest: a trilinear blend of gradients is never longer than the
    /// longest of them, so it bounds the 2D TF's gradient axis for empty-space skipping.
    pub brick_max: Vec<f32>,
}

/// The central difference of `values` (x fastest, `dims`) at voxel (x, y, z), clamped at the
/// border, times `inv_two_spacing`.
fn central_difference(
    values: &[f32],
    dims: [usize; 3],
    inv_two_spacing: [f32; 3],
    [x, y, z]: [usize; 3],
) -> [f32; 3] {
    let [w, h, d] = dims;
    let at = |x: usize, y: usize, z: usize| values[(z * h + y) * w + x];
    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
    let (z0, z1) = (z.saturating_sub(1), (z + 1).min(d - 1));
    [
        (at(x1, y, z) - at(x0, y, z)) * inv_two_spacing[0],
        (at(x, y1, z) - at(x, y0, z)) * inv_two_spacing[1],
        (at(x, y, z1) - at(x, y, z0)) * inv_two_spacing[2],
    ]
}

/// Central differences of `values` (x fastest, `dims`), clamped at the border, times
/// `inv_two_spacing`: the gradient at every voxel centre.
pub fn central_differences(
    values: &[f32],
    dims: [usize; 3],
    inv_two_spacing: [f32; 3],
) -> Vec<[f32; 3]> {
    let [w, h, d] = dims;
    let mut out = Vec::with_capacity(w * h * d);
    for z in 0..d {
        for y in 0..h {
            for x in 0..w {
                out.push(central_difference(values, dims, inv_two_spacing, [x, y, z]));
            }
        }
    }
    out
}

/// Runs `f(z, slab)` over the z slices of `out` (`slice_len` entries each) on up to
/// `available_parallelism` threads.
fn for_each_slab<T: Send>(out: &mut [T], slice_len: usize, f: impl Fn(usize, &mut [T]) + Sync) {
    let depth = out.len() / slice_len.max(1);
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let per_thread = depth.div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        for (k, chunk) in out.chunks_mut(per_thread * slice_len).enumerate() {
            let f = &f;
            scope.spawn(move || {
                for (i, slab) in chunk.chunks_mut(slice_len).enumerate() {
                    f(k * per_thread + i, slab);
                }
            });
        }
    });
}

/// Computes the gradients of `volume` at the resolution of `like` and uploads them.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    volume: &Volume,
    like: &VolumeTexture,
) -> Result<GradientTexture, RenderError> {
    let dims = like.dims.map(|d| d as usize);
    let vpt = like.value_per_texel as f32;
    let texels: Vec<f32> = values_f32(volume, like.downsample)
        .into_iter()
        .map(|v| v / vpt)
        .collect();
    if texels.len() != dims[0] * dims[1] * dims[2] {
        return Err(RenderError::Volume {
            dims: volume.dims(),
            why: "it is not the volume this renderer was made for".to_owned(),
        });
    }
    let inv = like.spacing.map(|s| (0.5 / s) as f32);
    let [w, h, _] = dims;
    // Two passes over the slices, in parallel: the largest magnitude, then the normalized
    // half floats (no full-size f32 gradient buffer).
    let mut largest_per_slice = vec![0.0f32; dims[2]];
    for_each_slab(&mut largest_per_slice, 1, |z, slot| {
        let mut largest = 0.0f32;
        for y in 0..h {
            for x in 0..w {
                let g = central_difference(&texels, dims, inv, [x, y, z]);
                largest = largest.max(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            }
        }
        slot[0] = largest.sqrt();
    });
    let largest = largest_per_slice.into_iter().fold(0.0f32, f32::max);
    let scale = if largest > 0.0 && largest.is_finite() {
        largest
    } else {
        1.0
    };
    let mut halves = vec![0u16; 4 * texels.len()];
    for_each_slab(&mut halves, 4 * w * h, |z, slab| {
        for y in 0..h {
            for x in 0..w {
                let g = central_difference(&texels, dims, inv, [x, y, z]);
                let i = 4 * (y * w + x);
                slab[i] = f16::from_f32(g[0] / scale).to_bits();
                slab[i + 1] = f16::from_f32(g[1] / scale).to_bits();
                slab[i + 2] = f16::from_f32(g[2] / scale).to_bits();
            }
        }
    });
    let bytes: &[u8] = bytemuck::cast_slice(&halves);
    let texture = upload_3d(
        device,
        queue,
        "gradient volume",
        wgpu::TextureFormat::Rgba16Float,
        like.dims,
        8,
        bytes,
    )?;
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let brick_max = brick_max_magnitude(&halves, dims, scale * vpt);
    Ok(GradientTexture {
        texture,
        view,
        scale,
        brick_max,
    })
}

/// The largest magnitude of the stored half-float gradients (`rgba` per texel, x fastest) in
/// each brick widened by one texel, times `to_data_units`.
fn brick_max_magnitude(halves: &[u16], dims: [usize; 3], to_data_units: f32) -> Vec<f32> {
    use rayon::prelude::*;
    let [w, h, d] = dims;
    let brick = brick_voxels_for(dims);
    let counts = dims.map(|n| n.div_ceil(brick));
    let widened = |i: usize, n: usize| (i * brick).saturating_sub(1)..((i + 1) * brick + 1).min(n);
    let slab = counts[0] * counts[1];
    let mut out = vec![0.0f32; slab * counts[2]];
    out.par_chunks_mut(slab.max(1))
        .enumerate()
        .for_each(|(k, bricks)| {
            for j in 0..counts[1] {
                for i in 0..counts[0] {
                    let mut largest = 0.0f32;
                    for z in widened(k, d) {
                        for y in widened(j, h) {
                            for x in widened(i, w) {
                                let t = 4 * ((z * h + y) * w + x);
                                let [gx, gy, gz] =
                                    [0, 1, 2].map(|c| f16::from_bits(halves[t + c]).to_f32());
                                largest = largest.max(gx * gx + gy * gy + gz * gz);
                            }
                        }
                    }
                    bricks[j * counts[0] + i] = largest.sqrt() * to_data_units;
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn central_differences_of_a_ramp_are_its_slope() {
        // f = 3x + 2y − z on a 4 × 3 × 5 grid, spacing (1, 2, 0.5).
        let dims = [4, 3, 5];
        let spacing = [1.0f32, 2.0, 0.5];
        let mut values = Vec::new();
        for z in 0..5 {
            for y in 0..3 {
                for x in 0..4 {
                    values.push(
                        3.0 * x as f32 * spacing[0] + 2.0 * y as f32 * spacing[1]
                            - z as f32 * spacing[2],
                    );
                }
            }
        }
        let inv = spacing.map(|s| 0.5 / s);
        let g = central_differences(&values, dims, inv);
        // An interior voxel: exact.
        let interior = g[(2 * 3 + 1) * 4 + 1];
        for (got, want) in interior.iter().zip([3.0, 2.0, -1.0]) {
            assert!((got - want).abs() < 1e-5, "{interior:?}");
        }
        // A border voxel: the clamped difference spans one voxel, so half the slope.
        assert!((g[0][0] - 1.5).abs() < 1e-5, "{:?}", g[0]);
    }
}
