//! Volumetric shadows and ambient occlusion (Engel & Ertl, EG 2002 STAR, §5.4): the light
//! volume and the occlusion volume, filled on the GPU by the compute passes of
//! `shaders/raycast/light.wgsl` and read by the ray caster.
//!
//! **Why a light volume swept slice by slice.** A ray caster could march a shadow ray from every
//! sample towards the light, but that multiplies a frame's cost by the ray length, on every
//! frame. The report's two methods for slicing renderers — Behrens & Ratering's light volume
//! (computed once per light and classification, but blurry and leaking through thin layers) and
//! Kniss's half-angle slicing (light attenuated in step with compositing, sharp) — meet in a
//! sweep: a compute pass per slice across the light's dominant axis carries the light from slice
//! to slice, as half-angle slicing's light buffer does, into a grid at the volume's resolution
//! (coarser only beyond [`MAX_LIGHT_AXIS`] texels per axis), classifying the light's path
//! between slices at points at most one volume texel apart along the axis and a quarter texel
//! across it, so a one-voxel wall stops the light whatever its slant. The frame then reads one trilinear
//! value per sample. It is rebuilt only when its inputs change: the classification (tables,
//! technique, filter, clip), the light's direction in the volume (with a headlight, the camera's)
//! or the softness. The passes are recorded into a command buffer ahead of the ray caster's:
//! the frame's own ([`Renderer::render`](crate::Renderer::render)), or, with
//! [`LightRequest::max_passes`], a few per submission
//! ([`Renderer::encode_lighting`](crate::Renderer::encode_lighting): the workbench's viewport,
//! a share per UI frame) into a second grid, the complete one staying readable meanwhile — so a
//! renderer keeps up to two grids of each kind. A whole rebuild costs the GPU
//! [`Renderer::lighting_build_time`](crate::Renderer::lighting_build_time).
//!
//! Ambient occlusion is its own grid (rebuilt with the classification or the radius, not the
//! light), of at most [`MAX_OCCLUSION_AXIS`] texels per axis: occlusion over a radius of
//! several voxels varies slowly.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};

use crate::error::{RenderError, captured};
use crate::passes::raycast::Classification;
use crate::passes::raycast_groups;
use crate::passes::uniform_block::uniform_block;

/// The light grid's most texels per axis (the volume's resolution up to this).
pub const MAX_LIGHT_AXIS: u32 = 256;

/// The occlusion grid's most texels per axis.
pub const MAX_OCCLUSION_AXIS: u32 = 64;

/// The most classified points per occlusion direction.
pub const MAX_OCCLUSION_STEPS: u32 = 6;

/// How many slices back the sweep reads a texel's light from: each bilinear read of a slice
/// blurs a slanted light's shadow edge (by up to ½ texel² of variance), so reading 8 slices back
/// blurs it √8 times less, for 8 times the classified points per texel.
pub const JUMP_SLICES: u32 = 8;

/// The byte stride of one slice's uniforms (the dynamic offset alignment every device
/// allows).
const PASS_STRIDE: u64 = 256;

uniform_block! {
    /// `LightPass` of `shaders/raycast/light.wgsl`, field for field.
    #[repr(C)]
    #[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
    pub struct LightPassUniforms {
        /// The light grid, texels per axis.
        pub light_dims: [u32; 3],
        /// The sweep's slice (0: the first the light meets).
        pub slice: u32,
        /// The occlusion grid, texels per axis.
        pub ao_dims: [u32; 3],
        /// The light's dominant axis.
        pub axis: u32,
        /// One slice back along the light, light-grid texels.
        pub back_texels: [f32; 3],
        /// Classified points per slice step.
        pub sub_steps: u32,
        /// A sub-step's world length over the opacity unit distance.
        pub sub_over_unit: f32,
        /// A sub-step's world length over the table's step.
        pub sub_over_table_step: f32,
        /// The per-slice blur, light texels.
        pub softness: f32,
        /// Classified points per occlusion direction.
        pub ao_steps: u32,
        /// The occlusion radius, world units.
        pub ao_radius_world: f32,
        /// The pre-integrated table's step, world units.
        pub table_step_world: f32,
        /// How many slices back a texel reads its light from.
        pub jump: u32,
        /// Padding.
        pub pad_2: f32,
    }
}

