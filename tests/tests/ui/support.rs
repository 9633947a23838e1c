//! What the editor UI tests share: a sample volume's histograms, a harness that drives the real
//! [`Editors`] as tabs of the real [`Dock`] over a [`Document`], pointer gestures, and waiting
//! for the workbench's background work.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::OnceLock;
use std::time::{Duration, Instant};

use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use voltf::gui::Workbench;
use voltf::gui::dock::{Dock, Pane, PaneHost};
use voltf::gui::document::Document;
use voltf::gui::editors::panes::{self, EditorHost, EditorParts};
use voltf::gui::editors::tf2d::AxisHistograms;
use voltf::gui::editors::{EditorInputs, Editors, Tab, TableInfo};
use voltf::gui::pane_view::PaneView;
use voltf_core::histogram::boundary::{BoundaryStats, boundary_stats};
use voltf_core::histogram::{Histogram1d, Histogram2d, histogram_1d, histogram_2d};
use voltf_core::io::LoadOptions;
use voltf_core::preint::PreintTable;
use voltf_core::preset::Preset;
use voltf_core::progress::Progress;

/// The sample every editor test edits over.
pub const SAMPLE: &str = "sample:hydrogen?size=64";

/// The histograms of [`SAMPLE`] (computed once per test binary).
pub fn histograms() -> &'static (Histogram1d, Histogram2d) {
    static CELL: OnceLock<(Histogram1d, Histogram2d)> = OnceLock::new();
    CELL.get_or_init(|| {
        let progress = Progress::new();
        let volume = voltf_core::io::load(SAMPLE, &LoadOptions::default(), &progress).unwrap();
        (
            histogram_1d(&volume, 256, &progress).unwrap(),
            histogram_2d(&volume, 256, 128, &progress).unwrap(),
        )
    })
}

/// The value × f″ histogram of [`SAMPLE`] over its f″ range (computed once per test binary).
pub fn second_histogram() -> &'static Histogram2d {
    static CELL: OnceLock<Histogram2d> = OnceLock::new();
    CELL.get_or_init(|| {
        let progress = Progress::new();
        let volume = voltf_core::io::load(SAMPLE, &LoadOptions::default(), &progress).unwrap();
        let range = voltf_core::histogram::second_derivative_range(&volume);
        voltf_core::histogram::histogram_2d_second_derivative(
            &volume, range, 256, 128, 1, &progress,
        )
        .unwrap()
    })
}

/// The state a test harness drives: the editors, the document and what the workbench would
/// pass in.
pub struct EditorState {
    /// The editor panel under test.
    pub editors: Editors,
    /// The edited document.
    pub doc: Document,
    /// A pre-integrated table for the preview, if the test made one.
    pub table: Option<PreintTable>,
    /// The table's computation time, ms.
    pub compute_ms: Option<f64>,
    /// The editors as tabs.
    pub dock: Dock,
}

impl EditorHost for EditorState {
    fn editor_parts(&mut self) -> EditorParts<'_> {
        let (h1, h2) = histograms();
        EditorParts {
            editors: &mut self.editors,
            doc: &mut self.doc,
            inputs: Some(EditorInputs {
                histogram_1d: h1,
                tf1d_histogram: h1,
                tf2d: AxisHistograms::of_volume(h2, second_histogram()),
                boundary: Some(boundary()),
                table: TableInfo {
                    table: self.table.as_ref(),
                    compute_ms: self.compute_ms,
                    pending: false,
                },
            }),
        }
    }
}

impl PaneHost for EditorState {
    fn view(pane: Pane) -> Option<&'static dyn PaneView<Self>> {
        match pane {
            Pane::Editor(tab) => Some(panes::view(tab)),
            _ => None,
        }
    }
}

/// The title of `tab`'s pane (its tab's label).
pub fn tab_title(tab: Tab) -> &'static str {
    <EditorState as PaneHost>::view(Pane::Editor(tab)).map_or("", |v| v.title())
}

/// The boundary statistics of [`SAMPLE`] over the 1D histogram's bins (computed once).
pub fn boundary() -> &'static BoundaryStats {
    static CELL: OnceLock<BoundaryStats> = OnceLock::new();
    CELL.get_or_init(|| {
        let progress = Progress::new();
        let volume = voltf_core::io::load(SAMPLE, &LoadOptions::default(), &progress).unwrap();
        boundary_stats(&volume, 256, &progress).unwrap()
    })
}

/// A harness of `size` points showing the editors over `preset`.
pub fn harness(preset: Preset, size: egui::Vec2) -> Harness<'static, EditorState> {
    let state = EditorState {
        editors: Editors::default(),
        doc: Document::new(preset),
        table: None,
        compute_ms: None,
        dock: Dock::tabs(&Tab::ALL.map(Pane::Editor)),
    };
    let mut harness = Harness::builder().with_size(size).build_ui_state(
        |ui, s: &mut EditorState| {
            s.editors.handle_shortcuts(ui.ctx(), &mut s.doc);
            s.editors.begin_frame(ui.ctx(), &mut s.doc);
            ui.menu_button("File", |ui| s.editors.menu_ui(ui, &mut s.doc));
            s.editors.windows_ui(ui.ctx(), &mut s.doc);
            let mut dock = std::mem::replace(&mut s.dock, Dock::tabs(&[]));
            dock.ui(ui, s);
            s.dock = dock;
        },
        state,
    );
    harness.run_steps(2);
    harness
}

/// The default test harness size.
pub fn default_size() -> egui::Vec2 {
    egui::vec2(560.0, 640.0)
}

fn button(harness: &Harness<'_, EditorState>, pos: Pos2, pressed: bool, button: PointerButton) {
    harness.event(Event::PointerButton {
        pos,
        button,
        pressed,
        modifiers: Modifiers::NONE,
    });
}

/// A primary click at `pos`.
pub fn click_at(harness: &mut Harness<'_, EditorState>, pos: Pos2) {
    harness.hover_at(pos);
    harness.step();
    button(harness, pos, true, PointerButton::Primary);
    harness.step();
    button(harness, pos, false, PointerButton::Primary);
    harness.run_steps(2);
}

/// A secondary (right) click at `pos`.
pub fn right_click_at(harness: &mut Harness<'_, EditorState>, pos: Pos2) {
    harness.hover_at(pos);
    harness.step();
    button(harness, pos, true, PointerButton::Secondary);
    harness.step();
    button(harness, pos, false, PointerButton::Secondary);
    harness.run_steps(2);
}

/// A primary drag from `from` to `to` in `steps` moves, one frame each.
pub fn drag(harness: &mut Harness<'_, EditorState>, from: Pos2, to: Pos2, steps: usize) {
    harness.hover_at(from);
    harness.step();
    harness.drag_at(from);
    harness.step();
    for k in 1..=steps {
        let t = k as f32 / steps as f32;
        harness.hover_at(from + (to - from) * t);
        harness.step();
    }
    harness.drop_at(to);
    harness.run_steps(2);
}

/// Steps the workbench `harness` until `done` holds (failing on a workbench error or after four
/// minutes: `what` did not happen), then two more frames.
pub fn wait_until(
    harness: &mut Harness<'_, Workbench>,
    what: &str,
    done: impl Fn(&Workbench) -> bool,
) {
    let start = Instant::now();
    while !done(harness.state()) {
        assert!(
            harness.state().error().is_none(),
            "{:?}",
            harness.state().error()
        );
        assert!(
            start.elapsed() < Duration::from_mins(4),
            "{what} did not happen"
        );
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.run_steps(2);
}
