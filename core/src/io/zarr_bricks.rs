//! An OME-Zarr image as the renderer's bricks ([`BrickSource`]): brick level L is read from the
//! multiscale dataset holding the image at 1/2^L of the finest resolution (each box a brick and
//! its border, never a whole level, through a cache of decoded chunks), and the levels coarser than the image's coarsest dataset
//! come from a [`VolumePyramid`] of that dataset, read once into memory.

use std::sync::{Arc, OnceLock};

use crate::bricks::BrickRanges;
use crate::bricks::pyramid::{
    BRICK_EDGE, BRICK_RANGE_MARGIN, BrickError, BrickKey, BrickSource, VolumePyramid, brick_grid,
    coarsest_level, level_dims,
};
use crate::io::zarr::{Image, LevelReader};
use crate::{Limits, Problem, Progress, Volume, with_voxels};

/// Decoded chunks each dataset keeps for the bricks that share them: a 32³ brick with its
/// border reads parts of up to eight chunks, and its neighbours read the same chunks again
/// (over HTTP each miss is a whole chunk's request). Four datasets hold at most 256 MiB.
pub const CHUNK_CACHE_BYTES: u64 = 64 << 20;

/// The bricks of an OME-Zarr image.
pub struct ZarrBricks {
    dims: [usize; 3],
    /// Per brick level, the dataset that holds it (`None` past the datasets).
    readers: Vec<Option<LevelReader>>,
    /// The coarsest dataset in memory and its brick level: levels from there on are its own.
    top: VolumePyramid,
    top_level: u32,
    /// The level-0 brick ranges, once a streamed pass has found them.
    ranges: OnceLock<Arc<BrickRanges>>,
}

impl ZarrBricks {
    /// The bricks of `image`: its datasets that halve the finest per level (`ceil` or `floor`
    /// of dims / 2^L) serve their level; the coarsest of them is read now (within `limits`).
    pub fn new(image: &Image, limits: &Limits, progress: &Progress) -> Result<Self, Problem> {
        let Some(finest) = image.levels.first() else {
            return Err(Problem::Header("the image has no levels".into()));
        };
        let dims = finest.dims.map(|d| d as usize);
        let top_possible = coarsest_level(dims);
        let mut readers: Vec<Option<LevelReader>> = Vec::new();
        let mut top: Option<(usize, u32)> = None;
        for level in 0..=top_possible {
            let want = level_dims(dims, level);
            let floor = dims.map(|d| (d >> level).max(1));
            let found = image.levels.iter().position(|l| {
                let d = l.dims.map(|d| d as usize);
                d == want || d == floor
            });
            match found {
                Some(k) => {
                    readers.push(Some(
                        image.level_reader(k)?.with_chunk_cache(CHUNK_CACHE_BYTES),
                    ));
                    top = Some((k, level));
                }
                None if level == 0 => {
                    return Err(Problem::Header("the finest level cannot be read".into()));
                }
                None => break,
            }
        }
        let Some((top_dataset, top_level)) = top else {
            return Err(Problem::Header(
                "no level of the image halves the finest".into(),
            ));
        };
        let volume: Volume = image.read_level(top_dataset, "coarsest", limits, progress)?;
        Ok(Self {
            dims,
            readers,
            top: VolumePyramid::new(Arc::new(volume)),
            top_level,
            ranges: OnceLock::new(),
        })
    }

    /// Gives the level-0 brick ranges (those of the streamed statistics, which read every
    /// voxel): from then on refinement skips what the classification cannot colour. Refused
    /// when they are not this image's bricks of [`BRICK_EDGE`] widened by
    /// [`BRICK_RANGE_MARGIN`]; the first ranges given stay.
    pub fn set_ranges(&self, ranges: BrickRanges) -> Result<(), Problem> {
        let grid = brick_grid(self.dims, 0);
        if ranges.brick != BRICK_EDGE
            || ranges.margin != BRICK_RANGE_MARGIN
            || ranges.counts != grid
            || ranges.ranges.len() != grid.iter().product::<usize>()
        {
            return Err(Problem::Header(format!(
                "brick ranges of {:?} bricks of {} (margin {}) are not this image's {grid:?} bricks",
                ranges.counts, ranges.brick, ranges.margin
            )));
        }
        // A second call keeps the first ranges: both describe the same voxels.
        let _ = self.ranges.set(Arc::new(ranges));
        Ok(())
    }
}

impl BrickSource for ZarrBricks {
    fn dims(&self) -> [usize; 3] {
        self.dims
    }

    fn ranges(&self) -> Option<Arc<BrickRanges>> {
        self.ranges.get().cloned()
    }

    fn brick(&self, key: BrickKey) -> Result<Vec<f32>, BrickError> {
        let level = u32::from(key.level);
        if level >= self.top_level {
            return self.top.brick(BrickKey {
                level: (level - self.top_level) as u8,
                index: key.index,
            });
        }
        let Some(Some(reader)) = self.readers.get(level as usize) else {
            return Err(BrickError(format!("no dataset holds brick level {level}")));
        };
        let dims = reader.dims;
        // The brick and its border, clamped to the level; cut_brick clamps again within it.
        let lo: [u64; 3] = std::array::from_fn(|a| {
            (u64::from(key.index[a]) * BRICK_EDGE as u64)
                .saturating_sub(1)
                .min(dims[a] - 1)
        });
        let hi: [u64; 3] = std::array::from_fn(|a| {
            ((u64::from(key.index[a]) + 1) * BRICK_EDGE as u64 + 1)
                .min(dims[a])
                .max(lo[a] + 1)
        });
        let data = reader
            .read_box(lo, hi)
            .map_err(|e| BrickError(format!("brick {key:?}: {e}")))?;
        let box_dims: [usize; 3] = std::array::from_fn(|a| (hi[a] - lo[a]) as usize);
        // Index the box as a small volume whose brick 0 starts at `lo`: shift by the box's
        // offset from the brick's first border voxel.
        let offset: [i64; 3] = std::array::from_fn(|a| {
            u64::from(key.index[a]) as i64 * BRICK_EDGE as i64 - 1 - lo[a] as i64
        });
        Ok(with_voxels!(&data, v => shifted_brick(v, box_dims, offset)))
    }
}

/// The (B + 2)³ brick whose first border voxel sits at `offset` in a box of `dims` voxels,
/// clamped to the box (which holds every voxel of the brick inside the level); non-finite
/// voxels read as 0 (the range that would replace them is not known before the statistics).
fn shifted_brick<T: crate::voxel::Voxel>(
    values: &[T],
    dims: [usize; 3],
    offset: [i64; 3],
) -> Vec<f32> {
    let slot = BRICK_EDGE + 2;
    let coord = |a: usize, l: usize| (offset[a] + l as i64).clamp(0, dims[a] as i64 - 1) as usize;
    let mut out = Vec::with_capacity(slot.pow(3));
    for lz in 0..slot {
        let z = coord(2, lz);
        for ly in 0..slot {
            let y = coord(1, ly);
            let row = (z * dims[1] + y) * dims[0];
            out.extend((0..slot).map(|lx| {
                let v = values[row + coord(0, lx)];
                if v.is_finite() { v.to_f32() } else { 0.0 }
            }));
        }
    }
    out
}
