//! Empty-space skipping's occupancy of the bricks ([`crate::bricks`]): which bricks a
//! classification can colour. A brick is occupied when any table entry a
//! sample inside it may read is non-zero. The tables are read as the renderer reads them —
//! linear (or bilinear) between texel centres at (k + ½)/n, clamped at the ends — so a value
//! range [a, b] reads the texels from floor(f(a)) to ceil(f(b)), f(v) = (v − lo)/(hi − lo)·n − ½;
//! the span is widened by [`WIDEN_TEXELS`] on each side for float rounding and for the
//! renderer's iso-side snapping (which moves a lookup by less than one entry). Each query is
//! O(1) from prefix counts of the non-zero entries, so a classification change costs one pass
//! over the bricks.

use rayon::prelude::*;

use crate::bricks::BrickRanges;
use crate::preint::PreintTable;
use crate::tf::two_d::Axis;
use crate::tf::{Lut1d, Table2d};

/// Texels added on each side of a brick's span.
pub const WIDEN_TEXELS: usize = 2;

/// Which value ranges a classification can colour, as O(1) queries: built once per TF edit
/// (one pass over the table), asked once per brick.
#[derive(Clone, Debug)]
pub struct VisibleValues {
    /// The value range the table spans.
    range: [f64; 2],
    /// Texels along the value axis.
    n: usize,
    query: Query,
}

#[derive(Clone, Debug)]
enum Query {
    /// Any flagged texel in the span.
    Span(PrefixCount),
    /// Any flagged entry in the span × the span.
    Square(SummedArea),
    /// Any flagged entry in the span × the gradient rows up to a bound (all rows without one).
    Rows {
        area: SummedArea,
        gradient_range: [f64; 2],
        rows: usize,
    },
}

impl VisibleValues {
    /// A 1D TF sampled with post- or pre-classification: a value range is visible when the
    /// LUT's opacity is non-zero anywhere in its span (a sample of opacity 0 adds nothing,
    /// whatever its colour).
    pub fn of_lut(lut: &Lut1d) -> Self {
        Self {
            range: lut.range,
            n: lut.rgba.len(),
            query: Query::Span(PrefixCount::new(lut.rgba.iter().map(|t| t[3] != 0.0))),
        }
    }

    /// A 2D TF: visible when the table's opacity is non-zero in the value span, in any layer,
    /// at a gradient magnitude up to the brick's bound
    /// ([`VisibleValues::occupancy_with_gradients`]) when the vertical axis is |∇f|; at any
    /// row otherwise (f″ or another channel's value has no per-brick bound here).
    pub fn of_tf2d(table: &Table2d) -> Self {
        let any_layer = |i: usize, j: usize| {
            (0..table.depth).any(|k| table.get_3d(i, j, k).is_some_and(|t| t[3] != 0.0))
        };
        let query = if table.axis == Axis::GradientMagnitude {
            Query::Rows {
                area: SummedArea::new(table.width, table.height, any_layer),
                gradient_range: table.domain.gradient,
                rows: table.height,
            }
        } else {
            Query::Span(PrefixCount::new(
                (0..table.width).map(|i| (0..table.height).any(|j| any_layer(i, j))),
            ))
        };
        Self {
            range: table.domain.value,
            n: table.width,
            query,
        }
    }

    /// A pre-integrated (or iso-surface) table: visible when any entry (front, back) with both
    /// indices in the span has a non-zero channel. Front and back samples of a segment inside
    /// an empty region both lie in it; a segment that leaves the region is one the renderer
    /// does not skip.
    pub fn of_preint(table: &PreintTable) -> Self {
        let n = table.size;
        Self {
            range: table.params.range,
            n,
            query: Query::Square(SummedArea::new(n, n, |i, j| {
                table.at(i, j).iter().any(|&c| c != 0.0)
            })),
        }
    }

    /// Whether a sample with values in `[a, b]` may be coloured.
    pub fn any_in(&self, range: [f32; 2]) -> bool {
        self.any_in_below(range, f32::INFINITY)
    }

    /// Whether a sample with values in `[a, b]` and gradient magnitude at most `gradient_max`
    /// (the 2D TF's units; ignored by 1D tables) may be coloured.
    pub fn any_in_below(&self, range: [f32; 2], gradient_max: f32) -> bool {
        if range[0] > range[1] {
            return false;
        }
        let Some((a, b)) = texel_span(self.range, self.n, range) else {
            return false;
        };
        match &self.query {
            Query::Span(counts) => counts.any(a, b),
            Query::Square(area) => area.any(a, b, a, b),
            Query::Rows {
                area,
                gradient_range,
                rows,
            } => {
                let top = if gradient_max.is_finite() {
                    texel_span(*gradient_range, *rows, [0.0, gradient_max.max(0.0)])
                        .map_or(rows.saturating_sub(1), |(_, top)| top)
                } else {
                    rows.saturating_sub(1)
                };
                *rows > 0 && area.any(a, b, 0, top)
            }
        }
    }

