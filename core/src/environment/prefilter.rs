//! Pre-filtered environment maps (Engel & Ertl, EG 2002 STAR, §5.3): the diffuse map, looked
//! up with the normal, holds the cosine-weighted mean of the radiance over the hemisphere
//! around each direction (irradiance / π, so a white Lambertian surface reflects exactly this
//! radiance); the specular maps, looked up with the reflection vector, hold the radiance
//! weighted by Phong lobes cos^s of a few exponents s, each normalized to a mean.
//!
//! Written by hand, as a brute-force sum over the texels of a resampled map: no crate of the
//! field pre-filters equirectangular maps on the CPU, and the brute-force sum is exact for any
//! environment (spherical harmonics ring around a sun). It takes a few tens of milliseconds.

use rayon::prelude::*;

use crate::environment::importance::Importance;
use crate::environment::map::{
    EnvironmentMap, texel_direction, texel_solid_angle, uv_of_direction,
};

/// The size of every layer, texels.
pub const SIZE: [usize; 2] = [128, 64];

/// The Phong exponents of the specular layers 1, 2, …; layer 0 is the diffuse map.
pub const PHONG_EXPONENTS: [f64; 5] = [2.0, 8.0, 32.0, 128.0, 512.0];

/// Below this weight (relative to the lobe's peak) a texel is left out of a Phong lobe's sum.
const LOBE_CUTOFF: f64 = 1e-4;

/// A lobe around the look-up direction.
#[derive(Clone, Copy, Debug)]
enum Lobe {
    /// max(0, cos): the diffuse map.
    Cosine,
    /// max(0, cos)^s.
    Phong(f64),
}

/// One layer: its lobe, the resolution it is summed at and the resolution of the map it sums
/// (wide lobes need few texels; they are resampled to [`SIZE`] afterwards).
struct Level {
    lobe: Lobe,
    out: [usize; 2],
    source: [usize; 2],
}

const LEVELS: [Level; 6] = [
    Level {
        lobe: Lobe::Cosine,
        out: [32, 16],
        source: [64, 32],
    },
    Level {
        lobe: Lobe::Phong(PHONG_EXPONENTS[0]),
        out: [32, 16],
        source: [64, 32],
    },
    Level {
        lobe: Lobe::Phong(PHONG_EXPONENTS[1]),
        out: [32, 16],
        source: [64, 32],
    },
    Level {
        lobe: Lobe::Phong(PHONG_EXPONENTS[2]),
        out: [64, 32],
        source: [128, 64],
    },
    Level {
        lobe: Lobe::Phong(PHONG_EXPONENTS[3]),
        out: [128, 64],
        source: [128, 64],
    },
    Level {
        lobe: Lobe::Phong(PHONG_EXPONENTS[4]),
        out: [128, 64],
        source: [256, 128],
    },
];

/// An environment pre-filtered into a diffuse layer (0) and specular layers (1 + k for
/// [`PHONG_EXPONENTS`]\[k\]), each [`SIZE`], linear RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct Prefiltered {
    layers: Vec<Vec<[f32; 3]>>,
    importance: Importance,
}

impl Prefiltered {
    /// Pre-filters `map`.
    pub fn new(map: &EnvironmentMap) -> Self {
        let fine = resample(map, [256, 128]);
        let medium = resample(&fine, [128, 64]);
        let coarse = resample(&medium, [64, 32]);
        let layers = LEVELS
            .par_iter()
            .map(|level| {
                let source = match level.source {
                    [256, 128] => &fine,
                    [128, 64] => &medium,
                    _ => &coarse,
                };
                let summed = convolve(source, level.out, level.lobe);
                if level.out == SIZE {
                    summed.texels().to_vec()
                } else {
                    bilinear_resize(&summed, SIZE)
                }
            })
            .collect::<Vec<_>>();
        let importance = Importance::new(layers.last().expect("six levels"), SIZE);
        Self { layers, importance }
    }

    /// The importance distribution of the sharpest layer (the one the path tracer's escaped
    /// paths read), for drawing directions towards its light.
    pub fn importance(&self) -> &Importance {
        &self.importance
    }

    /// How many layers: the diffuse one and one per Phong exponent.
    pub fn layer_count(&self) -> usize {
        self.layers.len()
    }

    /// Layer `k`'s texels, row by row from the top ([`SIZE`]).
    pub fn layer(&self, k: usize) -> &[[f32; 3]] {
        &self.layers[k]
    }

    /// The specular layer for a Blinn–Phong exponent, as a fractional layer index in
    /// [1, [`PHONG_EXPONENTS`].len()] (interpolate between the two layers around it): the
    /// half-vector's angle is half the reflection vector's, so a Blinn–Phong exponent `n` has
    /// about the width of a Phong lobe of exponent n / 4.
    pub fn specular_layer(shininess: f64) -> f64 {
        let phong = (shininess / 4.0).max(f64::MIN_POSITIVE);
        let last = (PHONG_EXPONENTS.len() - 1) as f64;
        let t = ((phong / PHONG_EXPONENTS[0]).ln() / 4f64.ln()).clamp(0.0, last);
        if t.is_finite() { 1.0 + t } else { 1.0 }
    }

