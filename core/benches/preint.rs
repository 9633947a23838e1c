//! Pre-integration benchmarks: exact and fast tables of 256² and 1024² entries for a CT-like
//! TF (seven opacity nodes, a Gaussian, six colour nodes over [−1024, 3071]), and the same for a
//! seeded random TF (64 opacity and 32 colour nodes, the high-frequency case of the report's
//! Fig. 39). The TF enters as a LUT of N entries over the range; d = 1 world unit,
//! opacity unit distance 1. The `preint_shapes` group times exact and fast tables of 256² and
//! 1024² entries for the LUT shapes of the accuracy tests (`core/tests/all/preint.rs`: a smooth
//! ramp, a thin peak, a step and an opaque band over [0, 255]), since the exact method's cell
//! plan depends on how sharply the TF changes. The `preint_random40` group times the TF the
//! targets are set on: `core/benches/data/random-40.json` (40 colour and 40 opacity nodes at
//! random over [0, 1000]), integrated from the TF itself at d = 0.5, as
//! `voltf preintegrate --preset core/benches/data/random-40.json --step 0.5 --time` does. Run with
//! `cargo bench -p voltf-core --bench preint`; throughput is reported in table entries per
//! second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use voltf_core::Progress;
use voltf_core::preint::{PreintParams, PreintegrationMode, preintegrate, preintegrate_tf};
use voltf_core::tf::{ColorNode, ColorSpace, Gaussian, Lut1d, OpacityNode, Tf1d};

/// The data range of the table, as for a CT volume in Hounsfield units.
const RANGE: [f64; 2] = [-1024.0, 3071.0];

/// Segment length, world units.
const STEP_LEN_WORLD: f64 = 1.0;

/// Air transparent, fat and soft tissue faint, a Gaussian on contrast-enhanced vessels, bone
/// nearly opaque.
fn ct_tf() -> Tf1d {
    let opacity = [
        (-1024.0, 0.0),
        (-500.0, 0.0),
        (-100.0, 0.05),
        (40.0, 0.12),
        (200.0, 0.02),
        (700.0, 0.85),
        (3071.0, 0.95),
    ]
    .into_iter()
    .map(|(x, a)| OpacityNode::linear(x, a))
    .collect();
    let colors = [
        (-1024.0, [0.0, 0.0, 0.0]),
        (-100.0, [0.9, 0.75, 0.45]),
        (40.0, [0.75, 0.25, 0.2]),
        (300.0, [0.95, 0.55, 0.45]),
        (700.0, [1.0, 0.95, 0.85]),
        (3071.0, [1.0, 1.0, 1.0]),
    ]
    .into_iter()
    .map(|(x, rgb)| ColorNode { x, rgb })
    .collect();
    Tf1d {
        color_space: ColorSpace::Rgb,
        colors,
        opacity,
        gaussians: vec![Gaussian::new(250.0, 0.4, 60.0)],
    }
}

/// SplitMix64: a fixed seed gives the same TF on every run.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 64 opacity nodes and 32 colour nodes at random values and heights, evenly spread on average.
fn random_tf(seed: u64) -> Tf1d {
    // Node k of `count` lies at a random place in the k-th of `count` equal parts of the range,
    // so the nodes come out sorted.
    fn at(k: usize, count: usize, rng: &mut SplitMix64) -> f64 {
        let t = (k as f64 + rng.next_unit()) / count as f64;
        RANGE[0] + t * (RANGE[1] - RANGE[0])
    }
    let mut rng = SplitMix64(seed);
    let opacity = (0..64)
        .map(|k| {
            let x = at(k, 64, &mut rng);
            OpacityNode::linear(x, rng.next_unit())
        })
        .collect();
    let colors = (0..32)
        .map(|k| ColorNode {
            x: at(k, 32, &mut rng),
            rgb: [rng.next_unit(), rng.next_unit(), rng.next_unit()],
        })
        .collect();
    Tf1d {
        color_space: ColorSpace::Rgb,
        colors,
        opacity,
        gaussians: Vec::new(),
    }
}

/// The data range of the `preint_shapes` tables, as for an 8-bit volume.
const SHAPE_RANGE: [f64; 2] = [0.0, 255.0];

/// A TF as a function of the data value: the RGBA of the texel centred there.
type Shape = fn(f64) -> [f32; 4];

/// The LUT shapes of the accuracy tests, as functions of the data value over [`SHAPE_RANGE`].
const SHAPES: [(&str, Shape); 4] = [
    ("smooth_ramp", |s| {
        let t = (s / 255.0) as f32;
        [t, 1.0 - t, 0.5, 0.6 * t]
    }),
    ("thin_peak", |s| {
        let on = (s - 100.5).abs() < 1.0;
        [1.0, 0.8, 0.2, if on { 0.95 } else { 0.0 }]
    }),
    ("step", |s| {
        if s < 128.0 {
            [1.0, 0.0, 0.0, 0.05]
        } else {
            [0.0, 0.2, 1.0, 0.8]
        }
    }),
    ("opaque_band", |s| {
        let on = (60.0..70.0).contains(&s);
        [0.3, 0.9, 0.4, if on { 1.0 } else { 0.02 }]
    }),
];

