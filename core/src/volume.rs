//! The [`Volume`]: a 3D scalar grid with spacing, orientation and its finite value range.

use crate::orientation::Orientation;
use crate::voxel::Voxel;
use crate::voxel::{VoxelData, VoxelType};
use crate::with_voxels;

/// A scalar volume: `dims[0] × dims[1] × dims[2]` voxels, x fastest in memory.
///
/// The voxels keep the type the file stored; [`Volume::range`] is the min/max over the finite
/// values and [`Volume::nonfinite`] counts NaN/±∞ voxels (which every computation skips).
#[derive(Clone, Debug, PartialEq)]
pub struct Volume {
    name: String,
    dims: [usize; 3],
    spacing: [f64; 3],
    orientation: Option<Orientation>,
    data: VoxelData,
    range: [f64; 2],
    nonfinite: u64,
}

/// The smallest spacing a volume may have, world units. The gradients in world units are then
/// finite in f64 for any voxel type (a difference of at most 2·f32::MAX over twice the spacing
/// squares to under 10¹²⁰), and extents and steps stay normal numbers in the renderer's f32.
pub const MIN_SPACING: f64 = 1e-20;

/// The largest spacing a volume may have, world units (extents stay far inside f32's range).
pub const MAX_SPACING: f64 = 1e20;

/// Whether every axis of `spacing` is from [`MIN_SPACING`] to [`MAX_SPACING`].
pub fn spacing_is_valid(spacing: [f64; 3]) -> bool {
    spacing
        .iter()
        .all(|s| (MIN_SPACING..=MAX_SPACING).contains(s))
}

/// Why [`Volume::new`] refused its arguments (a programming error, not a file problem).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum VolumeError {
    /// `dims` multiply to a different count than the data holds.
    #[error("dimensions {dims:?} need {expected} voxels but the data holds {found}")]
    Length {
        /// The dimensions.
        dims: [usize; 3],
        /// Their product.
        expected: usize,
        /// The data length.
        found: usize,
    },
    /// A spacing is outside [`MIN_SPACING`, `MAX_SPACING`] (or not a number).
    #[error(
        "spacing {0:?} must be from {MIN_SPACING:e} to {MAX_SPACING:e} world units on every axis"
    )]
    Spacing([f64; 3]),
}

impl Volume {
    /// Wraps voxel data. Computes the finite value range (one parallel pass).
    pub fn new(
        name: impl Into<String>,
        dims: [usize; 3],
        spacing: [f64; 3],
        data: VoxelData,
    ) -> Result<Self, VolumeError> {
        let expected = dims[0]
            .checked_mul(dims[1])
            .and_then(|n| n.checked_mul(dims[2]));
        if expected != Some(data.len()) || data.is_empty() {
            return Err(VolumeError::Length {
                dims,
                expected: expected.unwrap_or(usize::MAX),
                found: data.len(),
            });
        }
        if !spacing_is_valid(spacing) {
            return Err(VolumeError::Spacing(spacing));
        }
        let (range, nonfinite) = with_voxels!(&data, v => finite_range(v));
        Ok(Self {
            name: name.into(),
            dims,
            spacing,
            orientation: None,
            data,
            range,
            nonfinite,
        })
    }

    /// Replaces the voxel spacing (the world placement's directions and origin stay).
    pub fn with_spacing(mut self, spacing: [f64; 3]) -> Result<Self, VolumeError> {
        if !spacing_is_valid(spacing) {
            return Err(VolumeError::Spacing(spacing));
        }
        self.spacing = spacing;
        Ok(self)
    }

    /// Sets the world placement.
    #[must_use]
    pub fn with_orientation(mut self, orientation: Orientation) -> Self {
        self.orientation = Some(orientation);
        self
    }

    /// The file name (or sample spec) the volume came from.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Voxels along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Total voxel count.
    pub fn voxel_count(&self) -> usize {
        self.data.len()
    }