    /// Layer `k` at direction `d`, bilinearly (u wraps, v clamps), as the GPU samples it.
    pub fn sample(&self, k: usize, d: [f64; 3]) -> [f32; 3] {
        sample_bilinear(&self.layers[k], SIZE, uv_of_direction(d))
    }
}

/// `texels` of a `size` map at (u, v), bilinearly: u wraps, v clamps to the edge rows.
fn sample_bilinear(texels: &[[f32; 3]], size: [usize; 2], [u, v]: [f64; 2]) -> [f32; 3] {
    let [w, h] = size;
    let x = u * w as f64 - 0.5;
    let y = (v * h as f64 - 0.5).clamp(0.0, (h - 1) as f64);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let wrap = |x: f64| (x as i64).rem_euclid(w as i64) as usize;
    let (xa, xb) = (wrap(x0), wrap(x0 + 1.0));
    let ya = y0 as usize;
    let yb = (ya + 1).min(h - 1);
    let at = |x: usize, y: usize| texels[y * w + x];
    let mut out = [0.0f32; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let top = f64::from(at(xa, ya)[c]) * (1.0 - fx) + f64::from(at(xb, ya)[c]) * fx;
        let bottom = f64::from(at(xa, yb)[c]) * (1.0 - fx) + f64::from(at(xb, yb)[c]) * fx;
        *o = (top * (1.0 - fy) + bottom * fy) as f32;
    }
    out
}

/// `map` resampled to `size` by area: each new texel is the solid-angle-weighted mean of the
/// old texels it overlaps (their share of it), so the mean radiance of every region is kept.
fn resample(map: &EnvironmentMap, size: [usize; 2]) -> EnvironmentMap {
    let (sw, sh) = (map.width(), map.height());
    let [w, h] = size;
    let sx = sw as f64 / w as f64;
    let sy = sh as f64 / h as f64;
    let row_angle: Vec<f64> = (0..sh).map(|y| texel_solid_angle(y, sw, sh)).collect();
    let texels = (0..h)
        .into_par_iter()
        .flat_map_iter(|oy| {
            let (y0, y1) = (oy as f64 * sy, (oy + 1) as f64 * sy);
            let row_angle = &row_angle;
            (0..w).map(move |ox| {
                let (x0, x1) = (ox as f64 * sx, (ox + 1) as f64 * sx);
                let mut sum = [0.0f64; 3];
                let mut weight = 0.0;
                let rows = (y0.floor() as usize)..(y1.ceil() as usize).min(sh);
                for (y, angle) in rows.clone().zip(&row_angle[rows]) {
                    let wy = (y1.min(y as f64 + 1.0) - y0.max(y as f64)) * angle;
                    for x in (x0.floor() as usize)..(x1.ceil() as usize).min(sw) {
                        let wxy = (x1.min(x as f64 + 1.0) - x0.max(x as f64)) * wy;
                        let t = map.texel(x, y);
                        for c in 0..3 {
                            sum[c] += wxy * f64::from(t[c]);
                        }
                        weight += wxy;
                    }
                }
                sum.map(|s| {
                    if weight > 0.0 {
                        (s / weight) as f32
                    } else {
                        0.0
                    }
                })
            })
        })
        .collect();
    EnvironmentMap::from_texels(w, h, texels)
}

/// `map` convolved with `lobe` at the centres of a `size` grid: Σ lobe(n·ω) L(ω) dω / Σ
/// lobe(n·ω) dω over the texels ω of `map` (rows outside the lobe's reach skipped).
fn convolve(map: &EnvironmentMap, size: [usize; 2], lobe: Lobe) -> EnvironmentMap {
    let (sw, sh) = (map.width(), map.height());
    let directions: Vec<[f64; 3]> = (0..sh)
        .flat_map(|y| (0..sw).map(move |x| texel_direction(x, y, sw, sh)))
        .collect();
    let row_angle: Vec<f64> = (0..sh).map(|y| texel_solid_angle(y, sw, sh)).collect();
    let cut = match lobe {
        Lobe::Cosine => 0.0,
        Lobe::Phong(s) => LOBE_CUTOFF.powf(1.0 / s),
    };
    // Rows whose polar angle is within the lobe's reach of the look-up's (a texel's half
    // height more, for the rows' extent).
    let reach = cut.acos() + std::f64::consts::PI / sh as f64;
    let [w, h] = size;
    let texels = (0..h)
        .into_par_iter()
        .flat_map_iter(|oy| {
            let theta = std::f64::consts::PI * (oy as f64 + 0.5) / h as f64;
            let first = (((theta - reach) / std::f64::consts::PI * sh as f64)
                .floor()
                .max(0.0)) as usize;
            let end =
                ((((theta + reach) / std::f64::consts::PI) * sh as f64).ceil() as usize).min(sh);
            let (directions, row_angle) = (&directions, &row_angle);
            (0..w).map(move |ox| {
                let n = texel_direction(ox, oy, w, h);
                let mut sum = [0.0f64; 3];
                let mut weight = 0.0;
                for y in first..end {
                    for x in 0..sw {
                        let d = directions[y * sw + x];
                        let cos = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
                        if cos <= cut {
                            continue;
                        }
                        let lobe_weight = match lobe {
                            Lobe::Cosine => cos,
                            Lobe::Phong(s) => cos.powf(s),
                        } * row_angle[y];
                        let t = map.texel(x, y);
                        for c in 0..3 {
                            sum[c] += lobe_weight * f64::from(t[c]);
                        }
                        weight += lobe_weight;
                    }
                }
                sum.map(|s| {
                    if weight > 0.0 {
                        (s / weight) as f32
                    } else {
                        0.0
                    }
                })
            })
        })
        .collect();
    EnvironmentMap::from_texels(w, h, texels)
}

