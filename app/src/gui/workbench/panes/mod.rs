//! The workbench's panes: the registry that says which [`PaneView`] draws each [`Pane`] of the
//! dock (the workbench's own four here, the editors' from
//! [`editors::panes`](crate::gui::editors::panes)).

mod channels;
mod histograms;
mod labels;
mod library;
mod viewport;
mod volume_info;

use channels::ChannelsPane;
use histograms::HistogramsPane;
use labels::LabelsPane;
use library::LibraryPane;
use viewport::ViewportPane;
use volume_info::VolumePane;

use super::Workbench;
use crate::gui::dock::{Pane, PaneBackgrounds, PaneHost};
use crate::gui::editors::panes::{self as editor_panes, EditorHost, EditorParts};
use crate::gui::editors::tf1d::target::TfTarget;
use crate::gui::editors::tf2d::AxisHistograms;
use crate::gui::editors::{EditorInputs, TableInfo};
use crate::gui::loaded::{ImageChannels, Loaded};
use crate::gui::pane_view::PaneView;
use voltf_core::tf::two_d::Axis;

impl PaneHost for Workbench {
    const FRAMED: bool = true;

    fn pane_backgrounds(&self) -> PaneBackgrounds {
        self.pane_backgrounds
    }

    fn view(pane: Pane) -> Option<&'static dyn PaneView<Self>> {
        Some(match pane {
            Pane::Viewport => &ViewportPane,
            Pane::Volume => &VolumePane,
            Pane::Histograms => &HistogramsPane,
            Pane::Library => &LibraryPane,
            Pane::Channels => &ChannelsPane,
            Pane::Labels => &LabelsPane,
            Pane::Editor(tab) => editor_panes::view(tab),
        })
    }
}

/// The 2D editor's planes for image channel `c` (the TF it edits is that channel's): its
/// value × |∇| and value × f″ histograms and its joint histograms with the other channels, as
/// far as they are computed ([`ChannelPlanes`](super::channel_planes::ChannelPlanes)).
fn channel_planes_of<'a>(
    planes: &'a super::channel_planes::ChannelPlanes,
    loaded: &Loaded,
    channels: &ImageChannels,
    c: usize,
    preset: &voltf_core::preset::Preset,
) -> AxisHistograms<'a> {
    let axis = TfTarget::Channel(c).tf2d(preset).axis;
    let gradient_max = channels.gradient_max.get(c).copied().unwrap_or(0.0);
    AxisHistograms {
        gradient: planes.plane(c, Axis::GradientMagnitude),
        second: planes.plane(c, Axis::SecondDerivative),
        channels: (0..channels.volumes.len())
            .filter(|&b| b != c)
            .map(|b| {
                (
                    b,
                    planes.plane(c, Axis::Channel(b)),
                    channels.histograms[b].range,
                )
            })
            .collect(),
        gradient_range: [
            0.0,
            if gradient_max > 0.0 {
                gradient_max
            } else {
                1.0
            },
        ],
        second_range: loaded.field_ranges().of_channel(c).second_derivative,
        value_range: channels.histograms.get(c).map_or([0.0, 1.0], |h| h.range),
        status: planes.status(c, axis),
    }
}

impl EditorHost for Workbench {
    fn editor_parts(&mut self) -> EditorParts<'_> {
        let target = self.editors.tf1d.target;
        let inputs = self.loaded.as_ref().map(|loaded| EditorInputs {
            histogram_1d: &loaded.histogram_1d,
            tf1d_histogram: match target {
                TfTarget::Channel(c) => loaded
                    .channels
                    .as_ref()
                    .and_then(|ch| ch.histograms.get(c))
                    .unwrap_or(&loaded.histogram_1d),
                TfTarget::Volume => &loaded.histogram_1d,
            },
            tf2d: match (target.channel(self.doc.preset()), &loaded.channels) {
                (Some(c), Some(channels)) => {
                    channel_planes_of(&self.channel_planes, loaded, channels, c, self.doc.preset())
                }
                _ => AxisHistograms::of_volume(&loaded.histogram_2d, &loaded.histogram_second),
            },
            boundary: Some(&loaded.boundary),
            table: TableInfo {
                table: self.scene.tables().table.as_ref().map(|t| t.value.as_ref()),
                compute_ms: self.scene.compute_ms(),
                pending: self.scene.is_pending(),
            },
        });
        EditorParts {
            editors: &mut self.editors,
            doc: &mut self.doc,
            inputs,
        }
    }
}
