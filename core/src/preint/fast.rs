//! The fast table: Engel, Kraus and Ertl's approximation without attenuation inside the
//! segment (2001), from integral functions T(s) = ∫σ and K(s) = ∫σc.
//!
//! α = 1 − exp(−d·(T(s_b) − T(s_f))/(s_b − s_f)) is exact; the colour
//! C ≈ d·(K(s_b) − K(s_f))/(s_b − s_f) ignores that the medium in front of a point dims it, so
//! it can exceed α for dense TFs — the colour-bleeding artifact, counted and optionally clamped.
//! Iso-surfaces cut a segment into pieces, each approximated the same way and composited with
//! the surfaces in ray order.

use rayon::prelude::*;

use super::composite::{Px, over};
use super::exact::homogeneous;
use super::fastmath::exp_neg;
use super::iso::IsoPaint;
use super::sampled::SampledTf;

/// What a fast table is computed from.
pub(crate) struct FastInput<'a> {
    pub tf: &'a SampledTf<'a>,
    pub range: [f64; 2],
    pub size: usize,
    pub step_len_world: f64,
    pub iso: &'a IsoPaint,
    pub clamp: bool,
}

/// One piece without inner attenuation: `scale` = d/|s_b − s_f|, `dt`/`dk` the (signed alike)
/// differences of T and K across it.
#[inline]
fn piece(scale: f64, dt: f64, dk: [f64; 3]) -> ([f64; 3], f64) {
    let alpha = -(-scale * dt).exp_m1();
    ([scale * dk[0], scale * dk[1], scale * dk[2]], alpha)
}

/// Computes the fast table (row = back index j) and how many entries had a colour channel
/// above α before any clamping; clamps them when `clamp` is set.
pub(crate) fn fast_table(input: &FastInput<'_>) -> (Vec<Px>, usize) {
    let size = input.size;
    // The table is cleared on one core while the other integrates the TF.
    let (mut table, p) = rayon::join(|| vec![[0.0f32; 4]; size * size], || prepare(input));
    let bleeding = table
        .par_chunks_exact_mut(size)
        .enumerate()
        .map_init(
            || (vec![0.0f32; size], vec![0.0f32; size]),
            |(tau, decay), (j, row)| fast_row(input, &p, j, (tau, decay), row),
        )
        .sum();
    (table, bleeding)
}

/// What every row of the fast table reads.
struct Prepared {
    /// T and K at the bin centres.
    integrals: Vec<(f64, [f64; 3])>,
    /// T, as a column.
    depth: Vec<f64>,
    /// K per channel, as columns.
    emission: [Vec<f64>; 3],
    /// T and K at the iso values.
    iso_integrals: Vec<(f64, [f64; 3])>,
    /// The diagonal entries, computed here rather than in the vector kernel, where a call
    /// into libm per row stalled the row's loops.
    diagonal: Vec<Px>,
    /// d / (n·Δ) for n = |k − (N − 1)|, k = 0..2N−1 (mirrored so each row reads one slice);
    /// the diagonal's entry is replaced in each row.
    scales: Vec<f64>,
}

/// T and K at the bin centres and iso values, the diagonal and the scales.
fn prepare(input: &FastInput<'_>) -> Prepared {
    let FastInput {
        tf,
        range,
        size,
        step_len_world,
        iso,
        ..
    } = *input;
    let bin_width = (range[1] - range[0]) / size as f64;
    let center = |i: usize| range[0] + bin_width * (i as f64 + 0.5);
    let integrals: Vec<(f64, [f64; 3])> = (0..size).map(|i| tf.integral_to(center(i))).collect();
    // The same as columns, for the vector loops.
    let depth: Vec<f64> = integrals.iter().map(|p| p.0).collect();
    let emission: [Vec<f64>; 3] =
        std::array::from_fn(|c| integrals.iter().map(|p| p.1[c]).collect());
    let iso_integrals: Vec<(f64, [f64; 3])> =
        iso.values().iter().map(|&v| tf.integral_to(v)).collect();
    // The diagonal entries, computed here rather than in the vector kernel, where a call into
    // libm per row stalled the row's loops.
    let diagonal: Vec<Px> = (0..size)
        .map(|i| homogeneous(tf, center(i), step_len_world))
        .collect();
    // d / (n·Δ) for n = |k − (N − 1)|, k = 0..2N−1 (mirrored so each row reads one slice); the
    // diagonal's entry is replaced in each row.
    let scales: Vec<f64> = (0..2 * size - 1)
        .map(|k| step_len_world / (k.abs_diff(size - 1).max(1) as f64 * bin_width))
        .collect();
    Prepared {
        integrals,
        depth,
        emission,
        iso_integrals,
        diagonal,
        scales,
    }
}

