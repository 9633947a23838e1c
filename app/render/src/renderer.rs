//! [`Renderer`]: one volume on one device, its tables, and the frame: the uniform block for the
//! frame's parameters, the pipeline of its [`Variant`], the bind groups and the draw.

use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::environment::Prefiltered;
use voltf_core::occupancy::VisibleValues;
use voltf_core::preint::PreintTable;
use voltf_core::preset::{Light, Technique};
use voltf_core::tf::two_d::Axis;
use voltf_core::tf::{Lut1d, Table2d};

use crate::error::RenderError;
use crate::error::captured;
use crate::passes::light_volume::{
    ClassKey, LightGrids, LightOutcome, LightRequest, Lighting, PassVariant,
};
use crate::passes::path_trace::PathTracer;
use crate::passes::raycast::{Classification, RaycastPipeline, RaycastUniforms, Variant};
use crate::renderer::offscreen::{Image, OffscreenTarget};
use crate::scene::camera;
use crate::scene::params::{
    ClipBox, ClipPlane, Filter, MAX_SHADED_ISO_VALUES, MAX_STEPS_PER_RAY, OUTLINE_WIDTH_PX,
    RenderParams, RendererOptions,
};
use crate::tables::channel_tables::ChannelRanges;
use crate::tables::corrected_lut::CorrectedLut;
use crate::tables::environment::{self, EnvironmentTexture};
use crate::tables::labels::Labels;
use crate::tables::preclass::{self, ClassifiedTexture};
use crate::tables::textures::{self, TableTexture, Tf2dTexture};
use crate::volume::brick_pool::{BrickStatus, BrickView};
use crate::volume::empty_space::SkipTexture;
use crate::volume::gpu_volume::GpuVolume;
use crate::volume::majorants::OpacityColumns;
use crate::volume::texture::{self, VolumeTexture};
use voltf_core::bricks::pyramid::BRICK_EDGE;

mod bind_groups;
mod channels;
mod labels;
pub mod offscreen;
mod path_accumulation;
pub mod path_traced;
mod queries;
mod query;
pub mod uploaded;

use bind_groups::{BindGroups, VolumeBindings};
use query::{QueryPass, QuerySlots};
pub use query::{QueryRequest, QueryResult};

/// Frames leap only when at least this fraction of the bricks is empty: the look-ups cost
/// time of their own (on lavapipe a pre-integrated 128³ frame with no empty brick took 1.55×
/// as long with them), which only enough empty space pays back.
pub const MIN_EMPTY_FRACTION: f64 = 0.25;

/// What the last frame did that the caller may want to show.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameInfo {
    /// `Some(d′/d)` when the pre-integrated table, computed for step d, was rescaled to the
    /// frame's step d′ ([`RenderParams::allow_table_rescale`]): an approximation until the
    /// table is recomputed.
    pub table_rescale: Option<f64>,
    /// With empty-space skipping asked for, the fraction of bricks the classification leaves
    /// empty (`None`: not asked for, or an intensity projection); the frame leaped only when it
    /// is at least [`MIN_EMPTY_FRACTION`](crate::MIN_EMPTY_FRACTION).
    pub empty_bricks: Option<f64>,
    /// How long the CPU took for the occupancy and distances the frame leaped with (once per
    /// table and filter), ms.
    pub occupancy_ms: Option<f64>,
    /// Whether the frame rebuilt the light or occlusion volume (its inputs changed).
    pub lighting_rebuilt: bool,
    /// A bricked volume's residency at the frame: `None` for a single texture.
    pub bricks: Option<BrickStatus>,
    /// How many bind groups the frame made: none when nothing it binds changed since an
    /// earlier frame (each group is kept per update rate, see
    /// [`raycast_groups`](crate::passes::raycast_groups)).
    pub bind_groups_made: u32,
}

/// What one [`Renderer::encode_pass`] records besides the frame's parameters.
#[derive(Clone, Copy, Default)]
struct PassOptions<'a> {
    /// A query pass into the query's own uniforms, buffer and target.
    query: Option<&'a QueryPass>,
    /// Bring every brick the view wants into the pool first.
    wait_for_bricks: bool,
    /// Only these rows, into the refining target.
    band: Option<[u32; 2]>,
    /// At most this many light passes (`None`: every one a rebuild needs).
    light_budget: Option<u32>,
    /// The light passes only, no frame.
    lighting_only: bool,
}

impl PassOptions<'_> {
    /// A frame that waits for its bricks ([`Renderer::render`]).
    const WAITING: Self = Self {
        query: None,
        wait_for_bricks: true,
        band: None,
        light_budget: None,
        lighting_only: false,
    };
}

/// What [`Renderer::encode_pass`] recorded.
enum Recorded {
    /// Nothing: a query's pipeline is still compiling.
    NotYet,
    /// The pass, and what the light passes did (`None`: nothing is lit).
    Pass { light: Option<LightOutcome> },
}

