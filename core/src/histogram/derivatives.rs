//! |∇f| and the second directional derivative along the gradient, f″ = ∇fᵀ H ∇f / |∇f|², a
//! row of voxels at a time: what the boundary statistics average (Kindlmann & Durkin, the
//! report's §6). Central differences in world units over the clamped neighbours (one-sided at
//! the borders, as `numpy.gradient`; second derivatives with the border voxel repeated);
//! non-finite voxels read as 0; an axis of one voxel contributes nothing.
//!
//! A row reads the nine rows (y ± 1, z ± 1) around it once, widened to f64, instead of
//! dispatching on the voxel type per neighbour: the per-voxel arithmetic is unchanged (the
//! tests compare it bit for bit with a voxel-by-voxel reference).

use crate::voxel::Voxel;
use crate::{Volume, with_voxels};

/// The nine neighbour rows of one row, reused from row to row.
#[derive(Default)]
pub(crate) struct Scratch {
    rows: [Vec<f64>; 9],
    /// Which (y, z) row each of `rows` holds, while a plane is visited
    /// ([`plane_derivatives`]); `None` otherwise.
    held: [Option<[usize; 2]>; 9],
    /// |∇f| and f″ (NaN where the gradient is 0) of the row's interior voxels.
    g: Vec<f64>,
    h: Vec<f64>,
}

/// Row indices into the nine neighbour rows: y offset (−1, 0, +1) × z offset (−1, 0, +1).
const fn at(dy: usize, dz: usize) -> usize {
    dy * 3 + dz
}

/// Calls `visit(x, f, |∇f|, f″ along ∇f)` for every voxel of row (y, z) of `volume`, world
/// units, with `f` the voxel's value as stored (NaN or infinite included); f″ is `None` where
/// the gradient is 0.
pub(crate) fn row_derivatives(
    volume: &Volume,
    y: usize,
    z: usize,
    scratch: &mut Scratch,
    visit: impl FnMut(usize, f64, f64, Option<f64>),
) {
    scratch.held = [None; 9];
    with_voxels!(volume.data(), voxels => {
        typed_row(voxels, volume.dims(), volume.spacing(), [y, z], scratch, visit);
    });
}

/// [`row_derivatives`] for every row of plane z, y ascending (`visit` gets y too): each row
/// converts only the neighbour rows the one before did not (three of nine).
pub(crate) fn plane_derivatives(
    volume: &Volume,
    z: usize,
    scratch: &mut Scratch,
    mut visit: impl FnMut(usize, usize, f64, f64, Option<f64>),
) {
    scratch.held = [None; 9];
    let ny = volume.dims()[1];
    with_voxels!(volume.data(), voxels => {
        for y in 0..ny {
            typed_row(voxels, volume.dims(), volume.spacing(), [y, z], scratch, |x, f, g, h| {
                visit(x, y, f, g, h);
            });
        }
    });
    scratch.held = [None; 9];
}

