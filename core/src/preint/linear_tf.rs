//! The 1D TF as linear pieces: what the pre-integrator integrates in closed form.
//!
//! [`LinearTf::from_tf1d`] follows the TF itself: knots at every colour and opacity node, every
//! Gaussian's centre and support ends and the table's bin centres, then each piece halved until the straight line
//! between its ends is within [`TOLERANCE`] of the TF at its quarter, half and three-quarter
//! points (midpoint/sharpness curves, Lab/Diverging/HSV colour and Gaussians bend between
//! nodes). Opacity is held to [`TOLERANCE`]·(1 − a), since optical depth goes as −ln(1 − a).
//! A table's diagonal, homogeneous segments at bin centres, then reads the TF exactly, and a
//! TF with few nodes gets few pieces. [`LinearTf::from_lut`] takes a lookup table as it is read
//! on the GPU (linear between texel centres).

use rayon::prelude::*;

use crate::tf::one_d::Tf1dSampler;
use crate::tf::{Lut1d, Tf1d};

/// The largest difference between a piece and the TF it follows (colour channels; opacity
/// relative to 1 − a).
pub const TOLERANCE: f64 = 1e-4;

/// Halvings of one interval between breakpoints before a piece is accepted as it is (a jump of
/// the TF, which no line follows, ends at a piece 2⁻²⁴ of the interval wide).
const MAX_DEPTH: u32 = 24;

/// The most knots a TF may get; beyond, pieces are accepted as they are.
const MAX_KNOTS: usize = 1 << 20;

/// Breaks per parallel run of [`LinearTf::from_tf1d`] …
const BREAKS_PER_RUN: usize = 128;
/// … when at least this many intervals need probing.
const CURVED_FOR_PARALLEL: usize = 64;

/// A piecewise-linear, non-premultiplied RGBA function of the data value, clamped to its end
/// knots outside them.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearTf {
    /// Knot positions, increasing.
    x: Vec<f64>,
    /// RGBA at each knot.
    rgba: Vec<[f64; 4]>,
    /// `Some(width)` when the knots are a LUT's texel centres, `width` apart.
    texel_width: Option<f64>,
}

impl LinearTf {
    /// `lut` as the post-classified renderer reads it: linear between texel centres, clamped
    /// to the end texels.
    pub fn from_lut(lut: &Lut1d) -> Self {
        let [lo, hi] = lut.range;
        let n = lut.len();
        let width = (hi - lo) / n.max(1) as f64;
        Self {
            x: (0..n).map(|k| lo + (k as f64 + 0.5) * width).collect(),
            rgba: lut.rgba.iter().map(|t| t.map(f64::from)).collect(),
            texel_width: Some(width),
        }
    }

