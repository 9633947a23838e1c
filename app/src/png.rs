//! The one PNG encoder of the app: RGBA8 pixels (rows from the top) to PNG bytes, and written
//! atomically to a file.

use std::path::Path;

use anyhow::Context as _;

/// Encodes `rgba8` (`size[0] · size[1] · 4` bytes, rows from the top) as an RGBA8 PNG.
pub fn encode_rgba8(size: [u32; 2], rgba8: &[u8]) -> anyhow::Result<Vec<u8>> {
    use image::ImageEncoder as _;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes).write_image(
        rgba8,
        size[0],
        size[1],
        image::ExtendedColorType::Rgba8,
    )?;
    Ok(bytes)
}

/// Encodes `rgba8` and writes it to `path` atomically.
pub fn write_rgba8(path: &Path, size: [u32; 2], rgba8: &[u8]) -> anyhow::Result<()> {
    let png = encode_rgba8(size, rgba8)
        .with_context(|| format!("{}: cannot encode PNG", path.display()))?;
    Ok(voltf_core::atomic_write::write_bytes(path, &png)?)
}
