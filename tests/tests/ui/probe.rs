//! Probing and classifying by pointing in the real app (egui_kittest's wgpu harness on
//! lavapipe): hovering the viewport probes the ray under the pointer without blocking a frame
//! (the value agrees with a CPU trilinear sample of the volume at the probed voxel, and the
//! editors mark it), Shift+click adds a Gaussian (1D) or an ellipse (2D TF) there as one undo
//! step, and the 1D editor's "visibility" checkbox makes the viewport compute the visibility
//! histogram once the view is still.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use crate::app_support::{app, step_until, wait_ready};
use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use voltf::gui::WorkbenchApp;
use voltf_core::Volume;
use voltf_core::tf::{OpacityNode, WidgetShape};
use voltf_render::Technique;
use voltf_render::passes::query::ProbeHit;

/// Hovers the viewport's centre until its probe arrives.
fn probe_centre(harness: &mut Harness<'_, WorkbenchApp>) -> (Pos2, ProbeHit) {
    let centre = harness
        .state()
        .workbench
        .viewport
        .last_rect
        .unwrap()
        .center();
    harness.hover_at(centre);
    step_until(harness, "the probe arriving", |app| {
        app.workbench.viewport.probing.hit.is_some()
    });
    harness.run_steps(2);
    (
        centre,
        harness.state().workbench.viewport.probing.hit.unwrap(),
    )
}

/// Trilinear interpolation of the volume at a voxel position (voxel centres at integers).
fn trilinear(volume: &Volume, p: [f64; 3]) -> f64 {
    let dims = volume.dims();
    let mut i0 = [0usize; 3];
    let mut w = [0.0; 3];
    for a in 0..3 {
        let f = p[a].clamp(0.0, (dims[a] - 1) as f64);
        i0[a] = (f.floor() as usize).min(dims[a] - 1);
        w[a] = f - i0[a] as f64;
    }
    let mut v = 0.0;
    for corner in 0..8usize {
        let d: [usize; 3] = std::array::from_fn(|a| (corner >> a) & 1);
        let weight: f64 = (0..3)
            .map(|a| if d[a] == 1 { w[a] } else { 1.0 - w[a] })
            .product();
        let [x, y, z] = std::array::from_fn(|a| (i0[a] + d[a]).min(dims[a] - 1));
        v += weight * volume.value(x, y, z);
    }
    v
}

/// A Shift+click at `pos` (the modifier held over both frames of the click).
fn shift_click(harness: &mut Harness<'_, WorkbenchApp>, pos: Pos2) {
    harness.event(Event::ModifiersChanged(Modifiers::SHIFT));
    harness.step();
    for pressed in [true, false] {
        harness.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::SHIFT,
        });
        harness.step();
    }
    harness.event(Event::ModifiersChanged(Modifiers::NONE));
    harness.run_steps(3);
}

#[test]
fn hovering_probes_the_ray_and_marks_the_editors() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "hovering_probes_the_ray_and_marks_the_editors",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let (_, hit) = probe_centre(&mut harness);
    let wb = &harness.state().workbench;
    let volume = &wb.loaded().unwrap().volume;
    let [lo, hi] = volume.range();
    // The probed value is the volume's own value at the probed position (u8 volumes are
    // filtered by the sampler with 8-bit weights: 1 % of the range).
    let expected = trilinear(volume, hit.voxel);
    assert!(
        (hit.value - expected).abs() <= 0.01 * (hi - lo),
        "probe value {} at voxel {:?}, the volume has {expected} there",
        hit.value,
        hit.voxel
    );
    assert!(hit.gradient_magnitude >= 0.0 && hit.gradient_magnitude.is_finite());
    assert_eq!(wb.editors.tf1d.overlay.probe_value, Some(hit.value));
    assert_eq!(
        wb.editors.tf2d.probe_point,
        Some([hit.value, hit.gradient_magnitude])
    );
    // Off the volume, the probe finds nothing and the markers go.
    let corner = wb.viewport.last_rect.unwrap().left_top() + egui::vec2(3.0, 3.0);
    harness.hover_at(corner);
    step_until(&mut harness, "the corner's empty probe", |app| {
        app.workbench
            .viewport
            .report()
            .probe
            .is_some_and(|(_, h)| h.is_none())
    });
    harness.run_steps(2);
    let wb = &harness.state().workbench;
    assert!(wb.viewport.probing.hit.is_none());
    assert_eq!(wb.editors.tf1d.overlay.probe_value, None);
}

