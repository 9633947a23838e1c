//! The recipe's part for a multi-channel image: which channels a preset draws (its visible
//! `channels` entries, in their order) and each one's tables — its 1D TF over its own value
//! range, and for pre-integration its own table for the frame's step — so every channel is
//! classified as a one-channel preset would classify it.

use voltf_core::preint::{PreintParams, PreintTable};
use voltf_core::preset::{ChannelTf, Preset, Technique};
use voltf_core::tf::Lut1d;

use crate::scene::recipe::{TableSpec, step_len_world};
use crate::scene::volume::DrawnChannels;

/// One drawn channel: the image's channel, its name, the value range its tables span, its
/// LUT, and the table to pre-integrate (pre-integrated technique only).
#[derive(Clone, Debug)]
pub struct ChannelRecipe {
    /// The image's channel, from 0.
    pub channel: usize,
    /// The preset's name for it.
    pub name: String,
    /// The value range its tables span.
    pub range: [f64; 2],
    /// Its 1D LUT.
    pub lut: Lut1d,
    /// Its pre-integrated table's source.
    pub table: Option<TableSpec>,
}

/// The tables of every drawn channel, in drawing order.
#[derive(Clone, Debug, Default)]
pub struct ChannelTables {
    /// One LUT per drawn channel.
    pub luts: Vec<Lut1d>,
    /// One pre-integrated table per drawn channel, or none (not pre-integrated).
    pub tables: Vec<PreintTable>,
}

/// The recipes of the channels `drawn` shows (chosen from `preset`, whose render settings and
/// overrides these tables follow), in drawing order; relative positions resolve against each
/// channel's own range.
pub fn channel_recipes(
    preset: &Preset,
    drawn: &DrawnChannels,
    technique: Technique,
) -> Vec<ChannelRecipe> {
    let channels = drawn.channels();
    let count = channels.iter().map(|(c, _)| c + 1).max().unwrap_or(0);
    let mut ranges = vec![[0.0, 1.0]; count];
    for (c, volume) in channels {
        ranges[*c] = volume.range();
    }
    let resolved = preset.resolved_for_channels(&ranges);
    let Some((_, first)) = channels.first() else {
        return Vec::new();
    };
    let step = step_len_world(&resolved, first);
    let lut_size = resolved.render.preintegration.lut_size();
    channels
        .iter()
        .filter_map(|(c, volume)| {
            let entry = resolved.channels.iter().find(|e| e.channel == *c)?;
            Some(recipe(
                &resolved,
                entry,
                volume.range(),
                step,
                lut_size,
                technique,
            ))
        })
        .collect()
}

/// One channel's recipe.
fn recipe(
    preset: &Preset,
    entry: &ChannelTf,
    channel_range: [f64; 2],
    step_len_world: f64,
    lut_size: usize,
    technique: Technique,
) -> ChannelRecipe {
    let [lo, hi] = entry.domain(channel_range);
    let range = if lo < hi {
        [lo, hi]
    } else {
        [lo - 0.5, hi + 0.5]
    };
    let table = (technique == Technique::Preintegrated).then(|| TableSpec {
        tf: entry.tf1d.clone(),
        iso: Vec::new(),
        params: PreintParams {
            opacity_unit_distance: preset.opacity_unit_distance,
            mode: preset.render.preintegration.mode,
            ..PreintParams::new(preset.render.preintegration.size, range, step_len_world)
        },
    });
    ChannelRecipe {
        channel: entry.channel,
        name: entry.name.clone(),
        range,
        lut: entry.tf1d.lut(range, lut_size),
        table,
    }
}
