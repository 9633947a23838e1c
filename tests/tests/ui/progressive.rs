//! A UI frame's time does not grow with the volume frame's cost: the viewport draws a slow
//! frame a share per UI frame (`gui::viewport::pacer`), so a view four times costlier takes
//! about as long per UI frame, while drawn whole each UI frame waits for all of it.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::time::Instant;

use crate::app_support::{app, step_until};
use egui_kittest::Harness;
use voltf::gui::WorkbenchApp;
use voltf_render::Technique;

/// One UI frame as the window draws it: the UI pass, then the render (where the bridge
/// records the viewport's share and the harness waits for the GPU), ms.
fn ui_frame_ms(harness: &mut Harness<'_, WorkbenchApp>) -> f64 {
    let start = Instant::now();
    harness.step();
    harness.render().unwrap();
    start.elapsed().as_secs_f64() * 1e3
}

/// Turns the camera a little, so the next frame is a new one at full resolution.
fn turn(harness: &mut Harness<'_, WorkbenchApp>) {
    harness.state_mut().workbench.viewport.camera.azimuth_deg += 7.0;
}

/// Sets the step to `step_voxels` and times a frame drawn whole at full resolution: the
/// fastest of `whole_tries` UI frames (a UI frame's time varies with the machine's other
/// work), ms, and the frame's size, pixels.
fn whole_frame_ms(
    harness: &mut Harness<'_, WorkbenchApp>,
    step_voxels: f64,
    whole_tries: u32,
) -> (f64, [u32; 2]) {
    set_step(harness, step_voxels);
    // The edit's coarse frames, then still.
    step_until(harness, "the view to settle", |app| {
        app.workbench.viewport.is_settled() && !app.workbench.viewport.report().in_progress()
    });
    // Neither in shares nor, for a still view that takes many shares, at half resolution first.
    let viewport = &mut harness.state_mut().workbench.viewport;
    viewport.progressive = false;
    viewport.adaptive_resolution = false;
    let mut whole_ms = f64::INFINITY;
    let mut size = [0, 0];
    for _ in 0..whole_tries {
        turn(harness);
        let frames = harness.state().workbench.viewport.report().frames;
        whole_ms = whole_ms.min(ui_frame_ms(harness));
        let report = harness.state().workbench.viewport.report();
        assert!(
            report.work.rows == report.size[1] && report.shown_size == report.size,
            "the frame was not drawn whole: {:?}",
            report.work
        );
        size = report.size;
        assert_eq!(
            harness.state().workbench.viewport.report().frames,
            frames + 1,
            "the frame was not drawn whole"
        );
    }
    let viewport = &mut harness.state_mut().workbench.viewport;
    viewport.progressive = true;
    viewport.adaptive_resolution = true;
    (whole_ms, size)
}

/// Sets the step to `step_voxels`, turns to a new view and times the UI frames drawing it in
/// shares: the median of UI frames 5 to 14 that leave the view unfinished (the first shares
/// of a new view are sized from the last view's cost per pixel, and the pacer adjusts within
/// a few UI frames; a frame after the last share draws nothing), ms.
fn share_frame_ms(harness: &mut Harness<'_, WorkbenchApp>, step_voxels: f64) -> f64 {
    set_step(harness, step_voxels);
    // Past the edit's coarse frames (each fits one share) to still frames.
    step_until(harness, "the edit to settle", |app| {
        app.workbench.viewport.is_settled()
    });
    // One full-resolution frame in shares (not a half-resolution one first, which a loaded
    // machine may finish in a few UI frames and show as done before the refinement starts).
    harness.state_mut().workbench.viewport.adaptive_resolution = false;
    turn(harness);
    let mut shares = Vec::new();
    for frame in 0..15 {
        let ms = ui_frame_ms(harness);
        if !harness.state().workbench.viewport.report().in_progress() {
            break;
        }
        if frame >= 5 {
            shares.push(ms);
        }
    }
    harness.state_mut().workbench.viewport.adaptive_resolution = true;
    assert!(
        shares.len() >= 5,
        "the view finished within {} UI frames: not a slow one",
        shares.len() + 5
    );
    shares.sort_by(f64::total_cmp);
    shares[shares.len() / 2]
}

/// Sets the step, and draws one UI frame so the viewport sees the edit (its coarse frames
/// follow until it settles).
fn set_step(harness: &mut Harness<'_, WorkbenchApp>, step_voxels: f64) {
    harness.state_mut().workbench.doc.edit("step", |p| {
        p.render.step = step_voxels;
    });
    ui_frame_ms(harness);
}

#[test]
fn a_ui_frame_takes_as_long_whatever_the_volume_frame_costs() {
    let Some(mut harness) = app(
        "sample:phantom?size=40",
        "a_ui_frame_takes_as_long_whatever_the_volume_frame_costs",
    ) else {
        return;
    };
    step_until(&mut harness, "the volume", |app| {
        !app.workbench.is_busy() && app.workbench.loaded().is_some()
    });
    harness.state_mut().workbench.doc.edit("heavy view", |p| {
        p.render.technique = Technique::Post;
        let s = &mut p.render.shading;
        s.enabled = true;
        s.shadows.enabled = true;
        s.ambient_occlusion.enabled = true;
        // Fixed, so that turning the camera rebuilds no light volume: the frames' cost is the
        // ray cast's.
        s.light = voltf_core::preset::Light::Fixed {
            direction: [0.3, -1.0, -0.4],
        };
    });
    // Fine steps make the frame slow (about 0.8 and 3 s on lavapipe); the UI frames drawing it
    // in shares take the same time for both.
    let heavy = 1.0 / 4.0;
    let heavier = 1.0 / 16.0;
    // The two views are timed in turn, and each keeps its fastest time: other work on the
    // machine (the suite's other tests) then slows neither one alone.
    let (mut heavy_whole, mut heavier_whole) = (f64::INFINITY, f64::INFINITY);
    let mut sizes = Vec::new();
    for _ in 0..2 {
        let (ms, size) = whole_frame_ms(&mut harness, heavy, 2);
        heavy_whole = heavy_whole.min(ms);
        sizes.push(size);
        let (ms, size) = whole_frame_ms(&mut harness, heavier, 1);
        heavier_whole = heavier_whole.min(ms);
        sizes.push(size);
    }
    assert!(
        sizes.iter().all(|&size| size == sizes[0]),
        "the whole frames differ in size: {sizes:?}"
    );
    let (mut heavy_share, mut heavier_share) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        heavy_share = heavy_share.min(share_frame_ms(&mut harness, heavy));
        heavier_share = heavier_share.min(share_frame_ms(&mut harness, heavier));
    }
    eprintln!(
        "UI frame: step 1/4 voxel {heavy_whole:.0} ms whole, {heavy_share:.0} ms in shares; \
         step 1/16 voxel {heavier_whole:.0} ms whole, {heavier_share:.0} ms in shares"
    );
    assert!(
        heavier_whole > 2.0 * heavy_whole,
        "the finer step did not cost more: {heavier_whole:.0} against {heavy_whole:.0} ms"
    );
    assert!(
        heavier_share < 1.5 * heavy_share + 30.0,
        "a UI frame grew with the volume frame: {heavier_share:.0} ms against \
         {heavy_share:.0} ms"
    );
    assert!(
        heavy_share < heavy_whole / 2.0 && heavier_share < heavier_whole / 5.0,
        "drawing in shares did not shorten the UI frame: {heavy_share:.0} against \
         {heavy_whole:.0} ms, {heavier_share:.0} against {heavier_whole:.0} ms"
    );
}
