//! Reader: not yet written.

use std::path::Path;

use crate::{Limits, LoadError, Problem, Progress, Volume};

/// Reads a volume.
pub fn read(path: &Path, _limits: &Limits, _progress: &Progress) -> Result<Volume, LoadError> {
    Err(LoadError::new(path, Problem::Unsupported("format (reader pending)".into())))
}
