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
}

/// The pipeline and its bind group layout.
pub struct RaycastPipeline {
    /// Whether the volume is bound filterable with a linear sampler.
    pub filter_volume: bool,
    /// The volume's sampler: linear when `filter_volume`, else nearest (and unused).
    pub volume_sampler: wgpu::Sampler,
    /// Uniforms, the volume, the LUT, the pre-integrated table, the volume's sampler, the
    /// pre-classified volume and the 2D TF.
    pub bind_group_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// One full-screen-triangle pipeline per technique × shading, compiled on first use.
    pipelines: [Option<wgpu::RenderPipeline>; 2 * TECHNIQUE_COUNT],
}

impl RaycastPipeline {
    /// Compiles the shader for [`TARGET_FORMAT`] (the pipelines follow on first use);
    /// `filter_volume`:
    /// the volume texture is filterable (`r8unorm`) and is bound with a filtering sampler.
    pub fn new(device: &wgpu::Device, filter_volume: bool) -> Self {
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
                texture_entry(1, wgpu::TextureViewDimension::D3, filter_volume),
                texture_entry(2, wgpu::TextureViewDimension::D2, false),
                texture_entry(3, wgpu::TextureViewDimension::D2, false),
                texture_entry(5, wgpu::TextureViewDimension::D3, false),
                texture_entry(6, wgpu::TextureViewDimension::D2, false),
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(if filter_volume {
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
        let filter = if filter_volume {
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
        Self {
            filter_volume,
            volume_sampler,
            bind_group_layout,
            layout,
            module,
            pipelines: Default::default(),
        }
    }

    /// The pipeline specialized for `technique` (one of the `TECHNIQUE_*` constants) and
    /// shading on or off, compiled on first use. Both are WGSL override constants, so each
    /// pipeline holds only its own branches: lavapipe runs both sides of a branch on a uniform
    /// value, and a shader with every branch live ran post-classification about twice as
    /// slowly.
    pub fn pipeline(
        &mut self,
        device: &wgpu::Device,
        technique: u32,
        shading: bool,
    ) -> &wgpu::RenderPipeline {
        let slot = (technique as usize % TECHNIQUE_COUNT) * 2 + usize::from(shading);
        let (layout, module) = (&self.layout, &self.module);
        self.pipelines[slot].get_or_insert_with(|| {
            let constants = [
                ("TECHNIQUE", f64::from(technique)),
                ("SHADING", f64::from(u8::from(shading))),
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
