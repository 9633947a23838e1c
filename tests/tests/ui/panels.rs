//! egui_kittest tests of the 2D editor, the iso table and the pre-integration panel, driving
//! the real document through AccessKit queries and pointer events.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use crate::support::{
    click_at, default_size, drag, harness, histograms, second_histogram, tab_title,
};
use egui::Key;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::editors::Tab;
use voltf::gui::editors::tf2d::{NewShape, editor_domain};
use voltf_core::preint::{PreintParams, preintegrate};
use voltf_core::preset::{PreintegrationMode, Preset};
use voltf_core::tf::two_d::Axis;
use voltf_core::tf::{OpacityNode, WidgetShape};

fn open_tab(harness: &mut egui_kittest::Harness<'_, crate::support::EditorState>, tab: Tab) {
    harness.get_by_label(tab_title(tab)).click();
    harness.run_steps(2);
    assert_eq!(harness.state().editors.tab, tab);
}

#[test]
fn the_toolbar_adds_a_triangle_and_dragging_its_body_moves_it() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Tf2d);
    harness.get_by_label("2D transfer function plot");
    harness.get_by_label("+ Triangle").click();
    harness.run_steps(2);

    let domain = editor_domain(harness.state().doc.preset(), &histograms().1);
    let widgets = &harness.state().doc.preset().tf2d.widgets;
    assert_eq!(widgets.len(), 1);
    assert_eq!(widgets[0], NewShape::Triangle.widget(&domain));
    let WidgetShape::Triangle {
        value,
        gradient_top,
        half_width,
        ..
    } = widgets[0].shape
    else {
        panic!("not a triangle: {:?}", widgets[0].shape);
    };
    // Placed in the middle of the value axis, its top at 60 % of the gradient range.
    let [v_lo, v_hi] = domain.value;
    let [g_lo, g_hi] = domain.gradient;
    assert!((value - 0.5 * (v_lo + v_hi)).abs() < 1e-9 * (v_hi - v_lo));
    assert!((gradient_top - (g_lo + 0.6 * (g_hi - g_lo))).abs() < 1e-9 * (g_hi - g_lo));
    assert!((half_width - 0.1 * (v_hi - v_lo)).abs() < 1e-9 * (v_hi - v_lo));
    harness.get_by_label("Widget 0: triangle");

    // Drag inside the triangle (halfway up its axis) 20 % of the plot width to the right.
    let t = harness.state().editors.tf2d.transform().unwrap();
    let from = t.screen([value, 0.5 * gradient_top]);
    let dx = 0.2 * t.rect.width();
    drag(&mut harness, from, from + egui::vec2(dx, -30.0), 6);
    let WidgetShape::Triangle {
        value: moved,
        gradient_top: top_after,
        ..
    } = harness.state().doc.preset().tf2d.widgets[0].shape
    else {
        panic!("not a triangle");
    };
    // The expected shift, from the plot's own extent: dx / width of the value range. A
    // triangle moves only along the value axis.
    let expected = value + f64::from(dx / t.rect.width()) * (v_hi - v_lo);
    assert!(
        (moved - expected).abs() < 1e-3 * (v_hi - v_lo),
        "{moved} vs {expected}"
    );
    assert_eq!(top_after, gradient_top);
    assert_eq!(
        harness.state().doc.undo_descriptions().collect::<Vec<_>>(),
        ["add triangle widget", "move widget 0"]
    );

    // Delete removes the selected widget.
    harness.key_press(Key::Delete);
    harness.run_steps(2);
    assert!(harness.state().doc.preset().tf2d.widgets.is_empty());
}

#[test]
fn every_shape_of_the_toolbar_is_created() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Tf2d);
    for shape in NewShape::ALL {
        harness.get_by_label(shape.label()).click();
        harness.run_steps(2);
    }
    let domain = editor_domain(harness.state().doc.preset(), &histograms().1);
    let widgets = &harness.state().doc.preset().tf2d.widgets;
    let expected: Vec<_> = NewShape::ALL.iter().map(|s| s.widget(&domain)).collect();
    assert_eq!(widgets, &expected);
    // Core validates what the editor made.
    harness.state().doc.preset().tf2d.validate().unwrap();
}

