//! The undo history as a list of named steps; clicking a step jumps to the state after it.

use crate::gui::document::Document;

/// Draws the history of `doc`: "initial state", then every undoable step (oldest first), the
/// current one highlighted, then the redoable steps greyed. Clicking a row undoes or redoes up
/// to it (each jump is itself undo/redo, so nothing is lost).
pub fn history_panel_ui(ui: &mut egui::Ui, doc: &mut Document) {
    let done: Vec<String> = doc.undo_descriptions().map(str::to_owned).collect();
    let undone: Vec<String> = doc.redo_descriptions().map(str::to_owned).collect();
    ui.horizontal(|ui| {
        if ui
            .add_enabled(doc.can_undo(), egui::Button::new("Undo"))
            .on_hover_text("Undo the last step (Ctrl+Z)")
            .clicked()
        {
            doc.undo();
        }
        if ui
            .add_enabled(doc.can_redo(), egui::Button::new("Redo"))
            .on_hover_text("Redo the step undone last (Ctrl+Shift+Z or Ctrl+Y)")
            .clicked()
        {
            doc.redo();
        }
        ui.label(format!(
            "{} step{}{}",
            done.len(),
            if done.len() == 1 { "" } else { "s" },
            if doc.is_dirty() {
                " · unsaved changes"
            } else {
                ""
            }
        ));
    });
    ui.separator();
    // Position k in this list is the state after k steps; `done.len()` is the current state.
    let current = done.len();
    let mut target = None;
    egui::ScrollArea::vertical()
        .auto_shrink([false, true])
        .show(ui, |ui| {
            let rows = std::iter::once("initial state")
                .chain(done.iter().map(String::as_str))
                .chain(undone.iter().map(String::as_str));
            for (position, description) in rows.enumerate() {
                let text = if position > current {
                    egui::RichText::new(description).weak()
                } else {
                    egui::RichText::new(description)
                };
                let response = ui
                    .selectable_label(position == current, text)
                    .on_hover_text("Jump to the state after this step");
                if response.clicked() {
                    target = Some(position);
                }
            }
        });
    if let Some(target) = target {
        jump_to(doc, current, target);
    }
}

/// Undoes or redoes from history position `current` to `target`.
pub fn jump_to(doc: &mut Document, current: usize, target: usize) {
    if target < current {
        for _ in target..current {
            if !doc.undo() {
                break;
            }
        }
    } else {
        for _ in current..target {
            if !doc.redo() {
                break;
            }
        }
    }
}