    /// Which of `bricks` may be coloured (x fastest, as their ranges).
    pub fn occupancy(&self, bricks: &BrickRanges) -> Vec<bool> {
        bricks.ranges.par_iter().map(|&r| self.any_in(r)).collect()
    }

    /// [`VisibleValues::occupancy`] with each brick's largest gradient magnitude
    /// (`gradient_max[i]` for brick i; a 2D TF reads only its rows up to it).
    ///
    /// # Panics
    /// If `gradient_max` does not hold one bound per brick.
    pub fn occupancy_with_gradients(
        &self,
        bricks: &BrickRanges,
        gradient_max: &[f32],
    ) -> Vec<bool> {
        assert_eq!(
            gradient_max.len(),
            bricks.len(),
            "one gradient bound per brick"
        );
        bricks
            .ranges
            .par_iter()
            .zip(gradient_max)
            .map(|(&r, &g)| self.any_in_below(r, g))
            .collect()
    }
}

/// The fraction of bricks that are empty, for reports.
pub fn empty_fraction(occupied: &[bool]) -> f64 {
    if occupied.is_empty() {
        return 0.0;
    }
    occupied.iter().filter(|&&o| !o).count() as f64 / occupied.len() as f64
}

/// The texels `first ..= last` a value in `[a, b]` may read from an `n`-texel table over
/// `range`, widened by [`WIDEN_TEXELS`]; `None` for an empty table or a degenerate range.
pub fn texel_span(range: [f64; 2], n: usize, [a, b]: [f32; 2]) -> Option<(usize, usize)> {
    let [lo, hi] = range;
    if n == 0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let texel = |v: f32| (f64::from(v) - lo) / (hi - lo) * n as f64 - 0.5;
    let last = (n - 1) as f64;
    let widen = WIDEN_TEXELS as f64;
    let first = (texel(a).floor() - widen).clamp(0.0, last) as usize;
    let end = (texel(b).ceil() + widen).clamp(0.0, last) as usize;
    Some((first, end))
}

/// Counts of true flags before each index: any flag in a span in O(1).
#[derive(Clone, Debug)]
struct PrefixCount(Vec<u32>);

impl PrefixCount {
    fn new(flags: impl Iterator<Item = bool>) -> Self {
        let mut counts = vec![0];
        let mut total = 0;
        for flag in flags {
            total += u32::from(flag);
            counts.push(total);
        }
        Self(counts)
    }

    /// Whether any flag of `first ..= last` is set.
    fn any(&self, first: usize, last: usize) -> bool {
        let end = (last + 1).min(self.0.len() - 1);
        first < end && self.0[end] > self.0[first]
    }
}

/// A summed-area table of flags over a `w` × `h` grid: any flag in a rectangle in O(1).
#[derive(Clone, Debug)]
struct SummedArea {
    w: usize,
    sums: Vec<u32>,
}

impl SummedArea {
    fn new(w: usize, h: usize, flag: impl Fn(usize, usize) -> bool) -> Self {
        // sums[(j + 1)(w + 1) + i + 1] = flags in [0, i] × [0, j].
        let stride = w + 1;
        let mut sums = vec![0u32; stride * (h + 1)];
        for j in 0..h {
            let mut row = 0;
            for i in 0..w {
                row += u32::from(flag(i, j));
                sums[(j + 1) * stride + i + 1] = sums[j * stride + i + 1] + row;
            }
        }
        Self { w, sums }
    }

    /// Whether any flag lies in `[i0, i1] × [j0, j1]`.
    fn any(&self, i0: usize, i1: usize, j0: usize, j1: usize) -> bool {
        let s = self.w + 1;
        let at = |i: usize, j: usize| i64::from(self.sums[j * s + i]);
        (at(i1 + 1, j1 + 1) - at(i0, j1 + 1) - at(i1 + 1, j0) + at(i0, j0)) > 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against brute force over every rectangle of a pseudo-random grid.
    #[test]
    fn summed_area_matches_brute_force() {
        let (w, h) = (7, 5);
        let flag = |i: usize, j: usize| (i * 31 + j * 17).is_multiple_of(11);
        let area = SummedArea::new(w, h, flag);
        for i0 in 0..w {
            for i1 in i0..w {
                for j0 in 0..h {
                    for j1 in j0..h {
                        let want = (i0..=i1).any(|i| (j0..=j1).any(|j| flag(i, j)));
                        assert_eq!(area.any(i0, i1, j0, j1), want, "[{i0},{i1}]×[{j0},{j1}]");
                    }
                }
            }
        }
        let flags: Vec<bool> = (0..13).map(|i| i % 5 == 3).collect();
        let counts = PrefixCount::new(flags.iter().copied());
        for a in 0..flags.len() {
            for b in a..flags.len() {
                assert_eq!(
                    counts.any(a, b),
                    flags[a..=b].iter().any(|&f| f),
                    "{a}..={b}"
                );
            }
        }
    }
}
