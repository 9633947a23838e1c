//! Preset file formats: names, detection by extension and content, reading and writing files.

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
