//! The 1D TF as the pre-integrator sees it: linear pieces ([`LinearTf`]: the TF itself within
//! its tolerance, or a lookup table read with linear interpolation) and their exact integrals
//! ∫σ ds and ∫σc ds.

use super::linear_tf::LinearTf;
use crate::tf::{MAX_OPACITY, extinction};

/// The finest colour slope [`SampledTf::max_sigma_color_slope`] assumes, as a fraction of the
/// knots' span: a jump of the TF (a piece a few millionths of the range wide) would otherwise
/// make every diagonal refine to its cap. Such a jump is integrated exactly all the same (its
/// knots are in the fine grid); only the compositing inside one cell then sees it as spread
/// over this width, like a LUT of 4096 texels.
const SLOPE_FLOOR_FRACTION: f64 = 1.0 / 4096.0;

/// A piecewise-linear TF, clamped to its end knots, with the prefix integrals at its knots.
pub(crate) struct SampledTf<'a> {
    tf: &'a LinearTf,
    opacity_unit_distance: f64,
    /// `integral_at_knot[k]` = ∫σ ds and ∫σc ds from knot 0 to knot k.
    integral_at_knot: Vec<(f64, [f64; 3])>,
    /// ln(1 − a) of each knot (a capped as in [`extinction`]).
    ln_u: Vec<f64>,
}

/// Extinction σ (per world unit) and non-premultiplied colour at one scalar value.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Optical {
    /// σ, per world unit.
    pub sigma: f64,
    /// Colour, linear RGB.
    pub color: [f64; 3],
}

impl<'a> SampledTf<'a> {
    /// Wraps `tf`; opacities in it are per `opacity_unit_distance` world units.
    pub fn new(tf: &'a LinearTf, opacity_unit_distance: f64) -> Self {
        let mut this = Self {
            tf,
            opacity_unit_distance,
            integral_at_knot: Vec::with_capacity(tf.len()),
            ln_u: tf
                .knot_rgba()
                .iter()
                .map(|t| transmittance(t[3]).ln())
                .collect(),
        };
        let x = tf.positions();
        let mut acc = (0.0, [0.0; 3]);
        this.integral_at_knot.push(acc);
        for k in 1..tf.len() {
            let (d, e) = this.piece(this.knot(k - 1), this.knot(k), x[k] - x[k - 1]);
            acc.0 += d;
            for (sum, v) in acc.1.iter_mut().zip(e) {
                *sum += v;
            }
            this.integral_at_knot.push(acc);
        }
        this
    }

    /// The LUT's texels per data value, when the pieces are a LUT's (cells then align with
    /// its texels).
    pub fn texels_per_value(&self) -> Option<f64> {
        self.tf.texel_width().map(|w| 1.0 / w)
    }

    /// The largest σ of any knot (σ is monotonic in a, and a is linear between knots).
    pub fn max_sigma(&self) -> f64 {
        let a = self.tf.knot_rgba().iter().map(|t| t[3]).fold(0.0, f64::max);
        extinction(a, self.opacity_unit_distance)
    }

    /// The largest σ·|dc/ds| between knots, per world unit per data value: σ at the denser
    /// end of each piece times the largest change of a colour channel across it over its width
    /// (at least [`SLOPE_FLOOR_FRACTION`] of the span; σ and c are monotonic on a piece, so
    /// these bound it).
    pub fn max_sigma_color_slope(&self) -> f64 {
        let x = self.tf.positions();
        let (Some(&first), Some(&last)) = (x.first(), x.last()) else {
            return 0.0;
        };
        let floor = match self.tf.texel_width() {
            Some(w) => w,
            None => ((last - first) * SLOPE_FLOOR_FRACTION).max(f64::MIN_POSITIVE),
        };
        let rgba = self.tf.knot_rgba();
        (1..rgba.len())
            .map(|k| {
                let (a, b) = (rgba[k - 1], rgba[k]);
                let change = (0..3).map(|c| (b[c] - a[c]).abs()).fold(0.0, f64::max);
                let sigma = extinction(a[3].max(b[3]), self.opacity_unit_distance);
                sigma * change / (x[k] - x[k - 1]).max(floor)
            })
            .fold(0.0, f64::max)
    }

