//! Path-traced frames ([`Renderer::render_path_traced`]): the path tracer's compute pass
//! ([`crate::passes::path_trace`]) run a few paths per pixel per submission into an
//! accumulation buffer, then averaged. Classification, reconstruction, the clip box and planes
//! and the environment are the ray caster's.

use crate::error::{RenderError, captured};
use crate::passes::light_volume::PassVariant;
use crate::passes::path_trace::{PathPassUniforms, PathTracer};
use crate::passes::raycast::Classification;
use crate::renderer::Renderer;
use crate::renderer::offscreen::Image;
use crate::scene::params::{EnvironmentParams, Filter, RenderParams};
use voltf_core::preset::Technique;

/// Paths per pixel per submission: bounded work per submission on slow devices.
const SAMPLES_PER_DISPATCH: u32 = 4;

/// Opacity is capped just below 1, so the extinction stays finite.
const MAX_OPACITY: f64 = 0.9999;

/// How a path-traced frame is sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathTrace {
    /// Paths per pixel.
    pub samples: u32,
    /// Scatterings before a path ends.
    pub max_bounces: u32,
    /// The gradient magnitude (data units per world unit) at and above which a collision
    /// always scatters off a surface (Lambertian around the gradient); below it, with the
    /// probability |∇| / this, else through the isotropic phase function.
    pub surface_gradient: f64,
    /// Seeds the random numbers: the same seed, the same frame.
    pub seed: u32,
}

impl Renderer {
    /// A frame path-traced with `trace.samples` paths per pixel through the frame's
    /// classification (post-classification's 1D TF or the 2D TF: `params.technique` `Post` or
    /// `Tf2d`), lit by the environment set with [`Renderer::set_environment`]
    /// (`params.environment`'s strength and rotation; strength 1 when `None`). Colour is the
    /// mean radiance, clamped to [0, 1].
    pub fn render_path_traced(
        &mut self,
        params: &RenderParams,
        trace: &PathTrace,
    ) -> Result<Image, RenderError> {
        let classification = match params.technique {
            Technique::Post => Classification::Post,
            Technique::Tf2d => Classification::Tf2d,
            other => {
                return Err(RenderError::Params(format!(
                    "path tracing classifies through the 1D or the 2D TF (post or tf2d), not {}",
                    other.name()
                )));
            }
        };
        let max_opacity = match classification {
            Classification::Tf2d => self.tf2d_max_opacity,
            _ => self.lut_max_opacity,
        };
        if !(trace.surface_gradient.is_finite() && trace.surface_gradient > 0.0) {
            return Err(RenderError::Params(format!(
                "surface gradient {} is not a positive magnitude",
                trace.surface_gradient
            )));
        }
        let lit = RenderParams {
            shading: true,
            environment: Some(params.environment.unwrap_or(EnvironmentParams {
                strength: 1.0,
                rotation_deg: 0.0,
                follow_camera: false,
            })),
            ..*params
        };
        let (uniforms, _) = self.uniforms(&lit)?;
        self.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let frame_group = self
            .groups
            .frame(&self.device, &self.pipeline.layouts, &self.uniforms);
        let classification_group = self.classification_group(params, false);
        if self.path_tracer.is_none() {
            self.path_tracer = Some(PathTracer::new(
                &self.device,
                self.pipeline.layouts.shared(),
            )?);
        }
        let variant = PassVariant {
            classification,
            tricubic: params.filter == Filter::TricubicBspline,
            gradient_texture: self.gpu.gradients.is_some() && params.filter == Filter::Trilinear,
            bricked: self.gpu.pool.is_some(),
        };
        let device = self.device.clone();
        let tracer = self.path_tracer.as_mut().expect("made above");
        let pipeline = tracer.pipeline(&device, variant)?;
        let [w, h] = params.size;
        let pixels = u64::from(w) * u64::from(h);
        let bytes = pixels * 16;
        let (accumulated, readback, pass_uniforms) = captured(&device, || {
            let storage = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("path trace accumulation"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let readback = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("path trace read-back"),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let pass_uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("path trace pass"),
                size: size_of::<PathPassUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            (storage, readback, pass_uniforms)
        })
        .map_err(|e| RenderError::Params(format!("cannot make the path tracer's buffers: {e}")))?;
        let environment = self
            .environment
            .as_ref()
            .ok_or(RenderError::MissingTable("the environment map"))?;
        let pass_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("path trace pass"),
            layout: &tracer.pass_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: pass_uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: accumulated.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&environment.view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&self.environment_sampler),
                },
            ],
        });
        let unit = params.opacity_unit_distance;
        let majorant = -(1.0 - f64::from(max_opacity).min(MAX_OPACITY)).ln() / unit;
        let mut pass = PathPassUniforms {
            max_bounces: trace.max_bounces,
            seed: trace.seed,
            majorant: majorant as f32,
            surface_gradient: (trace.surface_gradient / self.gpu.texture.value_per_texel) as f32,
            environment_layer: (environment.layers - 1) as f32,
            surface_offset_world: self
                .gpu
                .texture
                .spacing
                .into_iter()
                .fold(f64::MAX, f64::min) as f32,
            ..PathPassUniforms::default()
        };
        let mut done = 0;
        while done < trace.samples {
            pass.first_sample = done;
            pass.samples = SAMPLES_PER_DISPATCH.min(trace.samples - done);
            self.queue
                .write_buffer(&pass_uniforms, 0, bytemuck::bytes_of(&pass));
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("path trace"),
            });
            {
                let mut compute = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("path trace"),
                    timestamp_writes: None,
                });
                compute.set_pipeline(&pipeline);
                compute.set_bind_group(0, &frame_group, &[]);
                compute.set_bind_group(1, &self.groups.volume, &[]);
                compute.set_bind_group(2, &classification_group, &[]);
                compute.set_bind_group(3, &pass_group, &[]);
                compute.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
            }
            if done + pass.samples >= trace.samples {
                encoder.copy_buffer_to_buffer(&accumulated, 0, &readback, 0, bytes);
            }
            captured(&device, || self.queue.submit([encoder.finish()])).map_err(|e| {
                RenderError::Params(format!("the device refused the path trace: {e}"))
            })?;
            self.wait()?;
            done += pass.samples;
        }
        let sums = read_f32s(&device, &readback)?;
        let rgba8 = sums
            .chunks_exact(4)
            .flat_map(|s| {
                let n = s[3].max(1.0);
                let c = |v: f32| ((v / n).clamp(0.0, 1.0) * 255.0).round() as u8;
                [c(s[0]), c(s[1]), c(s[2]), 255]
            })
            .collect();
        Ok(Image {
            size: params.size,
            rgba8,
        })
    }
}

/// The f32s of a mapped-for-reading buffer (waits for the mapping).
fn read_f32s(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Result<Vec<f32>, RenderError> {
    let slice = buffer.slice(..);
    let (send, receive) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        send.send(result).ok();
    });
    device
        .poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: None,
        })
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    receive
        .recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let values = {
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        bytemuck::pod_collect_to_vec::<u8, f32>(&mapped)
    };
    buffer.unmap();
    Ok(values)
}
