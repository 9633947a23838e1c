//! Snapshot tests of each editor panel on a fixed preset over the hydrogen sample (egui_kittest's
//! wgpu renderer on lavapipe; thresholds in `voltf_tests::snapshot`). Regenerate with
//! `UPDATE_SNAPSHOTS=1` and look at the PNGs before committing them.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use crate::support::{EditorState, default_size, harness, histograms, tab_title};
use egui_kittest::kittest::Queryable as _;
use voltf::gui::editors::Tab;
use voltf::gui::editors::iso::IsoPreset;
use voltf::gui::editors::tf2d::{NewShape, editor_domain};
use voltf_core::preint::{PreintParams, preintegrate};
use voltf_core::preset::Preset;
use voltf_core::tf::{ColorNode, Gaussian, OpacityNode, colormap};

/// A preset that exercises every part of the editors.
fn showcase() -> Preset {
    let [lo, hi] = histograms().0.range;
    let at = |t: f64| lo + t * (hi - lo);
    let mut p = Preset {
        name: "showcase".into(),
        ..Preset::default()
    };
    p.tf1d.opacity = vec![
        OpacityNode::linear(at(0.0), 0.0),
        OpacityNode::linear(at(0.15), 0.05),
        OpacityNode::linear(at(0.45), 0.6),
        OpacityNode::linear(at(1.0), 0.2),
    ];
    colormap::by_name("viridis")
        .unwrap()
        .apply(&mut p.tf1d, [lo, hi]);
    p.tf1d.colors.truncate(0);
    p.tf1d.colors = vec![
        ColorNode {
            x: at(0.0),
            rgb: [0.05, 0.1, 0.6],
        },
        ColorNode {
            x: at(0.5),
            rgb: [0.9, 0.9, 0.9],
        },
        ColorNode {
            x: at(1.0),
            rgb: [0.8, 0.1, 0.05],
        },
    ];
    p.tf1d.gaussians = vec![Gaussian::new(at(0.7), 0.7, 0.08 * (hi - lo))];
    p.iso = IsoPreset::SkinAndBone.surfaces([lo, hi]);
    let domain = editor_domain(&p, &histograms().1);
    p.tf2d.widgets = vec![
        NewShape::Triangle
            .widget(&domain)
            .with_color([1.0, 0.6, 0.2]),
        NewShape::Ellipse
            .widget(&domain)
            .with_color([0.3, 0.7, 1.0]),
    ];
    p
}

fn panel(tab: Tab, setup: impl FnOnce(&mut egui_kittest::Harness<'static, EditorState>)) {
    let mut harness = harness(showcase(), default_size());
    harness.get_by_label(tab_title(tab)).click();
    harness.run_steps(2);
    setup(&mut harness);
    harness.remove_cursor();
    harness.run_steps(3);
    let name = format!("editor_{tab:?}").to_lowercase();
    voltf_tests::snapshot!(harness, &name);
}

#[test]
fn tf1d_editor_snapshot() {
    panel(Tab::Tf1d, |h| {
        // Select the Gaussian so its numbers show.
        h.state_mut().editors.tf1d.selection =
            Some(voltf::gui::editors::tf1d::Selection1d::Gaussian(0));
    });
}

#[test]
fn tf2d_editor_snapshot() {
    panel(Tab::Tf2d, |h| {
        h.state_mut().editors.tf2d.selection = Some(1);
    });
}

#[test]
fn iso_table_snapshot() {
    panel(Tab::Iso, |_| {});
}

#[test]
fn preint_panel_snapshot() {
    panel(Tab::Preint, |h| {
        let preset = h.state().doc.preset().clone();
        let range = histograms().0.range;
        let lut = preset.tf1d.lut(range, 128);
        let table = preintegrate(&lut, &preset.iso, &PreintParams::new(64, range, 0.5)).unwrap();
        h.state_mut().table = Some(table);
        h.state_mut().compute_ms = Some(3.0);
    });
}

#[test]
fn history_panel_snapshot() {
    panel(Tab::History, |h| {
        h.state_mut()
            .doc
            .edit("rename", |p| p.name = "renamed".into());
        h.state_mut()
            .doc
            .edit("iso 0: value", |p| p.iso[0].value += 1.0);
        h.state_mut().doc.undo();
    });
}

#[test]
fn help_panel_snapshot() {
    panel(Tab::Help, |_| {});
}
