//! Histograms and gradients against an independent brute-force reference: a plain triple loop
//! with numpy's formulas written out (linspace edges, searchsorted by binary search,
//! `np.gradient` with true divisions).

#![expect(
    clippy::float_cmp,
    clippy::unwrap_used,
    reason = "bit-exact float comparisons are the point of these tests, and helpers panic like tests"
)]

use voltf_core::gradient::{gradient_at, magnitude_slice, max_gradient_magnitude};
use voltf_core::histogram::{
    Histogram1d, Histogram2d, histogram_1d, histogram_2d, histogram_2d_channels,
    histogram_2d_second_derivative, log_normalized, percentile_range, second_derivative_range,
};
use voltf_core::sample::{SampleKind, generate};
use voltf_core::{Cancelled, Progress, Volume, VoxelData};

// ---------------------------------------------------------------------------------------------
// The reference.

/// numpy's `_get_outer_edges` for a given range.
fn ref_outer(lo: f64, hi: f64) -> (f64, f64) {
    if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// `np.linspace(lo, hi, n)`.
fn ref_linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let div = (n - 1) as f64;
    let step = (hi - lo) / div;
    let mut y: Vec<f64> = (0..n)
        .map(|i| {
            if step == 0.0 {
                (i as f64 / div) * (hi - lo) + lo
            } else {
                i as f64 * step + lo
            }
        })
        .collect();
    y[n - 1] = hi;
    y
}

/// `np.searchsorted(edges, x, side='right') − 1`, the last edge closed; `None` outside.
fn ref_bin(edges: &[f64], x: f64) -> Option<usize> {
    let n = edges.len() - 1;
    if x.is_nan() || x < edges[0] || x > edges[n] {
        return None;
    }
    // Binary search for the number of edges ≤ x.
    let (mut lo, mut hi) = (0usize, edges.len());
    while lo < hi {
        let mid = usize::midpoint(lo, hi);
        if edges[mid] <= x {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    Some((lo - 1).min(n - 1))
}

/// `np.gradient(f, h)` along one axis at index i, `f` the values along that axis; 0 for an
/// axis of length 1.
fn ref_diff(f: impl Fn(usize) -> f64, i: usize, n: usize, h: f64) -> f64 {
    if n == 1 {
        0.0
    } else if i == 0 {
        (f(1) - f(0)) / h
    } else if i == n - 1 {
        (f(n - 1) - f(n - 2)) / h
    } else {
        (f(i + 1) - f(i - 1)) / (2. * h)
    }
}

fn ref_gradient(v: &Volume, x: usize, y: usize, z: usize) -> [f64; 3] {
    let [nx, ny, nz] = v.dims();
    let [sx, sy, sz] = v.spacing();
    [
        ref_diff(|i| v.value(i, y, z), x, nx, sx),
        ref_diff(|i| v.value(x, i, z), y, ny, sy),
        ref_diff(|i| v.value(x, y, i), z, nz, sz),
    ]
}

fn ref_gmag(v: &Volume, x: usize, y: usize, z: usize) -> f64 {
    let [gx, gy, gz] = ref_gradient(v, x, y, z);
    (gx.powi(2) + gy.powi(2) + gz.powi(2)).sqrt()
}

fn voxels(v: &Volume) -> impl Iterator<Item = (usize, usize, usize)> {
    let [nx, ny, nz] = v.dims();
    (0..nz).flat_map(move |z| (0..ny).flat_map(move |y| (0..nx).map(move |x| (x, y, z))))
}

fn ref_range(v: &Volume) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, y, z) in voxels(v) {
        let a = v.value(x, y, z);
        if a.is_finite() {
            lo = lo.min(a);
            hi = hi.max(a);
        }
    }
    if lo > hi { (0.0, 0.0) } else { (lo, hi) }
}

fn ref_histogram_1d(v: &Volume, bins: usize) -> Histogram1d {
    let (lo, hi) = ref_range(v);
    let (lo, hi) = ref_outer(lo, hi);
    let edges = ref_linspace(lo, hi, bins + 1);
    let mut counts = vec![0u64; bins];
    for (x, y, z) in voxels(v) {
        if let Some(b) = ref_bin(&edges, v.value(x, y, z)) {
            counts[b] += 1;
        }
    }
    Histogram1d {
        range: [lo, hi],
        counts,
    }
}

