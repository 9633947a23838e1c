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
use crate::gui::dock::{Pane, PaneHost};
use crate::gui::editors::panes::{self as editor_panes, EditorHost, EditorParts};
use crate::gui::editors::tf1d::target::TfTarget;
use crate::gui::editors::{EditorInputs, TableInfo};
use crate::gui::pane_view::PaneView;

impl PaneHost for Workbench {
    const FRAMED: bool = true;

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
            histogram_2d: &loaded.histogram_2d,
            histogram_second: &loaded.histogram_second,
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
