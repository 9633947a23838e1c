//! Built-in sample volumes, generated at any size: `sample:hydrogen`, `sample:marschner-lobb`,
//! `sample:phantom` (optionally `?size=N`).
//!
//! Each sample lives in its own file ([`hydrogen`], [`marschner_lobb`], [`phantom`]) as a pure
//! function of the voxel coordinates, so a sample is deterministic and any voxel can be checked
//! by hand. Generation runs in parallel over z slices and reports one progress unit per slice.

mod grid;
pub mod hydrogen;
pub mod marschner_lobb;
pub mod phantom;

use crate::{Limits, Problem, Progress, Volume, VoxelData};

/// Smallest accepted `size` (a gradient needs two voxels per axis).
pub const MIN_SIZE: usize = 2;
/// Largest accepted `size` (1024³ voxels, 4 GiB as f32); [`Limits`] may refuse less.
pub const MAX_SIZE: usize = 1024;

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

impl SampleKind {
    /// Every sample, in the order error messages list them.
    pub const ALL: [Self; 3] = [Self::Hydrogen, Self::MarschnerLobb, Self::Phantom];

    /// The name used in `sample:NAME` specs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hydrogen => "hydrogen",
            Self::MarschnerLobb => "marschner-lobb",
            Self::Phantom => "phantom",
        }
    }

    /// Parses a `sample:` name (`hydrogen`, `marschner-lobb`, `phantom`).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|kind| kind.name() == name)
    }

    /// Voxels per axis when the spec gives no `size`.
    pub fn default_size(self) -> usize {
        match self {
            Self::Hydrogen | Self::Phantom => 128,
            // The classic Marschner–Lobb grid is 41³; 64³ keeps its aliasing visible.
            Self::MarschnerLobb => 64,
        }
    }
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
    ///
    /// The only parameter is `size` (voxels per axis, [`MIN_SIZE`] to [`MAX_SIZE`]); unknown
    /// names and parameters are refused with a message listing the valid ones.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (name, query) = match text.split_once('?') {
            Some((name, query)) => (name, Some(query)),
            None => (text, None),
        };
        let Some(kind) = SampleKind::from_name(name) else {
            let valid: Vec<&str> = SampleKind::ALL.iter().map(|k| k.name()).collect();
            return Err(format!(
                "unknown sample {name:?}: the samples are {}",
                valid.join(", ")
            ));
        };
        let mut size = None;
        for param in query.into_iter().flat_map(|q| q.split('&')) {
            let Some(("size", value)) = param.split_once('=') else {
                return Err(format!(
                    "unknown sample parameter {param:?}: the only parameter is size=N \
                     ({MIN_SIZE} to {MAX_SIZE})"
                ));
            };
            if size.is_some() {
                return Err("size is given twice".to_owned());
            }
            let parsed = value
                .parse::<usize>()
                .ok()
                .filter(|n| (MIN_SIZE..=MAX_SIZE).contains(n));
            let Some(n) = parsed else {
                return Err(format!(
                    "bad size {value:?}: expected a whole number from {MIN_SIZE} to {MAX_SIZE}"
                ));
            };
            size = Some(n);
        }
        Ok(Self {
            kind,
            size: size.unwrap_or_else(|| kind.default_size()),
        })
    }

    /// The canonical spec text, e.g. `sample:phantom?size=128` (used as the volume name).
    pub fn name(&self) -> String {
        format!("sample:{}?size={}", self.kind.name(), self.size)
    }

    /// Generates the volume, checking its size against `limits` before allocating.
    pub fn generate(&self, limits: Limits, progress: &Progress) -> Result<Volume, Problem> {
        let n = self.size as u64;
        if !(MIN_SIZE..=MAX_SIZE).contains(&self.size) {
            return Err(Problem::Dimensions {
                dims: vec![n; 3],
                reason: format!("a sample's size must be from {MIN_SIZE} to {MAX_SIZE}"),
            });
        }
        limits.check_dims(&[n, n, n])?;
        let (data, spacing) = match self.kind {
            SampleKind::Hydrogen => (
                VoxelData::U8(hydrogen::voxels(self.size, progress)?),
                hydrogen::SPACING,
            ),
            SampleKind::MarschnerLobb => (
                VoxelData::F32(marschner_lobb::voxels(self.size, progress)?),
                marschner_lobb::SPACING,
            ),
            SampleKind::Phantom => (
                VoxelData::U16(phantom::voxels(self.size, progress)?),
                phantom::SPACING,
            ),
        };
        let volume = Volume::new(self.name(), [self.size; 3], spacing, data)
            .map_err(|e| Problem::Header(e.to_string()))?;
        Ok(volume)
    }
}

/// Generates sample `kind` at `size`³ voxels with default limits and no progress reporting.
///
/// # Panics
/// When `size` is outside [`MIN_SIZE`]`..=`[`MAX_SIZE`] or exceeds the default [`Limits`].
pub fn generate(kind: SampleKind, size: usize) -> Volume {
    let spec = SampleSpec { kind, size };
    match spec.generate(Limits::default(), &Progress::new()) {
        Ok(volume) => volume,
        Err(problem) => panic!("cannot generate {}: {problem}", spec.name()),
    }
}
