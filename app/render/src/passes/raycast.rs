//! The ray-casting pass: the joined `shaders/raycast/*.wgsl` ([`crate::shaders::RAYCAST`]), its
//! uniform block, its bind group layouts (`raycast_groups`), and one pipeline per [`Variant`].

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use bytemuck::{Pod, Zeroable};
use voltf_core::preset::{MAX_DRAWN_CHANNELS, Technique};

use crate::passes::query::QueryKind;
use crate::passes::raycast_groups::RaycastLayouts;
use crate::passes::uniform_block::uniform_block;

/// The colour format the pass renders into.
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The most clip planes a frame takes.
pub const MAX_CLIP_PLANES: usize = 6;

/// How the shader classifies a sample (its `CLASSIFY` override): the techniques that share a
/// shader path share a value (pre-integrated and iso both read the table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Classification {
    /// The 1D LUT with opacity correction (`CLASSIFY_POST`).
    Post = 0,
    /// The pre-integrated table for (previous sample, this sample) (`CLASSIFY_TABLE`).
    Table = 1,
    /// The pre-classified RGBA volume (`CLASSIFY_PRE`).
    Pre = 2,
    /// The 2D TF over (value, gradient magnitude) (`CLASSIFY_TF2D`).
    Tf2d = 3,
    /// The largest value along the ray, through the LUT (`CLASSIFY_MIP`).
    Mip = 4,
    /// The smallest value along the ray, through the LUT (`CLASSIFY_MINIP`).
    Minip = 5,
    /// The mean value along the ray, through the LUT (`CLASSIFY_AVERAGE`).
    Average = 6,
}

impl Classification {
    /// How many the shader knows.
    pub const COUNT: usize = 7;

    /// The shader path of `technique`.
    pub fn of(technique: Technique) -> Self {
        match technique {
            Technique::Pre => Self::Pre,
            Technique::Post => Self::Post,
            Technique::Preintegrated | Technique::Iso => Self::Table,
            Technique::Tf2d => Self::Tf2d,
            Technique::Mip => Self::Mip,
            Technique::Minip => Self::Minip,
            Technique::Average => Self::Average,
        }
    }
}

/// The shader's `FILTER` override for trilinear reconstruction.
pub const FILTER_TRILINEAR: u32 = 0;
/// How the volume texture holds voxels: the shader's `PACKED` override
/// (`shaders/raycast/params.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TexelPacking {
    /// One voxel per texel (`r8unorm`, `r32float`, or a bricked pool).
    #[default]
    Single = 0,
    /// u8 voxels, `rgba8unorm`: each texel holds its voxel's 2 × 2 neighbourhood in the xy
    /// plane (x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1), clamped at the edge.
    Neighbourhood = 1,
    /// 16-bit voxels, `rgba8unorm`: each texel holds its voxel and the +x neighbour (clamped)
    /// as offsets from the lowest voxel, low byte first.
    ShortPair = 2,
}

/// The shader's `FILTER` override for the tricubic B-spline.
pub const FILTER_TRICUBIC: u32 = 1;

/// One specialization of the pass: every field is a WGSL override constant, so each pipeline
/// holds only its own branches (lavapipe runs both sides of a branch on a uniform value, and a
/// shader with every branch live ran post-classification about twice as slowly).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "one per boolean override constant of the shader"
)]
pub struct Variant {
    /// The classification path.
    pub classification: Classification,
    /// Blinn–Phong on.
    pub shading: bool,
    /// The tricubic B-spline instead of trilinear reconstruction.
    pub tricubic: bool,
    /// Trilinear fetches through the linear sampler (`SAMPLER`).
    pub sampler: bool,
    /// How the volume texture packs voxels into texels (`PACKED`).
    pub packing: TexelPacking,
    /// Gradients from the precomputed texture instead of central differences.
    pub gradient_texture: bool,
    /// Leap over empty bricks.
    pub skipping: bool,
    /// Volumetric shadows from the light volume.
    pub shadows: bool,
    /// Ambient occlusion from the occlusion volume.
    pub occlusion: bool,
    /// What the pass answers besides the colour (`QUERY`; [`QueryKind::None`] in normal frames).
    pub query: QueryKind,
    /// The volume is a brick pool behind a page table (`BRICKED`).
    pub bricked: bool,
    /// Shading lit by the environment maps instead of the light's Blinn–Phong
    /// (`ENVIRONMENT`).
    pub environment: bool,
    /// How many channels the volume texture holds and every sample classifies (`CHANNELS`,
    /// 1–[`MAX_DRAWN_CHANNELS`]; 1: a scalar volume).
    pub channels: u8,
    /// A label map is drawn with the volume (`LABELS`).
    pub labels: bool,
}

