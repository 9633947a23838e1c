//! The channels a freshly opened multi-channel image starts with: each channel's own ramp (from
//! its own histogram) in one colour, the colours a microscopist knows
//! from Fiji and napari composites (green, magenta, cyan, yellow, then red, blue, grey), the
//! first [`MAX_DRAWN_CHANNELS`] visible.

use super::channels::{ChannelTf, MAX_DRAWN_CHANNELS};
use super::default_preset::default_preset;
use crate::histogram::{Histogram1d, percentile_range};
use crate::tf::{ColorNode, OpacityNode};

/// Fraction of a channel's voxels between the percentiles that bound its ramp.
const PERCENTILE_FRACTION: f64 = 0.99;
/// The ramp's top opacity (per opacity unit distance), the default preset's.
const MAX_OPACITY: f64 = 0.6;

/// The colours of channels 0, 1, … (repeating).
pub const CHANNEL_COLORS: [[f64; 3]; 7] = [
    [0.0, 1.0, 0.0],
    [1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [1.0, 1.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
];

/// The colour of channel `channel` in a new preset.
pub fn channel_color(channel: usize) -> [f64; 3] {
    CHANNEL_COLORS[channel % CHANNEL_COLORS.len()]
}

/// One entry per channel of an image whose channels have `histograms` (in channel order), each
/// [`default_channel`]'s; the first [`MAX_DRAWN_CHANNELS`] visible. Empty for a one-channel
/// image.
pub fn default_channels(histograms: &[Histogram1d], diagonal_world: f64) -> Vec<ChannelTf> {
    if histograms.len() < 2 {
        return Vec::new();
    }
    histograms
        .iter()
        .enumerate()
        .map(|(channel, histogram)| ChannelTf {
            visible: channel < MAX_DRAWN_CHANNELS,
            ..default_channel(channel, histogram, diagonal_world)
        })
        .collect()
}

/// Channel `channel`'s entry for a new preset, visible, unnamed: opacity rising from
/// 0 just past the channel's background (the most common value, when it lies in the lower half
/// of the range; else the low percentile) to 0.6 at its high percentile, in
/// [`channel_color`]. A channel's background is dark, as fluorescence's is; the 1D editor
/// reshapes the rest.
pub fn default_channel(channel: usize, histogram: &Histogram1d, diagonal_world: f64) -> ChannelTf {
    let mut tf1d = default_preset(histogram, diagonal_world).tf1d;
    let [lo, hi] = histogram.range;
    let [p_lo, p_hi] = percentile_range(histogram, PERCENTILE_FRACTION);
    let bins = histogram.bins().max(1);
    let bin_width = (hi - lo) / bins as f64;
    // The first most common bin (a flat histogram's is its lowest).
    let mode = histogram
        .counts
        .iter()
        .enumerate()
        .fold(
            (0, 0),
            |best, (i, &c)| if c > best.1 { (i, c) } else { best },
        )
        .0;
    let mode_value = lo + (mode as f64 + 0.5) * bin_width;
    let start = if mode_value - lo <= hi - mode_value {
        (mode_value + 2.0 * bin_width).max(p_lo)
    } else {
        p_lo
    }
    .min(hi);
    let end = if p_hi > start { p_hi } else { hi };
    let mut opacity = vec![
        OpacityNode::linear(lo, 0.0),
        OpacityNode::linear(start, 0.0),
        OpacityNode::linear(end, MAX_OPACITY),
        OpacityNode::linear(hi, MAX_OPACITY),
    ];
    opacity.sort_by(|p, q| p.x.total_cmp(&q.x));
    // Of two nodes at one value the later (the higher) stays.
    opacity.reverse();
    opacity.dedup_by(|p, q| p.x.total_cmp(&q.x).is_eq());
    opacity.reverse();
    let rgb = channel_color(channel);
    tf1d.opacity = opacity;
    tf1d.gaussians.clear();
    tf1d.colors = vec![ColorNode { x: lo, rgb }, ColorNode { x: hi, rgb }];
    ChannelTf::new(channel, tf1d)
}
