//! The 1D TF as the pre-integrator sees it: a lookup table read with linear interpolation, and
//! its exact integrals ∫σ ds and ∫σc ds.

use crate::tf::{Lut1d, MAX_OPACITY, extinction};

/// A 1D TF tabulated at texel centres and read between them with linear interpolation, clamped
/// to the end texels — exactly what a GPU's linearly filtered 1D texture gives the
/// post-classified renderer, so pre-integrated and post-classified images classify alike.
pub(crate) struct SampledTf<'a> {
    lut: &'a Lut1d,
    /// Data value of texel 0's centre.
    first_center: f64,
    /// Data values per texel.
    texel_width: f64,
    opacity_unit_distance: f64,
    /// `integral_at_center[k]` = ∫σ ds and ∫σc ds from texel 0's centre to texel k's.
    integral_at_center: Vec<(f64, [f64; 3])>,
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
    /// Wraps `lut`; opacities in it are per `opacity_unit_distance` world units.
    pub fn new(lut: &'a Lut1d, opacity_unit_distance: f64) -> Self {
        let [lo, hi] = lut.range;
        let texel_width = (hi - lo) / lut.len().max(1) as f64;
        let mut this = Self {
            lut,
            first_center: lo + 0.5 * texel_width,
            texel_width,
            opacity_unit_distance,
            integral_at_center: Vec::with_capacity(lut.len()),
        };
        let mut acc = (0.0, [0.0; 3]);
        this.integral_at_center.push(acc);
        for k in 1..lut.len() {
            let (d, e) = this.linear_piece(this.texel(k - 1), this.texel(k), texel_width);
            acc.0 += d;
            for (sum, v) in acc.1.iter_mut().zip(e) {
                *sum += v;
            }
            this.integral_at_center.push(acc);
        }
        this
    }

    /// Texels per data value.
    pub fn texels_per_value(&self) -> f64 {
        1.0 / self.texel_width
    }

    /// The largest σ of any texel (σ is monotonic in a, and a is linear between texels).
    pub fn max_sigma(&self) -> f64 {
        let a = self
            .lut
            .rgba
            .iter()
            .map(|t| f64::from(t[3]))
            .fold(0.0, f64::max);
        extinction(a, self.opacity_unit_distance)
    }

    fn texel(&self, k: usize) -> [f64; 4] {
        self.lut.rgba[k].map(f64::from)
    }

    /// Non-premultiplied RGBA at data value `s`.
    pub fn rgba(&self, s: f64) -> [f64; 4] {
        let n = self.lut.len();
        let Some(last) = n.checked_sub(1) else {
            return [0.0; 4];
        };
        let t = ((s - self.first_center) / self.texel_width).clamp(0.0, last as f64);
        let k = (t.floor() as usize).min(last);
        let f = t - k as f64;
        let a = self.texel(k);
        let b = self.texel((k + 1).min(last));
        std::array::from_fn(|c| a[c] + f * (b[c] - a[c]))
    }

    /// σ and colour at data value `s`.
    pub fn optical(&self, s: f64) -> Optical {
        let [r, g, b, a] = self.rgba(s);
        Optical {
            sigma: extinction(a, self.opacity_unit_distance),
            color: [r, g, b],
        }
    }

    /// ∫σ ds and ∫σc ds from texel 0's centre to `s` (negative below it), exact for the
    /// interpolated TF.
    pub fn integral_to(&self, s: f64) -> (f64, [f64; 3]) {
        let Some(last) = self.lut.len().checked_sub(1) else {
            return (0.0, [0.0; 3]);
        };
        let t = (s - self.first_center) / self.texel_width;
        let k = if t <= 0.0 {
            0
        } else {
            (t.floor() as usize).min(last)
        };
        let center = self.first_center + k as f64 * self.texel_width;
        let (mut d, mut e) = self.integral_at_center[k];
        // From texel k's centre to s the TF is linear (or constant beyond the end texels).
        let (pd, pe) = self.linear_piece(self.texel(k), self.rgba(s), s - center);
        d += pd;
        for c in 0..3 {
            e[c] += pe[c];
        }
        (d, e)
    }

    /// ∫σ ds and ∫σc ds over a piece of signed width `width` on which RGBA goes linearly from
    /// `p0` to `p1`.
    ///
    /// With u = 1 − a linear, σ = −ln u / unit integrates in closed form,
    /// ∫ −ln u = −(F(u₁) − F(u₀))/(u₁ − u₀) per unit width with F(u) = u ln u − u, and so does
    /// σ·c with c linear in u: ∫ −u ln u du = −(u²/2·ln u − u²/4). When u barely changes the
    /// closed form would cancel; there σ is nearly constant and Simpson's rule is exact to
    /// far below the 10⁻³ target.
    fn linear_piece(&self, p0: [f64; 4], p1: [f64; 4], width: f64) -> (f64, [f64; 3]) {
        let floor = 1.0 - MAX_OPACITY;
        let u0 = (1.0 - p0[3]).max(floor);
        let u1 = (1.0 - p1[3]).max(floor);
        let unit = self.opacity_unit_distance;
        let du = u1 - u0;
        if du.abs() <= 0.05 * u0.min(u1) {
            let um = 0.5 * (u0 + u1);
            let (s0, sm, s1) = (-u0.ln() / unit, -um.ln() / unit, -u1.ln() / unit);
            let depth = width / 6.0 * (s0 + 4.0 * sm + s1);
            let emission = std::array::from_fn(|c| {
                let cm = 0.5 * (p0[c] + p1[c]);
                width / 6.0 * (s0 * p0[c] + 4.0 * sm * cm + s1 * p1[c])
            });
            return (depth, emission);
        }
        let f = |u: f64| u * u.ln() - u;
        let g = |u: f64| u * u * (0.5 * u.ln() - 0.25);
        let per_du = width / du / unit;
        let depth = -(f(u1) - f(u0)) * per_du;
        let emission = std::array::from_fn(|c| {
            // c(u) = alpha + beta·u along the piece.
            let beta = (p1[c] - p0[c]) / du;
            let alpha = p0[c] - beta * u0;
            -(alpha * (f(u1) - f(u0)) + beta * (g(u1) - g(u0))) * per_du
        });
        (depth, emission)
    }
}
