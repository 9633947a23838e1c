//! `voltf.render`: one frame of `voltf render` from the headless renderer, as a numpy array.

use numpy::{PyArray3, PyArrayMethods as _};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{check, to_py};
use crate::preset::PyPreset;
use crate::volume::PyVolume;

/// Renders `volume` with `preset` as `voltf render VOLUME --preset P --size WxH …` does and
/// returns the frame: uint8 of shape (h, w, 4), rows from the top. `volume` may also be a list
/// of channels (`voltf.load_channels`), drawn as the preset's `channels` say; `labels="PATH"`
/// draws a label map with it. Every other flag of `voltf
/// render` is a keyword with `-` spelt `_` (`view="A"`, `azimuth=30`, `technique="tf2d"`,
/// `shadows=True`, `adapter="cpu"`, `clip=(…)`, …); True/False become on/off, tuples and lists
/// comma-separated values. Without a GPU it renders on lavapipe where Mesa is installed.
#[pyfunction]
#[pyo3(signature = (volume, preset, *, size = (512, 512), **options))]
pub fn render<'py>(
    py: Python<'py>,
    volume: &Bound<'py, PyAny>,
    preset: &PyPreset,
    size: (u32, u32),
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    // One volume, or a list of channels.
    let (one, channels): (
        Option<std::sync::Arc<voltf_core::Volume>>,
        Vec<voltf_core::Volume>,
    ) = if let Ok(v) = volume.extract::<PyRef<'py, PyVolume>>() {
        (Some(std::sync::Arc::clone(&v.inner)), Vec::new())
    } else {
        let list: Vec<PyRef<'py, PyVolume>> = volume.extract()?;
        (None, list.iter().map(|v| (*v.inner).clone()).collect())
    };
    let name = one
        .as_ref()
        .map(|v| v.name().to_owned())
        .or_else(|| channels.first().map(|v| v.name().to_owned()))
        .unwrap_or_default();
    let mut words: Vec<String> = vec![
        name,
        "--preset".into(),
        "(in memory)".into(),
        "--out".into(),
        "(in memory).png".into(),
        "--size".into(),
        format!("{}x{}", size.0, size.1),
    ];
    if let Some(options) = options {
        for (key, value) in options.iter() {
            let key: String = key.extract()?;
            words.push(format!("--{}", key.replace('_', "-")));
            words.push(flag_value(&value)?);
        }
    }
    let args = check(voltf::cli::render::render_args(&words))?;
    let preset = preset.inner.clone();
    let ([w, h], rgba) = py
        .detach(move || match one {
            Some(volume) => voltf::cli::render::render_image(&args, volume, preset),
            None => voltf::cli::render::render_channels_image(&args, channels, preset),
        })
        .map_err(|e| to_py(&e))?;
    check(numpy::PyArray1::from_vec(py, rgba).reshape([h as usize, w as usize, 4]))
}

/// A keyword's value as `voltf render` spells it on its command line.
fn flag_value(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(on) = value.extract::<bool>() {
        return Ok(if on { "on" } else { "off" }.to_owned());
    }
    if let Ok(text) = value.extract::<String>() {
        return Ok(text);
    }
    if let Ok(items) = value.extract::<Vec<f64>>() {
        let items: Vec<String> = items.iter().map(f64::to_string).collect();
        return Ok(items.join(","));
    }
    Ok(value.str()?.to_string())
}