impl Variant {
    /// How many variants there are.
    pub const COUNT: usize = Classification::COUNT * 3072 * MAX_DRAWN_CHANNELS * QueryKind::COUNT;

    /// A dense index in `0..COUNT`.
    fn index(self) -> usize {
        let channels = usize::from(self.channels.clamp(1, MAX_DRAWN_CHANNELS as u8) - 1);
        ((((((((((((self.classification as usize) * MAX_DRAWN_CHANNELS + channels) * 2
            + usize::from(self.labels))
            * 2
            + usize::from(self.environment))
            * 2
            + usize::from(self.bricked))
            * 2
            + usize::from(self.shading))
            * 2
            + usize::from(self.tricubic))
            * 2
            + usize::from(self.sampler))
            * 3
            + self.packing as usize)
            * 2
            + usize::from(self.gradient_texture))
            * 2
            + usize::from(self.skipping))
            * 4
            + usize::from(self.shadows) * 2
            + usize::from(self.occlusion))
            * QueryKind::COUNT
            + self.query as usize
    }

    /// The override constants.
    fn constants(self) -> [(&'static str, f64); 14] {
        let filter = if self.tricubic {
            FILTER_TRICUBIC
        } else {
            FILTER_TRILINEAR
        };
        [
            ("CLASSIFY", f64::from(self.classification as u32)),
            ("SHADING", f64::from(u8::from(self.shading))),
            ("FILTER", f64::from(filter)),
            ("SAMPLER", f64::from(u8::from(self.sampler))),
            ("PACKED", f64::from(self.packing as u32)),
            (
                "GRADIENT_TEXTURE",
                f64::from(u8::from(self.gradient_texture)),
            ),
            ("SKIPPING", f64::from(u8::from(self.skipping))),
            ("SHADOWS", f64::from(u8::from(self.shadows))),
            ("OCCLUSION", f64::from(u8::from(self.occlusion))),
            ("QUERY", f64::from(self.query as u32)),
            ("BRICKED", f64::from(u8::from(self.bricked))),
            ("ENVIRONMENT", f64::from(u8::from(self.environment))),
            ("CHANNELS", f64::from(self.channels.max(1))),
            ("LABELS", f64::from(u8::from(self.labels))),
        ]
    }
}

uniform_block! {
    /// The shader's `Params` (`shaders/raycast/params.wgsl`), field for field: each `vec3` is
    /// followed by a scalar so the Rust layout has no hidden padding.
    #[repr(C)]
    #[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
    pub struct RaycastUniforms {
        /// Column-major `world_from_clip`.
        pub world_from_clip: [[f32; 4]; 4],
        /// Column-major `volume_from_world`.
        pub volume_from_world: [[f32; 4]; 4],
        /// Background colour, linear RGB.
        pub background_rgb: [f32; 3],
        /// A fetched volume channel times this, plus `volume_texel_offset`, is the texel value
        /// (`VolumeTexture::unpack`).
        pub volume_texel_scale: f32,
        /// The clip box's minimum corner, volume space.
        pub clip_lo: [f32; 3],
        /// 1: jitter each ray's start.
        pub jitter: u32,
        /// The clip box's maximum corner, volume space.
        pub clip_hi: [f32; 3],
        /// See `volume_texel_scale`.
        pub volume_texel_offset: f32,
        /// The eye, world space.
        pub eye_world: [f32; 3],
        /// The world size of a pixel at unit distance from the eye.
        pub pixel_world_per_distance: f32,
        /// The volume box's world extent.
        pub extent_world: [f32; 3],
        /// The outline width, pixels (0: none).
        pub outline_width_px: f32,
        /// The outline colour, linear RGB.
        pub outline_rgb: [f32; 3],
        /// How many of `iso_values` are set.
        pub iso_count: u32,
        /// Unit vector towards a fixed light, world space.
        pub to_light_world: [f32; 3],
        /// 1: a fixed light; 0: a headlight.
        pub light_fixed: u32,
        /// 1 / (2 · spacing) per axis, world units.
        pub inv_two_spacing_world: [f32; 3],
        /// The gradient texture's scale (texel units per world unit per sampled unit).
        pub gradient_scale: f32,
        /// Up to four iso values in texel units, for shading at the iso crossing.
        pub iso_values: [f32; 4],
        /// The enabled clip planes (the first `clip_plane_count`), volume space: (n, w) keeps
        /// the points x with n·x + w ≥ 0.
        pub clip_planes: [[f32; 4]; MAX_CLIP_PLANES],
        /// The target size, pixels.
        pub viewport_px: [f32; 2],
        /// 1D LUT coordinate u = texel · scale + offset.
        pub lut_scale: f32,
        /// See `lut_scale`.
        pub lut_offset: f32,
        /// Pre-integrated table coordinate u = texel · scale + offset.
        pub table_scale: f32,
        /// See `table_scale`.
        pub table_offset: f32,
        /// 2D TF value coordinate u = texel · scale + offset.
        pub tf2d_value_scale: f32,
        /// See `tf2d_value_scale`.
        pub tf2d_value_offset: f32,
        /// 2D TF gradient coordinate v = |∇texel| · scale + offset.
        pub tf2d_gradient_scale: f32,
        /// See `tf2d_gradient_scale`.
        pub tf2d_gradient_offset: f32,
        /// The step, world units.
        pub step_len_world: f32,
        /// Step / opacity unit distance: the opacity-correction exponent.
        pub step_over_unit: f32,
        /// The most steps a ray takes.
        pub max_steps: f32,
        /// The table rescale exponent d′/d (1: the table is for this step).
        pub table_rescale: f32,
        /// Blinn–Phong ambient coefficient.
        pub ambient: f32,
        /// Diffuse coefficient.
        pub diffuse: f32,
        /// Specular coefficient.
        pub specular: f32,
        /// Specular exponent.
        pub shininess: f32,
        /// How many of `clip_planes` are set.
        pub clip_plane_count: u32,
        /// The brick edge of the distance texture, volume texels.
        pub brick_voxels: f32,
        /// The light grid, texels per axis.
        pub light_dims: [u32; 3],
        /// How much the shadow darkens, [0, 1].
        pub shadow_strength: f32,
        /// The occlusion grid, texels per axis.
        pub occlusion_dims: [u32; 3],
        /// How much the occlusion darkens, [0, 1].
        pub occlusion_strength: f32,
        /// One light-grid slice towards the light, volume space.
        pub light_bias: [f32; 3],
        /// Padding.
        pub light_pad: f32,
        /// Bricked volumes: full-resolution texels per axis.
        pub volume_dims: [f32; 3],
        /// Bricked volumes: the brick edge B, voxels (a slot holds B + 2).
        pub brick_edge_voxels: u32,
        /// Bricked volumes: level-0 bricks per axis (the page table's grid).
        pub page_grid: [u32; 3],
        /// Padding.
        pub brick_pad0: u32,
        /// Bricked volumes: the pool's slots per axis.
        pub pool_slots: [u32; 3],
        /// Padding.
        pub brick_pad1: u32,
        /// Row 0 of `environment_from_world` (the environment's frame: y up).
        pub environment_x: [f32; 3],
        /// The environment's radiance scale.
        pub environment_strength: f32,
        /// Row 1 of `environment_from_world`.
        pub environment_y: [f32; 3],
        /// The specular look-up's layer, fractional (between two pre-filtered lobes).
        pub environment_specular_layer: f32,
        /// Row 2 of `environment_from_world`.
        pub environment_z: [f32; 3],
        /// The last layer of the environment texture.
        pub environment_last_layer: f32,
        /// Multi-channel images: drawn channel i's LUT coordinate u = texel · scale + offset.
        pub channel_lut_scale: [f32; 4],
        /// See `channel_lut_scale`.
        pub channel_lut_offset: [f32; 4],
        /// Drawn channel i's pre-integrated table coordinate u = texel · scale + offset.
        pub channel_table_scale: [f32; 4],
        /// See `channel_table_scale`.
        pub channel_table_offset: [f32; 4],
        /// Label maps: the label table's length.
        pub label_count: u32,
        /// 1: the intensity TF only inside the labels that show it.
        pub label_restrict: u32,
        /// Padding.
        pub label_pad0: u32,
        /// Padding.
        pub label_pad1: u32,
        /// The 2D TF's vertical axis: 0 |∇f|, 1 f″ along ∇f.
        pub tf2d_axis: u32,
        /// The 2D TF's third axis: 0 |∇f|, 1 f″ along ∇f, 3 none.
        pub tf2d_third_axis: u32,
        /// The third axis's coordinate: field (texel units) · scale + offset.
        pub tf2d_third_scale: f32,
        /// See `tf2d_third_scale`.
        pub tf2d_third_offset: f32,
        /// Layers of the 2D TF table (1 without a third axis).
        pub tf2d_layers: u32,
        /// Padding.
        pub tf2d_pad0: u32,
        /// Padding.
        pub tf2d_pad1: u32,
        /// Padding.
        pub tf2d_pad2: u32,
        /// Multi-channel 2D TFs: drawn channel i's vertical axis (0 |∇|, 1 f″, 3 none: its 1D
        /// TF, 4 + j: drawn channel j's value).
        pub channel_tf2d_axis: [u32; 4],
        /// Drawn channel i's 2D TF value coordinate u = texel · scale + offset.
        pub channel_tf2d_u_scale: [f32; 4],
        /// See `channel_tf2d_u_scale`.
        pub channel_tf2d_u_offset: [f32; 4],
        /// Drawn channel i's 2D TF vertical coordinate v = field (texel units) · scale + offset.
        pub channel_tf2d_v_scale: [f32; 4],
        /// See `channel_tf2d_v_scale`.
        pub channel_tf2d_v_offset: [f32; 4],
        /// Drawn channel i's third axis (codes as `channel_tf2d_axis`; 3: none, one layer).
        pub channel_tf2d_third_axis: [u32; 4],
        /// Drawn channel i's third coordinate w = field (texel units) · scale + offset.
        pub channel_tf2d_w_scale: [f32; 4],
        /// See `channel_tf2d_w_scale`.
        pub channel_tf2d_w_offset: [f32; 4],
    }
}

/// The pipeline and its bind group layouts.
pub struct RaycastPipeline {
    /// Whether the volume is bound filterable with a linear sampler (`r8unorm`; `r32float` is
    /// not filterable without an optional feature).
    pub filterable: bool,
    /// The volume's sampler: linear when `filterable`, else nearest (and unused).
    pub volume_sampler: wgpu::Sampler,
    /// The gradient texture's linear sampler.
    pub gradient_sampler: wgpu::Sampler,
    /// The four bind group layouts, by update rate.
    pub layouts: RaycastLayouts,
    layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// One full-screen-triangle pipeline per technique × shading × filter × gradient source,
    /// compiled on first use.
    pipelines: HashMap<usize, wgpu::RenderPipeline>,
    /// Pipelines being compiled on a worker thread ([`RaycastPipeline::pipeline_if_ready`]),
    /// by slot.
    compiling: Vec<(usize, CompiledCell)>,
}

/// Where a worker thread leaves the pipeline it compiled.
type CompiledCell = Arc<Mutex<Option<wgpu::RenderPipeline>>>;

impl RaycastPipeline {
    /// Compiles the shader for [`TARGET_FORMAT`] (the pipelines follow on first use);
    /// `filterable`:
    /// the volume texture is filterable (`r8unorm`) and is bound with a filtering sampler.
    pub fn new(device: &wgpu::Device, filterable: bool) -> Self {
        let layouts = RaycastLayouts::new(device, filterable);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("raycast"),
            bind_group_layouts: &[
                Some(&layouts.frame),
                Some(&layouts.volume),
                Some(&layouts.classification),
                Some(&layouts.lighting),
            ],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(crate::shaders::RAYCAST.name),
            source: wgpu::ShaderSource::Wgsl(crate::shaders::RAYCAST.source.into()),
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
            layouts,
            layout,
            module,
            pipelines: HashMap::new(),
            compiling: Vec::new(),
        }
    }