    /// Distance between voxel centres along x, y, z, in world units (usually mm).
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }

    /// The smallest of the three spacings, in world units: the finest voxel step on any axis.
    pub fn min_spacing(&self) -> f64 {
        self.spacing.into_iter().fold(f64::INFINITY, f64::min)
    }

    /// Length of the volume's world-space box diagonal: √Σ (`dims[i]` · `spacing[i]`)².
    ///
    /// The box is the full extent of the voxels (each voxel a cell of size `spacing`), so it
    /// uses `dims`, not `dims − 1` (the span between the first and last voxel centres).
    pub fn diagonal_world(&self) -> f64 {
        (0..3)
            .map(|i| (self.dims[i] as f64 * self.spacing[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// World placement, when the file gave one.
    pub fn orientation(&self) -> Option<&Orientation> {
        self.orientation.as_ref()
    }

    /// The voxels.
    pub fn data(&self) -> &VoxelData {
        &self.data
    }

    /// The voxels, taken out of the volume (to reuse their buffer).
    pub fn into_data(self) -> VoxelData {
        self.data
    }

    /// The stored voxel type.
    pub fn voxel_type(&self) -> VoxelType {
        self.data.voxel_type()
    }

    /// `[min, max]` over the finite voxels (`[0, 0]` when none is finite).
    pub fn range(&self) -> [f64; 2] {
        self.range
    }

    /// How many voxels are NaN or infinite.
    pub fn nonfinite(&self) -> u64 {
        self.nonfinite
    }

    /// Linear index of voxel (x, y, z).
    #[inline]
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    /// The value of voxel (x, y, z) as f64.
    pub fn value(&self, x: usize, y: usize, z: usize) -> f64 {
        self.data.value_f64(self.index(x, y, z))
    }
}

/// Min/max over the finite values and the count of non-finite ones.
fn finite_range<T: Voxel>(values: &[T]) -> ([f64; 2], u64) {
    use rayon::prelude::*;
    let (lo, hi, bad) = values
        .par_chunks(1 << 16)
        .map(|chunk| match T::finite_extremes(chunk) {
            (Some([lo, hi]), bad) => (lo.to_f64(), hi.to_f64(), bad),
            (None, bad) => (f64::INFINITY, f64::NEG_INFINITY, bad),
        })
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY, 0),
            |a, b| (a.0.min(b.0), a.1.max(b.1), a.2 + b.2),
        );
    if lo > hi {
        ([0.0, 0.0], bad)
    } else {
        ([lo, hi], bad)
    }
}

#[cfg(test)]
#[expect(clippy::float_cmp, reason = "exact values are the point")]
mod tests {
    use super::*;

    #[test]
    fn range_skips_nonfinite() {
        let data = VoxelData::F32(vec![1.0, f32::NAN, -3.0, f32::INFINITY, 2.5, 0.0, 0.0, 0.0]);
        let v = Volume::new("t", [2, 2, 2], [1.0, 1.0, 2.0], data).unwrap();
        assert_eq!(v.range(), [-3.0, 2.5]);
        assert_eq!(v.nonfinite(), 2);
        assert_eq!(v.value(0, 1, 0), -3.0);
        assert_eq!(v.index(1, 1, 1), 7);
    }

    #[test]
    fn geometry_from_dims_and_spacing() {
        // 3 × 4 × 2 voxels of 4 × 0.5 × 6: box 12 × 2 × 12, diagonal √(144 + 4 + 144) = √292.
        let data = VoxelData::U8(vec![0; 24]);
        let v = Volume::new("t", [3, 4, 2], [4.0, 0.5, 6.0], data).unwrap();
        assert_eq!(v.min_spacing(), 0.5);
        assert_eq!(v.diagonal_world(), 292f64.sqrt());
        // A 2 × 2 × 1 box of unit voxels: √(4 + 4 + 1) = 3 exactly.
        let data = VoxelData::U8(vec![0; 4]);
        let v = Volume::new("t", [2, 2, 1], [1.0; 3], data).unwrap();
        assert_eq!(v.min_spacing(), 1.0);
        assert_eq!(v.diagonal_world(), 3.0);
    }

    #[test]
    fn refuses_bad_shapes() {
        let data = VoxelData::U8(vec![0; 7]);
        assert!(Volume::new("t", [2, 2, 2], [1.0; 3], data).is_err());
        let data = VoxelData::U8(vec![0; 8]);
        assert!(Volume::new("t", [2, 2, 2], [1.0, 0.0, 1.0], data).is_err());
    }
}
