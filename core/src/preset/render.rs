//! Render settings a preset carries: technique, step, shading, pre-integration.

use serde::{Deserialize, Serialize};

use super::path_tracing::PathTracing;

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
    /// Maximum intensity projection: the largest value along the ray, through the 1D TF (its
    /// opacity as a window).
    Mip,
    /// Minimum intensity projection: the smallest value along the ray, through the 1D TF.
    Minip,
    /// Average intensity (X-ray-like): the mean value along the ray, through the 1D TF.
    Average,
}

impl Technique {
    /// Every technique, in the order the UI lists them.
    pub const ALL: [Self; 8] = [
        Self::Pre,
        Self::Post,
        Self::Preintegrated,
        Self::Tf2d,
        Self::Iso,
        Self::Mip,
        Self::Minip,
        Self::Average,
    ];

    /// The name in presets and on the command line: `pre`, `post`, `preintegrated`, `tf2d`,
    /// `iso`, `mip`, `minip`, `average`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pre => "pre",
            Self::Post => "post",
            Self::Preintegrated => "preintegrated",
            Self::Tf2d => "tf2d",
            Self::Iso => "iso",
            Self::Mip => "mip",
            Self::Minip => "minip",
            Self::Average => "average",
        }
    }

    /// Whether this is a projection of one value per ray (MIP, MinIP, average) rather than
    /// compositing.
    pub fn is_intensity_projection(self) -> bool {
        matches!(self, Self::Mip | Self::Minip | Self::Average)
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
    /// Fixed in the scene: the direction the light travels, in the viewer's scene coordinates
    /// (y up; for a patient volume x towards its left, y superior, z anterior).
    Fixed {
        /// Direction of the light rays (need not be normalized).
        direction: [f64; 3],
    },
}

/// Blinn–Phong shading from the normalized gradient.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Volumetric shadows from the light (absent in older presets: off).
    #[serde(skip_serializing_if = "Shadows::is_default")]
    pub shadows: Shadows,
    /// Ambient occlusion (absent in older presets: off).
    #[serde(skip_serializing_if = "AmbientOcclusion::is_default")]
    pub ambient_occlusion: AmbientOcclusion,
    /// Light from an environment map instead of the light's Blinn–Phong (absent in older
    /// presets: off).
    #[serde(skip_serializing_if = "EnvironmentLight::is_default")]
    pub environment: EnvironmentLight,
}

/// Light from the whole environment (Engel & Ertl, EG 2002 STAR, §5.3): the diffuse term
/// looks the world-space normal up in the environment's pre-filtered diffuse map, the
/// specular term the reflection vector in its specular map of the preset's shininess, in
/// place of the light's Blinn–Phong terms (ambient, shadows and ambient occlusion still
/// apply: the occlusion and the light volume darken the environment's light).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvironmentLight {
    /// Environment lighting on or off.
    pub enabled: bool,
    /// `studio`, `sky`, or the path of an equirectangular Radiance `.hdr` or PNG file
    /// (relative to the working directory).
    pub map: String,
    /// Radiance scale, ≥ 0.
    pub strength: f64,
    /// Turns the environment about the scene's up axis, degrees (counter-clockwise seen from
    /// above).
    pub rotation_deg: f64,
    /// Fix the environment to the camera (its up to the screen's up, its front behind the
    /// viewer) instead of to the scene.
    pub follow_camera: bool,
}

impl Default for EnvironmentLight {
    fn default() -> Self {
        Self {
            enabled: false,
            map: "studio".to_owned(),
            strength: 1.0,
            rotation_deg: 0.0,
            follow_camera: false,
        }
    }
}

impl EnvironmentLight {
    /// Whether these are the defaults (not written, so older presets round-trip unchanged).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// Volumetric shadows: each sample's light is scaled by the light's transmittance from the
/// volume's boundary to it through the same classification (Engel & Ertl, EG 2002 STAR, §5.4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Shadows {
    /// Shadows on or off.
    pub enabled: bool,
    /// How much of the light a fully opaque occluder takes away, in [0, 1]: the light is
    /// 1 − strength · (1 − transmittance).
    pub strength: f64,
    /// Forward scattering (Kniss's translucency), in [0, 1]: the tangent of the cone the light
    /// spreads in per voxel it travels. 0 gives hard shadows.
    pub softness: f64,
}

impl Default for Shadows {
    fn default() -> Self {
        Self {
            enabled: false,
            strength: 1.0,
            softness: 0.0,
        }
    }
}

impl Shadows {
    /// Whether these are the defaults (not written, so older presets round-trip unchanged).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// Ambient occlusion: the light a sample gets from its surroundings, from the classified
/// opacity within a radius in a few directions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AmbientOcclusion {
    /// Ambient occlusion on or off.
    pub enabled: bool,
    /// How far occluders count, world units.
    pub radius: f64,
    /// How much full occlusion darkens, in [0, 1].
    pub strength: f64,
}

impl Default for AmbientOcclusion {
    fn default() -> Self {
        Self {
            enabled: false,
            radius: 6.0,
            strength: 0.8,
        }
    }
}

impl AmbientOcclusion {
    /// Whether these are the defaults (not written, so older presets round-trip unchanged).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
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
            shadows: Shadows::default(),
            ambient_occlusion: AmbientOcclusion::default(),
            environment: EnvironmentLight::default(),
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

/// How the 3D view projects: with perspective, or in parallel (measuring and comparing sizes, as
/// medical viewers offer).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Projection {
    /// A pinhole camera with a 30° vertical field of view.
    #[default]
    Perspective,
    /// Parallel rays: sizes do not shrink with depth.
    Orthographic,
}

/// How a preset wants to be rendered.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Jitter each ray's start by a per-pixel fraction of the step (trades wood-grain rings for
    /// fine noise, stable per pixel). `None` (the key absent): [`RenderSettings::jitters`]
    /// decides per technique.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jitter: Option<bool>,
    /// Background colour, linear RGB in [0, 1].
    pub background: [f64; 3],
    /// Perspective or orthographic projection.
    pub projection: Projection,
    /// Path tracing instead of ray casting (absent in older presets: off).
    #[serde(skip_serializing_if = "PathTracing::is_default")]
    pub path_tracing: PathTracing,
}

impl RenderSettings {
    /// Whether frames of `technique` jitter: as `jitter` says, else on for the techniques that
    /// classify point samples (post, pre, the 2D TF and the intensity projections), whose rings
    /// at a coarse step it turns into noise, and off for pre-integrated and iso tables, whose
    /// segments already integrate between the samples (Engel & Ertl, EG 2002 STAR, §5).
    pub fn jitters(&self, technique: Technique) -> bool {
        self.jitter.unwrap_or(!matches!(
            technique,
            Technique::Preintegrated | Technique::Iso
        ))
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            technique: Technique::Preintegrated,
            step: 0.5,
            shading: Shading::default(),
            preintegration: PreintegrationSettings::default(),
            jitter: None,
            background: [0.0; 3],
            projection: Projection::Perspective,
            path_tracing: PathTracing::default(),
        }
    }
}
