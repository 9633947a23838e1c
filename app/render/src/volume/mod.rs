//! The volume on the GPU: its scalar and gradient textures (or a multi-channel image's one
//! texture), or a brick pool with its page table (a multi-channel pool's texels carry every
//! channel), and the brick grids empty-space skipping reads.

pub mod brick_pool;
pub mod channel_bricks;
pub mod channel_texture;
pub mod empty_space;
pub mod gpu_volume;
pub mod gradients;
pub mod majorants;
pub mod texture;
