//! Path-traced frames: the path tracer's compute pass ([`crate::passes::path_trace`]) adds one
//! path per pixel of a band of rows to an accumulation buffer kept for the view
//! ([`Renderer::encode_path_band`]); after each full pass over the image the means are
//! resolved into the frame's target, so a viewport shows the estimate converge pass by pass
//! and [`Renderer::render_path_traced`] draws a whole frame. Classification, reconstruction,
//! the clip box and planes and the environment are the ray caster's.

use crate::error::{RenderError, captured};
use crate::passes::light_volume::PassVariant;
use crate::passes::path_trace::{PathPassUniforms, PathTracer};
use crate::passes::raycast::Classification;
use crate::renderer::Renderer;
use crate::renderer::offscreen::{Image, OffscreenTarget};
use crate::renderer::path_accumulation::{self, MajorantKey};
use crate::scene::area_light::{self, PlacedAreaLight};
use crate::scene::params::{EnvironmentParams, Filter, PathTrace, RenderParams};
use crate::volume::brick_pool::BrickStatus;
use crate::volume::majorants::{self, OpacityColumns};
use voltf_core::preset::Technique;

impl Renderer {
    /// Adds one path per pixel of `rows` (first, end) of the frame `params` describes to the
    /// view's accumulation, starting it afresh with `restart` (or when the size changed).
    /// When the band ends the image, the means so far are resolved into the frame's target:
    /// then `Some(passes accumulated)`, else `None`. A bricked volume's pool is brought
    /// towards the view at the start of each pass (with `wait_for_bricks` until every brick
    /// it wants is resident); when bricks arrived since the last pass the estimate starts
    /// afresh ([`Renderer::path_bricks`], [`Renderer::path_passes`]).
    pub fn encode_path_band(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        params: &RenderParams,
        trace: &PathTrace,
        rows: [u32; 2],
        restart: bool,
        wait_for_bricks: bool,
    ) -> Result<Option<u32>, RenderError> {
        if self.gpu.channels > 1 {
            return Err(RenderError::Params(
                "the path tracer traces one channel; ray cast a multi-channel view".to_owned(),
            ));
        }
        let technique = traced_technique(params.technique);
        let classification = if technique == Technique::Tf2d {
            Classification::Tf2d
        } else {
            Classification::Post
        };
        if !(trace.surface_fraction.is_finite() && trace.surface_fraction > 0.0) {
            return Err(RenderError::Params(format!(
                "surface gradient fraction {} is not positive",
                trace.surface_fraction
            )));
        }
        let lit = RenderParams {
            technique,
            shading: true,
            environment: Some(params.environment.unwrap_or(EnvironmentParams {
                strength: 1.0,
                rotation_deg: 0.0,
                follow_camera: false,
            })),
            ..*params
        };
        let (uniforms, _) = self.uniforms(&lit)?;
        let environment = self
            .environment
            .as_ref()
            .ok_or(RenderError::MissingTable("the environment map"))?;
        let (environment_view, environment_layer) =
            (environment.view.clone(), (environment.layers - 1) as f32);
        let (importance, [environment_width, environment_height]) =
            (environment.importance.clone(), environment.importance_size);
        self.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let frame_group = self
            .groups
            .frame(&self.device, &self.pipeline.layouts, &self.uniforms);
        let classification_group = self.classification_group(&lit, false);
        let majorants = self.path_majorants(&lit, classification)?;
        let light = self.placed_area_light(params, trace)?;
        if self.path_tracer.is_none() {
            self.path_tracer = Some(PathTracer::new(
                &self.device,
                self.pipeline.layouts.shared(),
            )?);
        }
        let device = self.device.clone();
        let size = params.size;
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            self.target = Some(OffscreenTarget::new(&device, size)?);
        }
        let mut fresh = restart || self.path.as_ref().is_none_or(|a| a.size != size);
        let pass_starts = fresh || rows[0] == 0;
        let bricks = if pass_starts {
            self.update_bricks(&lit, wait_for_bricks)?
        } else {
            self.path.as_ref().and_then(|a| a.bricks)
        };
        let moved =
            |seen: Option<BrickStatus>| seen.map(|b| b.generation) != bricks.map(|b| b.generation);
        fresh = fresh
            || self
                .path
                .as_ref()
                .is_some_and(|a| a.samples > 0 && moved(a.bricks));
        if fresh {
            self.path = Some(path_accumulation::new(&device, size)?);
            // New buffers are zeroed.
        }
        if let Some(accumulation) = self.path.as_mut() {
            accumulation.bricks = bricks;
        }
        let variant = PassVariant {
            classification,
            tricubic: params.filter == Filter::TricubicBspline,
            sampler: self.gpu.sampler_trilinear,
            packing: self.gpu.texture.packing,
            gradient_texture: self.gpu.gradients.is_some() && params.filter == Filter::Trilinear,
            bricked: self.gpu.pool.is_some(),
            channels: 1,
            labels: false,
        };
        let tracer = self.path_tracer.as_mut().expect("made above");
        let trace_pipeline = tracer.pipeline(&device, variant, false)?;
        let resolve_pipeline = tracer.pipeline(&device, variant, true)?;
        let accumulation = self.path.as_mut().expect("made above");
        let target = self.target.as_ref().expect("made above");
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("path trace pass"),
            layout: &tracer.pass_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: accumulation.uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: accumulation.sums.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&target.view),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&environment_view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&self.environment_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&majorants),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: importance.as_entire_binding(),
                },
            ],
        });
        // Without a gradient texture the steepest gradient the values allow stands in for the
        // largest: the volume's whole range (texel units) across the smallest voxel.
        let min_spacing = self
            .gpu
            .texture
            .spacing
            .into_iter()
            .fold(f64::MAX, f64::min);
        let largest_gradient = if let Some(g) = self.gpu.gradients.as_ref() {
            f64::from(g.scale)
        } else {
            let [lo, hi] = self
                .gpu
                .bricks
                .trilinear
                .ranges
                .iter()
                .fold([f32::INFINITY, f32::NEG_INFINITY], |[lo, hi], r| {
                    [lo.min(r[0]), hi.max(r[1])]
                });
            let span = f64::from(hi - lo) / self.gpu.texture.value_per_texel;
            if span.is_finite() && span > 0.0 {
                span / min_spacing
            } else {
                1.0 / min_spacing
            }
        };
        let [first, end] = [rows[0].min(size[1]), rows[1].min(size[1])];
        let pass = PathPassUniforms {
            first_sample: accumulation.samples,
            samples: 1,
            max_bounces: trace.max_bounces,
            seed: trace.seed,
            surface_gradient: (trace.surface_fraction * largest_gradient) as f32,
            environment_layer,
            surface_offset_world: min_spacing as f32,
            first_row: first,
            end_row: end,
            environment_width,
            environment_height,
            light_on: u32::from(light.is_some()),
            ..light.map_or_else(PathPassUniforms::default, |light| PathPassUniforms {
                light_position_world: light.position_world.as_vec3().to_array(),
                light_radius_world: light.radius_world as f32,
                light_normal_world: light.normal_world.as_vec3().to_array(),
                light_radiance: light.radiance.map(|c| c as f32),
                ..PathPassUniforms::default()
            })
        };
        self.queue
            .write_buffer(&accumulation.uniforms, 0, bytemuck::bytes_of(&pass));
        {
            let mut compute = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("path trace"),
                timestamp_writes: None,
            });
            compute.set_bind_group(0, &frame_group, &[]);
            compute.set_bind_group(1, &self.groups.volume, &[]);
            compute.set_bind_group(2, &classification_group, &[]);
            compute.set_bind_group(3, &group, &[]);
            if end > first {
                compute.set_pipeline(&trace_pipeline);
                compute.dispatch_workgroups(size[0].div_ceil(8), (end - first).div_ceil(8), 1);
            }
            if end == size[1] {
                compute.set_pipeline(&resolve_pipeline);
                compute.dispatch_workgroups(size[0].div_ceil(8), size[1].div_ceil(8), 1);
            }
        }
        if end < size[1] {
            return Ok(None);
        }
        accumulation.samples += 1;
        Ok(Some(accumulation.samples))
    }

    /// `trace`'s area light placed for `params`' camera, checked; `None` when off.
    fn placed_area_light(
        &self,
        params: &RenderParams,
        trace: &PathTrace,
    ) -> Result<Option<PlacedAreaLight>, RenderError> {
        let Some(light) = trace.light else {
            return Ok(None);
        };
        if let Some((key, why)) = light.problem() {
            return Err(RenderError::Params(format!("area light {key}: {why}")));
        }
        let [w, h] = params.size;
        let frame = params.camera.matrices(
            self.gpu.texture.extent_world,
            &self.gpu.texture.placement,
            f64::from(w) / f64::from(h.max(1)),
            params.projection,
        );
        Ok(Some(area_light::place(
            &light,
            &frame,
            self.gpu.texture.extent_world,
        )))
    }

    /// A bricked volume's pool as the path-traced view's passes see it (`None`: one texture,
    /// or nothing traced yet).
    pub fn path_bricks(&self) -> Option<BrickStatus> {
        self.path.as_ref().and_then(|a| a.bricks)
    }

    /// Full passes in the path-traced view's estimate (0 after a restart).
    pub fn path_passes(&self) -> u32 {
        self.path.as_ref().map_or(0, |a| a.samples)
    }

    /// Brings a bricked volume's pool towards `params`' view without tracing (a view that has
    /// its paths while bricks still arrive); when bricks arrived the estimate is dropped, so
    /// the next band starts it afresh. Whether it was dropped.
    pub fn poll_path_bricks(&mut self, params: &RenderParams) -> Result<bool, RenderError> {
        let lit = RenderParams {
            technique: traced_technique(params.technique),
            ..*params
        };
        let bricks = self.update_bricks(&lit, false)?;
        let Some(accumulation) = self.path.as_mut() else {
            return Ok(false);
        };
        let moved = accumulation.bricks.map(|b| b.generation) != bricks.map(|b| b.generation);
        accumulation.bricks = bricks;
        if moved {
            self.path = None;
        }
        Ok(moved)
    }

    /// The majorant grid of `params`' classification (made now when its key changed).
    fn path_majorants(
        &mut self,
        params: &RenderParams,
        classification: Classification,
    ) -> Result<wgpu::TextureView, RenderError> {
        let tricubic = params.filter == Filter::TricubicBspline;
        let key = MajorantKey {
            tables_generation: self.tables_generation,
            tf2d: classification == Classification::Tf2d,
            tricubic,
            unit_bits: params.opacity_unit_distance.to_bits(),
        };
        if let Some((made, view)) = &self.path_majorants
            && *made == key
        {
            return Ok(view.clone());
        }
        let columns = if key.tf2d {
            self.tf2d_columns.as_ref()
        } else {
            self.lut_columns.as_ref()
        };
        let none = OpacityColumns {
            range: [0.0, 1.0],
            alpha: Vec::new(),
        };
        let bricks = self.gpu.bricks.for_filter(tricubic);
        let columns = columns.unwrap_or(&none);
        let grid = if self.gpu.pool.is_some() {
            // A pool reconstructs from coarser levels whose footprint reaches past the
            // level-0 ranges: one majorant, the TF's largest, bounds every brick.
            let all = majorants::extinction(columns.max(), params.opacity_unit_distance) as f32;
            vec![all; bricks.ranges.len()]
        } else {
            majorants::majorants(bricks, columns, params.opacity_unit_distance)
        };
        let view = majorants::upload(&self.device, &self.queue, bricks.counts, &grid)?;
        self.path_majorants = Some((key, view.clone()));
        Ok(view)
    }

    /// A whole frame path-traced with `trace.samples` paths per pixel, each pass over the
    /// image its own submission, and waited for. The classification is the 2D TF for
    /// `Technique::Tf2d`, else the 1D TF; the light is the environment set with
    /// [`Renderer::set_environment`] (`params.environment`'s strength and turn; strength 1
    /// when `None`). Colour is the mean radiance, clamped to [0, 1].
    pub fn render_path_traced(
        &mut self,
        params: &RenderParams,
        trace: &PathTrace,
    ) -> Result<Image, RenderError> {
        for k in 0..trace.samples.max(1) {
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("path trace"),
                });
            self.encode_path_band(
                &mut encoder,
                params,
                trace,
                [0, params.size[1]],
                k == 0,
                true,
            )?;
            captured(&self.device, || self.queue.submit([encoder.finish()])).map_err(|e| {
                RenderError::Params(format!("the device refused the path trace: {e}"))
            })?;
            self.wait()?;
        }
        self.read_frame()
    }
}

/// The technique a path-traced frame classifies with: the 2D TF for `Tf2d`, else the 1D TF
/// (post-classified points).
fn traced_technique(technique: Technique) -> Technique {
    if technique == Technique::Tf2d {
        Technique::Tf2d
    } else {
        Technique::Post
    }
}
