//! egui_kittest tests of the 1D editor driving the real state: clicks and drags on the plot
//! change the document's Tf1d where the plot's transform says they should, one undo step per
//! gesture.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use crate::support::{click_at, default_size, drag, harness, histograms, right_click_at};
use egui::{Key, Modifiers, pos2};
use egui_kittest::kittest::Queryable as _;
use voltf_core::preset::Preset;
use voltf_core::tf::{ColorNode, OpacityNode};

/// A preset with two opacity nodes and two colour stops spanning the sample's range.
fn two_node_preset() -> Preset {
    let [lo, hi] = histograms().0.range;
    let mut preset = Preset::default();
    preset.tf1d.opacity = vec![OpacityNode::linear(lo, 0.0), OpacityNode::linear(hi, 0.8)];
    preset.tf1d.colors = vec![
        ColorNode {
            x: lo,
            rgb: [0.0, 0.0, 1.0],
        },
        ColorNode {
            x: hi,
            rgb: [1.0, 1.0, 0.0],
        },
    ];
    preset
}

/// Data value and opacity at screen point `p` of the plot, computed here from the plot's
/// rectangle and view (not with the editor's own inverse).
fn expected_at(rect: egui::Rect, view: [f64; 2], p: egui::Pos2) -> (f64, f64) {
    let x = view[0] + f64::from((p.x - rect.left()) / rect.width()) * (view[1] - view[0]);
    let a = f64::from((rect.bottom() - p.y) / rect.height());
    (x, a)
}

#[test]
fn clicking_the_plot_adds_a_node_where_the_pointer_is() {
    let mut harness = harness(two_node_preset(), default_size());
    harness.get_by_label("1D transfer function plot");
    let t = harness.state().editors.tf1d.transform().unwrap();
    let p = t.rect.left_top() + egui::vec2(t.rect.width() * 0.37, t.rect.height() * 0.4);
    click_at(&mut harness, p);

    let (x, a) = expected_at(t.rect, t.view, p);
    let nodes = &harness.state().doc.preset().tf1d.opacity;
    assert_eq!(nodes.len(), 3, "{nodes:?}");
    let node = nodes[1];
    let bin = (t.view[1] - t.view[0]) / f64::from(t.rect.width());
    assert!((node.x - x).abs() < bin, "node at {} expected {x}", node.x);
    assert!((node.a - a).abs() < 0.01, "opacity {} expected {a}", node.a);
    assert!((a - 0.6).abs() < 0.01, "the click was 40 % down the plot");
    // The TF that core evaluates passes through the new node.
    let tf = &harness.state().doc.preset().tf1d;
    assert!((tf.opacity_at(node.x) - node.a).abs() < 1e-12);
    assert_eq!(
        harness.state().doc.undo_descriptions().collect::<Vec<_>>(),
        ["add opacity node 1"]
    );
}

#[test]
fn dragging_a_node_moves_it_in_one_undo_step_and_undo_restores_it() {
    let preset = {
        let mut p = two_node_preset();
        let [lo, hi] = histograms().0.range;
        p.tf1d
            .opacity
            .insert(1, OpacityNode::linear(lo + 0.5 * (hi - lo), 0.5));
        p
    };
    let before = preset.clone();
    let mut harness = harness(preset, default_size());
    let t = harness.state().editors.tf1d.transform().unwrap();
    let node = before.tf1d.opacity[1];
    let from = t.point(node.x, node.a);
    let to = from + egui::vec2(-0.15 * t.rect.width(), -0.25 * t.rect.height());
    drag(&mut harness, from, to, 8);

    let (x, a) = expected_at(t.rect, t.view, to);
    let moved = harness.state().doc.preset().tf1d.opacity[1];
    let bin = (t.view[1] - t.view[0]) / f64::from(t.rect.width());
    assert!((moved.x - x).abs() < bin, "x {} expected {x}", moved.x);
    assert!((moved.a - a).abs() < 0.01, "a {} expected {a}", moved.a);
    assert!((moved.a - 0.75).abs() < 0.01);
    assert_eq!(
        harness.state().doc.undo_descriptions().collect::<Vec<_>>(),
        ["move opacity node 1"],
        "a drag of eight frames is one step"
    );

    // Ctrl+Z restores the exact preset, Ctrl+Shift+Z the moved one.
    let after = harness.state().doc.preset().clone();
    harness.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().doc.preset(), &before);
    harness.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().doc.preset(), &after);
}