#[test]
fn dragging_a_box_corner_resizes_the_box() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Tf2d);
    harness.get_by_label("+ Box").click();
    harness.run_steps(2);
    let WidgetShape::Box { value, gradient } = harness.state().doc.preset().tf2d.widgets[0].shape
    else {
        panic!("not a box");
    };
    let t = harness.state().editors.tf2d.transform().unwrap();
    let corner = t.screen([value[1], gradient[1]]);
    let to = corner + egui::vec2(40.0, -20.0);
    drag(&mut harness, corner, to, 4);
    let WidgetShape::Box {
        value: v2,
        gradient: g2,
    } = harness.state().doc.preset().tf2d.widgets[0].shape
    else {
        panic!("not a box");
    };
    let [dv, dg] = t.domain.extent();
    assert_eq!(v2[0], value[0], "the low edges stay");
    assert_eq!(g2[0], gradient[0]);
    let expected_v = value[1] + f64::from(40.0 / t.rect.width()) * dv;
    let expected_g = gradient[1] + f64::from(20.0 / t.rect.height()) * dg;
    assert!(
        (v2[1] - expected_v).abs() < 1e-3 * dv,
        "{} vs {expected_v}",
        v2[1]
    );
    assert!(
        (g2[1] - expected_g).abs() < 1e-3 * dg,
        "{} vs {expected_g}",
        g2[1]
    );
}

#[test]
fn an_iso_row_is_added_and_its_colour_and_value_changed() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Iso);
    harness.get_by_label("+ Iso-surface").click();
    harness.run_steps(2);
    let range = voltf_core::histogram::percentile_range(&histograms().0, 0.99);
    let iso = harness.state().doc.preset().iso.clone();
    assert_eq!(iso.len(), 1);
    assert!((iso[0].value - 0.5 * (range[0] + range[1])).abs() < 1e-12);

    // The value slider takes a typed value through AccessKit.
    harness
        .get_by_label("iso 0 value")
        .set_value_accesskit(0.125);
    harness.run_steps(2);
    assert!((harness.state().doc.preset().iso[0].value - 0.125).abs() < 1e-9);

    // Open the front colour's picker and set its red channel to 0. egui's own picker draws a
    // clipboard emoji that the default fonts lack: allow tofu for it (only from here on).
    harness
        .ctx
        .set_missing_glyph_policy(egui::MissingGlyphPolicy::Tofu);
    harness.get_by_label("iso 0 front colour").click();
    harness.run_steps(2);
    let red = harness.get_by(|node| node.value().is_some_and(|v| v.starts_with("R ")));
    red.set_value_accesskit(0.0);
    harness.run_steps(2);
    let front = harness.state().doc.preset().iso[0].front;
    assert_eq!(front[0], 0.0, "{front:?}");
    assert_eq!(front[3], 1.0, "opacity untouched");
    assert_eq!(harness.state().doc.preset().iso[0].back, iso[0].back);
    let steps: Vec<String> = harness
        .state()
        .doc
        .undo_descriptions()
        .map(str::to_owned)
        .collect();
    assert_eq!(
        steps,
        ["add iso-surface", "iso 0: value", "iso 0: front colour"]
    );

    // The enabled box and the remove button.
    harness.get_by_label("iso 0 enabled").click();
    harness.run_steps(2);
    assert!(!harness.state().doc.preset().iso[0].enabled);
}

#[test]
fn the_skin_and_bone_preset_places_two_surfaces_by_the_data_range() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Iso);
    harness.get_by_label("Presets").click();
    harness.run_steps(2);
    harness.get_by_label("skin + bone").click();
    harness.run_steps(2);
    let [lo, hi] = voltf_core::histogram::percentile_range(&histograms().0, 0.99);
    let values: Vec<f64> = harness
        .state()
        .doc
        .preset()
        .iso
        .iter()
        .map(|s| s.value)
        .collect();
    assert_eq!(values.len(), 2);
    assert!((values[0] - (lo + 0.3 * (hi - lo))).abs() < 1e-9 * (hi - lo));
    assert!((values[1] - (lo + 0.7 * (hi - lo))).abs() < 1e-9 * (hi - lo));
}

#[test]
fn the_preint_panel_edits_mode_and_size_and_reports_the_table() {
    let [lo, hi] = histograms().0.range;
    let mut preset = Preset::default();
    preset.tf1d.opacity = vec![OpacityNode::linear(lo, 0.0), OpacityNode::linear(hi, 1.0)];
    preset.tf1d.colors = vec![
        voltf_core::tf::ColorNode {
            x: lo,
            rgb: [1.0, 0.0, 0.0],
        },
        voltf_core::tf::ColorNode {
            x: hi,
            rgb: [0.0, 0.0, 1.0],
        },
    ];
    let lut = preset.tf1d.lut([lo, hi], 64);
    let mut params = PreintParams::new(32, [lo, hi], 0.5);
    params.mode = PreintegrationMode::Fast;
    let table = preintegrate(&lut, &[], &params).unwrap();
    let bleeding = table.bleeding_entries;

    let mut harness = harness(preset, default_size());
    harness.state_mut().table = Some(table);
    harness.state_mut().compute_ms = Some(12.5);
    open_tab(&mut harness, Tab::Preint);
    harness.get_by_label("computed in 12.5 ms");
    harness.get_by_label_contains("32 × 32 entries · fast");
    harness.get_by_label_contains(&format!("{bleeding} of 1024 entries"));

    harness.get_by_label("fast").click();
    harness.run_steps(2);
    assert_eq!(
        harness.state().doc.preset().render.preintegration.mode,
        PreintegrationMode::Fast
    );
    harness.get_by_label("512").click();
    harness.run_steps(2);
    assert_eq!(harness.state().doc.preset().render.preintegration.size, 512);
    assert_eq!(
        harness.state().doc.undo_descriptions().collect::<Vec<_>>(),
        ["pre-integration: fast", "pre-integration size 512"]
    );
}

