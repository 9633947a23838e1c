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
//! Both traversal directions of a window go through the same lanes, so they share one
//! evaluation of every cell ([`Pair`]). Two scans per group of diagonals:
//! - right to left, every lane at block r: the suffix composites (chunk end down to r), kept
//!   in a buffer;
//! - left to right, lane l at block q + l: the prefix composites (chunk start up to q + l),
//!   chained at once with the kept suffix at s = q − n₀ + 1 into the windows starting at s.
//!   Lane l's window [s, s + n₀ + l − 1] ends at block q + l, which is why the lanes are
//!   skewed here: the skewed cell data of consecutive blocks load as one contiguous vector.
//!
//! Lane l at s produces entry (s + n₀ + l, s) (backward) and entry (s, s + n₀ + l) (forward):
//! the backward entries of one step are a contiguous run of row s, and the forward entries of
//! row j come from LANES consecutive steps, so each group owns, per row, one run of columns on
//! each side of the diagonal ([`split_rows`]) and groups write the table in parallel without
//! a scatter pass.
//!
//! Every composite is the same sequence of over operations as in the per-diagonal code up to
//! the association of the block folds, so the error analysis carries over unchanged.

#![expect(
    clippy::needless_range_loop,
    reason = "lane loops index several lane arrays by the same lane"
)]
#![expect(
    clippy::inline_always,
    reason = "the lane helpers must inline into the multiversioned kernel to get its target \
              features; as calls they would run at the baseline ISA"
)]

use rayon::prelude::*;

use super::composite::{CLEAR, Px};
use super::fastmath::exp_neg;
use super::fine::FineIntegrals;
use super::medium::linear_color_correction_inv_f32;
use crate::Progress;

/// Diagonals per group: one AVX-512 register of f32 per channel.
pub(crate) const LANES: usize = 16;

/// One f32 per lane.
type V = [f32; LANES];

const ZERO: V = [0.0; LANES];

/// The cells of every block at one resolution, `cells_per_bin` per block, laid out
/// cell-major (cell c of block t at c·stride + t) with [`LANES`] blocks of zero padding at
/// the end, so the c-th cells of consecutive blocks are one contiguous load and skewed reads
/// (lane l at block q + l) may run past the last block (zero depth: transparent cells).
pub(crate) struct BlockLevel {
    /// Cells per bin (per block).
    pub cells_per_bin: usize,
    stride: usize,
    /// ∫σ ds over the cell.
    depth: Vec<f32>,
    /// 1 / depth (0 for an empty cell), so the colour correction needs no division.
    inv_depth: Vec<f32>,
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
        let stride = blocks + LANES;
        let base = fine.center(0);
        let len = cells_per_bin * stride;
        let mut depth = vec![0.0; len];
        let mut inv_depth = vec![0.0; len];
        let mut mean = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
        let mut delta = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
        for t in 0..blocks {
            for c in 0..cells_per_bin {
                let a = base + (t * cells_per_bin + c) * f;
                let b = a + f;
                let (d, e) = fine.between(a, b);
                let at = c * stride + t;
                depth[at] = d as f32;
                let inv = if d > 0.0 { 1.0 / d } else { 0.0 };
                inv_depth[at] = inv as f32;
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
            inv_depth,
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

/// Splits the rows of `out` (N × N, row = back index) into every group's runs, and the
/// diagonal entries, which belong to no group.
pub(crate) fn split_rows<'a>(
    out: &'a mut [Px],
    size: usize,
    groups: &[Group],
) -> (Vec<Runs<'a>>, Vec<&'a mut Px>) {
    let mut runs: Vec<Runs<'a>> = groups
        .iter()
        .map(|g| Runs {
            forward: Vec::with_capacity(size - g.n0),
            backward: Vec::with_capacity(size - g.n0),
        })
        .collect();
    let mut diagonal = Vec::with_capacity(size);
    for (j, row) in out.chunks_exact_mut(size).enumerate() {
        let (mut left, rest) = row.split_at_mut(j);
        let Some((entry, mut right)) = rest.split_first_mut() else {
            continue;
        };
        diagonal.push(entry);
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
    (runs, diagonal)
}

/// Buffers one worker reuses from group to group.
#[derive(Default)]
pub(crate) struct GroupScratch {
    suffix: Vec<Pair>,
    band: Vec<Px>,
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
                // One cell per block (most groups) compiles to straight-line code.
                SCRATCH.with_borrow_mut(|scratch| {
                    if level.cells_per_bin == 1 {
                        group::<true>(shared, level, g, &mut run, scratch);
                    } else {
                        group::<false>(shared, level, g, &mut run, scratch);
                    }
                });
            } else {
                shared.progress.cancel();
                return;
            }
            shared.progress.advance(g.lanes as u64);
        });
}

