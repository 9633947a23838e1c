//! The built-in samples: sizes, types, determinism, hand-checked values and spec parsing.

#![expect(
    clippy::float_cmp,
    reason = "bit-exact float comparisons are the point of these tests"
)]
#![allow(
    clippy::unwrap_used,
    reason = "tests panic on failure, helpers included"
)]

use voltf_core::sample::{SampleKind, SampleSpec, generate, hydrogen, marschner_lobb, phantom};
use voltf_core::{Limits, Problem, Progress, VoxelType};

#[test]
fn every_sample_at_several_sizes() {
    for kind in SampleKind::ALL {
        for size in [2, 3, 16, 33] {
            let v = generate(kind, size);
            assert_eq!(v.dims(), [size; 3]);
            assert_eq!(v.name(), format!("sample:{}?size={size}", kind.name()));
            let expected = match kind {
                SampleKind::Hydrogen => VoxelType::U8,
                SampleKind::MarschnerLobb => VoxelType::F32,
                SampleKind::Phantom => VoxelType::U16,
            };
            assert_eq!(v.voxel_type(), expected);
            assert_eq!(v.nonfinite(), 0);
        }
    }
    assert_eq!(generate(SampleKind::Phantom, 8).spacing(), [1.0, 1.0, 2.0]);
    assert_eq!(generate(SampleKind::Hydrogen, 8).spacing(), [1.0; 3]);
}

#[test]
fn deterministic() {
    for kind in SampleKind::ALL {
        assert_eq!(generate(kind, 20), generate(kind, 20));
    }
}

#[test]
fn marschner_lobb_values() {
    // Centre of an odd grid is the origin: (1 − 0 + ¼(1 + cos 12π)) / 2.5 = 0.6.
    let v = generate(SampleKind::MarschnerLobb, 41);
    assert!((v.value(20, 20, 20) - 0.6).abs() < 1e-7);
    assert!((marschner_lobb::signal(0.0, 0.0, 0.0) - 0.6).abs() < 1e-12);
    // Top face centre (z = 1): sin(π/2) = 1 → ¼(1 + cos 12π) / 2.5 = 0.2.
    assert!((v.value(20, 20, 40) - 0.2).abs() < 1e-7);
    // Bottom face centre (z = −1): (2 + ½) / 2.5 = 1.
    assert!((v.value(20, 20, 0) - 1.0).abs() < 1e-7);
    let [lo, hi] = v.range();
    assert!(lo >= 0.0 && hi <= 1.0 + 1e-7);
}

#[test]
fn hydrogen_values() {
    // Size 9 over [−24, 24]: a step of 6 Bohr radii. The origin lies on the nodal surface
    // (3z² − r² = 0 there) and (0, 0, 6) is the densest point.
    let v = generate(SampleKind::Hydrogen, 9);
    assert_eq!(v.value(4, 4, 4), 0.0);
    assert_eq!(v.value(4, 4, 5), 255.0);
    assert_eq!(v.value(4, 4, 3), 255.0);
    // On the equator the density is a quarter of the axis value at the same radius:
    // log10(¼)/5 · 255 below the maximum.
    let expected = (255.0 * (1.0 + 0.25f64.log10() / hydrogen::DECADES)).round();
    assert_eq!(v.value(5, 4, 4), expected);
    assert_eq!(v.range(), [0.0, 255.0]);
    // Mirror symmetric in all three axes.
    let v = generate(SampleKind::Hydrogen, 16);
    assert_eq!(v.value(3, 5, 7), v.value(12, 10, 8));
}

#[test]
fn phantom_materials() {
    let n = 129;
    let v = generate(SampleKind::Phantom, n);
    for (name, q, material) in phantom::CENTRES {
        // The voxel nearest the shape's centre (phantom units → voxel indices).
        let half = (n as f64 - 1.0) / 2.0;
        let index = |axis: usize| (q[axis] * half / phantom::SPACING[axis] + half).round() as usize;
        let value = v.value(index(0), index(1), index(2));
        assert!(
            (value - material).abs() <= phantom::NOISE + 1.0,
            "{name}: {value} instead of {material}"
        );
    }
    // A corner is air.
    assert!(v.value(0, 0, 0) <= phantom::AIR + phantom::NOISE + 1.0);
    let [lo, hi] = v.range();
    assert!(lo >= 0.0 && hi <= phantom::MAX_VALUE);
    assert!(hi >= phantom::CALCIFICATION - phantom::NOISE - 1.0);
}

#[test]
fn parse_specs() {
    let spec = SampleSpec::parse("phantom?size=64").unwrap();
    assert_eq!(
        spec,
        SampleSpec {
            kind: SampleKind::Phantom,
            size: 64
        }
    );
    assert_eq!(SampleSpec::parse("hydrogen").unwrap().size, 128);
    assert_eq!(SampleSpec::parse("marschner-lobb").unwrap().size, 64);
    assert_eq!(SampleSpec::parse("marschner-lobb?size=2").unwrap().size, 2);
    assert_eq!(SampleSpec::parse("phantom?size=1024").unwrap().size, 1024);

    let err = SampleSpec::parse("teapot").unwrap_err();
    for name in ["hydrogen", "marschner-lobb", "phantom"] {
        assert!(err.contains(name), "{err}");
    }
    let err = SampleSpec::parse("phantom?scale=2").unwrap_err();
    assert!(err.contains("size"), "{err}");
    for bad in [
        "phantom?size=1",
        "phantom?size=1025",
        "phantom?size=abc",
        "phantom?size=",
        "phantom?size=-4",
    ] {
        let err = SampleSpec::parse(bad).unwrap_err();
        assert!(err.contains('2') && err.contains("1024"), "{bad}: {err}");
    }
    assert!(SampleSpec::parse("phantom?size=8&size=9").is_err());
    assert!(SampleSpec::parse("").is_err());
}

#[test]
fn limits_and_cancellation() {
    let spec = SampleSpec {
        kind: SampleKind::Phantom,
        size: 64,
    };
    let small = Limits {
        max_voxels: 1000,
        max_dim: 1 << 16,
    };
    assert!(matches!(
        spec.generate(small, &Progress::new()),
        Err(Problem::Dimensions { .. })
    ));
    let progress = Progress::new();
    progress.cancel();
    assert!(matches!(
        spec.generate(Limits::default(), &progress),
        Err(Problem::Cancelled)
    ));
    let progress = Progress::new();
    spec.generate(Limits::default(), &progress).unwrap();
    assert!((progress.fraction() - 1.0).abs() < 1e-6);
}
