//! The path tracer's compute pass (`shaders/raycast/pathtrace.wgsl`, [`crate::shaders::PATHTRACE`]):
//! its uniforms, its own bind group (group 3: the pass uniforms, the accumulation buffer and
//! the environment, at the ray caster's environment bindings) and one pipeline per
//! reconstruction and classification variant. Groups 0–2 are the ray caster's.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};

use crate::error::{RenderError, captured};
use crate::passes::light_volume::PassVariant;
use crate::passes::raycast_groups;
use crate::passes::uniform_block::uniform_block;

uniform_block! {
    /// `PathPass` of `shaders/raycast/pathtrace.wgsl`, field for field.
    #[repr(C)]
    #[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
    pub struct PathPassUniforms {
        /// The index of the dispatch's first sample per pixel.
        pub first_sample: u32,
        /// Paths per pixel in the dispatch.
        pub samples: u32,
        /// Scatterings before a path ends.
        pub max_bounces: u32,
        /// Seeds the frame's random numbers.
        pub seed: u32,
        /// Padding.
        pub pad_3: f32,
        /// |∇| (texel units per world unit) from which collisions scatter off a surface.
        pub surface_gradient: f32,
        /// The environment layer escaped paths read.
        pub environment_layer: f32,
        /// How far a surface scattering lifts the path off the surface, world units.
        pub surface_offset_world: f32,
        /// The band's first row.
        pub first_row: u32,
        /// The row after the band's last.
        pub end_row: u32,
        /// The environment importance tables' width, texels.
        pub environment_width: u32,
        /// Their height.
        pub environment_height: u32,
        /// The area light's centre, world space.
        pub light_position_world: [f32; 3],
        /// The area light's radius, world units.
        pub light_radius_world: f32,
        /// The area light's unit normal (facing the volume), world space.
        pub light_normal_world: [f32; 3],
        /// 1: the area light is on.
        pub light_on: u32,
        /// The area light's radiance, linear RGB.
        pub light_radiance: [f32; 3],
        /// Padding.
        pub pad_4: f32,
    }
}

/// The pass's group 3: the uniforms, the accumulation buffer (`vec4<f32>` per pixel: the
/// radiance summed, the paths counted), the resolved frame, the environment's layers and
/// their sampler, the majorant per brick and the environment's importance tables. A CPU test compares it with the WGSL's
/// bindings.
pub fn pass_layout_entries() -> [wgpu::BindGroupLayoutEntry; 7] {
    let compute = wgpu::ShaderStages::COMPUTE;
    [
        raycast_groups::buffer(0, compute, wgpu::BufferBindingType::Uniform),
        raycast_groups::buffer(
            1,
            compute,
            wgpu::BufferBindingType::Storage { read_only: false },
        ),
        wgpu::BindGroupLayoutEntry {
            binding: 2,
            visibility: compute,
            ty: wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: crate::passes::raycast::TARGET_FORMAT,
                view_dimension: wgpu::TextureViewDimension::D2,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: 3,
            visibility: compute,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2Array,
                multisampled: false,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: 4,
            visibility: compute,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: 5,
            visibility: compute,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D3,
                multisampled: false,
            },
            count: None,
        },
        raycast_groups::buffer(
            6,
            compute,
            wgpu::BufferBindingType::Storage { read_only: true },
        ),
    ]
}

/// The compiled module, the layouts and the pipelines made so far.
pub struct PathTracer {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    /// Group 3's layout.
    pub pass_layout: wgpu::BindGroupLayout,
    pipelines: HashMap<(PassVariant, bool), wgpu::ComputePipeline>,
}

impl PathTracer {
    /// Compiles the module; `shared` are the ray caster's layouts of groups 0–2.
    pub fn new(
        device: &wgpu::Device,
        [frame, volume, classification]: [&wgpu::BindGroupLayout; 3],
    ) -> Result<Self, RenderError> {
        let (pass_layout, layout, module) = captured(device, || {
            let pass_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("path trace pass"),
                entries: &pass_layout_entries(),
            });
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("path trace"),
                bind_group_layouts: &[
                    Some(frame),
                    Some(volume),
                    Some(classification),
                    Some(&pass_layout),
                ],
                immediate_size: 0,
            });
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(crate::shaders::PATHTRACE.name),
                source: wgpu::ShaderSource::Wgsl(crate::shaders::PATHTRACE.source.into()),
            });
            (pass_layout, layout, module)
        })
        .map_err(|e| RenderError::Params(format!("the path tracer failed: {e}")))?;
        Ok(Self {
            module,
            layout,
            pass_layout,
            pipelines: HashMap::new(),
        })
    }

    /// The tracing (`resolve` false) or resolving pipeline of `variant`, compiled on first
    /// use.
    pub fn pipeline(
        &mut self,
        device: &wgpu::Device,
        variant: PassVariant,
        resolve: bool,
    ) -> Result<wgpu::ComputePipeline, RenderError> {
        if let Some(p) = self.pipelines.get(&(variant, resolve)) {
            return Ok(p.clone());
        }
        let constants = variant.constants();
        let pipeline = captured(device, || {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(if resolve {
                    "path resolve"
                } else {
                    "path trace"
                }),
                layout: Some(&self.layout),
                module: &self.module,
                entry_point: Some(if resolve { "resolve" } else { "trace" }),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            })
        })
        .map_err(|e| RenderError::Params(format!("the path tracer's pipeline failed: {e}")))?;
        self.pipelines.insert((variant, resolve), pipeline.clone());
        Ok(pipeline)
    }
}
