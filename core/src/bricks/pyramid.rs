//! Multi-resolution bricks for rendering a volume larger than one GPU texture (virtual
//! texturing; the report's §9 on texture memory): level L holds the volume at 1/2^L of its
//! resolution per axis (`ceil(dims / 2^L)` voxels, level-L voxel i centred on level-0 texel
//! coordinate (i + ½)·2^L), each level cut into bricks of [`BRICK_EDGE`]³ voxels. A brick is
//! read with a one-voxel border copied from its neighbours (clamped at the volume's edge), so a
//! trilinear sample anywhere in the brick reads only the brick's own (B + 2)³ values and
//! neighbouring bricks join without seams.
//!
//! Brick (L, b) covers the level-0 bricks b·2^L … (b + 1)·2^L − 1 per axis: the levels nest as
//! an octree whose root is the coarsest level's single brick ([`coarsest_level`]).

use std::sync::Arc;

use rayon::prelude::*;

use super::BrickRanges;
use crate::voxel::Voxel;
use crate::{Volume, with_voxels};

/// The brick edge B, voxels (a brick with its border is B + 2 = 32 voxels per axis).
pub const BRICK_EDGE: usize = 30;

/// The widening of the level-0 brick ranges refinement reads, voxels: what a trilinear sample
/// reads (see [`crate::bricks`]).
pub const BRICK_RANGE_MARGIN: usize = 1;

/// One brick: its level and its index in that level's brick grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BrickKey {
    /// The level (0: full resolution).
    pub level: u8,
    /// The brick's index per axis in the level's grid.
    pub index: [u32; 3],
}

impl BrickKey {
    /// The bricks of the next finer level inside this one (none at level 0), within a volume
    /// of `dims` level-0 voxels.
    pub fn children(self, dims: [usize; 3]) -> Vec<Self> {
        if self.level == 0 {
            return Vec::new();
        }
        let level = self.level - 1;
        let grid = brick_grid(dims, u32::from(level));
        let mut out = Vec::with_capacity(8);
        for dz in 0..2 {
            for dy in 0..2 {
                for dx in 0..2 {
                    let index = [
                        self.index[0] * 2 + dx,
                        self.index[1] * 2 + dy,
                        self.index[2] * 2 + dz,
                    ];
                    if (0..3).all(|a| (index[a] as usize) < grid[a]) {
                        out.push(Self { level, index });
                    }
                }
            }
        }
        out
    }

    /// The brick's box in level-0 voxels, `[lo, hi)` per axis (clamped to `dims`).
    pub fn voxel_box(self, dims: [usize; 3]) -> [[usize; 3]; 2] {
        let span = BRICK_EDGE << self.level;
        let lo = std::array::from_fn(|a| (self.index[a] as usize * span).min(dims[a]));
        let hi = std::array::from_fn(|a| ((self.index[a] as usize + 1) * span).min(dims[a]));
        [lo, hi]
    }
}

/// Level `level`'s voxels per axis: `ceil(dims / 2^level)`.
pub fn level_dims(dims: [usize; 3], level: u32) -> [usize; 3] {
    dims.map(|d| d.div_ceil(1 << level))
}

/// Level `level`'s bricks per axis.
pub fn brick_grid(dims: [usize; 3], level: u32) -> [usize; 3] {
    level_dims(dims, level).map(|d| d.div_ceil(BRICK_EDGE).max(1))
}

/// The smallest level held by a single brick: the octree's root.
pub fn coarsest_level(dims: [usize; 3]) -> u32 {
    let mut level = 0;
    while brick_grid(dims, level) != [1, 1, 1] {
        level += 1;
    }
    level
}

/// Why a brick could not be read (a chunked source's I/O, a cancelled read).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BrickError(pub String);

/// Where bricks come from: an in-memory volume ([`VolumePyramid`]) or a chunked multiscale
/// array read brick by brick.
pub trait BrickSource: Send + Sync {
    /// The level-0 voxels per axis.
    fn dims(&self) -> [usize; 3];

