//! Brick value ranges against brute force, and occupancy that never drops a brick a sample
//! could colour (every voxel whose value the LUT makes visible lies in an occupied brick, and
//! so does the interpolation between any two neighbouring voxels of one brick).

use voltf_core::bricks::{BrickRanges, distance};
use voltf_core::occupancy::VisibleValues;
use voltf_core::tf::Lut1d;
use voltf_core::{Progress, Volume, VoxelData};

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
}

/// 21 × 13 × 10 voxels (no axis a multiple of the brick), smooth blobs plus noise, one NaN.
fn volume() -> Volume {
    let dims = [21, 13, 10];
    let mut rng = Lcg(7);
    let mut data = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let blob = (-((x as f32 - 6.0).powi(2)
                    + (y as f32 - 4.0).powi(2)
                    + (z as f32 - 3.0).powi(2))
                    / 8.0)
                    .exp();
                data.push(1000.0 * blob + (rng.next() % 10) as f32);
            }
        }
    }
    data[5] = f32::NAN;
    Volume::new("blobs", dims, [1.0; 3], VoxelData::F32(data)).unwrap_or_else(|e| panic!("{e}"))
}

fn at(volume: &Volume, x: usize, y: usize, z: usize) -> f32 {
    let [nx, ny, _] = volume.dims();
    let VoxelData::F32(v) = volume.data() else {
        panic!("f32 volume");
    };
    v[(z * ny + y) * nx + x]
}

#[test]
fn ranges_match_brute_force() {
    let volume = volume();
    let [nx, ny, nz] = volume.dims();
    for (brick, margin) in [(4, 0), (4, 1), (8, 2), (3, 1)] {
        let bricks = BrickRanges::new(&volume, brick, margin, &Progress::new())
            .unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(bricks.counts, [nx, ny, nz].map(|n| n.div_ceil(brick)));
        for k in 0..bricks.counts[2] {
            for j in 0..bricks.counts[1] {
                for i in 0..bricks.counts[0] {
                    let span = |b: usize, n: usize| {
                        (b * brick).saturating_sub(margin)..((b + 1) * brick + margin).min(n)
                    };
                    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                    for z in span(k, nz) {
                        for y in span(j, ny) {
                            for x in span(i, nx) {
                                let v = at(&volume, x, y, z);
                                if v.is_finite() {
                                    lo = lo.min(v);
                                    hi = hi.max(v);
                                }
                            }
                        }
                    }
                    let got = bricks.ranges[(k * bricks.counts[1] + j) * bricks.counts[0] + i];
                    assert!(
                        got[0].to_bits() == lo.to_bits() && got[1].to_bits() == hi.to_bits(),
                        "brick {brick}, margin {margin}, ({i}, {j}, {k}): {got:?} vs [{lo}, {hi}]"
                    );
                }
            }
        }
    }
}

#[test]
fn occupancy_never_drops_a_visible_voxel_or_segment() {
    let volume = volume();
    let [nx, ny, nz] = volume.dims();
    let bricks =
        BrickRanges::new(&volume, 4, 1, &Progress::new()).unwrap_or_else(|e| panic!("{e:?}"));
    // Opacity only on a narrow band of values, read linearly between texel centres.
    let n = 64;
    let range = [0.0, 1100.0];
    let mut lut = Lut1d {
        range,
        rgba: vec![[1.0, 1.0, 1.0, 0.0]; n],
    };
    lut.rgba[40][3] = 0.7;
    let opacity = |v: f32| {
        let f = ((f64::from(v) - range[0]) / (range[1] - range[0]) * n as f64 - 0.5)
            .clamp(0.0, (n - 1) as f64);
        let k = (f.floor() as usize).min(n - 2);
        let w = f - k as f64;
        f64::from(lut.rgba[k][3]) * (1.0 - w) + f64::from(lut.rgba[k + 1][3]) * w
    };
    let occupied = VisibleValues::of_lut(&lut).occupancy(&bricks);
    let brick_of = |x: usize, y: usize, z: usize| {
        ((z / 4) * bricks.counts[1] + y / 4) * bricks.counts[0] + x / 4
    };
    let mut visible = 0;
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                let v = at(&volume, x, y, z);
                if !v.is_finite() {
                    continue;
                }
                // The voxel, and every value between it and its +x/+y/+z neighbours (a sample
                // between them, inside this voxel's brick, interpolates those).
                let mut values = vec![v];
                for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                    let (x1, y1, z1) = (x + dx, y + dy, z + dz);
                    if x1 < nx && y1 < ny && z1 < nz {
                        let w = at(&volume, x1, y1, z1);
                        if w.is_finite() {
                            values.extend((1..8).map(|t| v + (w - v) * t as f32 / 8.0));
                        }
                    }
                }
                if values.iter().any(|&s| opacity(s) > 0.0) {
                    visible += 1;
                    assert!(occupied[brick_of(x, y, z)], "voxel ({x}, {y}, {z}) = {v}");
                }
            }
        }
    }
    // The definition itself, for several sparse LUTs: a brick whose range holds a visible value
    // is occupied.
    for texels in [&[40][..], &[10, 50], &[0], &[63], &[22, 23]] {
        let mut lut = Lut1d {
            range,
            rgba: vec![[1.0, 1.0, 1.0, 0.0]; n],
        };
        for &t in texels {
            lut.rgba[t][3] = 0.5;
        }
        let read = |v: f64| {
            let f = ((v - range[0]) / (range[1] - range[0]) * n as f64 - 0.5)
                .clamp(0.0, (n - 1) as f64);
            let k = (f.floor() as usize).min(n - 2);
            let w = f - k as f64;
            f64::from(lut.rgba[k][3]) * (1.0 - w) + f64::from(lut.rgba[k + 1][3]) * w
        };
        // The volume's bricks, and 3000 random ranges over the LUT's domain.
        let mut rng = Lcg(texels.len() as u64 + 11);
        let mut ranges = bricks.ranges.clone();
        ranges.extend((0..3000).map(|_| {
            let (a, b) = (
                (rng.next() % 11_000) as f32 / 10.0,
                (rng.next() % 400) as f32 / 10.0,
            );
            [a, a + b]
        }));
        let probe = BrickRanges {
            counts: [ranges.len(), 1, 1],
            ranges,
            ..bricks.clone()
        };
        let occupied = VisibleValues::of_lut(&lut).occupancy(&probe);
        for (o, &[a, b]) in occupied.iter().zip(&probe.ranges) {
            let visible = (0..=400).any(|t| {
                read(f64::from(a) + (f64::from(b) - f64::from(a)) * f64::from(t) / 400.0) > 0.0
            });
            assert!(
                *o || !visible,
                "texels {texels:?}: range [{a}, {b}] holds a visible value"
            );
        }
    }
    let empty = occupied.iter().filter(|&&o| !o).count();
    assert!(
        visible > 0 && empty > 0,
        "{visible} visible voxels, {empty} empty bricks"
    );
    // A transparent TF leaves every brick empty.
    let clear = Lut1d {
        range,
        rgba: vec![[0.0; 4]; n],
    };
    assert!(
        VisibleValues::of_lut(&clear)
            .occupancy(&bricks)
            .iter()
            .all(|&o| !o)
    );
}

