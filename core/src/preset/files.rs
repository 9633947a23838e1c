//! Reading and writing preset files in any format: dispatch, selection by name, atomic saves.

use std::path::Path;

use super::format::{detect, read_text};
use super::{
    Exported, Imported, Preset, PresetError, PresetFormat, PresetProblem, inviwo, native, paraview,
    slicer_vp_json, slicer_xml, tuvok, voreen,
};

impl PresetFormat {
    /// Parses `text` as this format.
    pub fn parse(self, text: &str) -> Result<Vec<Imported>, PresetProblem> {
        match self {
            Self::Native => native::read(text),
            Self::Paraview => paraview::read(text),
            Self::SlicerXml => slicer_xml::read(text),
            Self::SlicerVpJson => slicer_vp_json::read(text),
            Self::Voreen => voreen::read(text),
            Self::Inviwo => inviwo::read(text),
            Self::Tuvok1dt => tuvok::read(text),
        }
    }

    /// Encodes `preset` in this format, saying what the format cannot hold.
    pub fn encode(self, preset: &Preset) -> Result<Exported, PresetProblem> {
        match self {
            Self::Native => Ok(Exported {
                text: native::write(preset)?,
                dropped: Vec::new(),
            }),
            Self::Paraview => paraview::write(preset),
            Self::SlicerXml => slicer_xml::write(preset),
            Self::SlicerVpJson => slicer_vp_json::write(preset),
            Self::Voreen => voreen::write(preset),
            Self::Inviwo => inviwo::write(preset),
            Self::Tuvok1dt => tuvok::write(preset),
        }
    }
}

/// Reads every preset in `path`, in file order; `format` `None` detects it.
pub fn read_file(path: &Path, format: Option<PresetFormat>) -> Result<Vec<Imported>, PresetError> {
    let text = read_text(path)?;
    let err = |p| PresetError::new(path, p);
    let format = match format {
        Some(f) => f,
        None => detect(path, &text).map_err(err)?,
    };
    let mut presets = format.parse(&text).map_err(err)?;
    if presets.is_empty() {
        return Err(err(PresetProblem::Empty));
    }
    // Voreen, Inviwo and Tuvok files carry no name: the file's stem is the one users know.
    let stem = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .map(|n| {
            let n = n.strip_suffix(".vp.json").unwrap_or(&n).to_owned();
            match n.rsplit_once('.') {
                Some((stem, _)) if !stem.is_empty() => stem.to_owned(),
                _ => n,
            }
        })
        .unwrap_or_default();
    for imported in &mut presets {
        if imported.preset.name.is_empty() {
            imported.preset.name.clone_from(&stem);
        }
    }
    Ok(presets)
}

/// Picks the preset called `name` (exact match, then case-insensitive), or the first one when
/// `name` is `None`.
pub fn select(presets: Vec<Imported>, name: Option<&str>) -> Result<Imported, PresetProblem> {
    let Some(name) = name else {
        return presets.into_iter().next().ok_or(PresetProblem::Empty);
    };
    let index = presets
        .iter()
        .position(|p| p.preset.name == name)
        .or_else(|| {
            presets
                .iter()
                .position(|p| p.preset.name.eq_ignore_ascii_case(name))
        });
    match index {
        Some(i) => Ok(presets.into_iter().nth(i).ok_or(PresetProblem::Empty)?),
        None => Err(PresetProblem::NotFound {
            name: name.to_owned(),
            available: presets.into_iter().map(|p| p.preset.name).collect(),
        }),
    }
}

/// Reads the preset `name` (or the first) from `path`.
pub fn load(
    path: &Path,
    format: Option<PresetFormat>,
    name: Option<&str>,
) -> Result<Imported, PresetError> {
    let presets = read_file(path, format)?;
    select(presets, name).map_err(|p| PresetError::new(path, p))
}

/// The format to write `path` in: `format` if given, else by extension (`.xml` → slicer-xml,
/// `.vp.json`, `.tfi`, `.itf`, `.1dt`), anything else → native. Every format voltf reads it also
/// writes.
pub fn format_for_writing(path: &Path, format: Option<PresetFormat>) -> PresetFormat {
    format
        .or_else(|| PresetFormat::from_extension(path))
        .unwrap_or(PresetFormat::Native)
}

/// Writes `preset` to `path` atomically (temp file in the same folder, fsync, rename), so a crash
/// mid-save never leaves a half-written preset. Returns what the format could not hold.
pub fn write_file(
    path: &Path,
    preset: &Preset,
    format: PresetFormat,
) -> Result<Vec<String>, PresetError> {
    let exported = format
        .encode(preset)
        .map_err(|p| PresetError::new(path, p))?;
    crate::atomic_write::write_bytes(path, exported.text.as_bytes())
        .map_err(|e| PresetError::new(path, PresetProblem::Io(e.source)))?;
    Ok(exported.dropped)
}
