//! What a renderer draws: a volume in memory, a large image's bricks with a coarse volume
//! standing in for it where a volume is needed (the recipe's value range and step, the
//! placement), or several channels of one grid drawn together. Passed explicitly to [`GpuContext`](crate::GpuContext), which uploads the first
//! as a texture (or a pool over its voxels) and the second as a pool over its bricks.

use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::bricks::pyramid::BrickSource;
use voltf_core::preset::{MAX_DRAWN_CHANNELS, Preset, drawn_channels};

/// A large image read brick by brick.
#[derive(Clone)]
pub struct BrickedImage {
    /// The coarse level that stands in for the image.
    pub stand_in: Arc<Volume>,
    /// The image's bricks, every level.
    pub source: Arc<dyn BrickSource>,
    /// Level 0's voxel spacing, world units.
    pub spacing: [f64; 3],
}

/// The channels a view of a multi-channel image draws: 1 to [`MAX_DRAWN_CHANNELS`] volumes on
/// one grid with their channel numbers, in the order the preset lists them.
#[derive(Clone)]
pub struct DrawnChannels {
    channels: Vec<(usize, Arc<Volume>)>,
}

impl DrawnChannels {
    /// The channels of `image` (every channel of one grid) that `preset` shows: its visible
    /// `channels` entries, in their order, then the hidden channels their 2D TFs pair with
    /// ([`drawn_channels`]); an error names a channel the image does not have, or says that
    /// none is visible.
    pub fn of_preset(image: Vec<Volume>, preset: &Preset) -> Result<Self, String> {
        let shared: Vec<Arc<Volume>> = image.into_iter().map(Arc::new).collect();
        Self::of_shared(&shared, preset)
    }

    /// [`DrawnChannels::of_preset`] for channels already shared (the workbench keeps every
    /// channel of the image it opened and draws those the preset shows).
    pub fn of_shared(image: &[Arc<Volume>], preset: &Preset) -> Result<Self, String> {
        let count = image.len();
        if !preset.channels.iter().any(|c| c.visible) {
            return Err(
                "the preset shows none of its channels (every one has \"visible\": false)"
                    .to_owned(),
            );
        }
        let wanted = drawn_channels(&preset.channels);
        if let Some(&missing) = wanted.iter().find(|&&c| c >= count) {
            return Err(format!(
                "the preset draws channel {missing}, but the image has {count} channel{} (0 to {})",
                if count == 1 { "" } else { "s" },
                count.saturating_sub(1)
            ));
        }
        if wanted.len() > MAX_DRAWN_CHANNELS {
            return Err(format!(
                "the preset draws {} channels (the visible ones and those their 2D TFs read); \
                 one view draws at most {MAX_DRAWN_CHANNELS}",
                wanted.len()
            ));
        }
        if wanted
            .iter()
            .enumerate()
            .any(|(k, c)| wanted[..k].contains(c))
        {
            return Err("a channel is listed twice".to_owned());
        }
        let channels: Vec<(usize, Arc<Volume>)> =
            wanted.iter().map(|&c| (c, Arc::clone(&image[c]))).collect();
        let dims = channels[0].1.dims();
        if channels.iter().any(|(_, v)| v.dims() != dims) {
            return Err("the channels differ in size; channels share one grid".to_owned());
        }
        Ok(Self { channels })
    }

    /// The drawing position of image channel `channel`, if this draws it.
    pub fn slot_of(&self, channel: usize) -> Option<usize> {
        self.channels.iter().position(|(c, _)| *c == channel)
    }

    /// The image's channels this draws, in drawing order.
    pub fn channel_numbers(&self) -> Vec<usize> {
        self.channels.iter().map(|(c, _)| *c).collect()
    }

    /// The channels with their numbers, in drawing order.
    pub fn channels(&self) -> &[(usize, Arc<Volume>)] {
        &self.channels
    }
}

/// The volume of a scene.
#[derive(Clone)]
pub enum SceneVolume {
    /// Voxels in memory.
    InMemory(Arc<Volume>),
    /// A large image's bricks.
    Bricked(BrickedImage),
    /// Several channels of one grid drawn together; the first stands in where one volume is
    /// needed (the placement, the step).
    Channels(DrawnChannels),
}

impl SceneVolume {
    /// The volume, or the stand-in of a bricked image.
    pub fn volume(&self) -> &Arc<Volume> {
        match self {
            Self::InMemory(volume) => volume,
            Self::Bricked(image) => &image.stand_in,
            Self::Channels(drawn) => &drawn.channels[0].1,
        }
    }
}

impl SceneVolume {
    /// Whether `other` draws the very same voxels (compared by identity): the same volume, or
    /// the same channels in the same order.
    pub fn same_as(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Channels(a), Self::Channels(b)) => {
                a.channels.len() == b.channels.len()
                    && a.channels
                        .iter()
                        .zip(&b.channels)
                        .all(|((_, x), (_, y))| Arc::ptr_eq(x, y))
            }
            (Self::Channels(_), _) | (_, Self::Channels(_)) => false,
            _ => Arc::ptr_eq(self.volume(), other.volume()),
        }
    }
}

impl From<Arc<Volume>> for SceneVolume {
    fn from(volume: Arc<Volume>) -> Self {
        Self::InMemory(volume)
    }
}

impl From<&Arc<Volume>> for SceneVolume {
    fn from(volume: &Arc<Volume>) -> Self {
        Self::InMemory(Arc::clone(volume))
    }
}

impl From<&SceneVolume> for SceneVolume {
    fn from(scene: &SceneVolume) -> Self {
        scene.clone()
    }
}
