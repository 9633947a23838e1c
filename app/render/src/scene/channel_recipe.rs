//! The recipe's part for a multi-channel image: which channels a preset draws (its visible
//! `channels` entries, in their order, then the hidden channels their 2D TFs pair with) and
//! each one's tables — its 1D TF over its own value range, for pre-integration its own table
//! for the frame's step, for the 2D TF technique its own 2D TF over (value, |∇value|), (value,
//! f″) or (value, another drawn channel's value), in layers over a third such field when its
//! widgets have windows — so every channel is classified as a
//! one-channel preset would classify it. A hidden channel drawn for a pair is transparent.

use voltf_core::gradient::max_gradient_magnitude;
use voltf_core::histogram::second_derivative_range;
use voltf_core::preint::{PreintParams, PreintTable, preintegrate_tf};
use voltf_core::preset::{ChannelTf, Preset, Technique};
use voltf_core::tf::two_d::{Axis, Domain2d, Table2d};
use voltf_core::tf::{Lut1d, Tf1d};
use voltf_core::{Cancelled, Progress};

use crate::scene::field_ranges::FieldRanges;
use crate::scene::recipe::{TF2D_LAYERS, TF2D_SIZE, TableSpec, step_len_world};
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
    /// Its 2D TF (the 2D TF technique, an entry with widgets); `None`: its 1D TF classifies it.
    pub tf2d: Option<ChannelTf2d>,
}

/// A drawn channel's rasterized 2D TF and what its vertical and third axes read.
#[derive(Clone, Debug)]
pub struct ChannelTf2d {
    /// The table over the channel's value range × the axis's extent: one layer, or with
    /// third-axis windows [`TF2D_LAYERS`] layers over the third axis's extent
    /// (`table.third_range`).
    pub table: Table2d,
    /// The vertical axis.
    pub axis: ChannelAxis,
    /// The third axis, when the table has layers over it (Kniss's 3D TF).
    pub third: Option<ChannelAxis>,
}

/// What a drawn channel's 2D TF's vertical axis reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelAxis {
    /// The channel's own gradient magnitude.
    GradientMagnitude,
    /// Its own second derivative along its gradient.
    SecondDerivative,
    /// The value of the drawn channel at this drawing position (a TF over two channels).
    Drawn(usize),
}

/// The tables of every drawn channel, in drawing order.
#[derive(Clone, Debug, Default)]
pub struct ChannelTables {
    /// One LUT per drawn channel.
    pub luts: Vec<Lut1d>,
    /// One pre-integrated table per drawn channel, or none (not pre-integrated).
    pub tables: Vec<PreintTable>,
    /// One entry per drawn channel for the 2D TF technique (its 2D TF, or `None` for its 1D
    /// TF); empty for the other techniques.
    pub tf2d: Vec<Option<ChannelTf2d>>,
}

impl ChannelTables {
    /// The tables of `recipes` (from [`channel_recipes`]) for `technique`: each channel's LUT,
    /// its pre-integrated table (computed here, a fraction of a millisecond at the default
    /// size) and its 2D TF. When a channel's table cannot be made, the error names it and the
    /// tables are dropped (the view is drawn post-classified); the LUTs and 2D TFs stay.
    pub fn build(
        recipes: Vec<ChannelRecipe>,
        technique: Technique,
        progress: &Progress,
    ) -> (Self, Option<String>) {
        let (mut tables, specs) = Self::without_tables(recipes, technique);
        match preintegrate_channels(&specs, progress) {
            Ok(done) => {
                tables.tables = done;
                (tables, None)
            }
            Err(e) => (tables, Some(e)),
        }
    }

    /// The cheap part of [`ChannelTables::build`]: the LUTs and 2D TFs, no pre-integrated
    /// table; with the channels' table sources (channel, spec) for
    /// [`preintegrate_channels`], empty unless the technique pre-integrates.
    pub fn without_tables(
        recipes: Vec<ChannelRecipe>,
        technique: Technique,
    ) -> (Self, Vec<(usize, TableSpec)>) {
        let mut tables = Self::default();
        let mut specs = Vec::new();
        for recipe in recipes {
            if let Some(spec) = recipe.table {
                specs.push((recipe.channel, spec));
            }
            tables.luts.push(recipe.lut);
            if technique == Technique::Tf2d {
                tables.tf2d.push(recipe.tf2d);
            }
        }
        (tables, specs)
    }
}

/// Every channel's pre-integrated table from its source, in order; the error names the
/// channel whose table could not be made (or says the work was cancelled).
pub fn preintegrate_channels(
    specs: &[(usize, TableSpec)],
    progress: &Progress,
) -> Result<Vec<PreintTable>, String> {
    specs
        .iter()
        .map(|(channel, spec)| {
            preintegrate_tf(&spec.tf, &spec.iso, &spec.params, progress)
                .map_err(|e| format!("channel {channel}: {e}"))
        })
        .collect()
}

