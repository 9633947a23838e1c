//! The 2D transfer function over (value, gradient magnitude): widgets, rasterization,
//! hit-testing and handles (Kniss et al.'s direct-manipulation widgets;
//! Engel & Ertl, EG 2002 STAR, §6).
//!
//! # Coordinates
//! Widgets live in *data coordinates*: value in data units × gradient magnitude in data units
//! per world unit. A [`Domain2d`] (normally value range × [0, max |∇|]) defines the
//! *normalized plane* `u = (v − v_lo)/(v_hi − v_lo)`, `w = (g − g_lo)/(g_hi − g_lo)`, the unit
//! square the editor draws. Everything that needs one length scale for both axes is measured
//! there: an ellipse's rotation (so a 45° ellipse looks 45° in the editor whatever the units),
//! a polygon's distances to its boundary, and hit-test tolerances. Boxes and triangles are
//! axis-aligned ratios and do not depend on the domain.
//!
//! # Coverage of one widget
//! Each shape defines a normalized distance d at a point: 0 at its centre (or axis), 1 on its
//! hard boundary, above 1 outside ([`Widget2d::distance`] lists the formulas). With softness
//! s ∈ [0, 1], the fraction of the shape's "radius" taken by the ramp, the weight is
//! 1 for d ≤ 1 − s and clamp((1 − d)/s, 0, 1) beyond ([`edge_weight`]); s = 0 is a hard edge,
//! and a point on the hard boundary counts as inside (up to [`BOUNDARY_TOLERANCE`]).
//! - Triangle: `d = max(|v − value| / (half_width · g/gradient_top), |g − g_m| / h)`, where
//!   `g_m` and `h` are the centre and half-height of the band `[gradient_bottom, gradient_top]`: the
//!   second term is what lets the soft edge fade the top and bottom edges too, with a ramp of
//!   s·h at each.
//! - Polygon: d = 1 − δ/R, with δ the signed distance to the boundary in the normalized plane
//!   (positive inside, even-odd rule) and R its inscribed radius there, found by Mapbox's
//!   polylabel search to 0.1 % (a lower bound of the true radius); so the ramp is a band of
//!   width s·R along the boundary.
//!
//! # Combination of overlapping widgets
//! With `a_k = opacity_k · weight_k` at the point, `a = min(1, Σ_k a_k)` and the colour is the
//! opacity-weighted mean `Σ_k a_k c_k / Σ_k a_k` (black where `Σ_k a_k = 0`), non-premultiplied.
//! The sum, not "over" compositing, keeps the result independent of widget order, and the
//! mean keeps colours inside [0, 1] where widgets overlap.
//!
//! # Editing
//! [`Widget2d::handles`], [`Tf2d::hit_test`], [`Widget2d::drag`] and [`Widget2d::outline`] are
//! pure functions, so the UI only draws what they return and forwards pointer drags.

mod axes;
mod coverage;
mod domain;
mod handles;
mod hit;
mod polygon;
mod raster;
mod validate;
mod widget;

pub use axes::{Axis, Window};
pub use coverage::{BOUNDARY_TOLERANCE, edge_weight};
pub use domain::Domain2d;
pub use handles::{Handle, HandleId, HandleKind, HitTarget, ROTATE_HANDLE_OFFSET, Side};
pub use hit::Hit;
pub use raster::Table2d;
pub use validate::{MAX_AXIS_CHANNEL, Tf2dError};
pub use widget::{Tf2d, Widget2d, WidgetShape};
