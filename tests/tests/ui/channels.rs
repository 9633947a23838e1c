//! The channels pane in the workbench, on the two-channel OME-Zarr zarr-python wrote (a ball
//! in channel 0, a ramp along x in channel 1): the image opens with a TF per channel, the
//! scene classifies each channel with its own TF, the pane picks the channel the 1D editor
//! edits (the editor then edits that channel's TF over that channel's values, and nothing
//! else), hiding a channel is one undo step that draws the other alone, and on the GPU the
//! hidden channel's colour leaves the viewport.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::Workbench;
use voltf::gui::editors::tf1d::target::TfTarget;
use voltf_core::preset::Preset;
use voltf_core::tf::Lut1d;

use super::support::wait_until;

fn two_channels() -> String {
    voltf_tests::data::test_data()
        .join("channels/two-channel.zarr")
        .to_string_lossy()
        .into_owned()
}

/// The workbench `height` points tall (1400 wide) with its session in a temporary folder
/// (kept alive by the second value), the two-channel image opened.
fn opened(height: f32) -> (Harness<'static, Workbench>, tempfile::TempDir) {
    let config = tempfile::tempdir().unwrap();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, height))
        .build_ui_state(
            |ui, workbench: &mut Workbench| workbench.ui(ui),
            Workbench::default(),
        );
    harness
        .state_mut()
        .start_session(Some(config.path().join("session.json")));
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, &two_channels());
    wait_until(&mut harness, "loading", |wb| {
        !wb.is_busy() && wb.loaded().is_some()
    });
    (harness, config)
}

/// Channel `c`'s LUT as the preset's entry gives it over the channel's own values, computed
/// here from core's TF (the scene must draw exactly this).
fn channel_lut(preset: &Preset, c: usize, range: [f64; 2]) -> Lut1d {
    let entry = preset.channels.iter().find(|e| e.channel == c).unwrap();
    entry
        .tf1d
        .lut(range, preset.render.preintegration.lut_size())
}

#[test]
fn the_channels_pane_chooses_what_the_1d_editor_edits_and_what_is_drawn() {
    let (mut harness, _config) = opened(860.0);
    let ranges: Vec<[f64; 2]> = {
        let loaded = harness.state().loaded().unwrap();
        let channels = loaded.channels.as_ref().expect("both channels are kept");
        channels.volumes.iter().map(|v| v.range()).collect()
    };
    assert_eq!(ranges, [[0.0, 100.0], [0.0, 190.0]]);
    let preset = harness.state().doc.preset().clone();
    let listed: Vec<(usize, bool)> = preset
        .channels
        .iter()
        .map(|e| (e.channel, e.visible))
        .collect();
    assert_eq!(
        listed,
        [(0, true), (1, true)],
        "a TF per channel, both drawn"
    );
    assert_eq!(harness.state().editors.tf1d.target, TfTarget::Channel(0));

    // The scene classifies each channel with its own TF, in the preset's order.
    harness.run_steps(2);
    let tables = harness.state().scene.tables().clone();
    let luts = &tables
        .channels
        .as_ref()
        .expect("the channels' tables")
        .value
        .luts;
    assert_eq!(luts.len(), 2);
    for (c, range) in ranges.iter().enumerate() {
        assert_eq!(
            luts[c],
            channel_lut(&preset, c, *range),
            "channel {c}'s LUT"
        );
    }

    // The pane makes the 1D editor edit channel 1: over channel 1's values.
    harness.get_by_label("Channels").click();
    harness.run_steps(2);
    harness.get_by_label("edit channel 1").click();
    harness.run_steps(2);
    assert_eq!(harness.state().editors.tf1d.target, TfTarget::Channel(1));
    harness.get_by_label("1D TF").click();
    harness.run_steps(2);
    let view = harness.state().editors.tf1d.transform().unwrap().view;
    assert!(
        view.iter()
            .zip(ranges[1])
            .all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs().max(1.0)),
        "the editor spans channel 1's values: {view:?} against {:?}",
        ranges[1]
    );
    // A click on the plot adds a node to channel 1's TF, and to nothing else.
    let before = harness.state().doc.preset().clone();
    harness.get_by_label("1D transfer function plot").click();
    harness.run_steps(2);
    let after = harness.state().doc.preset().clone();
    let nodes = |p: &Preset, c: usize| p.channels[c].tf1d.opacity.len();
    assert_eq!(nodes(&after, 1), nodes(&before, 1) + 1);
    assert_eq!(after.channels[0], before.channels[0]);
    assert_eq!(after.tf1d, before.tf1d, "the volume's own TF is not edited");
    // The scene's channel 1 table follows the edit.
    let luts = harness.state().scene.tables().channels.clone().unwrap();
    assert_eq!(luts.value.luts[1], channel_lut(&after, 1, ranges[1]));

    // Hiding channel 1 is one undo step; the view then draws channel 0 alone as a scalar
    // volume with channel 0's TF.
    harness.get_by_label("Channels").click();
    harness.run_steps(2);
    let steps = harness.state().doc.undo_descriptions().count();
    harness.get_by_label("channel 1 visible").click();
    harness.run_steps(3);
    let hidden = harness.state().doc.preset().clone();
    assert!(!hidden.channels[1].visible);
    assert_eq!(harness.state().doc.undo_descriptions().count(), steps + 1);
    let tables = harness.state().scene.tables().clone();
    assert!(
        tables.channels.is_none(),
        "one channel drawn: no channel tables"
    );
    assert_eq!(
        *tables.lut.unwrap().value,
        channel_lut(&hidden, 0, ranges[0]),
        "channel 0 drawn alone with its own TF"
    );
    harness.state_mut().doc.undo();
    harness.run_steps(3);
    assert_eq!(*harness.state().doc.preset(), after, "undone exactly");
    assert!(harness.state().scene.tables().channels.is_some());
}