/// The renderer of one volume on one device.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: RaycastPipeline,
    gpu: Arc<GpuVolume>,
    lut: Option<TableTexture>,
    /// The TF behind `lut`'s row of step-corrected opacities, and the step it holds.
    lut_corrected: Option<CorrectedLut>,
    /// The pre-integrated table with the step and opacity unit distance it was computed for.
    table: Option<(TableTexture, f64, f64)>,
    classified: Option<ClassifiedTexture>,
    tf2d: Option<Tf2dTexture>,
    placeholder: TableTexture,
    placeholder_3d: ClassifiedTexture,
    /// The environment's pre-filtered layers ([`Renderer::set_environment`]).
    environment: Option<EnvironmentTexture>,
    environment_placeholder: EnvironmentTexture,
    environment_sampler: wgpu::Sampler,
    /// The path tracer, made on first use, and the accumulation of the view it traces.
    path_tracer: Option<PathTracer>,
    path: Option<path_accumulation::PathAccumulation>,
    /// The largest opacity per value column of the 1D TF and of the 2D TF (the path
    /// tracer's majorants), and the majorant grid made last with its key.
    lut_columns: Option<OpacityColumns>,
    tf2d_columns: Option<OpacityColumns>,
    path_majorants: Option<(path_accumulation::MajorantKey, wgpu::TextureView)>,
    /// The bind groups, made when what they bind changes.
    groups: BindGroups,
    uniforms: wgpu::Buffer,
    target: Option<OffscreenTarget>,
    /// The frame being drawn in bands of rows ([`Renderer::encode_rows`]), while `target`
    /// keeps the last finished one; the two swap when the last band is in.
    refining: Option<OffscreenTarget>,
    /// Iso values (data units) for shading at the iso crossing.
    iso_values: Vec<f64>,
    /// What each table source can colour ([`SkipSource`]), set with its table.
    visible: [Option<VisibleValues>; SkipSource::COUNT],
    /// Each source's distance texture per filter (trilinear, tricubic), built on first use.
    skip: [[Option<SkipTexture>; 2]; SkipSource::COUNT],
    skip_placeholder: SkipTexture,
    /// The light and occlusion volumes.
    lighting: Lighting,
    /// Bumped whenever a table or the iso values change (the light volumes' key).
    tables_generation: u64,
    /// A multi-channel image's LUT and table value ranges per drawn channel (its stacked
    /// tables are `lut` and `table`; [`Renderer::set_channel_luts`]).
    channel_ranges: ChannelRanges,
    /// The label map drawn with the volume, and its table.
    labels: Labels,
    last_frame: FrameInfo,
    /// The visibility and probe passes' buffers and targets.
    queries: QuerySlots,
}

/// The table a technique classifies with, for empty-space skipping.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SkipSource {
    /// The 1D LUT of post-classification.
    Lut = 0,
    /// The LUT the pre-classified volume was made with.
    Classified = 1,
    /// The pre-integrated (or iso) table.
    Table = 2,
    /// The 2D TF.
    Tf2d = 3,
}

impl SkipSource {
    const COUNT: usize = 4;

    /// The source of `technique`; `None` for the intensity projections, which read every
    /// sample (the largest, smallest or mean value depends on all of them).
    fn of(technique: Technique) -> Option<Self> {
        match technique {
            Technique::Post => Some(Self::Lut),
            Technique::Pre => Some(Self::Classified),
            Technique::Preintegrated | Technique::Iso => Some(Self::Table),
            Technique::Tf2d => Some(Self::Tf2d),
            Technique::Mip | Technique::Minip | Technique::Average => None,
        }
    }
}

