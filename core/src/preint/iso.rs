//! Iso-surfaces painted into the pre-integrated table (§8.3 of the report), at their position
//! along the segment.
//!
//! A segment from s_f to s_b crosses iso-value v when s_f < v ≤ s_b (the front colour is seen)
//! or s_b < v ≤ s_f (the back colour). Each crossed surface is an infinitely thin layer of its
//! colour (premultiplied by its alpha) composited *where it lies*, w = (v − s_f)/(s_b − s_f),
//! between the emission–absorption medium before and after it, in ray order, for any number of
//! crossings:
//!
//! entry = medium(s_f → v₁) ⊕ S₁ ⊕ medium(v₁ → v₂) ⊕ S₂ ⊕ … ⊕ S_m ⊕ medium(v_m → s_b).
//!
//! Along one diagonal the ends vary with the entry but the pieces between two surfaces do not,
//! so per diagonal and surface one scan builds every "from the segment start to v" and "from v
//! to the segment end" composite ([`Sweep`]), the surface-to-surface chains are composited once,
//! and each crossing entry costs two over operations.

use super::composite::{CLEAR, Px, over};
use super::medium::Medium;

/// The enabled iso-surfaces that some segment of the table can cross, ascending (stable), with
/// their premultiplied colours and the block (bin pair) each lies in.
pub(crate) struct IsoPaint {
    values: Vec<f64>,
    front: Vec<Px>,
    back: Vec<Px>,
    /// Block b of surface a: centre(b) < v ≤ centre(b + 1).
    block: Vec<usize>,
    /// Bin centres of the table.
    centers: Vec<f64>,
}

fn premultiplied(rgba: [f64; 4]) -> Px {
    let a = rgba[3];
    [
        (rgba[0] * a) as f32,
        (rgba[1] * a) as f32,
        (rgba[2] * a) as f32,
        a as f32,
    ]
}

impl IsoPaint {
    /// Keeps the enabled surfaces of `iso` that lie in (centre 0, centre N−1].
    pub fn new(iso: &[crate::tf::IsoSurface], centers: Vec<f64>) -> Self {
        let mut surfaces: Vec<_> = iso.iter().filter(|s| s.enabled).collect();
        surfaces.sort_by(|a, b| a.value.total_cmp(&b.value));
        let mut this = Self {
            values: Vec::new(),
            front: Vec::new(),
            back: Vec::new(),
            block: Vec::new(),
            centers,
        };
        let last = this.centers.len().saturating_sub(1);
        for s in surfaces {
            let below = this.centers.partition_point(|&c| c < s.value);
            if below == 0 || below > last {
                continue;
            }
            this.values.push(s.value);
            this.front.push(premultiplied(s.front));
            this.back.push(premultiplied(s.back));
            this.block.push(below - 1);
        }
        this
    }

    /// Whether no segment crosses any surface.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The surfaces' values, ascending.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Premultiplied front colours.
    pub fn front(&self) -> &[Px] {
        &self.front
    }

    /// Premultiplied back colours.
    pub fn back(&self) -> &[Px] {
        &self.back
    }

    /// The surfaces crossed by the segment from bin centre `i` to bin centre `j` (either
    /// direction), as an ascending index range.
    pub fn crossings(&self, i: usize, j: usize) -> std::ops::Range<usize> {
        let (lo, hi) = (i.min(j), i.max(j));
        if self.is_empty() || lo == hi {
            return 0..0;
        }
        self.at_or_below(lo)..self.at_or_below(hi)
    }

    /// Number of surfaces with value ≤ `centre(i)`.
    fn at_or_below(&self, i: usize) -> usize {
        let c = self.centers[i];
        self.values.partition_point(|&v| v <= c)
    }

