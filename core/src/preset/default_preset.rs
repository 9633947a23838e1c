//! The preset a freshly opened volume starts with, derived from its histogram so any volume shows
//! structure at once: the most common value (the background, in the usual scan or sample) is
//! transparent, opacity ramps from just past it to the high percentile, colours follow a
//! perceptual map across the same span, pre-integrated classification.

use super::definition::{Positions, Preset};
use super::render::Technique;
use crate::histogram::{Histogram1d, percentile_range};
use crate::tf::{OpacityNode, Tf1d, colormap};

/// Fraction of the voxels kept between the low and high percentiles that bound the ramp.
const PERCENTILE_FRACTION: f64 = 0.99;
/// The ramp's top opacity (per opacity unit distance).
const MAX_OPACITY: f64 = 0.6;
/// The opacity unit distance as a fraction of the volume's diagonal: a ray crossing a tenth of
/// the box through the densest material keeps about 1 − 0.6^2.5 ≈ 28 % of its light.
const UNIT_DISTANCE_OF_DIAGONAL: f64 = 1.0 / 25.0;

/// A dark blue-grey, so the dark end of the colour map stays visible.
const BACKGROUND: [f64; 3] = [0.06, 0.07, 0.09];

/// The default preset for a volume with `histogram` and box diagonal `diagonal_world`.
pub fn default_preset(histogram: &Histogram1d, diagonal_world: f64) -> Preset {
    let [lo, hi] = histogram.range;
    let span = hi - lo;
    let [p_lo, p_hi] = percentile_range(histogram, PERCENTILE_FRACTION);
    let bins = histogram.bins().max(1);
    let bin_width = span / bins as f64;
    let mode = histogram
        .counts
        .iter()
        .enumerate()
        .max_by_key(|&(_, c)| *c)
        .map_or(0, |(i, _)| i);
    let mode_value = lo + (mode as f64 + 0.5) * bin_width;
    // The background sits at one end; the ramp climbs away from it.
    let background_low = mode_value - lo <= hi - mode_value;
    let (start, end) = if background_low {
        let start = (mode_value + 2.0 * bin_width).max(p_lo).min(hi);
        (start, p_hi.max(start + bin_width).min(hi))
    } else {
        let start = (mode_value - 2.0 * bin_width).min(p_hi).max(lo);
        (start, p_lo.min(start - bin_width).max(lo))
    };
    let (a, b) = if start <= end {
        (start, end)
    } else {
        (end, start)
    };
    let mut opacity = vec![
        OpacityNode::linear(lo, 0.0),
        OpacityNode::linear(start, 0.0),
        OpacityNode::linear(end, MAX_OPACITY),
        OpacityNode::linear(if background_low { hi } else { lo }, MAX_OPACITY),
    ];
    opacity.sort_by(|p, q| p.x.total_cmp(&q.x));
    opacity.dedup_by(|p, q| p.x.total_cmp(&q.x).is_eq());
    let mut tf1d = Tf1d {
        opacity,
        ..Tf1d::default()
    };
    if let Some(map) = colormap::by_name("inferno") {
        map.apply(&mut tf1d, if a < b { [a, b] } else { [lo, hi] });
    }
    let mut preset = Preset {
        name: "default".to_owned(),
        positions: Positions::Absolute,
        opacity_unit_distance: (diagonal_world * UNIT_DISTANCE_OF_DIAGONAL).max(1e-6),
        tf1d,
        ..Preset::default()
    };
    preset.render.technique = Technique::Preintegrated;
    preset.render.step = 0.5;
    preset.render.background = BACKGROUND;
    preset
}
