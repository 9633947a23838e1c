//! The wgpu volume renderer: GPU ray casting of a [`Volume`] with pre-classification,
//! post-classification, pre-integrated classification and iso-surfaces through the
//! pre-integrated table, rendered
//! offscreen so the CLI, the tests and (through one bridge file) the egui viewport share it.
//!
//! No egui here (the rerun model: the renderer knows nothing of the UI).
//!
//! ```text
//! Renderer::new(device, queue, &volume)   volume → 3D texture (downsampled if too large),
//!                                         gradients → rgba16float 3D texture
//!   .set_tf_lut(&lut)                     1D TF → n × 1 rgba32float
//!   .set_preclassified(&volume, &lut)     voxels → RGBA8 3D texture (pre-classification)
//!   .set_tf2d(&table)                     2D TF → rgba32float
//!   .set_preint_table(&table)             pre-integrated table → N × N rgba32float
//!   .set_iso_values(&values)              the table's iso values (lookup and shading)
//!   .render(&RenderParams)                → Image (RGBA8); .encode(..) without read-back
//!   .last_frame()                         e.g. whether the table was rescaled
//! ```

pub mod camera;
pub mod device;
mod error;
pub mod gradient_texture;
pub mod offscreen;
pub mod preclass;
pub mod raycast;
pub mod tables;
pub mod volume_texture;

pub use camera::OrbitCamera;
pub use error::RenderError;
use error::captured;
/// The camera's matrix types ([`camera::FrameMatrices`]), for callers that project points.
pub use glam;
use gradient_texture::GradientTexture;
pub use offscreen::Image;
use offscreen::OffscreenTarget;
use preclass::ClassifiedTexture;
use raycast::{
    FILTER_TRICUBIC, FILTER_TRILINEAR, RaycastPipeline, RaycastUniforms, TECHNIQUE_POST,
    TECHNIQUE_PRE, TECHNIQUE_TABLE, TECHNIQUE_TF2D,
};
use tables::{TableTexture, Tf2dTexture};
use voltf_core::Volume;
use voltf_core::preint::PreintTable;
pub use voltf_core::preset::Light;
use voltf_core::tf::{Lut1d, Table2d};
pub use volume_texture::VolumeTexture;

/// The most samples one ray takes, whatever the step.
pub const MAX_STEPS_PER_RAY: u32 = 1 << 20;

/// The bounding-box outline's width, pixels.
pub const OUTLINE_WIDTH_PX: f32 = 1.5;

/// The most iso values the shader knows for shading at the iso crossing.
pub const MAX_SHADED_ISO_VALUES: usize = 4;

/// How the scalar field is reconstructed between voxels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// Trilinear interpolation (interpolating, C0).
    #[default]
    Trilinear,
    /// The tricubic uniform B-spline (approximating, C2) from eight trilinear fetches (Sigg &
    /// Hadwiger). On `r8unorm` volumes the fetches use the linear sampler; `r32float` is not
    /// filterable without an optional feature, so there each fetch is eight `textureLoad`s and
    /// trilinear weights in the shader: the same values, slower (see
    /// [`Renderer::tricubic_uses_sampler`]).
    TricubicBspline,
}

/// What the last frame did that the caller may want to show.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameInfo {
    /// `Some(d′/d)` when the pre-integrated table, computed for step d, was rescaled to the
    /// frame's step d′ ([`RenderParams::allow_table_rescale`]): an approximation until the
    /// table is recomputed.
    pub table_rescale: Option<f64>,
}

/// An axis-aligned box in volume-normalized coordinates ([0, 1]³ is the whole volume).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipBox {
    /// The minimum corner.
    pub min: [f64; 3],
    /// The maximum corner.
    pub max: [f64; 3],
}

impl Default for ClipBox {
    fn default() -> Self {
        Self {
            min: [0.0; 3],
            max: [1.0; 3],
        }
    }
}

/// How the renderer classifies samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Technique {
    /// Voxels classified to RGBA on the CPU, then filtered (opacity-corrected for the step).
    Pre,
    /// Trilinear scalar, then the 1D TF, with opacity correction for the step.
    #[default]
    Post,
    /// The pre-integrated table looked up with (previous sample, this sample).
    Preintegrated,
    /// The same lookup; the caller sets a table holding only iso-surfaces.
    Iso,
    /// The 2D TF over (trilinear value, |∇| from on-the-fly central differences).
    Tf2d,
}

