//! The session: autosave and restore after a crash (kittest, no GPU needed), a clean exit offers
//! nothing, quitting with unsaved preset changes asks first, the GPU budget setting, and the
//! table export's layouts.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::dock::{Dock, Pane};
use voltf::gui::session::{self, Session};
use voltf::gui::viewport::gpu_bridge::BridgeResources;
use voltf::gui::workbench::export;
use voltf::gui::{Quit, Workbench};
use voltf_core::preint::{PreintParams, preintegrate};
use voltf_core::preset::Technique;
use voltf_core::tf::{ColorNode, OpacityNode, Tf1d};
use voltf_render::OrbitCamera;

use super::support::wait_until;

fn harness() -> Harness<'static, Workbench> {
    Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_ui_state(
            |ui, workbench: &mut Workbench| workbench.ui(ui),
            Workbench::default(),
        )
}

fn wait_loaded(harness: &mut Harness<'_, Workbench>) {
    wait_until(harness, "the load", |w| {
        !w.is_busy() && w.loaded().is_some()
    });
}

#[test]
fn a_session_file_round_trips_and_a_broken_one_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub").join("session.json");
    assert_eq!(session::load(&path).unwrap(), Session::default());
    let s = Session {
        volume: Some("sample:phantom?size=16".to_owned()),
        recent: vec!["a".to_owned(), "b".to_owned()],
        clean_exit: false,
        ..Session::default()
    };
    session::save(&path, &s).unwrap();
    assert_eq!(session::load(&path).unwrap(), s);
    std::fs::write(&path, "{ not json").unwrap();
    let error = format!("{:#}", session::load(&path).unwrap_err());
    assert!(error.contains("session.json"), "{error}");
}

#[test]
fn after_a_crash_the_next_start_restores_volume_preset_and_camera() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.json");

    // First run: open, edit, move the camera; the autosave writes; then the process "dies"
    // (no clean exit).
    let mut first = harness();
    first.state_mut().start_session(Some(path.clone()));
    assert!(first.state().session.offer().is_none());
    let ctx = first.ctx.clone();
    first.state_mut().open(&ctx, "sample:hydrogen?size=20");
    wait_loaded(&mut first);
    first
        .state_mut()
        .doc
        .edit("technique: post", |p| p.render.technique = Technique::Post);
    let camera = OrbitCamera {
        azimuth_deg: -75.0,
        elevation_deg: 33.0,
        zoom: 1.7,
        pan: [0.0; 2],
    };
    first.state_mut().viewport.camera = camera;
    // A rearranged dock: every pane as one group of tabs, the histograms in front.
    let mut dock = Dock::tabs(&Pane::ALL);
    dock.show(Pane::Histograms);
    first.state_mut().dock = dock.clone();
    first.state_mut().save_session(false);
    let preset = first.state().doc.preset().clone();
    drop(first);

    let saved = session::load(&path).unwrap();
    assert!(!saved.clean_exit);
    assert!(saved.worth_restoring());

    // Second run: the offer appears; restoring brings everything back.
    let mut second = harness();
    second.state_mut().start_session(Some(path.clone()));
    assert!(second.state().session.offer().is_some());
    assert_eq!(second.state().dock, dock);
    second.run_steps(2);
    second.get_by_label("Restore").click();
    second.run_steps(2);
    wait_loaded(&mut second);
    let wb = second.state();
    assert_eq!(wb.loaded().unwrap().source, "sample:hydrogen?size=20");
    assert_eq!(wb.doc.preset(), &preset);
    assert!(wb.doc.is_dirty(), "restored edits are still unsaved");
    assert_eq!(wb.viewport.camera, camera);
}

