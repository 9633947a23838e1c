//! A remote OME-Zarr image whose full-resolution chunks the server refuses, in the real app
//! (wgpu harness): the workbench keeps the stand-in it read, draws the coarser bricks it has and
//! says which failed, with Retry; the streamed statistics pause with Resume. Once the server
//! serves again, Resume finishes the statistics and Retry brings the full-resolution bricks.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use egui_kittest::kittest::Queryable as _;
use voltf::gui::workbench::budget::Budget;

use crate::app_support::{app_sized, step_until};
use crate::fault_server::{Fault, serve_faulty};

#[test]
fn a_server_that_refuses_chunks_leaves_the_view_and_recovers() {
    let data = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/data/formats"));
    let down = Arc::new(AtomicBool::new(true));
    let refusing = Arc::clone(&down);
    // While `down`, every chunk of the full-resolution dataset (`0`) is refused (403: not
    // retried); metadata and the coarser levels are served.
    let server = serve_faulty(
        data,
        Duration::ZERO,
        Box::new(move |path: &str, _| {
            let chunk = path
                .strip_prefix("/ome-v04.zarr/0/")
                .is_some_and(|key| key.starts_with(|c: char| c.is_ascii_digit()));
            if refusing.load(Ordering::SeqCst) && chunk {
                Fault::Forbidden
            } else {
                Fault::None
            }
        }),
    );
    // A smaller window: the bricks' passes draw full-resolution frames on lavapipe.
    let window = egui::vec2(900.0, 600.0);
    let Some(mut harness) = app_sized("sample:phantom?size=24", "flaky_server", window) else {
        return;
    };
    step_until(&mut harness, "the sample", |app| {
        app.workbench.loaded().is_some() && !app.workbench.is_busy()
    });
    // 20 KiB: level 0 (32 × 24 × 16) is bricked, level 1 stands in.
    let url = format!("{}/ome-v04.zarr", server.url);
    let ctx = harness.ctx.clone();
    let workbench = &mut harness.state_mut().workbench;
    workbench.budget = Budget::from_command_line(20 << 10);
    workbench.open(&ctx, &url);
    step_until(
        &mut harness,
        "the failed bricks and the paused pass",
        |app| {
            let wb = &app.workbench;
            let report = wb.viewport.report();
            let failed = report.bricks.is_some_and(|b| b.failed > 0);
            let paused = wb.statistics_paused().is_some();
            wb.loaded().is_some_and(|l| l.source == url) && failed && paused
        },
    );
    let wb = &harness.state().workbench;
    let report = wb.viewport.report();
    assert!(
        report.error.is_none(),
        "the viewport draws: {:?}",
        report.error
    );
    assert!(report.frames > 0);
    let why = report.brick_failure.unwrap();
    assert!(
        why.contains("403") && why.contains("/ome-v04.zarr/0/"),
        "{why}"
    );
    assert!(wb.statistics_paused().unwrap().contains("403"));
    let loaded = wb.loaded().unwrap();
    assert!(loaded.stand_in);
    assert_eq!(loaded.volume.dims(), [16, 12, 8], "the stand-in stays");

    // The server is back: Resume finishes the statistics, Retry loads the bricks.
    down.store(false, Ordering::SeqCst);
    // The frame drawn last reported the failure; the next lays out its Retry.
    harness.step();
    harness.get_by_label("Resume").click();
    harness.step();
    harness.get_by_label("Retry").click();
    step_until(&mut harness, "the recovery", |app| {
        let wb = &app.workbench;
        let report = wb.viewport.report();
        let converged = report
            .bricks
            .is_some_and(|b| b.converged() && b.failed == 0);
        wb.loaded().is_some_and(|l| !l.stand_in) && converged
    });
    let report = harness.state().workbench.viewport.report();
    assert!(report.brick_failure.is_none() && report.error.is_none());
    // Recovered and still, the viewport draws no new frame.
    let settle = |harness: &mut egui_kittest::Harness<'_, voltf::gui::WorkbenchApp>| {
        for _ in 0..4 {
            harness.step();
            harness.render().unwrap();
        }
        harness.state().workbench.viewport.report().frames
    };
    // Tables and the resolution may still catch up with the full statistics; then it is idle.
    let mut frames = settle(&mut harness);
    let mut idle = false;
    for _ in 0..30 {
        let next = settle(&mut harness);
        if next == frames {
            idle = true;
            break;
        }
        frames = next;
    }
    assert!(idle, "the recovered view kept drawing ({frames} frames)");
}
