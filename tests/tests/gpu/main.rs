//! The renderer and its shaders: golden images, the renderer's behaviour on lavapipe, the
//! recipe and the shared device, the 3D texture round trip, and the CPU validation of every
//! WGSL module (one test binary).

mod bands;
mod blit;
mod bricks;
mod channel_bricks;
mod channel_pairs;
mod channels;
mod device_loss;
mod environment;
mod golden;
mod intensity;
mod jitter;
mod labels;
mod orientation;
mod path_trace;
mod projection;
mod queries;
mod recipe;
mod render;
mod shaders;
mod shadows;
mod skipping;
mod texture;
mod tf3d;
