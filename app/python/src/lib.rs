//! The `voltf._voltf` extension module: voltf's readers, histograms, suggestions,
//! pre-integrated tables and headless renders for Python, over the same code as the CLI. The
//! `voltf` package (`python/voltf`) re-exports it with docstrings and type stubs.
//!
//! Every function releases the GIL while it computes and raises `voltf.VoltfError` with the
//! CLI's one-line message.

mod array;
mod error;
mod histogram;
mod parts;
mod preintegrate;
mod preset;
mod render;
mod suggest;
mod volume;

use pyo3::prelude::*;

/// The module `voltf._voltf`.
#[pymodule]
fn _voltf(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("VoltfError", m.py().get_type::<error::VoltfError>())?;
    m.add_class::<volume::PyVolume>()?;
    m.add_class::<preset::PyPreset>()?;
    m.add_function(wrap_pyfunction!(volume::load, m)?)?;
    m.add_function(wrap_pyfunction!(volume::load_channels, m)?)?;
    m.add_function(wrap_pyfunction!(histogram::histogram, m)?)?;
    m.add_function(wrap_pyfunction!(suggest::suggest, m)?)?;
    m.add_function(wrap_pyfunction!(preintegrate::preintegrate, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(parts::zarr_info, m)?)?;
    m.add_function(wrap_pyfunction!(parts::zarr_range_part, m)?)?;
    m.add_function(wrap_pyfunction!(parts::zarr_count_part, m)?)?;
    m.add_function(wrap_pyfunction!(parts::block_range_part, m)?)?;
    m.add_function(wrap_pyfunction!(parts::block_count_part, m)?)?;
    m.add_function(wrap_pyfunction!(parts::finish_parts, m)?)?;
    Ok(())
}