#[test]
fn iso_values_are_marked_on_the_1d_plot_and_clicks_there_still_add_nodes() {
    // The marker is drawn, not interactive: a click on it adds an opacity node as anywhere.
    let mut preset = Preset::default();
    let [lo, hi] = histograms().0.range;
    preset.iso = voltf::gui::editors::iso::IsoPreset::SkinAndBone.surfaces([lo, hi]);
    let mut harness = harness(preset, default_size());
    let t = harness.state().editors.tf1d.transform().unwrap();
    let x = harness.state().doc.preset().iso[0].value;
    click_at(&mut harness, t.point(x, 0.5));
    let nodes = &harness.state().doc.preset().tf1d.opacity;
    assert_eq!(nodes.len(), 1);
    let bin = (t.view[1] - t.view[0]) / f64::from(t.rect.width());
    assert!((nodes[0].x - x).abs() < bin);
}

#[test]
fn a_polygon_is_drawn_by_clicking_its_vertices() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Tf2d);
    harness.get_by_label("Draw polygon").click();
    harness.run_steps(2);
    let t = harness.state().editors.tf2d.transform().unwrap();
    let corners: [(f32, f32); 3] = [(0.2, 0.2), (0.6, 0.25), (0.4, 0.7)];
    for (fx, fy) in corners {
        let p = t.rect.left_top() + egui::vec2(fx * t.rect.width(), fy * t.rect.height());
        click_at(&mut harness, p);
    }
    harness.get_by_label("3 vertices");
    harness.get_by_label("Finish").click();
    harness.run_steps(2);
    let widgets = &harness.state().doc.preset().tf2d.widgets;
    assert_eq!(widgets.len(), 1);
    let WidgetShape::Polygon { points } = &widgets[0].shape else {
        panic!("not a polygon");
    };
    // Each vertex where it was clicked: value from the left edge, gradient up from the bottom.
    let [v_lo, v_hi] = t.domain.value;
    let [g_lo, g_hi] = t.domain.gradient;
    for (point, (fx, fy)) in points.iter().zip(corners) {
        let v = v_lo + f64::from(fx) * (v_hi - v_lo);
        let g = g_lo + (1.0 - f64::from(fy)) * (g_hi - g_lo);
        assert!((point[0] - v).abs() < 1e-3 * (v_hi - v_lo), "{point:?}");
        assert!((point[1] - g).abs() < 1e-3 * (g_hi - g_lo), "{point:?}");
    }
    assert_eq!(
        harness.state().doc.undo_descriptions().collect::<Vec<_>>(),
        ["draw polygon widget"]
    );
}

#[test]
fn suggest_and_suggest_widgets_place_the_boundaries_in_one_undo_step_each() {
    let stats = crate::support::boundary();
    let sigma = stats.blur_sigma();
    assert!(sigma > 0.0);
    let mut preset = Preset::default();
    preset.tf1d.opacity = vec![
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(255.0, 1.0),
    ];
    let colors = preset.tf1d.colors.clone();
    let mut harness = harness(preset, default_size());

    // 1D: the emphasis opacity replaces the nodes; colours stay.
    harness.get_by_label("Suggest").click();
    harness.run_steps(2);
    let tf = harness.state().doc.preset().tf1d.clone();
    let want = voltf_core::tf::suggest::suggested_opacity(stats, sigma, 0.6);
    assert_eq!(tf.opacity, want);
    assert_eq!(tf.colors, colors);
    assert!(
        tf.opacity.iter().any(|n| n.a > 0.5),
        "no boundary made opaque"
    );
    // The opacity is (within the nodes' tolerance) 0 wherever the statistics see no boundary.
    for (p, centre) in stats.position().iter().zip(stats.centres()) {
        if p.is_none() {
            let a = tf.opacity_at(centre);
            assert!(
                a <= voltf_core::tf::suggest::NODE_TOLERANCE,
                "opacity {a} at {centre}, no boundary there"
            );
        }
    }

    // 2D: one triangle per strong boundary, distinct colours.
    open_tab(&mut harness, Tab::Tf2d);
    harness.get_by_label("Suggest widgets").click();
    harness.run_steps(2);
    let widgets = harness.state().doc.preset().tf2d.widgets.clone();
    let found: Vec<_> = voltf_core::tf::suggest::boundaries(stats, sigma, 0.6)
        .into_iter()
        .filter(|b| b.strong)
        .collect();
    assert!(!found.is_empty());
    assert_eq!(widgets.len(), found.len());
    for (w, b) in widgets.iter().zip(&found) {
        let WidgetShape::Triangle { value, .. } = w.shape else {
            panic!("not a triangle: {:?}", w.shape);
        };
        assert_eq!(value, b.value);
    }
    for (i, a) in widgets.iter().enumerate() {
        for b in &widgets[i + 1..widgets.len().min(i + 8)] {
            assert_ne!(a.color, b.color, "two neighbouring widgets share a colour");
        }
    }

    // Each was one step: two undos bring the ramp back.
    harness.state_mut().doc.undo();
    assert!(harness.state().doc.preset().tf2d.widgets.is_empty());
    harness.state_mut().doc.undo();
    assert_eq!(harness.state().doc.preset().tf1d.opacity.len(), 2);
}

