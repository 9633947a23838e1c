//! The classification tables as `rgba32float` textures: the 1D TF as an n × 2 texture (row 1:
//! its opacities corrected for the step, [`super::corrected_lut`]) and the
//! pre-integrated table as an N × N texture (x = front index, y = back index). The shader reads
//! them with `textureLoad` and interpolates between texel centres itself, because
//! `rgba32float` is not filterable without an optional feature.

use voltf_core::preint::PreintTable;
use voltf_core::tf::two_d::Axis;
use voltf_core::tf::{Lut1d, Table2d};

use crate::error::RenderError;
use crate::error::captured;

/// A table on the GPU with the value range its texel centres span.
pub struct TableTexture {
    /// The texture.
    pub texture: wgpu::Texture,
    /// A view of it.
    pub view: wgpu::TextureView,
    /// The data-value range [lo, hi] (texel k at lo + (hi − lo)(k + ½)/n).
    pub range: [f64; 2],
    /// Entries along one side.
    pub len: usize,
}

/// Uploads a 1D TF table (non-premultiplied RGBA) as row 0 and row 1 (row 1 until
/// [`super::corrected_lut::CorrectedLut::update`] corrects it).
pub fn upload_lut(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    lut: &Lut1d,
) -> Result<TableTexture, RenderError> {
    let rows = [lut.rgba.as_slice(), lut.rgba.as_slice()].concat();
    let texture = upload_rgba32f(device, queue, "tf lut", &rows, lut.len(), 2)?;
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(TableTexture {
        texture,
        view,
        range: lut.range,
        len: lut.len(),
    })
}

/// Uploads a pre-integrated table (premultiplied RGBA, entry (i, j) at j·N + i).
pub fn upload_preint(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    table: &PreintTable,
) -> Result<TableTexture, RenderError> {
    let n = table.size;
    if table.rgba.len() != n * n {
        return Err(RenderError::Table {
            what: "pre-integrated table",
            len: n,
            why: format!("holds {} entries, not N² = {}", table.rgba.len(), n * n),
        });
    }
    let texture = upload_rgba32f(device, queue, "preint table", &table.rgba, n, n)?;
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(TableTexture {
        texture,
        view,
        range: table.params.range,
        len: n,
    })
}

/// A rasterized 2D TF on the GPU with the plane it spans.
pub struct Tf2dTexture {
    /// The texture (x = value, y = gradient magnitude).
    pub texture: wgpu::Texture,
    /// A view of it.
    pub view: wgpu::TextureView,
    /// [lo, hi] data values of the x axis.
    pub value_range: [f64; 2],
    /// [lo, hi] of the y axis, in its field's data units (gradient magnitudes in data units
    /// per world unit, f″ per world unit², or another channel's values).
    pub gradient_range: [f64; 2],
    /// What the y axis measures.
    pub axis: Axis,
    /// What the layers measure (`None`: one layer).
    pub third: Option<Axis>,
    /// [lo, hi] of the layers' axis.
    pub third_range: [f64; 2],
    /// Layers, stacked vertically (the texture is width × height · layers).
    pub layers: usize,
}

/// Uploads a rasterized 2D TF (non-premultiplied RGBA, entry (i, j, k) at (k·height + j)·width
/// + i: the layers stacked vertically).
pub fn upload_tf2d(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    table: &Table2d,
) -> Result<Tf2dTexture, RenderError> {
    if table.rgba.len() != table.width * table.height * table.depth {
        return Err(RenderError::Table {
            what: "2D TF table",
            len: table.width,
            why: format!(
                "holds {} entries, not {} × {} × {}",
                table.rgba.len(),
                table.width,
                table.height,
                table.depth
            ),
        });
    }
    let texture = upload_rgba32f(
        device,
        queue,
        "2D TF table",
        &table.rgba,
        table.width,
        table.height * table.depth,
    )?;
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(Tf2dTexture {
        texture,
        view,
        value_range: table.domain.value,
        gradient_range: table.domain.gradient,
        axis: table.axis,
        third: table.third,
        third_range: table.third_range,
        layers: table.depth,
    })
}

/// A 1 × 1 transparent placeholder, bound where no table has been set yet.
pub fn placeholder(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
) -> Result<TableTexture, RenderError> {
    let texture = upload_rgba32f(device, queue, "placeholder table", &[[0.0; 4]], 1, 1)?;
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(TableTexture {
        texture,
        view,
        range: [0.0, 1.0],
        len: 1,
    })
}

/// An `rgba32float` texture of `width` × `height` entries, rows in order.
pub fn upload_rgba32f(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    what: &'static str,
    rgba: &[[f32; 4]],
    width: usize,
    height: usize,
) -> Result<wgpu::Texture, RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    let err = |why: String| RenderError::Table {
        what,
        len: width,
        why,
    };
    if width == 0 || height == 0 {
        return Err(err("it is empty".to_owned()));
    }
    let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(err("too large".to_owned()));
    };
    if w > max || h > max {
        return Err(err(format!("the device allows {max} texels per side")));
    }
    let upload = || {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(what),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(rgba),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 16),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        texture
    };
    captured(device, upload).map_err(|e| err(format!("the device refused the texture: {e}")))
}
