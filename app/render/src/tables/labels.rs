//! A label map on the GPU: its labels as an `r16uint` 3D texture, and the label table — per
//! label its surface colour and opacity and whether the intensity TF shows inside it — as an
//! `rgba32float` texture of [`TABLE_WIDTH`] entries per row (`shaders/raycast/labels.wgsl`).

use voltf_core::labels::{LabelMap, MAX_LABEL};
use voltf_core::preset::LabelStyle;

use crate::error::RenderError;
use crate::tables::textures::upload_rgba32f;
use crate::volume::texture::upload_3d;

/// Entries per row of the label table's texture.
pub const TABLE_WIDTH: usize = 1024;

/// The labels' texture.
pub struct LabelTexture {
    /// A view of the `r16uint` texture.
    pub view: wgpu::TextureView,
    /// Its dimensions.
    pub dims: [u32; 3],
}

/// Uploads `map`'s labels.
pub fn upload_labels(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    map: &LabelMap,
) -> Result<LabelTexture, RenderError> {
    let dims = map.dims().map(|d| u32::try_from(d).unwrap_or(u32::MAX));
    let texture = upload_3d(
        device,
        queue,
        "labels",
        wgpu::TextureFormat::R16Uint,
        dims,
        2,
        bytemuck::cast_slice(map.labels()),
    )?;
    Ok(LabelTexture {
        view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
        dims,
    })
}

/// One label at a one-voxel placeholder (0: the background), bound when no map is drawn.
pub fn placeholder_labels(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
) -> Result<LabelTexture, RenderError> {
    let texture = upload_3d(
        device,
        queue,
        "labels placeholder",
        wgpu::TextureFormat::R16Uint,
        [1, 1, 1],
        2,
        &[0; 2],
    )?;
    Ok(LabelTexture {
        view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
        dims: [1, 1, 1],
    })
}

/// The label table and what the uniforms say of it.
pub struct LabelTable {
    /// Two entries per label: (rgb, opacity) and (shows the intensity, 0, 0, 0).
    pub view: wgpu::TextureView,
    /// Labels 0 to `count` − 1 have entries.
    pub count: u32,
    /// Some label shows the intensity TF, which is then drawn inside those labels only.
    pub restrict: bool,
    /// The labels that show it, ascending (the light passes depend on it).
    pub shown: Vec<u32>,
    /// Each label's surface opacity (0: none), from label 0 (the light passes depend on it).
    pub surface_alpha: Vec<f32>,
}

/// The table of `styles`: a visible label's surface, a hidden one's none; labels not listed
/// have no surface and do not show the intensity.
pub fn upload_table(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    styles: &[LabelStyle],
) -> Result<LabelTable, RenderError> {
    let count = styles
        .iter()
        .map(|s| s.label.min(MAX_LABEL) + 1)
        .max()
        .unwrap_or(1);
    let mut entries = vec![[0f32; 4]; 2 * count as usize];
    for style in styles {
        let l = style.label.min(MAX_LABEL) as usize;
        let [r, g, b] = style.rgb.map(|c| c.clamp(0.0, 1.0) as f32);
        let a = if style.visible {
            style.opacity.clamp(0.0, 1.0) as f32
        } else {
            0.0
        };
        entries[2 * l] = [r, g, b, a];
        entries[2 * l + 1] = [f32::from(u8::from(style.show_intensity)), 0.0, 0.0, 0.0];
    }
    let mut shown: Vec<u32> = styles
        .iter()
        .filter(|s| s.show_intensity)
        .map(|s| s.label)
        .collect();
    shown.sort_unstable();
    let surface_alpha = entries.iter().step_by(2).map(|e| e[3]).collect();
    Ok(LabelTable {
        view: table_view(device, queue, entries)?,
        count,
        restrict: !shown.is_empty(),
        shown,
        surface_alpha,
    })
}

/// An empty table (no label drawn), bound when no map is.
pub fn placeholder_table(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
) -> Result<LabelTable, RenderError> {
    Ok(LabelTable {
        view: table_view(device, queue, vec![[0.0; 4]; 2])?,
        count: 0,
        restrict: false,
        shown: Vec::new(),
        surface_alpha: Vec::new(),
    })
}

/// The entries as rows of [`TABLE_WIDTH`] (the last padded).
fn table_view(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut entries: Vec<[f32; 4]>,
) -> Result<wgpu::TextureView, RenderError> {
    let width = entries.len().min(TABLE_WIDTH);
    let rows = entries.len().div_ceil(width);
    entries.resize(width * rows, [0.0; 4]);
    let texture = upload_rgba32f(device, queue, "label table", &entries, width, rows)?;
    Ok(texture.create_view(&wgpu::TextureViewDescriptor::default()))
}

/// The label map and table a renderer binds (placeholders until set).
pub struct Labels {
    /// The map's texture, or the placeholder.
    pub texture: LabelTexture,
    /// The table, or the empty placeholder.
    pub table: LabelTable,
    /// Whether a map was set.
    pub set: bool,
    /// Per brick of the empty-space grid, whether the map holds a label boundary there (two
    /// labels within the brick and its one-voxel margin); `None` when the map's grid is not
    /// the volume texture's.
    pub boundaries: Option<Vec<bool>>,
}

impl Labels {
    /// The placeholders: no map.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Self, RenderError> {
        Ok(Self {
            texture: placeholder_labels(device, queue)?,
            table: placeholder_table(device, queue)?,
            set: false,
            boundaries: None,
        })
    }
}