impl Renderer {
    /// Uploads `volume` (downsampled if it exceeds the device's 3D texture size or
    /// [`texture::DEFAULT_MAX_TEXTURE_BYTES`]; see [`Renderer::volume_texture`]) and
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
        let gpu = GpuVolume::upload(device, queue, volume, options)?;
        Self::for_volume(device, queue, Arc::new(gpu))
    }

    /// A renderer of a volume already on `device` (shared with other renderers).
    pub fn for_volume(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        gpu: Arc<GpuVolume>,
    ) -> Result<Self, RenderError> {
        let filterable = gpu.texture.is_filterable(device.features());
        let pipeline = captured(device, || RaycastPipeline::new(device, filterable))
            .map_err(|e| RenderError::Params(format!("the ray-casting pipeline failed: {e}")))?;
        let placeholder = textures::placeholder(device, queue)?;
        let placeholder_3d = preclass::upload_rgba8(device, queue, [1, 1, 1], &[0; 4])?;
        let placeholder_gradients = texture::upload_3d(
            device,
            queue,
            "gradient placeholder",
            wgpu::TextureFormat::Rgba16Float,
            [1, 1, 1],
            8,
            &[0; 8],
        )?
        .create_view(&wgpu::TextureViewDescriptor::default());
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("raycast uniforms"),
            size: size_of::<RaycastUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let lighting = Lighting::new(device, pipeline.layouts.shared())?;
        // Bound as the page table when the volume is one texture.
        let placeholder_pages = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("page table placeholder"),
            size: 4,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let groups = BindGroups::new(
            device,
            &pipeline.layouts,
            &VolumeBindings {
                volume: &gpu.texture.view,
                volume_sampler: &pipeline.volume_sampler,
                gradients: gpu
                    .gradients
                    .as_ref()
                    .map_or(&placeholder_gradients, |g| &g.view),
                gradient_sampler: &pipeline.gradient_sampler,
                page_table: gpu
                    .pool
                    .as_ref()
                    .map_or(&placeholder_pages, |p| &p.page_table),
            },
        );
        Ok(Self {
            groups,
            device: device.clone(),
            queue: queue.clone(),
            lighting,
            tables_generation: 0,
            channel_ranges: ChannelRanges::default(),
            labels: Labels::new(device, queue)?,
            pipeline,
            gpu,
            lut: None,
            table: None,
            classified: None,
            tf2d: None,
            placeholder,
            placeholder_3d,
            uniforms,
            target: None,
            refining: None,
            iso_values: Vec::new(),
            visible: std::array::from_fn(|_| None),
            skip: std::array::from_fn(|_| [None, None]),
            skip_placeholder: SkipTexture::placeholder(device, queue)?,
            environment: None,
            environment_placeholder: environment::placeholder(device, queue)?,
            environment_sampler: environment::sampler(device),
            path_tracer: None,
            path: None,
            lut_columns: None,
            lut_corrected: None,
            tf2d_columns: None,
            path_majorants: None,
            last_frame: FrameInfo::default(),
            queries: QuerySlots::new(device),
        })
    }

    /// The uploaded volume this renderer draws (to share with another renderer).
    pub fn gpu_volume(&self) -> &Arc<GpuVolume> {
        &self.gpu
    }

    /// Whether trilinear reconstruction, and [`Filter::TricubicBspline`]'s eight trilinear
    /// fetches, use the hardware linear filter ([`RendererOptions::sampler_filtering`] on a
    /// filterable format: `r8unorm`, `r32float` with `FLOAT32_FILTERABLE`) or are computed in
    /// the shader from `textureLoad`s.
    pub fn tricubic_uses_sampler(&self) -> bool {
        self.gpu.sampler_trilinear
    }

    /// Whether gradients come from the precomputed texture
    /// ([`RendererOptions::gradient_texture`]) rather than central differences in the shader.
    pub fn has_gradient_texture(&self) -> bool {
        self.gpu.gradients.is_some()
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
        self.tables_generation += 1;
        Ok(())
    }

    /// The uploaded volume: its texture size, spacing and downsampling factor (> 1 means the
    /// volume did not fit and the user should be told).
    pub fn volume_texture(&self) -> &VolumeTexture {
        &self.gpu.texture
    }

    /// The frame target's view (the last frame drawn or resolved), if any.
    pub fn frame_view(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().map(|t| &t.view)
    }

    /// Sets the environment that frames with [`RenderParams::environment`] are lit by.
    pub fn set_environment(&mut self, prefiltered: &Prefiltered) -> Result<(), RenderError> {
        self.environment = Some(environment::upload(&self.device, &self.queue, prefiltered)?);
        Ok(())
    }

    /// Sets the 1D TF for post-classification.
    pub fn set_tf_lut(&mut self, lut: &Lut1d) -> Result<(), RenderError> {
        check_range("the 1D TF", lut.range)?;
        self.lut = Some(textures::upload_lut(&self.device, &self.queue, lut)?);
        self.lut_corrected = Some(CorrectedLut::new(lut.rgba.clone()));
        self.lut_columns = Some(OpacityColumns::of_rows(
            lut.range,
            lut.rgba.len(),
            &lut.rgba,
        ));
        self.set_visible(SkipSource::Lut, VisibleValues::of_lut(lut));
        Ok(())
    }

    /// Classifies `volume` — the one given to [`Renderer::new`] — with `lut` for
    /// [`Technique::Pre`] (on the CPU; call again when the TF changes).
    pub fn set_preclassified(&mut self, volume: &Volume, lut: &Lut1d) -> Result<(), RenderError> {
        check_range("the 1D TF", lut.range)?;
        if self.gpu.pool.is_some() {
            return Err(RenderError::Volume {
                dims: volume.dims(),
                why: "pre-classification needs the volume in one texture; this one is bricked \
                      (use post-classification or pre-integration)"
                    .to_owned(),
            });
        }
        if volume
            .dims()
            .map(|d| d.div_ceil(self.gpu.texture.downsample as usize))
            != self.gpu.texture.dims.map(|d| d as usize)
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
            &self.gpu.texture,
            lut,
        )?);
        self.set_visible(SkipSource::Classified, VisibleValues::of_lut(lut));
        Ok(())
    }

    /// Sets the rasterized 2D TF for [`Technique::Tf2d`]; its gradient axis is in data units per
    /// world unit, as the 2D histogram's.
    ///
    /// Its vertical and third axes may be |∇f| or f″ along ∇f (computed per sample from the
    /// reconstructed field); an axis that reads another channel is refused here.
    pub fn set_tf2d(&mut self, table: &Table2d) -> Result<(), RenderError> {
        check_range("the 2D TF's value axis", table.domain.value)?;
        check_range("the 2D TF's gradient axis", table.domain.gradient)?;
        for axis in [Some(table.axis), table.third].into_iter().flatten() {
            if let Axis::Channel(c) = axis {
                return Err(RenderError::Params(format!(
                    "the 2D TF's {} reads channel {c}: a two-channel TF needs a multi-channel \
                     image",
                    if axis == table.axis {
                        "vertical axis"
                    } else {
                        "third axis"
                    }
                )));
            }
        }
        if table.third.is_some() {
            check_range("the 2D TF's third axis", table.third_range)?;
        }
        self.tf2d = Some(textures::upload_tf2d(&self.device, &self.queue, table)?);
        self.tf2d_columns = Some(OpacityColumns::of_rows(
            table.domain.value,
            table.width,
            &table.rgba,
        ));
        self.set_visible(SkipSource::Tf2d, VisibleValues::of_tf2d(table));
        Ok(())
    }

    /// Sets the pre-integrated table (for [`Technique::Preintegrated`] and [`Technique::Iso`]);
    /// frames must step by the table's `step_len_world`.
    pub fn set_preint_table(&mut self, table: &PreintTable) -> Result<(), RenderError> {
        check_range("the pre-integrated table", table.params.range)?;
        let texture = textures::upload_preint(&self.device, &self.queue, table)?;
        self.table = Some((
            texture,
            table.params.step_len_world,
            table.params.opacity_unit_distance,
        ));
        self.set_visible(SkipSource::Table, VisibleValues::of_preint(table));
        Ok(())
    }

    /// Records what `source`'s new table can colour; its distance textures follow on the next
    /// frame that skips with it.
    fn set_visible(&mut self, source: SkipSource, visible: VisibleValues) {
        self.tables_generation += 1;
        self.visible[source as usize] = Some(visible);
        self.skip[source as usize] = [None, None];
    }

    /// The distance texture a frame of `technique` with `filter` leaps with (built now if its
    /// table changed since the last), or `None` when it does not skip.
    fn skip_texture(&mut self, params: &RenderParams) -> Result<Option<&SkipTexture>, RenderError> {
        let Some(source) = SkipSource::of(params.technique) else {
            return Ok(None);
        };
        if !params.empty_space_skipping {
            return Ok(None);
        }
        let Some(visible) = &self.visible[source as usize] else {
            return Ok(None);
        };
        let tricubic = params.filter == Filter::TricubicBspline;
        let slot = &mut self.skip[source as usize][usize::from(tricubic)];
        if slot.is_none() && self.gpu.channels > 1 {
            let built = self.channel_skip_texture(source, tricubic)?;
            self.skip[source as usize][usize::from(tricubic)] = Some(built);
        }
        let slot = &mut self.skip[source as usize][usize::from(tricubic)];
        if slot.is_none() {
            let bricks = self.gpu.bricks.for_filter(tricubic);
            // The 2D TF's gradients are bounded per brick when they come from the texture.
            let gradient_max = self
                .gpu
                .gradients
                .as_ref()
                .filter(|_| {
                    source == SkipSource::Tf2d && uses_gradient_texture(true, params.filter)
                })
                .map(|g| g.brick_max.as_slice());
            *slot = Some(SkipTexture::build(
                &self.device,
                &self.queue,
                bricks,
                visible,
                gradient_max,
                self.labels.boundaries.as_deref(),
            )?);
        }
        Ok(slot.as_ref())
    }

    /// Renders one frame and reads it back.
    pub fn render(&mut self, params: &RenderParams) -> Result<Image, RenderError> {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("raycast frame"),
            });
        self.encode_pass(&mut encoder, params, &PassOptions::WAITING)?;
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
        self.encode_pass(encoder, params, &PassOptions::default())?;
        let Some(target) = &self.target else {
            return Err(RenderError::Params("no render target".to_owned()));
        };
        Ok(&target.view)
    }

    /// Records rows `rows[0]..rows[1]` (from the top) of the frame `params` into a second
    /// target, which the first band (row 0) clears: a frame drawn in bands over several
    /// submissions, so that no one submission holds the queue for a whole slow frame, while
    /// the target [`Renderer::encode`] returns keeps the last finished frame. The band that
    /// reaches the last row finishes the frame: the targets swap, and its view is returned
    /// (`None` before). The pixels equal one [`Renderer::encode`] of `params`. With
    /// `built_lighting` the band reads the light and occlusion grids as they stand (built by
    /// [`Renderer::encode_lighting`]; an error when there are none) instead of rebuilding
    /// what changed. The caller submits `encoder`.
    pub fn encode_rows(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        params: &RenderParams,
        rows: [u32; 2],
        built_lighting: bool,
    ) -> Result<Option<&wgpu::TextureView>, RenderError> {
        let height = params.size[1];
        let rows = [rows[0].min(height), rows[1].min(height)];
        if rows[0] >= rows[1] {
            return Err(RenderError::Params(format!(
                "rows {}..{} of a frame {height} rows high",
                rows[0], rows[1]
            )));
        }
        let options = PassOptions {
            band: Some(rows),
            light_budget: built_lighting.then_some(0),
            ..PassOptions::default()
        };
        self.encode_pass(encoder, params, &options)?;
        if rows[1] < height {
            return Ok(None);
        }
        std::mem::swap(&mut self.target, &mut self.refining);
        Ok(self.target.as_ref().map(|t| &t.view))
    }

    /// Reads back the last finished frame (what [`Renderer::encode`] or the last band of
    /// [`Renderer::encode_rows`] left in the target), without drawing.
    pub fn read_frame(&self) -> Result<Image, RenderError> {
        let Some(target) = &self.target else {
            return Err(RenderError::Params("no frame drawn yet".to_owned()));
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame readback"),
            });
        target.copy_to_readback(&mut encoder);
        self.queue.submit([encoder.finish()]);
        target.read(&self.device)
    }

    /// [`Renderer::render`] in bands of `rows_per_band` rows, each its own submission
    /// ([`Renderer::encode_rows`]).
    pub fn render_in_bands(
        &mut self,
        params: &RenderParams,
        rows_per_band: u32,
    ) -> Result<Image, RenderError> {
        let height = params.size[1];
        let mut start = 0;
        while start < height {
            let end = start.saturating_add(rows_per_band.max(1)).min(height);
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("raycast band"),
                });
            self.encode_rows(&mut encoder, params, [start, end], false)?;
            captured(&self.device, || self.queue.submit([encoder.finish()]))
                .map_err(|e| RenderError::Params(format!("the device refused the band: {e}")))?;
            start = end;
        }
        self.read_frame()
    }

    /// Records at most `max_passes` of the light and occlusion passes that `params` needs
    /// rebuilt, and no frame: a rebuild spread over several submissions (each a slice of the
    /// sweep or four layers of the occlusion grid), so that none holds the queue for long.
    /// Frames read the last complete grids until the rebuild is in. The caller submits
    /// `encoder`. `None` when `params` lights nothing.
    pub fn encode_lighting(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        params: &RenderParams,
        max_passes: u32,
    ) -> Result<Option<LightOutcome>, RenderError> {
        let options = PassOptions {
            light_budget: Some(max_passes),
            lighting_only: true,
            ..PassOptions::default()
        };
        match self.encode_pass(encoder, params, &options)? {
            Recorded::Pass { light } => Ok(light),
            Recorded::NotYet => Ok(None),
        }
    }

    /// Records a frame ([`Renderer::encode`]), with `band` only those rows into the refining
    /// target ([`Renderer::encode_rows`]), or with `query` a query pass into the query's own
    /// uniforms, buffer and target ([`PassOptions`]). [`Recorded::NotYet`], with nothing
    /// recorded, while a query's pipeline is still compiling on its worker thread. A bricked volume's pool is brought
    /// towards the view first; with `wait_for_bricks` until every brick it wants is resident.
    fn encode_pass(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        params: &RenderParams,
        options: &PassOptions<'_>,
    ) -> Result<Recorded, RenderError> {
        let PassOptions {
            query,
            wait_for_bricks,
            band,
            light_budget,
            lighting_only,
        } = *options;
        let lit = !params.technique.is_intensity_projection()
            && (params.shadows.is_some() || params.occlusion.is_some());
        if lighting_only && !lit {
            // Nothing to build: none of the frame's set-up either.
            return Ok(Recorded::Pass { light: None });
        }
        self.check_channel_technique(params.technique)?;
        if query.is_some() && self.gpu.channels > 1 {
            return Err(RenderError::Params(
                "the probe and visibility queries read one channel; this view draws several"
                    .to_owned(),
            ));
        }
        let (mut uniforms, mut info) = self.uniforms(params)?;
        if let (Some(lut), Some(corrected)) = (&self.lut, &mut self.lut_corrected) {
            corrected.update(&self.queue, &lut.texture, uniforms.step_over_unit);
        }
        info.bricks = self.update_bricks(params, wait_for_bricks)?;
        if let Some(query) = query {
            query.adjust(&mut uniforms);
        }
        let uniform_buffer = match query {
            Some(q) => self.queries.slot(q.kind).uniforms.clone(),
            None => self.uniforms.clone(),
        };
        let query_buffer = self
            .queries
            .slot(query.map_or(crate::passes::query::QueryKind::Visibility, |q| q.kind))
            .storage
            .clone();
        let skipping = match self.skip_texture(params)? {
            Some(skip) => {
                info.empty_bricks = Some(skip.empty_fraction);
                info.occupancy_ms = Some(skip.build_time.as_secs_f64() * 1e3);
                // A label's surface may lie where the intensity TF is empty: the bricks that
                // hold a label boundary are occupied (when the map's grid is the texture's).
                skip.empty_fraction >= MIN_EMPTY_FRACTION
                    && (!self.labels.set || self.labels.boundaries.is_some())
            }
            None => false,
        };
        let gradient_texture = uses_gradient_texture(self.gpu.gradients.is_some(), params.filter);
        let classification = Classification::of(params.technique);
        let variant = Variant {
            classification,
            shading: params.shading,
            tricubic: params.filter == Filter::TricubicBspline,
            sampler: self.gpu.sampler_trilinear,
            packing: self.gpu.texture.packing,
            gradient_texture,
            skipping,
            shadows: lit && params.shadows.is_some(),
            occlusion: lit && params.occlusion.is_some(),
            query: query.map_or(crate::passes::query::QueryKind::None, |q| q.kind),
            bricked: self.gpu.pool.is_some(),
            environment: params.shading && params.environment.is_some(),
            channels: self.gpu.channels,
            labels: self.labels.set,
        };
        // A query's pipeline compiles off the caller's (the UI's) thread; until it is ready
        // nothing is recorded (before the light passes, which mark their grids built).
        let ready = match query {
            Some(_) => match self.pipeline.pipeline_if_ready(&self.device, variant) {
                Some(pipeline) => Some(pipeline),
                None => return Ok(Recorded::NotYet),
            },
            None => None,
        };
        let groups_before = self.groups.made();
        let frame_group = self
            .groups
            .frame(&self.device, &self.pipeline.layouts, &uniform_buffer);
        let classification_group = self.classification_group(params, skipping);
        let mut grids = LightGrids::default();
        let mut light = None;
        if lit {
            let mut request =
                self.light_request(params, &uniforms, classification, gradient_texture)?;
            request.max_passes = light_budget;
            let shared = [&frame_group, &self.groups.volume, &classification_group];
            let outcome =
                self.lighting
                    .prepare(&self.device, &self.queue, encoder, shared, &request)?;
            grids = outcome.grids;
            info.lighting_rebuilt = outcome.passes > 0;
            light = Some(outcome);
            if !outcome.ready && !lighting_only {
                return Err(RenderError::Params(
                    "the light volume is not built yet".to_owned(),
                ));
            }
        }
        let lighting_group = self.groups.lighting(
            &self.device,
            &self.pipeline.layouts,
            [
                self.lighting.light_buffer(),
                self.lighting.occlusion_buffer(),
                &query_buffer,
            ],
            &self
                .environment
                .as_ref()
                .unwrap_or(&self.environment_placeholder)
                .view,
            &self.environment_sampler,
        );
        info.bind_groups_made = (self.groups.made() - groups_before) as u32;
        uniforms.light_dims = grids.light_dims;
        uniforms.light_bias = grids.light_bias;
        uniforms.occlusion_dims = grids.occlusion_dims;
        uniforms.shadow_strength = params.shadows.map_or(0.0, |s| s.strength.clamp(0.0, 1.0));
        uniforms.occlusion_strength = params.occlusion.map_or(0.0, |o| o.strength.clamp(0.0, 1.0));
        self.queue
            .write_buffer(&uniform_buffer, 0, bytemuck::bytes_of(&uniforms));
        if lighting_only {
            return Ok(Recorded::Pass { light });
        }
        let target_size = query.map_or(params.size, |q| q.target_size);
        let target_slot = if let Some(q) = query {
            self.queue.write_buffer(
                &query_buffer,
                0,
                bytemuck::bytes_of(&q.initial_record(&self.gpu.texture)),
            );
            &mut self.queries.slot_mut(q.kind).target
        } else {
            self.last_frame = info;
            if band.is_some() {
                &mut self.refining
            } else {
                &mut self.target
            }
        };
        if target_slot.as_ref().is_none_or(|t| t.size != target_size) {
            *target_slot = Some(OffscreenTarget::new(&self.device, target_size)?);
        }
        // Compiled on first use of the technique; a handle, cheap to clone.
        let device = &self.device;
        let slot = &mut self.pipeline;
        let pipeline = match ready {
            Some(pipeline) => pipeline,
            None => captured(device, || slot.pipeline(device, variant).clone()).map_err(|e| {
                RenderError::Params(format!("the ray-casting pipeline failed: {e}"))
            })?,
        };
        let target = match (query, band) {
            (Some(q), _) => &self.queries.slot(q.kind).target,
            (None, Some(_)) => &self.refining,
            (None, None) => &self.target,
        };
        // A later band keeps the rows before it.
        let load = match band {
            Some([first, _]) if first > 0 => wgpu::LoadOp::Load,
            _ => wgpu::LoadOp::Clear(wgpu::Color::BLACK),
        };
        let Some(target) = target else {
            return Err(RenderError::Params("no render target".to_owned()));
        };
        let record = |encoder: &mut wgpu::CommandEncoder| {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("raycast"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let Some([first, end]) = band {
                pass.set_scissor_rect(0, first, target_size[0], end - first);
            }
            pass.set_pipeline(&pipeline);
            let groups = [
                &frame_group,
                &self.groups.volume,
                &classification_group,
                &lighting_group,
            ];
            for (group, bound) in (0..).zip(groups) {
                pass.set_bind_group(group, bound, &[]);
            }
            pass.draw(0..3, 0..1);
        };
        captured(&self.device, || record(encoder))
            .map_err(|e| RenderError::Params(format!("the device refused the frame: {e}")))?;
        if let Some(q) = query {
            self.queries.slot(q.kind).copy_to_readback(encoder);
        }
        Ok(Recorded::Pass { light })
    }

    /// Group 2 for `params`: the tables, and the brick distances a frame that is `skipping`
    /// leaps with (a placeholder when it does not).
    fn classification_group(&mut self, params: &RenderParams, skipping: bool) -> wgpu::BindGroup {
        let lut = self.lut.as_ref().unwrap_or(&self.placeholder);
        let table = self.table.as_ref().map_or(&self.placeholder, |(t, _, _)| t);
        let classified = self.classified.as_ref().unwrap_or(&self.placeholder_3d);
        let tf2d = self
            .tf2d
            .as_ref()
            .map_or(&self.placeholder.view, |t| &t.view);
        let distances = SkipSource::of(params.technique)
            .filter(|_| skipping)
            .and_then(|source| {
                let tricubic = params.filter == Filter::TricubicBspline;
                self.skip[source as usize][usize::from(tricubic)].as_ref()
            })
            .unwrap_or(&self.skip_placeholder);
        let views = [
            &lut.view,
            &table.view,
            &classified.view,
            tf2d,
            &distances.view,
            &self.labels.texture.view,
            &self.labels.table.view,
        ]
        .map(Clone::clone);
        self.groups
            .classification(&self.device, &self.pipeline.layouts, views)
    }

    /// Brings a bricked volume's pool towards `params`' view (see [`BrickPool::update`]);
    /// `None` for a single texture.
    fn update_bricks(
        &self,
        params: &RenderParams,
        wait: bool,
    ) -> Result<Option<BrickStatus>, RenderError> {
        let Some(pool) = &self.gpu.pool else {
            return Ok(None);
        };
        let [w, h] = params.size;
        let extent = self.gpu.texture.extent_world;
        let frame = params.camera.matrices(
            extent,
            &self.gpu.texture.placement,
            f64::from(w) / f64::from(h.max(1)),
            params.projection,
        );
        let view = BrickView {
            eye_world: frame.eye_world,
            world_from_volume: camera::world_from_volume(extent),
            pixel_world_per_distance: frame.view_height_per_distance / f64::from(h.max(1)),
            spacing_world: self.gpu.texture.spacing,
        };
        let source = SkipSource::of(params.technique);
        let visible = if self.gpu.channels > 1 {
            source.map(|source| self.channel_visible(source))
        } else {
            source
                .and_then(|source| self.visible[source as usize].as_ref())
                .map(std::slice::from_ref)
        };
        pool.update(&self.queue, &view, visible, wait).map(Some)
    }

    /// What the light passes need for `params`.
    fn light_request(
        &self,
        params: &RenderParams,
        uniforms: &RaycastUniforms,
        classification: Classification,
        gradient_texture: bool,
    ) -> Result<LightRequest, RenderError> {
        let table_step_world = self.table.as_ref().map_or(1.0, |(_, step, _)| *step);
        let mut clip_and_units = [0u32; 33];
        let words = uniforms
            .clip_lo
            .iter()
            .chain(&uniforms.clip_hi)
            .chain(uniforms.clip_planes.iter().flatten())
            .map(|v| v.to_bits())
            .chain([
                uniforms.clip_plane_count,
                (params.opacity_unit_distance as f32).to_bits(),
                (table_step_world as f32).to_bits(),
            ]);
        for (slot, word) in clip_and_units.iter_mut().zip(words) {
            *slot = word;
        }
        let extent = self.gpu.texture.extent_world;
        let shadow = match params.shadows {
            Some(shadows) => {
                let travel = match params.light {
                    Light::Headlight => {
                        let [w, h] = params.size;
                        let frame = params.camera.matrices(
                            extent,
                            &self.gpu.texture.placement,
                            f64::from(w) / f64::from(h.max(1)),
                            params.projection,
                        );
                        frame
                            .view_from_world
                            .inverse()
                            .transform_vector3(glam::DVec3::NEG_Z)
                    }
                    Light::Fixed { direction } => {
                        self.gpu.texture.placement.world_from_scene()
                            * glam::DVec3::from_array(direction)
                    }
                };
                let travel = travel.normalize_or_zero();
                if travel == glam::DVec3::ZERO || !travel.is_finite() {
                    return Err(RenderError::Params(
                        "the shadows' light has no direction".to_owned(),
                    ));
                }
                if !(shadows.softness.is_finite() && shadows.strength.is_finite()) {
                    return Err(RenderError::Params(format!(
                        "shadow strength {} and softness {} must be finite",
                        shadows.strength, shadows.softness
                    )));
                }
                Some((travel.to_array(), shadows.softness.clamp(0.0, 1.0)))
            }
            None => None,
        };
        let occlusion_radius_world = match params.occlusion {
            Some(o)
                if o.radius_world.is_finite() && o.radius_world > 0.0 && o.strength.is_finite() =>
            {
                Some(o.radius_world)
            }
            Some(o) => {
                return Err(RenderError::Params(format!(
                    "ambient occlusion radius {} world units and strength {} must be finite, \
                     the radius positive",
                    o.radius_world, o.strength
                )));
            }
            None => None,
        };
        Ok(LightRequest {
            class: ClassKey {
                tables_generation: self.tables_generation,
                variant: PassVariant {
                    classification,
                    tricubic: params.filter == Filter::TricubicBspline,
                    sampler: self.gpu.sampler_trilinear,
                    packing: self.gpu.texture.packing,
                    gradient_texture,
                    bricked: self.gpu.pool.is_some(),
                    channels: self.gpu.channels,
                    labels: self.labels.set,
                },
                clip_and_units,
            },
            texture_dims: self.gpu.texture.dims,
            extent_world: extent,
            opacity_unit_distance: params.opacity_unit_distance,
            table_step_world,
            shadow,
            occlusion_radius_world,
            may_lag: params.lighting_may_lag,
            max_passes: None,
        })
    }

    /// Builds the light and occlusion volumes `params` asks for, from scratch, and waits for
    /// the GPU: how long the build takes (what a TF edit or a light move costs the next
    /// frame). `None` when `params` asks for neither.
    pub fn lighting_build_time(
        &mut self,
        params: &RenderParams,
    ) -> Result<Option<std::time::Duration>, RenderError> {
        if params.technique.is_intensity_projection()
            || (params.shadows.is_none() && params.occlusion.is_none())
        {
            return Ok(None);
        }
        let (uniforms, _) = self.uniforms(params)?;
        self.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let gradient_texture = uses_gradient_texture(self.gpu.gradients.is_some(), params.filter);
        let request = self.light_request(
            params,
            &uniforms,
            Classification::of(params.technique),
            gradient_texture,
        )?;
        let frame_group = self
            .groups
            .frame(&self.device, &self.pipeline.layouts, &self.uniforms);
        let classification_group = self.classification_group(params, false);
        self.lighting.invalidate();
        // Everything queued so far first, so the clock sees only the light passes.
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let started = std::time::Instant::now();
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("light volumes"),
            });
        self.lighting.prepare(
            &self.device,
            &self.queue,
            &mut encoder,
            [&frame_group, &self.groups.volume, &classification_group],
            &request,
        )?;
        captured(&self.device, || self.queue.submit([encoder.finish()])).map_err(|e| {
            RenderError::Params(format!("the device refused the light passes: {e}"))
        })?;
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        Ok(Some(started.elapsed()))
    }

    /// The light and occlusion volumes as the last frame built them.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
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
        let vpt = self.gpu.texture.value_per_texel;
        let map = |range: [f64; 2]| {
            let span = range[1] - range[0];
            [(vpt / span) as f32, (-range[0] / span) as f32]
        };
        let mut info = FrameInfo::default();
        let mut rescale = 1.0;
        let table_map = match params.technique {
            Technique::Tf2d => {
                if self.tf2d.is_none() {
                    return Err(RenderError::MissingTable("the 2D TF"));
                }
                [0.0, 0.0]
            }
            Technique::Pre => {
                if self.classified.is_none() {
                    return Err(RenderError::MissingTable(
                        "pre-classification (the classified volume)",
                    ));
                }
                [0.0, 0.0]
            }
            Technique::Post | Technique::Mip | Technique::Minip | Technique::Average => {
                if self.lut.is_none() {
                    return Err(RenderError::MissingTable("the 1D TF"));
                }
                [0.0, 0.0]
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
                map(table.range)
            }
        };
        let lut_map = self.lut.as_ref().map_or([0.0, 0.0], |l| map(l.range));
        let tf2d_map = self.tf2d.as_ref().map_or([0.0; 4], |t| {
            let [a, b] = map(t.value_range);
            let [c, d] = map(t.gradient_range);
            [a, b, c, d]
        });
        let tf2d_third = self
            .tf2d
            .as_ref()
            .and_then(|t| t.third.map(|axis| (axis, map(t.third_range))));
        let extent = self.gpu.texture.extent_world;
        let placement = self.gpu.texture.placement;
        let frame = params.camera.matrices(
            extent,
            &placement,
            f64::from(w) / f64::from(h),
            params.projection,
        );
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
        let (clip_planes, clip_plane_count) = clip_planes(&params.clip_planes)?;
        let (to_light_world, light_fixed) = match params.light {
            Light::Headlight => ([0.0; 3], 0),
            Light::Fixed { direction } => {
                let d = glam::DVec3::from_array(direction);
                if !(d.is_finite() && d.length() > 0.0) {
                    return Err(RenderError::Params(format!(
                        "light direction {direction:?} is not a finite non-zero vector"
                    )));
                }
                // The direction is given in scene space (y up, what the user sees).
                let to_light = placement.world_from_scene() * -d.normalize();
                (f32x3(to_light.to_array()), 1)
            }
        };
        let environment = self.environment_uniforms(params, &frame, &placement)?;
        let mut iso_values = [0.0f32; 4];
        for (slot, v) in iso_values.iter_mut().zip(&self.iso_values) {
            *slot = (v / vpt) as f32;
        }
        // Orthographic: exact at the orbit's centre, the outline's width drifting a little
        // with depth.
        let pixel_world_per_distance = frame.view_height_per_distance / f64::from(h);
        let (outline_rgb, outline_width_px) = match params.outline {
            Some(rgb) => (rgb, OUTLINE_WIDTH_PX),
            None => ([0.0; 3], 0.0),
        };
        let s = self.gpu.texture.spacing;
        let l = params.lighting;
        let uniforms = RaycastUniforms {
            world_from_clip: frame.world_from_clip_f32().to_cols_array_2d(),
            volume_from_world: volume_from_world.to_cols_array_2d(),
            background_rgb: params.background,
            volume_texel_scale: self.gpu.texture.unpack[0],
            clip_lo: f32x3(clip.min),
            jitter: u32::from(params.jitter),
            clip_hi: f32x3(clip.max),
            volume_texel_offset: self.gpu.texture.unpack[1],
            eye_world: f32x3(frame.eye_world.to_array()),
            pixel_world_per_distance: pixel_world_per_distance as f32,
            extent_world: f32x3(extent),
            outline_width_px,
            outline_rgb,
            iso_count: self.iso_values.len() as u32,
            to_light_world,
            light_fixed,
            inv_two_spacing_world: f32x3(s.map(|s| 0.5 / s)),
            gradient_scale: self.gpu.gradients.as_ref().map_or(1.0, |g| g.scale),
            iso_values,
            viewport_px: [w as f32, h as f32],
            lut_scale: lut_map[0],
            lut_offset: lut_map[1],
            table_scale: table_map[0],
            table_offset: table_map[1],
            tf2d_value_scale: tf2d_map[0],
            tf2d_value_offset: tf2d_map[1],
            tf2d_gradient_scale: tf2d_map[2],
            tf2d_gradient_offset: tf2d_map[3],
            step_len_world: step as f32,
            step_over_unit: (step / unit) as f32,
            max_steps: steps as f32,
            table_rescale: rescale as f32,
            ambient: l.ambient,
            diffuse: l.diffuse,
            specular: l.specular,
            shininess: l.shininess,
            clip_planes,
            clip_plane_count,
            brick_voxels: self.gpu.bricks.trilinear.brick as f32,
            // Set by `encode` once the light passes know their grids.
            light_dims: [0; 3],
            shadow_strength: 0.0,
            occlusion_dims: [0; 3],
            occlusion_strength: 0.0,
            light_bias: [0.0; 3],
            light_pad: 0.0,
            volume_dims: self.gpu.texture.dims.map(|d| d as f32),
            brick_edge_voxels: BRICK_EDGE as u32,
            page_grid: self.gpu.pool.as_ref().map_or([1; 3], |p| p.page_grid),
            brick_pad0: 0,
            pool_slots: self.gpu.pool.as_ref().map_or([1; 3], |p| p.slots_per_axis),
            brick_pad1: 0,
            environment_x: environment.rows[0],
            environment_strength: environment.strength,
            environment_y: environment.rows[1],
            environment_specular_layer: environment.specular_layer,
            environment_z: environment.rows[2],
            environment_last_layer: environment.last_layer,
            channel_lut_scale: [0.0; 4],
            channel_lut_offset: [0.0; 4],
            channel_table_scale: [0.0; 4],
            channel_table_offset: [0.0; 4],
            label_count: 0,
            label_restrict: 0,
            label_pad0: 0,
            label_pad1: 0,
            tf2d_axis: self.tf2d.as_ref().map_or(0, |t| axis_code(t.axis)),
            tf2d_third_axis: tf2d_third.map_or(TF2D_AXIS_NONE, |(axis, _)| axis_code(axis)),
            tf2d_third_scale: tf2d_third.map_or(0.0, |(_, m)| m[0]),
            tf2d_third_offset: tf2d_third.map_or(0.0, |(_, m)| m[1]),
            tf2d_layers: self.tf2d.as_ref().map_or(1, |t| t.layers as u32),
            tf2d_pad0: 0,
            tf2d_pad1: 0,
            tf2d_pad2: 0,
            channel_tf2d_axis: [TF2D_AXIS_NONE; 4],
            channel_tf2d_third_axis: [TF2D_AXIS_NONE; 4],
            channel_tf2d_w_scale: [0.0; 4],
            channel_tf2d_w_offset: [0.0; 4],
            channel_tf2d_u_scale: [0.0; 4],
            channel_tf2d_u_offset: [0.0; 4],
            channel_tf2d_v_scale: [0.0; 4],
            channel_tf2d_v_offset: [0.0; 4],
        };
        let mut uniforms = uniforms;
        self.channel_uniforms(&mut uniforms)?;
        self.label_uniforms(&mut uniforms);
        Ok((uniforms, info))
    }

    /// The environment's part of the uniforms: `environment_from_world` (the scene's frame,
    /// or the camera's, turned about up by the rotation), the strength and the specular layer
    /// for the shininess. Zero when the frame is not lit by an environment.
    fn environment_uniforms(
        &self,
        params: &RenderParams,
        frame: &camera::FrameMatrices,
        placement: &crate::scene::placement::Placement,
    ) -> Result<EnvironmentUniforms, RenderError> {
        let Some(light) = params.environment.filter(|_| params.shading) else {
            return Ok(EnvironmentUniforms::default());
        };
        let Some(texture) = &self.environment else {
            return Err(RenderError::MissingTable("the environment map"));
        };
        if !(light.strength.is_finite() && light.strength >= 0.0 && light.rotation_deg.is_finite())
        {
            return Err(RenderError::Params(format!(
                "environment strength {} and rotation {}° must be finite, the strength ≥ 0",
                light.strength, light.rotation_deg
            )));
        }
        let frame_from_world = if light.follow_camera {
            glam::DMat3::from_mat4(frame.view_from_world)
        } else {
            placement.scene_from_world
        };
        // Turning the environment by +θ about up looks directions up turned by −θ.
        let environment_from_world =
            glam::DMat3::from_rotation_y(-light.rotation_deg.to_radians()) * frame_from_world;
        let m = environment_from_world.transpose();
        Ok(EnvironmentUniforms {
            rows: [m.x_axis, m.y_axis, m.z_axis].map(|r| f32x3(r.to_array())),
            strength: light.strength,
            specular_layer: Prefiltered::specular_layer(f64::from(params.lighting.shininess))
                as f32,
            last_layer: (texture.layers - 1) as f32,
        })
    }
}

