//! The GPU passes: the ray cast and its bind group layouts, its queries, the light and
//! occlusion volumes, the blit into a host's frame, and the uniform blocks they share the
//! declaration macro of.

pub mod blit;
pub mod light_volume;
pub mod path_trace;
pub mod query;
pub mod raycast;
pub mod raycast_groups;
mod uniform_block;
