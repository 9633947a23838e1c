//! The grid the samples are generated on: parallel slice filling and voxel coordinates.

use rayon::prelude::*;

use crate::voxel::Voxel;
use crate::{Cancelled, Progress};

/// Fills an `n`³ grid slice by slice in parallel: `slice(z, out)` writes the `n²` voxels of
/// slice `z` (x fastest). One progress unit per slice; stops between slices once cancelled.
pub(crate) fn fill_slices<T: Voxel + Default>(
    n: usize,
    progress: &Progress,
    slice: impl Fn(usize, &mut [T]) + Sync,
) -> Result<Vec<T>, Cancelled> {
    progress.set_total(n as u64);
    let mut voxels = vec![T::default(); n * n * n];
    voxels
        .par_chunks_mut(n * n)
        .enumerate()
        .try_for_each(|(z, out)| {
            progress.check()?;
            slice(z, out);
            progress.advance(1);
            Ok(())
        })?;
    Ok(voxels)
}

/// The centre of voxel `i` of `n` mapped onto `[-1, 1]`, both ends included (voxel 0 at −1,
/// voxel n−1 at +1), so that an odd `n` puts a voxel exactly on the origin.
pub(crate) fn unit_coordinate(i: usize, n: usize) -> f64 {
    if n < 2 {
        return 0.0;
    }
    -1.0 + 2.0 * i as f64 / (n - 1) as f64
}
