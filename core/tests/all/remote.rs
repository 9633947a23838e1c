//! OME-Zarr over HTTP from a server that misbehaves (`fault_server`): with every fault met
//! (resets mid-body, short bodies, 503s, stalls, redirects) on a seeded share of requests,
//! the image read, its range-requested shards and its streamed histograms equal the
//! in-memory ones; a server that keeps failing fails the read in one line naming the chunk's
//! URL, after the configured tries and within the worst-case time.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::Path;
use std::time::{Duration, Instant};

use crate::common::{in_memory, write_ome_zarr_u16_sharded};
use crate::fault_server::{Fault, FaultServer, Plan, serve_faulty};
use voltf_core::histogram::histogram_1d;
use voltf_core::histogram::streamed::histograms;
use voltf_core::io::http_store::Network;
use voltf_core::io::zarr::{Source, open};
use voltf_core::{Limits, Progress, Volume};

const DIMS: [u64; 3] = [40, 36, 30];
const SPACING: [f64; 3] = [0.8, 0.8, 1.5];

fn value(x: u64, y: u64, z: u64) -> u16 {
    (x * 37 + y * 101 + z * 997 + (x * y * z) % 13) as u16
}

/// FNV-1a of `text` and `k`, seeded.
fn hash(seed: u64, text: &str, k: u32) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325 ^ seed;
    for b in text.bytes().chain(k.to_le_bytes()) {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Each path fails its first 0, 1 or 2 requests (seeded), each with a seeded fault.
fn seeded(seed: u64) -> Box<Plan> {
    Box::new(move |path: &str, before: u32| {
        let faulty = (hash(seed, path, u32::MAX) % 3) as u32;
        if before < faulty {
            Fault::ALL[(hash(seed, path, before) % Fault::ALL.len() as u64) as usize]
        } else {
            Fault::None
        }
    })
}

/// Patient enough for three faults in a row, quick to give up on a stall.
fn network(attempts: u32) -> Network {
    Network {
        connect_timeout: Duration::from_secs(2),
        request_timeout: Duration::from_secs(1),
        attempts,
        first_backoff: Duration::from_millis(20),
    }
}

/// The image at `root` below `server`, read whole with `network`.
fn read(server: &FaultServer, root: &Path, network: Network) -> Result<Volume, String> {
    let name = root.file_name().unwrap().to_str().unwrap();
    let mut source = Source::parse(&format!("{}/{name}", server.url)).unwrap();
    source.network = network;
    let image = open(&source).map_err(|e| e.to_string())?;
    image
        .read_level(0, name, &Limits::default(), &Progress::new())
        .map_err(|e| e.to_string())
}

#[test]
fn a_flaky_server_serves_the_image_the_files_hold() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.zarr");
    let sharded = dir.path().join("sharded.zarr");
    write_ome_zarr_u16_sharded(&plain, DIMS, [16, 16, 16], None, SPACING, value);
    write_ome_zarr_u16_sharded(
        &sharded,
        DIMS,
        [32, 32, 32],
        Some([16, 16, 16]),
        SPACING,
        value,
    );
    let server = serve_faulty(dir.path().to_path_buf(), Duration::from_secs(2), seeded(7));
    let reference = in_memory(DIMS, SPACING, value);
    for root in [&plain, &sharded] {
        let volume = read(&server, root, network(4)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(volume.dims(), reference.dims());
        assert_eq!(volume.data(), reference.data(), "{}", root.display());
    }
    // The shards were read by byte range: inner chunks and the index at the end.
    let log = server.log.lock().unwrap().clone();
    assert!(log.iter().any(|(p, _)| p.starts_with("/sharded.zarr/0/c/")));

    // The streamed pass, over the same flaky server.
    let mut source = Source::parse(&format!("{}/plain.zarr", server.url)).unwrap();
    source.network = network(4);
    let reader = open(&source).unwrap().level_reader(0).unwrap();
    let progress = Progress::new();
    let streamed = histograms(&reader, 64, 32, 16, &progress).unwrap();
    assert_eq!(
        streamed.one_d,
        histogram_1d(&reference, 64, &progress).unwrap()
    );
    for fault in Fault::ALL {
        assert!(server.count(fault) > 0, "{fault:?} never happened");
    }
}

#[test]
fn a_server_that_keeps_failing_fails_in_one_line_naming_the_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("down.zarr");
    write_ome_zarr_u16_sharded(&root, DIMS, [16, 16, 16], None, SPACING, value);
    // Metadata is served; every chunk answers 503.
    let plan: Box<Plan> = Box::new(|path: &str, _| {
        if path.contains("/c/") {
            Fault::Unavailable
        } else {
            Fault::None
        }
    });
    let server = serve_faulty(dir.path().to_path_buf(), Duration::from_secs(2), plan);
    let error = read(&server, &root, network(3)).unwrap_err();
    assert!(!error.contains('\n'), "{error}");
    assert!(
        error.contains(&format!("{}/down.zarr/0/c/", server.url)),
        "{error}"
    );
    assert!(
        error.contains("503") && error.contains("after 3 attempts"),
        "{error}"
    );
    // The failing chunk was asked exactly three times.
    let log = server.log.lock().unwrap().clone();
    let failing = error
        .split_whitespace()
        .find(|w| w.contains("/0/c/"))
        .unwrap()
        .trim_end_matches(':')
        .trim_start_matches(&server.url)
        .to_owned();
    assert_eq!(
        log.iter().filter(|(p, _)| *p == failing).count(),
        3,
        "{failing}"
    );

    // A server that stalls on every chunk: each try times out, and the read gives up within
    // the worst case (two tries of a second, a 20 ms wait), with some room for a slow machine.
    let plan: Box<Plan> = Box::new(|path: &str, _| {
        if path.contains("/c/") {
            Fault::Stall
        } else {
            Fault::None
        }
    });
    let server = serve_faulty(dir.path().to_path_buf(), Duration::from_secs(5), plan);
    let network = network(2);
    let started = Instant::now();
    let error = read(&server, &root, network).unwrap_err();
    let took = started.elapsed();
    assert!(
        error.contains("timed out") && error.contains("after 2 attempts"),
        "{error}"
    );
    assert!(!error.contains('\n'), "{error}");
    assert!(
        took < network.worst_case() + Duration::from_secs(2),
        "{took:?}"
    );
}