impl Technique {
    /// The name on the command line: `post`, `preintegrated`, `iso`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pre => "pre",
            Self::Post => "post",
            Self::Preintegrated => "preintegrated",
            Self::Iso => "iso",
            Self::Tf2d => "tf2d",
        }
    }
}

impl From<voltf_core::preset::Technique> for Technique {
    fn from(technique: voltf_core::preset::Technique) -> Self {
        use voltf_core::preset::Technique as P;
        match technique {
            P::Pre => Self::Pre,
            P::Post => Self::Post,
            P::Preintegrated => Self::Preintegrated,
            P::Iso => Self::Iso,
            P::Tf2d => Self::Tf2d,
        }
    }
}

impl From<Technique> for voltf_core::preset::Technique {
    fn from(technique: Technique) -> Self {
        match technique {
            Technique::Pre => Self::Pre,
            Technique::Post => Self::Post,
            Technique::Preintegrated => Self::Preintegrated,
            Technique::Iso => Self::Iso,
            Technique::Tf2d => Self::Tf2d,
        }
    }
}

/// The value range the tables span for `preset` on `volume`: the preset's domain (its
/// `value_range`, else the volume's), widened by half a unit each way when it is empty (a
/// constant volume), so every table has low < high.
pub fn table_range(preset: &voltf_core::preset::Preset, volume: &Volume) -> [f64; 2] {
    let [lo, hi] = preset.domain(volume.range());
    if lo < hi {
        [lo, hi]
    } else {
        [lo - 0.5, hi + 0.5]
    }
}

/// Blinn–Phong coefficients (headlight).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlinnPhong {
    /// Ambient coefficient.
    pub ambient: f32,
    /// Diffuse coefficient.
    pub diffuse: f32,
    /// Specular coefficient.
    pub specular: f32,
    /// Specular exponent.
    pub shininess: f32,
}

impl Default for BlinnPhong {
    fn default() -> Self {
        Self {
            ambient: 0.2,
            diffuse: 0.7,
            specular: 0.3,
            shininess: 32.0,
        }
    }
}

/// Everything one frame depends on besides the volume and the tables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderParams {
    /// Width and height, pixels.
    pub size: [u32; 2],
    /// The camera.
    pub camera: OrbitCamera,
    /// Classification.
    pub technique: Technique,
    /// Distance between samples along the ray, world units. The pre-integrated table must
    /// have been computed for this step.
    pub step_len_world: f64,
    /// The world distance at which a TF opacity is reached: post-classification corrects each
    /// sample's opacity to 1 − (1 − a)^(step / this). Pre-integrated tables carry their own
    /// (set in `PreintParams`), so the table must have been computed with the same value.
    pub opacity_unit_distance: f64,
    /// Blinn–Phong shading from on-the-fly central differences. Post- and pre-classification
    /// and the 2D TF shade each sample with its gradient; a pre-integrated segment is shaded
    /// with the gradient at its iso crossing when it crosses one of the values given to
    /// [`Renderer::set_iso_values`], else with the average of its front and back gradients
    /// (the front one kept from the previous sample; a segment after an unshaded one has only
    /// its back gradient). One gradient per shaded sample in every technique.
    pub shading: bool,
    /// The shading coefficients.
    pub lighting: BlinnPhong,
    /// The light: a headlight, or fixed in world space (the direction its rays travel).
    pub light: Light,
    /// Rays march only through this box (intersected with the volume's).
    pub clip: ClipBox,
    /// Draw the volume box's edges in this colour (linear RGB), [`OUTLINE_WIDTH_PX`] wide:
    /// edges where rays enter the box are drawn over the volume, edges where they leave it are
    /// drawn behind it, so material in front dims them and opaque material hides them.
    pub outline: Option<[f32; 3]>,
    /// The scalar reconstruction filter. A tricubic frame takes its gradients from central
    /// differences of the B-spline, not from the gradient texture.
    pub filter: Filter,
    /// When the frame's step differs from the pre-integrated table's, rescale the table's
    /// entries instead of failing with [`RenderError::StepMismatch`]: for a table computed
    /// at d and a frame at d′, α′ = 1 − (1 − α)^(d′/d), C′ = C·α′/α. Exact for constant
    /// segments (the table's diagonal); elsewhere it treats the segment as homogeneous, which
    /// it is not. Meant for the UI while the exact table is recomputed;
    /// [`Renderer::last_frame`] says whether the frame was rescaled.
    pub allow_table_rescale: bool,
    /// Jitter each ray's start by a deterministic per-pixel fraction of the step.
    pub jitter: bool,
    /// Background colour, linear RGB in [0, 1].
    pub background: [f32; 3],
}

