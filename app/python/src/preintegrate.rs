//! `voltf.preintegrate`: the pre-integrated table `voltf preintegrate` writes, as a numpy array.

use numpy::{PyArray3, PyArrayMethods as _};
use pyo3::prelude::*;
use voltf_core::Progress;
use voltf_core::preint::{PreintParams, preintegrate_tf};
use voltf_core::preset::{Positions, PreintegrationMode};

use crate::error::{VoltfError, check, to_py};
use crate::preset::PyPreset;

/// The pre-integrated table of `preset`'s 1D TF (and iso-surfaces unless `iso` is false) for
/// segments of `step` world units: a float32 array of shape (N, N, 4), premultiplied RGBA,
/// `[j, i]` the entry for front scalar s_f = lo + (hi − lo)(i + ½)/N and back scalar s_b
/// likewise with j — the bytes `voltf preintegrate` writes. `size` and `mode` ("exact",
/// "fast") default to the preset's; `range` (lo, hi) to its value range, else the TF's node
/// span ([0, 1] for relative presets); `clamp` clamps fast mode's colour to α.
#[pyfunction]
#[pyo3(signature = (preset, *, step, size = None, mode = None, range = None, iso = true, clamp = false))]
#[expect(clippy::too_many_arguments, reason = "the CLI's flags, as keywords")]
pub fn preintegrate<'py>(
    py: Python<'py>,
    preset: &PyPreset,
    step: f64,
    size: Option<usize>,
    mode: Option<&str>,
    range: Option<(f64, f64)>,
    iso: bool,
    clamp: bool,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    if !(step.is_finite() && step > 0.0) {
        return Err(VoltfError::new_err(format!(
            "step {step}: a positive segment length in world units"
        )));
    }
    let source = &preset.inner;
    let range = match range {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => [lo, hi],
        Some((lo, hi)) => {
            return Err(VoltfError::new_err(format!(
                "range ({lo}, {hi}): need finite numbers with lo < hi"
            )));
        }
        None => match (source.value_range, source.positions) {
            (Some(range), _) => range,
            (None, Positions::Relative) => [0.0, 1.0],
            (None, Positions::Absolute) => match source.tf1d.node_span() {
                Some([lo, hi]) if lo < hi => [lo, hi],
                _ => {
                    return Err(VoltfError::new_err(format!(
                        "{:?}: the preset has no value_range and its nodes span no range; \
                         pass range=(lo, hi)",
                        source.name
                    )));
                }
            },
        },
    };
    let resolved = source.resolved(range);
    let size = size.unwrap_or(resolved.render.preintegration.size);
    if !(2..=4096).contains(&size) {
        return Err(VoltfError::new_err(format!("size {size}: from 2 to 4096")));
    }
    let mode = match mode {
        None => resolved.render.preintegration.mode,
        Some("exact") => PreintegrationMode::Exact,
        Some("fast") => PreintegrationMode::Fast,
        Some(other) => {
            return Err(VoltfError::new_err(format!(
                "mode {other:?}: exact or fast"
            )));
        }
    };
    let params = PreintParams {
        opacity_unit_distance: resolved.opacity_unit_distance,
        mode,
        clamp_fast: clamp,
        ..PreintParams::new(size, range, step)
    };
    let table = py
        .detach(move || {
            let surfaces = if iso { resolved.iso.as_slice() } else { &[] };
            preintegrate_tf(&resolved.tf1d, surfaces, &params, &Progress::new())
        })
        .map_err(|e| to_py(&e.into()))?;
    let flat: Vec<f32> = table.rgba.iter().flatten().copied().collect();
    check(numpy::PyArray1::from_vec(py, flat).reshape([size, size, 4]))
}
