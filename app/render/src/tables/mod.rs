//! The classification on the GPU: the tables as textures, the versioned tables of a scene with
//! what a renderer has uploaded of them, and the pre-classified volume.

pub mod preclass;
pub mod scene_tables;
pub mod textures;
