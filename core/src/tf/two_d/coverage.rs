//! Coverage of one widget at a point: the normalized shape distance d of each shape, the soft
//! edge that turns d into a weight, bounding boxes, and the combination of overlapping widgets.

use super::axes::Window;
use super::domain::Domain2d;
use super::polygon::{inradius, signed_distance};
use super::widget::{Tf2d, Widget2d, WidgetShape};

/// How far from d = 1 rounding may put a point that lies on a hard boundary: distances
/// within 10⁻¹² of 1 count as exactly 1 (on the boundary), so that a corner or an edge point
/// computed in floating point is neither lost to a hard edge nor left with a 10⁻¹⁶ weight on a
/// soft one.
pub const BOUNDARY_TOLERANCE: f64 = 1e-12;

/// The weight of the soft edge at normalized shape distance `d` (0 at the centre or axis, 1
/// on the boundary) for `softness` s ∈ [0, 1]: 1 where d ≤ 1 − s, then falling linearly to 0
/// at d = 1, i.e. clamp((1 − d)/s, 0, 1). s = 0 is a hard edge: 1 inside and on the boundary,
/// 0 outside. `d` within [`BOUNDARY_TOLERANCE`] of 1 counts as on the boundary; NaN weighs 0.
pub fn edge_weight(d: f64, softness: f64) -> f64 {
    if d.is_nan() {
        return 0.0;
    }
    let d = if (d - 1.0).abs() <= BOUNDARY_TOLERANCE {
        1.0
    } else {
        d
    };
    let s = if softness.is_nan() {
        0.0
    } else {
        softness.clamp(0.0, 1.0)
    };
    if d <= 1.0 - s {
        1.0
    } else if s == 0.0 {
        // Beyond the hard boundary; (1 − d)/0 would be −∞, clamped to the same 0.
        0.0
    } else {
        ((1.0 - d) / s).clamp(0.0, 1.0)
    }
}

/// `num / den` for a non-negative `num` over a size `den` that may be 0: a zero-size shape
/// contains only the points exactly on it (distance 0), everything else is infinitely far.
fn ratio(num: f64, den: f64) -> f64 {
    if den > 0.0 {
        num / den
    } else if num == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// The map from data coordinates to the normalized plane, as multiplications: the per-texel
/// loops use it instead of [`Domain2d::to_normalized`]'s divisions.
#[derive(Clone, Copy)]
struct Normalizer {
    origin: [f64; 2],
    inv_extent: [f64; 2],
}

impl Normalizer {
    fn new(domain: &Domain2d) -> Self {
        let [ev, eg] = domain.extent();
        Self {
            origin: [domain.value[0], domain.gradient[0]],
            inv_extent: [1.0 / ev, 1.0 / eg],
        }
    }

    #[inline]
    fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.origin[0]) * self.inv_extent[0],
            (p[1] - self.origin[1]) * self.inv_extent[1],
        ]
    }
}

/// One prepared shape's normalized distance.
trait Distance {
    /// The normalized shape distance d at `p` (data coordinates).
    fn distance(&self, p: [f64; 2]) -> f64;
}

/// See [`WidgetShape::Triangle`].
pub(super) struct TriangleShape {
    value: f64,
    half_width: f64,
    gradient_top: f64,
    band_center: f64,
    band_half: f64,
}

impl Distance for TriangleShape {
    #[inline]
    fn distance(&self, p: [f64; 2]) -> f64 {
        // The apex sits at |∇| = 0, so the width grows in proportion to g; a triangle whose top
        // is at 0 is only its top edge, of full width.
        let fraction = if self.gradient_top > 0.0 {
            p[1].max(0.0) / self.gradient_top
        } else {
            1.0
        };
        let across = ratio((p[0] - self.value).abs(), self.half_width * fraction);
        let along = ratio((p[1] - self.band_center).abs(), self.band_half);
        across.max(along)
    }
}

/// See [`WidgetShape::Box`].
pub(super) struct BoxShape {
    center: [f64; 2],
    half: [f64; 2],
}

impl Distance for BoxShape {
    #[inline]
    fn distance(&self, p: [f64; 2]) -> f64 {
        let dv = ratio((p[0] - self.center[0]).abs(), self.half[0]);
        let dg = ratio((p[1] - self.center[1]).abs(), self.half[1]);
        dv.max(dg)
    }
}