pub(crate) fn ref_histogram_2d(v: &Volume, vbins: usize, gbins: usize) -> Histogram2d {
    let (lo, hi) = ref_range(v);
    let mut points = Vec::new();
    let mut gmax = 0.0f64;
    for (x, y, z) in voxels(v) {
        let (a, g) = (v.value(x, y, z), ref_gmag(v, x, y, z));
        if a.is_finite() && g.is_finite() {
            gmax = gmax.max(g);
            points.push((a, g));
        }
    }
    let (lo, hi) = ref_outer(lo, hi);
    let (g0, g1) = ref_outer(0.0, gmax);
    let ve = ref_linspace(lo, hi, vbins + 1);
    let ge = ref_linspace(g0, g1, gbins + 1);
    let mut counts = vec![0u64; vbins * gbins];
    for (a, g) in points {
        let (Some(i), Some(j)) = (ref_bin(&ve, a), ref_bin(&ge, g)) else {
            panic!("a counted point ({a}, {g}) fell outside the range");
        };
        counts[j * vbins + i] += 1;
    }
    Histogram2d {
        value_range: [lo, hi],
        gradient_range: [g0, g1],
        value_bins: vbins,
        gradient_bins: gbins,
        counts,
    }
}

/// Compares both histograms (and the gradient API) with the reference, bit for bit.
fn check(v: &Volume, vbins: usize, gbins: usize) {
    let p = Progress::new();
    let h1 = histogram_1d(v, vbins, &p).unwrap();
    assert!((p.fraction() - 1.0).abs() < 1e-6);
    let r1 = ref_histogram_1d(v, vbins);
    assert_eq!(h1.range, r1.range, "{}: 1D range", v.name());
    assert_eq!(h1.counts, r1.counts, "{}: 1D counts", v.name());
    assert_eq!(h1.total(), v.voxel_count() as u64 - v.nonfinite());

    let h2 = histogram_2d(v, vbins, gbins, &p).unwrap();
    assert!((p.fraction() - 1.0).abs() < 1e-6);
    let r2 = ref_histogram_2d(v, vbins, gbins);
    assert_eq!(
        h2.value_range,
        r2.value_range,
        "{}: 2D value range",
        v.name()
    );
    assert_eq!(
        h2.gradient_range,
        r2.gradient_range,
        "{}: 2D gradient range",
        v.name()
    );
    assert_eq!((h2.value_bins, h2.gradient_bins), (vbins, gbins));
    if h2.counts != r2.counts {
        let diff: Vec<_> = (0..vbins * gbins)
            .filter(|&i| h2.counts[i] != r2.counts[i])
            .take(8)
            .map(|i| (i % vbins, i / vbins, h2.counts[i], r2.counts[i]))
            .collect();
        panic!(
            "{}: 2D counts differ at (v, g, ours, reference) {diff:?}",
            v.name()
        );
    }
    let gmax = max_gradient_magnitude(v, &Progress::new()).unwrap();
    assert_eq!(gmax == 0.0, h2.gradient_range == [-0.5, 0.5]);
    if gmax > 0.0 {
        assert_eq!(gmax, h2.gradient_range[1]);
    }

    // The per-voxel and per-slice gradient API agree with the reference too.
    let [nx, ny, nz] = v.dims();
    let mut slice = vec![0.0; nx * ny];
    for z in [0, nz / 2, nz - 1] {
        magnitude_slice(v, z, &mut slice);
        for y in 0..ny {
            for x in 0..nx {
                let (ours, reference) = (gradient_at(v, x, y, z), ref_gradient(v, x, y, z));
                assert!(same(&ours, &reference), "gradient at {x},{y},{z}");
                assert!(same(&[slice[x + nx * y]], &[ref_gmag(v, x, y, z)]));
            }
        }
    }
}

/// Bitwise equality that treats NaN as equal to NaN.
fn same(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
}

// ---------------------------------------------------------------------------------------------
// Test volumes.

