//! Render settings a preset carries: technique, step, shading, pre-integration.

use serde::{Deserialize, Serialize};

/// The classification technique (Engel & Ertl, EG 2002 STAR, §2.2, §4 and §8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Technique {
    /// Pre-classification: classify voxels to RGBA, then filter.
    Pre,
    /// Post-classification: filter the scalar, then look up the 1D TF.
    Post,
    /// Pre-integrated classification: look up (previous sample, this sample) in the table.
    #[default]
    Preintegrated,
    /// The 2D TF over (value, gradient magnitude).
    Tf2d,
    /// Iso-surfaces only, through the pre-integrated table.
    Iso,
}

impl Technique {
    /// Every technique, in the order the UI lists them.
    pub const ALL: [Self; 5] = [
        Self::Pre,
        Self::Post,
        Self::Preintegrated,
        Self::Tf2d,
        Self::Iso,
    ];

    /// The name in presets and on the command line: `pre`, `post`, `preintegrated`, `tf2d`,
    /// `iso`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pre => "pre",
            Self::Post => "post",
            Self::Preintegrated => "preintegrated",
            Self::Tf2d => "tf2d",
            Self::Iso => "iso",
        }
    }

    /// The technique called `name` (see [`Technique::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// Where the light comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Light {
    /// At the camera, pointing along the view direction.
    #[default]
    Headlight,
    /// Fixed in world space: the direction the light travels, world coordinates.
    Fixed {
        /// Direction of the light rays (need not be normalized).
        direction: [f64; 3],
    },
}

/// Blinn–Phong shading from the normalized gradient.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Shading {
    /// Shading on or off.
    pub enabled: bool,
    /// Ambient coefficient.
    pub ambient: f64,
    /// Diffuse coefficient.
    pub diffuse: f64,
    /// Specular coefficient.
    pub specular: f64,
    /// Specular exponent.
    pub shininess: f64,
    /// The light.
    pub light: Light,
}

impl Default for Shading {
    fn default() -> Self {
        Self {
            enabled: false,
            ambient: 0.2,
            diffuse: 0.7,
            specular: 0.3,
            shininess: 32.0,
            light: Light::Headlight,
        }
    }
}

/// Exact or fast pre-integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PreintegrationMode {
    /// The integrals with self-attenuation inside the segment.
    #[default]
    Exact,
    /// Engel–Kraus–Ertl's approximation without attenuation inside the segment.
    Fast,
}

/// How the pre-integrated table is computed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PreintegrationSettings {
    /// Exact or fast.
    pub mode: PreintegrationMode,
    /// Table size N (N × N entries).
    pub size: usize,
}

impl Default for PreintegrationSettings {
    fn default() -> Self {
        Self {
            mode: PreintegrationMode::Exact,
            size: 256,
        }
    }
}

impl PreintegrationSettings {
    /// The fewest entries of the renderer's 1D LUT (post- and pre-classification, read
    /// linearly by the GPU): 1024 texels keep a node's kink within a thousandth of the range
    /// of where the TF puts it, at 4 KiB per colour channel. The pre-integrated table does
    /// not use the LUT: it integrates the TF itself (`preint::preintegrate_tf`).
    pub const MIN_LUT_SIZE: usize = 1024;

    /// The entries of the renderer's 1D LUT: the table size, at least [`Self::MIN_LUT_SIZE`].
    pub fn lut_size(&self) -> usize {
        self.size.max(Self::MIN_LUT_SIZE)
    }
}

/// How a preset wants to be rendered.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderSettings {
    /// Classification technique.
    pub technique: Technique,
    /// Sampling step along the ray, in voxels (multiples of the smallest voxel spacing), so that
    /// a preset means the same on volumes of any spacing.
    pub step: f64,
    /// Shading.
    pub shading: Shading,
    /// Pre-integration settings.
    pub preintegration: PreintegrationSettings,
    /// Jitter the ray start (trades banding for noise).
    pub jitter: bool,
    /// Background colour, linear RGB in [0, 1].
    pub background: [f64; 3],
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            technique: Technique::Preintegrated,
            step: 0.5,
            shading: Shading::default(),
            preintegration: PreintegrationSettings::default(),
            jitter: false,
            background: [0.0; 3],
        }
    }
}
