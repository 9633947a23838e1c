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
