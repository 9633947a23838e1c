//! Who paints the background of the dock's panes and the bars: with
//! [`PaneBackgrounds::Painted`] (the default) every pixel of the window is covered, with
//! [`PaneBackgrounds::WindowClear`] (what the real window uses, whose clear colour is the
//! panels' fill) they leave it to the clear — egui_kittest's is transparent, so those pixels
//! show through.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use voltf::gui::dock::PaneBackgrounds;

use crate::app_support::{app, wait_ready};

/// Pixels of the rendered window with alpha 0 (nothing painted over the clear).
fn transparent_pixels(image: &image::RgbaImage) -> usize {
    image.pixels().filter(|p| p.0[3] == 0).count()
}

#[test]
fn panes_leave_their_background_to_the_window_clear_when_told() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=24",
        "panes_leave_their_background_to_the_window_clear_when_told",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    harness.run_steps(2);
    let painted = harness.render().unwrap();
    harness.state_mut().workbench.pane_backgrounds = PaneBackgrounds::WindowClear;
    harness.run_steps(2);
    let cleared = harness.render().unwrap();
    let total = (cleared.width() * cleared.height()) as usize;
    let (before, after) = (transparent_pixels(&painted), transparent_pixels(&cleared));
    eprintln!("transparent pixels: painted {before}, window clear {after} of {total}");
    assert_eq!(before, 0, "every pixel is painted");
    // The panes' empty space, at least a fifth of the window.
    assert!(after * 5 > total, "{after} of {total}");
}