/// "exact" or "fast", for benchmark names.
fn mode_name(mode: PreintegrationMode) -> &'static str {
    match mode {
        PreintegrationMode::Exact => "exact",
        PreintegrationMode::Fast => "fast",
    }
}

/// A benchmark group with the settings every table group uses.
fn table_group<'a>(
    c: &'a mut Criterion,
    group_name: &str,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(group_name);
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    group
}

fn bench_table(
    c: &mut Criterion,
    group_name: &str,
    tf: &Tf1d,
    cases: &[(PreintegrationMode, usize, usize)],
) {
    let mut group = table_group(c, group_name);
    for &(mode, n, lut_size) in cases {
        let params = PreintParams {
            mode,
            ..PreintParams::new(n, RANGE, STEP_LEN_WORLD)
        };
        let mode_name = mode_name(mode);
        group.throughput(Throughput::Elements((n * n) as u64));
        if lut_size == 0 {
            // The path `voltf preintegrate` and the workbench take: the TF itself.
            group.bench_function(format!("{mode_name}_{n}_tf"), |b| {
                b.iter(|| {
                    preintegrate_tf(black_box(tf), &[], black_box(&params), &Progress::new())
                });
            });
            continue;
        }
        let lut: Lut1d = tf.lut(RANGE, lut_size);
        let name = if lut_size == n {
            format!("{mode_name}_{n}")
        } else {
            format!("{mode_name}_{n}_lut{lut_size}")
        };
        group.bench_function(name, |b| {
            b.iter(|| preintegrate(black_box(&lut), &[], black_box(&params)));
        });
    }
    group.finish();
}

fn tables(c: &mut Criterion) {
    use PreintegrationMode::{Exact, Fast};
    bench_table(
        c,
        "preint_ct",
        &ct_tf(),
        &[
            (Exact, 256, 256),
            (Exact, 1024, 1024),
            (Fast, 256, 256),
            (Fast, 1024, 1024),
            (Exact, 256, 1024),
            (Fast, 256, 1024),
            // LUT size 0: the TF itself, what `voltf preintegrate` and the workbench integrate.
            (Exact, 256, 0),
            (Exact, 1024, 0),
            (Fast, 256, 0),
        ],
    );
    bench_table(
        c,
        "preint_random",
        &random_tf(0x5eed),
        &[
            (Exact, 256, 256),
            (Exact, 1024, 1024),
            (Fast, 256, 256),
            (Fast, 1024, 1024),
            (Exact, 256, 0),
            (Exact, 1024, 0),
        ],
    );
}

/// The 40 + 40-node random TF of `core/benches/data/random-40.json` from the TF itself, at
/// d = 0.5 over its [0, 1000]: the path and the TF of the pre-integration targets.
fn random40(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/random-40.json");
    let preset = match voltf_core::preset::files::load(&path, None, None) {
        Ok(imported) => imported.preset,
        Err(e) => panic!("{e}"),
    };
    let range = preset.value_range.unwrap_or([0.0, 1000.0]);
    let mut group = table_group(c, "preint_random40");
    for n in [256, 1024] {
        let params = PreintParams {
            opacity_unit_distance: preset.opacity_unit_distance,
            ..PreintParams::new(n, range, 0.5)
        };
        group.throughput(Throughput::Elements((n * n) as u64));
        group.bench_function(format!("exact_{n}_tf"), |b| {
            b.iter(|| {
                preintegrate_tf(
                    black_box(&preset.tf1d),
                    &[],
                    black_box(&params),
                    &Progress::new(),
                )
            });
        });
    }
    group.finish();
}

/// Each of [`SHAPES`] tabulated at N texels, exact and fast, N = 256 and 1024.
fn shapes(c: &mut Criterion) {
    let mut group = table_group(c, "preint_shapes");
    for (shape, f) in SHAPES {
        for n in [256, 1024] {
            let lut = Lut1d {
                range: SHAPE_RANGE,
                rgba: (0..n)
                    .map(|k| f(Lut1d::texel_center(SHAPE_RANGE, n, k)))
                    .collect(),
            };
            for mode in [PreintegrationMode::Exact, PreintegrationMode::Fast] {
                let params = PreintParams {
                    mode,
                    ..PreintParams::new(n, SHAPE_RANGE, STEP_LEN_WORLD)
                };
                group.throughput(Throughput::Elements((n * n) as u64));
                group.bench_function(format!("{shape}_{}_{n}", mode_name(mode)), |b| {
                    b.iter(|| preintegrate(black_box(&lut), &[], black_box(&params)));
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, random40, tables, shapes);
criterion_main!(benches);
