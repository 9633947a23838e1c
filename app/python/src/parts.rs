//! The streamed statistics in parts, for `voltf.dask`: each task counts a run of z slices of an
//! OME-Zarr level (read by voltf on the worker) or of a block of a dask array (with one
//! neighbour slice on each side), the parts add up in Python, and `finish_parts` turns the sums
//! into what `voltf histogram --streamed` writes.

use std::ops::Range;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray as _, PyArrayMethods as _};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use voltf_core::histogram::boundary::SumParts;
use voltf_core::histogram::streamed::{
    Bins, CountPart, Edges, RangePart, SlabSource, count_pass, finish, range_pass,
};
use voltf_core::io::zarr;
use voltf_core::{Problem, Progress, VoxelData, VoxelType};

use crate::error::{VoltfError, check};

/// The finest level (or `?level=N`) of the OME-Zarr `spec`, opened for slab reads.
fn level(spec: &str) -> anyhow::Result<zarr::LevelReader> {
    let source = zarr::Source::parse(spec).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    let image = zarr::open(&source).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    image
        .level_reader(source.level.unwrap_or(0))
        .map_err(|e| anyhow::anyhow!("{spec}: {e}"))
}

/// What a task needs to plan: dims (x, y, z), spacing, the voxel type, the chunk depth, the name.
#[pyfunction]
pub fn zarr_info<'py>(py: Python<'py>, spec: &str) -> PyResult<Bound<'py, PyDict>> {
    let spec_owned = spec.to_owned();
    let reader = check(py.detach(move || level(&spec_owned)))?;
    let out = PyDict::new(py);
    out.set_item("dims", reader.dims.to_vec())?;
    out.set_item("spacing", reader.spacing.to_vec())?;
    out.set_item("voxel_type", reader.voxel_type().name())?;
    out.set_item("slab_depth", SlabSource::slab_depth(&reader))?;
    out.set_item(
        "name",
        zarr::Source::parse(spec)
            .map(|s| s.name())
            .unwrap_or_default(),
    )?;
    Ok(out)
}

/// A block of slices `first..first + depth` of a volume of `dims`, as a slab source: what a
/// dask task holds (its run and one neighbour slice on each side).
struct Block {
    data: VoxelData,
    first: usize,
    dims: [usize; 3],
    spacing: [f64; 3],
}

impl SlabSource for Block {
    fn dims(&self) -> [usize; 3] {
        self.dims
    }
    fn spacing(&self) -> [f64; 3] {
        self.spacing
    }
    fn slab_depth(&self) -> usize {
        16
    }
    fn read_slices(&self, z: Range<usize>) -> Result<VoxelData, Problem> {
        let slice = self.dims[0] * self.dims[1];
        let held = self.data.len() / slice.max(1);
        if z.start < self.first || z.end > self.first + held {
            return Err(Problem::Header(format!(
                "slices {z:?} are outside the block's {}..{}",
                self.first,
                self.first + held
            )));
        }
        let span = (z.start - self.first) * slice..(z.end - self.first) * slice;
        Ok(match &self.data {
            VoxelData::U8(v) => VoxelData::U8(v[span].to_vec()),
            VoxelData::U16(v) => VoxelData::U16(v[span].to_vec()),
            VoxelData::I16(v) => VoxelData::I16(v[span].to_vec()),
            VoxelData::F32(v) => VoxelData::F32(v[span].to_vec()),
        })
    }
}

/// A numpy block [z, y, x] of slices `first..` of a volume `nz` deep, copied.
fn block(
    array: &Bound<'_, PyAny>,
    first: usize,
    nz: usize,
    spacing: (f64, f64, f64),
) -> PyResult<Block> {
    let Some(([_, ny, nx], data)) = crate::array::voxels_3d(array) else {
        return Err(VoltfError::new_err(
            "a block is a 3D array [z, y, x] of uint8, uint16, int16 or float32",
        ));
    };
    Ok(Block {
        data,
        first,
        dims: [nx, ny, nz],
        spacing: [spacing.0, spacing.1, spacing.2],
    })
}