thread_local! {
    /// Each worker's group buffers, kept from table to table: fresh ones per group would be
    /// cleared every time ((N−1) blocks of 512 bytes: 0.5 MB per group at N = 1024).
    static SCRATCH: std::cell::RefCell<GroupScratch> =
        std::cell::RefCell::new(GroupScratch::default());
}

/// Premultiplied RGBA of both traversal directions, per lane.
///
/// A segment's α does not depend on its direction (it is 1 − Π(1 − α) over its pieces), so
/// the two directions share every cell; each still composites its own α, in its own order,
/// so that its colour and α come from the same sequence of over operations and colour ≤ α
/// holds through rounding as for any front-to-back composite.
#[derive(Clone, Copy)]
struct Pair {
    /// Increasing scalar (front index below back index): colour, then α.
    forward: [V; 4],
    /// Decreasing scalar.
    backward: [V; 4],
}

const CLEAR_PAIR: Pair = Pair {
    forward: [ZERO; 4],
    backward: [ZERO; 4],
};

/// `near` then `far` along increasing scalar: with increasing scalar `near` is in front
/// (forward = near over far), with decreasing scalar `far` is (backward = far over near).
#[inline(always)]
fn chain(near: &Pair, far: &Pair) -> Pair {
    let mut out = CLEAR_PAIR;
    for l in 0..LANES {
        let (t_near, t_far) = (1.0 - near.forward[3][l], 1.0 - far.backward[3][l]);
        for ch in 0..4 {
            out.forward[ch][l] = near.forward[ch][l] + t_near * far.forward[ch][l];
            out.backward[ch][l] = far.backward[ch][l] + t_far * near.backward[ch][l];
        }
    }
    out
}

/// `p` with the lanes where `keep` is 0 cleared.
#[inline(always)]
fn masked(p: &Pair, keep: &V) -> Pair {
    let mut out = *p;
    for l in 0..LANES {
        for ch in 0..4 {
            out.forward[ch][l] *= keep[l];
            out.backward[ch][l] *= keep[l];
        }
    }
    out
}

/// Every lane as a table entry (the 4 × 16 transpose has a fixed size, so it compiles to lane
/// permutes).
#[inline(always)]
fn entries(p: &[V; 4]) -> [Px; LANES] {
    std::array::from_fn(|l| [p[0][l], p[1][l], p[2][l], p[3][l]])
}

/// Where the cell data of a block comes from: block t in every lane, or block q + l in
/// lane l.
#[derive(Clone, Copy)]
enum Read {
    Same(usize),
    Skewed(usize),
}

#[inline(always)]
fn load(values: &[f32], at: usize, read: Read) -> V {
    match read {
        Read::Same(t) => [values[at + t]; LANES],
        Read::Skewed(q) => {
            let from = at + q;
            let mut v = ZERO;
            v.copy_from_slice(&values[from..from + LANES]);
            v
        }
    }
}