#[test]
fn a_dragged_node_stays_between_its_neighbours() {
    let [lo, hi] = histograms().0.range;
    let mut preset = two_node_preset();
    let mid = lo + 0.5 * (hi - lo);
    preset.tf1d.opacity.insert(1, OpacityNode::linear(mid, 0.5));
    preset
        .tf1d
        .opacity
        .insert(2, OpacityNode::linear(lo + 0.6 * (hi - lo), 0.5));
    let mut harness = harness(preset, default_size());
    let t = harness.state().editors.tf1d.transform().unwrap();
    let from = t.point(mid, 0.5);
    // Far to the right, past node 2, and above the top.
    drag(
        &mut harness,
        from,
        from + egui::vec2(0.45 * t.rect.width(), -400.0),
        6,
    );
    let nodes = &harness.state().doc.preset().tf1d.opacity;
    assert_eq!(nodes[1].x, nodes[2].x, "clamped at the right neighbour");
    assert_eq!(nodes[1].a, 1.0, "opacity clamped to 1");
    assert!(harness.state().doc.preset().tf1d.is_sorted());
}

#[test]
fn delete_and_the_context_menu_remove_the_selected_node() {
    let [lo, hi] = histograms().0.range;
    let mut preset = two_node_preset();
    preset
        .tf1d
        .opacity
        .insert(1, OpacityNode::linear(lo + 0.3 * (hi - lo), 0.4));
    preset
        .tf1d
        .opacity
        .insert(2, OpacityNode::linear(lo + 0.7 * (hi - lo), 0.6));
    let mut harness = harness(preset.clone(), default_size());
    let t = harness.state().editors.tf1d.transform().unwrap();

    // Click selects node 1 (and adds nothing); Delete removes it.
    click_at(&mut harness, t.point(preset.tf1d.opacity[1].x, 0.4));
    assert_eq!(harness.state().doc.preset().tf1d.opacity.len(), 4);
    harness.get_by_label("Opacity node 1");
    harness.key_press(Key::Delete);
    harness.run_steps(2);
    let expected: Vec<OpacityNode> = [0, 2, 3].iter().map(|&k| preset.tf1d.opacity[k]).collect();
    assert_eq!(harness.state().doc.preset().tf1d.opacity, expected);

    // Right-click on the former node 2 (now 1), then "Remove opacity node 1" in its menu.
    right_click_at(&mut harness, t.point(preset.tf1d.opacity[2].x, 0.6));
    harness.get_by_label("Remove opacity node 1").click();
    harness.run_steps(2);
    let expected: Vec<OpacityNode> = [0, 3].iter().map(|&k| preset.tf1d.opacity[k]).collect();
    assert_eq!(harness.state().doc.preset().tf1d.opacity, expected);
}

#[test]
fn clicking_the_colour_bar_adds_a_stop_with_the_tf_colour_there() {
    let preset = two_node_preset();
    let mut harness = harness(preset.clone(), default_size());
    let t = harness.state().editors.tf1d.transform().unwrap();
    let bar = harness.state().editors.tf1d.color_bar_rect().unwrap();
    let p = pos2(t.rect.left() + 0.25 * t.rect.width(), bar.top() + 6.0);
    click_at(&mut harness, p);
    let colors = &harness.state().doc.preset().tf1d.colors;
    assert_eq!(colors.len(), 3);
    let (x, _) = expected_at(t.rect, t.view, p);
    let bin = (t.view[1] - t.view[0]) / f64::from(t.rect.width());
    assert!((colors[1].x - x).abs() < bin);
    // Between blue and yellow, a quarter of the way: the colour core interpolates there.
    let rgb = preset.tf1d.color_at(colors[1].x);
    for (got, want) in colors[1].rgb.iter().zip(rgb) {
        assert!((got - want).abs() < 1e-12, "{:?} vs {rgb:?}", colors[1].rgb);
    }
    harness.get_by_label("Colour stop 1");
}

#[test]
fn a_gaussian_is_added_and_its_peak_dragged() {
    let mut harness = harness(two_node_preset(), default_size());
    harness.get_by_label("+ Gaussian").click();
    harness.run_steps(2);
    let g = harness.state().doc.preset().tf1d.gaussians[0];
    let t = harness.state().editors.tf1d.transform().unwrap();
    let (lo, hi) = (t.view[0], t.view[1]);
    assert!((g.position - 0.5 * (lo + hi)).abs() < 1e-9 * (hi - lo));
    assert!((g.height - 0.5).abs() < 1e-12);

    let from = t.point(g.position, g.height);
    let to = from + egui::vec2(0.1 * t.rect.width(), -0.2 * t.rect.height());
    drag(&mut harness, from, to, 5);
    let (x, a) = expected_at(t.rect, t.view, to);
    let moved = harness.state().doc.preset().tf1d.gaussians[0];
    let bin = (hi - lo) / f64::from(t.rect.width());
    assert!((moved.position - x).abs() < bin);
    assert!((moved.height - a).abs() < 0.01);
    assert_eq!(moved.width, g.width, "moving the peak keeps the width");
}

