//! voltf-render: the wgpu volume renderer. GPU ray casting of a [`Volume`](voltf_core::Volume) with pre-, post-
//! and pre-integrated classification, the 2D TF and iso-surfaces through the pre-integrated
//! table (Engel & Ertl, EG 2002 STAR, §4, §6, §8), rendered offscreen so the CLI, the tests
//! and (through one bridge file of the app) the egui viewport share it. It depends on
//! voltf-core and wgpu, never on egui.
//!
//! ```text
//! Recipe::new(&volume, &preset, technique) the one recipe: LUT, table spec, 2D domain, iso
//!   .params(&view) → RenderParams          values; the frame for a camera and size
//! SceneTables::of_recipe(..) / Scene        its tables, once or kept live for an edited preset
//! GpuContext::volume(&scene_volume)        volume → 3D texture (+ gradients), once per device;
//!                                          too large or bricked → a BrickPool (volume/)
//! Renderer::for_volume(.., gpu_volume)     one pipeline per Variant, compiled on first use
//!   .set_tf_lut / set_preclassified / set_tf2d / set_preint_table / set_iso_values
//!   .render(&RenderParams) → Image         or .encode(..) into the renderer's own target
//!                                          (light and occlusion passes first, when asked)
//!   .visibility(..) / .probe(..)           the queries (query.rs), blocking; or
//!   .start_query(..) + .poll_queries()     without waiting
//! Uploaded::sync(renderer, tables, ..)     uploads only the SceneTables whose serial changed
//! ViewportTarget::prepare / paint          a host's frame: sync, encode, submit; then Blit
//! ```

pub mod device;
mod error;
mod gpu_context;
pub mod passes;
mod renderer;
pub mod scene;
pub mod shaders;
pub mod tables;
pub mod viewport_target;
pub mod volume;

pub use device::health::DeviceHealth;
pub use error::RenderError;
/// The camera's matrix types ([`scene::camera::FrameMatrices`]), for callers that project points.
pub use glam;
pub use gpu_context::{GpuContext, JobGpu};
pub use passes::raycast::MAX_CLIP_PLANES;
pub use renderer::offscreen::Image;
pub use renderer::uploaded::{Synced, Uploaded};
pub use renderer::{FrameInfo, MIN_EMPTY_FRACTION, QueryRequest, QueryResult, Renderer};
pub use scene::camera::OrbitCamera;
pub use scene::channel_recipe::{
    ChannelAxis, ChannelRecipe, ChannelTables, ChannelTf2d, channel_fields, channel_recipes,
};
pub use scene::environment_loader::EnvironmentState;
pub use scene::field_ranges::FieldRanges;
pub use scene::live::{Scene, TableState};
pub use scene::params::{
    BlinnPhong, Bricking, ClipBox, ClipPlane, EnvironmentParams, Filter, MAX_SHADED_ISO_VALUES,
    MAX_STEPS_PER_RAY, OUTLINE_WIDTH_PX, Occlusion, PathTrace, RenderParams, RendererOptions,
    Shadows,
};
pub use scene::placement::{AnatomicalView, Placement};
pub use scene::recipe::{Recipe, TF2D_LAYERS, View, step_len_world, table_range};
pub use scene::scene_tables::{SceneTables, Versioned};
pub use scene::volume::{BrickedImage, DrawnChannels, SceneVolume};
pub use viewport_target::{FrameBudget, PreparedFrame, QueryNews, QueryWants, ViewportTarget};
pub use voltf_core::preset::{Light, Projection, Technique};
pub use volume::gpu_volume::GpuVolume;
pub use volume::texture::{TexelPacking, VolumeTexture};