    /// Brick `key`'s (B + 2)³ voxels, x fastest: level voxels `key.index · B − 1 … key.index
    /// · B + B` per axis, each clamped to the level's voxels; [`BrickSource::components`]
    /// values per voxel, in data units for a scalar image.
    fn brick(&self, key: BrickKey) -> Result<Vec<f32>, BrickError>;

    /// Values per voxel in [`BrickSource::brick`], interleaved: 1 (the default) for a scalar
    /// image; a source of several channels of one grid gives each voxel's channels together.
    fn components(&self) -> usize {
        1
    }

    /// The value ranges of the level-0 bricks widened by [`BRICK_RANGE_MARGIN`], once known
    /// (refinement then skips what a classification cannot colour); `None` by default.
    fn ranges(&self) -> Option<Arc<BrickRanges>> {
        None
    }
}

/// The levels of an in-memory volume: level 0 is the volume itself, level L + 1 the 2×2×2 box
/// average of level L (a partial block at a far edge averages the voxels it holds). Non-finite
/// voxels read as the volume's lowest finite value, as the single texture holds them.
pub struct VolumePyramid {
    volume: Arc<Volume>,
    /// Levels 1 … coarsest, each `level_dims` voxels, x fastest.
    coarse: Vec<Vec<f32>>,
}

impl VolumePyramid {
    /// Builds levels 1 up to the coarsest (about 1/7 of the volume's voxels, as f32).
    pub fn new(volume: Arc<Volume>) -> Self {
        let dims = volume.dims();
        let top = coarsest_level(dims);
        let lo = volume.range()[0] as f32;
        let mut coarse: Vec<Vec<f32>> = Vec::new();
        for level in 1..=top {
            let next = match coarse.last() {
                None => with_voxels!(volume.data(), v => halve(v, dims, lo)),
                Some(prev) => halve(prev, level_dims(dims, level - 1), lo),
            };
            coarse.push(next);
        }
        Self { volume, coarse }
    }

    /// The volume the pyramid was built from.
    pub fn volume(&self) -> &Arc<Volume> {
        &self.volume
    }
}

impl BrickSource for VolumePyramid {
    fn dims(&self) -> [usize; 3] {
        self.volume.dims()
    }

    fn brick(&self, key: BrickKey) -> Result<Vec<f32>, BrickError> {
        let dims = self.volume.dims();
        let level_voxels = level_dims(dims, u32::from(key.level));
        let lo = self.volume.range()[0] as f32;
        if key.level == 0 {
            return Ok(with_voxels!(self.volume.data(), v => {
                cut_brick(v, level_voxels, key.index, lo)
            }));
        }
        let Some(values) = self.coarse.get(usize::from(key.level) - 1) else {
            return Err(BrickError(format!(
                "level {} is beyond the coarsest ({})",
                key.level,
                self.coarse.len()
            )));
        };
        Ok(cut_brick(values, level_voxels, key.index, lo))
    }
}

/// Brick `index` of `values` (`dims` voxels, x fastest) with its one-voxel border, clamped
/// at the edges; non-finite values as `lo`.
pub fn cut_brick<T: Voxel>(values: &[T], dims: [usize; 3], index: [u32; 3], lo: f32) -> Vec<f32> {
    let slot = BRICK_EDGE + 2;
    let coord = |a: usize, l: usize| -> usize {
        let v = (index[a] as usize * BRICK_EDGE + l) as i64 - 1;
        v.clamp(0, dims[a] as i64 - 1) as usize
    };
    let xs: Vec<usize> = (0..slot).map(|l| coord(0, l)).collect();
    let mut out = Vec::with_capacity(slot * slot * slot);
    for lz in 0..slot {
        let z = coord(2, lz);
        for ly in 0..slot {
            let y = coord(1, ly);
            let row = (z * dims[1] + y) * dims[0];
            out.extend(xs.iter().map(|&x| {
                let v = values[row + x];
                if v.is_finite() { v.to_f32() } else { lo }
            }));
        }
    }
    out
}

