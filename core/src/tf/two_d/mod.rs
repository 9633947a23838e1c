//! The 2D transfer function over (value, gradient magnitude): widgets, rasterization,
//! hit-testing and handles.

use serde::{Deserialize, Serialize};

/// The shape of a 2D TF widget, in data coordinates: value (data units) × gradient magnitude
/// (data units per world unit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WidgetShape {
    /// Kniss's boundary widget: apex at |∇| = 0 on `value`, widening linearly to `half_width`
    /// on each side at `gradient_top`; nothing below `gradient_bottom`.
    Triangle {
        /// Data value of the apex.
        value: f64,
        /// Gradient magnitude of the top edge.
        gradient_top: f64,
        /// Half-width in data values at the top edge.
        half_width: f64,
        /// Gradient magnitude below which the widget is empty (Kniss's shift), default 0.
        #[serde(default)]
        gradient_bottom: f64,
    },
    /// An axis-aligned rectangle.
    Box {
        /// [lo, hi] data values.
        value: [f64; 2],
        /// [lo, hi] gradient magnitudes.
        gradient: [f64; 2],
    },
    /// An ellipse, rotated in the normalized plane of the table (see the module docs).
    Ellipse {
        /// Centre (value, gradient magnitude).
        center: [f64; 2],
        /// Radii along its own axes, in data units (value radius, gradient radius).
        radii: [f64; 2],
        /// Rotation in radians, counter-clockwise, in the normalized table plane.
        #[serde(default)]
        rotation: f64,
    },
    /// A free polygon, vertices in order (value, gradient magnitude).
    Polygon {
        /// Vertices; at least three.
        points: Vec<[f64; 2]>,
    },
}

/// One widget of the 2D TF: a shape, its colour and opacity, and the softness of its edge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Widget2d {
    /// The geometry.
    pub shape: WidgetShape,
    /// Colour, linear RGB in [0, 1].
    pub color: [f64; 3],
    /// Peak opacity in [0, 1].
    pub opacity: f64,
    /// Width of the soft edge as a fraction of the shape, in [0, 1]: 0 is a hard edge.
    #[serde(default)]
    pub softness: f64,
}

/// The 2D transfer function: any number of widgets.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tf2d {
    /// The widgets, in drawing order.
    #[serde(default)]
    pub widgets: Vec<Widget2d>,
}