    /// `tf` over `range` as linear pieces within [`TOLERANCE`], with a knot at each of the
    /// `size` bin centres of a table over `range` (so its diagonal is exact).
    pub fn from_tf1d(tf: &Tf1d, range: [f64; 2], size: usize) -> Self {
        let [lo, hi] = range;
        let bin = (hi - lo) / size.max(1) as f64;
        let inside = |x: f64| x > lo && x < hi;
        let mut breaks: Vec<f64> = (0..size).map(|i| lo + (i as f64 + 0.5) * bin).collect();
        breaks.extend([lo, hi]);
        breaks.extend(tf.colors.iter().map(|c| c.x).filter(|&x| inside(x)));
        breaks.extend(tf.opacity.iter().map(|o| o.x).filter(|&x| inside(x)));
        breaks.extend(
            tf.gaussians
                .iter()
                .flat_map(|g| {
                    let [a, b] = g.support();
                    [a, g.position, b]
                })
                .filter(|&x| inside(x)),
        );
        breaks.retain(|x| x.is_finite());
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();

        // Where two nodes share a position the TF jumps, and a piece ending there must be
        // probed (and halved) like a curved one.
        let jumps = tf.colors.windows(2).any(|w| w[1].x <= w[0].x)
            || tf.opacity.windows(2).any(|w| w[1].x <= w[0].x);
        // Which intervals are exactly linear (no probing), then runs of breaks in parallel
        // when enough are curved (a TF in Lab with shaped opacity needs thousands of probes);
        // neighbouring runs share their end break.
        let linear: Vec<bool> = breaks
            .windows(2)
            .map(|w| !jumps && is_linear_between(tf, w[0], w[1]))
            .collect();
        let curved = linear.iter().filter(|&&l| !l).count();
        let runs = if curved < CURVED_FOR_PARALLEL {
            1
        } else {
            breaks.len().div_ceil(BREAKS_PER_RUN)
        };
        let run_len = breaks.len().div_ceil(runs);
        let pieces: Vec<Self> = (0..runs)
            .into_par_iter()
            .map(|r| {
                let start = r * run_len;
                let end = (start + run_len + 1).min(breaks.len());
                let start = start.min(end);
                Self::pieces_through(
                    tf,
                    &breaks[start..end],
                    &linear[start..end.saturating_sub(1).max(start)],
                    MAX_KNOTS / runs,
                )
            })
            .collect();
        let mut this = Self {
            x: Vec::with_capacity(pieces.iter().map(Self::len).sum()),
            rgba: Vec::with_capacity(pieces.iter().map(Self::len).sum()),
            texel_width: None,
        };
        for (r, run) in pieces.into_iter().enumerate() {
            let skip = usize::from(r > 0 && !this.x.is_empty());
            this.x
                .extend_from_slice(run.x.get(skip..).unwrap_or_default());
            this.rgba
                .extend_from_slice(run.rgba.get(skip..).unwrap_or_default());
        }
        this
    }

    /// The knots through consecutive `breaks` (the first included), at most about
    /// `max_knots`; `linear[k]` says the TF is exactly linear from break k to k + 1.
    fn pieces_through(tf: &Tf1d, breaks: &[f64], linear: &[bool], max_knots: usize) -> Self {
        let mut this = Self {
            x: Vec::with_capacity(2 * breaks.len()),
            rgba: Vec::with_capacity(2 * breaks.len()),
            texel_width: None,
        };
        let Some(&first) = breaks.first() else {
            return this;
        };
        let mut sampler = tf.sampler();
        let mut previous = (first, sampler.rgba_at(first));
        this.push(previous.0, previous.1);
        for (&b, &straight) in breaks[1..].iter().zip(linear) {
            let next = (b, sampler.rgba_at(b));
            if straight {
                this.push(next.0, next.1);
            } else {
                let x = 0.5 * (previous.0 + b);
                let mid = (x, sampler.rgba_at(x));
                this.refine(&mut sampler, [previous, mid, next], 0, max_knots);
            }
            previous = next;
        }
        this
    }

    fn push(&mut self, x: f64, rgba: [f64; 4]) {
        self.x.push(x);
        self.rgba.push(rgba);
    }

    /// Adds the knots of the piece from `a` to `b` after `a` (which is already in), halving it
    /// while the line strays from the TF; `mid` is the TF at the piece's middle, which each
    /// half inherits from its parent's quarter points, so a halving costs two evaluations.
    /// `tf` is evaluated through one sampler: every probe of a piece lies in one colour and
    /// one opacity interval, whose prepared ends (Lab, Msh, HSV conversions) it reuses.
    fn refine(
        &mut self,
        tf: &mut Tf1dSampler<'_>,
        [a, mid, b]: [(f64, [f64; 4]); 3],
        depth: u32,
        max_knots: usize,
    ) {
        let mut at = |t: f64| {
            let x = a.0 + t * (b.0 - a.0);
            (x, tf.rgba_at(x))
        };
        let (q1, q3) = (at(0.25), at(0.75));
        let straight = [q1, mid, q3].iter().all(|&(x, v)| {
            let t = (x - a.0) / (b.0 - a.0);
            let line: [f64; 4] = std::array::from_fn(|c| a.1[c] + t * (b.1[c] - a.1[c]));
            (0..3).all(|c| (v[c] - line[c]).abs() <= TOLERANCE)
                && (v[3] - line[3]).abs() <= TOLERANCE * (1.0 - v[3]).max(1e-3)
        });
        let splittable =
            depth < MAX_DEPTH && mid.0 > a.0 && mid.0 < b.0 && self.x.len() < max_knots;
        if straight || !splittable {
            self.push(b.0, b.1);
            return;
        }
        self.refine(tf, [a, q1, mid], depth + 1, max_knots);
        self.refine(tf, [mid, q3, b], depth + 1, max_knots);
    }

