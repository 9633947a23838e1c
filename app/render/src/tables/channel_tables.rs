//! A multi-channel image's tables on the GPU: one 1D TF row per drawn channel in one n × C
//! texture, one pre-integrated N × N block per channel stacked into an N × C·N texture, and
//! one W × H 2D TF block per channel stacked into a W × C·H texture
//! (`shaders/raycast/channels.wgsl` reads row i and block i for drawn channel i).

use voltf_core::occupancy::VisibleValues;
use voltf_core::preint::PreintTable;
use voltf_core::tf::Lut1d;
use voltf_core::tf::two_d::Axis;

use crate::error::RenderError;
use crate::scene::channel_recipe::{ChannelAxis, ChannelTf2d};
use crate::tables::textures::{self, TableTexture, Tf2dTexture};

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

/// Uploads one 2D TF block per channel (a transparent block for a channel its 1D TF
/// classifies); every table of the same width and height, one layer or (third-axis windows)
/// the most layers any has. Each block holds that many layers, stacked; a one-layer table fills
/// the first. The texture's ranges are the first 2D TF's.
pub fn upload_tf2d(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    tables: &[Option<ChannelTf2d>],
) -> Result<Tf2dTexture, RenderError> {
    let Some(first) = tables.iter().flatten().next() else {
        return Err(RenderError::MissingTable("a channel's 2D TF"));
    };
    let (w, h) = (first.table.width, first.table.height);
    let layers = tables
        .iter()
        .flatten()
        .map(|t| t.table.depth)
        .max()
        .unwrap_or(1);
    if let Some(other) = tables.iter().flatten().find(|t| {
        t.table.width != w
            || t.table.height != h
            || (t.table.depth != 1 && t.table.depth != layers)
            || t.table.rgba.len() != w * h * t.table.depth
    }) {
        return Err(RenderError::Table {
            what: "channel 2D TFs",
            len: other.table.width,
            why: format!(
                "every channel's 2D TF must be {w} × {h}, in one layer or {layers} layers"
            ),
        });
    }
    let block = w * h * layers;
    let mut rgba = Vec::with_capacity(block * tables.len());
    for table in tables {
        let start = rgba.len();
        if let Some(t) = table {
            rgba.extend_from_slice(&t.table.rgba);
        }
        rgba.resize(start + block, [0.0; 4]);
    }
    let texture = textures::upload_rgba32f(
        device,
        queue,
        "channel 2D TFs",
        &rgba,
        w,
        h * layers * tables.len(),
    )?;
    Ok(Tf2dTexture {
        view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
        texture,
        value_range: first.table.domain.value,
        gradient_range: first.table.domain.gradient,
        axis: Axis::GradientMagnitude,
        third: None,
        third_range: [0.0, 1.0],
        layers,
    })
}

/// One drawn channel's 2D TF as the uniforms map it: its value and vertical ranges and axis.
#[derive(Clone, Copy, Debug)]
pub struct ChannelTf2dMap {
    /// The value axis's data range.
    pub value: [f64; 2],
    /// The vertical axis's range (its field's units).
    pub vertical: [f64; 2],
    /// What the vertical axis reads.
    pub axis: ChannelAxis,
    /// What the third axis reads and its range, when the table has layers over it.
    pub third: Option<(ChannelAxis, [f64; 2])>,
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
    /// Each channel's 2D TF mapping (`None`: its 1D TF classifies it); empty without 2D TFs.
    pub tf2d: Vec<Option<ChannelTf2dMap>>,
    /// What each channel's 2D TF (else its 1D TF) can colour, by value.
    pub tf2d_visible: Vec<VisibleValues>,
}