#[test]
fn a_missing_chunk_is_the_fill_value_and_a_forbidden_one_is_not_retried() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("holes.zarr");
    write_ome_zarr_u16_sharded(&root, DIMS, [16, 16, 16], None, SPACING, value);
    // Zarr: a chunk that is not there is all fill value (0 here).
    std::fs::remove_file(root.join("0/c/0/0/0")).unwrap();
    let server = serve_faulty(dir.path().to_path_buf(), Duration::ZERO, seeded(3));
    let volume = read(&server, &root, network(4)).unwrap();
    let reference = in_memory(DIMS, SPACING, |x, y, z| {
        if x < 16 && y < 16 && z < 16 {
            0
        } else {
            value(x, y, z)
        }
    });
    assert_eq!(volume.data(), reference.data());

    let plan: Box<Plan> = Box::new(|path: &str, _| {
        if path.ends_with("/c/1/1/1") {
            Fault::Forbidden
        } else {
            Fault::None
        }
    });
    let server = serve_faulty(dir.path().to_path_buf(), Duration::ZERO, plan);
    let error = read(&server, &root, network(4)).unwrap_err();
    assert!(
        error.contains("403") && !error.contains("attempts"),
        "{error}"
    );
    let log = server.log.lock().unwrap().clone();
    assert_eq!(
        log.iter().filter(|(p, _)| p.ends_with("/c/1/1/1")).count(),
        1
    );
}
