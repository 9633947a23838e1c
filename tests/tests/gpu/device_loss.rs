//! A lost device (`wgpu::Device::destroy`, as a driver reset looks to wgpu): the renderer
//! returns errors instead of panicking, and the viewport bridge says so, drops its renderers
//! and rebuilds them on the next live device, drawing the same frame as before the loss.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::{Arc, Mutex};

use voltf::gui::viewport::gpu_bridge::{BridgeResources, ViewportCallback};
use voltf::gui::viewport::report::{FrameReport, SharedReport, read_report};
use voltf_core::io::LoadOptions;
use voltf_core::preset::Preset;
use voltf_core::{Progress, Volume};
use voltf_render::{GpuContext, OrbitCamera, Recipe, RenderError, SceneTables, Technique, View};
use voltf_tests::gpu::{TestGpu, test_gpu};

const SIZE: [u32; 2] = [32, 32];

fn phantom() -> Arc<Volume> {
    Arc::new(
        voltf_core::io::load(
            "sample:phantom?size=24",
            &LoadOptions::default(),
            &Progress::new(),
        )
        .unwrap(),
    )
}

/// The default preset's post-classified frame of `volume`: its tables and parameters.
fn frame(volume: &Volume) -> (SceneTables, voltf_render::RenderParams) {
    let recipe = Recipe::new(volume, &Preset::default(), Technique::Post);
    let tables = SceneTables::of_recipe(&recipe, &voltf_render::FieldRanges::default(), None, 1);
    (
        tables,
        recipe.params(&View {
            camera: OrbitCamera::default(),
            size: SIZE,
        }),
    )
}

/// Polls until the device's callbacks (loss, completed work) have run.
fn settle(gpu: &TestGpu) {
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
}

#[test]
fn a_lost_device_gives_errors_not_panics() {
    let Some(gpu) = test_gpu("a_lost_device_gives_errors_not_panics") else {
        return;
    };
    let volume = phantom();
    let (tables, params) = frame(&volume);
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    context.render_image(&volume, &tables, &params).unwrap();
    let mut renderer = context.renderer(&volume).unwrap();
    assert!(context.lost().is_none());

    gpu.device.destroy();
    settle(&gpu);
    let lost = context.lost().expect("the loss is recorded");
    assert!(lost.contains("destroyed"), "{lost}");
    let err = context.render_image(&volume, &tables, &params).unwrap_err();
    assert!(matches!(err, RenderError::DeviceLost(_)), "{err}");
    assert!(matches!(
        context.renderer(&volume),
        Err(RenderError::DeviceLost(_))
    ));
    // A renderer made before the loss fails on its own: the read-back cannot complete.
    voltf_render::Uploaded::default()
        .sync(&mut renderer, &volume, &tables, Technique::Post)
        .unwrap();
    assert!(renderer.render(&params).is_err());
}

#[test]
fn the_viewport_reports_a_lost_device_and_recovers_on_a_new_one() {
    let Some(first) = test_gpu("the_viewport_reports_a_lost_device_and_recovers_on_a_new_one")
    else {
        return;
    };
    let volume = phantom();
    let (tables, params) = frame(&volume);
    let report: SharedReport = Arc::new(Mutex::new(FrameReport::default()));
    let callback = ViewportCallback {
        viewport_id: 1,
        scene: voltf_render::SceneVolume::from(&volume),
        tables: tables.clone(),
        params,
        rect_px: [0.0, 0.0, SIZE[0] as f32, SIZE[1] as f32],
        queries: voltf_render::QueryWants::default(),
        retry_bricks: false,
        budget: None,
        report: Arc::clone(&report),
    };
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let mut bridge = BridgeResources::new(
        &first.device,
        &first.queue,
        format,
        voltf_render::RendererOptions::default(),
    );
    let window = bridge.window_gpu();
    callback.prepare_in(&mut bridge, &first.device, &first.queue);
    settle(&first);
    assert_eq!(read_report(&report).error, None);
    assert_eq!(read_report(&report).frames, 1);
    assert_eq!(bridge.viewport_count(), 1);
    let before = window
        .current()
        .render_image(&volume, &tables, &params)
        .unwrap();

    first.device.destroy();
    settle(&first);
    // egui still hands over the lost device: the viewport says so and holds no renderer.
    for _ in 0..2 {
        callback.prepare_in(&mut bridge, &first.device, &first.queue);
    }
    let error = read_report(&report).error.expect("the loss is reported");
    assert!(error.contains("GPU device was lost"), "{error}");
    assert_eq!(bridge.viewport_count(), 0);
    assert_eq!(read_report(&report).frames, 1);

    // A new device (on the same instance, as a host would make it): the bridge rebuilds
    // there, draws, and the jobs see the new context.
    let second = first.another_device();
    callback.prepare_in(&mut bridge, &second.device, &second.queue);
    settle(&second);
    assert_eq!(read_report(&report).error, None);
    assert_eq!(read_report(&report).frames, 2);
    assert_eq!(bridge.viewport_count(), 1);
    let current = window.current();
    assert!(current.device == second.device);
    let after = current.render_image(&volume, &tables, &params).unwrap();
    assert_eq!(after, before, "the rebuilt renderer draws the same frame");
}
