//! Errors raised while reading or writing presets: each names the file and the problem.

use std::path::PathBuf;

/// A preset file could not be read or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct PresetError {
    /// The file.
    pub path: PathBuf,
    /// What was wrong.
    pub problem: PresetProblem,
}

impl PresetError {
    /// Builds an error for `path`.
    pub fn new(path: impl Into<PathBuf>, problem: PresetProblem) -> Self {
        Self {
            path: path.into(),
            problem,
        }
    }
}

/// What was wrong with a preset file.
#[derive(Debug, thiserror::Error)]
pub enum PresetProblem {
    /// The operating system could not read or write the file.
    #[error("{0}")]
    Io(#[from] std::io::Error),

    /// Malformed JSON, or JSON that does not fit the schema (serde's message names the field,
    /// line and column).
    #[error("{0}")]
    Json(#[from] serde_json::Error),

    /// Malformed XML (roxmltree's message names the line and column).
    #[error("malformed XML: {0}")]
    Xml(String),

    /// A line of a line-oriented format is malformed.
    #[error("line {line}: {message}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        message: String,
    },

    /// A key, element or attribute is missing or holds an unusable value.
    #[error("{key}: {message}")]
    Key {
        /// The key, element or attribute, as a path (e.g. `Points[3]` or `TransFuncIntensity/Keys`).
        key: String,
        /// What is wrong with it.
        message: String,
    },

    /// The content is well-formed but not a usable preset (e.g. no nodes, NaN positions).
    #[error("{0}")]
    Invalid(String),

    /// A file version newer than this voltf reads.
    #[error("version {found} is newer than this voltf reads (up to {supported}); update voltf")]
    Version {
        /// The version in the file.
        found: u64,
        /// The newest version this build reads.
        supported: u64,
    },

    /// `--name` asked for a preset the file does not hold.
    #[error("no preset named {name:?}; the file holds: {}", available.join(", "))]
    NotFound {
        /// The requested name.
        name: String,
        /// The names the file holds, in file order.
        available: Vec<String>,
    },

    /// The file holds no presets at all.
    #[error("the file holds no presets")]
    Empty,

    /// The format could not be told from the extension or content, or this format cannot be
    /// written.
    #[error("{0}")]
    Format(String),
}

impl PresetProblem {
    /// Shorthand for a [`PresetProblem::Key`] error.
    pub fn key(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Key {
            key: key.into(),
            message: message.into(),
        }
    }

    /// Shorthand for a [`PresetProblem::Line`] error.
    pub fn line(line: usize, message: impl Into<String>) -> Self {
        Self::Line {
            line,
            message: message.into(),
        }
    }
}
