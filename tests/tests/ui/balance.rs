//! "Balance" in the real app (egui_kittest's wgpu harness on lavapipe): with the visibility on,
//! the 1D editor shows each feature's share of the still view; the button balances the two
//! features of the phantom (tissue in front of bone) in the background and applies the result
//! as one undo step, node positions kept, after which the view shows them in equal shares.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact positions are the point"
)]

use crate::app_support::{app, step_until, wait_ready};
use egui_kittest::kittest::Queryable as _;
use voltf_core::tf::OpacityNode;
use voltf_render::Technique;

#[test]
fn balance_is_one_undo_step_that_evens_the_shares() {
    let Some(mut harness) = app(
        "sample:phantom?size=48",
        "balance_is_one_undo_step_that_evens_the_shares",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    // Tissue (1000) fairly opaque in front of bone (2600).
    let nodes = vec![
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(800.0, 0.0),
        OpacityNode::linear(1000.0, 0.3),
        OpacityNode::linear(1200.0, 0.0),
        OpacityNode::linear(2200.0, 0.0),
        OpacityNode::linear(2600.0, 0.6),
        OpacityNode::linear(3000.0, 0.0),
    ];
    harness.state_mut().workbench.doc.edit("two features", |p| {
        p.render.technique = Technique::Post;
        p.positions = voltf_core::preset::Positions::Absolute;
        p.value_range = None;
        p.tf1d.gaussians.clear();
        p.tf1d.opacity = nodes.clone();
    });
    wait_ready(&mut harness);
    harness
        .state_mut()
        .workbench
        .editors
        .tf1d
        .overlay
        .show_visibility = true;
    step_until(&mut harness, "the two features' shares", |app| {
        app.workbench.editors.tf1d.overlay.shares.len() == 2
    });
    let shares: Vec<f64> = harness
        .state()
        .workbench
        .editors
        .tf1d
        .overlay
        .shares
        .iter()
        .map(|s| s.share)
        .collect();
    assert!(
        shares.iter().any(|s| (s - 0.5).abs() > 0.2),
        "the shares are even already: {shares:?}"
    );
    let steps_before = harness.state().workbench.doc.undo_descriptions().count();
    let before = harness.state().workbench.doc.preset().clone();
    harness.get_by_label("Balance").click();
    step_until(&mut harness, "the balance finishing", |app| {
        let b = &app.workbench.editors.tf1d.balance;
        !b.running && b.status.as_deref().is_some_and(|s| !s.ends_with("..."))
    });
    let wb = &harness.state().workbench;
    let status = wb.editors.tf1d.balance.status.clone().unwrap();
    assert!(
        status.starts_with("balanced"),
        "{status}: {:?}",
        wb.editors.tf1d.balance.detail
    );
    assert_eq!(
        wb.doc.undo_descriptions().count(),
        steps_before + 1,
        "one undo step"
    );
    assert_eq!(
        wb.doc.undo_descriptions().last(),
        Some("balance feature opacity")
    );
    let after = wb.doc.preset().tf1d.opacity.clone();
    assert_eq!(after.len(), nodes.len());
    for (a, b) in after.iter().zip(&nodes) {
        assert_eq!(a.x, b.x, "a node moved");
    }
    assert!(after != nodes, "no height changed");
    // The view, measured again once still, shows the two in equal shares (within 20 %).
    step_until(&mut harness, "equal shares in the new view", |app| {
        let shares = &app.workbench.editors.tf1d.overlay.shares;
        shares.len() == 2 && shares.iter().all(|s| (s.share - 0.5).abs() <= 0.1)
    });
    // Undo restores the preset before the balance.
    let wb = &mut harness.state_mut().workbench;
    assert!(wb.doc.undo());
    assert_eq!(wb.doc.preset(), &before);
}
