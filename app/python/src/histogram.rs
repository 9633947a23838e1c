//! `voltf.histogram`: the 1D and 2D histograms and the boundary statistics, as `voltf histogram`
//! computes them, as numpy arrays.

use numpy::{IntoPyArray as _, PyArrayMethods as _};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use voltf_core::Progress;
use voltf_core::histogram::boundary::BoundaryStats;
use voltf_core::histogram::{
    Histogram1d, Histogram2d, MAX_BINS, MAX_CELLS, histogram_1d, histogram_2d_and_boundary,
};

use crate::error::{VoltfError, check};
use crate::volume::PyVolume;

/// The histograms of `volume`, the same numbers as `voltf histogram`'s JSON: `range`, `bins`,
/// `counts` (uint64, bins), `gradient` {`range`, `bins`, `counts` (uint64, gradient_bins × bins:
/// row g, column v)}, `boundary` {`g`, `h` (float64 per value bin, NaN where a bin is empty),
/// `sigma`}.
#[pyfunction]
#[pyo3(signature = (volume, *, bins = 256, gradient_bins = 256))]
pub fn histogram<'py>(
    py: Python<'py>,
    volume: &PyVolume,
    bins: usize,
    gradient_bins: usize,
) -> PyResult<Bound<'py, PyDict>> {
    check_bins(bins, gradient_bins)?;
    let inner = std::sync::Arc::clone(&volume.inner);
    let (h1, h2, boundary) = py
        .detach(move || -> anyhow::Result<_> {
            let progress = Progress::new();
            let h1 = histogram_1d(&inner, bins, &progress)?;
            let (h2, boundary) = histogram_2d_and_boundary(&inner, bins, gradient_bins, &progress)?;
            Ok((h1, h2, boundary))
        })
        .map_err(|e| crate::error::to_py(&e))?;

    histogram_dict(py, h1, h2, &boundary)
}

/// The dict of `voltf.histogram` for these histograms.
pub fn histogram_dict<'py>(
    py: Python<'py>,
    h1: Histogram1d,
    h2: Histogram2d,
    boundary: &BoundaryStats,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("range", (h1.range[0], h1.range[1]))?;
    out.set_item("bins", h1.counts.len())?;
    out.set_item("counts", h1.counts.into_pyarray(py))?;
    let gradient = PyDict::new(py);
    gradient.set_item("range", (h2.gradient_range[0], h2.gradient_range[1]))?;
    gradient.set_item("bins", h2.gradient_bins)?;
    let counts = check(
        h2.counts
            .into_pyarray(py)
            .reshape([h2.gradient_bins, h2.value_bins]),
    )?;
    gradient.set_item("counts", counts)?;
    out.set_item("gradient", gradient)?;
    let stats = PyDict::new(py);
    stats.set_item("sigma", boundary.sigma())?;
    stats.set_item("g", boundary.g.clone().into_pyarray(py))?;
    stats.set_item("h", boundary.h.clone().into_pyarray(py))?;
    out.set_item("boundary", stats)?;
    Ok(out)
}

/// Refuses bin counts the histograms cannot take: each from 1 to [`MAX_BINS`], at most
/// [`MAX_CELLS`] 2D bins.
pub fn check_bins(bins: usize, gradient_bins: usize) -> PyResult<()> {
    if !(1..=MAX_BINS).contains(&bins) || !(1..=MAX_BINS).contains(&gradient_bins) {
        return Err(VoltfError::new_err(format!(
            "bins {bins}, gradient_bins {gradient_bins}: each from 1 to {MAX_BINS}"
        )));
    }
    let cells = bins * gradient_bins;
    if cells > MAX_CELLS {
        return Err(VoltfError::new_err(format!(
            "bins {bins} × gradient_bins {gradient_bins} = {cells} 2D bins; at most {MAX_CELLS}"
        )));
    }
    Ok(())
}
