//! Why an environment could not be read.

/// An environment that could not be read or is not a valid map.
#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    /// A file could not be read or decoded.
    #[error("{path}: {problem}")]
    File {
        /// The file.
        path: String,
        /// What was wrong.
        problem: String,
    },
    /// The texels do not make a map.
    #[error("environment map: {0}")]
    Invalid(String),
}