impl Default for RenderParams {
    fn default() -> Self {
        Self {
            size: [512, 512],
            camera: OrbitCamera::default(),
            technique: Technique::Post,
            step_len_world: 1.0,
            opacity_unit_distance: 1.0,
            shading: false,
            lighting: BlinnPhong::default(),
            light: Light::Headlight,
            clip: ClipBox::default(),
            outline: None,
            filter: Filter::Trilinear,
            allow_table_rescale: false,
            jitter: false,
            background: [0.0; 3],
        }
    }
}

/// How a [`Renderer`] uploads and reads its volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererOptions {
    /// The byte budget of the volume texture; the volume is box downsampled until it fits.
    pub max_texture_bytes: u64,
    /// Filter `r8unorm` volumes with a linear sampler instead of eight `textureLoad`s and
    /// trilinear weights in the shader. Off by default: on lavapipe the sampler was about 25 %
    /// slower (512², 128³, post-classification: 860–996 ms against 650–740 ms); hardware GPUs
    /// are expected to gain — measure before turning it on.
    pub sampler_filtering: bool,
    /// Precompute the volume's gradients into an `rgba16float` texture (eight bytes per voxel,
    /// computed on the CPU when the renderer is made) for the 2D TF and shading, instead of
    /// central differences of the reconstructed field in the shader (six reconstructions per
    /// gradient). On by default: on lavapipe it made 2D TF and shaded frames about 3× faster
    /// (`docs/PERFORMANCE.md`). When the texture would exceed `max_texture_bytes` the renderer
    /// uses central differences ([`Renderer::has_gradient_texture`] says which).
    pub gradient_texture: bool,
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            max_texture_bytes: volume_texture::DEFAULT_MAX_TEXTURE_BYTES,
            sampler_filtering: false,
            gradient_texture: true,
        }
    }
}

/// The renderer of one volume on one device.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: RaycastPipeline,
    volume: VolumeTexture,
    lut: Option<TableTexture>,
    /// The pre-integrated table with the step and opacity unit distance it was computed for.
    table: Option<(TableTexture, f64, f64)>,
    classified: Option<ClassifiedTexture>,
    tf2d: Option<Tf2dTexture>,
    placeholder: TableTexture,
    placeholder_3d: ClassifiedTexture,
    /// The precomputed gradients ([`RendererOptions::gradient_texture`]).
    gradients: Option<GradientTexture>,
    placeholder_gradients: wgpu::TextureView,
    uniforms: wgpu::Buffer,
    target: Option<OffscreenTarget>,
    /// Trilinear reconstruction uses the linear sampler ([`RendererOptions::sampler_filtering`]).
    sampler_trilinear: bool,
    /// Iso values (data units) for shading at the iso crossing.
    iso_values: Vec<f64>,
    last_frame: FrameInfo,
}

