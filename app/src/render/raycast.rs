//! The ray-casting pass: `shaders/raycast.wgsl`, its uniform block and bind group layout.

use bytemuck::{Pod, Zeroable};

/// The WGSL source.
pub const RAYCAST_WGSL: &str = include_str!("../../../shaders/raycast.wgsl");

/// The colour format the pass renders into.
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The shader's `flags.x` for post-classification.
pub const TECHNIQUE_POST: u32 = 0;
/// The shader's `flags.x` for a pre-integrated table lookup (pre-integrated and iso).
pub const TECHNIQUE_TABLE: u32 = 1;
/// The shader's `flags.x` for the pre-classified RGBA volume.
pub const TECHNIQUE_PRE: u32 = 2;
/// The shader's `flags.x` for the 2D TF over (value, gradient magnitude).
pub const TECHNIQUE_TF2D: u32 = 3;
/// How many techniques the shader knows.
const TECHNIQUE_COUNT: usize = 4;

/// The shader's `Params`, field for field (std140-compatible: matrices and vec4s only).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct RaycastUniforms {
    /// Column-major `world_from_clip`.
    pub world_from_clip: [[f32; 4]; 4],
    /// Column-major `volume_from_world`.
    pub volume_from_world: [[f32; 4]; 4],
    /// rgb: background.
    pub background: [f32; 4],
    /// x, y: target size, pixels.
    pub viewport: [f32; 4],
    /// LUT scale, LUT offset, table scale, table offset (u = texel · scale + offset).
    pub value_map: [f32; 4],
    /// Step (world units), step / opacity unit distance, the most steps per ray.
    pub march: [f32; 4],
    /// Ambient, diffuse, specular, shininess.
    pub shading: [f32; 4],
    /// 1 / (2 · spacing) per axis, world units.
    pub inv_two_spacing: [f32; 4],
    /// 2D TF: value scale, value offset, gradient-magnitude scale, gradient-magnitude offset.
    pub tf2d_map: [f32; 4],
    /// Technique, shading on, jitter on, the sampler filters the volume.
    pub flags: [u32; 4],
    /// The clip box's minimum corner, volume space.
    pub clip_lo: [f32; 4],
    /// The clip box's maximum corner, volume space.
    pub clip_hi: [f32; 4],
    /// xyz: the eye, world space; w: the world size of a pixel at unit distance.
    pub eye_world: [f32; 4],
    /// xyz: the volume box's world extent; w: the outline width in pixels (0: none).
    pub extent_world: [f32; 4],
    /// rgb: the outline colour.
    pub outline: [f32; 4],
    /// xyz: unit vector towards the light, world space; w: 1 fixed light, 0 headlight.
    pub light: [f32; 4],
    /// Up to four iso values in texel units, for shading at the iso crossing.
    pub iso_values: [f32; 4],
    /// Iso value count, filter, the tricubic filter uses the sampler, unused.
    pub flags2: [u32; 4],
    /// x: the gradient texture's scale (texel units per world unit per sampled unit).
    pub gradient_map: [f32; 4],
}

/// The shader's `FILTER` override for trilinear reconstruction.
pub const FILTER_TRILINEAR: u32 = 0;
/// The shader's `FILTER` override for the tricubic B-spline.
pub const FILTER_TRICUBIC: u32 = 1;

/// The pipeline and its bind group layout.
pub struct RaycastPipeline {
    /// Whether the volume is bound filterable with a linear sampler (`r8unorm`; `r32float` is
    /// not filterable without an optional feature).
    pub filterable: bool,
    /// The volume's sampler: linear when `filterable`, else nearest (and unused).
    pub volume_sampler: wgpu::Sampler,
    /// The gradient texture's linear sampler.
    pub gradient_sampler: wgpu::Sampler,
    /// Uniforms, the volume, the LUT, the pre-integrated table, the volume's sampler, the
    /// pre-classified volume and the 2D TF.
    pub bind_group_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// One full-screen-triangle pipeline per technique × shading × filter × gradient source,
    /// compiled on first use.
    pipelines: [Option<wgpu::RenderPipeline>; 8 * TECHNIQUE_COUNT],
}

impl RaycastPipeline {
    /// Compiles the shader for [`TARGET_FORMAT`] (the pipelines follow on first use);
    /// `filterable`:
    /// the volume texture is filterable (`r8unorm`) and is bound with a filtering sampler.
    pub fn new(device: &wgpu::Device, filterable: bool) -> Self {
        let texture_entry = |binding, view_dimension, filterable| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable },
                view_dimension,
                multisampled: false,
            },
            count: None,
        };
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("raycast"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                texture_entry(1, wgpu::TextureViewDimension::D3, filterable),
                texture_entry(2, wgpu::TextureViewDimension::D2, false),
                texture_entry(3, wgpu::TextureViewDimension::D2, false),
                texture_entry(5, wgpu::TextureViewDimension::D3, false),
                texture_entry(6, wgpu::TextureViewDimension::D2, false),
                texture_entry(7, wgpu::TextureViewDimension::D3, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 8,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(if filterable {
                        wgpu::SamplerBindingType::Filtering
                    } else {
                        wgpu::SamplerBindingType::NonFiltering
                    }),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("raycast"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("raycast.wgsl"),
            source: wgpu::ShaderSource::Wgsl(RAYCAST_WGSL.into()),
        });
        let filter = if filterable {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        };
        let volume_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("volume"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: filter,
            min_filter: filter,
            ..Default::default()
        });
        let gradient_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gradients"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            filterable,
            volume_sampler,
            gradient_sampler,
            bind_group_layout,
            layout,
            module,
            pipelines: Default::default(),
        }
    }

    /// The pipeline specialized for `technique` (one of the `TECHNIQUE_*` constants), shading
    /// on or off, `filter` (`FILTER_*`) and the gradient source (the precomputed texture or
    /// central differences), compiled on first use. All are WGSL override
    /// constants, so each
    /// pipeline holds only its own branches: lavapipe runs both sides of a branch on a uniform
    /// value, and a shader with every branch live ran post-classification about twice as
    /// slowly.
    pub fn pipeline(
        &mut self,
        device: &wgpu::Device,
        technique: u32,
        shading: bool,
        filter: u32,
        gradient_texture: bool,
    ) -> &wgpu::RenderPipeline {
        let slot = (((technique as usize % TECHNIQUE_COUNT) * 2 + usize::from(shading)) * 2
            + usize::from(filter == FILTER_TRICUBIC))
            * 2
            + usize::from(gradient_texture);
        let (layout, module) = (&self.layout, &self.module);
        self.pipelines[slot].get_or_insert_with(|| {
            let constants = [
                ("TECHNIQUE", f64::from(technique)),
                ("SHADING", f64::from(u8::from(shading))),
                ("FILTER", f64::from(filter)),
                ("GRADIENT_TEXTURE", f64::from(u8::from(gradient_texture))),
            ];
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("raycast"),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    targets: &[Some(wgpu::ColorTargetState {
                        format: TARGET_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        })
    }
}
