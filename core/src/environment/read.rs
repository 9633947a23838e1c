//! Reading an equirectangular environment from a Radiance `.hdr` (linear radiance) or a PNG
//! (sRGB-encoded, 8 or 16 bits; turned linear) with the `image` crate, bounded: the size the
//! header claims must be one the file's bytes can hold before anything is decoded.

use std::path::Path;

use image::{DynamicImage, ImageFormat, ImageReader};

use crate::environment::error::EnvironmentError;
use crate::environment::map::EnvironmentMap;

/// The widest map read, texels (8K × 4K: the pre-filter resamples every map to 256 × 128,
/// so more detail is not seen, and a larger map would take gigabytes once decoded).
pub const MAX_WIDTH: u32 = 8192;
/// The tallest map read, texels.
pub const MAX_HEIGHT: u32 = 4096;

/// The most texels a byte of PNG can expand to (deflate's 1032:1, at one byte per texel).
const PNG_TEXELS_PER_BYTE: u64 = 1032;
/// The most texels a byte of a Radiance file can expand to (the old run-length encoding repeats
/// a texel 255 << 8 times in 4 bytes; 1400 bounds it).
const HDR_TEXELS_PER_BYTE: u64 = 1400;

/// Reads the environment at `path`.
pub fn read(path: &Path) -> Result<EnvironmentMap, EnvironmentError> {
    let fail = |problem: String| EnvironmentError::File {
        path: path.display().to_string(),
        problem,
    };
    let file_len = std::fs::metadata(path)
        .map_err(|e| fail(format!("cannot read the file: {e}")))?
        .len();
    let open = || -> Result<ImageReader<_>, EnvironmentError> {
        let reader = ImageReader::open(path)
            .map_err(|e| fail(format!("cannot read the file: {e}")))?
            .with_guessed_format()
            .map_err(|e| fail(format!("cannot read the file: {e}")))?;
        Ok(reader)
    };
    let reader = open()?;
    let format = reader.format();
    let per_byte = match format {
        Some(ImageFormat::Png) => PNG_TEXELS_PER_BYTE,
        Some(ImageFormat::Hdr) => HDR_TEXELS_PER_BYTE,
        _ => {
            return Err(fail(
                "not a Radiance .hdr or PNG image (environment maps are equirectangular \
                 .hdr or .png files)"
                    .into(),
            ));
        }
    };
    let (width, height) = reader
        .into_dimensions()
        .map_err(|e| fail(format!("bad header: {e}")))?;
    if width < 2 || height < 1 || width > MAX_WIDTH || height > MAX_HEIGHT {
        return Err(fail(format!(
            "{width} × {height} texels: an environment map has 2 × 1 to {MAX_WIDTH} × \
             {MAX_HEIGHT}"
        )));
    }
    let texels = u64::from(width) * u64::from(height);
    if texels > file_len.saturating_mul(per_byte) + 4096 {
        return Err(fail(format!(
            "the header claims {width} × {height} texels, more than its {file_len} bytes can \
             hold"
        )));
    }
    let mut reader = open()?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_WIDTH);
    limits.max_image_height = Some(MAX_HEIGHT);
    limits.max_alloc = Some(1 << 30);
    reader.limits(limits);
    let image = reader
        .decode()
        .map_err(|e| fail(format!("cannot decode: {e}")))?;
    let linear = !matches!(format, Some(ImageFormat::Png));
    let texels = rgb_texels(&image, linear);
    EnvironmentMap::new(width as usize, height as usize, texels).map_err(|e| fail(e.to_string()))
}

/// The image's texels as linear RGB: as they are when `linear`, else decoded from sRGB.
fn rgb_texels(image: &DynamicImage, linear: bool) -> Vec<[f32; 3]> {
    // A Radiance image is RGB f32 already: no second copy of it.
    let converted;
    let rgb = match image {
        DynamicImage::ImageRgb32F(rgb) => rgb,
        other => {
            converted = other.to_rgb32f();
            &converted
        }
    };
    rgb.pixels()
        .map(|p| if linear { p.0 } else { p.0.map(srgb_to_linear) })
        .collect()
}

/// The sRGB transfer function's inverse (IEC 61966-2-1).
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
