//! The exact table's diagonals, [`LANES`] at a time, written straight into the table.
//!
//! The same cells, blocks and van Herk / Gil–Werman windows as [`super::exact`] (see there for
//! the method and its error bound), reorganised for the vector units: one *lane* per diagonal,
//! [`LANES`] consecutive diagonals n₀, n₀+1, … (all cutting their bins into the same number of
//! cells) in structure-of-arrays registers, so every over operation and every e^{−x} of a cell
//! runs on all of them at once. The diagonals differ only in their ray length per data value
//! (a per-lane factor on the shared cell depths) and their window length n₀ + l, so the chunk
//! resets of the window scheme become per-lane masks.
//!
//! Two scans per group of diagonals:
//! - right to left, every lane at block r: the suffix composites (chunk end down to r) of the
//!   forward and backward blocks, kept in a buffer;
//! - left to right, lane l at block q + l: the prefix composites (chunk start up to q + l),
//!   combined at once with the kept suffix at s = q − n₀ + 1 into the windows starting at s.
//!   Lane l's window [s, s + n₀ + l − 1] ends at block q + l, which is why the lanes are
//!   skewed here: the skewed cell data of consecutive blocks load as one contiguous vector.
//!
//! Lane l at s produces entry (s, s + n₀ + l) (forward) and entry (s + n₀ + l, s) (backward):
//! the backward entries of one step are a contiguous run of row s, and the forward entries of
//! row j come from LANES consecutive steps, so each group owns, per row, one run of columns on
//! each side of the diagonal ([`split_rows`]) and groups write the table in parallel without
//! a scatter pass.
//!
//! Every composite is the same sequence of over operations as in the per-diagonal code up to
//! the association of the block folds, so the error analysis carries over unchanged.

#![allow(
    clippy::inline_always,
    reason = "the lane helpers must inline into the multiversioned kernel to get its target \
              features; as calls they would run at the baseline ISA"
)]

use rayon::prelude::*;

use super::composite::Px;
use super::fastmath::exp_neg;
use super::fine::FineIntegrals;
use super::medium::linear_color_correction_f32;
use crate::Progress;

/// Diagonals per group: one AVX-512 register of f32 per channel.
pub(crate) const LANES: usize = 16;

/// One f32 per lane.
type V = [f32; LANES];

/// Premultiplied RGBA per lane.
type PxV = [V; 4];

const ZERO: V = [0.0; LANES];
const CLEAR_V: PxV = [ZERO; 4];

/// The cells of every block at one resolution, `cells_per_bin` per block, laid out
/// cell-major (cell c of block t at c·stride + LANES + t) with [`LANES`] blocks of zero
/// padding on both sides, so the c-th cells of consecutive blocks are one contiguous load and
/// skewed reads may run past either end (zero depth: transparent cells).
pub(crate) struct BlockLevel {
    /// Cells per bin (per block).
    pub cells_per_bin: usize,
    stride: usize,
    /// ∫σ ds over the cell.
    depth: Vec<f32>,
    /// Extinction-weighted mean colour.
    mean: [Vec<f32>; 3],
    /// Colour change across the cell.
    delta: [Vec<f32>; 3],
}

impl BlockLevel {
    /// The cells between bin 0's centre and bin N−1's centre at `cells_per_bin` per bin, the
    /// same values as [`super::medium::Level::new`].
    pub fn new(fine: &FineIntegrals, size: usize, cells_per_bin: usize) -> Self {
        let f = fine.cells_per_bin / cells_per_bin;
        let blocks = size - 1;
        let stride = blocks + 2 * LANES;
        let base = fine.center(0);
        let len = cells_per_bin * stride;
        let mut depth = vec![0.0; len];
        let mut mean = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
        let mut delta = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
        for t in 0..blocks {
            for c in 0..cells_per_bin {
                let a = base + (t * cells_per_bin + c) * f;
                let b = a + f;
                let (d, e) = fine.between(a, b);
                let at = c * stride + LANES + t;
                depth[at] = d as f32;
                let inv = if d > 0.0 { 1.0 / d } else { 0.0 };
                let (ca, cb) = (fine.color[a], fine.color[b]);
                for ch in 0..3 {
                    mean[ch][at] = (e[ch] * inv) as f32;
                    delta[ch][at] = (cb[ch] - ca[ch]) as f32;
                }
            }
        }
        Self {
            cells_per_bin,
            stride,
            depth,
            mean,
            delta,
        }
    }
}