    /// Non-premultiplied RGBA at data value `s`.
    #[inline]
    pub fn rgba(&self, s: f64) -> [f64; 4] {
        self.tf.at(s)
    }

    /// σ and colour at data value `s`.
    pub fn optical(&self, s: f64) -> Optical {
        let [r, g, b, a] = self.rgba(s);
        Optical {
            sigma: extinction(a, self.opacity_unit_distance),
            color: [r, g, b],
        }
    }

    /// ∫σ ds and ∫σc ds from knot 0 to `s` (negative below it), exact for the pieces.
    pub fn integral_to(&self, s: f64) -> (f64, [f64; 3]) {
        if self.tf.is_empty() {
            return (0.0, [0.0; 3]);
        }
        let k = self.tf.knot_at_or_before(s);
        let x0 = self.tf.positions()[k];
        let (mut d, mut e) = self.integral_at_knot[k];
        // From knot k to s the TF is linear (or constant beyond the end knots).
        let (pd, pe) = self.linear_piece(self.tf.knot_rgba()[k], self.rgba(s), s - x0);
        d += pd;
        for c in 0..3 {
            e[c] += pe[c];
        }
        (d, e)
    }

    /// ∫σ ds and ∫σc ds over a piece of signed width `width` on which RGBA goes linearly from
    /// `p0` to `p1`.
    fn linear_piece(&self, p0: [f64; 4], p1: [f64; 4], width: f64) -> (f64, [f64; 3]) {
        let (u0, u1) = (transmittance(p0[3]), transmittance(p1[3]));
        self.piece(
            Knot::new(p0, u0, u0.ln()),
            Knot::new(p1, u1, u1.ln()),
            width,
        )
    }

    /// ∫σ ds and ∫σc ds over a piece of signed width `width` between two knots, on which RGBA
    /// is linear.
    ///
    /// With u = 1 − a linear, σ = −ln u / unit integrates in closed form,
    /// ∫ −ln u = −(F(u₁) − F(u₀))/(u₁ − u₀) per unit width with F(u) = u ln u − u, and so does
    /// σ·c with c linear in u: ∫ −u ln u du = −(u²/2·ln u − u²/4). When u barely changes the
    /// closed form would cancel; there σ is nearly constant and Simpson's rule is exact to
    /// far below the 10⁻³ target. Its midpoint logarithm comes from the ends' without a call:
    /// ln((u₀ + u₁)/2) = (ln u₀ + ln u₁)/2 + ln cosh(δ/2), δ = ln u₁ − ln u₀, and
    /// ln cosh x = x²/2 − x⁴/12 + O(x⁶), below 10⁻¹¹ for the |δ| ≤ 0.05 of this branch.
    pub fn piece(&self, k0: Knot, k1: Knot, width: f64) -> (f64, [f64; 3]) {
        piece_integrals(&k0, &k1, width, 1.0 / self.opacity_unit_distance)
    }

