//! Reader: not yet written.

use std::path::{Path, PathBuf};

use crate::{Limits, LoadError, Problem, Progress, Volume};

/// Reads every DICOM file in `dir` as one series.
pub fn read_folder(dir: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    read_series(&[], dir, limits, progress)
}

/// Reads `files` as one series; `label` names it in errors.
pub fn read_series(_files: &[PathBuf], label: &Path, _limits: &Limits, _progress: &Progress) -> Result<Volume, LoadError> {
    Err(LoadError::new(label, Problem::Unsupported("format (reader pending)".into())))
}