impl Renderer {
    /// Uploads `volume` (downsampled if it exceeds the device's 3D texture size or
    /// [`volume_texture::DEFAULT_MAX_TEXTURE_BYTES`]; see [`Renderer::volume_texture`]) and
    /// builds the pipeline, with the default [`RendererOptions`].
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Volume,
    ) -> Result<Self, RenderError> {
        Self::with_options(device, queue, volume, &RendererOptions::default())
    }

    /// [`Renderer::new`] with other options.
    pub fn with_options(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        volume: &Volume,
        options: &RendererOptions,
    ) -> Result<Self, RenderError> {
        let source = volume;
        let volume = VolumeTexture::upload(device, queue, volume, options.max_texture_bytes)?;
        let filterable = volume.format == wgpu::TextureFormat::R8Unorm;
        let pipeline = captured(device, || RaycastPipeline::new(device, filterable))
            .map_err(|e| RenderError::Params(format!("the ray-casting pipeline failed: {e}")))?;
        let placeholder = tables::placeholder(device, queue)?;
        let placeholder_3d = preclass::upload_rgba8(device, queue, [1, 1, 1], &[0; 4])?;
        let placeholder_gradients = volume_texture::upload_3d(
            device,
            queue,
            "gradient placeholder",
            wgpu::TextureFormat::Rgba16Float,
            [1, 1, 1],
            8,
            &[0; 8],
        )?
        .create_view(&wgpu::TextureViewDescriptor::default());
        let gradient_bytes = volume
            .dims
            .iter()
            .fold(8u64, |acc, &d| acc.saturating_mul(u64::from(d)));
        let gradients = if options.gradient_texture && gradient_bytes <= options.max_texture_bytes {
            Some(gradient_texture::upload(device, queue, source, &volume)?)
        } else {
            None
        };
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("raycast uniforms"),
            size: size_of::<RaycastUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Self {
            device: device.clone(),
            queue: queue.clone(),
            pipeline,
            volume,
            lut: None,
            table: None,
            classified: None,
            tf2d: None,
            placeholder,
            placeholder_3d,
            gradients,
            placeholder_gradients,
            uniforms,
            target: None,
            sampler_trilinear: options.sampler_filtering && filterable,
            iso_values: Vec::new(),
            last_frame: FrameInfo::default(),
        })
    }

    /// Whether [`Filter::TricubicBspline`]'s eight trilinear fetches use the hardware linear
    /// filter (`r8unorm` volumes) or are computed in the shader from `textureLoad`s
    /// (`r32float`, not filterable on a device without optional features).
    pub fn tricubic_uses_sampler(&self) -> bool {
        self.pipeline.filterable
    }

    /// Whether gradients come from the precomputed texture
    /// ([`RendererOptions::gradient_texture`]) rather than central differences in the shader.
    pub fn has_gradient_texture(&self) -> bool {
        self.gradients.is_some()
    }

    /// What the last [`Renderer::render`] or [`Renderer::encode`] did.
    pub fn last_frame(&self) -> FrameInfo {
        self.last_frame
    }

    /// The enabled iso values (data units) the pre-integrated table holds; at most
    /// [`MAX_SHADED_ISO_VALUES`] (an error beyond). Set them with every table that has
    /// iso-surfaces: the shader then (a) moves each segment's table coordinates by less than one
    /// entry so the bilinear lookup reads only entries on the segment's own sides of each
    /// surface — without it a segment ending within one entry of a surface blends crossing and
    /// non-crossing entries, so the surface is partly transparent on one segment and leaks onto
    /// the next (a translucent sphere deviated by 15 levels at ¼ voxel) — and (b) shades a
    /// crossing segment with the gradient at the crossing. An empty slice (the default): no
    /// correction, segments shaded with the average of their front and back gradients.
    pub fn set_iso_values(&mut self, values: &[f64]) -> Result<(), RenderError> {
        if values.len() > MAX_SHADED_ISO_VALUES {
            return Err(RenderError::Params(format!(
                "{} iso values; shading knows at most {MAX_SHADED_ISO_VALUES}",
                values.len()
            )));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(RenderError::Params(format!("iso value {v} is not finite")));
        }
        self.iso_values = values.to_vec();
        Ok(())
    }

    /// The uploaded volume: its texture size, spacing and downsampling factor (> 1 means the
    /// volume did not fit and the user should be told).
    pub fn volume_texture(&self) -> &VolumeTexture {
        &self.volume
    }

    /// Sets the 1D TF for post-classification.
    pub fn set_tf_lut(&mut self, lut: &Lut1d) -> Result<(), RenderError> {
        check_range("the 1D TF", lut.range)?;
        self.lut = Some(tables::upload_lut(&self.device, &self.queue, lut)?);
        Ok(())
    }

    /// Classifies `volume` — the one given to [`Renderer::new`] — with `lut` for
    /// [`Technique::Pre`] (on the CPU; call again when the TF changes).
    pub fn set_preclassified(&mut self, volume: &Volume, lut: &Lut1d) -> Result<(), RenderError> {
        check_range("the 1D TF", lut.range)?;
        if volume
            .dims()
            .map(|d| d.div_ceil(self.volume.downsample as usize))
            != self.volume.dims.map(|d| d as usize)
        {
            return Err(RenderError::Volume {
                dims: volume.dims(),
                why: "it is not the volume this renderer was made for".to_owned(),
            });
        }
        self.classified = Some(preclass::upload(
            &self.device,
            &self.queue,
            volume,
            &self.volume,
            lut,
        )?);
        Ok(())
    }

    /// Sets the rasterized 2D TF for [`Technique::Tf2d`]; its gradient axis is in data units per
    /// world unit, as the 2D histogram's.
    pub fn set_tf2d(&mut self, table: &Table2d) -> Result<(), RenderError> {
        check_range("the 2D TF's value axis", table.domain.value)?;
        check_range("the 2D TF's gradient axis", table.domain.gradient)?;
        self.tf2d = Some(tables::upload_tf2d(&self.device, &self.queue, table)?);
        Ok(())
    }

    /// Sets the pre-integrated table (for [`Technique::Preintegrated`] and [`Technique::Iso`]);
    /// frames must step by the table's `step_len_world`.
    pub fn set_preint_table(&mut self, table: &PreintTable) -> Result<(), RenderError> {
        check_range("the pre-integrated table", table.params.range)?;
        let texture = tables::upload_preint(&self.device, &self.queue, table)?;
        self.table = Some((
            texture,
            table.params.step_len_world,
            table.params.opacity_unit_distance,
        ));
        Ok(())
    }

    /// Renders one frame and reads it back.
    pub fn render(&mut self, params: &RenderParams) -> Result<Image, RenderError> {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raycast frame"),
            });
        self.encode(&mut encoder, params)?;
        let Some(target) = &self.target else {
            return Err(RenderError::Params("no render target".to_owned()));
        };
        target.copy_to_readback(&mut encoder);
        captured(&self.device, || self.queue.submit([encoder.finish()]))
            .map_err(|e| RenderError::Params(format!("the device refused the frame: {e}")))?;
        target.read(&self.device)
    }

    /// Records one frame into the renderer's own offscreen target (an `rgba8unorm` texture of
    /// `params.size`, reused while the size stays) without reading it back, and returns the
    /// target's view: the egui bridge samples it. The caller submits `encoder`.
    pub fn encode(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        params: &RenderParams,
    ) -> Result<&wgpu::TextureView, RenderError> {
        let (uniforms, info) = self.uniforms(params)?;
        self.last_frame = info;
        self.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        if self.target.as_ref().is_none_or(|t| t.size != params.size) {
            self.target = Some(OffscreenTarget::new(&self.device, params.size)?);
        }
        // Compiled on first use of the technique; a handle, cheap to clone.
        let device = &self.device;
        let slot = &mut self.pipeline;
        let gradient_texture = uses_gradient_texture(self.gradients.is_some(), params.filter);
        let pipeline = captured(device, || {
            slot.pipeline(
                device,
                uniforms.flags[0],
                params.shading,
                uniforms.flags2[1],
                gradient_texture,
            )
            .clone()
        })
        .map_err(|e| RenderError::Params(format!("the ray-casting pipeline failed: {e}")))?;
        let Some(target) = &self.target else {
            return Err(RenderError::Params("no render target".to_owned()));
        };
        let record = |encoder: &mut wgpu::CommandEncoder| {
            let lut = self.lut.as_ref().unwrap_or(&self.placeholder);
            let table = self.table.as_ref().map_or(&self.placeholder, |(t, _, _)| t);
            let classified = self.classified.as_ref().unwrap_or(&self.placeholder_3d);
            let gradients = self
                .gradients
                .as_ref()
                .map_or(&self.placeholder_gradients, |g| &g.view);
            let tf2d = self
                .tf2d
                .as_ref()
                .map_or(&self.placeholder.view, |t| &t.view);
            let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("raycast"),
                layout: &self.pipeline.bind_group_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&self.volume.view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::TextureView(&lut.view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(&table.view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 6,
                        resource: wgpu::BindingResource::TextureView(tf2d),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: wgpu::BindingResource::TextureView(&classified.view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: wgpu::BindingResource::Sampler(&self.pipeline.volume_sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 7,
                        resource: wgpu::BindingResource::TextureView(gradients),
                    },
                    wgpu::BindGroupEntry {
                        binding: 8,
                        resource: wgpu::BindingResource::Sampler(&self.pipeline.gradient_sampler),
                    },
                ],
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("raycast"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        };
        captured(&self.device, || record(encoder))
            .map_err(|e| RenderError::Params(format!("the device refused the frame: {e}")))?;
        Ok(&target.view)
    }

    /// The uniform block for `params`, checking that the tables the technique needs are set.
    fn uniforms(&self, params: &RenderParams) -> Result<(RaycastUniforms, FrameInfo), RenderError> {
        let step = params.step_len_world;
        let unit = params.opacity_unit_distance;
        if !(step.is_finite() && step > 0.0) {
            return Err(RenderError::Params(format!(
                "step {step} world units is not a positive length"
            )));
        }
        if !(unit.is_finite() && unit > 0.0) {
            return Err(RenderError::Params(format!(
                "opacity unit distance {unit} world units is not a positive length"
            )));
        }
        let [w, h] = params.size;
        if w == 0 || h == 0 {
            return Err(RenderError::Params(format!(
                "image size {w}×{h} px is empty"
            )));
        }
        let vpt = self.volume.value_per_texel;
        let map = |range: [f64; 2]| {
            let span = range[1] - range[0];
            [(vpt / span) as f32, (-range[0] / span) as f32]
        };
        let mut info = FrameInfo::default();
        let mut rescale = 1.0;
        let (technique, table_map) = match params.technique {
            Technique::Tf2d => {
                if self.tf2d.is_none() {
                    return Err(RenderError::MissingTable("the 2D TF"));
                }
                (TECHNIQUE_TF2D, [0.0, 0.0])
            }
            Technique::Pre => {
                if self.classified.is_none() {
                    return Err(RenderError::MissingTable(
                        "pre-classification (the classified volume)",
                    ));
                }
                (TECHNIQUE_PRE, [0.0, 0.0])
            }
            Technique::Post => {
                if self.lut.is_none() {
                    return Err(RenderError::MissingTable("post-classification (1D TF)"));
                }
                (TECHNIQUE_POST, [0.0, 0.0])
            }
            Technique::Preintegrated | Technique::Iso => {
                let Some((table, table_step, table_unit)) = &self.table else {
                    return Err(RenderError::MissingTable("pre-integrated classification"));
                };
                if (table_step - step).abs() > 1e-6 * step {
                    if !params.allow_table_rescale {
                        return Err(RenderError::StepMismatch {
                            table: *table_step,
                            frame: step,
                        });
                    }
                    rescale = step / table_step;
                    info.table_rescale = Some(rescale);
                }
                if (table_unit - unit).abs() > 1e-6 * unit {
                    return Err(RenderError::Params(format!(
                        "the pre-integrated table was computed for an opacity unit distance of \
                         {table_unit} world units, the frame asks for {unit}"
                    )));
                }
                (TECHNIQUE_TABLE, map(table.range))
            }
        };
        let lut_map = self.lut.as_ref().map_or([0.0, 0.0], |l| map(l.range));
        let tf2d_map = self.tf2d.as_ref().map_or([0.0; 4], |t| {
            let [a, b] = map(t.value_range);
            let [c, d] = map(t.gradient_range);
            [a, b, c, d]
        });
        let extent = self.volume.extent_world;
        let frame = params.camera.matrices(extent, f64::from(w) / f64::from(h));
        let volume_from_world = camera::world_from_volume(extent).inverse().as_mat4();
        let diagonal = glam::DVec3::from_array(extent).length();
        let steps = (diagonal / step).ceil() + 2.0;
        if steps > f64::from(MAX_STEPS_PER_RAY) {
            return Err(RenderError::Params(format!(
                "step {step} world units needs {steps} samples per ray; at most \
                 {MAX_STEPS_PER_RAY}"
            )));
        }
        let clip = clip_box(&params.clip)?;
        let light = match params.light {
            Light::Headlight => [0.0; 4],
            Light::Fixed { direction } => {
                let d = glam::DVec3::from_array(direction);
                if !(d.is_finite() && d.length() > 0.0) {
                    return Err(RenderError::Params(format!(
                        "light direction {direction:?} is not a finite non-zero vector"
                    )));
                }
                let to_light = -d.normalize();
                [to_light.x as f32, to_light.y as f32, to_light.z as f32, 1.0]
            }
        };
        let mut iso_values = [0.0f32; 4];
        for (slot, v) in iso_values.iter_mut().zip(&self.iso_values) {
            *slot = (v / vpt) as f32;
        }
        let pixel_world_per_distance =
            2.0 * (0.5 * camera::FOV_Y_DEG).to_radians().tan() / f64::from(h);
        let eye = frame.eye_world;
        let (outline, outline_px) = match params.outline {
            Some(rgb) => ([rgb[0], rgb[1], rgb[2], 1.0], OUTLINE_WIDTH_PX),
            None => ([0.0; 4], 0.0),
        };
        let filter = match params.filter {
            Filter::Trilinear => FILTER_TRILINEAR,
            Filter::TricubicBspline => FILTER_TRICUBIC,
        };
        let s = self.volume.spacing;
        let bg = params.background;
        let l = params.lighting;
        let uniforms = RaycastUniforms {
            world_from_clip: frame.world_from_clip_f32().to_cols_array_2d(),
            volume_from_world: volume_from_world.to_cols_array_2d(),
            background: [bg[0], bg[1], bg[2], 1.0],
            viewport: [w as f32, h as f32, 0.0, 0.0],
            value_map: [lut_map[0], lut_map[1], table_map[0], table_map[1]],
            tf2d_map,
            march: [
                step as f32,
                (step / unit) as f32,
                steps as f32,
                rescale as f32,
            ],
            shading: [l.ambient, l.diffuse, l.specular, l.shininess],
            inv_two_spacing: [
                (0.5 / s[0]) as f32,
                (0.5 / s[1]) as f32,
                (0.5 / s[2]) as f32,
                0.0,
            ],
            flags: [
                technique,
                u32::from(params.shading),
                u32::from(params.jitter),
                u32::from(self.sampler_trilinear),
            ],
            clip_lo: [
                clip.min[0] as f32,
                clip.min[1] as f32,
                clip.min[2] as f32,
                0.0,
            ],
            clip_hi: [
                clip.max[0] as f32,
                clip.max[1] as f32,
                clip.max[2] as f32,
                0.0,
            ],
            eye_world: [
                eye.x as f32,
                eye.y as f32,
                eye.z as f32,
                pixel_world_per_distance as f32,
            ],
            extent_world: [
                extent[0] as f32,
                extent[1] as f32,
                extent[2] as f32,
                outline_px,
            ],
            outline,
            light,
            iso_values,
            flags2: [
                self.iso_values.len() as u32,
                filter,
                u32::from(self.pipeline.filterable),
                0,
            ],
            gradient_map: [
                self.gradients.as_ref().map_or(1.0, |g| g.scale),
                0.0,
                0.0,
                0.0,
            ],
        };
        Ok((uniforms, info))
    }
}

/// Whether a frame takes its gradients from the precomputed texture: only with trilinear
/// reconstruction, since the texture holds voxel central differences interpolated
/// trilinearly; the B-spline's smoothness is in its own derivatives, so a tricubic frame takes
/// central differences of the B-spline.
fn uses_gradient_texture(has_texture: bool, filter: Filter) -> bool {
    has_texture && filter == Filter::Trilinear
}

/// The clip box checked and intersected with [0, 1]³.
fn clip_box(clip: &ClipBox) -> Result<ClipBox, RenderError> {
    let mut out = ClipBox::default();
    for axis in 0..3 {
        let (lo, hi) = (clip.min[axis], clip.max[axis]);
        if !(lo.is_finite() && hi.is_finite() && lo.max(0.0) < hi.min(1.0)) {
            return Err(RenderError::Params(format!(
                "clip box {:?}–{:?} is empty inside the volume along axis {axis}",
                clip.min, clip.max
            )));
        }
        out.min[axis] = lo.max(0.0);
        out.max[axis] = hi.min(1.0);
    }
    Ok(out)
}

fn check_range(what: &str, range: [f64; 2]) -> Result<(), RenderError> {
    if range[0].is_finite() && range[1].is_finite() && range[0] < range[1] {
        Ok(())
    } else {
        Err(RenderError::Params(format!(
            "{what}: value range [{}, {}] is not finite with low < high",
            range[0], range[1]
        )))
    }
}