/// Row j (back index) of the fast table; returns its count of bleeding entries. Compiled for
/// AVX-512 and AVX2 as well, picked at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn fast_row(
    input: &FastInput<'_>,
    p: &Prepared,
    j: usize,
    (tau, decay): (&mut [f32], &mut [f32]),
    row: &mut [Px],
) -> usize {
    let FastInput {
        size, iso, clamp, ..
    } = *input;
    let Prepared {
        integrals,
        depth,
        emission,
        iso_integrals,
        scales,
        ..
    } = p;
    let diagonal = p.diagonal[j];
    let (tb, kb) = integrals[j];
    // d/(|i − j|·Δ) for i = 0..N as one contiguous slice of the mirrored scale table, so the
    // loops below are plain zips that vectorize.
    let row_scales = &scales[size - 1 - j..2 * size - 1 - j];
    for ((t, &scale), &ti) in tau.iter_mut().zip(row_scales).zip(depth) {
        *t = (scale * (tb - ti).abs()) as f32;
    }
    for (e, &t) in decay.iter_mut().zip(tau.iter()) {
        *e = exp_neg(t);
    }
    // Colour channels one at a time from the columns of K, so each loop is plain f64 vector
    // arithmetic, then interleaved with α.
    let [k0, k1, k2] = emission;
    let (k0, k1, k2) = (&k0[..size], &k1[..size], &k2[..size]);
    let (row_scales, decay) = (&row_scales[..size], &decay[..size]);
    let row = &mut row[..size];
    let bleeds =
        |e: &Px| usize::from(e[0] > e[3]) | usize::from(e[1] > e[3]) | usize::from(e[2] > e[3]);
    if iso.is_empty() {
        // One pass: entry, bleeding count and clamp from the values in registers, before they
        // are interleaved (clamping an entry that does not bleed changes nothing, so it is
        // branch-free and vectorizes). Entry j, computed here with a stand-in scale, is then
        // replaced by the diagonal.
        let mut bleeding = 0;
        for i in 0..size {
            let scale = row_scales[i];
            let (r, g, b) = (
                (scale * (kb[0] - k0[i]).abs()) as f32,
                (scale * (kb[1] - k1[i]).abs()) as f32,
                (scale * (kb[2] - k2[i]).abs()) as f32,
            );
            let a = 1.0 - decay[i];
            bleeding += usize::from(r > a) | usize::from(g > a) | usize::from(b > a);
            row[i] = if clamp {
                [r.min(a), g.min(a), b.min(a), a]
            } else {
                [r, g, b, a]
            };
        }
        let scale = row_scales[j];
        let stand_in = [
            (scale * (kb[0] - k0[j]).abs()) as f32,
            (scale * (kb[1] - k1[j]).abs()) as f32,
            (scale * (kb[2] - k2[j]).abs()) as f32,
            1.0 - decay[j],
        ];
        let a = diagonal[3];
        row[j] = if clamp {
            [
                diagonal[0].min(a),
                diagonal[1].min(a),
                diagonal[2].min(a),
                a,
            ]
        } else {
            diagonal
        };
        return bleeding - bleeds(&stand_in) + bleeds(&diagonal);
    }
    for i in 0..size {
        let scale = row_scales[i];
        row[i] = [
            (scale * (kb[0] - k0[i]).abs()) as f32,
            (scale * (kb[1] - k1[i]).abs()) as f32,
            (scale * (kb[2] - k2[i]).abs()) as f32,
            1.0 - decay[i],
        ];
    }
    row[j] = diagonal;
    if !iso.is_empty() {
        for (i, entry) in row.iter_mut().enumerate() {
            let crossings = iso.crossings(i, j);
            if crossings.is_empty() {
                continue;
            }
            let (color, alpha) = composite_with_surfaces(
                row_scales[i],
                integrals[i],
                integrals[j],
                iso_integrals,
                crossings,
                iso,
                j > i,
            );
            *entry = [
                color[0] as f32,
                color[1] as f32,
                color[2] as f32,
                alpha as f32,
            ];
        }
    }
    let mut bleeding = 0;
    for entry in row.iter_mut() {
        let a = entry[3];
        bleeding += bleeds(entry);
        if clamp {
            *entry = [entry[0].min(a), entry[1].min(a), entry[2].min(a), a];
        }
    }
    bleeding
}

/// Pieces between the segment's ends and the crossed surfaces (indices `crossings`, ascending),
/// composited with the surfaces in ray order.
fn composite_with_surfaces(
    scale: f64,
    start: (f64, [f64; 3]),
    end: (f64, [f64; 3]),
    iso_integrals: &[(f64, [f64; 3])],
    crossings: std::ops::Range<usize>,
    iso: &IsoPaint,
    forward: bool,
) -> ([f64; 3], f64) {
    let order: Vec<usize> = if forward {
        crossings.collect()
    } else {
        crossings.rev().collect()
    };
    let mut acc: Px = [0.0; 4];
    let mut from = start;
    let medium = |a: (f64, [f64; 3]), b: (f64, [f64; 3])| {
        let (c, alpha) = piece(
            scale,
            (b.0 - a.0).abs(),
            std::array::from_fn(|k| (b.1[k] - a.1[k]).abs()),
        );
        [c[0] as f32, c[1] as f32, c[2] as f32, alpha as f32]
    };
    for a in order {
        acc = over(acc, medium(from, iso_integrals[a]));
        let surface = if forward {
            iso.front()[a]
        } else {
            iso.back()[a]
        };
        acc = over(acc, surface);
        from = iso_integrals[a];
    }
    acc = over(acc, medium(from, end));
    (
        [f64::from(acc[0]), f64::from(acc[1]), f64::from(acc[2])],
        f64::from(acc[3]),
    )
}
