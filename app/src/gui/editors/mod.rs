//! The editing side of the workbench: the 1D and 2D TF editors, the iso-surface table, the
//! pre-integration table, the history and the help over one [`Document`], each drawn as a pane
//! of the workbench's dock ([`panes`]); the workbench renders whatever the document holds.

use voltf_core::histogram::Histogram1d;
use voltf_core::histogram::boundary::BoundaryStats;

pub mod iso;
pub mod panes;
pub mod preint;
pub mod shared;
pub mod tf1d;
pub mod tf2d;

pub use preint::{PreintPanel, TableInfo};
use tf1d::Tf1dEditor;
use tf2d::Tf2dEditor;

use super::document::Document;
use super::panels::preset_files::PresetFiles;

/// The editors, each a pane of the workbench's dock.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Tab {
    /// The 1D TF over the value histogram.
    #[default]
    Tf1d,
    /// The 2D TF over the value × |∇| histogram.
    Tf2d,
    /// The iso-surface table.
    Iso,
    /// The pre-integrated table.
    Preint,
    /// The undo history.
    History,
    /// Keyboard shortcuts.
    Help,
}

impl Tab {
    /// Every tab, in display order.
    pub const ALL: [Self; 6] = [
        Self::Tf1d,
        Self::Tf2d,
        Self::Iso,
        Self::Preint,
        Self::History,
        Self::Help,
    ];
}

/// The state of the editors (selection, zoom, focus); the edited data lives in the
/// [`Document`].
#[derive(Default)]
pub struct Editors {
    /// The editor last clicked (the Delete key removes its selection).
    pub tab: Tab,
    /// The 1D TF editor.
    pub tf1d: Tf1dEditor,
    /// The 2D TF editor.
    pub tf2d: Tf2dEditor,
    /// The pre-integration panel.
    pub preint: PreintPanel,
    /// Open, save, import and export.
    pub files: PresetFiles,
}

/// What the editors draw over: the volume's histograms, its boundary statistics (for the
/// suggestions) and the current pre-integrated table (for the preview).
pub struct EditorInputs<'a> {
    /// The value histogram.
    pub histogram_1d: &'a Histogram1d,
    /// The histogram of the TF the 1D editor edits: `histogram_1d`, or the channel's when it
    /// edits a channel of a multi-channel image.
    pub tf1d_histogram: &'a Histogram1d,
    /// The planes of the TF the 2D editor edits (the volume's value × |∇| and value × f″
    /// histograms, or a channel's).
    pub tf2d: tf2d::AxisHistograms<'a>,
    /// The boundary statistics, once computed.
    pub boundary: Option<&'a BoundaryStats>,
    /// The pre-integrated table.
    pub table: TableInfo<'a>,
}

impl Editors {
    /// Once per frame before any editor pane: ends a gesture (a drag of a handle or of a
    /// number) when the pointer is released and no text field has the focus.
    pub fn begin_frame(&mut self, ctx: &egui::Context, doc: &mut Document) {
        // Typing in a text field (a label's or a channel's name) is one gesture until the
        // field loses focus: one undo step per name, not per keystroke.
        if doc.in_gesture() && !ctx.input(|i| i.pointer.any_down()) && !ctx.text_edit_focused() {
            doc.end_gesture();
        }
    }

    /// The preset file windows (open, save); call after the menu that opens them, so a window
    /// appears in the frame its item was clicked.
    pub fn windows_ui(&mut self, ctx: &egui::Context, doc: &mut Document) {
        self.files.windows_ui(ctx, doc);
    }

    /// Handles the editors' keyboard shortcuts (undo, redo, delete the selection). Call once per
    /// frame before drawing; shortcuts are left to a focused text field.
    pub fn handle_shortcuts(&mut self, ctx: &egui::Context, doc: &mut Document) {
        if ctx.text_edit_focused() {
            return;
        }
        let (redo, undo, delete) = ctx.input_mut(|i| {
            use egui::{Key, KeyboardShortcut, Modifiers};
            // Ctrl+Shift+Z first: Ctrl+Z matches it too (shift is not required to be up).
            let redo = i.consume_shortcut(&KeyboardShortcut::new(
                Modifiers::COMMAND | Modifiers::SHIFT,
                Key::Z,
            )) || i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Y));
            let undo = i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z));
            let delete = i.consume_key(Modifiers::NONE, Key::Delete)
                || i.consume_key(Modifiers::NONE, Key::Backspace);
            (redo, undo, delete)
        });
        if delete {
            match self.tab {
                Tab::Tf1d => {
                    self.tf1d.delete_selection(doc);
                }
                Tab::Tf2d => {
                    self.tf2d.delete_selection(doc);
                }
                Tab::Iso | Tab::Preint | Tab::History | Tab::Help => {}
            }
        }
        if redo {
            doc.redo();
        }
        if undo {
            doc.undo();
        }
    }

    /// The preset items of the File menu (open, save, import, export).
    pub fn menu_ui(&mut self, ui: &mut egui::Ui, doc: &mut Document) {
        self.files.menu_ui(ui, doc);
        ui.separator();
        if ui
            .add_enabled(doc.can_undo(), egui::Button::new("Undo"))
            .on_hover_text("Ctrl+Z")
            .clicked()
        {
            doc.undo();
            ui.close();
        }
        if ui
            .add_enabled(doc.can_redo(), egui::Button::new("Redo"))
            .on_hover_text("Ctrl+Shift+Z")
            .clicked()
        {
            doc.redo();
            ui.close();
        }
    }
}