/// Every lane's block in both directions from one evaluation of its cells: α = 1 − e^{−x}
/// with x = ray·depth, colour c̄·α ± φ·δc (the backward colour differs only in the sign of
/// the correction), cells chained in order.
#[inline(always)]
fn block<const ONE_CELL: bool>(level: &BlockLevel, ray: &V, inv_ray: &V, read: Read) -> Pair {
    let cells = if ONE_CELL { 1 } else { level.cells_per_bin };
    let mut acc = CLEAR_PAIR;
    for c in 0..cells {
        let at = c * level.stride;
        let depth = load(&level.depth, at, read);
        let inv_depth = load(&level.inv_depth, at, read);
        let mut cell = CLEAR_PAIR;
        let mut phi = ZERO;
        for l in 0..LANES {
            let x = ray[l] * depth[l];
            let e = exp_neg(x);
            cell.forward[3][l] = 1.0 - e;
            cell.backward[3][l] = 1.0 - e;
            phi[l] = linear_color_correction_inv_f32(x, e, inv_ray[l] * inv_depth[l]);
        }
        for ch in 0..3 {
            let m = load(&level.mean[ch], at, read);
            let dc = load(&level.delta[ch], at, read);
            for l in 0..LANES {
                let base = m[l] * cell.forward[3][l];
                cell.forward[ch][l] = base + phi[l] * dc[l];
                cell.backward[ch][l] = base - phi[l] * dc[l];
            }
        }
        if ONE_CELL {
            return cell;
        }
        acc = chain(&acc, &cell);
    }
    acc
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

/// One group's entries. Lane l is diagonal n = n0 + l in both directions; the window of
/// blocks s .. s + n − 1 gives the forward entry (s, s + n) and the backward entry (s + n, s).
/// - Suffixes, right to left, every lane at block r: the composite from r to the end of its
///   chunk (chunks of n blocks from block 0), kept per block.
/// - Prefixes, left to right, lane l at block q + l: the composite from the start of its
///   chunk to q + l. At step q every lane's window starts at s = q − n0 + 1 and ends at
///   q + l, so it is the kept suffix at s chained with this prefix (the suffix alone where
///   q + l ends a chunk).
///
/// The backward entries of one step are a contiguous run of row s; the forward entry of lane
/// l goes to row s + n, through a band buffer copied into the table run by run at the end.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn group<const ONE_CELL: bool>(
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
    let n_of = |l: usize| n0 + l.min(last);
    let ray: V = std::array::from_fn(|l| (shared.ray_per_value_n1 / n_of(l) as f64) as f32);
    let inv_ray: V = std::array::from_fn(|l| (n_of(l) as f64 / shared.ray_per_value_n1) as f32);
    let window: [u32; LANES] = std::array::from_fn(|l| n_of(l) as u32);
    let zero = [0u32; LANES];
    let GroupScratch { suffix, band } = scratch;
    suffix.resize(len, CLEAR_PAIR);
    // Row j − n0 of the band holds row j's forward run, columns j − n0 − LANES + 1 ..= j − n0
    // in slots 0..LANES; copied into the table after the scan.
    band.resize((len + LANES) * LANES, CLEAR);
    // Suffixes: `phase` = (block + 1) mod window, 0 where the block ends a chunk and the
    // suffix restarts.
    // Only windows starting at s ≤ len − n exist, so the scan starts at the end of the chunk
    // holding len − n in any live lane (for n above len/2 that is chunk 0: about half the
    // blocks are skipped).
    let top = (0..g.lanes)
        .map(|l| {
            let n = n_of(l);
            ((len - n) / n + 1) * n
        })
        .max()
        .unwrap_or(len)
        .min(len);
    let mut phase: [u32; LANES] = std::array::from_fn(|l| top as u32 % window[l]);
    let mut acc = CLEAR_PAIR;
    for r in (0..top).rev() {
        let cell = block::<ONE_CELL>(level, &ray, &inv_ray, Read::Same(r));
        acc = chain(&cell, &masked(&acc, &unless(&phase, &zero)));
        suffix[r] = acc;
        step_down(&mut phase, &window);
    }
    // Prefixes, q = n0 − 1 .. len − 1: `phase` = (q + l) mod window, 0 where a chunk starts
    // (the prefix restarts), window − 1 where it ends (the window is the suffix alone).
    let chunk_end: [u32; LANES] = std::array::from_fn(|l| window[l] - 1);
    let mut phase = chunk_end;
    let mut acc = CLEAR_PAIR;
    for q in n0 - 1..len {
        let s = q + 1 - n0;
        let cell = block::<ONE_CELL>(level, &ray, &inv_ray, Read::Skewed(q));
        acc = chain(&masked(&acc, &unless(&phase, &zero)), &cell);
        let out = chain(&suffix[s], &masked(&acc, &unless(&phase, &chunk_end)));
        let backward = entries(&out.backward);
        // Full runs as one fixed-size copy: a run-time length would call memcpy per step.
        let row = &mut *run.backward[s];
        if let Ok(full) = <&mut [Px; LANES]>::try_from(&mut *row) {
            *full = backward;
        } else {
            row.copy_from_slice(&backward[..row.len()]);
        }
        let forward = entries(&out.forward);
        // Lane l's forward entry (s, s + n0 + l) goes to slot LANES − 1 − l of band row s + l
        // (constant offsets from one fixed-size window: no per-lane bounds checks).
        let at = s * LANES;
        if let Ok(win) = <&mut [Px; LANES * LANES]>::try_from(&mut band[at..at + LANES * LANES]) {
            for (l, px) in forward.iter().enumerate() {
                win[l * LANES + LANES - 1 - l] = *px;
            }
        }
        step_up(&mut phase, &window);
    }
    for (k, row) in run.forward.iter_mut().enumerate() {
        let from = k * LANES + LANES - row.len();
        let source = &band[from..from + row.len()];
        if let (Ok(full), Ok(source)) = (
            <&mut [Px; LANES]>::try_from(&mut **row),
            <&[Px; LANES]>::try_from(source),
        ) {
            *full = *source;
        } else {
            row.copy_from_slice(source);
        }
    }
}
