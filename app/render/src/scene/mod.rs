//! What a frame shows, with no GPU types: the recipe from a preset (its tables and its frame
//! parameters), the versioned tables, the camera, the volume's placement in the scene, the
//! volume drawn, and the live tables and environment of an edited preset.

pub mod area_light;
pub mod camera;
pub mod channel_recipe;
pub mod channel_table_job;
pub mod environment_loader;
pub mod field_ranges;
pub mod live;
pub mod params;
pub mod placement;
pub mod recipe;
pub mod scene_tables;
pub mod volume;
