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
fn the_suggested_nodes_follow_the_emphasis_within_their_tolerance() {
    use voltf_core::tf::suggest::{NODE_TOLERANCE, suggested_opacity};
    let (volume, _) = blurred_boundary(3.0);
    let stats = boundary_stats(&volume, 128, &Progress::new()).unwrap();
    let sigma = stats.sigma();
    let nodes = suggested_opacity(&stats, sigma, 0.6);
    let alpha = stats.emphasis(sigma, 0.6);
    assert!(
        nodes.len() < alpha.len() / 2,
        "{} nodes for {} bins",
        nodes.len(),
        alpha.len()
    );
    let tf = voltf_core::tf::Tf1d {
        opacity: nodes,
        ..voltf_core::tf::Tf1d::default()
    };
    for (v, a) in stats.centres().into_iter().zip(alpha) {
        let got = tf.opacity_at(v);
        assert!(
            (got - a).abs() <= NODE_TOLERANCE + 1e-12,
            "at {v}: the nodes give {got}, the emphasis {a}"
        );
    }
}