/// Consecutive diagonals n0 .. n0 + lanes that share one cell resolution.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Group {
    /// The first diagonal.
    pub n0: usize,
    /// How many diagonals (1..=LANES).
    pub lanes: usize,
    /// Index of their [`BlockLevel`].
    pub level: usize,
}

/// Cuts diagonals 1..size into groups of at most [`LANES`] consecutive diagonals with the
/// same cells per bin; `level_of(n)` is diagonal n's level index.
pub(crate) fn groups(size: usize, level_of: impl Fn(usize) -> usize) -> Vec<Group> {
    let mut out: Vec<Group> = Vec::new();
    for n in 1..size {
        let level = level_of(n);
        match out.last_mut() {
            Some(g) if g.level == level && g.lanes < LANES => g.lanes += 1,
            _ => out.push(Group {
                n0: n,
                lanes: 1,
                level,
            }),
        }
    }
    out
}

/// Each group's runs of the table, row by row: `forward[j − n0]` holds the entries
/// (j − n0 − l, j) of row j for its lanes l (descending column order reversed: lane l at
/// index len − 1 − l), `backward[s]` the entries (s + n0 + l, s) of row s (lane l at index l).
pub(crate) struct Runs<'a> {
    forward: Vec<&'a mut [Px]>,
    backward: Vec<&'a mut [Px]>,
}

/// Splits the rows of `out` (N × N, row = back index) into every group's runs; the diagonal
/// entries belong to no group.
pub(crate) fn split_rows<'a>(out: &'a mut [Px], size: usize, groups: &[Group]) -> Vec<Runs<'a>> {
    let mut runs: Vec<Runs<'a>> = groups
        .iter()
        .map(|g| Runs {
            forward: Vec::with_capacity(size - g.n0),
            backward: Vec::with_capacity(size - g.n0),
        })
        .collect();
    for (j, row) in out.chunks_exact_mut(size).enumerate() {
        let (mut left, rest) = row.split_at_mut(j);
        let mut right = rest.get_mut(1..).unwrap_or_default();
        for (g, run) in groups.iter().zip(runs.iter_mut()) {
            if left.is_empty() && right.is_empty() {
                break;
            }
            // Groups ascend in n: backward runs left to right from column j + 1, forward runs
            // right to left from column j − 1.
            let take = g.lanes.min(right.len());
            if take > 0 {
                let (seg, rest) = std::mem::take(&mut right).split_at_mut(take);
                run.backward.push(seg);
                right = rest;
            }
            let take = g.lanes.min(left.len());
            if take > 0 {
                let keep = left.len() - take;
                let (rest, seg) = std::mem::take(&mut left).split_at_mut(keep);
                run.forward.push(seg);
                left = rest;
            }
        }
    }
    runs
}

/// Buffers one worker reuses from group to group.
#[derive(Default)]
pub(crate) struct GroupScratch {
    suffix_forward: Vec<PxV>,
    suffix_backward: Vec<PxV>,
    same_forward: Vec<PxV>,
}

/// What every group reads.
pub(crate) struct Shared<'a> {
    /// Indexed by [`Group::level`]; built for the levels of groups that are not narrow.
    pub levels: &'a [Option<BlockLevel>],
    /// d / Δ: the ray length per data value on diagonal n is this over n.
    pub ray_per_value_n1: f64,
    pub size: usize,
    pub progress: &'a Progress,
}

/// Whether a group is computed one diagonal at a time: few lanes, and several cells per bin
/// (each step would cost a full vector per cell for a lane or two).
pub(crate) fn is_narrow(g: &Group) -> bool {
    g.lanes <= LANES / 4 && g.n0 < BASE_NARROW
}

