//! The 1D TF's second row: its opacities corrected for the frame's step, `1 − (1 − a)^e` with
//! e = step / opacity unit distance (Engel & Ertl, EG 2002 STAR, §4: opacity correction), so
//! post-classified samples interpolate corrected opacities and the shader takes no `pow` per
//! sample (about a third of a post-classified frame on lavapipe). Row 0 keeps the TF as it is,
//! for the intensity projections and the light passes.

/// Row 1 of the LUT texture for `exponent`: the colours of `rgba`, and each opacity corrected
/// as the shader's `opacity_corrected` corrects it (clamped to [0, 1], exactly 1 from a ≥ 1).
pub fn corrected_row(rgba: &[[f32; 4]], exponent: f32) -> Vec<[f32; 4]> {
    rgba.iter()
        .map(|&[r, g, b, a]| {
            let a = a.clamp(0.0, 1.0);
            let alpha = if a >= 1.0 {
                1.0
            } else {
                1.0 - (1.0 - a).powf(exponent)
            };
            [r, g, b, alpha]
        })
        .collect()
}

/// The TF whose corrected row a LUT texture holds, and the exponent it was corrected for.
pub struct CorrectedLut {
    rgba: Vec<[f32; 4]>,
    exponent: Option<f32>,
}

impl CorrectedLut {
    /// For a LUT texture just uploaded from `rgba` (its row 1 not yet corrected).
    pub fn new(rgba: Vec<[f32; 4]>) -> Self {
        Self {
            rgba,
            exponent: None,
        }
    }

    /// Writes row 1 of `texture` (the LUT's, `rgba.len()` × 2) for `exponent`, unless it
    /// holds that exponent's row already.
    pub fn update(&mut self, queue: &wgpu::Queue, texture: &wgpu::Texture, exponent: f32) {
        if self.exponent == Some(exponent) {
            return;
        }
        let row = corrected_row(&self.rgba, exponent);
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y: 1, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&row),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: None,
                rows_per_image: None,
            },
            wgpu::Extent3d {
                width: u32::try_from(row.len()).unwrap_or(u32::MAX),
                height: 1,
                depth_or_array_layers: 1,
            },
        );
        self.exponent = Some(exponent);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[expect(clippy::float_cmp, reason = "exact values by construction")]
    fn corrects_opacities_and_keeps_colours() {
        let row = corrected_row(
            &[[0.1, 0.2, 0.3, 0.75], [1.0, 1.0, 1.0, 1.2], [0.0; 4]],
            0.5,
        );
        // 1 − √(1 − 0.75) = 0.5.
        assert_eq!(row[0], [0.1, 0.2, 0.3, 0.5]);
        assert_eq!(row[1][3], 1.0);
        assert_eq!(row[2][3], 0.0);
        // e = 2: 1 − 0.25² = 0.9375.
        assert_eq!(corrected_row(&[[0.0, 0.0, 0.0, 0.75]], 2.0)[0][3], 0.9375);
    }
}
