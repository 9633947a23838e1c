//! Where an environment comes from: a built-in's name or a file's path.

use std::path::{Path, PathBuf};

use crate::environment::builtin::Builtin;
use crate::environment::error::EnvironmentError;
use crate::environment::map::EnvironmentMap;
use crate::environment::read;

/// A built-in environment or a `.hdr` / `.png` file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum EnvironmentSource {
    /// A built-in.
    Builtin(Builtin),
    /// An equirectangular Radiance `.hdr` or PNG file.
    File(PathBuf),
}

impl EnvironmentSource {
    /// `studio`, `sky`, or else a path (relative to the working directory).
    pub fn parse(text: &str) -> Self {
        Builtin::from_name(text).map_or_else(|| Self::File(PathBuf::from(text)), Self::Builtin)
    }

    /// The name or path, as [`EnvironmentSource::parse`] reads it.
    pub fn text(&self) -> String {
        match self {
            Self::Builtin(b) => b.name().to_owned(),
            Self::File(path) => path.display().to_string(),
        }
    }

    /// The map: made, or read from the file.
    pub fn map(&self) -> Result<EnvironmentMap, EnvironmentError> {
        match self {
            Self::Builtin(b) => Ok(b.map()),
            Self::File(path) => read::read(Path::new(path)),
        }
    }
}
