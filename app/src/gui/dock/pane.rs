//! The panes of the workbench window and the trait of what draws them.

use serde::{Deserialize, Serialize};

use crate::gui::editors::Tab;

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
    /// One of the editors.
    Editor(Tab),
}

impl Pane {
    /// Every pane, each once in a valid layout.
    pub const ALL: [Self; 10] = [
        Self::Viewport,
        Self::Volume,
        Self::Histograms,
        Self::Library,
        Self::Editor(Tab::Tf1d),
        Self::Editor(Tab::Tf2d),
        Self::Editor(Tab::Iso),
        Self::Editor(Tab::Preint),
        Self::Editor(Tab::History),
        Self::Editor(Tab::Help),
    ];

    /// The pane's tab title.
    pub fn title(self) -> &'static str {
        match self {
            Self::Viewport => "Viewport",
            Self::Volume => "Volume",
            Self::Histograms => "Histograms",
            Self::Library => "Library",
            Self::Editor(tab) => tab.label(),
        }
    }

    /// What the pane holds, for its tab's tooltip.
    pub fn tooltip(self) -> &'static str {
        match self {
            Self::Viewport => "The live rendering: drag to orbit, Ctrl+drag to window/level the TF",
            Self::Volume => "The volume's size, spacing, type, range and orientation",
            Self::Histograms => "The value histogram and the value × gradient-magnitude histogram",
            Self::Library => "Built-in and saved presets as thumbnails of the current volume",
            Self::Editor(tab) => tab.tooltip(),
        }
    }
}

/// What draws the panes: the workbench, or a test's host.
pub trait PaneHost {
    /// Draws `pane` filling `ui`.
    fn pane_ui(&mut self, ui: &mut egui::Ui, pane: Pane);

    /// The user clicked `pane`'s tab or inside it (keyboard shortcuts then go to it).
    fn pane_focused(&mut self, _pane: Pane) {}
}
