//! The panes of the workbench window, the trait each pane's view implements and the trait of
//! the host that registers the views.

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
}

/// A pane's view: what its tab is called and how it draws from its host, as egui_demo_lib's
/// demos implement `Demo` and `View`. The state a pane shows lives in the host's parts that use
/// it (the editors, the library, the viewport), so a view holds none: each is a unit type, and
/// the host's [`PaneHost::view`] is the one place that says which type draws which [`Pane`].
pub trait PaneView<H> {
    /// The tab's title.
    fn title(&self) -> &'static str;

    /// What the pane holds, for its tab's tooltip.
    fn tooltip(&self) -> &'static str;

    /// Draws the pane filling `ui`.
    fn ui(&self, ui: &mut egui::Ui, host: &mut H);

    /// The user clicked the pane's tab or inside it (keyboard shortcuts then go to it).
    fn focused(&self, _host: &mut H) {}
}

/// What the dock draws the panes of: the workbench, or a test's host.
pub trait PaneHost: Sized + 'static {
    /// Whether each pane is drawn in a central panel's frame (the window's margins and fill).
    const FRAMED: bool = false;

    /// The view that draws `pane`: the host's registry of panes (`None`: the host shows no
    /// such pane).
    fn view(pane: Pane) -> Option<&'static dyn PaneView<Self>>;
}