#[test]
fn suggest_uses_the_tent_the_user_sets() {
    let stats = crate::support::boundary();
    let sigma = stats.blur_sigma();
    let mut harness = harness(Preset::default(), default_size());
    harness.state_mut().editors.tf1d.suggest = voltf::gui::editors::tf1d::SuggestTent {
        width_sigmas: 2.0,
        height: 0.3,
    };
    harness.get_by_label("Suggest").click();
    harness.run_steps(2);
    let want = voltf_core::tf::suggest::suggested_opacity(stats, 2.0 * sigma, 0.3);
    let got = &harness.state().doc.preset().tf1d.opacity;
    assert_eq!(got, &want);
    let top = got.iter().map(|n| n.a).fold(0.0, f64::max);
    assert!((top - 0.3).abs() < 0.05, "the tallest node is {top}");
}

#[test]
fn the_vertical_axis_becomes_f2_keeping_widgets_in_place_and_a_window_selects_on_the_third() {
    let mut harness = harness(Preset::default(), default_size());
    open_tab(&mut harness, Tab::Tf2d);
    harness.get_by_label("+ Box").click();
    harness.run_steps(2);
    let before = harness.state().doc.preset().tf2d.widgets[0].clone();
    let WidgetShape::Box { gradient: g0, .. } = before.shape else {
        panic!("not a box");
    };
    let from = histograms().1.gradient_range;
    let to = second_histogram().gradient_range;
    assert!(to[0] < 0.0 && to[1] > 0.0, "f″ spans both signs: {to:?}");

    harness.get_by_label("vertical axis").click();
    harness.run_steps(2);
    harness
        .get_by_label("second derivative f'' along the gradient")
        .click();
    harness.run_steps(3);
    let tf = &harness.state().doc.preset().tf2d;
    assert_eq!(tf.axis, Axis::SecondDerivative);
    let WidgetShape::Box { gradient: g1, .. } = tf.widgets[0].shape else {
        panic!("not a box");
    };
    // The same fraction of the new axis as of the old (a hand-written linear map).
    for (a, b) in g0.iter().zip(g1) {
        let fraction = (a - from[0]) / (from[1] - from[0]);
        let expected = to[0] + fraction * (to[1] - to[0]);
        assert!(
            (b - expected).abs() < 1e-9 * (to[1] - to[0]),
            "{b} against {expected}"
        );
    }

    // A third axis (|∇f| now), then a window on it for the box.
    harness.get_by_label("third axis").click();
    harness.run_steps(2);
    harness.get_by_label("gradient magnitude").click();
    harness.run_steps(3);
    assert_eq!(
        harness.state().doc.preset().tf2d.third,
        Some(Axis::GradientMagnitude)
    );
    harness.get_by_label("window on gradient magnitude").click();
    harness.run_steps(3);
    let window = harness.state().doc.preset().tf2d.widgets[0].window.unwrap();
    // The default window: the middle half of the |∇f| axis.
    let span = from[1] - from[0];
    assert!((window.range[0] - (from[0] + 0.25 * span)).abs() < 1e-9 * span);
    assert!((window.range[1] - (from[1] - 0.25 * span)).abs() < 1e-9 * span);
    harness.state().doc.preset().tf2d.validate().unwrap();

    // Each change was one undo step: three undos give back the plain box over |∇f|.
    for _ in 0..3 {
        harness.state_mut().doc.undo();
    }
    harness.run_steps(2);
    let tf = &harness.state().doc.preset().tf2d;
    assert_eq!((tf.axis, tf.third), (Axis::GradientMagnitude, None));
    assert_eq!(tf.widgets[0], before);
}
