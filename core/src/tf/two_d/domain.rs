//! The rectangle of the (value, gradient magnitude) plane that a 2D TF table spans, and the
//! normalized plane in which every isotropic notion of the 2D TF is measured.

use serde::{Deserialize, Serialize};

/// The part of the (value, gradient magnitude) plane a 2D table covers: value in data units,
/// gradient magnitude in data units per world unit (normally `[0, max |∇|]`).
///
/// The domain also defines the *normalized plane* `u = (v − v_lo)/(v_hi − v_lo)`,
/// `w = (g − g_lo)/(g_hi − g_lo)`, the square the editor draws: ellipse rotation, polygon
/// soft-edge distances and handle tolerances are measured there (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain2d {
    /// [lo, hi] data values.
    pub value: [f64; 2],
    /// [lo, hi] gradient magnitudes, data units per world unit.
    pub gradient: [f64; 2],
}

/// The extent of a range used as a divisor: `hi − lo`, or 1 where that is not a positive
/// finite number, so that a degenerate domain still maps points somewhere finite instead of
/// spreading NaN through every table entry.
fn safe_extent(range: [f64; 2]) -> f64 {
    let extent = range[1] - range[0];
    if extent > 0.0 && extent.is_finite() {
        extent
    } else {
        1.0
    }
}

impl Domain2d {
    /// A domain from its value and gradient-magnitude ranges.
    pub fn new(value: [f64; 2], gradient: [f64; 2]) -> Self {
        Self { value, gradient }
    }

    /// The extents `(v_hi − v_lo, g_hi − g_lo)` used to normalize; a degenerate (empty,
    /// inverted or non-finite) range counts as extent 1.
    pub fn extent(&self) -> [f64; 2] {
        [safe_extent(self.value), safe_extent(self.gradient)]
    }

    /// Data coordinates (value, gradient magnitude) → normalized plane (u, w); the domain's
    /// rectangle maps to the unit square.
    pub fn to_normalized(&self, p: [f64; 2]) -> [f64; 2] {
        let [ev, eg] = self.extent();
        [(p[0] - self.value[0]) / ev, (p[1] - self.gradient[0]) / eg]
    }

    /// Normalized plane (u, w) → data coordinates; the inverse of [`Self::to_normalized`].
    pub fn from_normalized(&self, q: [f64; 2]) -> [f64; 2] {
        let [ev, eg] = self.extent();
        [self.value[0] + q[0] * ev, self.gradient[0] + q[1] * eg]
    }

    /// A length-pair in data units → the same lengths in normalized units.
    pub fn lengths_to_normalized(&self, lengths: [f64; 2]) -> [f64; 2] {
        let [ev, eg] = self.extent();
        [lengths[0] / ev, lengths[1] / eg]
    }

    /// A length-pair in normalized units → the same lengths in data units.
    pub fn lengths_from_normalized(&self, lengths: [f64; 2]) -> [f64; 2] {
        let [ev, eg] = self.extent();
        [lengths[0] * ev, lengths[1] * eg]
    }

    /// The data coordinates of texel (i, j)'s centre in a `width` × `height` table over this
    /// domain: `v = v_lo + (v_hi − v_lo)(i + 0.5)/W`, `g = g_lo + (g_hi − g_lo)(j + 0.5)/H`, with
    /// row j = 0 at the lowest gradient. [`super::Tf2d::rasterize`] samples exactly here.
    pub fn texel_center(&self, i: usize, j: usize, width: usize, height: usize) -> [f64; 2] {
        [
            texel_coordinate(self.value, i, width),
            texel_coordinate(self.gradient, j, height),
        ]
    }

    /// The normalized distance between two points given in data coordinates.
    pub fn normalized_distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let [ev, eg] = self.extent();
        ((a[0] - b[0]) / ev).hypot((a[1] - b[1]) / eg)
    }
}

/// Texel centre `k` of `n` over `range`; written once so that the table and any brute-force
/// check compute bit-identical sample positions.
pub(super) fn texel_coordinate(range: [f64; 2], k: usize, n: usize) -> f64 {
    range[0] + (range[1] - range[0]) * (k as f64 + 0.5) / n as f64
}
