//! `voltf.Volume` and `voltf.load`: a volume in memory, its voxels as a read-only numpy view.

use std::sync::Arc;

use numpy::ndarray::ArrayView3;
use numpy::{PyArray3, PyArrayMethods as _};
use pyo3::prelude::*;
use voltf_core::io::{Endian, LoadOptions, RawSpec};
use voltf_core::voxel::VoxelData;
use voltf_core::{Progress, Volume, VoxelType};

use crate::error::{VoltfError, check};

/// A volume: voxels in the type the file stored (uint8, uint16, int16 or float32), spacing,
/// orientation. `voxels` is a read-only numpy view of voltf's own buffer, indexed [z, y, x].
#[pyclass(name = "Volume", module = "voltf", frozen)]
pub struct PyVolume {
    /// The volume (shared with computations running without the GIL).
    pub inner: Arc<Volume>,
}

#[pymethods]
impl PyVolume {
    /// A volume from a 3D numpy array indexed [z, y, x] (uint8, uint16, int16 or float32; other
    /// types are refused), copied into voltf's layout.
    #[staticmethod]
    #[pyo3(signature = (array, spacing = (1.0, 1.0, 1.0), name = "array"))]
    fn from_array(
        array: &Bound<'_, PyAny>,
        spacing: (f64, f64, f64),
        name: &str,
    ) -> PyResult<Self> {
        let dims_of = |shape: &[usize]| -> PyResult<[usize; 3]> {
            match *shape {
                [z, y, x] => Ok([x, y, z]),
                _ => Err(VoltfError::new_err(format!(
                    "{name}: a volume is a 3D array indexed [z, y, x], not {}D",
                    shape.len()
                ))),
            }
        };
        if let Some(([z, y, x], data)) = crate::array::voxels_3d(array) {
            return build(name, [x, y, z], spacing, data);
        }
        let dtype = array
            .getattr("dtype")
            .map_or_else(|_| "not an array".to_owned(), |d| d.to_string());
        let ndim = array.getattr("ndim").ok();
        if ndim.is_some_and(|n| n.extract::<usize>().is_ok_and(|n| n != 3)) {
            let shape: Vec<usize> = array.getattr("shape")?.extract()?;
            dims_of(&shape)?;
        }
        Err(VoltfError::new_err(format!(
            "{name}: voxels of type {dtype} are not one voltf reads (uint8, uint16, int16, \
             float32); convert with array.astype(...)"
        )))
    }

    /// The voxels, a read-only numpy array indexed [z, y, x] over voltf's buffer (no copy).
    #[getter]
    fn voxels<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let volume = Arc::clone(&slf.get().inner);
        let [x, y, z] = volume.dims();
        let shape = (z, y, x);
        macro_rules! view {
            ($v:expr) => {{
                let view = check(ArrayView3::from_shape(shape, $v.as_slice()))?;
                // SAFETY: the array borrows the volume's buffer, which `slf` owns through an
                // `Arc` that nothing mutates; numpy keeps `slf` alive as the array's base, and
                // the array is made read-only below, so Python cannot write through it.
                #[expect(
                    unsafe_code,
                    reason = "a numpy view of voltf's buffer, without copying"
                )]
                let array = unsafe { PyArray3::borrow_from_array(&view, slf.clone().into_any()) };
                array.readwrite().make_nonwriteable();
                array.into_any()
            }};
        }
        Ok(match volume.data() {
            VoxelData::U8(v) => view!(v),
            VoxelData::U16(v) => view!(v),
            VoxelData::I16(v) => view!(v),
            VoxelData::F32(v) => view!(v),
        })
    }

    /// The name (the file's, or `from_array`'s `name`).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Voxels along (x, y, z).
    #[getter]
    fn dims(&self) -> (usize, usize, usize) {
        let [x, y, z] = self.inner.dims();
        (x, y, z)
    }

    /// The numpy shape (z, y, x) of `voxels`.
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        let [x, y, z] = self.inner.dims();
        (z, y, x)
    }

    /// Voxel spacing along (x, y, z), world units.
    #[getter]
    fn spacing(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.inner.spacing();
        (x, y, z)
    }

    /// The stored voxel type: "u8", "u16", "i16" or "f32".
    #[getter]
    fn voxel_type(&self) -> &'static str {
        self.inner.voxel_type().name()
    }

    /// (min, max) over the finite voxels.
    #[getter]
    fn range(&self) -> (f64, f64) {
        let [lo, hi] = self.inner.range();
        (lo, hi)
    }

    /// Channels: 1 (a voltf volume holds one scalar field; `load_channels` gives one volume
    /// per channel of an image).
    #[getter]
    #[expect(
        clippy::unused_self,
        reason = "a property of every volume, as Python reads it; always one field today"
    )]
    fn channels(&self) -> usize {
        1
    }

    /// Where the volume sits: (directions, origin, frame) — the unit world direction of the
    /// x, y and z axes, the world position of voxel (0, 0, 0)'s centre, and the patient frame
    /// they are written in ("Lps", "Ras") or None; None for a volume without placement.
    #[getter]
    fn orientation(&self) -> Option<Placement> {
        self.inner.orientation().map(|o| {
            (
                o.directions.iter().map(|c| c.to_vec()).collect(),
                o.origin.to_vec(),
                o.frame.map(|f| format!("{f:?}")),
            )
        })
    }

    fn __repr__(&self) -> String {
        let [x, y, z] = self.inner.dims();
        let [sx, sy, sz] = self.inner.spacing();
        format!(
            "Volume({:?}, {x}×{y}×{z} {}, spacing {sx}×{sy}×{sz})",
            self.inner.name(),
            self.inner.voxel_type()
        )
    }
}

