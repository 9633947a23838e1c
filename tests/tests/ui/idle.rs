//! Idle means idle: once the real app (wgpu harness) has loaded a volume, drawn it and
//! settled, it asks egui for no repaint at all (neither now nor after a delay) and a pass that
//! runs anyway — a stray event, as a window gets — draws no new viewport frame. Checked for the
//! default preset, for a heavy view (2D TF, shading, shadows and ambient occlusion) and for a
//! path-traced view once it has its paths.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use voltf::gui::WorkbenchApp;
use voltf_core::preset::{AreaLight, PathTracing, Technique};

use crate::app_support::{app_sized, step_until};

/// The window: what idles does not depend on its size, the time to converge does.
const WINDOW: egui::Vec2 = egui::vec2(900.0, 600.0);

/// Steps as a window would (a pass, a frame, a little time) while the app asks for repaints;
/// the time it took to stop asking.
fn run_until_idle(harness: &mut Harness<'_, WorkbenchApp>, what: &str) -> Duration {
    let start = Instant::now();
    let mut passes = 0;
    while harness.ctx.has_requested_repaint() {
        harness.step();
        harness.render().expect("the wgpu harness renders");
        std::thread::sleep(Duration::from_millis(20));
        passes += 1;
        assert!(
            start.elapsed() < Duration::from_mins(2),
            "{what}: still asking for repaints after {passes} passes ({:?})",
            harness.ctx.repaint_causes()
        );
    }
    start.elapsed()
}

/// Once idle, ten more passes half a second apart draw no frame and ask for nothing.
fn assert_stays_idle(harness: &mut Harness<'_, WorkbenchApp>, what: &str) {
    let frames = harness.state().workbench.viewport.report().frames;
    for _ in 0..10 {
        std::thread::sleep(Duration::from_millis(50));
        harness.step();
        harness.render().expect("the wgpu harness renders");
    }
    let after = harness.state().workbench.viewport.report().frames;
    assert_eq!(
        after,
        frames,
        "{what}: {} frames drawn while still",
        after - frames
    );
    assert!(
        !harness.ctx.has_requested_repaint(),
        "{what}: a repaint asked for while still ({:?})",
        harness.ctx.repaint_causes()
    );
}

#[test]
fn a_still_workbench_draws_nothing_and_asks_for_nothing() {
    let Some(mut harness) = app_sized("sample:phantom?size=40", "idle", WINDOW) else {
        return;
    };
    step_until(&mut harness, "the volume", |app| {
        !app.workbench.is_busy() && app.workbench.loaded().is_some()
    });
    let took = run_until_idle(&mut harness, "the default preset");
    assert!(harness.state().workbench.viewport.report().frames > 0);
    assert_stays_idle(&mut harness, "the default preset");
    eprintln!(
        "idle: the default preset settled in {:.1} s",
        took.as_secs_f64()
    );

    let wb = &mut harness.state_mut().workbench;
    wb.doc.edit("heavy view", |p| {
        p.render.technique = Technique::Tf2d;
        let s = &mut p.render.shading;
        s.enabled = true;
        s.shadows.enabled = true;
        s.ambient_occlusion.enabled = true;
    });
    let frames = harness.state().workbench.viewport.report().frames;
    harness.step();
    let took = run_until_idle(&mut harness, "the heavy view");
    assert!(
        harness.state().workbench.viewport.report().frames > frames,
        "the edit drew no frame"
    );
    assert_stays_idle(&mut harness, "the heavy view");
    eprintln!(
        "idle: the heavy view settled in {:.1} s",
        took.as_secs_f64()
    );

    // Path traced: passes until the paths per pixel are in, then nothing.
    let wb = &mut harness.state_mut().workbench;
    wb.doc.edit("path traced", |p| {
        p.render.path_tracing = PathTracing {
            enabled: true,
            samples: 2,
            bounces: 2,
            light: AreaLight {
                enabled: true,
                ..AreaLight::default()
            },
        };
    });
    let frames = harness.state().workbench.viewport.report().frames;
    harness.step();
    let took = run_until_idle(&mut harness, "the path-traced view");
    let report = harness.state().workbench.viewport.report();
    assert!(report.frames > frames, "path tracing drew no frame");
    assert!(report.error.is_none(), "{:?}", report.error);
    assert_eq!(report.path_samples, Some([2, 2]));
    assert_stays_idle(&mut harness, "the path-traced view");
    eprintln!(
        "idle: the path-traced view converged in {:.1} s",
        took.as_secs_f64()
    );
}

/// A bricked image (an OME-Zarr larger than the workbench's budget) path-traced in the
/// viewport: the passes bring the pool's bricks in, an arrival restarts the estimate, and
/// the view settles with every wanted brick resident and its paths per pixel — then idles.
#[test]
fn a_path_traced_bricked_view_converges_with_its_bricks_then_idles() {
    let Some(mut harness) = app_sized(
        "sample:phantom?size=8",
        "a_path_traced_bricked_view_converges_with_its_bricks_then_idles",
        WINDOW,
    ) else {
        return;
    };
    step_until(&mut harness, "the first volume", |app| {
        !app.workbench.is_busy() && app.workbench.loaded().is_some()
    });
    let image = concat!(env!("CARGO_MANIFEST_DIR"), "/data/formats/ome-v04.zarr");
    // 20 KiB: level 0 (48 KiB as a float texture) does not fit one texture; bricks do.
    harness.state_mut().workbench.budget =
        voltf::gui::workbench::budget::Budget::from_command_line(20 << 10);
    let ctx = harness.ctx.clone();
    harness.state_mut().workbench.open(&ctx, image);
    step_until(&mut harness, "the bricked image", |app| {
        !app.workbench.is_busy()
            && app
                .workbench
                .loaded()
                .is_some_and(|l| l.bricks.is_some() && !l.stand_in)
    });
    harness.state_mut().workbench.doc.edit("path traced", |p| {
        p.render.path_tracing = PathTracing {
            enabled: true,
            samples: 2,
            bounces: 1,
            ..PathTracing::default()
        };
    });
    harness.step();
    run_until_idle(&mut harness, "the path-traced bricked view");
    let report = harness.state().workbench.viewport.report();
    assert!(report.error.is_none(), "{:?}", report.error);
    assert_eq!(report.path_samples, Some([2, 2]));
    let bricks = report.bricks.expect("a bricked view reports its bricks");
    assert!(bricks.converged() && bricks.wanted > 0, "{bricks:?}");
    assert_stays_idle(&mut harness, "the path-traced bricked view");
}
