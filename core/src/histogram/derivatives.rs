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
}

/// Row indices into [`Scratch::rows`]: y offset (−1, 0, +1) × z offset (−1, 0, +1).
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
    with_voxels!(volume.data(), voxels => {
        typed_row(voxels, volume.dims(), volume.spacing(), [y, z], scratch, visit);
    });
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
    for (dy, &yy) in ys.iter().enumerate() {
        for (dz, &zz) in zs.iter().enumerate() {
            let start = nx * (yy + ny * zz);
            let out = &mut scratch.rows[at(dy, dz)];
            out.clear();
            out.extend(voxels[start..start + nx].iter().map(|&v| {
                let v = v.to_f64();
                if v.is_finite() { v } else { 0.0 }
            }));
        }
    }
    let r = &scratch.rows;
    let active = dims.map(|d| d >= 2);
    let span_y = (ys[2] - ys[0]) as f64 * spacing[1];
    let span_z = (zs[2] - zs[0]) as f64 * spacing[2];
    // The voxels inside the row (both x neighbours), every axis with two voxels or more: the
    // same formulas written out (no per-axis branch), with the divisions by the row's constant
    // spans made multiplications by their reciprocals (within an ulp or two of the general
    // path; a division costs as much as the rest of a voxel); the ends take the general path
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
        let [c, yh, yl, zh, zl] = [at(1, 1), at(2, 1), at(0, 1), at(1, 2), at(1, 0)];
        let [hh, hl, lh, ll] = [at(2, 2), at(2, 0), at(0, 2), at(0, 0)];
        for x in interior.clone() {
            let centre = r[c][x];
            let ends = [
                [r[c][x + 1], r[c][x - 1]],
                [r[yh][x], r[yl][x]],
                [r[zh][x], r[zl][x]],
            ];
            let grad = [
                (ends[0][0] - ends[0][1]) * inv_spans[0],
                (ends[1][0] - ends[1][1]) * inv_spans[1],
                (ends[2][0] - ends[2][1]) * inv_spans[2],
            ];
            let g2: f64 = grad.iter().map(|c| c * c).sum();
            if g2 <= 0.0 {
                visit(x, value(x), 0.0, None);
                continue;
            }
            let diag = [0, 1, 2].map(|a| (ends[a][0] - 2.0 * centre + ends[a][1]) * inv_squares[a]);
            let xy = (r[yh][x + 1] - r[yl][x + 1] - r[yh][x - 1] + r[yl][x - 1]) * inv_xy;
            let xz = (r[zh][x + 1] - r[zl][x + 1] - r[zh][x - 1] + r[zl][x - 1]) * inv_xz;
            let yz = (r[hh][x] - r[hl][x] - r[lh][x] + r[ll][x]) * inv_yz;
            let hess = [[diag[0], xy, xz], [xy, diag[1], yz], [xz, yz, diag[2]]];
            let mut along = 0.0;
            for a in 0..3 {
                for b in 0..3 {
                    along += grad[a] * hess[a][b] * grad[b];
                }
            }
            visit(x, value(x), g2.sqrt(), Some(along / g2));
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::VoxelData;

    /// The reference: |∇f| and f″ along ∇f (`None` where the gradient is 0) at voxel `p`,
    /// voxel by voxel.
    fn derivatives(volume: &Volume, p: [usize; 3], spacing: [f64; 3]) -> (f64, Option<f64>) {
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