/// Which compute pipeline: the shader's override constants that the light passes and the path
/// tracer read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "one per boolean override constant of the shader"
)]
pub struct PassVariant {
    /// The classification path (not an intensity projection).
    pub classification: Classification,
    /// The tricubic B-spline.
    pub tricubic: bool,
    /// Trilinear fetches through the linear sampler.
    pub sampler: bool,
    /// How the volume texture packs voxels into texels (`PACKED`).
    pub packing: crate::passes::raycast::TexelPacking,
    /// Gradients from the precomputed texture.
    pub gradient_texture: bool,
    /// The volume is a brick pool behind a page table.
    pub bricked: bool,
    /// The channels the volume texture holds (1: a scalar volume).
    pub channels: u8,
    /// A label map is drawn (its restriction of the intensity restricts the light).
    pub labels: bool,
}

impl PassVariant {
    /// The shader's override constants (the light passes' and the path tracer's).
    pub fn constants(self) -> [(&'static str, f64); 8] {
        let filter = if self.tricubic {
            crate::passes::raycast::FILTER_TRICUBIC
        } else {
            crate::passes::raycast::FILTER_TRILINEAR
        };
        [
            ("CLASSIFY", f64::from(self.classification as u32)),
            ("FILTER", f64::from(filter)),
            ("SAMPLER", f64::from(u8::from(self.sampler))),
            ("PACKED", f64::from(self.packing as u32)),
            (
                "GRADIENT_TEXTURE",
                f64::from(u8::from(self.gradient_texture)),
            ),
            ("BRICKED", f64::from(u8::from(self.bricked))),
            ("CHANNELS", f64::from(self.channels.max(1))),
            ("LABELS", f64::from(u8::from(self.labels))),
        ]
    }
}

/// What the classification of a frame depends on, for deciding whether to rebuild.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassKey {
    /// Bumped by the renderer whenever a table or the iso values change.
    pub tables_generation: u64,
    /// The pipeline.
    pub variant: PassVariant,
    /// The clip box, the planes and their count, the opacity unit distance and the table's
    /// step, as the uniforms hold them.
    pub clip_and_units: [u32; 33],
}

/// One built grid and what it was built from.
struct Built<K> {
    buffer: wgpu::Buffer,
    dims: [u32; 3],
    key: K,
}

/// A grid's last complete build, and a build under way (recorded over several calls when a
/// [`LightRequest::max_passes`] bounds each call): frames read the complete one meanwhile.
struct Grid<K> {
    done: Option<Built<K>>,
    /// The grid being written and the first of its passes not recorded yet.
    building: Option<(Built<K>, u32)>,
    /// A buffer for the next build (the one a finished build replaced).
    spare: Option<(wgpu::Buffer, [u32; 3])>,
}

impl<K: Copy + PartialEq> Grid<K> {
    fn new() -> Self {
        Self {
            done: None,
            building: None,
            spare: None,
        }
    }

    /// The first pass to record towards `key`: the build of `key` under way goes on, else a
    /// new one starts. Without a budget (`in_place`) it writes over the complete grid, which
    /// it replaces within the call; with one into a buffer of its own, so frames drawn
    /// meanwhile read the complete grid.
    fn start(
        &mut self,
        device: &wgpu::Device,
        label: &str,
        key: K,
        dims: [u32; 3],
        in_place: bool,
    ) -> Result<u32, RenderError> {
        if let Some((b, next)) = &self.building
            && b.key == key
            && b.dims == dims
        {
            return Ok(*next);
        }
        let abandoned = self.building.take().map(|(b, _)| (b.buffer, b.dims));
        let mut buffer = None;
        if in_place {
            match self.done.take() {
                Some(d) if d.dims == dims => buffer = Some(d.buffer),
                other => self.done = other,
            }
        }
        let buffer = match buffer.or_else(|| {
            [abandoned, self.spare.take()]
                .into_iter()
                .flatten()
                .find(|(_, d)| *d == dims)
                .map(|(b, _)| b)
        }) {
            Some(b) => b,
            None => grid_buffer(device, label, dims)?,
        };
        self.building = Some((Built { buffer, dims, key }, 0));
        Ok(0)
    }