/// `SplitMix64`: small, deterministic, good enough for test data.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn volume(dims: [usize; 3], spacing: [f64; 3], data: VoxelData) -> Volume {
    let name = format!("{:?} {dims:?} {spacing:?}", data.voxel_type());
    Volume::new(name, dims, spacing, data).unwrap()
}

/// Random voxels of every type; `smooth` makes neighbouring voxels correlated (runs of equal
/// values and small gradients, as in real data) instead of white noise.
fn random(ty: &str, dims: [usize; 3], spacing: [f64; 3], seed: u64, smooth: bool) -> Volume {
    let n = dims.iter().product::<usize>();
    let mut rng = Rng(seed);
    let mut walk = 0.5;
    let mut unit = move || {
        if smooth {
            if rng.below(4) == 0 {
                walk = (walk + (rng.unit() - 0.5) * 0.1f64).clamp(0.0, 1.0);
            }
            walk
        } else {
            rng.unit()
        }
    };
    let data = match ty {
        "u8" => VoxelData::U8((0..n).map(|_| (unit() * 255.99) as u8).collect()),
        "u16" => VoxelData::U16((0..n).map(|_| (unit() * 65_535.99) as u16).collect()),
        "u16-narrow" => VoxelData::U16((0..n).map(|_| 1000 + (unit() * 3000.0) as u16).collect()),
        "i16" => VoxelData::I16(
            (0..n)
                .map(|_| (unit() * 65_535.99 - 32_768.0) as i16)
                .collect(),
        ),
        "f32" => VoxelData::F32((0..n).map(|_| (unit() * 2.0 - 0.5) as f32 * 1e3).collect()),
        _ => unreachable!(),
    };
    volume(dims, spacing, data)
}

const TYPES: [&str; 5] = ["u8", "u16", "u16-narrow", "i16", "f32"];

// ---------------------------------------------------------------------------------------------
// Tests.

#[test]
fn random_volumes_of_every_type() {
    for (i, ty) in TYPES.iter().enumerate() {
        for smooth in [false, true] {
            let v = random(
                ty,
                [23, 17, 13],
                [1.0; 3],
                i as u64 + 10 * u64::from(smooth),
                smooth,
            );
            check(&v, 64, 32);
            check(&v, 7, 5);
            check(&v, 1, 1);
        }
    }
}

#[test]
fn several_parallel_slabs() {
    // 30 000-voxel slices: several slabs, so threads merge their tables.
    for ty in ["u16", "f32"] {
        check(&random(ty, [200, 150, 30], [1.0; 3], 7, true), 256, 128);
    }
}

#[test]
fn odd_sizes() {
    for (i, dims) in [
        [1, 1, 1],
        [1, 9, 1],
        [9, 1, 1],
        [1, 1, 9],
        [7, 5, 3],
        [2, 2, 2],
        [3, 1, 4],
    ]
    .into_iter()
    .enumerate()
    {
        for ty in TYPES {
            check(&random(ty, dims, [1.0; 3], 100 + i as u64, false), 10, 6);
        }
    }
}

#[test]
fn anisotropic_spacings() {
    for (i, spacing) in [
        [0.5, 2.0, 0.25],
        [2.0, 0.25, 0.5],
        [1.0, 1.0, 2.0],
        [1.5, 0.3, 0.7],
    ]
    .into_iter()
    .enumerate()
    {
        for ty in TYPES {
            check(
                &random(ty, [11, 8, 6], spacing, 200 + i as u64, true),
                32,
                24,
            );
        }
    }
}