/// An ellipse with its centre and radii in the normalized plane.
pub(super) struct EllipseShape {
    normalizer: Normalizer,
    center: [f64; 2],
    radii: [f64; 2],
    cos: f64,
    sin: f64,
}

impl Distance for EllipseShape {
    #[inline]
    fn distance(&self, p: [f64; 2]) -> f64 {
        let q = self.normalizer.apply(p);
        let (dx, dy) = (q[0] - self.center[0], q[1] - self.center[1]);
        // Rotate the offset by −rotation into the ellipse's own frame.
        let x = ratio((self.cos * dx + self.sin * dy).abs(), self.radii[0]);
        let y = ratio((-self.sin * dx + self.cos * dy).abs(), self.radii[1]);
        // No overflow guard (hypot) needed: normalized offsets are small, and ∞ stays ∞.
        (x * x + y * y).sqrt()
    }
}

/// A polygon with its vertices in the normalized plane and its inscribed radius there.
pub(super) struct PolygonShape {
    normalizer: Normalizer,
    points: Vec<[f64; 2]>,
    inradius: f64,
}

impl Distance for PolygonShape {
    #[inline]
    fn distance(&self, p: [f64; 2]) -> f64 {
        let signed = signed_distance(&self.points, self.normalizer.apply(p));
        if self.inradius > 0.0 {
            1.0 - signed / self.inradius
        } else if signed >= 0.0 {
            1.0
        } else {
            f64::INFINITY
        }
    }
}

/// A widget's shape with everything that does not depend on the sample point computed once:
/// the per-texel loop of the rasterizer and single queries share this code, so both give
/// bit-identical results.
pub(super) enum Prepared {
    /// See [`WidgetShape::Triangle`].
    Triangle(TriangleShape),
    /// See [`WidgetShape::Box`].
    Box(BoxShape),
    /// See [`WidgetShape::Ellipse`].
    Ellipse(EllipseShape),
    /// See [`WidgetShape::Polygon`].
    Polygon(PolygonShape),
}

/// Calls `f(i, d)` for each sample (`values[i]`, `g`) of one table row.
#[inline]
fn each_in_row<S: Distance>(shape: &S, g: f64, values: &[f64], f: &mut impl FnMut(usize, f64)) {
    for (i, &v) in values.iter().enumerate() {
        f(i, shape.distance([v, g]));
    }
}

impl Prepared {
    /// Prepares `shape` for queries over `domain`. `with_inradius: false` skips the polygon's
    /// inscribed-circle search, for callers that only test inside/outside.
    pub(super) fn new(shape: &WidgetShape, domain: &Domain2d, with_inradius: bool) -> Self {
        let normalizer = Normalizer::new(domain);
        match shape {
            &WidgetShape::Triangle {
                value,
                gradient_top,
                half_width,
                gradient_bottom,
            } => Self::Triangle(TriangleShape {
                value,
                half_width: half_width.abs(),
                gradient_top,
                band_center: 0.5 * (gradient_bottom + gradient_top),
                band_half: 0.5 * (gradient_top - gradient_bottom).abs(),
            }),
            WidgetShape::Box { value, gradient } => Self::Box(BoxShape {
                center: [
                    0.5 * (value[0] + value[1]),
                    0.5 * (gradient[0] + gradient[1]),
                ],
                half: [
                    0.5 * (value[1] - value[0]).abs(),
                    0.5 * (gradient[1] - gradient[0]).abs(),
                ],
            }),
            &WidgetShape::Ellipse {
                center,
                radii,
                rotation,
            } => {
                let (sin, cos) = rotation.sin_cos();
                Self::Ellipse(EllipseShape {
                    normalizer,
                    center: normalizer.apply(center),
                    radii: domain.lengths_to_normalized([radii[0].abs(), radii[1].abs()]),
                    cos,
                    sin,
                })
            }
            WidgetShape::Polygon { points } => {
                let points: Vec<_> = points.iter().map(|&p| normalizer.apply(p)).collect();
                let inradius = if with_inradius {
                    inradius(&points)
                } else {
                    0.0
                };
                Self::Polygon(PolygonShape {
                    normalizer,
                    points,
                    inradius,
                })
            }
        }
    }