    /// Brings the grid towards `key` within `budget`: the passes (of `total`) to record now.
    /// `stale`: the complete grid does not serve the request, so a build of `key` starts or
    /// goes on, adding to the budget's progress while it stays unfinished. A budget of no
    /// passes leaves builds as they are; a request the complete grid serves drops one under
    /// way.
    fn plan(
        &mut self,
        device: &wgpu::Device,
        (label, key, dims): (&str, K, [u32; 3]),
        stale: bool,
        total: u32,
        budget: &mut PassBudget,
    ) -> Result<std::ops::Range<u32>, RenderError> {
        if !stale {
            if budget.left > 0 {
                self.abandon();
            }
            return Ok(0..0);
        }
        if budget.left == 0 {
            budget.progress[0] += self.progress(key);
            budget.progress[1] += total;
            return Ok(0..0);
        }
        let first = self.start(device, label, key, dims, budget.in_place)?;
        let end = first.saturating_add(budget.left).min(total);
        budget.left -= end - first;
        self.advance(end, total);
        if end < total {
            budget.progress[0] += end;
            budget.progress[1] += total;
        }
        Ok(first..end)
    }

    /// Notes the passes recorded up to `next` of `total`; the last one makes the build the
    /// complete grid.
    fn advance(&mut self, next: u32, total: u32) {
        if next < total {
            if let Some((_, n)) = &mut self.building {
                *n = next;
            }
        } else if let Some((built, _)) = self.building.take() {
            self.spare = self.done.replace(built).map(|old| (old.buffer, old.dims));
        }
    }

    /// The passes recorded so far of a build of `key` (0 when none is under way).
    fn progress(&self, key: K) -> u32 {
        match &self.building {
            Some((b, next)) if b.key == key => *next,
            _ => 0,
        }
    }

    /// Whether no grid is complete.
    fn is_empty(&self) -> bool {
        self.done.is_none()
    }

    /// Drops a build under way (its request went back to the complete grid's).
    fn abandon(&mut self) {
        if let Some((b, _)) = self.building.take() {
            self.spare = Some((b.buffer, b.dims));
        }
    }

    /// The buffer this call's passes wrote: the build under way's, or the complete grid's
    /// when they finished it.
    fn written(&self) -> Option<&wgpu::Buffer> {
        self.building
            .as_ref()
            .map(|(b, _)| &b.buffer)
            .or(self.done.as_ref().map(|b| &b.buffer))
    }
}

/// What one [`Lighting::prepare`] may still record, and the progress of the builds it leaves
/// unfinished.
struct PassBudget {
    /// Passes left to record.
    left: u32,
    /// Build over the complete grid (no budget: every build finishes within the call).
    in_place: bool,
    /// Passes recorded and passes in all of the builds under way.
    progress: [u32; 2],
}

/// The shadow grid's inputs besides the classification.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ShadowKey {
    class: ClassKey,
    direction: [f32; 3],
    softness: f32,
}

/// The occlusion grid's inputs besides the classification.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OcclusionKey {
    class: ClassKey,
    radius_world: f32,
}

