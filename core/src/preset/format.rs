//! Preset file formats: names, detection by extension and content, reading and writing files.

use std::path::Path;

use super::error::{PresetError, PresetProblem};

/// A preset file format, named as the CLI names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PresetFormat {
    /// voltf's own JSON (`native`).
    Native,
    /// ParaView colour-map/opacity JSON (`paraview`).
    Paraview,
    /// 3D Slicer `presets.xml` (`slicer-xml`).
    SlicerXml,
    /// 3D Slicer `.vp.json` volume property (`slicer-vp-json`).
    SlicerVpJson,
    /// Voreen `.tfi` (`voreen`).
    Voreen,
    /// Inviwo `.itf` (`inviwo`).
    Inviwo,
    /// Tuvok / ImageVis3D `.1dt` (`tuvok-1dt`).
    Tuvok1dt,
}

impl PresetFormat {
    /// Every format, in the order the CLI lists them.
    pub const ALL: [Self; 7] = [
        Self::Native,
        Self::Paraview,
        Self::SlicerXml,
        Self::SlicerVpJson,
        Self::Voreen,
        Self::Inviwo,
        Self::Tuvok1dt,
    ];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Native => "native",
            Self::Paraview => "paraview",
            Self::SlicerXml => "slicer-xml",
            Self::SlicerVpJson => "slicer-vp-json",
            Self::Voreen => "voreen",
            Self::Inviwo => "inviwo",
            Self::Tuvok1dt => "tuvok-1dt",
        }
    }

    /// The format with CLI name `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// The largest preset file voltf reads; real presets are kilobytes, so anything near this is not
/// a preset and is refused before it is read into memory.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

impl PresetFormat {
    /// The format a file's extension names, if it names one unambiguously. `.json` is not
    /// unambiguous (native, ParaView or Slicer); see [`detect`].
    pub fn from_extension(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        if name.ends_with(".vp.json") {
            return Some(Self::SlicerVpJson);
        }
        let ext = name.rsplit_once('.')?.1;
        match ext {
            "xml" => Some(Self::SlicerXml),
            "tfi" => Some(Self::Voreen),
            "itf" => Some(Self::Inviwo),
            "1dt" => Some(Self::Tuvok1dt),
            _ => None,
        }
    }
}

impl std::fmt::Display for PresetFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The format of `text` read from `path`: by extension, and for `.json` by content (an object
/// with `"format"` is native, one with `"volumeProperties"` is Slicer's, an array or an object
/// with `"RGBPoints"` is ParaView's).
pub fn detect(path: &Path, text: &str) -> Result<PresetFormat, PresetProblem> {
    if let Some(format) = PresetFormat::from_extension(path) {
        return Ok(format);
    }
    let json_ext = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let first = text.trim_start().chars().next();
    if json_ext || matches!(first, Some('{' | '[')) {
        return detect_json(text);
    }
    Err(PresetProblem::Format(
        "cannot tell the preset format from the name or the content; name it with --from \
         (native, paraview, slicer-xml, slicer-vp-json, voreen, inviwo, tuvok-1dt)"
            .to_owned(),
    ))
}

fn detect_json(text: &str) -> Result<PresetFormat, PresetProblem> {
    let value: serde_json::Value = serde_json::from_str(text)?;
    match &value {
        serde_json::Value::Array(_) => Ok(PresetFormat::Paraview),
        serde_json::Value::Object(map) => {
            if map.contains_key("format") {
                Ok(PresetFormat::Native)
            } else if map.contains_key("volumeProperties") {
                Ok(PresetFormat::SlicerVpJson)
            } else if map.contains_key("RGBPoints") || map.contains_key("Points") {
                Ok(PresetFormat::Paraview)
            } else {
                Err(PresetProblem::key(
                    "format",
                    "missing; a voltf preset starts with \"format\": \"voltf-preset\" (and this \
                     is not a ParaView or Slicer preset either)",
                ))
            }
        }
        _ => Err(PresetProblem::Invalid(
            "a JSON preset is an object or an array".to_owned(),
        )),
    }
}

/// Reads a preset file's text, refusing files larger than [`MAX_FILE_BYTES`].
pub fn read_text(path: &Path) -> Result<String, PresetError> {
    let err = |p| PresetError::new(path, p);
    let file = std::fs::File::open(path).map_err(|e| err(e.into()))?;
    let len = file.metadata().map_err(|e| err(e.into()))?.len();
    if len > MAX_FILE_BYTES {
        return Err(err(PresetProblem::Invalid(format!(
            "{len} bytes is too big for a preset (limit {MAX_FILE_BYTES} bytes)"
        ))));
    }
    let mut text = String::with_capacity(len as usize);
    std::io::Read::read_to_string(
        &mut std::io::Read::take(file, MAX_FILE_BYTES + 1),
        &mut text,
    )
    .map_err(|e| err(e.into()))?;
    Ok(text)
}
