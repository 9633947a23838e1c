//! The composite of an offscreen frame into a host's render pass (`shaders/blit.wgsl`): the
//! frame, rendered at any resolution, fills a rect of the host's target, decoded to linear on
//! sRGB targets; outside the frame shows the background.

use bytemuck::{Pod, Zeroable};

use crate::shaders::BLIT;

/// The shader's `Blit` uniform block, field for field.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BlitUniforms {
    /// The rect's top-left corner, framebuffer pixels.
    pub origin_px: [f32; 2],
    /// The rect's size, framebuffer pixels.
    pub size_px: [f32; 2],
    /// Background colour as stored in the frame.
    pub background_rgb: [f32; 3],
    /// 1 when the target format is sRGB.
    pub srgb_target: u32,
}

/// The blit pipeline for one target format.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    srgb_target: bool,
}

/// What one rect's composite reads: its uniforms and the frame, bound together.
pub struct BlitBinding {
    uniforms: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
}

impl Blit {
    /// The pipeline writing into `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(BLIT.name),
            source: wgpu::ShaderSource::Wgsl(BLIT.source.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &layout_entries(),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipeline,
            layout,
            sampler,
            srgb_target: format.is_srgb(),
        }
    }

    /// The uniforms of a rect (`[x, y, width, height]`, framebuffer pixels) over `background`.
    pub fn uniforms(&self, rect_px: [f32; 4], background_rgb: [f32; 3]) -> BlitUniforms {
        BlitUniforms {
            origin_px: [rect_px[0], rect_px[1]],
            size_px: [rect_px[2], rect_px[3]],
            background_rgb,
            srgb_target: u32::from(self.srgb_target),
        }
    }

    /// Draws `binding`'s frame; does nothing before a frame was bound.
    pub fn draw(&self, render_pass: &mut wgpu::RenderPass<'_>, binding: &BlitBinding) {
        let Some(bind_group) = &binding.bind_group else {
            return;
        };
        render_pass.set_pipeline(&self.pipeline);
        render_pass.set_bind_group(0, bind_group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}

impl BlitBinding {
    /// A binding with its own uniform buffer and no frame yet.
    pub fn new(device: &wgpu::Device) -> Self {
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blit uniforms"),
            size: size_of::<BlitUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            uniforms,
            bind_group: None,
        }
    }

    /// Writes the rect's uniforms.
    pub fn write_uniforms(&self, queue: &wgpu::Queue, uniforms: &BlitUniforms) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(uniforms));
    }

    /// Binds `frame` (a view of the offscreen target).
    pub fn bind_frame(&mut self, device: &wgpu::Device, blit: &Blit, frame: &wgpu::TextureView) {
        self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &blit.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(frame),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&blit.sampler),
                },
            ],
        }));
    }

    /// Forgets the frame (after a failed one), so nothing stale is drawn.
    pub fn clear(&mut self) {
        self.bind_group = None;
    }

    /// Whether a frame is bound.
    pub fn has_frame(&self) -> bool {
        self.bind_group.is_some()
    }
}

/// The blit's bind group layout: its uniforms, the frame and the frame's sampler. A CPU test
/// compares it with the WGSL's bindings.
pub fn layout_entries() -> [wgpu::BindGroupLayoutEntry; 3] {
    [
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
        wgpu::BindGroupLayoutEntry {
            binding: 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: 2,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}
