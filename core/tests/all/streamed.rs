//! Statistics and bricks of OME-Zarr images read chunk by chunk: the streamed histograms equal
//! the in-memory ones (over HTTP from a real server on 127.0.0.1, and in a child process whose
//! memory is capped below the volume's size), and the bricks equal those cut from the volume in
//! memory.

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the measured numbers are printed"
)]

use std::path::Path;
use std::sync::Arc;

use crate::common::{in_memory, serve, write_ome_zarr_u16};
use voltf_core::bricks::BrickRanges;
use voltf_core::bricks::pyramid::{BRICK_EDGE, BRICK_RANGE_MARGIN};
use voltf_core::bricks::pyramid::{BrickKey, BrickSource, VolumePyramid, brick_grid};
use voltf_core::histogram::boundary::{BoundaryStats, boundary_stats};
use voltf_core::histogram::streamed::histograms;
use voltf_core::histogram::{histogram_1d, histogram_2d};
use voltf_core::io::zarr::{Source, open};
use voltf_core::io::zarr_bricks::ZarrBricks;
use voltf_core::{Limits, Progress};

/// A blob, a ramp and hashed noise: every bin and brick border sees structure.
fn value(x: u64, y: u64, z: u64) -> u16 {
    let r2 = (x as f64 - 40.0).powi(2) + (y as f64 - 30.0).powi(2) + (z as f64 - 25.0).powi(2);
    let noise =
        (x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663) ^ z.wrapping_mul(83_492_791)) % 61;
    (3000.0 * (-r2 / 400.0).exp() + 4.0 * x as f64 + noise as f64) as u16
}

/// Equal counts; equal means up to the order of their floating-point sums (1e-9 relative).
#[expect(
    clippy::float_cmp,
    reason = "the edges come from the same extremes in any order"
)]
fn assert_boundary_close(a: &BoundaryStats, b: &BoundaryStats) {
    assert_eq!(a.counts, b.counts);
    assert_eq!(a.cells.counts, b.cells.counts);
    assert_eq!(a.value_range, b.value_range);
    for (x, y) in [(&a.g, &b.g), (&a.h, &b.h), (&a.cells.h, &b.cells.h)] {
        assert_eq!(x.len(), y.len());
        for (p, q) in x.iter().zip(y) {
            assert!((p - q).abs() <= 1e-9 * p.abs().max(q.abs()), "{p} vs {q}");
        }
    }
}

#[test]
fn streamed_histograms_over_http_equal_the_in_memory_ones_and_bricks_match() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("blob.zarr");
    let (dims, spacing) = ([96, 80, 70], [0.5, 0.5, 1.25]);
    // Chunks that divide no axis evenly.
    write_ome_zarr_u16(&root, dims, [32, 24, 20], spacing, value);
    let server = serve(dir.path().to_path_buf());
    let source = Source::parse(&format!("{}/blob.zarr", server.url)).unwrap();
    let image = open(&source).unwrap();
    let reader = image.level_reader(0).unwrap();
    let progress = Progress::new();
    let streamed = histograms(&reader, 128, 64, 48, &progress).unwrap();
    let volume = in_memory(dims, spacing, value);
    assert_eq!(
        streamed.one_d,
        histogram_1d(&volume, 128, &progress).unwrap()
    );
    assert_eq!(
        streamed.two_d,
        histogram_2d(&volume, 64, 48, &progress).unwrap()
    );
    assert_boundary_close(
        &streamed.boundary,
        &boundary_stats(&volume, 128, &progress).unwrap(),
    );
    assert_eq!(
        streamed.brick_ranges,
        BrickRanges::new(&volume, BRICK_EDGE, BRICK_RANGE_MARGIN, &progress).unwrap()
    );
    assert!(server.requests.load(std::sync::atomic::Ordering::SeqCst) > 10);

    // Bricks: every level-0 brick as the in-memory pyramid cuts it; the levels past the one
    // dataset come from it in memory, so they match too.
    let bricks = ZarrBricks::new(&image, &Limits::default(), &progress).unwrap();
    let reference = VolumePyramid::new(Arc::new(volume));
    assert_eq!(bricks.dims(), reference.dims());
    let grid = brick_grid(bricks.dims(), 0);
    for z in 0..grid[2] as u32 {
        for y in 0..grid[1] as u32 {
            for x in 0..grid[0] as u32 {
                let key = BrickKey {
                    level: 0,
                    index: [x, y, z],
                };
                assert_eq!(
                    bricks.brick(key).unwrap(),
                    reference.brick(key).unwrap(),
                    "{key:?}"
                );
            }
        }
    }
    let coarse = BrickKey {
        level: 2,
        index: [0; 3],
    };
    assert_eq!(
        bricks.brick(coarse).unwrap(),
        reference.brick(coarse).unwrap()
    );
}