/// On the GPU: both channels drawn show the ramp's magenta beside the ball's green; with the
/// ramp hidden no pixel of the viewport is magenta, and the ball is green.
#[test]
fn a_hidden_channel_leaves_the_viewport() {
    use super::app_support::{app, wait_ready};
    let source: &'static str = Box::leak(two_channels().into_boxed_str());
    let Some(mut harness) = app(source, "a_hidden_channel_leaves_the_viewport") else {
        return;
    };
    wait_ready(&mut harness);
    // Magenta: red and blue well above green (the orientation marker's red x and blue z axes
    // are one or the other; a highlight on the green ball adds to all three).
    let magenta = |pixels: &[[u8; 3]]| {
        pixels
            .iter()
            .map(|p| p.map(i32::from))
            .filter(|[r, g, b]| *r > g + 40 && *b > g + 40)
            .count()
    };
    let green = |pixels: &[[u8; 3]]| {
        pixels
            .iter()
            .map(|p| p.map(i32::from))
            .filter(|[r, g, b]| *g > r + 40 && *g > b + 40)
            .count()
    };
    let (both, _) = super::viewport::viewport_pixels(&mut harness);
    assert!(magenta(&both) > 100, "the ramp's magenta is drawn");
    harness
        .state_mut()
        .workbench
        .doc
        .edit("hide channel 1", |p| {
            p.channels[1].visible = false;
        });
    // The edit's tables are asked for on the next UI frames.
    harness.run_steps(2);
    wait_ready(&mut harness);
    let (one, _) = super::viewport::viewport_pixels(&mut harness);
    assert_eq!(magenta(&one), 0, "channel 1 hidden: nothing of its colour");
    assert!(green(&one) > 100, "the ball is drawn in green");
}

