//! 2D TF rasterization benchmark: a 256 × 256 table of five mixed widgets (triangle, box,
//! two ellipses, polygon), as the workbench recomputes it on every edit. Run with
//! `cargo bench -p voltf-core --bench tf2d`; throughput is reported in texels per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use voltf_core::tf::two_d::{Domain2d, Tf2d, Widget2d, WidgetShape};

/// Texels along each axis, as the workbench uploads them.
const SIZE: usize = 256;

fn five_widgets() -> Tf2d {
    Tf2d::new(vec![
        Widget2d::new(WidgetShape::Triangle {
            value: 120.0,
            gradient_top: 60.0,
            half_width: 25.0,
            gradient_bottom: 5.0,
        })
        .with_color([1.0, 0.8, 0.6])
        .with_softness(0.4),
        Widget2d::boxed([20.0, 70.0], [0.0, 15.0]).with_color([0.2, 0.4, 1.0]),
        Widget2d::ellipse([180.0, 30.0], [30.0, 12.0], 0.6).with_color([1.0, 0.1, 0.1]),
        Widget2d::ellipse([90.0, 50.0], [60.0, 20.0], -0.3)
            .with_opacity(0.2)
            .with_softness(0.8),
        Widget2d::polygon(vec![
            [200.0, 60.0],
            [250.0, 70.0],
            [240.0, 95.0],
            [215.0, 90.0],
            [195.0, 80.0],
        ])
        .with_color([0.1, 1.0, 0.3])
        .with_softness(0.5),
    ])
}

fn rasterize(c: &mut Criterion) {
    let tf = five_widgets();
    let domain = Domain2d::new([0.0, 255.0], [0.0, 100.0]);
    let mut group = c.benchmark_group("tf2d");
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements((SIZE * SIZE) as u64));
    group.bench_function("rasterize_256x256_5_widgets", |b| {
        b.iter(|| tf.rasterize(black_box(&domain), SIZE, SIZE));
    });
    group.bench_function("to_rgba8_256x256", |b| {
        let table = tf.rasterize(&domain, SIZE, SIZE);
        b.iter(|| black_box(&table).to_rgba8());
    });
    group.finish();
}

criterion_group!(benches, rasterize);
criterion_main!(benches);
