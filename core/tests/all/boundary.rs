//! Kindlmann & Durkin's boundary statistics against the analytic boundary they model: a step
//! blurred by a Gaussian of known σ, across an oblique plane. The estimated σ and the position
//! function p(v) (the signed distance from the boundary's centre) must match the analytic ones.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact zeros are the point"
)]

use voltf_core::histogram::boundary::boundary_stats;
use voltf_core::{Progress, Volume, VoxelData};

/// erf to ~1e-15 (Taylor series for |x| < 3, 1 beyond: enough here).
fn erf(x: f64) -> f64 {
    if x.abs() >= 6.0 {
        return x.signum();
    }
    // erf x = 2/√π Σ (−1)ⁿ x^(2n+1) / (n! (2n+1))
    let mut sum = 0.0f64;
    let mut term = x;
    let mut n = 0.0f64;
    while term.abs() > 1e-17 * sum.abs().max(1e-300) || n < 3.0 {
        sum += term / (2.0 * n + 1.0);
        n += 1.0;
        term *= -x * x / n;
        if n > 200.0 {
            break;
        }
    }
    2.0 / std::f64::consts::PI.sqrt() * sum
}

fn phi(x: f64) -> f64 {
    0.5 * (1.0 + erf(x / std::f64::consts::SQRT_2))
}

/// Two materials (values 100 and 900) meeting across a plane with normal (1, 0.6, 0.3) through
/// the volume's centre, blurred by a Gaussian of `sigma` voxels; f32 voxels, spacing 1.
fn blurred_boundary(sigma: f64) -> (Volume, [f64; 3]) {
    let n = [96usize, 64, 48];
    let normal = {
        let v = [1.0f64, 0.6, 0.3];
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / len)
    };
    let mut data = Vec::with_capacity(n[0] * n[1] * n[2]);
    for z in 0..n[2] {
        for y in 0..n[1] {
            for x in 0..n[0] {
                let d = (x as f64 - 47.5) * normal[0]
                    + (y as f64 - 31.5) * normal[1]
                    + (z as f64 - 23.5) * normal[2];
                data.push((100.0 + 800.0 * phi(d / sigma)) as f32);
            }
        }
    }
    (
        Volume::new("boundary", n, [1.0; 3], VoxelData::F32(data)).unwrap(),
        normal,
    )
}