/// Narrow groups only start below this diagonal (beyond it cells per bin are 1 unless the
/// TF or its LUT needs more, and then every group is full width).
const BASE_NARROW: usize = 8;

/// One diagonal computed on its own: `forward[i]` entry (i, i + n), `backward[j]` entry
/// (j + n, j); `None` if it cannot be (then the caller reports cancellation).
pub(crate) type OneDiagonal<'a> = dyn Fn(usize) -> Option<(Vec<Px>, Vec<Px>)> + Sync + 'a;

/// Computes every group's entries into its runs, in parallel; narrow groups ([`is_narrow`])
/// through `one`.
pub(crate) fn run_groups(
    shared: &Shared<'_>,
    groups: &[Group],
    runs: Vec<Runs<'_>>,
    one: &OneDiagonal<'_>,
) {
    groups
        .par_iter()
        .zip(runs)
        .with_max_len(1)
        .for_each(|(g, mut run)| {
            if shared.progress.is_cancelled() {
                return;
            }
            if is_narrow(g) {
                for l in 0..g.lanes {
                    let Some((forward, backward)) = one(g.n0 + l) else {
                        shared.progress.cancel();
                        return;
                    };
                    for (s, px) in backward.into_iter().enumerate() {
                        run.backward[s][l] = px;
                    }
                    for (s, px) in forward.into_iter().enumerate() {
                        let row = &mut run.forward[s + l];
                        let at = row.len() - 1 - l;
                        row[at] = px;
                    }
                }
            } else if let Some(level) = &shared.levels[g.level] {
                SCRATCH.with_borrow_mut(|scratch| group(shared, level, g, &mut run, scratch));
            } else {
                shared.progress.cancel();
                return;
            }
            shared.progress.advance(g.lanes as u64);
        });
}

thread_local! {
    /// Each worker's group buffers, kept from table to table: fresh ones per group would be
    /// cleared every time (3·(N−1) blocks of 256 bytes: 0.8 MB per group at N = 1024).
    static SCRATCH: std::cell::RefCell<GroupScratch> =
        std::cell::RefCell::new(GroupScratch::default());
}

/// a + t·b in every lane.
#[inline(always)]
fn mul_add(a: &V, t: &V, b: &V) -> V {
    let mut out = ZERO;
    for l in 0..LANES {
        out[l] = a[l] + t[l] * b[l];
    }
    out
}

/// a·b in every lane.
#[inline(always)]
fn mul(a: &V, b: &V) -> V {
    let mut out = ZERO;
    for l in 0..LANES {
        out[l] = a[l] * b[l];
    }
    out
}

/// `front` over `back` in every lane.
#[inline(always)]
fn over(front: &PxV, back: &PxV) -> PxV {
    let mut t = ZERO;
    for l in 0..LANES {
        t[l] = 1.0 - front[3][l];
    }
    [
        mul_add(&front[0], &t, &back[0]),
        mul_add(&front[1], &t, &back[1]),
        mul_add(&front[2], &t, &back[2]),
        mul_add(&front[3], &t, &back[3]),
    ]
}

/// `p` with the lanes where `keep` is 0 cleared.
#[inline(always)]
fn masked(p: &PxV, keep: &V) -> PxV {
    [
        mul(&p[0], keep),
        mul(&p[1], keep),
        mul(&p[2], keep),
        mul(&p[3], keep),
    ]
}

/// Writes lanes `first..first + row.len()` of `p` into `row` as table entries. The trip count
/// is a run length known only at run time, so the compiler vectorizes the loop as one
/// interleaving store instead of unrolling it into lane-by-lane moves.
#[inline(always)]
fn put(row: &mut [Px], p: &PxV, first: usize) {
    let lanes = first..first + row.len();
    let (r, g, b, a) = (
        &p[0][lanes.clone()],
        &p[1][lanes.clone()],
        &p[2][lanes.clone()],
        &p[3][lanes],
    );
    for (i, px) in row.iter_mut().enumerate() {
        *px = [r[i], g[i], b[i], a[i]];
    }
}

