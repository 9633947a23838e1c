//! The built-in environments: a neutral photographic studio and a clear sky, made from a few
//! analytic shapes (soft-edged caps, gradients) so that they need no file.

use crate::environment::map::EnvironmentMap;

/// A built-in environment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// Grey walls, a darker floor, a large soft key light at the viewer's upper left, a fill
    /// light at the right and a small rim light behind: neutral colours, for judging a TF.
    Studio,
    /// A blue sky brightening to the horizon, a sun high at the front right and brown ground.
    Sky,
}

/// The built-in maps' size, texels (2:1).
const SIZE: [usize; 2] = [512, 256];

impl Builtin {
    /// Every built-in, in the order the UI lists them.
    pub const ALL: [Self; 2] = [Self::Studio, Self::Sky];

    /// Its name in presets and on the command line: `studio`, `sky`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Studio => "studio",
            Self::Sky => "sky",
        }
    }

    /// The built-in called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The environment map.
    pub fn map(self) -> EnvironmentMap {
        let [w, h] = SIZE;
        match self {
            Self::Studio => EnvironmentMap::from_fn(w, h, studio),
            Self::Sky => EnvironmentMap::from_fn(w, h, sky),
        }
    }
}

/// The direction of the sky's sun (towards it), scene frame.
pub const SUN_DIRECTION: [f64; 3] = [0.42, 0.78, 0.46];

fn studio(d: [f64; 3]) -> [f32; 3] {
    // Walls lighter towards the ceiling, a darker floor.
    let wall = 0.12 + 0.23 * smoothstep(-0.4, 0.6, d[1]);
    let key = 5.0 * cap(d, [-0.55, 0.6, 0.58], 22.0, 6.0);
    let fill = 1.6 * cap(d, [0.75, 0.15, 0.64], 28.0, 10.0);
    let rim = 3.0 * cap(d, [0.2, 0.5, -0.84], 12.0, 4.0);
    let v = (wall + key + fill + rim) as f32;
    [v, v, v]
}

fn sky(d: [f64; 3]) -> [f32; 3] {
    let sun = 250.0 * cap(d, SUN_DIRECTION, 2.5, 0.5);
    if d[1] >= 0.0 {
        // Deep blue at the zenith, pale at the horizon.
        let t = d[1].sqrt();
        let zenith = [0.14, 0.31, 0.77];
        let horizon = [0.87, 1.0, 1.19];
        std::array::from_fn(|c| (horizon[c] + (zenith[c] - horizon[c]) * t + sun) as f32)
    } else {
        // Ground, darkening away from the horizon's haze.
        let t = smoothstep(0.0, 0.15, -d[1]);
        let haze = [0.45, 0.45, 0.45];
        let ground = [0.16, 0.12, 0.08];
        std::array::from_fn(|c| (haze[c] + (ground[c] - haze[c]) * t) as f32)
    }
}

/// 1 within `radius_deg` of `centre`, falling smoothly to 0 over `edge_deg` more.
fn cap(d: [f64; 3], centre: [f64; 3], radius_deg: f64, edge_deg: f64) -> f64 {
    let len = centre.iter().map(|c| c * c).sum::<f64>().sqrt();
    let cos = (d[0] * centre[0] + d[1] * centre[1] + d[2] * centre[2]) / len;
    let angle = cos.clamp(-1.0, 1.0).acos().to_degrees();
    1.0 - smoothstep(radius_deg, radius_deg + edge_deg, angle)
}

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_maps_are_valid() {
        for b in Builtin::ALL {
            assert_eq!(Builtin::from_name(b.name()), Some(b));
            let map = b.map();
            assert!(EnvironmentMap::new(map.width(), map.height(), map.texels().to_vec()).is_ok());
        }
        assert_eq!(Builtin::from_name("moon"), None);
    }

    #[test]
    fn the_sky_is_brightest_at_its_sun() {
        let map = Builtin::Sky.map();
        let (k, brightest) = map
            .texels()
            .iter()
            .enumerate()
            .max_by(|a, b| a.1[0].total_cmp(&b.1[0]))
            .expect("texels");
        assert!(brightest[0] > 50.0, "{brightest:?}");
        let d = crate::environment::map::texel_direction(
            k % map.width(),
            k / map.width(),
            map.width(),
            map.height(),
        );
        let len = SUN_DIRECTION.iter().map(|c| c * c).sum::<f64>().sqrt();
        let cos: f64 = d.iter().zip(SUN_DIRECTION).map(|(a, b)| a * b).sum::<f64>() / len;
        assert!(cos.acos().to_degrees() < 3.0, "{d:?}");
    }
}
