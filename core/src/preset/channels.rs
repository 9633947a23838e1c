//! A preset's channels: one TF per channel of a multi-channel image (`"channels"` in the native
//! file). A preset without channels classifies channel 0 with its top-level `tf1d`/`tf2d`; one
//! with channels classifies each listed channel with its own, and channels it does not list are
//! not drawn.

use serde::{Deserialize, Serialize};

use crate::channels::MAX_CHANNELS;
use crate::tf::two_d::Axis;
use crate::tf::{Tf1d, Tf2d};

use super::error::PresetProblem;

/// How many channels one view draws at most (four share one RGBA texture fetch per sample).
pub const MAX_DRAWN_CHANNELS: usize = 4;

/// One channel's name, visibility and TFs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelTf {
    /// The image's channel, from 0.
    pub channel: usize,
    /// Shown to the user ("DAPI", "GFP").
    #[serde(default)]
    pub name: String,
    /// Whether the channel is drawn.
    #[serde(default = "visible_by_default")]
    pub visible: bool,
    /// The channel's data range its tables span; absent: the channel's own range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value_range: Option<[f64; 2]>,
    /// The channel's 1D TF, in the channel's data values (or fractions of its range for a
    /// relative preset).
    #[serde(default)]
    pub tf1d: Tf1d,
    /// The channel's 2D TF over (value, |∇value|).
    #[serde(default)]
    pub tf2d: Tf2d,
}

fn visible_by_default() -> bool {
    true
}

impl ChannelTf {
    /// A visible channel with `tf1d` and no name.
    pub fn new(channel: usize, tf1d: Tf1d) -> Self {
        Self {
            channel,
            name: String::new(),
            visible: true,
            value_range: None,
            tf1d,
            tf2d: Tf2d::default(),
        }
    }

    /// The value range this channel's tables span: its own, or else `channel_range`.
    pub fn domain(&self, channel_range: [f64; 2]) -> [f64; 2] {
        self.value_range.unwrap_or(channel_range)
    }

    /// The other channel its 2D TF's vertical axis reads (a TF over two channels, drawn only
    /// when it has widgets), if any.
    pub fn paired_channel(&self) -> Option<usize> {
        match self.tf2d.axis {
            Axis::Channel(c) if c != self.channel && !self.tf2d.widgets.is_empty() => Some(c),
            _ => None,
        }
    }
}

/// The image channels a view of `channels` draws, in drawing order: the visible entries'
/// channels as listed, then every hidden channel a visible entry's 2D TF reads on its vertical
/// axis ([`ChannelTf::paired_channel`]): that one is sampled for the pair but adds no colour
/// of its own.
pub fn drawn_channels(channels: &[ChannelTf]) -> Vec<usize> {
    let mut drawn: Vec<usize> = channels
        .iter()
        .filter(|c| c.visible)
        .map(|c| c.channel)
        .collect();
    let paired: Vec<usize> = channels
        .iter()
        .filter(|c| c.visible)
        .filter_map(ChannelTf::paired_channel)
        .collect();
    for c in paired {
        if !drawn.contains(&c) {
            drawn.push(c);
        }
    }
    drawn
}

/// Checks a channel list: each channel below [`MAX_CHANNELS`] and listed once, at most
/// [`MAX_DRAWN_CHANNELS`] visible, every range and TF valid. The error names the key.
pub fn validate(channels: &[ChannelTf]) -> Result<(), PresetProblem> {
    for (k, entry) in channels.iter().enumerate() {
        let key = |what: &str| format!("channels[{k}].{what}");
        if entry.channel >= MAX_CHANNELS {
            return Err(PresetProblem::key(
                key("channel"),
                format!(
                    "{} is outside 0..{MAX_CHANNELS} (an image has at most {MAX_CHANNELS} \
                     channels)",
                    entry.channel
                ),
            ));
        }
        if channels[..k].iter().any(|e| e.channel == entry.channel) {
            return Err(PresetProblem::key(
                key("channel"),
                format!("channel {} is listed twice", entry.channel),
            ));
        }
        if let Some([lo, hi]) = entry.value_range
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(PresetProblem::key(
                key("value_range"),
                format!("[{lo}, {hi}] is not a finite range with low < high"),
            ));
        }
        entry
            .tf1d
            .validate()
            .map_err(|e| PresetProblem::key(key("tf1d"), e.to_string()))?;
        entry
            .tf2d
            .validate()
            .map_err(|e| PresetProblem::key(key("tf2d"), e.to_string()))?;
    }
    let visible = channels.iter().filter(|c| c.visible).count();
    if visible > MAX_DRAWN_CHANNELS {
        return Err(PresetProblem::key(
            "channels",
            format!("{visible} channels are visible; one view draws at most {MAX_DRAWN_CHANNELS}"),
        ));
    }
    let drawn = drawn_channels(channels).len();
    if drawn > MAX_DRAWN_CHANNELS {
        return Err(PresetProblem::key(
            "channels",
            format!(
                "the visible channels and the channels their 2D TFs read are {drawn}; one view \
                 draws at most {MAX_DRAWN_CHANNELS}"
            ),
        ));
    }
    Ok(())
}

impl super::bounded::ListBound for ChannelTf {
    const MOST: usize = MAX_CHANNELS;
    const NOUN: &'static str = "channels";
    fn why() -> String {
        format!("an image has at most {MAX_CHANNELS}")
    }
}
