//! Empty-space skipping's data: the value ranges of a coarse grid of bricks ([`BrickRanges`]),
//! which bricks a classification can colour ([`crate::occupancy`]), and how far each empty brick is
//! from the nearest occupied one ([`distance`]), so that a ray leaps over empty space.
//!
//! Brick (i, j, k) covers voxels [i·B, (i+1)·B) along each axis (the last brick of an axis is
//! shorter). Its range is taken over those voxels widened by `margin` voxels on every side
//! (clamped to the volume): every voxel a reconstruction filter reads for a sample inside the
//! brick. With voxel centres at k + ½, a sample at x reads voxels floor(x − ½) … +1 (trilinear)
//! or −1 … +2 (the tricubic B-spline), so margin 1 (trilinear) or 2 (B-spline) covers samples
//! up to half a voxel outside the brick: ample room for rounding. Non-finite voxels are left
//! out, as everywhere.

pub mod distance;
pub mod pyramid;

use rayon::prelude::*;

use crate::voxel::Voxel;
use crate::{Cancelled, Progress, Volume, with_voxels};

/// The value range of every brick of a volume.
#[derive(Clone, Debug, PartialEq)]
pub struct BrickRanges {
    /// The brick edge, voxels.
    pub brick: usize,
    /// The widening of each brick's range, voxels.
    pub margin: usize,
    /// Bricks along x, y and z.
    pub counts: [usize; 3],
    /// `[min, max]` of each brick, x fastest; `[+∞, −∞]` for a brick without finite voxels.
    pub ranges: Vec<[f32; 2]>,
}

impl BrickRanges {
    /// The ranges of `volume`'s bricks of `brick`³ voxels, widened by `margin`. One parallel
    /// pass over brick slabs; cancellable between slabs.
    pub fn new(
        volume: &Volume,
        brick: usize,
        margin: usize,
        progress: &Progress,
    ) -> Result<Self, Cancelled> {
        with_voxels!(volume.data(), voxels => {
            Self::of_voxels(voxels, volume.dims(), brick, margin, progress)
        })
    }

    /// [`BrickRanges::new`] over voxels of `dims` (x fastest), e.g. a downsampled copy.
    ///
    /// # Panics
    /// If `voxels` does not hold `dims` voxels.
    pub fn of_voxels<T: Voxel>(
        voxels: &[T],
        dims: [usize; 3],
        brick: usize,
        margin: usize,
        progress: &Progress,
    ) -> Result<Self, Cancelled> {
        assert_eq!(
            voxels.len(),
            dims.iter().product::<usize>(),
            "voxels of {dims:?}"
        );
        let brick = brick.max(1);
        let counts = dims.map(|d| d.div_ceil(brick));
        let slab = counts[0] * counts[1];
        let mut ranges = vec![[f32::INFINITY, f32::NEG_INFINITY]; slab * counts[2]];
        progress.set_total(counts[2] as u64);
        ranges
            .par_chunks_mut(slab.max(1))
            .enumerate()
            .try_for_each(|(k, out)| {
                progress.check()?;
                slab_ranges(voxels, dims, brick, margin, k, counts, out);
                progress.advance(1);
                Ok::<(), Cancelled>(())
            })?;
        Ok(Self {
            brick,
            margin,
            counts,
            ranges,
        })
    }

    /// How many bricks there are.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }
}

/// The ranges of brick slab `k` (bricks with z index k) into `out`.
fn slab_ranges<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    brick: usize,
    margin: usize,
    k: usize,
    counts: [usize; 3],
    out: &mut [[f32; 2]],
) {
    let [nx, ny, nz] = dims;
    let widened = |i: usize, n: usize| {
        let start = (i * brick).saturating_sub(margin);
        let end = ((i + 1) * brick + margin).min(n);
        start..end
    };
    let zs = widened(k, nz);
    for j in 0..counts[1] {
        let ys = widened(j, ny);
        for i in 0..counts[0] {
            let xs = widened(i, nx);
            let mut range = [f32::INFINITY, f32::NEG_INFINITY];
            for z in zs.clone() {
                for y in ys.clone() {
                    let row = (z * ny + y) * nx;
                    for &v in &voxels[row + xs.start..row + xs.end] {
                        if v.is_finite() {
                            let v = v.to_f32();
                            range[0] = range[0].min(v);
                            range[1] = range[1].max(v);
                        }
                    }
                }
            }
            out[j * counts[0] + i] = range;
        }
    }
}
