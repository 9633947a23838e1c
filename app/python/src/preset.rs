//! `voltf.Preset`: a preset in any format voltf reads and writes.

use std::path::Path;

use pyo3::prelude::*;
use voltf_core::preset::{Preset, PresetFormat, files, native};

use crate::error::{VoltfError, check};

/// A preset: 1D TF, 2D TF, iso-surfaces and render settings (what a native preset holds).
#[pyclass(name = "Preset", module = "voltf")]
#[derive(Clone)]
pub struct PyPreset {
    /// The preset.
    pub inner: Preset,
}

fn format_of(name: Option<&str>) -> PyResult<Option<PresetFormat>> {
    name.map(|n| {
        PresetFormat::from_name(n).ok_or_else(|| {
            let names: Vec<&str> = PresetFormat::ALL.iter().map(|f| f.name()).collect();
            VoltfError::new_err(format!("format {n:?}: one of {}", names.join(", ")))
        })
    })
    .transpose()
}

#[pymethods]
impl PyPreset {
    /// Reads the preset `name` (default the first) from `path`; `format` (native, paraview,
    /// slicer-xml, slicer-vp-json, voreen, inviwo, tuvok-1dt) defaults to detection. Returns
    /// the preset; `dropped` lists what the file had that voltf does not carry over.
    #[staticmethod]
    #[pyo3(signature = (path, *, format = None, name = None))]
    fn load(path: &str, format: Option<&str>, name: Option<&str>) -> PyResult<Self> {
        let imported = check(files::load(Path::new(path), format_of(format)?, name))?;
        Ok(Self {
            inner: imported.preset,
        })
    }

    /// The names of the presets in `path`, in file order.
    #[staticmethod]
    #[pyo3(signature = (path, *, format = None))]
    fn names(path: &str, format: Option<&str>) -> PyResult<Vec<String>> {
        let presets = check(files::read_file(Path::new(path), format_of(format)?))?;
        Ok(presets.into_iter().map(|p| p.preset.name).collect())
    }

    /// Writes the preset to `path` atomically, in `format` (default by extension, as
    /// `voltf preset convert`); returns one sentence per thing the format could not hold.
    #[pyo3(signature = (path, *, format = None))]
    fn save(&self, path: &str, format: Option<&str>) -> PyResult<Vec<String>> {
        let path = Path::new(path);
        let format = files::format_for_writing(path, format_of(format)?);
        check(files::write_file(path, &self.inner, format))
    }

    /// `voltf preset convert`: reads `source` (preset `name`, format `from_format` or
    /// detected) and writes `target` (format `to_format` or by extension); returns the notes
    /// on what the target format could not hold.
    #[staticmethod]
    #[pyo3(signature = (source, target, *, from_format = None, to_format = None, name = None))]
    fn convert(
        source: &str,
        target: &str,
        from_format: Option<&str>,
        to_format: Option<&str>,
        name: Option<&str>,
    ) -> PyResult<Vec<String>> {
        let (source, target) = (Path::new(source), Path::new(target));
        let format = files::format_for_writing(target, format_of(to_format)?);
        let imported = check(files::load(source, format_of(from_format)?, name))?;
        check(files::write_file(target, &imported.preset, format))
    }

    /// The preset from native JSON text (what `to_json` writes).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let mut presets = native::read(text).map_err(|e| VoltfError::new_err(e.to_string()))?;
        Ok(Self {
            inner: presets.remove(0).preset,
        })
    }

    /// The preset as native JSON text (`docs/PRESET_FORMAT.md`).
    fn to_json(&self) -> PyResult<String> {
        native::write(&self.inner).map_err(|e| VoltfError::new_err(e.to_string()))
    }

    /// The preset from a dict with the native preset's keys (`docs/PRESET_FORMAT.md`;
    /// `format` and `version` may be left out).
    #[staticmethod]
    fn from_dict(data: &Bound<'_, PyAny>) -> PyResult<Self> {
        let py = data.py();
        let dict = data.cast::<pyo3::types::PyDict>()?.copy()?;
        if !dict.contains("format")? {
            dict.set_item("format", "voltf-preset")?;
        }
        if !dict.contains("version")? {
            dict.set_item("version", 1)?;
        }
        let text: String = py
            .import("json")?
            .call_method1("dumps", (dict,))?
            .extract()?;
        Self::from_json(&text)
    }

    /// The preset as a dict with the native preset's keys.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json()?,))
    }

    /// The preset's text in `format` and what that format could not hold.
    fn encode(&self, format: &str) -> PyResult<(String, Vec<String>)> {
        let Some(format) = format_of(Some(format))? else {
            return Err(VoltfError::new_err("no format"));
        };
        let exported = format
            .encode(&self.inner)
            .map_err(|e| VoltfError::new_err(e.to_string()))?;
        Ok((exported.text, exported.dropped))
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The value range the tables span, or None (the volume's range).
    #[getter]
    fn value_range(&self) -> Option<(f64, f64)> {
        self.inner.value_range.map(|[lo, hi]| (lo, hi))
    }

    fn __repr__(&self) -> String {
        format!(
            "Preset({:?}, {} colour, {} opacity nodes, {} Gaussians, {} 2D widgets, {} iso)",
            self.inner.name,
            self.inner.tf1d.colors.len(),
            self.inner.tf1d.opacity.len(),
            self.inner.tf1d.gaussians.len(),
            self.inner.tf2d.widgets.len(),
            self.inner.iso.len()
        )
    }
}