/// What a frame asks of the light passes.
#[derive(Clone, Copy, Debug)]
pub struct LightRequest {
    /// The classification and what it depends on.
    pub class: ClassKey,
    /// The volume texture's texels per axis.
    pub texture_dims: [u32; 3],
    /// The volume box's world extent.
    pub extent_world: [f64; 3],
    /// The opacity unit distance, world units.
    pub opacity_unit_distance: f64,
    /// The pre-integrated table's step, world units (any positive value without a table).
    pub table_step_world: f64,
    /// Shadows: the direction the light travels (world space, unit) and the softness.
    pub shadow: Option<([f64; 3], f32)>,
    /// Occlusion: the radius, world units.
    pub occlusion_radius_world: Option<f64>,
    /// Keep a light volume built for another light direction or softness (while the camera
    /// moves under a headlight, say); a changed classification still rebuilds.
    pub may_lag: bool,
    /// At most this many passes (a sweep slice, or four layers of the occlusion grid) per
    /// call; a rebuild then takes several calls, and frames read the last complete grids
    /// meanwhile. `Some(0)` leaves builds as they are (a frame or query reading the grids
    /// as they stand). `None`: every pass a rebuild needs, in this call.
    pub max_passes: Option<u32>,
}

/// What [`Lighting::prepare`] recorded and what the frame may read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightOutcome {
    /// The complete grids' dims and bias, for the frame's uniforms.
    pub grids: LightGrids,
    /// The passes recorded by this call.
    pub passes: u32,
    /// `Some(fraction of passes recorded)` while a rebuild is under way (the grids the frame
    /// reads are the earlier ones); `None` when they are what the request asks for.
    pub pending: Option<f64>,
    /// Whether every grid the request needs has a complete build for the frame to read.
    pub ready: bool,
}

/// What the frame reads: the grids' dims and the bias towards the light (volume space).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightGrids {
    /// The light grid's texels per axis (zeros without shadows).
    pub light_dims: [u32; 3],
    /// One slice towards the light, volume space.
    pub light_bias: [f32; 3],
    /// The occlusion grid's texels per axis (zeros without occlusion).
    pub occlusion_dims: [u32; 3],
}

/// The compute pipelines and the two grids of one renderer.
pub struct Lighting {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    pass_layout: wgpu::BindGroupLayout,
    pipelines: HashMap<(PassVariant, bool), wgpu::ComputePipeline>,
    pass_uniforms: Option<(wgpu::Buffer, u64)>,
    shadow: Grid<ShadowKey>,
    occlusion: Grid<OcclusionKey>,
    /// Bound read-only at the frame's grid bindings when a grid is absent.
    placeholder: wgpu::Buffer,
    /// Bound writable in the light passes' group for a grid not built (a buffer may not be
    /// both in one dispatch).
    write_placeholder: wgpu::Buffer,
}

