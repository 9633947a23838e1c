//! The classification on the GPU: the 1D, 2D and pre-integrated tables as textures, and the
//! pre-classified volume.

pub mod preclass;
pub mod textures;