/// The recipes of the channels `drawn` shows (chosen from `preset`, whose render settings and
/// overrides these tables follow), in drawing order; relative positions resolve against each
/// channel's own range. `fields` holds each channel's gradient and f″ extents (the 2D TF
/// technique's |∇| and f″ axes, [`FieldRanges::of_channel`]).
pub fn channel_recipes(
    preset: &Preset,
    drawn: &DrawnChannels,
    technique: Technique,
    fields: &FieldRanges,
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
            let mut one = recipe(&resolved, entry, volume.range(), step, lut_size, technique);
            if technique == Technique::Tf2d && entry.visible && !entry.tf2d.widgets.is_empty() {
                one.tf2d = channel_tf2d(entry, one.range, &fields.of_channel(*c), drawn);
            }
            Some(one)
        })
        .collect()
}

/// The gradient and f″ extents of the channels `drawn` holds whose 2D TF in `preset` reads
/// them (as [`channel_recipes`] takes them; others stay unknown), and every drawn channel's
/// value range: a pass over each such channel for its largest |∇|, one over 24 of its planes
/// for f″.
pub fn channel_fields(
    preset: &Preset,
    drawn: &DrawnChannels,
    progress: &Progress,
) -> Result<FieldRanges, Cancelled> {
    let count = drawn
        .channels()
        .iter()
        .map(|(c, _)| c + 1)
        .max()
        .unwrap_or(0);
    let mut fields = FieldRanges {
        channels: vec![[0.0, 1.0]; count],
        channel_gradient_max: vec![0.0; count],
        channel_second_derivative: vec![[-1.0, 1.0]; count],
        ..FieldRanges::default()
    };
    for (c, volume) in drawn.channels() {
        fields.channels[*c] = volume.range();
        let Some(entry) = preset
            .channels
            .iter()
            .find(|e| e.channel == *c && e.visible && !e.tf2d.widgets.is_empty())
        else {
            continue;
        };
        let third = entry.tf2d.third.filter(|_| entry.tf2d.has_windows());
        let reads = |axis: Axis| entry.tf2d.axis == axis || third == Some(axis);
        if reads(Axis::GradientMagnitude) {
            fields.channel_gradient_max[*c] = max_gradient_magnitude(volume, progress)?;
        }
        if reads(Axis::SecondDerivative) {
            fields.channel_second_derivative[*c] = second_derivative_range(volume);
        }
    }
    Ok(fields)
}

/// A visible channel's 2D TF rasterized over its value range × its vertical axis's extent
/// (with third-axis windows, in layers over the third axis's extent); `None` when an axis
/// reads a channel `drawn` does not hold.
fn channel_tf2d(
    entry: &ChannelTf,
    range: [f64; 2],
    field: &FieldRanges,
    drawn: &DrawnChannels,
) -> Option<ChannelTf2d> {
    let tf = &entry.tf2d;
    let (axis, vertical) = channel_axis(tf.axis, field, drawn)?;
    let domain = Domain2d {
        value: range,
        gradient: vertical,
    };
    match tf.third.filter(|_| tf.has_windows()) {
        Some(third) => {
            let (third, third_range) = channel_axis(third, field, drawn)?;
            Some(ChannelTf2d {
                table: tf.rasterize_3d(&domain, third_range, TF2D_SIZE, TF2D_SIZE, TF2D_LAYERS),
                axis,
                third: Some(third),
            })
        }
        None => Some(ChannelTf2d {
            table: tf.rasterize(&domain, TF2D_SIZE, TF2D_SIZE),
            axis,
            third: None,
        }),
    }
}

/// What a channel's 2D TF axis reads in the drawn set, and its extent; `None` for a channel
/// `drawn` does not hold.
fn channel_axis(
    axis: Axis,
    field: &FieldRanges,
    drawn: &DrawnChannels,
) -> Option<(ChannelAxis, [f64; 2])> {
    Some(match axis {
        Axis::GradientMagnitude => (
            ChannelAxis::GradientMagnitude,
            field.range(Axis::GradientMagnitude),
        ),
        Axis::SecondDerivative => (
            ChannelAxis::SecondDerivative,
            field.range(Axis::SecondDerivative),
        ),
        Axis::Channel(other) => {
            let slot = drawn.slot_of(other)?;
            let [lo, hi] = drawn.channels()[slot].1.range();
            let span = if lo < hi {
                [lo, hi]
            } else {
                [lo - 0.5, hi + 0.5]
            };
            (ChannelAxis::Drawn(slot), span)
        }
    })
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
    // A hidden channel is drawn only for the 2D TF that pairs with it: transparent itself.
    let transparent = Tf1d::default();
    let tf1d = if entry.visible {
        &entry.tf1d
    } else {
        &transparent
    };
    let table = (technique == Technique::Preintegrated).then(|| TableSpec {
        tf: tf1d.clone(),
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
        lut: tf1d.lut(range, lut_size),
        table,
        tf2d: None,
    }
}
