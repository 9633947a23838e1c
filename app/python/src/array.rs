//! numpy arrays of voxels: the one conversion of a 3D array of a type voltf reads into
//! [`VoxelData`] (copied, so the GIL can be released while voltf works on it).

use numpy::{PyArray3, PyArrayMethods as _, PyUntypedArrayMethods as _};
use pyo3::prelude::*;
use voltf_core::voxel::VoxelData;

/// The voxels of `array` in its own order ([z, y, x] for a volume) with its shape, or `None`
/// when it is not a 3D array of uint8, uint16, int16 or float32.
pub fn voxels_3d(array: &Bound<'_, PyAny>) -> Option<([usize; 3], VoxelData)> {
    macro_rules! take {
        ($t:ty, $variant:ident) => {
            if let Ok(a) = array.cast::<PyArray3<$t>>() {
                let a = a.readonly();
                let &[z, y, x] = a.shape() else {
                    return None;
                };
                return Some((
                    [z, y, x],
                    VoxelData::$variant(a.as_array().iter().copied().collect()),
                ));
            }
        };
    }
    take!(u8, U8);
    take!(u16, U16);
    take!(i16, I16);
    take!(f32, F32);
    None
}