/// The 2D editor edits the selected channel's 2D TF: a widget goes into that channel's entry
/// only, its vertical axis may read the other channel's value (over the joint histogram of
/// the two, computed in the background), the widget keeps its place in the plane, and the
/// scene then classifies channel 0 with a 2D TF over (channel 0, channel 1).
#[test]
fn the_2d_editor_pairs_a_channel_with_another() {
    use voltf_core::tf::WidgetShape;
    use voltf_core::tf::two_d::Axis;
    use voltf_render::ChannelAxis;

    let (mut harness, _config) = opened(900.0);
    assert_eq!(harness.state().editors.tf1d.target, TfTarget::Channel(0));
    harness.get_by_label("2D TF").click();
    harness.run_steps(2);
    let before = harness.state().doc.preset().clone();
    harness.get_by_label("+ Box").click();
    harness.run_steps(2);
    let added = harness.state().doc.preset().clone();
    assert_eq!(
        added.channels[0].tf2d.widgets.len(),
        1,
        "into channel 0's TF"
    );
    assert_eq!(
        added.tf2d, before.tf2d,
        "the volume's own 2D TF is not edited"
    );
    assert_eq!(added.channels[1], before.channels[1]);
    let WidgetShape::Box { gradient: g0, .. } = added.channels[0].tf2d.widgets[0].shape else {
        panic!("not a box");
    };
    let from = harness
        .state()
        .editors
        .tf2d
        .transform()
        .unwrap()
        .domain
        .gradient;

    harness.get_by_label("vertical axis").click();
    harness.run_steps(2);
    harness.get_by_label("channel 1's value").click();
    harness.run_steps(3);
    let paired = harness.state().doc.preset().clone();
    assert_eq!(paired.channels[0].tf2d.axis, Axis::Channel(1));
    wait_until(&mut harness, "the joint histogram", |wb| {
        wb.channel_plane(0, Axis::Channel(1)).is_some()
    });
    harness.run_steps(2);
    // The joint histogram of the two channels, as core counts it.
    let (c0, c1) = {
        let channels = harness.state().loaded().unwrap().channels.as_ref().unwrap();
        (
            std::sync::Arc::clone(&channels.volumes[0]),
            std::sync::Arc::clone(&channels.volumes[1]),
        )
    };
    let joint = voltf_core::histogram::histogram_2d_channels(
        &c0,
        &c1,
        256,
        128,
        &voltf_core::Progress::new(),
    )
    .unwrap();
    assert_eq!(
        harness.state().channel_plane(0, Axis::Channel(1)),
        Some(&joint)
    );
    let to = harness
        .state()
        .editors
        .tf2d
        .transform()
        .unwrap()
        .domain
        .gradient;
    assert_eq!(
        to.map(f64::to_bits),
        joint.gradient_range.map(f64::to_bits),
        "the plane spans channel 1's values"
    );
    // The box keeps its place: the same fractions of the new axis (a hand-written map).
    let WidgetShape::Box { gradient: g1, .. } = paired.channels[0].tf2d.widgets[0].shape else {
        panic!("not a box");
    };
    for (a, b) in g0.iter().zip(g1) {
        let expected = to[0] + (a - from[0]) / (from[1] - from[0]) * (to[1] - to[0]);
        assert!(
            (b - expected).abs() < 1e-9 * (to[1] - to[0]),
            "{b} against {expected}"
        );
    }

    // With the 2D TF technique the scene classifies channel 0 by the pair, channel 1 by its
    // 1D TF.
    harness.state_mut().doc.edit("2D TF technique", |p| {
        p.render.technique = voltf_core::preset::Technique::Tf2d;
    });
    harness.run_steps(3);
    let tables = harness.state().scene.tables().channels.clone().unwrap();
    let tf2d = &tables.value.tf2d;
    assert_eq!(tf2d.len(), 2);
    assert_eq!(
        tf2d[0].as_ref().map(|t| t.axis),
        Some(ChannelAxis::Drawn(1))
    );
    assert!(tf2d[1].is_none(), "channel 1 has no widgets: its 1D TF");

    // A third axis for channel 0 (its own |∇|) and a window on it for the box (Kniss's 3D TF):
    // the scene's table for channel 0 gets its layers over the channel's |∇| extent.
    harness.get_by_label("third axis").click();
    harness.run_steps(2);
    harness.get_by_label("gradient magnitude").click();
    harness.run_steps(3);
    assert_eq!(
        harness.state().doc.preset().channels[0].tf2d.third,
        Some(Axis::GradientMagnitude)
    );
    harness.get_by_label("window on gradient magnitude").click();
    harness.run_steps(3);
    let windowed = harness.state().doc.preset().clone();
    assert!(windowed.channels[0].tf2d.widgets[0].window.is_some());
    assert_eq!(
        windowed.tf2d, before.tf2d,
        "the volume's own 2D TF is not edited"
    );
    let tables = harness.state().scene.tables().channels.clone().unwrap();
    let one = tables.value.tf2d[0].as_ref().unwrap();
    assert_eq!(one.third, Some(ChannelAxis::GradientMagnitude));
    assert_eq!(one.table.depth, voltf_render::TF2D_LAYERS);
    let gradient_max = harness
        .state()
        .loaded()
        .unwrap()
        .channels
        .as_ref()
        .unwrap()
        .gradient_max[0];
    assert_eq!(
        one.table.third_range.map(f64::to_bits),
        [0.0, gradient_max].map(f64::to_bits)
    );

    // Five undos: the window, the third axis, the technique, the axis, the box.
    for _ in 0..5 {
        harness.state_mut().doc.undo();
    }
    harness.run_steps(2);
    assert_eq!(*harness.state().doc.preset(), before, "undone exactly");
}

/// Compare mode's columns draw what the main view draws: both channels, each with its own TF
/// (the post-classified column gets every channel's LUT over its own values).
#[test]
fn compare_columns_draw_every_channel() {
    let (mut harness, _config) = opened(860.0);
    harness.state_mut().compare = Some(voltf::gui::workbench::compare::Compare::default());
    harness.run_steps(3);
    let preset = harness.state().doc.preset().clone();
    let compare = harness.state().compare.as_ref().unwrap();
    let column = compare.scenes[0].tables();
    let luts = &column
        .channels
        .as_ref()
        .expect("the column draws the channels")
        .value
        .luts;
    assert_eq!(luts.len(), 2);
    for (c, range) in [[0.0, 100.0], [0.0, 190.0]].into_iter().enumerate() {
        assert_eq!(luts[c], channel_lut(&preset, c, range), "channel {c}'s LUT");
    }
}
