//! Histogram benchmarks: 1D and 2D on a 512³ u16 phantom, a 256³ u8 hydrogen and a 256³ f32
//! Marschner–Lobb volume. Run with `cargo bench -p voltf-core --bench histogram`; throughput
//! is reported in voxels per second. Volumes are generated once, outside the timed loops.

use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use voltf_core::gradient::max_gradient_magnitude;
use voltf_core::histogram::{histogram_1d, histogram_2d};
use voltf_core::sample::{SampleKind, generate};
use voltf_core::{Progress, Volume};

/// Bins along each axis, as the workbench uses them.
const BINS: usize = 256;

fn bench_volume(c: &mut Criterion, label: &str, volume: &Volume) {
    let mut group = c.benchmark_group(label);
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(volume.voxel_count() as u64));
    let progress = Progress::new();
    group.bench_function("histogram_1d", |b| {
        b.iter(|| histogram_1d(volume, BINS, &progress));
    });
    group.bench_function("histogram_2d", |b| {
        b.iter(|| histogram_2d(volume, BINS, BINS, &progress));
    });
    group.bench_function("max_gradient", |b| {
        b.iter(|| max_gradient_magnitude(volume, &progress));
    });
    group.finish();
}

fn histograms(c: &mut Criterion) {
    // `VOLTF_BENCH=u16` (a label prefix) skips generating the other volumes, for profiling.
    let only = std::env::var("VOLTF_BENCH").unwrap_or_default();
    let volumes = [
        ("u16_512_phantom", SampleKind::Phantom, 512),
        ("u8_256_hydrogen", SampleKind::Hydrogen, 256),
        ("f32_256_marschner_lobb", SampleKind::MarschnerLobb, 256),
    ];
    for (label, kind, size) in volumes {
        if label.starts_with(&only) {
            bench_volume(c, label, &generate(kind, size));
        }
    }
}

criterion_group!(benches, histograms);
criterion_main!(benches);