/// The environment's uniforms ([`Renderer::environment_uniforms`]).
#[derive(Default)]
struct EnvironmentUniforms {
    rows: [[f32; 3]; 3],
    strength: f32,
    specular_layer: f32,
    last_layer: f32,
}

/// A world-space vector as the shader's `vec3<f32>`.
fn f32x3(v: [f64; 3]) -> [f32; 3] {
    v.map(|c| c as f32)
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

/// The enabled planes as (n, −n·p), packed first, and their count.
fn clip_planes(
    planes: &[ClipPlane],
) -> Result<([[f32; 4]; crate::passes::raycast::MAX_CLIP_PLANES], u32), RenderError> {
    let mut out = [[0.0f32; 4]; crate::passes::raycast::MAX_CLIP_PLANES];
    let mut count = 0;
    for plane in planes.iter().filter(|p| p.enabled) {
        let n = glam::DVec3::from_array(plane.normal);
        let p = glam::DVec3::from_array(plane.point);
        if !(n.is_finite() && p.is_finite() && n.length() > 0.0) {
            return Err(RenderError::Params(format!(
                "clip plane through {:?} with normal {:?}: needs a finite point and a finite \
                 non-zero normal",
                plane.point, plane.normal
            )));
        }
        let Some(slot) = out.get_mut(count) else {
            break;
        };
        *slot = [n.x as f32, n.y as f32, n.z as f32, -n.dot(p) as f32];
        count += 1;
    }
    Ok((out, count as u32))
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

/// The shader's code for a 2D TF axis (classify.wgsl's TF2D_AXIS_*): channels are refused by
/// [`Renderer::set_tf2d`], so they never reach it.
fn axis_code(axis: Axis) -> u32 {
    match axis {
        Axis::GradientMagnitude | Axis::Channel(_) => TF2D_AXIS_GRADIENT,
        Axis::SecondDerivative => TF2D_AXIS_SECOND,
    }
}

/// classify.wgsl's TF2D_AXIS_GRADIENT: the axis reads |∇f|.
const TF2D_AXIS_GRADIENT: u32 = 0;
/// classify.wgsl's TF2D_AXIS_SECOND: the axis reads f″ along ∇f.
const TF2D_AXIS_SECOND: u32 = 1;
/// classify.wgsl's TF2D_AXIS_NONE: the 2D TF has no third axis (a channel: no 2D TF).
const TF2D_AXIS_NONE: u32 = 3;
/// classify.wgsl's TF2D_AXIS_CHANNEL: the axis reads drawn channel j's value at code 4 + j.
const TF2D_AXIS_CHANNEL: u32 = 4;