    /// The pipeline of `variant` if it is compiled; else `None`, and it is compiled on a worker
    /// thread (started once), so the caller's thread never waits for the shader compiler (the
    /// queries' pipelines, asked for from the UI thread).
    pub fn pipeline_if_ready(
        &mut self,
        device: &wgpu::Device,
        variant: Variant,
    ) -> Option<wgpu::RenderPipeline> {
        let slot = variant.index();
        if let Some(pipeline) = self.pipelines.get(&slot) {
            return Some(pipeline.clone());
        }
        if let Some(k) = self.compiling.iter().position(|(s, _)| *s == slot) {
            let done = self.compiling[k]
                .1
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .take()?;
            self.compiling.swap_remove(k);
            self.pipelines.insert(slot, done.clone());
            return Some(done);
        }
        let cell = CompiledCell::default();
        let out = Arc::clone(&cell);
        let (worker_device, layout, module) =
            (device.clone(), self.layout.clone(), self.module.clone());
        let spawned = std::thread::Builder::new()
            .name("raycast pipeline".to_owned())
            .spawn(move || {
                let pipeline = create_pipeline(&worker_device, &layout, &module, variant);
                *out.lock().unwrap_or_else(PoisonError::into_inner) = Some(pipeline);
            });
        if spawned.is_err() {
            // No thread to be had: compile here.
            let pipeline = create_pipeline(device, &self.layout, &self.module, variant);
            self.pipelines.insert(slot, pipeline.clone());
            return Some(pipeline);
        }
        self.compiling.push((slot, cell));
        None
    }

    /// The pipeline of `variant`, compiled on first use.
    pub fn pipeline(&mut self, device: &wgpu::Device, variant: Variant) -> &wgpu::RenderPipeline {
        let slot = variant.index();
        let (layout, module) = (&self.layout, &self.module);
        self.pipelines
            .entry(slot)
            .or_insert_with(|| create_pipeline(device, layout, module, variant))
    }
}

/// Compiles the pipeline of `variant`.
fn create_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    variant: Variant,
) -> wgpu::RenderPipeline {
    let constants = variant.constants();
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
}
