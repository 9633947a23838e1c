//! What the tests of the real app share: the app in egui_kittest's wgpu harness, stepping
//! it until something happens, and waiting until it is ready.

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use voltf::gui::WorkbenchApp;
use voltf_tests::gpu::test_gpu;

/// A harness on the real app with the wgpu renderer, or `None` (loudly) without an adapter.
pub fn app(volume: &'static str, test: &str) -> Option<Harness<'static, WorkbenchApp>> {
    app_sized(volume, test, egui::vec2(1200.0, 800.0))
}

/// [`app`] in a window of `size` points (a smaller one for tests that wait for full-resolution
/// frames: lavapipe's time grows with the viewport's pixels).
pub fn app_sized(
    volume: &'static str,
    test: &str,
    size: egui::Vec2,
) -> Option<Harness<'static, WorkbenchApp>> {
    test_gpu(test)?;
    Some(
        Harness::builder()
            .with_size(size)
            .wgpu()
            .build_eframe(move |cc| WorkbenchApp::with_session(cc, volume, None)),
    )
}

/// Steps and renders (sleeping between frames, as time passes in the window) until `done`.
pub fn step_until(
    harness: &mut Harness<'_, WorkbenchApp>,
    what: &str,
    mut done: impl FnMut(&WorkbenchApp) -> bool,
) {
    let start = Instant::now();
    while !done(harness.state()) {
        harness.step();
        // The bridge draws (and polls the device for the queries) when the harness renders.
        harness.render().expect("the wgpu harness renders");
        assert!(
            harness.state().workbench.error().is_none(),
            "the app reported an error: {:?}",
            harness.state().workbench.error()
        );
        assert!(
            start.elapsed() < Duration::from_mins(2),
            "{what} never happened"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Steps until the app has loaded its volume, its tables are ready and the view has settled.
pub fn wait_ready(harness: &mut Harness<'_, WorkbenchApp>) {
    step_until(harness, "the volume and its tables getting ready", |app| {
        let wb = &app.workbench;
        !wb.is_busy() && wb.loaded().is_some() && !wb.scene.is_pending() && wb.viewport.is_settled()
    });
    harness.run_steps(2);
}
