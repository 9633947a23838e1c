//! Loading a gzip NRRD must be limited by decompression, not by copies: this compares
//! `io::load` on a 512³ u16 gzip NRRD with decompressing the same bytes alone into a buffer.
//!
//! `cargo bench -p voltf-core --bench load` (set `VOLTF_BENCH_LOAD_SIZE` for another size).

#![expect(
    clippy::unwrap_used,
    reason = "benchmark setup: a failure should stop the run"
)]

use std::io::{BufRead as _, BufReader, Read as _};
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use voltf_core::io::nrrd_write::{NrrdEncoding, write};
use voltf_core::io::{LoadOptions, load};
use voltf_core::{Limits, Progress};

fn size() -> usize {
    std::env::var("VOLTF_BENCH_LOAD_SIZE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(512)
}

/// Decompresses the data section of an attached NRRD (after the blank line) into a buffer of
/// the right size: the floor any reader can reach.
fn decompress_only(path: &Path, bytes: usize) -> usize {
    let file = std::fs::File::open(path).unwrap();
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut line = String::new();
    loop {
        line.clear();
        reader.read_line(&mut line).unwrap();
        if line.trim().is_empty() {
            break;
        }
    }
    let mut out = vec![0u8; bytes];
    flate2::read::MultiGzDecoder::new(reader)
        .read_exact(&mut out)
        .unwrap();
    out.len()
}

fn bench_load(c: &mut Criterion) {
    let n = size();
    let spec = voltf_core::sample::SampleSpec::parse(&format!("phantom?size={n}")).unwrap();
    let volume = spec.generate(Limits::default(), &Progress::new()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("phantom.nrrd");
    write(&volume, &path, NrrdEncoding::Gzip).unwrap();
    let bytes = volume.voxel_count() * volume.voxel_type().size_bytes();
    let path_str = path.to_str().unwrap().to_owned();

    let mut group = c.benchmark_group(format!("load_gzip_nrrd_{n}^3_{}", volume.voxel_type()));
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(8));
    group.throughput(Throughput::Bytes(bytes as u64));
    group.bench_function("io::load", |b| {
        b.iter(|| load(&path_str, &LoadOptions::default(), &Progress::new()).unwrap());
    });
    group.bench_function("decompress_only", |b| {
        b.iter(|| decompress_only(&path, bytes));
    });
    group.finish();
}

criterion_group!(benches, bench_load);
criterion_main!(benches);