/// The chessboard distance against brute force on random grids of several densities.
#[test]
fn distances_match_brute_force() {
    let mut rng = Lcg(3);
    for (counts, one_in) in [
        ([9, 7, 5], 9),
        ([6, 6, 6], 40),
        ([12, 3, 4], 3),
        ([5, 4, 3], 1000),
    ] {
        let [nx, ny, nz] = counts;
        let occupied: Vec<bool> = (0..nx * ny * nz)
            .map(|_| rng.next().is_multiple_of(one_in))
            .collect();
        let got = distance::chessboard(&occupied, counts);
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let mut want = usize::from(distance::MAX_DISTANCE);
                    for (q, _) in occupied.iter().enumerate().filter(|(_, o)| **o) {
                        let (qx, qy, qz) = (q % nx, (q / nx) % ny, q / (nx * ny));
                        let d = x.abs_diff(qx).max(y.abs_diff(qy)).max(z.abs_diff(qz));
                        want = want.min(d);
                    }
                    let here = (z * ny + y) * nx + x;
                    assert_eq!(
                        usize::from(got[here]),
                        want,
                        "{counts:?} at ({x}, {y}, {z})"
                    );
                }
            }
        }
    }
}

/// A 2D TF visible only at steep gradients: a brick's values alone make it visible, its
/// gradient bound below the visible rows makes it empty; against brute force over the rows a
/// bilinear read in the span can reach.
#[test]
fn a_gradient_bound_empties_gentle_bricks_under_a_2d_tf() {
    use voltf_core::tf::{Domain2d, Table2d};
    let (width, height) = (32, 16);
    let domain = Domain2d {
        value: [0.0, 320.0],
        gradient: [0.0, 160.0],
    };
    // Visible where value texel ∈ [10, 14] and gradient row ≥ 8 (gradient ≥ 80).
    let rgba = (0..height)
        .flat_map(|j| (0..width).map(move |i| (i, j)))
        .map(|(i, j)| {
            let on = (10..=14).contains(&i) && j >= 8;
            [1.0, 1.0, 1.0, if on { 0.5 } else { 0.0 }]
        })
        .collect();
    let table = Table2d {
        domain,
        width,
        height,
        depth: 1,
        third_range: [0.0, 1.0],
        axis: voltf_core::tf::two_d::Axis::GradientMagnitude,
        third: None,
        rgba,
    };
    let visible = VisibleValues::of_tf2d(&table);
    // Values 110–130 read texels 10–13.
    assert!(visible.any_in([110.0, 130.0]));
    assert!(visible.any_in_below([110.0, 130.0], 100.0));
    // Gradients up to 40 read rows up to 4.5 (+ the widening): nothing visible there.
    assert!(!visible.any_in_below([110.0, 130.0], 40.0));
    // Values far from the visible columns: empty whatever the gradient.
    assert!(!visible.any_in([250.0, 300.0]));
    let mut rng = Lcg(5);
    for _ in 0..2000 {
        let a = (rng.next() % 3200) as f32 / 10.0;
        let b = a + (rng.next() % 300) as f32 / 10.0;
        let g = (rng.next() % 1600) as f32 / 10.0;
        // A value v reads columns around v/10 − ½, a gradient h rows around h/10 − ½.
        let reach = |v: f32, n: usize| (f64::from(v) / 10.0 - 0.5).clamp(0.0, (n - 1) as f64);
        let reads_visible = (0..=200).any(|t| {
            let v = a + (b - a) * t as f32 / 200.0;
            let column = reach(v, width);
            (0..=100).any(|u| {
                let row = reach(g * u as f32 / 100.0, height);
                let (i0, j0) = (column.floor() as usize, row.floor() as usize);
                [(i0, j0), (i0 + 1, j0), (i0, j0 + 1), (i0 + 1, j0 + 1)]
                    .iter()
                    .any(|&(i, j)| (10..=14).contains(&i.min(width - 1)) && j.min(height - 1) >= 8)
            })
        });
        if reads_visible {
            assert!(visible.any_in_below([a, b], g), "[{a}, {b}] below {g}");
        }
    }
}
