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

use crate::tf::{Lut1d, Tf1d};

/// The largest difference between a piece and the TF it follows (colour channels; opacity
/// relative to 1 − a).
pub const TOLERANCE: f64 = 1e-4;

/// Halvings of one interval between breakpoints before a piece is accepted as it is (a jump of
/// the TF, which no line follows, ends at a piece 2⁻²⁴ of the interval wide).
const MAX_DEPTH: u32 = 24;

/// The most knots a TF may get; beyond, pieces are accepted as they are.
const MAX_KNOTS: usize = 1 << 20;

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

        let mut this = Self {
            x: Vec::with_capacity(2 * breaks.len()),
            rgba: Vec::with_capacity(2 * breaks.len()),
            texel_width: None,
        };
        let Some(&first) = breaks.first() else {
            return this;
        };
        let mut previous = (first, tf.rgba_at(first));
        this.push(previous.0, previous.1);
        for &b in &breaks[1..] {
            let next = (b, tf.rgba_at(b));
            this.refine(tf, previous, next, 0);
            previous = next;
        }
        this
    }

    fn push(&mut self, x: f64, rgba: [f64; 4]) {
        self.x.push(x);
        self.rgba.push(rgba);
    }

    /// Adds the knots of the piece from `a` to `b` after `a` (which is already in), halving it
    /// while the line strays from the TF.
    fn refine(&mut self, tf: &Tf1d, a: (f64, [f64; 4]), b: (f64, [f64; 4]), depth: u32) {
        let mid = 0.5 * (a.0 + b.0);
        let probes = [0.25, 0.5, 0.75].map(|t| {
            let x = a.0 + t * (b.0 - a.0);
            (x, t, tf.rgba_at(x))
        });
        let straight = probes.iter().all(|&(_, t, v)| {
            let line: [f64; 4] = std::array::from_fn(|c| a.1[c] + t * (b.1[c] - a.1[c]));
            (0..3).all(|c| (v[c] - line[c]).abs() <= TOLERANCE)
                && (v[3] - line[3]).abs() <= TOLERANCE * (1.0 - v[3]).max(1e-3)
        });
        let splittable = depth < MAX_DEPTH && mid > a.0 && mid < b.0 && self.x.len() < MAX_KNOTS;
        if straight || !splittable {
            self.push(b.0, b.1);
            return;
        }
        let m = (mid, probes[1].2);
        self.refine(tf, a, m, depth + 1);
        self.refine(tf, m, b, depth + 1);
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
        let k = self.knot_at_or_before(s).min(last - 1);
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
