//! The built-in presets, designed for this library: five for CT in Hounsfield units and two
//! for MR in fractions of the volume's robust value range (MR intensities have no fixed scale).
//!
//! A CT preset is shifted onto the volume by [`ct_offset`]: CT stored as unsigned integers
//! usually holds HU + 1000 (or + 1024), with air near 0 instead of −1000. An MR preset is
//! resolved against the central [`MR_FRACTION`] of the voxels ([`percentile_range`]), so that a
//! few bright outliers do not squeeze it into the dark end.

use crate::histogram::{Histogram1d, percentile_range};

use super::super::{Preset, native};

/// The share of voxels whose value range an MR preset spans.
pub const MR_FRACTION: f64 = 0.99;
/// A volume whose smallest value lies below this holds Hounsfield units (air is −1000 HU).
pub const HU_AIR_BELOW: f64 = -500.0;
/// The shift for CT stored unsigned (air near 0): the common HU + 1000 (1024 is the other
/// convention; 24 HU apart, within every preset's ramps).
pub const UNSIGNED_CT_OFFSET: f64 = 1000.0;

/// The kind of data a built-in preset is designed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Modality {
    /// Computed tomography, positions in Hounsfield units.
    Ct,
    /// Magnetic resonance, positions as fractions of the robust value range.
    Mr,
}

/// One built-in preset.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltIn {
    /// What it is for.
    pub modality: Modality,
    /// The preset as designed (HU, or relative positions).
    pub preset: Preset,
}

const FILES: [(Modality, &str); 7] = [
    (Modality::Ct, include_str!("builtin/ct-bone.json")),
    (Modality::Ct, include_str!("builtin/ct-skin.json")),
    (Modality::Ct, include_str!("builtin/ct-muscle.json")),
    (Modality::Ct, include_str!("builtin/ct-lung.json")),
    (Modality::Ct, include_str!("builtin/ct-angio.json")),
    (Modality::Mr, include_str!("builtin/mr-default.json")),
    (Modality::Mr, include_str!("builtin/mr-t1-brain.json")),
];

/// Every built-in preset, in display order (a test checks that each file reads and validates).
pub fn all() -> Vec<BuiltIn> {
    FILES
        .iter()
        .filter_map(|&(modality, text)| {
            let mut imported = native::read(text).ok()?;
            (!imported.is_empty()).then(|| BuiltIn {
                modality,
                preset: imported.swap_remove(0).preset,
            })
        })
        .collect()
}

/// The shift from Hounsfield units to the values of a CT volume with `histogram`: 0 when it
/// holds values below [`HU_AIR_BELOW`] (it is in HU), else [`UNSIGNED_CT_OFFSET`].
pub fn ct_offset(histogram: &Histogram1d) -> f64 {
    if histogram.range[0] < HU_AIR_BELOW {
        0.0
    } else {
        UNSIGNED_CT_OFFSET
    }
}

impl BuiltIn {
    /// The preset in the data values of a volume with `histogram`: a CT preset shifted by
    /// `ct_offset` (see [`ct_offset`] for the usual choice), an MR preset resolved against the
    /// central [`MR_FRACTION`] of the voxels. The result has absolute positions.
    pub fn for_volume(&self, histogram: &Histogram1d, ct_offset: f64) -> Preset {
        match self.modality {
            Modality::Ct => self.preset.window_leveled(ct_offset, 1.0),
            Modality::Mr => self
                .preset
                .resolved(percentile_range(histogram, MR_FRACTION)),
        }
    }
}
