//! Snapshot tests of egui panels: the one place the comparison thresholds live.
//!
//! Snapshots render with egui_kittest's wgpu renderer, which prefers a CPU adapter (Mesa
//! lavapipe), so the PNGs under `tests/tests/snapshots/` are the same on every machine that has
//! it. Regenerate them after an intended change with `UPDATE_SNAPSHOTS=1 cargo test --release
//! -p voltf-tests --test ui`, then look at each changed PNG before committing it.
//!
//! egui_kittest is a dev-dependency of this crate, so the comparison itself is the
//! [`crate::snapshot!`] macro, which expands in the test that calls it:
//!
//! ```ignore
//! voltf_tests::snapshot!(harness, "tf1d_editor");
//! ```

/// How far one pixel's colour may differ (egui_kittest's weighted squared YIQ distance) before
/// it counts as failing. egui_kittest's own default, which absorbs rounding between wgpu
/// backends but not a changed colour.
pub const THRESHOLD: f32 = 0.6;

/// How many pixels may fail [`THRESHOLD`]. A few, for anti-aliased text edges that differ
/// between lavapipe versions; a moved line or a changed widget fails many more.
pub const MAX_FAILED_PIXELS: usize = 8;

/// Whether snapshots can be rendered: there is a wgpu adapter. Without one the snapshot is
/// skipped with a loud notice, or fails when `VOLTF_REQUIRE_GPU=1` ([`crate::gpu::test_gpu`]).
pub fn available(test_name: &str) -> bool {
    crate::gpu::test_gpu(test_name).is_some()
}

/// Compares `harness`'s current frame with the snapshot `name` using [`THRESHOLD`] and
/// [`MAX_FAILED_PIXELS`] (after checking an adapter exists, [`available`]). The harness reports
/// a mismatch when it is dropped. The calling crate needs `egui_kittest` with its `wgpu` and
/// `snapshot` features.
#[macro_export]
macro_rules! snapshot {
    ($harness:expr, $name:expr) => {{
        let name: &str = $name;
        if $crate::snapshot::available(name) {
            let options = ::egui_kittest::SnapshotOptions::new()
                .threshold($crate::snapshot::THRESHOLD)
                .max_failed_pixels($crate::snapshot::MAX_FAILED_PIXELS);
            $harness.snapshot_options(name, &options);
        }
    }};
}