    /// The number of knots.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no knots.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Knot positions, increasing.
    pub fn positions(&self) -> &[f64] {
        &self.x
    }

    /// RGBA at each knot.
    pub fn knot_rgba(&self) -> &[[f64; 4]] {
        &self.rgba
    }

    /// The LUT texel width when the knots are a LUT's texel centres.
    pub fn texel_width(&self) -> Option<f64> {
        self.texel_width
    }

    /// The index of the last knot at or left of `s` (0 left of the first).
    pub fn knot_at_or_before(&self, s: f64) -> usize {
        let last = self.x.len().saturating_sub(1);
        match self.texel_width {
            Some(w) => {
                let t = (s - self.x.first().copied().unwrap_or(0.0)) / w;
                if t <= 0.0 {
                    0
                } else {
                    (t.floor() as usize).min(last)
                }
            }
            None => self.x.partition_point(|&x| x <= s).saturating_sub(1),
        }
    }

    /// Non-premultiplied RGBA at data value `s` (the end knots' values outside them; zero
    /// without knots).
    pub fn at(&self, s: f64) -> [f64; 4] {
        let Some(last) = self.x.len().checked_sub(1) else {
            return [0.0; 4];
        };
        if s <= self.x[0] || s.is_nan() {
            return self.rgba[0];
        }
        if s >= self.x[last] {
            return self.rgba[last];
        }
        self.on_piece(self.knot_at_or_before(s).min(last - 1), s)
    }

    /// RGBA at `s` on the piece from knot `k` to knot `k + 1` (clamped to it): [`Self::at`]
    /// without the search, for callers walking the knots in order. `k + 1` must be a knot.
    pub fn on_piece(&self, k: usize, s: f64) -> [f64; 4] {
        let (x0, x1) = (self.x[k], self.x[k + 1]);
        let f = if x1 > x0 {
            ((s - x0) / (x1 - x0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (self.rgba[k], self.rgba[k + 1]);
        std::array::from_fn(|c| a[c] + f * (b[c] - a[c]))
    }
}

/// Whether `tf` is exactly linear on [a, b], an interval between consecutive breakpoints (so
/// inside one colour and one opacity segment, on a TF without coincident nodes): RGB colour,
/// an opacity segment without midpoint shift or sharpness (or outside the nodes, where it is
/// constant), and no Gaussian reaching in or touching an end (a Gaussian may jump at its
/// support's ends). Such an interval needs no probing.
fn is_linear_between(tf: &Tf1d, a: f64, b: f64) -> bool {
    use crate::tf::ColorSpace;
    if tf.color_space != ColorSpace::Rgb && tf.colors.len() > 1 {
        return false;
    }
    if tf
        .gaussians
        .iter()
        .any(|g| g.support()[0] <= b && g.support()[1] >= a)
    {
        return false;
    }
    let nodes = &tf.opacity;
    let k = nodes.partition_point(|n| n.x <= a);
    if k == 0 || k == nodes.len() {
        // Before the first node or after the last: constant.
        return true;
    }
    let start = &nodes[k - 1];
    start.sharpness < 0.01 && (start.midpoint - 0.5).abs() < 1e-12 && nodes[k].x >= b
}
