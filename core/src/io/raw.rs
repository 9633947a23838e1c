//! Reader: not yet written.

use std::path::Path;

use crate::io::Endian;
use crate::{Limits, LoadError, Problem, Progress, Volume, VoxelType};

/// The layout of a headerless raw file.
#[derive(Clone, Debug, PartialEq)]
pub struct RawSpec {
    /// Voxels along x, y, z.
    pub dims: [u64; 3],
    /// Stored type.
    pub ty: VoxelType,
    /// Byte order.
    pub endian: Endian,
    /// Spacing in world units.
    pub spacing: [f64; 3],
    /// Bytes to skip before the data.
    pub header_bytes: u64,
}

/// Reads a raw file.
pub fn read(path: &Path, _spec: &RawSpec, _limits: &Limits, _progress: &Progress) -> Result<Volume, LoadError> {
    Err(LoadError::new(path, Problem::Unsupported("format (reader pending)".into())))
}

/// Reads the `.raw.json` sidecar next to `path`.
pub fn read_sidecar(path: &Path) -> Result<RawSpec, LoadError> {
    Err(LoadError::new(path, Problem::Unsupported("sidecar (pending)".into())))
}
