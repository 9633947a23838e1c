//! Pre-classification (§2.2 of the report): every voxel classified to RGBA on the CPU with the
//! 1D TF, stored as an `rgba8unorm` 3D texture and filtered afterwards. Cheap, but it cannot
//! reproduce TF detail between voxel values (thin peaks vanish) — which is what the workbench
//! shows next to the other techniques.
//!
//! Colours are stored premultiplied by the TF opacity (opacity-weighted, so filtering does not
//! bleed the colour of transparent voxels into opaque ones); the shader divides the filtered
//! colour by the filtered opacity, then applies the opacity correction for its step.

use voltf_core::Volume;
use voltf_core::tf::Lut1d;

use crate::error::RenderError;
use crate::volume::texture::{VolumeTexture, upload_3d, values_f32};

/// The classified volume on the GPU.
pub struct ClassifiedTexture {
    /// The texture (`rgba8unorm`, the volume texture's dimensions).
    pub texture: wgpu::Texture,
    /// A view of it.
    pub view: wgpu::TextureView,
}

/// The 1D TF at data value `x`: linear between texel centres, clamped at the ends (the
/// renderer's convention).
pub fn lut_at(lut: &Lut1d, x: f64) -> [f32; 4] {
    let n = lut.len();
    let [lo, hi] = lut.range;
    let f = (((x - lo) / (hi - lo)) * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
    let k0 = f.floor() as usize;
    let k1 = (k0 + 1).min(n - 1);
    let w = (f - k0 as f64) as f32;
    let (a, b) = (lut.rgba[k0], lut.rgba[k1]);
    [0, 1, 2, 3].map(|c| a[c] + (b[c] - a[c]) * w)
}

/// Classifies `volume` (at the resolution of `like`) with `lut` to premultiplied RGBA8.
pub fn classify(volume: &Volume, like: &VolumeTexture, lut: &Lut1d) -> Vec<u8> {
    let level = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    values_f32(volume, like.downsample)
        .into_iter()
        .flat_map(|x| {
            let [r, g, b, a] = lut_at(lut, f64::from(x));
            let a = a.clamp(0.0, 1.0);
            [level(r * a), level(g * a), level(b * a), level(a)]
        })
        .collect()
}

/// Classifies and uploads.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    volume: &Volume,
    like: &VolumeTexture,
    lut: &Lut1d,
) -> Result<ClassifiedTexture, RenderError> {
    if lut.is_empty() {
        return Err(RenderError::Table {
            what: "the 1D TF",
            len: 0,
            why: "it is empty".to_owned(),
        });
    }
    let bytes = classify(volume, like, lut);
    upload_rgba8(device, queue, like.dims, &bytes)
}

/// A 3D `rgba8unorm` texture of `dims` filled with `bytes` (x fastest).
pub fn upload_rgba8(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    dims: [u32; 3],
    bytes: &[u8],
) -> Result<ClassifiedTexture, RenderError> {
    let texture = upload_3d(
        device,
        queue,
        "pre-classified volume",
        wgpu::TextureFormat::Rgba8Unorm,
        dims,
        4,
        bytes,
    )?;
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(ClassifiedTexture { texture, view })
}

#[cfg(test)]
#[expect(clippy::float_cmp, reason = "the values are exact in binary")]
mod tests {
    use super::*;

    #[test]
    fn lut_at_interpolates_between_texel_centres() {
        let lut = Lut1d {
            range: [0.0, 4.0],
            rgba: vec![[0.0; 4], [1.0; 4]],
        };
        // Centres at 1 and 3.
        assert_eq!(lut_at(&lut, 0.0), [0.0; 4]);
        assert_eq!(lut_at(&lut, 2.0), [0.5; 4]);
        assert_eq!(lut_at(&lut, 5.0), [1.0; 4]);
    }
}