/// The child's side of the capped test: the histograms of the image at `VOLTF_STREAM_CHILD`,
/// written as little-endian u64 counts (1D, 2D, then the boundary cells) to the file after the `;`, then the peak
/// resident set (VmHWM, KiB) on a last line of stderr.
fn child(spec: &str) {
    let (location, out) = spec.split_once(';').unwrap();
    let image = open(&Source::parse(location).unwrap()).unwrap();
    let reader = image.level_reader(0).unwrap();
    let streamed = histograms(&reader, 256, 128, 96, &Progress::new()).unwrap();
    let mut bytes = Vec::new();
    let counts = streamed.one_d.counts.iter().chain(&streamed.two_d.counts);
    for c in counts.chain(&streamed.boundary.cells.counts) {
        bytes.extend_from_slice(&c.to_le_bytes());
    }
    std::fs::write(out, bytes).unwrap();
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let peak = status
        .lines()
        .find(|l| l.starts_with("VmHWM"))
        .unwrap_or("VmHWM: ?");
    eprintln!("{peak}");
}

/// A 256 × 256 × 512 u16 image (64 MiB) in chunks of 64 × 64 × 32: the child process may
/// allocate at most 48 MiB (`ulimit -d`), less than the volume, and still gets every count of
/// the in-memory histograms and boundary cells. What the pass holds at once (and checks it may
/// allocate before it starts): two slabs of 32 slices as read (8 MiB) and the window's f32
/// copy of one (8 MiB), beside the tables.
#[test]
fn streamed_histograms_hold_under_a_memory_cap_below_the_volume() {
    if let Ok(spec) = std::env::var("VOLTF_STREAM_CHILD") {
        child(&spec);
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("big.zarr");
    let (dims, spacing) = ([256, 256, 512], [1.0, 1.0, 1.0]);
    write_ome_zarr_u16(&root, dims, [64, 64, 32], spacing, value);
    let volume_bytes = dims.iter().product::<u64>() * 2;
    let cap_kib = 48 * 1024;
    assert!(cap_kib * 1024 < volume_bytes);
    let out = dir.path().join("counts.bin");
    let exe = std::env::current_exe().unwrap();
    let output = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -d {cap_kib} && exec \"$0\" \"$@\""))
        .arg(&exe)
        .args([
            "--exact",
            // The test's name in the one integration test binary (module path, then name).
            "streamed::streamed_histograms_hold_under_a_memory_cap_below_the_volume",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(
            "VOLTF_STREAM_CHILD",
            format!("{};{}", root.display(), out.display()),
        )
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "the capped child failed: {stderr}");
    let peak = stderr
        .lines()
        .rev()
        .find(|l| l.starts_with("VmHWM"))
        .unwrap_or("?");
    eprintln!(
        "streamed histograms of {} MiB under a {} MiB cap: peak {peak}",
        volume_bytes >> 20,
        cap_kib >> 10
    );
    let bytes = std::fs::read(Path::new(&out)).unwrap();
    let counts: Vec<u64> = bytes
        .chunks_exact(8)
        .map(|b| u64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let volume = in_memory(dims, spacing, value);
    let progress = Progress::new();
    let one = histogram_1d(&volume, 256, &progress).unwrap();
    let two = histogram_2d(&volume, 128, 96, &progress).unwrap();
    let boundary = boundary_stats(&volume, 256, &progress).unwrap();
    let cells = boundary.cells.counts.len();
    assert_eq!(counts.len(), one.counts.len() + two.counts.len() + cells);
    assert_eq!(&counts[..256], one.counts.as_slice());
    assert_eq!(&counts[256..counts.len() - cells], two.counts.as_slice());
    assert_eq!(
        &counts[counts.len() - cells..],
        boundary.cells.counts.as_slice()
    );
}