fn typed_row<T: Voxel>(
    voxels: &[T],
    dims: [usize; 3],
    spacing: [f64; 3],
    [y, z]: [usize; 2],
    scratch: &mut Scratch,
    mut visit: impl FnMut(usize, f64, f64, Option<f64>),
) {
    let [nx, ny, nz] = dims;
    let own = nx * (y + ny * z);
    let value = |x: usize| voxels[own + x].to_f64();
    let ys = [y.saturating_sub(1), y, (y + 1).min(ny - 1)];
    let zs = [z.saturating_sub(1), z, (z + 1).min(nz - 1)];
    // Which slot holds each neighbour: one already converted for an earlier row of the plane,
    // else a slot no neighbour of this row needs.
    let wanted: [[usize; 2]; 9] = std::array::from_fn(|k| [ys[k / 3], zs[k % 3]]);
    let mut slot_of = [usize::MAX; 9];
    for (k, key) in wanted.iter().enumerate() {
        if let Some(slot) = scratch.held.iter().position(|h| *h == Some(*key)) {
            slot_of[k] = slot;
        }
    }
    for k in 0..9 {
        if slot_of[k] != usize::MAX {
            continue;
        }
        let free = (0..9).find(|slot| !slot_of.contains(slot)).unwrap_or(k);
        let [yy, zz] = wanted[k];
        let start = nx * (yy + ny * zz);
        let out = &mut scratch.rows[free];
        out.clear();
        out.extend(voxels[start..start + nx].iter().map(|&v| {
            let v = v.to_f64();
            if v.is_finite() { v } else { 0.0 }
        }));
        scratch.held[free] = Some(wanted[k]);
        slot_of[k] = free;
    }
    // The same key twice (a clamped border) shares one slot.
    let rows: [&[f64]; 9] = std::array::from_fn(|k| scratch.rows[slot_of[k]].as_slice());
    let r = &rows;
    let active = dims.map(|d| d >= 2);
    let span_y = (ys[2] - ys[0]) as f64 * spacing[1];
    let span_z = (zs[2] - zs[0]) as f64 * spacing[2];
    // The voxels inside the row (both x neighbours), every axis with two voxels or more: the
    // same formulas written out for the whole row (no per-axis branch, the divisions by the
    // row's constant spans made multiplications by their reciprocals, the sums regrouped:
    // within a few ulps of the general path), then visited; the ends take the general path
    // below.
    let interior = if active.iter().all(|&a| a) && nx >= 3 {
        1..nx - 1
    } else {
        0..0
    };
    if !interior.is_empty() {
        let spans = [2.0 * spacing[0], span_y, span_z];
        let inv_spans = spans.map(|s| 1.0 / s);
        let inv_squares = spacing.map(|s| 1.0 / (s * s));
        let [inv_xy, inv_xz, inv_yz] = [
            1.0 / (spans[0] * spans[1]),
            1.0 / (spans[0] * spans[2]),
            1.0 / (spans[1] * spans[2]),
        ];
        let (mut g_out, mut h_out) = (
            std::mem::take(&mut scratch.g),
            std::mem::take(&mut scratch.h),
        );
        g_out.clear();
        h_out.clear();
        g_out.resize(nx - 2, 0.0);
        h_out.resize(nx - 2, 0.0);
        let constants = Constants {
            spans: inv_spans,
            squares: inv_squares,
            mixed: [inv_xy, inv_xz, inv_yz],
        };
        interior_row(r, &constants, &mut g_out, &mut h_out);
        for (i, (&g, &h)) in g_out.iter().zip(&h_out).enumerate() {
            let x = i + 1;
            visit(x, value(x), g, (!h.is_nan()).then_some(h));
        }
        scratch.g = g_out;
        scratch.h = h_out;
    }
    for x in (0..nx).filter(|x| !interior.contains(x)) {
        let (xl, xh) = (x.saturating_sub(1), (x + 1).min(nx - 1));
        let spans = [(xh - xl) as f64 * spacing[0], span_y, span_z];
        let centre = r[at(1, 1)][x];
        // Per axis: the value at the high and the low neighbour.
        let ends = [
            [r[at(1, 1)][xh], r[at(1, 1)][xl]],
            [r[at(2, 1)][x], r[at(0, 1)][x]],
            [r[at(1, 2)][x], r[at(1, 0)][x]],
        ];
        // Per axis pair (a, b): f(hi, hi), f(hi, lo), f(lo, hi), f(lo, lo).
        let corners = |a: usize, b: usize| -> [f64; 4] {
            match (a, b) {
                (0, 1) => [
                    r[at(2, 1)][xh],
                    r[at(0, 1)][xh],
                    r[at(2, 1)][xl],
                    r[at(0, 1)][xl],
                ],
                (0, 2) => [
                    r[at(1, 2)][xh],
                    r[at(1, 0)][xh],
                    r[at(1, 2)][xl],
                    r[at(1, 0)][xl],
                ],
                _ => [
                    r[at(2, 2)][x],
                    r[at(2, 0)][x],
                    r[at(0, 2)][x],
                    r[at(0, 0)][x],
                ],
            }
        };
        let mut grad = [0.0; 3];
        let mut hess = [[0.0; 3]; 3];
        for a in 0..3 {
            if !active[a] {
                continue;
            }
            let [hi, lo] = ends[a];
            grad[a] = (hi - lo) / spans[a];
            hess[a][a] = (hi - 2.0 * centre + lo) / (spacing[a] * spacing[a]);
            for b in (a + 1)..3 {
                if !active[b] {
                    continue;
                }
                let [hh, hl, lh, ll] = corners(a, b);
                let mixed = (hh - hl - lh + ll) / (spans[a] * spans[b]);
                hess[a][b] = mixed;
                hess[b][a] = mixed;
            }
        }
        let g2: f64 = grad.iter().map(|c| c * c).sum();
        if g2 <= 0.0 {
            visit(x, value(x), 0.0, None);
            continue;
        }
        let mut along = 0.0;
        for a in 0..3 {
            for b in 0..3 {
                along += grad[a] * hess[a][b] * grad[b];
            }
        }
        visit(x, value(x), g2.sqrt(), Some(along / g2));
    }
}