    /// Prefix integrals on the grid s_k = lo + k·h, k = 0..=count: ∫σ ds and ∫σc ds from lo
    /// to s_k, and the colour at s_k.
    ///
    /// The knots are the grid points and the TF's knots between them (where it bends), so the
    /// TF is linear between consecutive knots and each piece is exact ([`Self::piece`]). Every knot's logarithm is taken once, and the logarithms and
    /// pieces go through vectorized loops ([`knot_pieces`]); only the prefix sums run in
    /// sequence.
    pub fn grid_integrals(&self, lo: f64, h: f64, count: usize) -> GridIntegrals {
        let knot_x = self.tf.positions();
        let last = knot_x.len().saturating_sub(1);
        // A knot this close to a grid point is that grid point.
        let tolerance = 1e-9 * h;
        let knot_rgba = self.tf.knot_rgba();
        let mut position = Vec::with_capacity(count + 1 + knot_x.len());
        // The TF at each position, found by the walk itself (no search per point).
        let mut rgba = Vec::with_capacity(count + 1 + knot_x.len());
        let mut grid_knot = Vec::with_capacity(count + 1);
        let mut m = 0usize;
        for k in 0..=count {
            let s = lo + k as f64 * h;
            while m <= last && knot_x[m] < s - tolerance {
                if k > 0 {
                    position.push(knot_x[m]);
                    rgba.push(knot_rgba[m]);
                }
                m += 1;
            }
            // Knots before m lie left of s (within the tolerance of it at most): s is on the
            // piece m − 1 … m, or beyond an end knot.
            let value = if knot_x.is_empty() {
                [0.0; 4]
            } else if m == 0 || s <= knot_x[0] {
                knot_rgba[0]
            } else if m > last || s >= knot_x[last] {
                knot_rgba[last]
            } else {
                self.tf.on_piece(m - 1, s)
            };
            if m <= last && knot_x[m] <= s + tolerance {
                m += 1;
            }
            grid_knot.push(position.len());
            position.push(s);
            rgba.push(value);
        }
        let (knots, pieces) = knot_pieces(self, &position, &rgba);
        let mut depth = Vec::with_capacity(count + 1);
        let mut emission = Vec::with_capacity(count + 1);
        let (mut d, mut e) = (0.0, [0.0; 3]);
        let mut next = 0;
        for &g in &grid_knot {
            while next < g {
                d += pieces.depth[next];
                for (sum, column) in e.iter_mut().zip(&pieces.emission) {
                    *sum += column[next];
                }
                next += 1;
            }
            depth.push(d);
            emission.push(e);
        }
        let color = grid_knot
            .iter()
            .map(|&g| std::array::from_fn(|c| knots.rgb[c][g]))
            .collect();
        GridIntegrals {
            depth,
            emission,
            color,
        }
    }

    /// Knot `k`, with its cached logarithm.
    fn knot(&self, k: usize) -> Knot {
        let p = self.tf.knot_rgba()[k];
        Knot::new(p, transmittance(p[3]), self.ln_u[k])
    }
}

/// [`SampledTf::piece`] with 1/unit given, branch-free (both rules are evaluated and one is
/// selected, and du is replaced where Simpson's rule is taken, so no lane divides by zero),
/// so that loops over pieces vectorize.
#[expect(
    clippy::inline_always,
    reason = "must inline into the multiversioned loop of knot_pieces to vectorize there"
)]
#[inline(always)]
fn piece_integrals(k0: &Knot, k1: &Knot, width: f64, inv_unit: f64) -> (f64, [f64; 3]) {
    let (u0, u1, l0, l1) = (k0.u, k1.u, k0.ln_u, k1.ln_u);
    let du = u1 - u0;
    let simpson = du.abs() <= 0.05 * u0.min(u1);
    let delta = l1 - l0;
    let x2 = 0.25 * delta * delta;
    let ln_um = 0.5 * (l0 + l1) + x2 * (0.5 - x2 / 12.0);
    let w6 = width / 6.0 * inv_unit;
    let inv_du = 1.0 / if simpson { 1.0 } else { du };
    let per_du = width * inv_du * inv_unit;
    let df = (u1 * l1 - u1) - (u0 * l0 - u0);
    let dg = u1 * u1 * (0.5 * l1 - 0.25) - u0 * u0 * (0.5 * l0 - 0.25);
    let depth = if simpson {
        -w6 * (l0 + 4.0 * ln_um + l1)
    } else {
        -df * per_du
    };
    let emission = std::array::from_fn(|c| {
        let (c0, c1) = (k0.rgb[c], k1.rgb[c]);
        // c(u) = alpha + beta·u along the piece.
        let beta = (c1 - c0) * inv_du;
        let alpha = c0 - beta * u0;
        let closed = -(alpha * df + beta * dg) * per_du;
        let simple = -w6 * (l0 * c0 + 2.0 * ln_um * (c0 + c1) + l1 * c1);
        if simpson { simple } else { closed }
    });
    (depth, emission)
}

