//! Built-in sample volumes, generated at any size: `sample:hydrogen`, `sample:marschner-lobb`,
//! `sample:phantom` (optionally `?size=N`).

use crate::{Limits, Problem, Progress, Volume};

/// Which built-in sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleKind {
    /// Hydrogen-atom orbital probability density.
    Hydrogen,
    /// The Marschner–Lobb test signal.
    MarschnerLobb,
    /// Nested materials with smooth boundaries.
    Phantom,
}

/// A parsed `sample:` spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleSpec {
    /// Which sample.
    pub kind: SampleKind,
    /// Voxels per axis.
    pub size: usize,
}

impl SampleSpec {
    /// Parses the part after `sample:`, e.g. `phantom?size=64`.
    pub fn parse(_text: &str) -> Result<Self, String> {
        Err("samples pending".into())
    }

    /// Generates the volume.
    pub fn generate(&self, _limits: Limits, _progress: &Progress) -> Result<Volume, Problem> {
        Err(Problem::Unsupported("samples pending".into()))
    }
}