/// The reciprocals an interior row multiplies by.
struct Constants {
    /// 1 / span per axis (twice the spacing along x).
    spans: [f64; 3],
    /// 1 / spacing² per axis.
    squares: [f64; 3],
    /// 1 / (span_a · span_b) for xy, xz, yz.
    mixed: [f64; 3],
}

/// |∇f| and f″ (NaN where the gradient is 0) of the interior voxels 1..nx−1 of the row whose
/// nine neighbour rows are `r`, into `g_out` and `h_out` (nx − 2 each). Every input is a slice
/// of the interior's length shifted by its x offset, so the loop indexes without bounds
/// checks and vectorizes; compiled for AVX2 and AVX-512 too, chosen at run time (no fused
/// multiply-adds: Rust does not contract, so every target gives the same bits).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn interior_row(r: &[&[f64]; 9], k: &Constants, g_out: &mut [f64], h_out: &mut [f64]) {
    let n = g_out.len().min(h_out.len());
    let shifted = |row: usize, dx: usize| &r[row][dx..dx + n];
    let (c_lo, c, c_hi) = (
        shifted(at(1, 1), 0),
        shifted(at(1, 1), 1),
        shifted(at(1, 1), 2),
    );
    let (yh, yl, zh, zl) = (
        shifted(at(2, 1), 1),
        shifted(at(0, 1), 1),
        shifted(at(1, 2), 1),
        shifted(at(1, 0), 1),
    );
    let (yh_hi, yl_hi, yh_lo, yl_lo) = (
        shifted(at(2, 1), 2),
        shifted(at(0, 1), 2),
        shifted(at(2, 1), 0),
        shifted(at(0, 1), 0),
    );
    let (zh_hi, zl_hi, zh_lo, zl_lo) = (
        shifted(at(1, 2), 2),
        shifted(at(1, 0), 2),
        shifted(at(1, 2), 0),
        shifted(at(1, 0), 0),
    );
    let (hh, hl, lh, ll) = (
        shifted(at(2, 2), 1),
        shifted(at(2, 0), 1),
        shifted(at(0, 2), 1),
        shifted(at(0, 0), 1),
    );
    let (g_out, h_out) = (&mut g_out[..n], &mut h_out[..n]);
    let [sx, sy, sz] = k.spans;
    let [qx, qy, qz] = k.squares;
    let [mxy, mxz, myz] = k.mixed;
    for i in 0..n {
        let centre = c[i];
        let gx = (c_hi[i] - c_lo[i]) * sx;
        let gy = (yh[i] - yl[i]) * sy;
        let gz = (zh[i] - zl[i]) * sz;
        let g2 = gx * gx + gy * gy + gz * gz;
        let dxx = (c_hi[i] - 2.0 * centre + c_lo[i]) * qx;
        let dyy = (yh[i] - 2.0 * centre + yl[i]) * qy;
        let dzz = (zh[i] - 2.0 * centre + zl[i]) * qz;
        let dxy = (yh_hi[i] - yl_hi[i] - yh_lo[i] + yl_lo[i]) * mxy;
        let dxz = (zh_hi[i] - zl_hi[i] - zh_lo[i] + zl_lo[i]) * mxz;
        let dyz = (hh[i] - hl[i] - lh[i] + ll[i]) * myz;
        let along = gx * (dxx * gx + dxy * gy + dxz * gz)
            + gy * (dxy * gx + dyy * gy + dyz * gz)
            + gz * (dxz * gx + dyz * gy + dzz * gz);
        g_out[i] = g2.sqrt();
        h_out[i] = if g2 > 0.0 { along / g2 } else { f64::NAN };
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::VoxelData;

    /// The reference: |∇f| and f″ along ∇f (`None` where the gradient is 0) at voxel `p`,
    /// voxel by voxel (also the joint pass's).
    pub(in crate::histogram) fn derivatives(
        volume: &Volume,
        p: [usize; 3],
        spacing: [f64; 3],
    ) -> (f64, Option<f64>) {
        let dims = volume.dims();
        let f = |q: [usize; 3]| {
            let v = volume.value(q[0], q[1], q[2]);
            if v.is_finite() { v } else { 0.0 }
        };
        // The neighbours along each axis (clamped) and their distance, world units.
        let lo = |a: usize| {
            let mut q = p;
            q[a] = p[a].saturating_sub(1);
            q
        };
        let hi = |a: usize| {
            let mut q = p;
            q[a] = (p[a] + 1).min(dims[a] - 1);
            q
        };
        let span = |a: usize| (hi(a)[a] - lo(a)[a]) as f64 * spacing[a];
        let centre = f(p);
        let mut grad = [0.0; 3];
        let mut hess = [[0.0; 3]; 3];
        for a in 0..3 {
            if dims[a] < 2 {
                continue;
            }
            grad[a] = (f(hi(a)) - f(lo(a))) / span(a);
            hess[a][a] = (f(hi(a)) - 2.0 * centre + f(lo(a))) / (spacing[a] * spacing[a]);
            for b in (a + 1)..3 {
                if dims[b] < 2 {
                    continue;
                }
                let corner = |da: bool, db: bool| {
                    let mut q = if da { hi(a) } else { lo(a) };
                    q[b] = if db { hi(b)[b] } else { lo(b)[b] };
                    f(q)
                };
                let mixed = (corner(true, true) - corner(true, false) - corner(false, true)
                    + corner(false, false))
                    / (span(a) * span(b));
                hess[a][b] = mixed;
                hess[b][a] = mixed;
            }
        }
        let g2: f64 = grad.iter().map(|c| c * c).sum();
        if g2 <= 0.0 {
            return (0.0, None);
        }
        let mut along = 0.0;
        for a in 0..3 {
            for b in 0..3 {
                along += grad[a] * hess[a][b] * grad[b];
            }
        }
        (g2.sqrt(), Some(along / g2))
    }

    /// Every voxel of volumes with NaNs, flat axes and non-uniform spacing: the rows give the
    /// reference's values, bit for bit at the rows' ends and within 1e-12 relative inside
    /// (where they multiply by reciprocals).
    #[test]
    fn rows_equal_the_voxel_by_voxel_reference() {
        for dims in [[13, 11, 9], [7, 1, 5], [1, 6, 4], [9, 8, 1], [2, 2, 2]] {
            let n = dims.iter().product::<usize>();
            let data = (0..n)
                .map(|i| {
                    if i % 37 == 5 {
                        f32::NAN
                    } else {
                        ((i * 7919) % 101) as f32 * 0.37 + (i % 13) as f32
                    }
                })
                .collect();
            let volume = Volume::new("t", dims, [0.7, 1.0, 2.5], VoxelData::F32(data)).unwrap();
            let mut scratch = Scratch::default();
            for z in 0..dims[2] {
                // A plane at a time (rows reused) gives what a row at a time gives.
                let mut by_row = Vec::new();
                for y in 0..dims[1] {
                    row_derivatives(&volume, y, z, &mut scratch, |x, v, g, h| {
                        by_row.push((x, y, v.to_bits(), g.to_bits(), h.map(f64::to_bits)));
                    });
                }
                let mut by_plane = Vec::new();
                plane_derivatives(&volume, z, &mut scratch, |x, y, v, g, h| {
                    by_plane.push((x, y, v.to_bits(), g.to_bits(), h.map(f64::to_bits)));
                });
                assert_eq!(by_plane, by_row, "{dims:?} plane {z}");
                for y in 0..dims[1] {
                    row_derivatives(&volume, y, z, &mut scratch, |x, v, g, h| {
                        let (rg, rh) = derivatives(&volume, [x, y, z], volume.spacing());
                        assert_eq!(v.to_bits(), volume.value(x, y, z).to_bits());
                        let close = |a: f64, b: f64| {
                            if x == 0 || x + 1 == dims[0] {
                                a.to_bits() == b.to_bits()
                            } else {
                                (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
                            }
                        };
                        assert!(close(g, rg), "{dims:?} {x} {y} {z}: |∇f| {g} {rg}");
                        assert_eq!(h.is_some(), rh.is_some(), "{dims:?} {x} {y} {z}");
                        if let (Some(h), Some(rh)) = (h, rh) {
                            assert!(close(h, rh), "{dims:?} {x} {y} {z}: f″ {h} {rh}");
                        }
                    });
                }
            }
        }
    }
}