fn range_dict(py: Python<'_>, part: RangePart) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("range", part.range.to_vec())?;
    out.set_item("nonfinite", part.nonfinite)?;
    out.set_item("max_squared", part.max_squared)?;
    let n = part.brick_ranges.len();
    let flat: Vec<f32> = part.brick_ranges.into_iter().flatten().collect();
    out.set_item(
        "brick_ranges",
        check(Array2::from_shape_vec((n, 2), flat))?.into_pyarray(py),
    )?;
    Ok(out)
}

fn count_dict(py: Python<'_>, part: CountPart) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("one_d", part.one_d.into_pyarray(py))?;
    out.set_item("two_d", part.two_d.into_pyarray(py))?;
    let s = part.sums;
    out.set_item("bin_g", s.bin_g.into_pyarray(py))?;
    out.set_item("bin_h", s.bin_h.into_pyarray(py))?;
    out.set_item("bin_count", s.bin_count.into_pyarray(py))?;
    out.set_item("bin_h_count", s.bin_h_count.into_pyarray(py))?;
    out.set_item("cell_h", s.cell_h.into_pyarray(py))?;
    out.set_item("cell_count", s.cell_count.into_pyarray(py))?;
    out.set_item("cell_h_count", s.cell_h_count.into_pyarray(py))?;
    Ok(out)
}

fn value<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| VoltfError::new_err(format!("a part without {key:?}")))
}

fn number<T: for<'a, 'py> FromPyObject<'a, 'py, Error = PyErr>>(
    d: &Bound<'_, PyDict>,
    key: &str,
) -> PyResult<T> {
    value(d, key)?.extract()
}

fn vector<T: numpy::Element + Copy>(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Vec<T>> {
    let any = value(d, key)?;
    let array = any.cast::<numpy::PyArray1<T>>()?.readonly();
    Ok(array.as_array().to_vec())
}

fn range_part(d: &Bound<'_, PyDict>) -> PyResult<RangePart> {
    let range: Vec<f64> = number(d, "range")?;
    let &[lo, hi] = range.as_slice() else {
        return Err(VoltfError::new_err("range: two numbers"));
    };
    Ok(RangePart {
        range: [lo, hi],
        nonfinite: number(d, "nonfinite")?,
        max_squared: number(d, "max_squared")?,
        brick_ranges: match d.get_item("brick_ranges")? {
            None => Vec::new(),
            Some(b) => {
                let b = b.cast::<numpy::PyArray2<f32>>()?.readonly();
                b.as_array()
                    .rows()
                    .into_iter()
                    .map(|r| [r[0], r[1]])
                    .collect()
            }
        },
    })
}

fn count_part(d: &Bound<'_, PyDict>) -> PyResult<CountPart> {
    Ok(CountPart {
        one_d: vector(d, "one_d")?,
        two_d: vector(d, "two_d")?,
        sums: SumParts {
            bin_g: vector(d, "bin_g")?,
            bin_h: vector(d, "bin_h")?,
            bin_count: vector(d, "bin_count")?,
            bin_h_count: vector(d, "bin_h_count")?,
            cell_h: vector(d, "cell_h")?,
            cell_count: vector(d, "cell_count")?,
            cell_h_count: vector(d, "cell_h_count")?,
        },
    })
}

fn bins(bins: usize, gradient_bins: usize) -> PyResult<Bins> {
    crate::histogram::check_bins(bins, gradient_bins)?;
    Ok(Bins::new(bins, bins, gradient_bins))
}

/// The first pass over slices `z0..z1` of the OME-Zarr `spec`.
#[pyfunction]
pub fn zarr_range_part<'py>(
    py: Python<'py>,
    spec: &str,
    z0: usize,
    z1: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = spec.to_owned();
    let part = py.detach(move || -> anyhow::Result<RangePart> {
        let reader = level(&spec)?;
        range_pass(&reader, z0..z1, &Progress::new()).map_err(|e| anyhow::anyhow!("{spec}: {e}"))
    });
    range_dict(py, check(part)?)
}

