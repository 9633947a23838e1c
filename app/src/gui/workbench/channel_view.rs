//! What the viewport draws of a multi-channel image: the channels the preset shows (and those
//! their 2D TFs pair with), drawn together in one ray (two to four), or the one it shows as a scalar volume with that
//! channel's TF and every technique, or nothing when it hides them all. A one-channel volume
//! or a preset without `channels` draws the volume with the preset as it is.

use std::sync::Arc;

use voltf_core::preset::{Preset, drawn_channels};
use voltf_render::{DrawnChannels, SceneVolume};

use crate::gui::loaded::Loaded;

/// The scene of the preset's visible channels, kept while they stay the same (so the viewport
/// keeps its upload), and the preset the viewport draws for the document's generation.
#[derive(Default)]
pub struct ChannelView {
    drawn: Option<(Vec<usize>, SceneVolume)>,
    derived: Option<(u64, Arc<Preset>)>,
}

/// What the viewport draws.
pub struct ViewOf {
    /// The voxels.
    pub scene: SceneVolume,
    /// The preset to draw them with, when it is not the document's (one channel shown alone).
    pub preset: Option<Arc<Preset>>,
}

impl ChannelView {
    /// The scene and preset for the document's `preset` at `generation` on `loaded`; an error
    /// when its visible channels cannot be drawn together.
    pub fn view_of(
        &mut self,
        loaded: &Loaded,
        preset: &Preset,
        generation: u64,
    ) -> Result<ViewOf, String> {
        let Some(channels) = loaded
            .channels
            .as_ref()
            .filter(|_| !preset.channels.is_empty())
        else {
            self.drawn = None;
            return Ok(ViewOf {
                scene: loaded.scene.clone(),
                preset: None,
            });
        };
        // The visible channels, then the hidden ones their 2D TFs pair with.
        let visible = drawn_channels(&preset.channels);
        if let [one] = visible.as_slice() {
            let volume = channels.volumes.get(*one).ok_or_else(|| {
                format!(
                    "the preset shows channel {one}; the image has {}",
                    channels.volumes.len()
                )
            })?;
            let derived = self.derived(generation, || preset.channel_preset(*one));
            return Ok(ViewOf {
                scene: SceneVolume::InMemory(Arc::clone(volume)),
                preset: derived,
            });
        }
        if visible.is_empty() {
            // Every channel hidden: channel 0's grid with nothing on it.
            let derived = self.derived(generation, || {
                let mut none = preset.clone();
                none.channels.clear();
                none.tf1d.opacity.clear();
                none.tf1d.gaussians.clear();
                none.tf2d.widgets.clear();
                none.iso.clear();
                Some(none)
            });
            return Ok(ViewOf {
                scene: loaded.scene.clone(),
                preset: derived,
            });
        }
        if let Some((key, scene)) = &self.drawn
            && *key == visible
        {
            return Ok(ViewOf {
                scene: scene.clone(),
                preset: None,
            });
        }
        let drawn = DrawnChannels::of_shared(&channels.volumes, preset)?;
        let scene = SceneVolume::Channels(drawn);
        self.drawn = Some((visible, scene.clone()));
        Ok(ViewOf {
            scene,
            preset: None,
        })
    }

    /// The derived preset for `generation`, made once per generation.
    fn derived(
        &mut self,
        generation: u64,
        make: impl FnOnce() -> Option<Preset>,
    ) -> Option<Arc<Preset>> {
        if let Some((g, preset)) = &self.derived
            && *g == generation
        {
            return Some(Arc::clone(preset));
        }
        let preset = Arc::new(make()?);
        self.derived = Some((generation, Arc::clone(&preset)));
        Some(preset)
    }
}