/// Where the cell data of a block comes from: block t in every lane, or block q + l in
/// lane l (q may be below 0 by up to LANES − 1, as an offset).
#[derive(Clone, Copy)]
enum Read {
    Same(usize),
    Skewed(isize),
}

#[inline(always)]
fn load(values: &[f32], at: usize, read: Read) -> V {
    match read {
        Read::Same(t) => [values[at + LANES + t]; LANES],
        Read::Skewed(q) => {
            let from = (at + LANES).wrapping_add_signed(q);
            let mut v = ZERO;
            v.copy_from_slice(&values[from..from + LANES]);
            v
        }
    }
}

/// Colour channel `ch` of a cell: c̄·α + sign·φ·δc (sign +1 with increasing scalar).
#[inline(always)]
fn channel(level: &BlockLevel, ch: usize, at: usize, read: Read, alpha: &V, phi: &V) -> V {
    let m = load(&level.mean[ch], at, read);
    let dc = load(&level.delta[ch], at, read);
    let mut out = ZERO;
    for l in 0..LANES {
        out[l] = m[l] * alpha[l] + phi[l] * dc[l];
    }
    out
}

/// Every lane's block, composited with increasing (`FORWARD`) or decreasing scalar.
#[inline(always)]
fn block<const FORWARD: bool>(level: &BlockLevel, ray: &V, read: Read) -> PxV {
    let mut acc = CLEAR_V;
    for c in 0..level.cells_per_bin {
        let at = c * level.stride;
        let depth = load(&level.depth, at, read);
        let mut alpha = ZERO;
        let mut phi = ZERO;
        for l in 0..LANES {
            let x = ray[l] * depth[l];
            let e = exp_neg(x);
            alpha[l] = 1.0 - e;
            let p = linear_color_correction_f32(x, e);
            phi[l] = if FORWARD { p } else { -p };
        }
        let cell = [
            channel(level, 0, at, read, &alpha, &phi),
            channel(level, 1, at, read, &alpha, &phi),
            channel(level, 2, at, read, &alpha, &phi),
            alpha,
        ];
        if level.cells_per_bin == 1 {
            return cell;
        }
        // Forward: the new cell lies behind; backward: in front (cells of a backward block
        // are met from the block's far end).
        acc = if FORWARD {
            over(&acc, &cell)
        } else {
            over(&cell, &acc)
        };
    }
    acc
}

/// Every lane's block in both directions from one evaluation of its cells (the backward
/// colour differs only in the sign of the correction φ·δc).
#[inline(always)]
fn block_both(level: &BlockLevel, ray: &V, read: Read) -> (PxV, PxV) {
    let mut forward = CLEAR_V;
    let mut backward = CLEAR_V;
    for c in 0..level.cells_per_bin {
        let at = c * level.stride;
        let depth = load(&level.depth, at, read);
        let mut alpha = ZERO;
        let mut phi = ZERO;
        for l in 0..LANES {
            let x = ray[l] * depth[l];
            let e = exp_neg(x);
            alpha[l] = 1.0 - e;
            phi[l] = linear_color_correction_f32(x, e);
        }
        let mut f = [ZERO, ZERO, ZERO, alpha];
        let mut b = [ZERO, ZERO, ZERO, alpha];
        for ch in 0..3 {
            let m = load(&level.mean[ch], at, read);
            let dc = load(&level.delta[ch], at, read);
            for l in 0..LANES {
                f[ch][l] = m[l] * alpha[l] + phi[l] * dc[l];
                b[ch][l] = m[l] * alpha[l] + (-phi[l]) * dc[l];
            }
        }
        if level.cells_per_bin == 1 {
            return (f, b);
        }
        forward = over(&forward, &f);
        backward = over(&b, &backward);
    }
    (forward, backward)
}

/// The lanes in reverse order.
#[inline(always)]
fn reversed(p: &PxV) -> PxV {
    std::array::from_fn(|ch| std::array::from_fn(|l| p[ch][LANES - 1 - l]))
}