/// An orientation as Python gets it: (directions, origin, frame).
type Placement = (Vec<Vec<f64>>, Vec<f64>, Option<String>);

fn build(
    name: &str,
    dims: [usize; 3],
    spacing: (f64, f64, f64),
    data: VoxelData,
) -> PyResult<PyVolume> {
    let volume = check(Volume::new(
        name,
        dims,
        [spacing.0, spacing.1, spacing.2],
        data,
    ))?;
    Ok(PyVolume {
        inner: Arc::new(volume),
    })
}

/// Reads a volume as `voltf VOLUME` does: any file or folder voltf reads, or
/// `sample:NAME[?size=N]`; `spacing` replaces the file's; `raw_dims` (with `raw_type`, …)
/// reads a headerless raw file.
#[pyfunction]
#[pyo3(signature = (path, *, spacing = None, raw_dims = None, raw_type = "u8", raw_spacing = (1.0, 1.0, 1.0), raw_endian = "little", raw_header_bytes = 0))]
#[expect(
    clippy::too_many_arguments,
    reason = "the CLI's volume flags, as keywords"
)]
pub fn load(
    py: Python<'_>,
    path: &str,
    spacing: Option<(f64, f64, f64)>,
    raw_dims: Option<(u64, u64, u64)>,
    raw_type: &str,
    raw_spacing: (f64, f64, f64),
    raw_endian: &str,
    raw_header_bytes: u64,
) -> PyResult<PyVolume> {
    let raw = match raw_dims {
        None => None,
        Some((x, y, z)) => Some(RawSpec {
            dims: [x, y, z],
            ty: VoxelType::from_name(raw_type).ok_or_else(|| {
                VoltfError::new_err(format!("raw_type {raw_type:?}: one of u8, u16, i16, f32"))
            })?,
            spacing: [raw_spacing.0, raw_spacing.1, raw_spacing.2],
            endian: match raw_endian {
                "little" => Endian::Little,
                "big" => Endian::Big,
                other => {
                    return Err(VoltfError::new_err(format!(
                        "raw_endian {other:?}: little or big"
                    )));
                }
            },
            header_bytes: raw_header_bytes,
        }),
    };
    let options = LoadOptions {
        raw,
        spacing: spacing.map(|(x, y, z)| [x, y, z]),
        ..LoadOptions::default()
    };
    let path = path.to_owned();
    let volume = py.detach(move || voltf_core::io::load(&path, &options, &Progress::new()));
    Ok(PyVolume {
        inner: Arc::new(check(volume)?),
    })
}

/// Reads every channel of an image (a 4D NRRD's or NIfTI's channel axis, a MetaImage's
/// channels, an ImageJ hyperstack's, an OME-Zarr's `c` axis) as `voltf info` counts them:
/// one volume per channel, on one grid. A file without channels gives one.
#[pyfunction]
#[pyo3(signature = (path, *, spacing = None))]
pub fn load_channels(
    py: Python<'_>,
    path: &str,
    spacing: Option<(f64, f64, f64)>,
) -> PyResult<Vec<PyVolume>> {
    let options = LoadOptions {
        spacing: spacing.map(|(x, y, z)| [x, y, z]),
        ..LoadOptions::default()
    };
    let path = path.to_owned();
    let image = py.detach(move || voltf_core::io::load_channels(&path, &options, &Progress::new()));
    Ok(check(image)?
        .into_channels()
        .into_iter()
        .map(|v| PyVolume { inner: Arc::new(v) })
        .collect())
}