/// 1 − a, floored where the TF's opacity is capped ([`MAX_OPACITY`]).
#[inline]
fn transmittance(a: f64) -> f64 {
    (1.0 - a).max(1.0 - MAX_OPACITY)
}

/// The TF at one end of a linear piece: colour, u = 1 − a and ln u.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Knot {
    rgb: [f64; 3],
    u: f64,
    ln_u: f64,
}

impl Knot {
    fn new(p: [f64; 4], u: f64, ln_u: f64) -> Self {
        Self {
            rgb: [p[0], p[1], p[2]],
            u,
            ln_u,
        }
    }
}

/// The knots of [`SampledTf::grid_integrals`], as columns.
struct Knots {
    u: Vec<f64>,
    rgb: [Vec<f64>; 3],
}

/// ∫σ ds and ∫σc ds over each piece between consecutive knots, as columns.
struct Pieces {
    depth: Vec<f64>,
    emission: [Vec<f64>; 3],
}

/// [`SampledTf::piece`] for every pair of consecutive knots ([`piece_integrals`], branch-free,
/// so the loop vectorizes). Compiled for AVX-512 and AVX2 as well, picked at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
fn knot_pieces(tf: &SampledTf<'_>, position: &[f64], rgba: &[[f64; 4]]) -> (Knots, Pieces) {
    let unit = tf.opacity_unit_distance;
    let mut knots = Knots {
        u: vec![0.0; position.len()],
        rgb: std::array::from_fn(|_| vec![0.0; position.len()]),
    };
    for (k, &p) in rgba.iter().enumerate() {
        knots.u[k] = transmittance(p[3]);
        for (column, v) in knots.rgb.iter_mut().zip(p) {
            column[k] = v;
        }
    }
    let knots = knots;
    let ln_u: Vec<f64> = knots.u.iter().map(|&u| super::fastmath::ln(u)).collect();
    let n = position.len().saturating_sub(1);
    let mut depth = vec![0.0; n];
    let mut emission = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let inv_unit = 1.0 / unit;
    {
        let u = &knots.u[..=n];
        let ln_u = &ln_u[..=n];
        let [r, g, b] = &knots.rgb;
        let (r, g, b) = (&r[..=n], &g[..=n], &b[..=n]);
        let position = &position[..=n];
        let [e0, e1, e2] = &mut emission;
        let (e0, e1, e2) = (&mut e0[..n], &mut e1[..n], &mut e2[..n]);
        let depth = &mut depth[..n];
        for i in 0..n {
            let k0 = Knot {
                rgb: [r[i], g[i], b[i]],
                u: u[i],
                ln_u: ln_u[i],
            };
            let k1 = Knot {
                rgb: [r[i + 1], g[i + 1], b[i + 1]],
                u: u[i + 1],
                ln_u: ln_u[i + 1],
            };
            let (d, e) = piece_integrals(&k0, &k1, position[i + 1] - position[i], inv_unit);
            depth[i] = d;
            (e0[i], e1[i], e2[i]) = (e[0], e[1], e[2]);
        }
    }
    (knots, Pieces { depth, emission })
}

/// What [`SampledTf::grid_integrals`] returns.
pub(crate) struct GridIntegrals {
    /// ∫σ ds from the grid's start to each point.
    pub depth: Vec<f64>,
    /// ∫σc ds per channel from the grid's start to each point.
    pub emission: Vec<[f64; 3]>,
    /// The TF's colour at each point.
    pub color: Vec<[f64; 3]>,
}