/// View → GPU memory budget shows the budget; a new one reloads the volume under it with the
/// edits, their undo history and the camera kept, and the session remembers it. (The budget
/// is one setting per process: the test raises it above the default, which changes nothing
/// for the other tests' small volumes.)
#[test]
fn a_new_gpu_budget_reloads_the_volume_keeping_the_edits_and_the_session_keeps_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.json");
    let mut first = harness();
    first.state_mut().start_session(Some(path.clone()));
    let ctx = first.ctx.clone();
    first.state_mut().open(&ctx, "sample:hydrogen?size=20");
    wait_loaded(&mut first);
    first
        .state_mut()
        .doc
        .edit("technique: post", |p| p.render.technique = Technique::Post);
    let camera = OrbitCamera {
        azimuth_deg: 40.0,
        elevation_deg: -12.0,
        zoom: 1.3,
        pan: [0.0; 2],
    };
    first.state_mut().viewport.camera = camera;
    let before_mib = first.state().budget.mib();
    first.get_by_label("View").click();
    first.run_steps(2);
    first.get_by_label("GPU memory budget").click();
    first.run_steps(2);
    first.get_by_label(&format!("Now {before_mib} MiB"));

    let preset = first.state().doc.preset().clone();
    let volume = std::sync::Arc::clone(&first.state().loaded().unwrap().volume);
    let mib = before_mib + 16;
    first.state_mut().apply_budget(&ctx, mib);
    wait_loaded(&mut first);
    let wb = first.state();
    let reloaded = &wb.loaded().unwrap().volume;
    assert!(
        !std::sync::Arc::ptr_eq(reloaded, &volume),
        "the volume was reloaded"
    );
    assert_eq!(wb.budget.max_texture_bytes(), u64::from(mib) << 20);
    if let Some(gpu) = wb.gpu() {
        assert_eq!(
            gpu.current().options().max_texture_bytes,
            u64::from(mib) << 20,
            "the window's context uploads with the new budget"
        );
    }
    assert_eq!(wb.doc.preset(), &preset);
    assert!(
        wb.doc.is_dirty() && wb.doc.can_undo(),
        "the edit and its undo stay"
    );
    assert_eq!(wb.viewport.camera, camera);
    first.state_mut().save_session(true);
    assert_eq!(session::load(&path).unwrap().gpu_budget_mib, Some(mib));
    drop(first);

    // A later start reads it back and saves it again.
    let mut second = harness();
    second.state_mut().start_session(Some(path.clone()));
    assert_eq!(
        second.state().session_snapshot(true).gpu_budget_mib,
        Some(mib)
    );
}

#[test]
fn a_clean_exit_offers_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.json");
    let mut first = harness();
    first.state_mut().start_session(Some(path.clone()));
    let ctx = first.ctx.clone();
    first.state_mut().open(&ctx, "sample:phantom?size=16");
    wait_loaded(&mut first);
    first.state_mut().save_session(true);
    drop(first);
    let mut second = harness();
    second.state_mut().start_session(Some(path));
    assert!(second.state().session.offer().is_none());
    assert_eq!(second.state().recent(), vec!["sample:phantom?size=16"]);
}

#[test]
fn quitting_with_unsaved_changes_asks_first() {
    let mut harness = harness();
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, "sample:phantom?size=16");
    wait_loaded(&mut harness);

    let close = |harness: &mut Harness<'_, Workbench>| {
        harness
            .input_mut()
            .viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .events
            .push(egui::ViewportEvent::Close);
        harness.run_steps(2);
    };
    // Nothing unsaved: no question.
    close(&mut harness);
    assert_eq!(harness.state().quit(), Quit::Running);

    harness
        .state_mut()
        .doc
        .edit("shading: on", |p| p.render.shading.enabled = true);
    close(&mut harness);
    assert_eq!(harness.state().quit(), Quit::Asking);
    harness.get_by_label("Quit with unsaved preset changes?");
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);
    assert_eq!(harness.state().quit(), Quit::Running);

    close(&mut harness);
    harness.get_by_label("Quit without saving").click();
    harness.run_steps(2);
    assert_eq!(harness.state().quit(), Quit::Confirmed);
}

