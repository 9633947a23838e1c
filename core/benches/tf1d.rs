//! 1D TF rasterization benchmark: lookup tables of 256 and 4096 entries for a TF of ten opacity
//! nodes (mixed midpoints and sharpnesses), three Gaussians and eight colour nodes, in RGB and
//! in Lab (where every texel converts back from Lab). Run with
//! `cargo bench -p voltf-core --bench tf1d`; throughput is reported in texels per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use voltf_core::tf::{ColorNode, ColorSpace, Gaussian, OpacityNode, Tf1d};

/// The data range of the table, as for a CT volume in Hounsfield units.
const RANGE: [f64; 2] = [-1024.0, 3071.0];

fn bench_tf(color_space: ColorSpace) -> Tf1d {
    let opacity = (0..10)
        .map(|i| {
            let i = f64::from(i);
            OpacityNode {
                x: -1000.0 + 400.0 * i,
                a: (0.37 * i).sin().abs(),
                midpoint: 0.3 + 0.04 * i,
                sharpness: [0.0, 0.5, 1.0, 0.2][(i as usize) % 4],
            }
        })
        .collect();
    let colors = (0..8)
        .map(|i| {
            let t = f64::from(i) / 7.0;
            ColorNode {
                x: RANGE[0] + t * (RANGE[1] - RANGE[0]),
                rgb: [t, (3.0 * t).sin().abs(), 1.0 - t],
            }
        })
        .collect();
    let gaussians = vec![
        Gaussian::new(40.0, 0.5, 80.0),
        Gaussian {
            x_bias: 0.3,
            ..Gaussian::new(400.0, 0.3, 150.0)
        },
        Gaussian {
            y_bias: 1.5,
            ..Gaussian::new(1500.0, 0.8, 300.0)
        },
    ];
    Tf1d {
        color_space,
        colors,
        opacity,
        gaussians,
    }
}

fn luts(c: &mut Criterion) {
    for (label, space) in [("rgb", ColorSpace::Rgb), ("lab", ColorSpace::Lab)] {
        let tf = bench_tf(space);
        let mut group = c.benchmark_group(format!("tf1d_lut_{label}"));
        group
            .sample_size(20)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(2));
        for n in [256, 4096] {
            group.throughput(Throughput::Elements(n as u64));
            group.bench_function(n.to_string(), |b| {
                b.iter(|| tf.lut(black_box(RANGE), black_box(n)));
            });
        }
        group.finish();
    }
}

criterion_group!(benches, luts);
criterion_main!(benches);
