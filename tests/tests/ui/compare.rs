//! Compare mode: two techniques side by side at one camera, and the difference of the two with
//! its RMSE (computed with read-back in the background), against a hand computation.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::WorkbenchApp;
use voltf::gui::workbench::compare::{Compare, compare_images};
use voltf_render::{Image, Technique};
use voltf_tests::gpu::test_gpu;

#[test]
fn rmse_and_difference_image_match_a_hand_computation() {
    // 2 × 1 pixels: the first differs by (51, 0, 0) levels, the second not at all.
    let a = Image {
        size: [2, 1],
        rgba8: vec![100, 10, 10, 255, 7, 7, 7, 255],
    };
    let b = Image {
        size: [2, 1],
        rgba8: vec![49, 10, 10, 255, 7, 7, 7, 255],
    };
    let d = compare_images(&a, &b);
    // RMSE over 6 channel values: sqrt((51/255)² / 6) = 0.2 / sqrt(6).
    let expected = 0.2 / 6.0_f64.sqrt();
    assert!((d.rmse - expected).abs() < 1e-6, "{} vs {expected}", d.rmse);
    // Gain 4: 0.2 × 4 = 0.8 → 204.
    assert_eq!(d.image.pixels[0], egui::Color32::from_rgb(204, 0, 0));
    assert_eq!(d.image.pixels[1], egui::Color32::from_rgb(0, 0, 0));
    assert_eq!(compare_images(&a, &a).rmse, 0.0);
}

/// The workbench on hydrogen 32³ in `compare`, drawn until the difference (off the critical
/// path) and the table strip have come back.
fn compared(compare: Compare) -> Harness<'static, WorkbenchApp> {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 700.0))
        .wgpu()
        .build_eframe(|cc| WorkbenchApp::with_session(cc, "sample:hydrogen?size=32", None));
    let start = Instant::now();
    while harness.state().workbench.loaded().is_none() {
        assert!(
            start.elapsed() < Duration::from_mins(2),
            "load did not finish"
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    harness.state_mut().workbench.compare = Some(compare);
    let start = Instant::now();
    loop {
        harness.render().unwrap();
        harness.step();
        let c = harness.state().workbench.compare.as_ref().unwrap();
        assert!(c.difference_error.is_none(), "{:?}", c.difference_error);
        if c.difference.is_some() && c.tables.pair.is_some() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_mins(3),
            "no difference was computed"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    harness
}

#[test]
fn compare_mode_draws_both_techniques_and_their_difference() {
    if test_gpu("compare_mode_draws_both_techniques_and_their_difference").is_none() {
        return;
    }
    let mut compare = Compare::default();
    compare.techniques = vec![Technique::Post, Technique::Pre];
    let harness = compared(compare);
    let wb = &harness.state().workbench;
    let c = wb.compare.as_ref().unwrap();
    for (i, technique) in [Technique::Post, Technique::Pre].into_iter().enumerate() {
        let report = c.viewports[i].report();
        assert!(report.error.is_none(), "view {i}: {:?}", report.error);
        assert_eq!(report.technique, Some(technique), "view {i}");
        assert_eq!(c.viewports[i].camera, wb.viewport.camera);
    }
    // Post- and pre-classification differ, but not wildly, on this smooth sample.
    let rmse = c.difference.as_ref().unwrap().rmse;
    assert!(rmse > 1e-4 && rmse < 0.5, "RMSE {rmse}");

    // The table strip: exact and fast for the frame's step, as the core computes them.
    let pair = c.tables.pair.as_ref().unwrap();
    let step = voltf_render::step_len_world(wb.doc.preset(), &wb.loaded().unwrap().volume);
    for (table, mode) in pair.tables.iter().zip([
        voltf_core::preset::PreintegrationMode::Exact,
        voltf_core::preset::PreintegrationMode::Fast,
    ]) {
        assert_eq!(table.params.mode, mode);
        assert_eq!(table.params.step_len_world, step);
    }
    let max = pair.tables[0]
        .rgba
        .iter()
        .zip(&pair.tables[1].rgba)
        .flat_map(|(a, b)| (0..4).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0_f32, f32::max);
    assert_eq!(pair.max_difference, max);
    assert!(max > 0.0, "the fast approximation differs somewhere");
}

#[test]
fn compare_mode_puts_shadows_off_and_on_side_by_side() {
    if test_gpu("compare_mode_puts_shadows_off_and_on_side_by_side").is_none() {
        return;
    }
    // The same technique twice: unlit, then with shadows and ambient occlusion.
    let mut compare = Compare::default();
    compare.techniques = vec![Technique::Post, Technique::Post];
    compare.lighting = vec![Some(false), Some(true), None];
    let harness = compared(compare);
    let c = harness.state().workbench.compare.as_ref().unwrap();
    for view in &c.viewports[..2] {
        let report = view.report();
        assert!(report.error.is_none(), "{:?}", report.error);
    }
    // The lighting is all that differs, and it shows.
    let rmse = c.difference.as_ref().unwrap().rmse;
    assert!(rmse > 1e-3, "shadows off and on differ by RMSE {rmse}");
    assert!(
        harness
            .query_all_by_label_contains("unlit")
            .next()
            .is_some()
    );
}