impl Lighting {
    /// Compiles the module; `shared` are the ray caster's bind group layouts the passes share
    /// (groups 0–2, [`RaycastLayouts::shared`](raycast_groups::RaycastLayouts::shared)).
    pub fn new(
        device: &wgpu::Device,
        [frame, volume, classification]: [&wgpu::BindGroupLayout; 3],
    ) -> Result<Self, RenderError> {
        let made = captured(device, || {
            let pass_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("light pass"),
                entries: &pass_layout_entries(),
            });
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("light"),
                bind_group_layouts: &[
                    Some(frame),
                    Some(volume),
                    Some(classification),
                    Some(&pass_layout),
                ],
                immediate_size: 0,
            });
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(crate::shaders::LIGHT.name),
                source: wgpu::ShaderSource::Wgsl(crate::shaders::LIGHT.source.into()),
            });
            let placeholder = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("light placeholder"),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            });
            let write_placeholder = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("light write placeholder"),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            });
            (pass_layout, layout, module, placeholder, write_placeholder)
        })
        .map_err(|e| RenderError::Params(format!("the light pipeline failed: {e}")))?;
        let (pass_layout, layout, module, placeholder, write_placeholder) = made;
        Ok(Self {
            module,
            layout,
            pass_layout,
            pipelines: HashMap::new(),
            pass_uniforms: None,
            shadow: Grid::new(),
            occlusion: Grid::new(),
            placeholder,
            write_placeholder,
        })
    }

    /// The light grid's buffer (the placeholder when none is built).
    pub fn light_buffer(&self) -> &wgpu::Buffer {
        self.shadow
            .done
            .as_ref()
            .map_or(&self.placeholder, |b| &b.buffer)
    }

    /// The occlusion grid's buffer (the placeholder when none is built).
    pub fn occlusion_buffer(&self) -> &wgpu::Buffer {
        self.occlusion
            .done
            .as_ref()
            .map_or(&self.placeholder, |b| &b.buffer)
    }

    /// Whether neither grid has been built yet.
    pub fn is_empty(&self) -> bool {
        self.shadow.is_empty() && self.occlusion.is_empty()
    }

    /// Forgets both grids, so the next [`Lighting::prepare`] rebuilds them.
    pub fn invalidate(&mut self) {
        self.shadow = Grid::new();
        self.occlusion = Grid::new();
    }

    /// Records the passes whose inputs changed since they were last built into `encoder`
    /// (groups 0–2 are the frame's `shared` groups), at most
    /// [`LightRequest::max_passes`] of them, and returns what the frame reads.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        shared: [&wgpu::BindGroup; 3],
        request: &LightRequest,
    ) -> Result<LightOutcome, RenderError> {
        let light_factor = request
            .texture_dims
            .iter()
            .map(|&d| d.div_ceil(MAX_LIGHT_AXIS))
            .max()
            .unwrap_or(1)
            .max(1);
        let light_dims = request.texture_dims.map(|d| d.div_ceil(light_factor));
        let ao_factor = request
            .texture_dims
            .iter()
            .map(|&d| d.div_ceil(MAX_OCCLUSION_AXIS))
            .max()
            .unwrap_or(1)
            .max(1);
        let ao_dims = request.texture_dims.map(|d| d.div_ceil(ao_factor));
        let extent = glam::DVec3::from_array(request.extent_world);
        let mut budget = PassBudget {
            left: request.max_passes.unwrap_or(u32::MAX),
            in_place: request.max_passes.is_none(),
            progress: [0; 2],
        };
        let mut outcome = LightOutcome {
            ready: true,
            ..LightOutcome::default()
        };
        let mut passes: Vec<(LightPassUniforms, bool)> = Vec::new();
        let mut base = LightPassUniforms {
            light_dims,
            ao_dims,
            table_step_world: request.table_step_world as f32,
            jump: JUMP_SLICES,
            ..LightPassUniforms::default()
        };
        let mut writes_shadow = false;
        if let Some((direction, softness)) = request.shadow {
            let d_world = glam::DVec3::from_array(direction);
            let n = glam::DVec3::from_array(light_dims.map(f64::from));
            let d_texels = d_world / extent * n;
            let abs = d_texels.abs();
            let axis = if abs.x >= abs.y && abs.x >= abs.z {
                0
            } else if abs.y >= abs.z {
                1
            } else {
                2
            };
            let e = d_texels / abs[axis];
            let back = -e;
            let seg_world = (e / n * extent).length();
            // At most one volume texel along the axis and a quarter of one across it per
            // classified point: a one-voxel wall crossed at a slant is then sampled within an
            // eighth of a texel of its centre, at seven eighths of its value or more.
            let lateral = (0..3)
                .filter(|&b| b != axis)
                .map(|b| e[b].abs())
                .fold(0.0, f64::max);
            let sub_steps =
                light_factor.max((4.0 * lateral * f64::from(light_factor)).ceil() as u32);
            let sub_world = seg_world / f64::from(sub_steps);
            base.axis = axis as u32;
            base.back_texels = back.to_array().map(|c| c as f32);
            base.sub_steps = sub_steps;
            base.sub_over_unit = (sub_world / request.opacity_unit_distance) as f32;
            base.sub_over_table_step = (sub_world / request.table_step_world) as f32;
            base.softness = softness;
            let key = ShadowKey {
                class: request.class,
                direction: base.back_texels,
                softness,
            };
            let stale = match &self.shadow.done {
                None => true,
                Some(b) if request.may_lag => b.key.class != key.class || b.dims != light_dims,
                Some(b) => b.key != key,
            };
            let slices = self.shadow.plan(
                device,
                ("light volume", key, light_dims),
                stale,
                light_dims[axis],
                &mut budget,
            )?;
            writes_shadow = !slices.is_empty();
            for slice in slices {
                passes.push((LightPassUniforms { slice, ..base }, true));
            }
            match &self.shadow.done {
                Some(b) => {
                    // The bias of the direction it was built for.
                    let built_back = glam::DVec3::from_array(b.key.direction.map(f64::from));
                    outcome.grids.light_dims = b.dims;
                    outcome.grids.light_bias = (built_back / n).to_array().map(|c| c as f32);
                }
                None => outcome.ready = false,
            }
        }
        let mut writes_occlusion = false;
        if let Some(radius) = request.occlusion_radius_world {
            let min_texel_world = (0..3)
                .map(|a| request.extent_world[a] / f64::from(request.texture_dims[a].max(1)))
                .fold(f64::INFINITY, f64::min);
            let steps = (radius / min_texel_world)
                .ceil()
                .clamp(1.0, f64::from(MAX_OCCLUSION_STEPS)) as u32;
            base.ao_steps = steps;
            base.ao_radius_world = radius as f32;
            let key = OcclusionKey {
                class: request.class,
                radius_world: radius as f32,
            };
            // One pass per layer of workgroups (four texels in z).
            let total = ao_dims[2].div_ceil(4);
            let stale = self.occlusion.done.as_ref().is_none_or(|b| b.key != key);
            let layers = self.occlusion.plan(
                device,
                ("occlusion volume", key, ao_dims),
                stale,
                total,
                &mut budget,
            )?;
            writes_occlusion = !layers.is_empty();
            for layer in layers {
                passes.push((
                    LightPassUniforms {
                        slice: 4 * layer,
                        ..base
                    },
                    false,
                ));
            }
            match &self.occlusion.done {
                Some(b) => outcome.grids.occlusion_dims = b.dims,
                None => outcome.ready = false,
            }
        }
        outcome.passes = passes.len() as u32;
        outcome.pending = (budget.progress[1] > 0)
            .then(|| f64::from(budget.progress[0]) / f64::from(budget.progress[1]));
        if passes.is_empty() {
            return Ok(outcome);
        }
        let need = PASS_STRIDE * passes.len() as u64;
        if self
            .pass_uniforms
            .as_ref()
            .is_none_or(|(_, cap)| *cap < need)
        {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("light passes"),
                size: need,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.pass_uniforms = Some((buffer, need));
        }
        let mut bytes = vec![0u8; need as usize];
        for (i, (pass, _)) in passes.iter().enumerate() {
            let at = i * PASS_STRIDE as usize;
            bytes[at..at + size_of::<LightPassUniforms>()]
                .copy_from_slice(bytemuck::bytes_of(pass));
        }
        let variant = request.class.variant;
        let sweep = self.pipeline(device, variant, true)?;
        let occlusion = self.pipeline(device, variant, false)?;
        let Some((pass_buffer, _)) = &self.pass_uniforms else {
            return Err(RenderError::Params("no light-pass buffer".to_owned()));
        };
        queue.write_buffer(pass_buffer, 0, &bytes);
        // A grid of the same size is reused: a rebuild writes every cell, and the queue
        // orders the earlier frames' reads before the new writes.
        let shadow_out = if writes_shadow {
            self.shadow.written()
        } else {
            None
        };
        let shadow_out = shadow_out.unwrap_or(&self.write_placeholder);
        let occlusion_out = if writes_occlusion {
            self.occlusion.written()
        } else {
            None
        };
        let occlusion_out = occlusion_out.unwrap_or(&self.write_placeholder);
        let pass_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("light pass"),
            layout: &self.pass_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: pass_buffer,
                        offset: 0,
                        size: wgpu::BufferSize::new(size_of::<LightPassUniforms>() as u64),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: shadow_out.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: occlusion_out.as_entire_binding(),
                },
            ],
        });
        let record = |encoder: &mut wgpu::CommandEncoder| {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("light"),
                timestamp_writes: None,
            });
            for (group, bound) in (0..).zip(shared) {
                pass.set_bind_group(group, bound, &[]);
            }
            for (i, (uniforms, is_sweep)) in passes.iter().enumerate() {
                let offset = (i as u64 * PASS_STRIDE) as u32;
                pass.set_bind_group(raycast_groups::LIGHTING, &pass_group, &[offset]);
                if *is_sweep {
                    let a = uniforms.axis as usize;
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    pass.set_pipeline(&sweep);
                    pass.dispatch_workgroups(
                        light_dims[b].div_ceil(8),
                        light_dims[c].div_ceil(8),
                        1,
                    );
                } else {
                    pass.set_pipeline(&occlusion);
                    pass.dispatch_workgroups(ao_dims[0].div_ceil(4), ao_dims[1].div_ceil(4), 1);
                }
            }
        };
        captured(device, || record(encoder)).map_err(|e| {
            RenderError::Params(format!("the device refused the light passes: {e}"))
        })?;
        Ok(outcome)
    }

    /// The sweep (`true`) or occlusion pipeline of `variant`, compiled on first use.
    fn pipeline(
        &mut self,
        device: &wgpu::Device,
        variant: PassVariant,
        sweep: bool,
    ) -> Result<wgpu::ComputePipeline, RenderError> {
        if let Some(p) = self.pipelines.get(&(variant, sweep)) {
            return Ok(p.clone());
        }
        let constants = variant.constants();
        let pipeline = captured(device, || {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(if sweep { "light sweep" } else { "occlusion" }),
                layout: Some(&self.layout),
                module: &self.module,
                entry_point: Some(if sweep { "sweep" } else { "occlusion" }),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            })
        })
        .map_err(|e| RenderError::Params(format!("the light pipeline failed: {e}")))?;
        self.pipelines.insert((variant, sweep), pipeline.clone());
        Ok(pipeline)
    }

    /// The built occlusion grid (for tests): `None` before any frame with occlusion.
    pub fn occlusion_grid(&self) -> Option<(&wgpu::Buffer, [u32; 3])> {
        self.occlusion.done.as_ref().map(|b| (&b.buffer, b.dims))
    }
}

