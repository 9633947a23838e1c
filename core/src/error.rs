//! Errors raised while reading volumes: each names the file and the problem.

use std::path::PathBuf;

/// A volume could not be loaded: `path` is the file (or folder, or `sample:` spec) and
/// `problem` what was wrong with it.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct LoadError {
    /// The file, folder or `sample:` spec that failed.
    pub path: PathBuf,
    /// What was wrong.
    pub problem: Problem,
}

impl LoadError {
    /// Builds an error for `path`.
    pub fn new(path: impl Into<PathBuf>, problem: Problem) -> Self {
        Self {
            path: path.into(),
            problem,
        }
    }

    /// Shorthand for a [`Problem::Header`] error.
    pub fn header(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::new(path, Problem::Header(message.into()))
    }
}

/// What was wrong with a volume file.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    /// The operating system could not read the file.
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),

    /// The header is malformed or contradicts itself.
    #[error("bad header: {0}")]
    Header(String),

    /// The file ends before all voxels were read.
    #[error(
        "truncated data: the header needs {expected} bytes of voxel data but only {found} are there"
    )]
    Truncated {
        /// Bytes the header asks for.
        expected: u64,
        /// Bytes actually present.
        found: u64,
    },

    /// There is more data than the header accounts for (the header likely lies).
    #[error(
        "data size mismatch: the header needs {expected} bytes of voxel data but {found} are there"
    )]
    SizeMismatch {
        /// Bytes the header asks for.
        expected: u64,
        /// Bytes actually present.
        found: u64,
    },

    /// The dimensions are zero, overflow, or exceed the configured [`crate::Limits`].
    #[error("unacceptable dimensions {dims:?}: {reason}")]
    Dimensions {
        /// The dimensions as the file states them.
        dims: Vec<u64>,
        /// Why they are refused.
        reason: String,
    },

    /// The voxels need more memory than the process may still allocate ([`crate::memory`]).
    #[error(
        "reading the voxels needs {:.2} GiB, more than the {:.2} GiB of memory this process may \
         still allocate",
        *needed as f64 / 1_073_741_824.0,
        *available as f64 / 1_073_741_824.0
    )]
    Memory {
        /// Bytes reading the voxels needs (with [`crate::memory::reserve`]).
        needed: u64,
        /// Bytes available.
        available: u64,
    },

    /// A voxel type, encoding or feature voltf does not read.
    #[error("unsupported {0}")]
    Unsupported(String),

    /// Compressed data could not be decoded.
    #[error("cannot decompress the voxel data: {0}")]
    Decompress(String),

    /// A spacing the user gave (`--spacing`, a sidecar) that no volume may have.
    #[error("{0}")]
    Spacing(String),

    /// A DICOM series that does not form one volume.
    #[error("not one volume: {0}")]
    Series(String),

    /// The caller cancelled the load.
    #[error("cancelled")]
    Cancelled,
}

impl From<crate::progress::Cancelled> for Problem {
    fn from(_: crate::progress::Cancelled) -> Self {
        Self::Cancelled
    }
}
