//! The panes of the workbench window and the trait of the host that registers their views.

use serde::{Deserialize, Serialize};

use crate::gui::editors::Tab;
use crate::gui::pane_view::PaneView;

/// One part of the workbench window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Pane {
    /// The live viewport (or compare mode's views).
    Viewport,
    /// The volume's metadata.
    Volume,
    /// The value histogram and the value × |∇| histogram.
    Histograms,
    /// The preset library with thumbnails.
    Library,
    /// A multi-channel image's channels.
    Channels,
    /// The label map's labels.
    Labels,
    /// One of the editors.
    Editor(Tab),
}

impl Pane {
    /// Every pane, each once in a valid layout.
    pub const ALL: [Self; 12] = [
        Self::Viewport,
        Self::Volume,
        Self::Histograms,
        Self::Library,
        Self::Channels,
        Self::Labels,
        Self::Editor(Tab::Tf1d),
        Self::Editor(Tab::Tf2d),
        Self::Editor(Tab::Iso),
        Self::Editor(Tab::Preint),
        Self::Editor(Tab::History),
        Self::Editor(Tab::Help),
    ];
}

/// Who paints the background of the dock's framed panes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PaneBackgrounds {
    /// Each pane fills its frame.
    #[default]
    Painted,
    /// The window is cleared to the frames' fill colour: the panes paint none.
    WindowClear,
}

/// What the dock draws the panes of: the workbench, or a test's host.
pub trait PaneHost: Sized + 'static {
    /// Whether each pane is drawn in a central panel's frame (the window's margins and fill).
    const FRAMED: bool = false;

    /// Who paints a framed pane's fill.
    fn pane_backgrounds(&self) -> PaneBackgrounds {
        PaneBackgrounds::Painted
    }

    /// The view that draws `pane`: the host's registry of panes (`None`: the host shows no
    /// such pane).
    fn view(pane: Pane) -> Option<&'static dyn PaneView<Self>>;
}
