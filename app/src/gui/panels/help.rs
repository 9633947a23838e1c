//! The keyboard shortcuts and mouse gestures of the editors.

/// Every shortcut the editors handle, as (keys, what it does).
pub const SHORTCUTS: [(&str, &str); 10] = [
    ("Ctrl+Z", "undo"),
    ("Ctrl+Shift+Z, Ctrl+Y", "redo"),
    (
        "Delete, Backspace",
        "remove the selected node, stop, Gaussian or widget",
    ),
    ("Click on the 1D plot", "add an opacity node there"),
    ("Drag a handle", "move it (one undo step per drag)"),
    ("Right-click a handle", "menu: remove it"),
    (
        "Click on the colour bar",
        "add a colour stop (colour taken from the TF there)",
    ),
    (
        "Scroll on the 1D plot",
        "zoom the value axis around the pointer",
    ),
    (
        "Drag empty space on the 1D plot",
        "pan the value axis (also middle-drag, Shift+drag)",
    ),
    (
        "Double-click on a plot",
        "reset the view to the full value range",
    ),
];

/// Draws the shortcut table.
pub fn help_panel_ui(ui: &mut egui::Ui) {
    ui.heading("Keyboard and mouse");
    // One wrapping line per shortcut, so the list fits a narrow side panel.
    for (keys, what) in SHORTCUTS {
        ui.horizontal_wrapped(|ui| {
            ui.strong(keys);
            ui.label(what);
        });
    }
    ui.separator();
    ui.label(
        "Every change is one named step in the History tab; a drag is one step. Edits show in \
         the viewport at once.",
    );
}
