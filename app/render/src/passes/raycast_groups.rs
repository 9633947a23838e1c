//! The ray cast's bind group layouts, one per update rate (as rerun's `re_renderer` and wgpu's
//! shadow example separate theirs): group 0 changes per pass (the uniforms), group 1 per
//! volume, group 2 per table, group 3 per light grid and query. The light passes share groups
//! 0–2 and put their own outputs at group 3. A CPU test compares each with the WGSL's bindings.

/// The pass's uniform block.
pub const FRAME: u32 = 0;
/// The volume, its gradients, their samplers and the page table.
pub const VOLUME: u32 = 1;
/// The LUT, the pre-integrated table, the pre-classified volume, the 2D TF, the brick
/// distances and the label map with its table.
pub const CLASSIFICATION: u32 = 2;
/// The light and occlusion grids, the query buffer and the environment maps (the light
/// passes' own group there).
pub const LIGHTING: u32 = 3;

/// The light passes (compute) read what the fragment stage reads.
const STAGES: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT.union(wgpu::ShaderStages::COMPUTE);

/// A sampled texture at `binding`.
fn texture(
    binding: u32,
    view_dimension: wgpu::TextureViewDimension,
    sample_type: wgpu::TextureSampleType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: STAGES,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

/// A buffer of `ty` at `binding`, seen by `visibility`.
pub fn buffer(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A float texture, filterable or not.
fn float(filterable: bool) -> wgpu::TextureSampleType {
    wgpu::TextureSampleType::Float { filterable }
}

/// A read-only storage buffer.
const READ: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };

/// Group 0: the uniform block.
pub fn frame_entries() -> [wgpu::BindGroupLayoutEntry; 1] {
    [buffer(0, STAGES, wgpu::BufferBindingType::Uniform)]
}

/// Group 1: the volume, its sampler, the gradients, their sampler and the page table of a
/// bricked volume; `filterable`: the volume texture is filterable and bound with a filtering
/// sampler.
pub fn volume_entries(filterable: bool) -> [wgpu::BindGroupLayoutEntry; 5] {
    let sampler = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: STAGES,
        ty: wgpu::BindingType::Sampler(ty),
        count: None,
    };
    let volume_sampler = if filterable {
        wgpu::SamplerBindingType::Filtering
    } else {
        wgpu::SamplerBindingType::NonFiltering
    };
    [
        texture(0, wgpu::TextureViewDimension::D3, float(filterable)),
        sampler(1, volume_sampler),
        texture(2, wgpu::TextureViewDimension::D3, float(true)),
        sampler(3, wgpu::SamplerBindingType::Filtering),
        buffer(4, STAGES, READ),
    ]
}

/// Group 2: the LUT, the pre-integrated table, the pre-classified volume, the 2D TF, the
/// brick distances, the label map and its label table.
pub fn classification_entries() -> [wgpu::BindGroupLayoutEntry; 7] {
    [
        texture(0, wgpu::TextureViewDimension::D2, float(false)),
        texture(1, wgpu::TextureViewDimension::D2, float(false)),
        texture(2, wgpu::TextureViewDimension::D3, float(false)),
        texture(3, wgpu::TextureViewDimension::D2, float(false)),
        texture(
            4,
            wgpu::TextureViewDimension::D3,
            wgpu::TextureSampleType::Uint,
        ),
        texture(
            5,
            wgpu::TextureViewDimension::D3,
            wgpu::TextureSampleType::Uint,
        ),
        texture(6, wgpu::TextureViewDimension::D2, float(false)),
    ]
}

/// Group 3 of the ray cast: the light and occlusion grids (read by the fragment stage only),
/// the query buffer (written by query pipelines only), and the environment's pre-filtered
/// layers and their filtering sampler.
pub fn lighting_entries() -> [wgpu::BindGroupLayoutEntry; 5] {
    let fragment = wgpu::ShaderStages::FRAGMENT;
    [
        buffer(0, fragment, READ),
        buffer(1, fragment, READ),
        buffer(
            2,
            fragment,
            wgpu::BufferBindingType::Storage { read_only: false },
        ),
        wgpu::BindGroupLayoutEntry {
            visibility: fragment,
            ..texture(3, wgpu::TextureViewDimension::D2Array, float(true))
        },
        wgpu::BindGroupLayoutEntry {
            binding: 4,
            visibility: fragment,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}

/// The four layouts, made once per pipeline.
pub struct RaycastLayouts {
    /// Group 0 ([`frame_entries`]).
    pub frame: wgpu::BindGroupLayout,
    /// Group 1 ([`volume_entries`]).
    pub volume: wgpu::BindGroupLayout,
    /// Group 2 ([`classification_entries`]).
    pub classification: wgpu::BindGroupLayout,
    /// Group 3 ([`lighting_entries`]).
    pub lighting: wgpu::BindGroupLayout,
}

impl RaycastLayouts {
    /// Makes the layouts; `filterable` as in [`volume_entries`].
    pub fn new(device: &wgpu::Device, filterable: bool) -> Self {
        let make = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        Self {
            frame: make("raycast frame", &frame_entries()),
            volume: make("raycast volume", &volume_entries(filterable)),
            classification: make("raycast classification", &classification_entries()),
            lighting: make("raycast lighting", &lighting_entries()),
        }
    }

    /// The groups the light passes share, in order (groups 0–2).
    pub fn shared(&self) -> [&wgpu::BindGroupLayout; 3] {
        [&self.frame, &self.volume, &self.classification]
    }
}
