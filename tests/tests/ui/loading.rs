//! `egui_kittest` tests of the workbench window: opening a volume in the background shows its
//! metadata and histograms; a bad path shows an error instead of panicking.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::Workbench;

fn harness() -> Harness<'static, Workbench> {
    Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_ui_state(
            |ui, workbench: &mut Workbench| workbench.ui(ui),
            Workbench::default(),
        )
}

/// Steps the UI until the background load finishes (loading is asynchronous by design).
fn wait_idle(harness: &mut Harness<'_, Workbench>) {
    let start = Instant::now();
    while harness.state().is_busy() {
        assert!(
            start.elapsed() < Duration::from_mins(2),
            "load did not finish"
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    harness.run_steps(3);
}

#[test]
fn opening_a_sample_shows_its_metadata() {
    let mut harness = harness();
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, "sample:phantom?size=24");
    assert!(harness.state().is_busy(), "loading runs in the background");
    wait_idle(&mut harness);

    let loaded = harness.state().loaded().expect("the sample loaded");
    assert_eq!(loaded.volume.dims(), [24, 24, 24]);
    let total: u64 = loaded.histogram_1d.counts.iter().sum();
    assert_eq!(total, 24 * 24 * 24);
    harness.get_by_label("24 × 24 × 24 voxels");
    harness.get_by_label("Value histogram");
    harness.get_by_label("Value × gradient magnitude");
    harness.get_by_label_contains("Loaded sample:phantom");

    // "Zoom to data" is a toggle the plots follow.
    assert!(!harness.state().zoom_to_data());
    harness.get_by_label("zoom to data").click();
    harness.run_steps(2);
    assert!(harness.state().zoom_to_data());
}

#[test]
fn a_bad_path_shows_an_error() {
    let mut harness = harness();
    harness.run();
    harness.state_mut().volume_text = "/no/such/volume.nrrd".to_owned();
    harness.get_by_label("Open").click();
    harness.run_steps(2);
    wait_idle(&mut harness);
    let error = harness.state().error().expect("an error is shown");
    assert!(error.contains("/no/such/volume.nrrd"), "{error}");
    harness.get_by_label_contains("cannot read");
    assert!(harness.state().loaded().is_none());
}

#[test]
fn a_volume_that_fails_to_load_keeps_the_current_one() {
    let mut harness = harness();
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, "sample:phantom?size=24");
    wait_idle(&mut harness);
    harness
        .state_mut()
        .doc
        .edit("opacity", |p| p.tf1d.opacity.truncate(1));
    let preset_before = harness.state().doc.preset().clone();

    // A real file whose header lies (a two-byte type without `endian`): refused.
    let bad = voltf_tests::data::test_file("hostile/nrrd-short-without-endian.nrrd");
    harness.state_mut().open(&ctx, &bad.to_string_lossy());
    wait_idle(&mut harness);

    let error = harness.state().error().expect("the error is shown");
    assert!(error.contains("nrrd-short-without-endian.nrrd"), "{error}");
    assert!(error.contains("endian"), "{error}");
    let loaded = harness.state().loaded().expect("the volume is kept");
    assert_eq!(loaded.source, "sample:phantom?size=24");
    assert_eq!(loaded.volume.dims(), [24, 24, 24]);
    assert_eq!(
        harness.state().doc.preset(),
        &preset_before,
        "the edits are kept"
    );
    assert!(harness.state().doc.is_dirty());
    harness.get_by_label("24 × 24 × 24 voxels");
}