#[test]
fn nonfinite_voxels_are_excluded() {
    let mut rng = Rng(5);
    let dims = [12, 10, 9];
    let mut values: Vec<f32> = (0..1080).map(|_| rng.unit() as f32 * 10.0).collect();
    for (i, bad) in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::NAN]
        .into_iter()
        .enumerate()
    {
        values[100 + 250 * i] = bad;
    }
    values[0] = f32::NAN; // a corner
    let v = volume(dims, [1.0; 3], VoxelData::F32(values));
    assert_eq!(v.nonfinite(), 5);
    check(&v, 20, 10);
    let h2 = histogram_2d(&v, 20, 10, &Progress::new()).unwrap();
    // Each bad voxel also spoils the gradients of up to six neighbours.
    assert!(h2.total() < 1080 - 5 - 20);

    // Only non-finite values: nothing is counted, nothing breaks.
    let v = volume([2, 2, 1], [1.0; 3], VoxelData::F32(vec![f32::NAN; 4]));
    check(&v, 4, 4);
    // One finite voxel among NaNs: degenerate range, no finite gradient.
    let v = volume(
        [3, 1, 1],
        [1.0; 3],
        VoxelData::F32(vec![f32::NAN, 2.0, f32::NAN]),
    );
    check(&v, 4, 4);
}

#[test]
fn constant_volumes_use_the_degenerate_range() {
    for (bins, data) in [
        (4, VoxelData::U8(vec![7; 60])),
        (5, VoxelData::U16(vec![4000; 60])),
        (256, VoxelData::I16(vec![-1024; 60])),
        (3, VoxelData::F32(vec![0.25; 60])),
    ] {
        let v = volume([5, 4, 3], [1.0; 3], data);
        check(&v, bins, bins);
        let h1 = histogram_1d(&v, bins, &Progress::new()).unwrap();
        let [lo, hi] = v.range();
        assert_eq!(h1.range, [lo - 0.5, hi + 0.5]);
        let h2 = histogram_2d(&v, bins, 4, &Progress::new()).unwrap();
        assert_eq!(h2.gradient_range, [-0.5, 0.5]);
        // All 60 voxels at gradient 0, which is the middle edge of 4 bins over [−0.5, 0.5].
        assert_eq!(h2.total(), 60);
        assert_eq!((0..bins).map(|b| h2.count(b, 2)).sum::<u64>(), 60);
    }
}

#[test]
fn values_on_edges() {
    // 0..=255 in 5 bins: edges 0, 51, 102, 153, 204, 255; every edge value is a voxel.
    let v = volume([256, 1, 1], [1.0; 3], VoxelData::U8((0..=255).collect()));
    let h = histogram_1d(&v, 5, &Progress::new()).unwrap();
    assert_eq!(h.counts, [51, 51, 51, 51, 52]);
    check(&v, 5, 3);
    check(&v, 255, 2);
    check(&v, 256, 2);
    // Edges at thirds are inexact: the reference decides, and we must agree.
    check(
        &volume(
            [10, 1, 1],
            [1.0; 3],
            VoxelData::F32((0..10).map(|i| i as f32 / 9.0).collect()),
        ),
        3,
        3,
    );
}

#[test]
fn samples_match_the_reference() {
    for kind in SampleKind::ALL {
        check(&generate(kind, 24), 64, 32);
    }
    check(&generate(SampleKind::Phantom, 33), 128, 64);
}

#[test]
fn cancellation() {
    let v = random("u16", [40, 30, 20], [1.0; 3], 1, true);
    let p = Progress::new();
    p.cancel();
    assert_eq!(histogram_1d(&v, 16, &p), Err(Cancelled));
    assert_eq!(histogram_2d(&v, 16, 16, &p), Err(Cancelled));
    assert_eq!(max_gradient_magnitude(&v, &p), Err(Cancelled));
    let v = random("f32", [40, 30, 20], [1.0; 3], 1, true);
    assert_eq!(histogram_1d(&v, 16, &p), Err(Cancelled));
    assert_eq!(histogram_2d(&v, 16, 16, &p), Err(Cancelled));
}

#[test]
fn display_helpers() {
    let v = generate(SampleKind::Phantom, 32);
    let h = histogram_1d(&v, 100, &Progress::new()).unwrap();
    let levels = log_normalized(&h.counts);
    assert_eq!(levels.len(), 100);
    assert!(levels.iter().all(|l| (0.0..=1.0).contains(l)));
    assert!(levels.contains(&1.0));
    let [lo, hi] = percentile_range(&h, 0.99);
    let edges = h.edges();
    assert!(edges.contains(&lo) && edges.contains(&hi) && lo < hi);
    assert!(lo >= h.range[0] && hi <= h.range[1]);
    // The kept bins hold at least 99% of the voxels.
    let kept: u64 = (0..100)
        .filter(|&b| edges[b] >= lo && edges[b + 1] <= hi)
        .map(|b| h.counts[b])
        .sum();
    assert!(kept as f64 >= 0.99 * h.total() as f64);
    assert_eq!(percentile_range(&h, 1.0), h.range);
}