/// 1 where `phase` differs from `at`, 0 where it equals it.
#[inline(always)]
fn unless(phase: &[u32; LANES], at: &[u32; LANES]) -> V {
    std::array::from_fn(|l| if phase[l] == at[l] { 0.0 } else { 1.0 })
}

/// `phase` one block further (mod each lane's window).
#[inline(always)]
fn step_up(phase: &mut [u32; LANES], window: &[u32; LANES]) {
    for l in 0..LANES {
        phase[l] = if phase[l] + 1 == window[l] {
            0
        } else {
            phase[l] + 1
        };
    }
}

/// `phase` one block back (mod each lane's window).
#[inline(always)]
fn step_down(phase: &mut [u32; LANES], window: &[u32; LANES]) {
    for l in 0..LANES {
        phase[l] = if phase[l] == 0 {
            window[l] - 1
        } else {
            phase[l] - 1
        };
    }
}

/// One group's entries.
///
/// Backward lane l is diagonal n0 + l; forward lane l is diagonal n0 + LANES − 1 − l, so that
/// both directions' runs in the table are ascending lanes:
/// - backward entry (s + n0 + l, s), the window of blocks s .. s + n0 + l − 1, comes from the
///   suffix at s (right-to-left scan, every lane at block r) and the prefix at q + l with
///   q = s + n0 − 1 (left-to-right scan, lane l at block q + l);
/// - forward entry (t − d, t + n0) with d = LANES − 1 − l, the window of blocks
///   t − d .. t + n0 − 1, comes from the suffix at t − d (right-to-left scan, lane l at block
///   r − d) and the prefix at q = t + n0 − 1 (every lane at block q).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn group(
    shared: &Shared<'_>,
    level: &BlockLevel,
    g: &Group,
    run: &mut Runs<'_>,
    scratch: &mut GroupScratch,
) {
    let len = shared.size - 1;
    let n0 = g.n0;
    let last = g.lanes - 1;
    // Dead lanes repeat the last diagonal; their results are never written.
    let back_d = |l: usize| l.min(last);
    let fwd_d = |l: usize| (LANES - 1 - l).min(last);
    let ray_of = |d: usize| (shared.ray_per_value_n1 / (n0 + d) as f64) as f32;
    let ray_b: V = std::array::from_fn(|l| ray_of(back_d(l)));
    let ray_f: V = std::array::from_fn(|l| ray_of(fwd_d(l)));
    let win_b: [u32; LANES] = std::array::from_fn(|l| (n0 + back_d(l)) as u32);
    let win_f: [u32; LANES] = std::array::from_fn(|l| (n0 + fwd_d(l)) as u32);
    let zero = [0u32; LANES];
    let GroupScratch {
        suffix_forward,
        suffix_backward,
        same_forward,
    } = scratch;
    suffix_forward.resize(len, CLEAR_V);
    suffix_backward.resize(len, CLEAR_V);
    same_forward.resize(len, CLEAR_V);
    // Suffixes, right to left from r = len − 1 + LANES − 1 (forward lane l reaches block
    // len − 1 at r = len − 1 + d); blocks past the end are transparent. `phase` = (block + 1)
    // mod window: 0 where the block ends a chunk and the suffix restarts.
    let top = len + LANES - 2;
    let mut phase_b: [u32; LANES] = std::array::from_fn(|l| ((top + 1) as u32) % win_b[l]);
    let mut phase_f: [u32; LANES] =
        std::array::from_fn(|l| ((top + 1 - (LANES - 1 - l)) as u32) % win_f[l]);
    let (mut suf_f, mut suf_b) = (CLEAR_V, CLEAR_V);
    for r in (0..=top).rev() {
        let f = block::<true>(
            level,
            &ray_f,
            Read::Skewed(r as isize - (LANES - 1) as isize),
        );
        // Block r in every lane, both directions: backward here, forward (lanes reversed to
        // the forward order) kept for the prefix scan, which reads the same blocks.
        let (ahead, b) = block_both(level, &ray_b, Read::Same(r));
        suf_f = over(&f, &masked(&suf_f, &unless(&phase_f, &zero)));
        suf_b = over(&masked(&suf_b, &unless(&phase_b, &zero)), &b);
        if r < len {
            suffix_forward[r] = suf_f;
            suffix_backward[r] = suf_b;
            same_forward[r] = reversed(&ahead);
        }
        step_down(&mut phase_f, &win_f);
        step_down(&mut phase_b, &win_b);
    }
    // Prefixes, left to right, q = n0 − 1 .. len − 1; `phase` = block mod window, 0 where a
    // chunk starts (the prefix restarts), window − 1 where it ends (the window is the suffix
    // alone).
    let last_b: [u32; LANES] = std::array::from_fn(|l| win_b[l] - 1);
    let last_f: [u32; LANES] = std::array::from_fn(|l| win_f[l] - 1);
    let mut phase_b = last_b;
    let mut phase_f: [u32; LANES] = [(n0 - 1) as u32; LANES];
    let (mut pre_f, mut pre_b) = (CLEAR_V, CLEAR_V);
    for (q, same) in same_forward.iter().enumerate().take(len).skip(n0 - 1) {
        let t = q + 1 - n0;
        let f = *same;
        let b = block::<false>(level, &ray_b, Read::Skewed(q as isize));
        pre_f = over(&masked(&pre_f, &unless(&phase_f, &zero)), &f);
        pre_b = over(&b, &masked(&pre_b, &unless(&phase_b, &zero)));
        let out_f = over(
            &suffix_forward[t],
            &masked(&pre_f, &unless(&phase_f, &last_f)),
        );
        let out_b = over(
            &masked(&pre_b, &unless(&phase_b, &last_b)),
            &suffix_backward[t],
        );
        // Row t holds this step's backward run, row t + n0 its forward run.
        put(run.backward[t], &out_b, 0);
        let row = &mut run.forward[t];
        let first = LANES - row.len();
        put(row, &out_f, first);
        step_up(&mut phase_f, &win_f);
        step_up(&mut phase_b, &win_b);
    }
}