/// `map` bilinearly resampled to `size` (u wraps, v clamps): for smooth (wide-lobe) layers.
fn bilinear_resize(map: &EnvironmentMap, size: [usize; 2]) -> Vec<[f32; 3]> {
    let [w, h] = size;
    let source = [map.width(), map.height()];
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let uv = [(x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64];
            sample_bilinear(map.texels(), source, uv)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blue above the horizon, red below.
    fn blue_over_red(width: usize, height: usize) -> EnvironmentMap {
        EnvironmentMap::from_fn(width, height, |d| {
            if d[1] > 0.0 {
                [0.0, 0.0, 1.0]
            } else {
                [1.0, 0.0, 0.0]
            }
        })
    }

    #[test]
    fn a_uniform_environment_stays_uniform_in_every_layer() {
        let map = EnvironmentMap::from_fn(40, 20, |_| [0.25, 0.5, 1.0]);
        let p = Prefiltered::new(&map);
        assert_eq!(p.layer_count(), 1 + PHONG_EXPONENTS.len());
        for k in 0..p.layer_count() {
            for t in p.layer(k) {
                for (c, want) in t.iter().zip([0.25, 0.5, 1.0]) {
                    assert!((c - want).abs() < 1e-5, "layer {k}: {t:?}");
                }
            }
        }
    }

    #[test]
    fn the_diffuse_layer_of_two_hemispheres_is_the_lambertian_integral() {
        // A uniform hemisphere of radiance L gives a surface of normal n the irradiance
        // π L (1 + n·up) / 2 (the cosine integral over the part of n's hemisphere it covers).
        let p = Prefiltered::new(&blue_over_red(512, 256));
        for k in 0..=20 {
            let polar = std::f64::consts::PI * k as f64 / 20.0;
            let n = [polar.sin() * 0.6, polar.cos(), polar.sin() * 0.8];
            let [r, _, b] = p.sample(0, n);
            let want = f64::midpoint(1.0, n[1]);
            assert!(
                (f64::from(b) - want).abs() < 0.01 && (f64::from(r) - (1.0 - want)).abs() < 0.01,
                "n·up {:.3}: blue {b}, red {r}, want {want:.4}",
                n[1]
            );
        }
    }

    #[test]
    fn a_specular_lobe_sees_a_small_light_only_near_its_mirror_direction() {
        // A 5° cap of radiance 1 straight up: the sharpest lobe's value up there is near the
        // cap's share of the lobe, the widest lobe's much smaller; 60° away both see nothing
        // of the sharpest.
        let map = EnvironmentMap::from_fn(1024, 512, |d| {
            if d[1] > 5f64.to_radians().cos() {
                [1.0; 3]
            } else {
                [0.0; 3]
            }
        });
        let p = Prefiltered::new(&map);
        let up = [0.0, 1.0, 0.0];
        let sharp = p.sample(PHONG_EXPONENTS.len(), up)[0];
        let wide = p.sample(1, up)[0];
        // Phong 512: share of the lobe within 5° = 1 − cos(5°)^(s+1) ≈ 0.86.
        assert!((0.75..0.95).contains(&sharp), "{sharp}");
        assert!(wide < 0.05, "{wide}");
        let tilted = [60f64.to_radians().sin(), 60f64.to_radians().cos(), 0.0];
        assert!(p.sample(PHONG_EXPONENTS.len(), tilted)[0] < 1e-4);
    }

    #[test]
    fn specular_layers_follow_the_shininess() {
        assert!((Prefiltered::specular_layer(8.0) - 1.0).abs() < 1e-12);
        assert!((Prefiltered::specular_layer(32.0) - 2.0).abs() < 1e-12);
        assert!((Prefiltered::specular_layer(128.0) - 3.0).abs() < 1e-12);
        assert!((Prefiltered::specular_layer(1e6) - 5.0).abs() < 1e-12);
        assert!((Prefiltered::specular_layer(0.0) - 1.0).abs() < 1e-12);
        assert!((Prefiltered::specular_layer(f64::NAN) - 1.0).abs() < 1e-12);
    }
}
