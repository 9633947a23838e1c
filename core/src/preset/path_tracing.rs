//! The path tracer's settings a preset carries: paths per pixel, bounces and the optional
//! area light.

use serde::{Deserialize, Serialize};

/// Progressive path tracing: Monte Carlo volumetric scattering through the classification
/// (the 2D TF when the technique is `tf2d`, else the 1D TF), lit by the environment
/// (`shading.environment`, the studio when it is off) and the optional area light; frames
/// add paths until `samples` per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PathTracing {
    /// Path tracing on or off.
    pub enabled: bool,
    /// Paths per pixel of the converged frame, ≥ 1.
    pub samples: u32,
    /// Scatterings before a path ends, ≥ 1.
    pub bounces: u32,
    /// A disc-shaped key light beside the environment (absent in older presets: off).
    #[serde(skip_serializing_if = "AreaLight::is_default")]
    pub light: AreaLight,
}

impl Default for PathTracing {
    fn default() -> Self {
        Self {
            enabled: false,
            samples: 256,
            bounces: 8,
            light: AreaLight::default(),
        }
    }
}

impl PathTracing {
    /// Whether these are the defaults (not written, so older presets round-trip unchanged).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// A disc of uniform radiance facing the volume's centre, placed relative to the camera (a
/// studio's key light: it stays upper left of the picture while the view orbits). It lights
/// the volume through next-event estimation; camera rays do not see it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AreaLight {
    /// The light on or off.
    pub enabled: bool,
    /// How brightly it lights a white Lambertian surface at the centre facing it: that
    /// surface looks as under a uniform white environment of this radiance. ≥ 0.
    pub intensity: f64,
    /// Linear RGB colour in [0, 1], multiplying the intensity.
    pub rgb: [f64; 3],
    /// Degrees to the right of the view direction (towards the camera) the light stands,
    /// seen from the centre; negative: to the left.
    pub azimuth_deg: f64,
    /// Degrees above the view's horizontal plane; negative: below.
    pub elevation_deg: f64,
    /// The disc's angular diameter seen from the centre, degrees in (0, 170]: larger, softer
    /// shadows.
    pub size_deg: f64,
    /// The disc's distance from the centre, in radii of the volume's bounding sphere, ≥ 1.
    pub distance: f64,
}

impl Default for AreaLight {
    fn default() -> Self {
        Self {
            enabled: false,
            intensity: 1.0,
            rgb: [1.0; 3],
            azimuth_deg: -45.0,
            elevation_deg: 45.0,
            size_deg: 20.0,
            distance: 4.0,
        }
    }
}

impl AreaLight {
    /// Whether these are the defaults (not written).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The first key (under `render.path_tracing.light`) whose value is out of range, and why.
    pub fn problem(&self) -> Option<(&'static str, String)> {
        if !(self.intensity.is_finite() && self.intensity >= 0.0) {
            return Some((
                "intensity",
                format!("{} is not a finite intensity ≥ 0", self.intensity),
            ));
        }
        if !self.rgb.iter().all(|c| (0.0..=1.0).contains(c)) {
            return Some(("rgb", format!("{:?} is outside [0, 1]", self.rgb)));
        }
        if !(self.azimuth_deg.is_finite() && self.elevation_deg.is_finite()) {
            return Some((
                "azimuth_deg",
                format!(
                    "the direction {}°, {}° is not finite",
                    self.azimuth_deg, self.elevation_deg
                ),
            ));
        }
        if !(self.size_deg > 0.0 && self.size_deg <= 170.0) {
            return Some(("size_deg", format!("{} is outside (0, 170]", self.size_deg)));
        }
        if !(self.distance.is_finite() && self.distance >= 1.0) {
            return Some((
                "distance",
                format!(
                    "{} is not a finite distance ≥ 1 bounding radius",
                    self.distance
                ),
            ));
        }
        None
    }
}