#[cfg(test)]
mod tests {
    use super::super::exact::{ExactInput, exact_table_by};
    use super::super::iso::IsoPaint;
    use super::super::sampled::SampledTf;
    use crate::Progress;
    use crate::tf::Lut1d;

    fn lut(n: usize, seed: u64) -> Lut1d {
        let mut x = seed;
        let mut next = move || {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((x >> 40) as f32) / (1u64 << 24) as f32
        };
        Lut1d {
            range: [0.0, 1.0],
            rgba: (0..n).map(|_| [next(), next(), next(), next()]).collect(),
        }
    }

    /// The batched table equals the per-diagonal one up to f32 rounding, for sizes around the
    /// group width, several cell resolutions (LUT finer than the table, long steps) and
    /// every lane count.
    #[test]
    fn batched_matches_per_diagonal() {
        for (size, lut_len, step) in [
            (2, 2, 1.0),
            (3, 7, 0.5),
            (17, 17, 1.0),
            (33, 130, 3.0),
            (70, 70, 0.2),
            (64, 256, 4.0),
        ] {
            let lut = lut(lut_len, size as u64);
            let tf = SampledTf::new(&lut, 1.0);
            let range = [-0.05, 1.1];
            let width = (range[1] - range[0]) / size as f64;
            let centers = (0..size)
                .map(|i| range[0] + width * (i as f64 + 0.5))
                .collect();
            let iso = IsoPaint::new(&[], centers);
            let input = ExactInput {
                tf: &tf,
                range,
                size,
                step_len_world: step,
                iso: &iso,
            };
            let mut a = vec![[0.0f32; 4]; size * size];
            let mut b = vec![[7.0f32; 4]; size * size];
            exact_table_by(&input, &Progress::new(), &mut a, false).unwrap();
            exact_table_by(&input, &Progress::new(), &mut b, true).unwrap();
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                for c in 0..4 {
                    assert!(
                        (x[c] - y[c]).abs() <= 2e-6,
                        "N {size}: entry ({}, {}) channel {c}: {} vs {}",
                        k % size,
                        k / size,
                        x[c],
                        y[c]
                    );
                }
            }
        }
    }
}
