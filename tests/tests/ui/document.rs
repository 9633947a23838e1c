//! egui_kittest tests of the document through the UI: undo/redo buttons and the history list
//! return exact earlier states; presets saved and opened through the File menu round-trip.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use crate::support::{EditorState, click_at, default_size, harness, histograms, tab_title};
use egui_kittest::kittest::Queryable as _;
use voltf::gui::editors::Tab;
use voltf_core::preset::{Preset, PresetFormat};
use voltf_core::tf::{ColorNode, OpacityNode};

type H = egui_kittest::Harness<'static, EditorState>;

fn preset() -> Preset {
    let [lo, hi] = histograms().0.range;
    let mut p = Preset {
        name: "ui test".into(),
        ..Preset::default()
    };
    p.tf1d.opacity = vec![OpacityNode::linear(lo, 0.0), OpacityNode::linear(hi, 0.9)];
    p.tf1d.colors = vec![
        ColorNode {
            x: lo,
            rgb: [0.1, 0.2, 0.9],
        },
        ColorNode {
            x: hi,
            rgb: [0.9, 0.8, 0.1],
        },
    ];
    p
}

/// Three edits through the 1D plot; returns the states after 0, 1, 2 and 3 of them.
fn three_clicks(harness: &mut H) -> Vec<Preset> {
    let mut states = vec![harness.state().doc.preset().clone()];
    let t = harness.state().editors.tf1d.transform().unwrap();
    for f in [0.2, 0.5, 0.8] {
        let p = t.rect.left_top() + egui::vec2(f * t.rect.width(), 0.5 * t.rect.height());
        click_at(harness, p);
        states.push(harness.state().doc.preset().clone());
    }
    states
}

fn click(harness: &mut H, label: &str) {
    harness.get_by_label(label).click();
    harness.run_steps(2);
}

#[test]
fn the_history_list_jumps_to_exact_earlier_states() {
    let mut harness = harness(preset(), default_size());
    let states = three_clicks(&mut harness);
    assert_eq!(harness.state().doc.preset().tf1d.opacity.len(), 5);
    click(&mut harness, tab_title(Tab::History));
    harness.get_by_label("3 steps · unsaved changes");

    click(&mut harness, "initial state");
    assert_eq!(harness.state().doc.preset(), &states[0]);
    click(&mut harness, "add opacity node 2");
    assert_eq!(harness.state().doc.preset(), &states[2]);
    click(&mut harness, "Undo");
    assert_eq!(harness.state().doc.preset(), &states[1]);
    click(&mut harness, "Redo");
    click(&mut harness, "Redo");
    assert_eq!(harness.state().doc.preset(), &states[3]);
    assert!(!harness.state().doc.can_redo());
}

#[test]
fn a_new_edit_after_undo_drops_the_redo_steps() {
    let mut harness = harness(preset(), default_size());
    let states = three_clicks(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().doc.preset(), &states[1]);
    // Ctrl+Y redoes one.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Y);
    harness.run_steps(2);
    assert_eq!(harness.state().doc.preset(), &states[2]);
    harness.get_by_label("+ Gaussian").click();
    harness.run_steps(2);
    assert!(!harness.state().doc.can_redo());
    assert_eq!(
        harness.state().doc.preset().tf1d.opacity,
        states[2].tf1d.opacity
    );
}

fn file_window(harness: &mut H, item: &str, path: &std::path::Path, format: Option<&str>) {
    click(harness, "File");
    click(harness, item);
    // The window keeps the last path typed; start from an empty field.
    harness.state_mut().editors.files.path_text.clear();
    harness.get_by_label("path").click();
    harness.run_steps(1);
    harness
        .get_by_label("path")
        .type_text(&path.display().to_string());
    harness.run_steps(1);
    if let Some(format) = format {
        click(harness, format);
    }
    let verb = if item.starts_with("Open") {
        "Open"
    } else {
        "Save"
    };
    click(harness, verb);
}

#[test]
fn save_and_open_through_the_file_menu_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saved.json");
    let mut harness = harness(preset(), default_size());
    three_clicks(&mut harness);
    let saved = harness.state().doc.preset().clone();
    assert!(harness.state().doc.is_dirty());

    file_window(&mut harness, "Save / export preset as…", &path, None);
    harness.get_by_label("Saved \"ui test\" (native).");
    click(&mut harness, "OK");
    assert!(!harness.state().doc.is_dirty());
    // The file is core's native format and reads back to the same preset.
    let read = voltf_core::preset::files::load(&path, None, None).unwrap();
    assert_eq!(read.preset, saved);

    // Change the document, then open the file again: the saved state comes back, undoably.
    harness.get_by_label("+ Gaussian").click();
    harness.run_steps(2);
    assert_ne!(harness.state().doc.preset(), &saved);
    let changed = harness.state().doc.preset().clone();
    file_window(&mut harness, "Open / import preset…", &path, None);
    assert_eq!(harness.state().doc.preset(), &saved);
    assert!(!harness.state().doc.is_dirty());
    assert_eq!(
        harness.state().doc.undo_descriptions().last(),
        Some("open preset ui test")
    );
    click(&mut harness, "OK");
    harness.state_mut().doc.undo();
    assert_eq!(harness.state().doc.preset(), &changed);
}

#[test]
fn exporting_to_tuvok_reports_what_the_format_drops() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("export.1dt");
    let mut p = preset();
    p.iso.push(voltf_core::tf::IsoSurface {
        value: 0.5,
        front: [1.0; 4],
        back: [1.0; 4],
        enabled: true,
    });
    let mut harness = harness(p, default_size());
    harness.get_by_label("+ Gaussian").click();
    harness.run_steps(2);
    let p = harness.state().doc.preset().clone();
    assert!(harness.state().doc.is_dirty());
    file_window(
        &mut harness,
        "Save / export preset as…",
        &path,
        Some("tuvok-1dt"),
    );
    // Independent check: core's encoder says what a .1dt cannot hold; the window lists each.
    let exported = PresetFormat::Tuvok1dt.encode(&p).unwrap();
    assert!(!exported.dropped.is_empty());
    harness.get_by_label("Not carried over:");
    for note in &exported.dropped {
        harness.get_by_label(&format!("- {note}"));
    }
    assert!(path.exists());
    assert!(
        harness.state().doc.is_dirty(),
        "an export is not a save of the document"
    );
}

#[test]
fn opening_a_broken_file_shows_the_error_and_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.json");
    std::fs::write(&path, "{\"format\": \"voltf-preset\", ").unwrap();
    let mut harness = harness(preset(), default_size());
    let before = harness.state().doc.preset().clone();
    file_window(&mut harness, "Open / import preset…", &path, None);
    harness.get_by_label_contains("broken.json");
    assert_eq!(harness.state().doc.preset(), &before);
    assert!(!harness.state().doc.can_undo());
}
