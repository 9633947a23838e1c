//! An equirectangular environment map: linear RGB radiance per direction.

use std::f64::consts::PI;

use crate::environment::error::EnvironmentError;

/// The radiance arriving from every direction, as an equirectangular image (see
/// [`crate::environment`] for the axes): `width × height` linear RGB texels, row 0 at the top
/// (straight up).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    width: usize,
    height: usize,
    texels: Vec<[f32; 3]>,
}

impl EnvironmentMap {
    /// A map of `width × height` texels (row by row, top row first); every component finite
    /// and not negative.
    pub fn new(
        width: usize,
        height: usize,
        texels: Vec<[f32; 3]>,
    ) -> Result<Self, EnvironmentError> {
        if width == 0 || height == 0 {
            return Err(EnvironmentError::Invalid(format!(
                "{width} × {height} texels: needs at least one"
            )));
        }
        if texels.len() != width * height {
            return Err(EnvironmentError::Invalid(format!(
                "{} texels for {width} × {height}",
                texels.len()
            )));
        }
        if let Some(k) = texels
            .iter()
            .position(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0))
        {
            return Err(EnvironmentError::Invalid(format!(
                "texel ({}, {}) is {:?}: radiance must be finite and not negative",
                k % width,
                k / width,
                texels[k]
            )));
        }
        Ok(Self {
            width,
            height,
            texels,
        })
    }

    /// The map of `radiance(direction)` sampled at every texel's centre.
    pub fn from_fn(width: usize, height: usize, radiance: impl Fn([f64; 3]) -> [f32; 3]) -> Self {
        let mut texels = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                texels.push(radiance(texel_direction(x, y, width, height)));
            }
        }
        Self {
            width,
            height,
            texels,
        }
    }

    /// A map of texels known to be valid (made here from valid maps).
    pub(crate) fn from_texels(width: usize, height: usize, texels: Vec<[f32; 3]>) -> Self {
        debug_assert_eq!(texels.len(), width * height);
        Self {
            width,
            height,
            texels,
        }
    }

    /// Texels per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The texels, row by row from the top.
    pub fn texels(&self) -> &[[f32; 3]] {
        &self.texels
    }

    /// The texel in column `x`, row `y`.
    pub fn texel(&self, x: usize, y: usize) -> [f32; 3] {
        self.texels[y * self.width + x]
    }
}

/// The unit direction at map coordinates (u, v) ∈ [0, 1]².
pub fn direction_of_uv(u: f64, v: f64) -> [f64; 3] {
    let phi = (u - 0.5) * 2.0 * PI;
    let theta = v * PI;
    let s = theta.sin();
    [s * phi.sin(), theta.cos(), -s * phi.cos()]
}

/// The map coordinates (u, v) of direction `d` (any non-zero length).
pub fn uv_of_direction(d: [f64; 3]) -> [f64; 2] {
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let phi = d[0].atan2(-d[2]);
    let theta = (d[1] / len).clamp(-1.0, 1.0).acos();
    [0.5 + phi / (2.0 * PI), theta / PI]
}

/// The direction of the centre of texel (x, y) of a `width × height` map.
pub fn texel_direction(x: usize, y: usize, width: usize, height: usize) -> [f64; 3] {
    direction_of_uv(
        (x as f64 + 0.5) / width as f64,
        (y as f64 + 0.5) / height as f64,
    )
}

/// The solid angle of a texel in row `y` of a map `width × height`, steradians (exact for the
/// equirectangular cell: Δφ · (cos θ₀ − cos θ₁)).
pub fn texel_solid_angle(y: usize, width: usize, height: usize) -> f64 {
    let t0 = PI * y as f64 / height as f64;
    let t1 = PI * (y + 1) as f64 / height as f64;
    2.0 * PI / width as f64 * (t0.cos() - t1.cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_coordinates_round_trip() {
        for (u, v) in [(0.5, 0.5), (0.75, 0.5), (0.1, 0.3), (0.9, 0.8)] {
            let [u2, v2] = uv_of_direction(direction_of_uv(u, v));
            assert!((u - u2).abs() < 1e-12 && (v - v2).abs() < 1e-12, "{u} {v}");
        }
        let front = direction_of_uv(0.5, 0.5);
        assert!((front[2] + 1.0).abs() < 1e-12, "u = ½ faces −z: {front:?}");
        let right = direction_of_uv(0.75, 0.5);
        assert!((right[0] - 1.0).abs() < 1e-12, "u = ¾ faces +x: {right:?}");
        assert!((direction_of_uv(0.3, 0.0)[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn texels_cover_the_sphere() {
        let (w, h) = (16, 8);
        let total: f64 = (0..h).map(|y| w as f64 * texel_solid_angle(y, w, h)).sum();
        assert!((total - 4.0 * PI).abs() < 1e-12, "{total}");
    }

    #[test]
    fn bad_texels_are_refused() {
        assert!(EnvironmentMap::new(2, 1, vec![[0.0; 3]]).is_err());
        assert!(EnvironmentMap::new(1, 1, vec![[f32::NAN, 0.0, 0.0]]).is_err());
        assert!(EnvironmentMap::new(1, 1, vec![[-1.0, 0.0, 0.0]]).is_err());
        assert!(EnvironmentMap::new(0, 1, vec![]).is_err());
    }
}