/// f = c·x² (spacing 1): central differences give ∇f = (2cx, 0, 0) and the second difference
/// 2c exactly inside, so every voxel off the x borders has f″ = 2c along its gradient.
fn parabola(nx: usize, c: f32) -> Volume {
    let [ny, nz] = [3, 2];
    let data = (0..nx * ny * nz)
        .map(|i| {
            let x = (i % nx) as f32;
            c * x * x
        })
        .collect();
    Volume::new("parabola", [nx, ny, nz], [1.0; 3], VoxelData::F32(data)).unwrap()
}

#[test]
fn the_second_derivative_histogram_puts_a_parabolas_interior_at_f2_equal_2c() {
    for c in [1.0_f32, -0.5] {
        let nx = 30;
        let volume = parabola(nx, c);
        let f_range = [-4.0, 4.0];
        let bins = 16;
        let h = histogram_2d_second_derivative(&volume, f_range, 10, bins, 1, &Progress::new())
            .unwrap();
        assert_eq!(h.gradient_range, f_range);
        // The f″ bin of 2c by numpy's rule: width 0.5, so 2 → bin 12, −1 → bin 6.
        let row = ((2.0 * f64::from(c) + 4.0) / 0.5) as usize;
        let values = ref_linspace(volume.range()[0], volume.range()[1], 11);
        let value_bin = |v: f64| values.partition_point(|&e| e <= v).clamp(1, 10) - 1;
        let mut expected = [0_u64; 10];
        for x in 1..nx - 1 {
            expected[value_bin(f64::from(c) * (x * x) as f64)] += 6;
        }
        let interior: u64 = expected.iter().sum();
        let in_row: u64 = (0..10).map(|v| h.count(v, row)).sum();
        assert!(
            in_row >= interior,
            "c = {c}: {in_row} voxels at f″ = 2c, {interior} inside"
        );
        assert!(
            in_row <= interior + 12,
            "c = {c}: only the 12 border voxels may join them"
        );
        for (v, &inside) in expected.iter().enumerate() {
            assert!(h.count(v, row) >= inside, "c = {c}, value bin {v}");
        }
        let [lo, hi] = second_derivative_range(&volume);
        assert!(
            lo == -hi && hi >= 2.0 * f64::from(c).abs(),
            "range {lo}..{hi}"
        );
    }
}

#[test]
fn the_joint_channel_histogram_equals_a_brute_force_count() {
    let dims = [17, 9, 5];
    let n = dims[0] * dims[1] * dims[2];
    let a: Vec<u16> = (0..n).map(|i| ((i * 7919) % 1000) as u16).collect();
    let mut b: Vec<f32> = (0..n).map(|i| ((i as f32) * 0.37).sin() * 50.0).collect();
    b[5] = f32::NAN;
    let va = Volume::new("a", dims, [1.0; 3], VoxelData::U16(a.clone())).unwrap();
    let vb = Volume::new("b", dims, [1.0; 3], VoxelData::F32(b.clone())).unwrap();
    let (nx, ny) = (12, 7);
    let h = histogram_2d_channels(&va, &vb, nx, ny, &Progress::new()).unwrap();
    let ea = ref_linspace(va.range()[0], va.range()[1], nx + 1);
    let eb = ref_linspace(vb.range()[0], vb.range()[1], ny + 1);
    let bin =
        |edges: &[f64], v: f64| edges.partition_point(|&e| e <= v).clamp(1, edges.len() - 1) - 1;
    let mut expected = vec![0_u64; nx * ny];
    for (&x, &y) in a.iter().zip(&b) {
        if y.is_finite() {
            expected[bin(&eb, f64::from(y)) * nx + bin(&ea, f64::from(x))] += 1;
        }
    }
    assert_eq!(h.counts, expected);
    assert_eq!(h.total(), n as u64 - 1);
}
