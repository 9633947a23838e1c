//! The fast table: Engel, Kraus and Ertl's approximation without attenuation inside the
//! segment (2001), from integral functions T(s) = ∫σ and K(s) = ∫σc.
//!
//! α = 1 − exp(−d·(T(s_b) − T(s_f))/(s_b − s_f)) is exact; the colour
//! C ≈ d·(K(s_b) − K(s_f))/(s_b − s_f) ignores that the medium in front of a point dims it, so
//! it can exceed α for dense TFs — the colour-bleeding artifact, counted and optionally clamped.

use super::composite::Rgba;
use super::exact::homogeneous;
use super::fine::FineIntegrals;
use super::sampled::SampledTf;

/// Cells per bin for the integral functions (Simpson on half bins).
const CELLS_PER_BIN: usize = 2;

/// Computes the fast table into `out` (row = back index j); returns how many entries had a
/// colour channel above α before any clamping, and clamps them when `clamp` is set.
pub(crate) fn fast_table(
    tf: &SampledTf<'_>,
    range: [f64; 2],
    size: usize,
    step_len_world: f64,
    clamp: bool,
    out: &mut [Rgba],
) -> usize {
    debug_assert_eq!(out.len(), size * size);
    let fine = FineIntegrals::new(tf, range, size, CELLS_PER_BIN);
    let bin_width = (range[1] - range[0]) / size as f64;
    let centers: Vec<(f64, [f64; 3])> = (0..size)
        .map(|i| {
            let g = fine.center(i);
            (fine.depth[g], fine.emission[g])
        })
        .collect();
    let mut bleeding = 0;
    for (j, row) in out.chunks_exact_mut(size).enumerate() {
        let (tb, kb) = centers[j];
        for (i, entry) in row.iter_mut().enumerate() {
            if i == j {
                *entry = homogeneous(tf, range[0] + bin_width * (i as f64 + 0.5), step_len_world);
                continue;
            }
            let (tf_, kf) = centers[i];
            // d / (s_b − s_f) with the sign folded in: both differences flip together.
            let scale = step_len_world / ((j as f64 - i as f64) * bin_width);
            let alpha = -(-scale * (tb - tf_)).exp_m1();
            let mut c = [
                scale * (kb[0] - kf[0]),
                scale * (kb[1] - kf[1]),
                scale * (kb[2] - kf[2]),
                alpha,
            ];
            if c[..3].iter().any(|&v| v > alpha) {
                bleeding += 1;
                if clamp {
                    for v in &mut c[..3] {
                        *v = v.min(alpha);
                    }
                }
            }
            *entry = c;
        }
    }
    bleeding
}