#[test]
fn zoom_to_data_shows_the_central_99_percent() {
    let mut harness = harness(two_node_preset(), default_size());
    harness.get_by_label("Zoom to data").click();
    harness.run_steps(2);
    let t = harness.state().editors.tf1d.transform().unwrap();
    let expected = voltf_core::histogram::percentile_range(&histograms().0, 0.99);
    assert_eq!(t.view, expected);
    harness.get_by_label("Full range").click();
    harness.run_steps(2);
    let t = harness.state().editors.tf1d.transform().unwrap();
    assert_eq!(t.view, histograms().0.range);
}

#[test]
fn scrolling_zooms_the_value_axis_around_the_pointer() {
    let mut harness = harness(two_node_preset(), default_size());
    let before = harness.state().editors.tf1d.transform().unwrap();
    let pointer = before.rect.left_top() + egui::vec2(0.3 * before.rect.width(), 20.0);
    let anchor = before.value_at(pointer.x);
    harness.hover_at(pointer);
    harness.step();
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: Modifiers::NONE,
    });
    harness.run_steps(30);
    let after = harness.state().editors.tf1d.transform().unwrap();
    let span_before = before.view[1] - before.view[0];
    let span_after = after.view[1] - after.view[0];
    assert!(
        span_after < 0.9 * span_before,
        "{span_before} -> {span_after}"
    );
    // The value under the pointer stays under it.
    let moved = (after.value_at(pointer.x) - anchor).abs();
    assert!(moved < 1e-6 * span_before, "anchor moved by {moved}");
    // A zoomed view still maps clicks through the same transform: a node lands at the pointer.
    click_at(&mut harness, pointer);
    let node = harness.state().doc.preset().tf1d.opacity[1];
    let bin = span_after / f64::from(after.rect.width());
    assert!((node.x - anchor).abs() < bin, "{} vs {anchor}", node.x);
}

#[test]
fn a_log_opacity_axis_maps_heights_to_decades() {
    let mut harness = harness(two_node_preset(), default_size());
    harness.get_by_label("log opacity").click();
    harness.run_steps(2);
    let t = harness.state().editors.tf1d.transform().unwrap();
    assert!(t.log_opacity);
    // Two thirds up the plot is 10^(−3 + 3 · 2/3) = 0.1 on the 0.001…1 log axis.
    let p = pos2(
        t.rect.left() + 0.5 * t.rect.width(),
        t.rect.bottom() - 2.0 / 3.0 * t.rect.height(),
    );
    click_at(&mut harness, p);
    let node = harness.state().doc.preset().tf1d.opacity[1];
    assert!((node.a - 0.1).abs() < 0.003, "{}", node.a);
}

#[test]
fn the_colour_space_picker_changes_the_interpolation() {
    let mut harness = harness(two_node_preset(), default_size());
    // The picker shows with a selected colour stop: select stop 0 on the colour bar.
    let t = harness.state().editors.tf1d.transform().unwrap();
    let bar = harness.state().editors.tf1d.color_bar_rect().unwrap();
    let [lo, _] = histograms().0.range;
    click_at(&mut harness, pos2(t.screen_x(lo) + 2.0, bar.top() + 6.0));
    harness.get_by_label("Colour stop 0");
    // A combo box's accessible value is its selected text.
    harness
        .get_by(|n| n.value().is_some_and(|v| v == "RGB colours"))
        .click();
    harness.run_steps(2);
    harness.get_by_label("Lab").click();
    harness.run_steps(2);
    let tf = &harness.state().doc.preset().tf1d;
    assert_eq!(tf.color_space, voltf_core::tf::ColorSpace::Lab);
    // Halfway between blue and yellow, Lab and RGB interpolation differ (core computes both).
    let [lo, hi] = histograms().0.range;
    let mid = 0.5 * (lo + hi);
    let mut rgb_tf = tf.clone();
    rgb_tf.color_space = voltf_core::tf::ColorSpace::Rgb;
    let (lab, rgb) = (tf.color_at(mid), rgb_tf.color_at(mid));
    assert!(
        lab.iter().zip(rgb).any(|(a, b)| (a - b).abs() > 0.01),
        "{lab:?} {rgb:?}"
    );
    assert_eq!(
        harness.state().doc.undo_descriptions().collect::<Vec<_>>(),
        ["colour space Lab"]
    );
}

#[test]
fn a_colour_map_replaces_the_stops_across_the_range() {
    let mut harness = harness(two_node_preset(), default_size());
    harness
        .get_by(|n| n.value().is_some_and(|v| v == "Colour map"))
        .click();
    harness.run_steps(2);
    harness.get_by_label("viridis").click();
    harness.run_steps(2);
    let range = histograms().0.range;
    let viridis = voltf_core::tf::colormap::by_name("viridis").unwrap();
    let tf = &harness.state().doc.preset().tf1d;
    assert_eq!(tf.colors, viridis.color_nodes(range));
    assert_eq!(tf.color_space, viridis.color_space);
    assert_eq!(
        tf.opacity,
        two_node_preset().tf1d.opacity,
        "opacity untouched"
    );
}
