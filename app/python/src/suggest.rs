//! `voltf.suggest`: the preset `voltf suggest` writes.

use std::sync::Arc;

use pyo3::prelude::*;
use voltf_core::Progress;
use voltf_core::histogram::boundary::boundary_stats;
use voltf_core::histogram::histogram_1d;

use crate::error::{VoltfError, to_py};
use crate::preset::PyPreset;
use crate::volume::PyVolume;

/// The suggested preset for `volume` (Kindlmann & Durkin's boundary emphasis): tents `width` σ
/// wide and `height` high at each boundary; `two_d` adds one triangle widget per boundary and
/// makes the 2D TF the technique. The same preset as `voltf suggest --bins … --width …
/// --height … [--2d]`.
#[pyfunction]
#[pyo3(signature = (volume, *, bins = 256, width = 1.0, height = 0.6, two_d = false))]
pub fn suggest(
    py: Python<'_>,
    volume: &PyVolume,
    bins: usize,
    width: f64,
    height: f64,
    two_d: bool,
) -> PyResult<PyPreset> {
    if !(2..=65_536).contains(&bins) {
        return Err(VoltfError::new_err(format!("bins {bins}: from 2 to 65536")));
    }
    if !(width.is_finite() && width > 0.0 && height > 0.0 && height <= 1.0) {
        return Err(VoltfError::new_err(format!(
            "width {width}, height {height}: width > 0 and height in (0, 1]"
        )));
    }
    let inner = Arc::clone(&volume.inner);
    let suggestion = py
        .detach(move || -> anyhow::Result<_> {
            let progress = Progress::new();
            let histogram = histogram_1d(&inner, bins, &progress)?;
            let stats = boundary_stats(&inner, bins, &progress)?;
            voltf::cli::suggest::suggest(
                inner.name(),
                inner.diagonal_world(),
                &histogram,
                &stats,
                width,
                height,
                two_d,
            )
        })
        .map_err(|e| to_py(&e))?;
    Ok(PyPreset {
        inner: suggestion.preset,
    })
}
