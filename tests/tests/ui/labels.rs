//! The labels pane in the workbench: a label map nibabel wrote for the real CT opens on a job
//! thread, its labels get one style each (one undo step), the pane's checkbox hides a label
//! (one undo step, undone exactly), the viewport's scene carries the map and the preset's
//! styles (compare mode's columns too), and closing the map takes it out of the scene.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::Workbench;

use super::support::wait_until;

#[test]
fn a_label_map_opens_into_the_labels_pane_and_its_edits_undo() {
    let config = tempfile::tempdir().unwrap();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 860.0))
        .build_ui_state(
            |ui, workbench: &mut Workbench| workbench.ui(ui),
            Workbench::default(),
        );
    harness
        .state_mut()
        .start_session(Some(config.path().join("session.json")));
    let ct = voltf_tests::data::test_file("ct-head-headsq.nrrd");
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, ct.to_str().unwrap());
    wait_until(&mut harness, "loading", |wb| {
        !wb.is_busy() && wb.loaded().is_some()
    });
    let labels = voltf_tests::data::test_data().join("labels/ct-head-labels.nii.gz");
    harness
        .state_mut()
        .open_label_map(&ctx, labels.to_str().unwrap());
    wait_until(&mut harness, "the label map", |wb| {
        wb.label_map_name().is_some()
    });
    let styled: Vec<u32> = harness
        .state()
        .doc
        .preset()
        .labels
        .iter()
        .map(|s| s.label)
        .collect();
    assert_eq!(styled, [1, 2], "one style per label of the map");
    // The scene draws the map with the preset's styles.
    harness.run_steps(2);
    let tables = harness.state().scene.tables().clone();
    assert_eq!(tables.labels.as_ref().unwrap().value.present(), [1, 2]);
    assert_eq!(
        *tables.label_styles.unwrap().value,
        harness.state().doc.preset().labels
    );

    // The pane hides label 1: one undo step, undone exactly.
    harness.get_by_label("Labels").click();
    harness.run_steps(2);
    let before = harness.state().doc.preset().clone();
    harness.get_by_label("label 1 visible").click();
    harness.run_steps(2);
    assert!(!harness.state().doc.preset().labels[0].visible);
    assert!(harness.state().doc.preset().labels[1].visible);
    harness.state_mut().doc.undo();
    assert_eq!(harness.state().doc.preset(), &before);

    // Typing a name is one undo step, however many keystrokes.
    let steps = harness.state().doc.undo_descriptions().count();
    harness.get_by_label("label 2 name").focus();
    harness.run_steps(2);
    for ch in ["s", "k", "u", "l", "l"] {
        harness.get_by_label("label 2 name").type_text(ch);
        harness.run_steps(2);
    }
    harness.key_press(egui::Key::Tab);
    harness.run_steps(3);
    let named = harness.state().doc.preset().labels[1].name.clone();
    assert!(named.ends_with("skull"), "{named:?}");
    assert_eq!(harness.state().doc.undo_descriptions().count(), steps + 1);
    harness.state_mut().doc.undo();
    assert_eq!(
        harness.state().doc.preset(),
        &before,
        "the name undone at once"
    );

    // Compare mode's columns draw the same map.
    harness.state_mut().compare = Some(voltf::gui::workbench::compare::Compare::default());
    harness.run_steps(3);
    let compare = harness.state().compare.as_ref().unwrap();
    let main_map = harness.state().scene.shared_label_map().unwrap();
    for scene in &compare.scenes {
        let theirs = scene.shared_label_map().unwrap();
        assert!(
            std::sync::Arc::ptr_eq(&theirs, &main_map),
            "a column without the map"
        );
    }
    harness.state_mut().compare = None;

    // Closed: the scene draws no map; the styles stay in the preset.
    harness.state_mut().close_label_map();
    harness.run_steps(2);
    assert!(harness.state().scene.tables().labels.is_none());
    assert_eq!(harness.state().doc.preset().labels.len(), 2);
}

/// In the real app on the GPU: with the label map drawn (its surfaces alone), a plain click on
/// the viewport selects the label whose surface is under the pointer — the label the CPU map
/// (read here from the file) holds at the probed point — and the Labels pane comes to front.
#[test]
fn a_click_on_a_label_surface_selects_that_label() {
    use super::app_support::{app, step_until, wait_ready};
    use egui::{Event, Modifiers, PointerButton};

    let ct: &'static str = Box::leak(
        voltf_tests::data::test_file("ct-head-headsq.nrrd")
            .to_string_lossy()
            .into_owned()
            .into_boxed_str(),
    );
    let Some(mut harness) = app(ct, "a_click_on_a_label_surface_selects_that_label") else {
        return;
    };
    wait_ready(&mut harness);
    let path = voltf_tests::data::test_data().join("labels/ct-head-labels.nii.gz");
    let ctx = harness.ctx.clone();
    harness
        .state_mut()
        .workbench
        .open_label_map(&ctx, path.to_str().unwrap());
    step_until(&mut harness, "the label map", |app| {
        app.workbench.label_map_name().is_some()
    });
    // The surfaces alone: the CT's TF transparent.
    harness.state_mut().workbench.doc.edit("no TF", |p| {
        p.tf1d.opacity.clear();
        p.tf1d.gaussians.clear();
    });
    harness.run_steps(2);
    wait_ready(&mut harness);
    assert_eq!(harness.state().workbench.selected_label(), None);

    let centre = harness
        .state()
        .workbench
        .viewport
        .last_rect
        .unwrap()
        .center();
    harness.hover_at(centre);
    step_until(&mut harness, "the probe", |app| {
        app.workbench.viewport.probing.hit.is_some()
    });
    let hit = harness.state().workbench.viewport.probing.hit.unwrap();
    for pressed in [true, false] {
        harness.event(Event::PointerButton {
            pos: centre,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
        harness.step();
    }
    step_until(&mut harness, "the label picked", |app| {
        app.workbench.selected_label().is_some()
    });
    harness.run_steps(2);
    let progress = voltf_core::Progress::new();
    let file = voltf_core::io::load(
        path.to_str().unwrap(),
        &voltf_core::io::LoadOptions::default(),
        &progress,
    )
    .unwrap();
    let map = voltf_core::labels::LabelMap::from_volume(&file).unwrap();
    let expected = map.label_near(hit.voxel).map(u32::from);
    assert!(expected.is_some(), "the probe lies on a label: {hit:?}");
    assert_eq!(harness.state().workbench.selected_label(), expected);
    assert!(
        harness
            .state()
            .workbench
            .dock
            .is_shown(voltf::gui::dock::Pane::Labels),
        "the Labels pane comes to front"
    );
}