/// A zeroed storage buffer of one `f32` per texel of `dims`, checked against the device's
/// binding limit.
fn grid_buffer(
    device: &wgpu::Device,
    label: &str,
    dims: [u32; 3],
) -> Result<wgpu::Buffer, RenderError> {
    let bytes = dims.iter().fold(4u64, |acc, &d| acc * u64::from(d));
    let limit = device.limits().max_storage_buffer_binding_size;
    if bytes > limit {
        return Err(RenderError::Params(format!(
            "the {label} needs {bytes} bytes; the device binds at most {limit}"
        )));
    }
    captured(device, || {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    })
    .map_err(|e| RenderError::Params(format!("the {label} could not be made: {e}")))
}

/// The light passes' own bind group layout (group 3; groups 0–2 are the ray caster's): the
/// pass uniforms at a dynamic offset, the light grid and the occlusion grid. A CPU test
/// compares it with the WGSL's bindings.
pub fn pass_layout_entries() -> [wgpu::BindGroupLayoutEntry; 3] {
    let storage = |binding| {
        raycast_groups::buffer(
            binding,
            wgpu::ShaderStages::COMPUTE,
            wgpu::BufferBindingType::Storage { read_only: false },
        )
    };
    [
        wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: true,
                min_binding_size: wgpu::BufferSize::new(size_of::<LightPassUniforms>() as u64),
            },
            count: None,
        },
        storage(1),
        storage(2),
    ]
}
