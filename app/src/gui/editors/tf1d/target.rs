//! Which TFs the 1D and 2D editors edit: the volume's (the preset's top-level `tf1d` and
//! `tf2d`) or one channel's of a multi-channel image (its `channels` entry, chosen in the
//! Channels pane), with the value axis those TFs are written against.

use voltf_core::preset::{Positions, Preset};
use voltf_core::tf::{Tf1d, Tf2d};

use super::transform::PositionMap;

/// The TF the 1D editor edits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TfTarget {
    /// The preset's own `tf1d` (a one-channel volume's, or channel 0's without `channels`).
    #[default]
    Volume,
    /// The `tf1d` of the preset's entry for this channel of the image.
    Channel(usize),
}

impl TfTarget {
    /// The TF edited in `preset`: the channel's entry's, or the preset's own when the target
    /// is the volume or the preset does not list the channel.
    pub fn tf(self, preset: &Preset) -> &Tf1d {
        match self.entry(preset) {
            Some(k) => &preset.channels[k].tf1d,
            None => &preset.tf1d,
        }
    }

    /// [`TfTarget::tf`], to edit.
    pub fn tf_mut(self, preset: &mut Preset) -> &mut Tf1d {
        match self.entry(preset) {
            Some(k) => &mut preset.channels[k].tf1d,
            None => &mut preset.tf1d,
        }
    }

    /// The 2D TF edited in `preset`, as [`TfTarget::tf`].
    pub fn tf2d(self, preset: &Preset) -> &Tf2d {
        match self.entry(preset) {
            Some(k) => &preset.channels[k].tf2d,
            None => &preset.tf2d,
        }
    }

    /// [`TfTarget::tf2d`], to edit.
    pub fn tf2d_mut(self, preset: &mut Preset) -> &mut Tf2d {
        match self.entry(preset) {
            Some(k) => &mut preset.channels[k].tf2d,
            None => &mut preset.tf2d,
        }
    }

    /// The image channel edited, when the target is a channel the preset lists.
    pub fn channel(self, preset: &Preset) -> Option<usize> {
        self.entry(preset).map(|k| preset.channels[k].channel)
    }

    /// The value axis of the edited TF, on data whose values span `data_range` (the volume's,
    /// or the channel's): the channel's `value_range` or its data range.
    pub fn position_map(self, preset: &Preset, data_range: [f64; 2]) -> PositionMap {
        match self.entry(preset) {
            Some(k) => PositionMap {
                domain: preset.channels[k].domain(data_range),
                relative: preset.positions == Positions::Relative,
            },
            None => PositionMap::new(preset, data_range),
        }
    }

    /// Whether the edited TF is the volume's (the iso-surfaces, "Suggest" and "Balance" are).
    pub fn is_volume(self, preset: &Preset) -> bool {
        self.entry(preset).is_none()
    }

    /// The header naming the channel the editor edits, when the target is a channel `preset`
    /// lists (the Channels pane chooses it).
    pub fn header_ui(self, ui: &mut egui::Ui, preset: &Preset) {
        let Some(k) = self.entry(preset) else {
            return;
        };
        let entry = &preset.channels[k];
        let c = entry.channel;
        ui.strong(if entry.name.is_empty() {
            format!("Channel {c}")
        } else {
            format!("Channel {c}: {}", entry.name)
        })
        .on_hover_text("The channel this editor edits (the Channels pane chooses it)");
    }

    /// The channel's index in the preset's `channels`, if the target is a listed channel.
    fn entry(self, preset: &Preset) -> Option<usize> {
        match self {
            Self::Volume => None,
            Self::Channel(c) => preset.channels.iter().position(|e| e.channel == c),
        }
    }
}