    /// The normalized shape distance d at `p` (data coordinates): 0 at the centre or axis, 1 on
    /// the boundary, above 1 outside. See [`Widget2d::distance`].
    pub(super) fn distance(&self, p: [f64; 2]) -> f64 {
        match self {
            Self::Triangle(s) => s.distance(p),
            Self::Box(s) => s.distance(p),
            Self::Ellipse(s) => s.distance(p),
            Self::Polygon(s) => s.distance(p),
        }
    }

    /// Calls `f(i, d)` with the distance at (`values[i]`, `g`) for each i: the same numbers as
    /// [`Self::distance`], with the shape dispatched once per row instead of once per texel.
    pub(super) fn for_each_in_row(&self, g: f64, values: &[f64], mut f: impl FnMut(usize, f64)) {
        match self {
            Self::Triangle(s) => each_in_row(s, g, values, &mut f),
            Self::Box(s) => each_in_row(s, g, values, &mut f),
            Self::Ellipse(s) => each_in_row(s, g, values, &mut f),
            Self::Polygon(s) => each_in_row(s, g, values, &mut f),
        }
    }

    /// Whether `p` lies inside or on the hard boundary.
    pub(super) fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            // A polygon's inside test needs no inscribed radius, which may not be computed.
            Self::Polygon(s) => {
                signed_distance(&s.points, s.normalizer.apply(p)) >= -BOUNDARY_TOLERANCE
            }
            _ => self.distance(p) <= 1.0 + BOUNDARY_TOLERANCE,
        }
    }
}

impl Widget2d {
    /// The normalized shape distance d at `p` (data coordinates): 0 at the centre (or on the
    /// axis), 1 on the hard boundary, above 1 outside. Per shape:
    /// - Box: `max(|v − v_c|/half_width, |g − g_c|/half_height)` about its centre.
    /// - Ellipse: `√((x′/r_x)² + (y′/r_y)²)` with (x′, y′) the offset from the centre rotated by
    ///   −rotation in the normalized plane and the radii normalized by the domain extents.
    /// - Triangle: `max(|v − value| / (half_width · g/gradient_top), |g − g_m|/h)` where `g_m`
    ///   and `h` are the centre and half-height of the band `[gradient_bottom, gradient_top]`, so the
    ///   soft edge also fades the top and bottom edges.
    /// - Polygon: 1 − δ/R with δ the signed distance to the boundary in the normalized plane
    ///   (positive inside) and R the radius of its largest inscribed circle there.
    pub fn distance(&self, p: [f64; 2], domain: &Domain2d) -> f64 {
        Prepared::new(&self.shape, domain, true).distance(p)
    }

    /// The coverage weight in [0, 1] at `p`: [`edge_weight`] of [`Self::distance`] with this
    /// widget's softness (not multiplied by its opacity).
    pub fn weight_at(&self, p: [f64; 2], domain: &Domain2d) -> f64 {
        edge_weight(self.distance(p, domain), self.softness)
    }

    /// Whether `p` lies inside the hard boundary (or on it), whatever the softness.
    pub fn contains(&self, p: [f64; 2], domain: &Domain2d) -> bool {
        Prepared::new(&self.shape, domain, false).contains(p)
    }

    /// The axis-aligned bounding box of the shape in data coordinates, as
    /// `[[v_lo, v_hi], [g_lo, g_hi]]` (the value range, then the gradient range, as in
    /// [`Domain2d`]). The coverage is 0 outside it. Takes the domain because an ellipse is
    /// rotated in the normalized plane.
    pub fn bounds(&self, domain: &Domain2d) -> [[f64; 2]; 2] {
        match &self.shape {
            &WidgetShape::Triangle {
                value,
                gradient_top,
                half_width,
                gradient_bottom,
            } => {
                let half_width = half_width.abs();
                [
                    [value - half_width, value + half_width],
                    [
                        gradient_bottom.min(gradient_top),
                        gradient_bottom.max(gradient_top),
                    ],
                ]
            }
            WidgetShape::Box { value, gradient } => [
                [value[0].min(value[1]), value[0].max(value[1])],
                [gradient[0].min(gradient[1]), gradient[0].max(gradient[1])],
            ],
            &WidgetShape::Ellipse {
                center,
                radii,
                rotation,
            } => {
                let [rx, ry] = domain.lengths_to_normalized([radii[0].abs(), radii[1].abs()]);
                let (sin, cos) = rotation.sin_cos();
                let half = domain.lengths_from_normalized([
                    (rx * cos).hypot(ry * sin),
                    (rx * sin).hypot(ry * cos),
                ]);
                [
                    [center[0] - half[0], center[0] + half[0]],
                    [center[1] - half[1], center[1] + half[1]],
                ]
            }
            WidgetShape::Polygon { points } => {
                let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
                for p in points {
                    for axis in 0..2 {
                        b[axis][0] = b[axis][0].min(p[axis]);
                        b[axis][1] = b[axis][1].max(p[axis]);
                    }
                }
                b
            }
        }
    }
}