/// The signed distance at which the analytic profile has value v.
fn analytic_position(v: f64, sigma: f64) -> f64 {
    // Invert Φ by bisection.
    let target = (v - 100.0) / 800.0;
    let (mut lo, mut hi) = (-10.0f64, 10.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if phi(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi) * sigma
}

#[test]
fn the_position_function_is_the_signed_distance_of_a_blurred_boundary() {
    for sigma in [3.0, 5.0] {
        let (volume, _) = blurred_boundary(sigma);
        let stats = boundary_stats(&volume, 128, &Progress::new()).unwrap();
        let estimated = stats.sigma();
        assert!(
            (estimated / sigma - 1.0).abs() <= 0.05,
            "σ estimated {estimated:.3}, built with {sigma}"
        );
        let mut checked = 0;
        for ((v, p), count) in stats
            .centres()
            .into_iter()
            .zip(stats.position())
            .zip(&stats.counts)
        {
            let x = analytic_position(v, sigma);
            // Inside the boundary: within 1.5 σ of its centre, where the profile still varies.
            if x.abs() > 1.5 * sigma || *count < 50 {
                continue;
            }
            let p = p.unwrap();
            assert!(
                (p - x).abs() <= 0.05 * sigma,
                "σ = {sigma}: at value {v:.1} p = {p:.3}, the distance is {x:.3}"
            );
            checked += 1;
        }
        assert!(
            checked > 40,
            "σ = {sigma}: only {checked} bins inside the boundary"
        );
        // The emphasis opacity peaks at the boundary's centre (value 500) and vanishes in the
        // materials.
        let alpha = stats.emphasis(sigma, 1.0);
        let centres = stats.centres();
        let peak = (0..alpha.len())
            .max_by(|&a, &b| alpha[a].total_cmp(&alpha[b]))
            .unwrap();
        assert!(
            (centres[peak] - 500.0).abs() <= 2.0 * 800.0 / 128.0,
            "peak at {}",
            centres[peak]
        );
        for (v, a) in centres.iter().zip(&alpha) {
            if !(150.0..=850.0).contains(v) {
                assert!(*a == 0.0, "opacity {a} at value {v}, inside a material");
            }
        }
    }
}

#[test]
fn a_constant_volume_has_no_boundary() {
    let volume = Volume::new("flat", [8, 8, 8], [1.0; 3], VoxelData::U8(vec![7; 512])).unwrap();
    let stats = boundary_stats(&volume, 16, &Progress::new()).unwrap();
    assert_eq!(stats.sigma(), 0.0);
    assert!(stats.position().iter().all(Option::is_none));
    assert!(stats.emphasis(1.0, 1.0).iter().all(|&a| a == 0.0));
}

#[test]
fn one_boundary_at_its_centre_value_and_nodes_within_their_tolerance_of_its_tent() {
    use voltf_core::tf::suggest::{NODE_TOLERANCE, boundaries, suggested_opacity};
    let (volume, _) = blurred_boundary(3.0);
    let stats = boundary_stats(&volume, 128, &Progress::new()).unwrap();
    let sigma = stats.sigma();
    let bin = (stats.value_range[1] - stats.value_range[0]) / stats.bins() as f64;
    let found = boundaries(&stats, sigma, 0.6);
    assert_eq!(found.len(), 1, "{found:?}");
    // Materials 100 and 900: the centre is 500, where |∇f| peaks at 800 / (σ√(2π)).
    assert!(
        (found[0].value - 500.0).abs() <= bin,
        "centre {}",
        found[0].value
    );
    let g_centre = 800.0 / (3.0 * (2.0 * std::f64::consts::PI).sqrt());
    assert!(
        (found[0].gradient_peak - g_centre).abs() <= 0.1 * g_centre,
        "peak gradient {} against {g_centre}",
        found[0].gradient_peak
    );
    let nodes = suggested_opacity(&stats, sigma, 0.6);
    assert!(nodes.len() < stats.bins() / 2, "{} nodes", nodes.len());
    let tf = voltf_core::tf::Tf1d {
        opacity: nodes,
        ..voltf_core::tf::Tf1d::default()
    };
    let half = 0.5 * (found[0].span[1] - found[0].span[0]);
    let centres = stats.centres();
    let open: Vec<bool> = stats.position().iter().map(Option::is_some).collect();
    // The tent covers the run of boundary bins around its centre's bin.
    let centre_bin = centres
        .iter()
        .position(|&v| (v - found[0].value).abs() <= 0.5 * bin)
        .unwrap();
    assert!(open[centre_bin]);
    let in_run = |k: usize| {
        let (a, b) = (k.min(centre_bin), k.max(centre_bin));
        (a..=b).all(|j| open[j])
    };
    for (k, &v) in centres.iter().enumerate() {
        let tent = if in_run(k) {
            0.6 * (1.0 - (v - found[0].value).abs() / half).max(0.0)
        } else {
            0.0
        };
        let got = tf.opacity_at(v);
        assert!(
            (got - tent).abs() <= NODE_TOLERANCE + 1e-12,
            "at {v}: the nodes give {got}, the tent {tent}"
        );
    }
}

/// The boundaries `sample:phantom` paints: pairs of materials that touch.
const PHANTOM_BOUNDARIES: [(f64, f64); 7] = {
    use voltf_core::sample::phantom::{AIR, BONE, CALCIFICATION, ORGAN, POCKET, TISSUE, VESSEL};
    [
        (AIR, TISSUE),
        (TISSUE, ORGAN),
        (TISSUE, BONE),
        (ORGAN, BONE),
        (TISSUE, VESSEL),
        (POCKET, TISSUE),
        (ORGAN, CALCIFICATION),
    ]
};

#[test]
fn phantom_peaks_lie_within_two_bins_of_its_boundaries_and_never_in_a_material() {
    use voltf_core::sample::phantom::{AIR, BONE, NOISE, ORGAN, TISSUE};
    use voltf_core::tf::suggest::{boundaries, suggested_opacity};
    let progress = Progress::new();
    let volume = voltf_core::io::load(
        "sample:phantom?size=128",
        &voltf_core::io::LoadOptions::default(),
        &progress,
    )
    .unwrap();
    let stats = boundary_stats(&volume, 256, &progress).unwrap();
    let sigma = stats.sigma();
    let bin = (stats.value_range[1] - stats.value_range[0]) / stats.bins() as f64;
    // The generator's boundaries are tanh profiles between two materials: centred on the mean.
    let centres: Vec<f64> = PHANTOM_BOUNDARIES
        .iter()
        .map(|&(x, y)| 0.5 * (x + y))
        .collect();
    let nearest = |v: f64| {
        centres
            .iter()
            .map(|c| (v - c).abs())
            .fold(f64::INFINITY, f64::min)
    };
    let found = boundaries(&stats, sigma, 1.0);
    // Uniform noise of ±NOISE between neighbours (spacing ≥ 1) gives a material at most this
    // gradient magnitude.
    let material_gradient = NOISE;
    for b in &found {
        assert!(
            nearest(b.value) <= 2.0 * bin,
            "boundary at {:.1}: {:.1} bins from the nearest the generator put there ({found:?})",
            b.value,
            nearest(b.value) / bin
        );
        // Made of boundary voxels, not a homogeneous material's (whose gradient is noise).
        assert!(
            b.gradient_peak > 5.0 * material_gradient,
            "boundary at {}: gradient {} is a material's",
            b.value,
            b.gradient_peak
        );
    }
    // The boundaries the phantom's large shapes paint are all found, the two of the bone shell
    // (tissue–bone, organ–bone) apart although their value spans overlap.
    for (x, y) in [
        (AIR, TISSUE),
        (TISSUE, ORGAN),
        (TISSUE, BONE),
        (ORGAN, BONE),
    ] {
        let centre = 0.5 * (x + y);
        assert!(
            found.iter().any(|b| (b.value - centre).abs() <= 2.0 * bin),
            "no boundary within two bins of {centre}: {found:?}"
        );
    }
    // Every peak of the suggested opacity (a bin whose opacity no neighbour exceeds, above the
    // floor) lies within two bins of a boundary, and the large materials stay clear. (A small
    // inclusion whose value a larger boundary passes — the vessels at 1700 on the tissue–bone
    // ramp — cannot be told apart on the value axis alone: that is the 2D TF's job.)
    let tf = voltf_core::tf::Tf1d {
        opacity: suggested_opacity(&stats, sigma, 1.0),
        ..voltf_core::tf::Tf1d::default()
    };
    let values = stats.centres();
    let alpha: Vec<f64> = values.iter().map(|&v| tf.opacity_at(v)).collect();
    let mut peaks = 0;
    for k in 0..alpha.len() {
        let left = if k > 0 { alpha[k - 1] } else { 0.0 };
        let right = alpha.get(k + 1).copied().unwrap_or(0.0);
        if alpha[k] > 0.05 && alpha[k] >= left && alpha[k] > right {
            peaks += 1;
            assert!(
                nearest(values[k]) <= 2.0 * bin,
                "opacity peak {:.2} at {:.1}: {:.1} bins from a boundary",
                alpha[k],
                values[k],
                nearest(values[k]) / bin
            );
        }
    }
    // One tent per strong boundary (the weak ones — the phantom's small inclusions — get none).
    let strong = found.iter().filter(|b| b.strong).count();
    assert!(
        (3..=strong).contains(&peaks),
        "{peaks} opacity peaks for {strong} strong boundaries"
    );
    for m in [AIR, TISSUE, ORGAN, BONE] {
        let a = tf.opacity_at(m);
        assert!(a < 0.1, "opacity {a} inside the material at {m}");
    }
}

/// The statistics' voxels per value bin are the 1D histogram's (its own counting code), for
/// every voxel type: 8- and 16-bit values are binned through a table of the bins of each
/// integer, f32 values one by one.
#[test]
fn voxels_per_bin_equal_the_1d_histograms_for_every_voxel_type() {
    let dims = [23, 17, 11];
    let n = dims.iter().product::<usize>();
    let wave = |i: usize| ((i * 7919) % 1013) as f64 + 40.0 * ((i % 97) as f64 * 0.3).sin();
    let volumes = [
        VoxelData::U8((0..n).map(|i| (wave(i) as u32 % 251) as u8).collect()),
        VoxelData::U16((0..n).map(|i| (wave(i) * 37.0) as u16).collect()),
        VoxelData::I16((0..n).map(|i| (wave(i) * 13.0 - 7000.0) as i16).collect()),
        VoxelData::F32(
            (0..n)
                .map(|i| {
                    if i % 41 == 3 {
                        f32::NAN
                    } else {
                        wave(i) as f32 * 0.01
                    }
                })
                .collect(),
        ),
    ];
    for data in volumes {
        let volume = Volume::new("t", dims, [1.0, 0.8, 1.7], data).unwrap();
        for bins in [7, 64, 256] {
            let stats = boundary_stats(&volume, bins, &Progress::new()).unwrap();
            let h1 = voltf_core::histogram::histogram_1d(&volume, bins, &Progress::new()).unwrap();
            assert_eq!(
                stats.counts,
                h1.counts,
                "{:?}, {bins} bins",
                volume.voxel_type()
            );
            let per_bin: Vec<u64> = (0..bins)
                .map(|v| {
                    (0..stats.cells.gradient_bins)
                        .map(|g| stats.cells.counts[v + bins * g])
                        .sum()
                })
                .collect();
            assert_eq!(per_bin, h1.counts, "cells, {:?}", volume.voxel_type());
        }
    }
}

/// The joint pass of an integer volume (f32 derivatives, one pass with the 2D histogram) gives
/// the 2D histogram of [`histogram_2d`] exactly, and the boundary statistics of the same
/// values stored as f32 (the f64 derivatives, voxel by voxel) up to f32's rounding: equal
/// counts per value bin, means within 1e-5 of the largest, and almost every voxel in the
/// same |∇| cell (only those within rounding of a cell edge may move one cell).
#[test]
fn an_integer_volumes_joint_pass_agrees_with_the_separate_f64_passes() {
    use voltf_core::histogram::{histogram_2d, histogram_2d_and_boundary};
    let dims = [29, 19, 13];
    let n = dims.iter().product::<usize>();
    let blob = |i: usize| {
        let (x, y, z) = (
            i % dims[0],
            (i / dims[0]) % dims[1],
            i / (dims[0] * dims[1]),
        );
        let r2 = (x as f64 - 14.0).powi(2) + (y as f64 - 9.0).powi(2) + (z as f64 - 6.0).powi(2);
        200.0 * (-r2 / 40.0).exp() + ((i * 7919) % 13) as f64
    };
    let volumes = [
        VoxelData::U8((0..n).map(|i| blob(i) as u8).collect()),
        VoxelData::U16((0..n).map(|i| (blob(i) * 150.0) as u16).collect()),
        VoxelData::I16((0..n).map(|i| (blob(i) * 60.0 - 9000.0) as i16).collect()),
    ];
    for spacing in [[1.0, 1.0, 2.0], [0.7, 0.9, 1.3]] {
        for data in volumes.clone() {
            let volume = Volume::new("t", dims, spacing, data).unwrap();
            let progress = Progress::new();
            let (two_d, joint) = histogram_2d_and_boundary(&volume, 64, 48, &progress).unwrap();
            let what = format!("{:?} at {spacing:?}", volume.voxel_type());
            // A grid whose cells take 16-bit keys (the scatter's fast path), against the
            // brute-force reference.
            let (wide, _) = histogram_2d_and_boundary(&volume, 256, 128, &progress).unwrap();
            assert_eq!(
                wide,
                crate::histogram::ref_histogram_2d(&volume, 256, 128),
                "{what}, 256 × 128"
            );
            assert_eq!(
                two_d,
                histogram_2d(&volume, 64, 48, &progress).unwrap(),
                "{what}"
            );
            // The same kernel alone: the same sums, up to the order threads add them in.
            let alone = boundary_stats(&volume, 64, &progress).unwrap();
            assert_eq!(joint.counts, alone.counts, "{what}");
            assert_eq!(joint.cells.counts, alone.cells.counts, "{what}");
            for (a, b) in [
                (&joint.g, &alone.g),
                (&joint.h, &alone.h),
                (&joint.cells.h, &alone.cells.h),
            ] {
                for (p, q) in a.iter().zip(b) {
                    assert!(
                        (p - q).abs() <= 1e-12 * p.abs().max(q.abs()),
                        "{what}: {p} {q}"
                    );
                }
            }
            let floats: Vec<f32> = (0..n)
                .map(|i| {
                    let [x, y, z] = [
                        i % dims[0],
                        (i / dims[0]) % dims[1],
                        i / (dims[0] * dims[1]),
                    ];
                    volume.value(x, y, z) as f32
                })
                .collect();
            let float = Volume::new("f", dims, spacing, VoxelData::F32(floats)).unwrap();
            let reference = boundary_stats(&float, 64, &progress).unwrap();
            assert_eq!(joint.counts, reference.counts, "{what}");
            assert_eq!(joint.value_range, reference.value_range, "{what}");
            assert!(
                (joint.cells.gradient_max - reference.cells.gradient_max).abs()
                    <= 1e-12 * reference.cells.gradient_max,
                "{what}"
            );
            for (name, a, b) in [("g", &joint.g, &reference.g), ("h", &joint.h, &reference.h)] {
                let largest = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (k, (p, q)) in a.iter().zip(b).enumerate() {
                    assert!(
                        (p - q).abs() <= 1e-5 * largest,
                        "{what}: {name} of bin {k}: {p} against {q}"
                    );
                }
            }
            let moved: u64 = joint
                .cells
                .counts
                .iter()
                .zip(&reference.cells.counts)
                .map(|(a, b)| a.abs_diff(*b))
                .sum();
            assert!(
                moved <= n as u64 / 1000,
                "{what}: {moved} voxels in other cells"
            );
        }
    }
}
