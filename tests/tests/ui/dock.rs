//! The workbench's dock: the default layout gives the 2D editor more room than the old side
//! panel did, every pane is in it once, and dragging a tab rearranges the panes (the 2D editor
//! beside the 1D editor, both on screen).

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::Workbench;
use voltf::gui::dock::{Dock, Pane};
use voltf::gui::editors::Tab;

use crate::support::tab_title;

/// The old right-panel 2D editor's plot: 420 points of panel less its margins × 260.
const OLD_PLOT_AREA: f32 = 404.0 * 260.0;

fn harness() -> Harness<'static, Workbench> {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 860.0))
        .build_ui_state(
            |ui, workbench: &mut Workbench| workbench.ui(ui),
            Workbench::default(),
        );
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, "sample:hydrogen?size=24");
    let start = Instant::now();
    while harness.state().is_busy() || harness.state().loaded().is_none() {
        assert!(start.elapsed() < Duration::from_mins(2));
        harness.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    harness.run_steps(3);
    harness
}

#[test]
fn the_default_layout_holds_every_pane_and_a_large_2d_editor() {
    assert!(Dock::default().is_complete());
    assert!(!Dock::tabs(&[Pane::Viewport]).is_complete());
    let mut harness = harness();
    harness.get_by_label(tab_title(Tab::Tf2d)).click();
    harness.run_steps(3);
    let plot = harness.get_by_label("2D transfer function plot").rect();
    let area = plot.width() * plot.height();
    assert!(
        area >= 1.5 * OLD_PLOT_AREA,
        "the 2D plot is {} × {} points",
        plot.width(),
        plot.height()
    );
    let dock = &harness.state().dock;
    for pane in [
        Pane::Viewport,
        Pane::Volume,
        Pane::Histograms,
        Pane::Editor(Tab::Tf2d),
    ] {
        assert!(dock.is_shown(pane), "{pane:?} hidden");
    }
}

#[test]
fn dragging_a_tab_puts_the_2d_editor_beside_the_1d_editor() {
    let mut harness = harness();
    assert!(harness.state().dock.is_shown(Pane::Editor(Tab::Tf1d)));
    assert!(!harness.state().dock.is_shown(Pane::Editor(Tab::Tf2d)));
    let tab = harness.get_by_label(tab_title(Tab::Tf2d)).rect().center();
    let editors = harness.state().dock.rect(Pane::Editor(Tab::Tf1d)).unwrap();
    // Drop on the lower part of the editors' group: a vertical split.
    let target = egui::pos2(
        editors.center().x,
        editors.bottom() - 0.1 * editors.height(),
    );
    harness.hover_at(tab);
    harness.step();
    harness.drag_at(tab);
    harness.step();
    for k in 1..=12 {
        let t = k as f32 / 12.0;
        harness.hover_at(tab + (target - tab) * t);
        harness.step();
    }
    harness.drop_at(target);
    harness.run_steps(3);
    let dock = &harness.state().dock;
    assert!(dock.is_complete());
    assert!(
        dock.is_shown(Pane::Editor(Tab::Tf1d)),
        "the 1D editor is still in front"
    );
    assert!(
        dock.is_shown(Pane::Editor(Tab::Tf2d)),
        "the 2D editor is on screen too"
    );
    let one = dock.rect(Pane::Editor(Tab::Tf1d)).unwrap();
    let two = dock.rect(Pane::Editor(Tab::Tf2d)).unwrap();
    assert!(
        two.top() >= one.bottom() - 1.0,
        "2D below 1D: {one:?} {two:?}"
    );
}