/// The second pass over slices `z0..z1` of the OME-Zarr `spec`, in the edges of the whole
/// volume's first pass `whole`.
#[pyfunction]
pub fn zarr_count_part<'py>(
    py: Python<'py>,
    spec: &str,
    z0: usize,
    z1: usize,
    whole: &Bound<'py, PyDict>,
    bin_count: usize,
    gradient_bins: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let edges = Edges::new(&range_part(whole)?, bins(bin_count, gradient_bins)?);
    let spec = spec.to_owned();
    let part = py.detach(move || -> anyhow::Result<CountPart> {
        let reader = level(&spec)?;
        count_pass(&reader, z0..z1, &edges, &Progress::new())
            .map_err(|e| anyhow::anyhow!("{spec}: {e}"))
    });
    count_dict(py, check(part)?)
}

/// The first pass over slices `z0..z1` of a volume `nz` deep, given `block`: its slices from
/// `max(z0 − 1, 0)` to `min(z1 + 1, nz)`.
#[pyfunction]
pub fn block_range_part<'py>(
    py: Python<'py>,
    block: &Bound<'py, PyAny>,
    z0: usize,
    z1: usize,
    nz: usize,
    spacing: (f64, f64, f64),
) -> PyResult<Bound<'py, PyDict>> {
    let source = self::block(block, z0.saturating_sub(1), nz, spacing)?;
    let part = py.detach(move || range_pass(&source, z0..z1, &Progress::new()));
    range_dict(py, check(part)?)
}

/// The second pass over slices `z0..z1` of a volume `nz` deep, given `block` as for
/// [`block_range_part`].
#[pyfunction]
#[expect(
    clippy::too_many_arguments,
    reason = "a task's inputs, as dask passes them"
)]
pub fn block_count_part<'py>(
    py: Python<'py>,
    block: &Bound<'py, PyAny>,
    z0: usize,
    z1: usize,
    nz: usize,
    spacing: (f64, f64, f64),
    whole: &Bound<'py, PyDict>,
    bin_count: usize,
    gradient_bins: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let edges = Edges::new(&range_part(whole)?, bins(bin_count, gradient_bins)?);
    let source = self::block(block, z0.saturating_sub(1), nz, spacing)?;
    let part = py.detach(move || count_pass(&source, z0..z1, &edges, &Progress::new()));
    count_dict(py, check(part)?)
}

/// The statistics of a volume of `dims` (x, y, z) from its merged parts: the dict
/// `voltf.histogram` returns, plus `nonfinite` and `brick_ranges` (float32, one row per level-0
/// brick of 30³, x fastest). With `out`, also writes them as `voltf histogram` does (the file
/// `voltf suggest --statistics` reads), the range as integers for `voxel_type` u8/u16/i16.
#[pyfunction]
#[pyo3(signature = (dims, ranges, counts, bin_count, gradient_bins, voxel_type = "f32", out = None))]
#[expect(
    clippy::too_many_arguments,
    reason = "the merged parts and what the file needs"
)]
pub fn finish_parts<'py>(
    py: Python<'py>,
    dims: (usize, usize, usize),
    ranges: &Bound<'py, PyDict>,
    counts: &Bound<'py, PyDict>,
    bin_count: usize,
    gradient_bins: usize,
    voxel_type: &str,
    out: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let ranges = range_part(ranges)?;
    let edges = Edges::new(&ranges, bins(bin_count, gradient_bins)?);
    let counts = count_part(counts)?;
    if counts.one_d.len() != bin_count || counts.sums.bin_g.len() != bin_count {
        return Err(VoltfError::new_err(
            "the parts were counted with other bins",
        ));
    }
    let stats = finish([dims.0, dims.1, dims.2], ranges, &edges, counts);
    if let Some(path) = out {
        let voxel_type = VoxelType::from_name(voxel_type).unwrap_or(VoxelType::F32);
        check(voltf::cli::histogram::write_json(
            std::path::Path::new(path),
            &stats.one_d,
            &stats.two_d,
            &stats.boundary,
            voxel_type,
        ))?;
    }
    let out = crate::histogram::histogram_dict(py, stats.one_d, stats.two_d, &stats.boundary)?;
    out.set_item("nonfinite", stats.nonfinite)?;
    let n = stats.brick_ranges.ranges.len();
    let flat: Vec<f32> = stats.brick_ranges.ranges.into_iter().flatten().collect();
    out.set_item(
        "brick_ranges",
        check(Array2::from_shape_vec((n, 2), flat))?.into_pyarray(py),
    )?;
    Ok(out)
}
