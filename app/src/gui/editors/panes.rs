//! The editors' panes, one [`PaneView`] each: the 1D and 2D TFs, the iso-surface table, the
//! pre-integrated table, the history and the help. Any host that lends the editors, the
//! document and what they draw over ([`EditorHost`]) shows them: the workbench, or a test's.

use super::{EditorInputs, Editors, Tab, iso};
use crate::gui::document::Document;
use crate::gui::pane_view::PaneView;
use crate::gui::panels::{help, history};

/// What the editor panes draw from and edit.
pub struct EditorParts<'a> {
    /// The editors' state.
    pub editors: &'a mut Editors,
    /// The edited document.
    pub doc: &'a mut Document,
    /// The histograms and tables they draw over; `None` without a volume.
    pub inputs: Option<EditorInputs<'a>>,
}

/// A host of the editor panes.
pub trait EditorHost {
    /// The editors, the document and the inputs, borrowed for one pane.
    fn editor_parts(&mut self) -> EditorParts<'_>;
}

/// The pane view of `tab`.
pub fn view<H: EditorHost + 'static>(tab: Tab) -> &'static dyn PaneView<H> {
    match tab {
        Tab::Tf1d => &Tf1dPane,
        Tab::Tf2d => &Tf2dPane,
        Tab::Iso => &IsoPane,
        Tab::Preint => &PreintPane,
        Tab::History => &HistoryPane,
        Tab::Help => &HelpPane,
    }
}

/// Draws `add` scrolling in `ui` (salted by `title`), with the editor `tab` focused on click;
/// without inputs (no volume) only a hint, unless the pane needs none.
fn editor_ui(
    ui: &mut egui::Ui,
    title: &str,
    parts: EditorParts<'_>,
    needs_volume: bool,
    add: impl FnOnce(&mut egui::Ui, &mut Editors, &mut Document, Option<&EditorInputs<'_>>),
) {
    if needs_volume && parts.inputs.is_none() {
        ui.label("Open a volume to edit its transfer function.");
        return;
    }
    let EditorParts {
        editors,
        doc,
        inputs,
    } = parts;
    egui::ScrollArea::vertical()
        .id_salt(title)
        .auto_shrink([false, false])
        .show(ui, |ui| add(ui, editors, doc, inputs.as_ref()));
}

/// Makes the editor `tab` the one keyboard shortcuts go to.
fn focus<H: EditorHost>(host: &mut H, tab: Tab) {
    host.editor_parts().editors.tab = tab;
}

/// Declares a unit type for an editor pane with its tab, title and tooltip; `$draw` draws it
/// from `(ui, editors, doc, inputs)`, `inputs` present when `$needs_volume`.
macro_rules! editor_pane {
    ($(#[$doc:meta])* $name:ident, $tab:expr, $title:literal, $tooltip:literal, $needs_volume:literal,
     $draw:expr) => {
        $(#[$doc])*
        pub struct $name;

        impl<H: EditorHost> PaneView<H> for $name {
            fn title(&self) -> &'static str {
                $title
            }

            fn tooltip(&self) -> &'static str {
                $tooltip
            }

            fn ui(&self, ui: &mut egui::Ui, host: &mut H) {
                editor_ui(ui, $title, host.editor_parts(), $needs_volume, $draw);
            }

            fn focused(&self, host: &mut H) {
                focus(host, $tab);
            }
        }
    };
}

editor_pane!(
    /// The 1D TF over the value histogram.
    Tf1dPane,
    Tab::Tf1d,
    "1D TF",
    "Opacity nodes, colour stops and Gaussians over the value histogram",
    true,
    |ui, editors, doc, inputs| {
        if let Some(inputs) = inputs {
            editors
                .tf1d
                .ui(ui, doc, inputs.tf1d_histogram, inputs.boundary);
        }
    }
);

editor_pane!(
    /// The 2D TF over the value × |∇| (or value × f″) histogram.
    Tf2dPane,
    Tab::Tf2d,
    "2D TF",
    "Widgets over the value × gradient-magnitude histogram",
    true,
    |ui, editors, doc, inputs| {
        if let Some(inputs) = inputs {
            editors.tf2d.pane_height = Some(ui.available_height());
            let target = editors.tf1d.target;
            editors
                .tf2d
                .ui(ui, doc, target, &inputs.tf2d, inputs.boundary);
        }
    }
);

editor_pane!(
    /// The iso-surface table.
    IsoPane,
    Tab::Iso,
    "Iso",
    "Iso-surfaces: value, front and back colour",
    true,
    |ui, _editors, doc, inputs| {
        if let Some(inputs) = inputs {
            iso::iso_table_ui(ui, doc, inputs.histogram_1d);
        }
    }
);

editor_pane!(
    /// The pre-integrated table: mode, size, timing and preview.
    PreintPane,
    Tab::Preint,
    "Pre-integration",
    "The pre-integrated table: mode, size, timing",
    true,
    |ui, editors, doc, inputs| {
        if let Some(inputs) = inputs {
            editors.preint.ui(ui, doc, &inputs.table);
        }
    }
);

editor_pane!(
    /// The undo history, every edit a named step.
    HistoryPane,
    Tab::History,
    "History",
    "Every edit as a named step; click to jump",
    false,
    |ui, _editors, doc, _inputs| history::history_panel_ui(ui, doc)
);

editor_pane!(
    /// Keyboard shortcuts and mouse gestures.
    HelpPane,
    Tab::Help,
    "Help",
    "Keyboard shortcuts and mouse gestures",
    false,
    |ui, _editors, _doc, _inputs| help::help_panel_ui(ui)
);