/// Running sums of the combination rule: `Σ a_k` and `Σ a_k·c_k` with `a_k = opacity_k·weight_k`.
#[derive(Clone, Copy, Default)]
pub(super) struct Accumulator {
    sum_alpha: f64,
    sum_rgb: [f64; 3],
}

impl Accumulator {
    /// Adds one widget's contribution `alpha` = opacity · weight with colour `color`.
    #[inline]
    pub(super) fn add(&mut self, alpha: f64, color: [f64; 3]) {
        self.sum_alpha += alpha;
        for (sum, c) in self.sum_rgb.iter_mut().zip(color) {
            *sum += alpha * c;
        }
    }

    /// The combined non-premultiplied RGBA: `a = min(1, Σ a_k)`, `colour = Σ a_k c_k / Σ a_k`
    /// (black where nothing covers the point).
    pub(super) fn finish(&self) -> [f64; 4] {
        if self.sum_alpha > 0.0 {
            let mean = |k: usize| (self.sum_rgb[k] / self.sum_alpha).clamp(0.0, 1.0);
            [mean(0), mean(1), mean(2), self.sum_alpha.min(1.0)]
        } else {
            [0.0; 4]
        }
    }
}

impl Tf2d {
    /// The non-premultiplied RGBA of the TF at `p` (data coordinates):
    /// `a = min(1, Σ_k opacity_k·weight_k)`, colour the opacity-weighted mean of the widgets' colours, black
    /// where no widget covers `p` (see the module docs).
    ///
    /// Third-axis windows are not applied: this is the TF a view without the third field
    /// classifies with ([`Tf2d::rgba_at_3d`] applies them).
    pub fn rgba_at(&self, p: [f64; 2], domain: &Domain2d) -> [f64; 4] {
        self.rgba_with(p, domain, |_| 1.0)
    }

    /// The TF at `p` and third-axis value `z` (Kniss's 3D TF): as [`Tf2d::rgba_at`] with each
    /// widget's weight multiplied by its window's weight at `z` (when [`Tf2d::third`] is set).
    pub fn rgba_at_3d(&self, p: [f64; 2], z: f64, domain: &Domain2d) -> [f64; 4] {
        let third = self.third.is_some();
        self.rgba_with(p, domain, |w| match (third, w.window) {
            (true, Some(window)) => window.weight(z),
            _ => 1.0,
        })
    }

    fn rgba_with(
        &self,
        p: [f64; 2],
        domain: &Domain2d,
        window: impl Fn(&Widget2d) -> f64,
    ) -> [f64; 4] {
        let mut acc = Accumulator::default();
        for widget in &self.widgets {
            let d = Prepared::new(&widget.shape, domain, true).distance(p);
            acc.add(
                widget.opacity * edge_weight(d, widget.softness) * window(widget),
                widget.color,
            );
        }
        acc.finish()
    }
}

impl Window {
    /// The weight at `z`: [`edge_weight`] of d = |z − centre| / half-range (a zero-width window
    /// holds only its centre).
    pub fn weight(&self, z: f64) -> f64 {
        let center = 0.5 * (self.range[0] + self.range[1]);
        let half = 0.5 * (self.range[1] - self.range[0]);
        let offset = (z - center).abs();
        let d = if half > 0.0 {
            offset / half
        } else if offset == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        edge_weight(d, self.softness)
    }
}
