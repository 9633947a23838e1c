//! A multi-channel image's tables on the GPU: one 1D TF row per drawn channel in one n × C
//! texture, and one pre-integrated N × N block per channel stacked into an N × C·N texture
//! (`shaders/raycast/channels.wgsl` reads row i and block i for drawn channel i).

use voltf_core::occupancy::VisibleValues;
use voltf_core::preint::PreintTable;
use voltf_core::tf::Lut1d;

use crate::error::RenderError;
use crate::tables::textures::{self, TableTexture};

/// The stacked tables and each channel's value range.
pub struct ChannelTableTexture {
    /// The texture (its `range` is channel 0's).
    pub texture: TableTexture,
    /// Each drawn channel's data-value range, in texture order.
    pub ranges: Vec<[f64; 2]>,
}

/// Uploads one LUT row per channel; every LUT must have the same length.
pub fn upload_luts(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    luts: &[Lut1d],
) -> Result<ChannelTableTexture, RenderError> {
    let n = luts.first().map_or(0, Lut1d::len);
    if let Some(other) = luts.iter().find(|l| l.len() != n) {
        return Err(RenderError::Table {
            what: "channel LUTs",
            len: other.len(),
            why: format!("every channel's LUT must have {n} entries"),
        });
    }
    let rgba: Vec<[f32; 4]> = luts.iter().flat_map(|l| l.rgba.iter().copied()).collect();
    let texture = textures::upload_rgba32f(device, queue, "channel luts", &rgba, n, luts.len())?;
    Ok(ChannelTableTexture {
        texture: TableTexture {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            texture,
            range: luts.first().map_or([0.0, 1.0], |l| l.range),
            len: n,
        },
        ranges: luts.iter().map(|l| l.range).collect(),
    })
}

/// Uploads one pre-integrated block per channel; every table must have the same size.
pub fn upload_tables(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    tables: &[PreintTable],
) -> Result<ChannelTableTexture, RenderError> {
    let n = tables.first().map_or(0, |t| t.size);
    if let Some(other) = tables.iter().find(|t| t.size != n || t.rgba.len() != n * n) {
        return Err(RenderError::Table {
            what: "channel pre-integrated tables",
            len: other.size,
            why: format!("every channel's table must be {n} × {n}"),
        });
    }
    let rgba: Vec<[f32; 4]> = tables.iter().flat_map(|t| t.rgba.iter().copied()).collect();
    let texture = textures::upload_rgba32f(
        device,
        queue,
        "channel preint tables",
        &rgba,
        n,
        n * tables.len(),
    )?;
    Ok(ChannelTableTexture {
        texture: TableTexture {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            texture,
            range: tables.first().map_or([0.0, 1.0], |t| t.params.range),
            len: n,
        },
        ranges: tables.iter().map(|t| t.params.range).collect(),
    })
}

/// Each drawn channel's value range of its LUT row and of its table block, and what each
/// can colour (for empty-space skipping).
#[derive(Clone, Debug, Default)]
pub struct ChannelRanges {
    /// Each LUT row's value range.
    pub lut: Vec<[f64; 2]>,
    /// Each table block's value range.
    pub table: Vec<[f64; 2]>,
    /// What each LUT can colour.
    pub lut_visible: Vec<VisibleValues>,
    /// What each table can colour.
    pub table_visible: Vec<VisibleValues>,
}