#[test]
fn the_table_export_has_the_layouts_of_voltf_preintegrate() {
    let tf = Tf1d {
        colors: vec![
            ColorNode {
                x: 0.0,
                rgb: [1.0, 0.2, 0.0],
            },
            ColorNode {
                x: 1.0,
                rgb: [0.0, 0.4, 1.0],
            },
        ],
        opacity: vec![OpacityNode::linear(0.0, 0.0), OpacityNode::linear(1.0, 0.8)],
        ..Tf1d::default()
    };
    let lut = tf.lut([0.0, 1.0], 1024);
    let table = preintegrate(&lut, &[], &PreintParams::new(16, [0.0, 1.0], 0.5)).unwrap();
    let dir = tempfile::tempdir().unwrap();

    let raw = dir.path().join("t.f32");
    export::export_table(&raw, &table).unwrap();
    let bytes = std::fs::read(&raw).unwrap();
    assert_eq!(bytes.len(), 16 * 16 * 4 * 4);
    // Entry (i, j) at float index 4 (j N + i): decode and compare with the table itself.
    for (i, j) in [(0, 0), (3, 11), (15, 15), (15, 0)] {
        let at = 4 * (j * 16 + i);
        let entry: Vec<f32> = (0..4)
            .map(|c| {
                let k = 4 * (at + c);
                f32::from_le_bytes(bytes[k..k + 4].try_into().unwrap())
            })
            .collect();
        assert_eq!(entry, table.at(i, j).to_vec(), "entry ({i}, {j})");
    }

    let png = dir.path().join("t.png");
    export::export_table(&png, &table).unwrap();
    let image = image::open(&png).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (16, 16));
    // Straight alpha; entry (i, j) at pixel (i, N − 1 − j).
    let (i, j) = (12, 3);
    let e = table.at(i, j);
    let p = image.get_pixel(i as u32, (15 - j) as u32);
    assert_eq!(p[3], (e[3].clamp(0.0, 1.0) * 255.0).round() as u8);
    let red = (e[0] / e[3]).clamp(0.0, 1.0);
    assert_eq!(p[0], (red * 255.0).round() as u8);
}

#[test]
fn exporting_the_view_writes_the_rendered_png() {
    if voltf_tests::gpu::test_gpu("exporting_the_view_writes_the_rendered_png").is_none() {
        return;
    }
    let mut harness = harness();
    export_view_and_check(&mut harness);
}

#[test]
fn after_a_device_loss_the_export_renders_on_a_fresh_device() {
    let Some(gpu) =
        voltf_tests::gpu::test_gpu("after_a_device_loss_the_export_renders_on_a_fresh_device")
    else {
        return;
    };
    let bridge = BridgeResources::new(
        &gpu.device,
        &gpu.queue,
        wgpu::TextureFormat::Rgba8UnormSrgb,
        voltf_render::RendererOptions::default(),
    );
    gpu.device.destroy();
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    let window = bridge.window_gpu();
    assert!(window.current().lost().is_some());
    let mut harness = harness();
    harness.state_mut().set_gpu(window);
    export_view_and_check(&mut harness);
}

/// Opens the phantom, exports the post-classified view and checks the PNG: the default size,
/// background in the corner, the volume in the middle.
fn export_view_and_check(harness: &mut Harness<'_, Workbench>) {
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, "sample:phantom?size=24");
    wait_loaded(harness);
    // Post-classification needs no table: the scene has its LUT after one frame.
    harness
        .state_mut()
        .doc
        .edit("technique: post", |p| p.render.technique = Technique::Post);
    harness.run_steps(2);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("view.png");
    harness.state_mut().exporter.path = path.to_string_lossy().into_owned();
    harness.state_mut().export_view(&ctx);
    let start = Instant::now();
    while harness.state().is_exporting() {
        assert!(
            start.elapsed() < Duration::from_mins(2),
            "export did not finish"
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        harness.state().error().is_none(),
        "{:?}",
        harness.state().error()
    );
    let image = image::open(&path).unwrap().to_rgba8();
    // The viewport's rect at full resolution (no frame was drawn in this harness: it has no
    // wgpu renderer, so no frame size could stand in for it).
    let [w, h] = harness.state().viewport.full_size_px;
    assert!(w > 100 && h > 100, "the viewport was laid out: {w} × {h}");
    assert_eq!(image.dimensions(), (w, h));
    let bg = harness
        .state()
        .doc
        .preset()
        .render
        .background
        .map(|c| (c * 255.0).round() as u8);
    let corner = image.get_pixel(0, 0);
    assert_eq!(
        [corner[0], corner[1], corner[2]],
        bg,
        "the corner is background"
    );
    let centre = image.get_pixel(w / 2, h / 2);
    assert_ne!(
        [centre[0], centre[1], centre[2]],
        bg,
        "the volume is in the middle"
    );
}
