//! voltf-render: the wgpu volume renderer. GPU ray casting of a [`Volume`](voltf_core::Volume) with pre-, post-
//! and pre-integrated classification, the 2D TF and iso-surfaces through the pre-integrated
//! table (Engel & Ertl, EG 2002 STAR, §4, §6, §8), rendered offscreen so the CLI, the tests
//! and (through one bridge file of the app) the egui viewport share it. It depends on
//! voltf-core and wgpu, never on egui.
//!
//! ```text
//! Recipe::new(&volume, &preset, &view)     the one recipe: LUT, table spec, 2D domain, iso
//!                                          values, RenderParams
//! GpuContext::volume(&volume)              volume → 3D texture (+ gradients), once per device;
//!                                          a volume too large → a BrickPool (brick_pool.rs)
//! Renderer::for_volume(.., gpu_volume)     one pipeline per Variant, compiled on first use
//!   .set_tf_lut / set_preclassified / set_tf2d / set_preint_table / set_iso_values
//!   .render(&RenderParams) → Image         or .encode(..) into the renderer's own target
//!                                          (light and occlusion passes first, when asked)
//!   .visibility(..) / .probe(..)           the queries (query.rs), blocking; or
//!   .start_query(..) + .poll_queries()     without waiting
//! Uploaded::sync(renderer, tables, ..)     uploads only the SceneTables whose serial changed
//! ViewportTarget::prepare / paint          a host's frame: sync, encode, submit; then Blit
//! ```

pub mod blit;
pub mod brick_pool;
pub mod camera;
pub mod device;
pub mod device_health;
pub mod empty_space;
mod error;
pub mod gpu_context;
pub mod gpu_volume;
pub mod gradient_texture;
pub mod light_volume;
pub mod offscreen;
mod params;
pub mod placement;
pub mod preclass;
pub mod query;
pub mod raycast;
pub mod recipe;
mod renderer;
pub mod scene_tables;
pub mod shaders;
pub mod tables;
pub mod viewport_target;
pub mod volume_texture;

pub use camera::OrbitCamera;
pub use device_health::DeviceHealth;
pub use error::RenderError;
/// The camera's matrix types ([`camera::FrameMatrices`]), for callers that project points.
pub use glam;
pub use gpu_context::GpuContext;
pub use gpu_volume::GpuVolume;
pub use offscreen::Image;
pub use params::{
    BlinnPhong, Bricking, ClipBox, ClipPlane, Filter, FrameInfo, MAX_SHADED_ISO_VALUES,
    MAX_STEPS_PER_RAY, OUTLINE_WIDTH_PX, Occlusion, RenderParams, RendererOptions, Shadows,
};
pub use placement::{AnatomicalView, Placement};
pub use raycast::MAX_CLIP_PLANES;
pub use recipe::{Recipe, View, step_len_world, table_range};
pub use renderer::{MIN_EMPTY_FRACTION, QueryRequest, QueryResult, Renderer};
pub use scene_tables::{SceneTables, Uploaded, Versioned};
pub use viewport_target::{PreparedFrame, QueryNews, QueryWants, ViewportTarget};
pub use voltf_core::preset::{Light, Projection, Technique};
pub use volume_texture::VolumeTexture;
