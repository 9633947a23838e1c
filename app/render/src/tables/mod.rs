//! The classification on the GPU: the 1D, 2D and pre-integrated tables as textures, and the
//! pre-classified volume; and the environment's pre-filtered maps the shading reads.

pub mod channel_tables;
pub mod corrected_lut;
pub mod environment;
pub mod labels;
pub mod preclass;
pub mod textures;