/// The 2×2×2 box average of `values` (`dims`, x fastest), non-finite values as `lo`; parallel
/// over output slices.
fn halve<T: Voxel>(values: &[T], dims: [usize; 3], lo: f32) -> Vec<f32> {
    let [ow, oh, od] = dims.map(|d| d.div_ceil(2));
    let mut out = vec![0.0f32; ow * oh * od];
    out.par_chunks_mut(ow * oh)
        .enumerate()
        .for_each(|(oz, slice)| {
            for oy in 0..oh {
                for ox in 0..ow {
                    let mut sum = 0.0f64;
                    let mut count = 0u32;
                    for z in 2 * oz..(2 * oz + 2).min(dims[2]) {
                        for y in 2 * oy..(2 * oy + 2).min(dims[1]) {
                            let row = (z * dims[1] + y) * dims[0];
                            for x in 2 * ox..(2 * ox + 2).min(dims[0]) {
                                let v = values[row + x];
                                sum += f64::from(if v.is_finite() { v.to_f32() } else { lo });
                                count += 1;
                            }
                        }
                    }
                    slice[oy * ow + ox] = (sum / f64::from(count.max(1))) as f32;
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp, reason = "u16 values are exact in f32")]

    use super::*;
    use crate::VoxelData;

    fn ramp(dims: [usize; 3]) -> Arc<Volume> {
        let n = dims.iter().product::<usize>();
        let data: Vec<u16> = (0..n).map(|i| (i % 65_000) as u16).collect();
        Arc::new(Volume::new("ramp", dims, [1.0; 3], VoxelData::U16(data)).unwrap())
    }

    #[test]
    fn the_octree_nests_and_its_root_is_one_brick() {
        let dims = [100, 31, 7];
        // Level 0: 4 × 2 × 1 bricks; level 1 (50 × 16 × 4): 2 × 1 × 1; level 2 (25 × 8 × 2): 1.
        assert_eq!(brick_grid(dims, 0), [4, 2, 1]);
        assert_eq!(coarsest_level(dims), 2);
        let root = BrickKey {
            level: 2,
            index: [0; 3],
        };
        let kids = root.children(dims);
        assert_eq!(kids.len(), 2);
        let grand: usize = kids.iter().map(|k| k.children(dims).len()).sum();
        assert_eq!(grand, 8);
        assert_eq!(kids[1].voxel_box(dims), [[60, 0, 0], [100, 31, 7]]);
    }

    #[test]
    fn bricks_hold_their_voxels_and_a_clamped_border() {
        let dims = [70, 40, 33];
        let volume = ramp(dims);
        let pyramid = VolumePyramid::new(Arc::clone(&volume));
        let key = BrickKey {
            level: 0,
            index: [1, 0, 1],
        };
        let brick = pyramid.brick(key).unwrap();
        let slot = BRICK_EDGE + 2;
        assert_eq!(brick.len(), slot.pow(3));
        for (l, expected) in [
            ([0usize, 0, 0], [29usize, 0, 29]),
            ([1, 1, 1], [30, 0, 30]),
            ([31, 31, 31], [60, 30, 32]),
            ([5, 7, 2], [34, 6, 31]),
        ] {
            let got = brick[(l[2] * slot + l[1]) * slot + l[0]];
            let [x, y, z] = expected;
            assert_eq!(got, volume.value(x, y, z) as f32, "{l:?}");
        }
        // Level 1 voxel (0, 0, 0) is the mean of the 2×2×2 block at the origin.
        let coarse = pyramid
            .brick(BrickKey {
                level: 1,
                index: [0; 3],
            })
            .unwrap();
        let mut sum = 0.0;
        for z in 0..2 {
            for y in 0..2 {
                for x in 0..2 {
                    sum += volume.value(x, y, z);
                }
            }
        }
        let at = (slot + 1) * slot + 1;
        assert!((f64::from(coarse[at]) - sum / 8.0).abs() < 1e-3);
    }
}
