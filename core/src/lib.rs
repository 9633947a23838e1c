//! `voltf-core`: everything voltf computes, with no UI and no GPU.
//!
//! Data flows one way through the modules:
//! file ([`io`]) or built-in [`sample`] → [`Volume`] → [`gradient`] and [`histogram`] →
//! transfer-function model ([`tf`], carried in [`preset`]s) → tables. No module reaches back up this chain.
//!
//! Every long computation takes a [`Progress`] handle so that a caller can show progress and
//! cancel it from another thread.

pub mod atomic_write;
pub mod bricks;
pub mod channels;
pub mod environment;
pub mod error;
pub mod gradient;
pub mod histogram;
pub mod io;
pub mod labels;
pub mod limits;
pub mod memory;
pub mod occupancy;
pub mod orientation;
pub mod preint;
pub mod preset;
pub mod progress;
pub mod sample;
pub mod tf;
pub mod volume;
pub mod voxel;

pub use error::{LoadError, Problem};
pub use limits::Limits;
pub use orientation::{Orientation, PatientFrame};
pub use progress::{Cancelled, Progress};
pub use volume::Volume;
pub use voxel::{VoxelData, VoxelType};
