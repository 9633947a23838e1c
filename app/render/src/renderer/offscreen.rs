//! An offscreen `rgba8unorm` target and its read-back to tightly packed RGBA8 rows.

use crate::error::RenderError;
use crate::error::captured;
use crate::passes::raycast::TARGET_FORMAT;

/// A rendered frame: RGBA8, rows from the top, `size[0] · 4` bytes per row.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width and height, pixels.
    pub size: [u32; 2],
    /// The pixels.
    pub rgba8: Vec<u8>,
}

impl Image {
    /// The pixel at column `x`, row `y` from the top.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y as usize) * (self.size[0] as usize) + x as usize) * 4;
        [
            self.rgba8[i],
            self.rgba8[i + 1],
            self.rgba8[i + 2],
            self.rgba8[i + 3],
        ]
    }
}

/// A colour target with a read-back buffer, reused while the size stays.
pub struct OffscreenTarget {
    /// The colour texture.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
    /// The read-back buffer (rows padded to 256 bytes).
    readback: wgpu::Buffer,
    /// Width and height, pixels.
    pub size: [u32; 2],
    padded_row_bytes: u32,
}

impl OffscreenTarget {
    /// A target of `size` pixels.
    pub fn new(device: &wgpu::Device, size: [u32; 2]) -> Result<Self, RenderError> {
        let max = device.limits().max_texture_dimension_2d;
        if size[0] == 0 || size[1] == 0 || size[0] > max || size[1] > max {
            return Err(RenderError::Params(format!(
                "image size {}×{} px is outside 1..={max} per side",
                size[0], size[1]
            )));
        }
        let padded_row_bytes = (size[0] * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let readback_bytes = u64::from(padded_row_bytes) * u64::from(size[1]);
        let max_buffer = device.limits().max_buffer_size;
        if readback_bytes > max_buffer {
            return Err(RenderError::Params(format!(
                "image size {}×{} px needs a {readback_bytes}-byte read-back buffer; the device \
                 allows {max_buffer}",
                size[0], size[1]
            )));
        }
        let create = || {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("offscreen frame"),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: TARGET_FORMAT,
                // Storage: the path tracer resolves its average into it.
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::STORAGE_BINDING,
                view_formats: &[],
            });
            let readback = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("offscreen readback"),
                size: readback_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            (texture, readback)
        };
        let (texture, readback) = captured(device, create).map_err(|e| {
            RenderError::Params(format!(
                "the device refused a {}×{} px target: {e}",
                size[0], size[1]
            ))
        })?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Self {
            texture,
            view,
            readback,
            size,
            padded_row_bytes,
        })
    }

    /// Records the copy of the texture into the read-back buffer.
    pub fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row_bytes),
                    rows_per_image: Some(self.size[1]),
                },
            },
            wgpu::Extent3d {
                width: self.size[0],
                height: self.size[1],
                depth_or_array_layers: 1,
            },
        );
    }

    /// Maps the read-back buffer after the copy was submitted, waits (software adapters can be
    /// slow, so without a timeout) and returns the tight rows.
    pub fn read(&self, device: &wgpu::Device) -> Result<Image, RenderError> {
        let slice = self.readback.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            let _ = sender.send(result);
        });
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        match receiver.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(RenderError::Readback(e.to_string())),
            Err(e) => return Err(RenderError::Readback(e.to_string())),
        }
        let row_bytes = self.size[0] as usize * 4;
        let mut rgba8 = Vec::with_capacity(row_bytes * self.size[1] as usize);
        {
            let mapped = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in mapped.chunks_exact(self.padded_row_bytes as usize) {
                rgba8.extend_from_slice(&row[..row_bytes]);
            }
        }
        self.readback.unmap();
        Ok(Image {
            size: self.size,
            rgba8,
        })
    }
}
