//! The trait of a pane's view, which the dock draws and each pane implements (the dock's
//! [`PaneHost`](crate::gui::dock::PaneHost) says which view draws which pane).

/// A pane's view: what its tab is called and how it draws from its host, as egui_demo_lib's
/// demos implement `Demo` and `View`. The state a pane shows lives in the host's parts that use
/// it (the editors, the library, the viewport), so a view holds none: each is a unit type, and
/// the host's [`PaneHost::view`](crate::gui::dock::PaneHost::view) is the one place that says which type draws which [`Pane`](crate::gui::dock::Pane).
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
