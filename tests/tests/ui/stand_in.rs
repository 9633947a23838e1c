//! An OME-Zarr image larger than the GPU budget in the workbench (no GPU needed): it opens on a
//! coarser level standing in, then the full resolution's histograms and boundary statistics,
//! streamed in the background, replace the stand-in's, and the bricks receive the full
//! resolution's brick ranges. The workbench's budget is smaller than the image.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use egui_kittest::Harness;
use voltf::gui::Workbench;
use voltf::gui::workbench::budget::Budget;
use voltf_core::Progress;
use voltf_core::bricks::BrickRanges;
use voltf_core::bricks::pyramid::{BRICK_EDGE, BRICK_RANGE_MARGIN, BrickSource};
use voltf_core::histogram::boundary::boundary_stats;
use voltf_core::histogram::{histogram_1d, histogram_2d};
use voltf_core::io::LoadOptions;

use super::support::wait_until;

/// zarr-python's OME-Zarr v0.4 fixture: 32 × 24 × 16 u16, levels halving every axis.
const IMAGE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/formats/ome-v04.zarr");

#[test]
fn a_large_image_opens_on_a_stand_in_and_gets_its_full_resolution_statistics() {
    // 20 KiB: level 0 (12 288 voxels, 48 KiB as a float texture) does not fit, level 1 does.
    let mut workbench = Workbench::default();
    workbench.budget = Budget::from_command_line(20 << 10);
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_ui_state(|ui, workbench: &mut Workbench| workbench.ui(ui), workbench);
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, IMAGE);
    wait_until(&mut harness, "the load", |w| {
        !w.is_busy() && w.loaded().is_some()
    });
    let loaded = harness.state().loaded().unwrap();
    assert_eq!(loaded.volume.dims(), [16, 12, 8], "level 1 stands in");
    let bricks = loaded.bricks.clone().expect("the image is bricked");
    assert_eq!(bricks.dims(), [32, 24, 16]);
    assert!(
        !loaded.stand_in || bricks.ranges().is_none(),
        "no ranges before the streamed pass"
    );
    let bins = loaded.histogram_1d.counts.len();
    let [value_bins, gradient_bins] = [
        loaded.histogram_2d.value_bins,
        loaded.histogram_2d.gradient_bins,
    ];

    wait_until(&mut harness, "the full-resolution statistics", |w| {
        w.loaded().is_some_and(|l| !l.stand_in)
    });
    let full = voltf_core::io::load(
        &format!("{IMAGE}?level=0"),
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap();
    let progress = Progress::new();
    let loaded = harness.state().loaded().unwrap();
    assert_eq!(
        loaded.histogram_1d,
        histogram_1d(&full, bins, &progress).unwrap()
    );
    assert_eq!(
        loaded.histogram_2d,
        histogram_2d(&full, value_bins, gradient_bins, &progress).unwrap()
    );
    let boundary = boundary_stats(&full, bins, &progress).unwrap();
    assert_eq!(loaded.boundary.counts, boundary.counts);
    assert_eq!(loaded.boundary.cells.counts, boundary.cells.counts);
    assert_eq!(
        bricks.ranges().as_deref(),
        Some(&BrickRanges::new(&full, BRICK_EDGE, BRICK_RANGE_MARGIN, &progress).unwrap())
    );
}
