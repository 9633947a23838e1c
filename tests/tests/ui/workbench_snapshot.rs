//! A whole-window snapshot of the workbench on the phantom sample with its default preset: menu,
//! volume toolbar, info panel with histograms, the live GPU viewport (pre-integrated), the
//! editors panel and the status line. The README shows this PNG as its screenshot. Rendered by
//! egui_kittest's wgpu renderer on lavapipe; thresholds in `voltf_tests::snapshot`; regenerate
//! with `UPDATE_SNAPSHOTS=1` and look at the PNG before committing it.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use voltf::gui::WorkbenchApp;
use voltf_render::TableState;
use voltf_render::Technique;

#[test]
fn workbench_window_snapshot() {
    if !voltf_tests::snapshot::available("workbench_window_snapshot") {
        return;
    }
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 860.0))
        .wgpu()
        .build_eframe(|cc| {
            let mut app = WorkbenchApp::with_session(cc, "sample:phantom?size=64", None);
            // Reproducible pixels: full resolution always, each frame whole, no timings on
            // screen.
            app.workbench.viewport.adaptive_resolution = false;
            app.workbench.viewport.progressive = false;
            app.workbench.viewport.show_timings = false;
            app
        });
    let start = Instant::now();
    loop {
        harness.step();
        let wb = &harness.state().workbench;
        if !wb.is_busy()
            && wb.loaded().is_some()
            && matches!(wb.scene.table_state, TableState::Ready { .. })
        {
            break;
        }
        assert!(wb.error().is_none(), "{:?}", wb.error());
        assert!(start.elapsed() < Duration::from_mins(3), "not ready");
        std::thread::sleep(Duration::from_millis(10));
    }
    harness.run_steps(3);
    // Two renders: the first uploads and draws the frame, the second shows it settled.
    harness.render().unwrap();
    let report = harness.state().workbench.viewport.report();
    assert!(report.error.is_none(), "{:?}", report.error);
    assert_eq!(report.technique, Some(Technique::Preintegrated));
    voltf_tests::snapshot!(harness, "workbench");
}