#[test]
fn shift_click_classifies_here_in_one_undo_step() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "shift_click_classifies_here_in_one_undo_step",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let (centre, hit) = probe_centre(&mut harness);
    let gaussians = harness.state().workbench.doc.preset().tf1d.gaussians.len();
    shift_click(&mut harness, centre);
    step_until(&mut harness, "the Gaussian", |app| {
        app.workbench.doc.preset().tf1d.gaussians.len() == gaussians + 1
    });
    let wb = &harness.state().workbench;
    let g = wb.doc.preset().tf1d.gaussians.last().unwrap();
    // The default preset is absolute: the centre is the probed value.
    assert!(
        (g.position - hit.value).abs() <= 1e-9,
        "Gaussian at {}, probe at {}",
        g.position,
        hit.value
    );
    harness.state_mut().workbench.doc.undo();
    harness.run_steps(2);
    assert_eq!(
        harness.state().workbench.doc.preset().tf1d.gaussians.len(),
        gaussians
    );

    // With the 2D TF technique: an ellipse at (value, |∇|).
    harness
        .state_mut()
        .workbench
        .doc
        .edit("technique tf2d", |p| p.render.technique = Technique::Tf2d);
    wait_ready(&mut harness);
    let (centre, hit) = probe_centre(&mut harness);
    let widgets = harness.state().workbench.doc.preset().tf2d.widgets.len();
    shift_click(&mut harness, centre);
    step_until(&mut harness, "the ellipse", |app| {
        app.workbench.doc.preset().tf2d.widgets.len() == widgets + 1
    });
    let wb = &harness.state().workbench;
    let widget = wb.doc.preset().tf2d.widgets.last().unwrap();
    let WidgetShape::Ellipse { center, .. } = widget.shape else {
        panic!("not an ellipse: {:?}", widget.shape);
    };
    let probe = wb.viewport.probing.hit.unwrap_or(hit);
    assert!(
        (center[0] - probe.value).abs() <= 1e-9
            && (center[1] - probe.gradient_magnitude).abs() <= 1e-9,
        "ellipse at {center:?}, probe at ({}, {})",
        probe.value,
        probe.gradient_magnitude
    );
    harness.state_mut().workbench.doc.undo();
    harness.run_steps(2);
    assert_eq!(
        harness.state().workbench.doc.preset().tf2d.widgets.len(),
        widgets
    );
}

#[test]
fn the_visibility_checkbox_computes_the_histogram_of_the_still_view() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "the_visibility_checkbox_computes_the_histogram_of_the_still_view",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    // Post-classification, opaque up to the middle of the range and transparent above it.
    let [lo, hi] = harness
        .state()
        .workbench
        .loaded()
        .unwrap()
        .histogram_1d
        .range;
    let mid = 0.5 * (lo + hi);
    harness
        .state_mut()
        .workbench
        .doc
        .edit("opaque below the middle", |p| {
            p.render.technique = Technique::Post;
            p.positions = voltf_core::preset::Positions::Absolute;
            p.tf1d.gaussians.clear();
            p.tf1d.opacity = vec![
                OpacityNode::linear(lo, 0.0),
                OpacityNode::linear(lo + 0.05 * (hi - lo), 0.5),
                OpacityNode::linear(mid, 0.5),
                OpacityNode::linear(mid + 0.01 * (hi - lo), 0.0),
                OpacityNode::linear(hi, 0.0),
            ];
        });
    wait_ready(&mut harness);
    harness.run_steps(5);
    assert!(
        harness
            .state()
            .workbench
            .viewport
            .report()
            .visibility
            .is_none(),
        "computed without being asked"
    );
    harness
        .state_mut()
        .workbench
        .editors
        .tf1d
        .overlay
        .show_visibility = true;
    step_until(&mut harness, "the visibility histogram", |app| {
        app.workbench.editors.tf1d.overlay.visibility.is_some()
    });
    let wb = &harness.state().workbench;
    let v = wb.editors.tf1d.overlay.visibility.as_ref().unwrap();
    let histogram = &wb.loaded().unwrap().histogram_1d;
    assert_eq!(v.bins.len(), histogram.counts.len());
    assert_eq!(v.range, histogram.range);
    let total = v.total();
    assert!(total > 0.0 && total <= 1.0 + 1e-6, "mean opacity {total}");
    // Nothing above the middle (two bins' margin: the LUT's texels) is visible.
    let bin_width = (hi - lo) / v.bins.len() as f64;
    let first_transparent = ((mid - lo) / bin_width) as usize + 4;
    let above: f64 = v.bins[first_transparent..].iter().sum();
    assert!(
        above == 0.0,
        "{above} visible above the transparent value {mid}"
    );
}