    /// Repaints the crossing entries of diagonal n: `forward[i]` is entry (i, i+n), `backward[j]`
    /// entry (j+n, j); `blocks_*` are the diagonal's bin composites in each direction.
    pub fn paint(
        &self,
        medium: &Medium<'_>,
        n: usize,
        blocks_forward: &[Px],
        blocks_backward: &[Px],
        forward: &mut [Px],
        backward: &mut [Px],
    ) {
        if self.is_empty() {
            return;
        }
        let size = self.centers.len();
        let m = self.values.len();
        let c = |i: usize| self.centers[i];
        // Ray order ascending for forward segments, descending for backward ones.
        let mut starts_f = Vec::with_capacity(m);
        let mut ends_f = Vec::with_capacity(m);
        let mut starts_b = Vec::with_capacity(m);
        let mut ends_b = Vec::with_capacity(m);
        for a in 0..m {
            let (v, b) = (self.values[a], self.block[a]);
            let lo = (b + 1).saturating_sub(n);
            let hi = (b + n).min(size - 1);
            // Forward: medium from centre i up to v, and from v up to centre j.
            starts_f.push(Sweep::down(lo, b, medium.span(c(b), v, true), |i, acc| {
                over(blocks_forward[i], acc)
            }));
            ends_f.push(Sweep::up(
                b + 1,
                hi,
                medium.span(v, c(b + 1), true),
                |j, acc| over(acc, blocks_forward[j - 1]),
            ));
            // Backward: medium from centre i down to v, and from v down to centre j.
            starts_b.push(Sweep::up(
                b + 1,
                hi,
                medium.span(v, c(b + 1), false),
                |i, acc| over(blocks_backward[i - 1], acc),
            ));
            ends_b.push(Sweep::down(lo, b, medium.span(c(b), v, false), |j, acc| {
                over(acc, blocks_backward[j])
            }));
        }
        // Between consecutive surfaces, in each direction.
        let between_f: Vec<Px> = (1..m)
            .map(|a| medium.span(self.values[a - 1], self.values[a], true))
            .collect();
        let between_b: Vec<Px> = (1..m)
            .map(|a| medium.span(self.values[a - 1], self.values[a], false))
            .collect();
        // chain_f[first][last]: S_first ⊕ medium ⊕ … ⊕ S_last (ascending);
        // chain_b[hi][lo]: S'_hi ⊕ medium ⊕ … ⊕ S'_lo (descending).
        let mut chain_f = vec![CLEAR; m * m];
        let mut chain_b = vec![CLEAR; m * m];
        for first in 0..m {
            let mut acc = self.front[first];
            chain_f[first * m + first] = acc;
            for last in first + 1..m {
                acc = over(over(acc, between_f[last - 1]), self.front[last]);
                chain_f[first * m + last] = acc;
            }
        }
        for hi in 0..m {
            let mut acc = self.back[hi];
            chain_b[hi * m + hi] = acc;
            for lo in (0..hi).rev() {
                acc = over(over(acc, between_b[lo]), self.back[lo]);
                chain_b[hi * m + lo] = acc;
            }
        }
        for (i, entry) in forward.iter_mut().enumerate() {
            let j = i + n;
            let first = self.at_or_below(i);
            let Some(last) = self.at_or_below(j).checked_sub(1) else {
                continue;
            };
            if first > last {
                continue;
            }
            *entry = over(
                over(starts_f[first].at(i), chain_f[first * m + last]),
                ends_f[last].at(j),
            );
        }
        for (j, entry) in backward.iter_mut().enumerate() {
            let i = j + n;
            let lo = self.at_or_below(j);
            let Some(hi) = self.at_or_below(i).checked_sub(1) else {
                continue;
            };
            if lo > hi {
                continue;
            }
            *entry = over(
                over(starts_b[hi].at(i), chain_b[hi * m + lo]),
                ends_b[lo].at(j),
            );
        }
    }
}

/// Composites indexed by bin over a contiguous range, built by one scan from a seed.
struct Sweep {
    first: usize,
    values: Vec<Px>,
}

impl Sweep {
    /// values[k] for k from `last` down to `first`: values[last] = seed,
    /// values[k] = step(k, values[k + 1]).
    fn down(first: usize, last: usize, seed: Px, step: impl Fn(usize, Px) -> Px) -> Self {
        let mut values = vec![CLEAR; last + 1 - first];
        let mut acc = seed;
        values[last - first] = acc;
        for k in (first..last).rev() {
            acc = step(k, acc);
            values[k - first] = acc;
        }
        Self { first, values }
    }

    /// values[k] for k from `first` up to `last`: values[first] = seed,
    /// values[k] = step(k, values[k − 1]).
    fn up(first: usize, last: usize, seed: Px, step: impl Fn(usize, Px) -> Px) -> Self {
        let mut values = Vec::with_capacity(last + 1 - first);
        let mut acc = seed;
        values.push(acc);
        for k in first + 1..=last {
            acc = step(k, acc);
            values.push(acc);
        }
        Self { first, values }
    }

    fn at(&self, k: usize) -> Px {
        self.values[k - self.first]
    }
}
