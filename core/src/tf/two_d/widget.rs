//! The 2D TF's model: widgets (shape, colour, opacity, softness, an optional third-axis
//! window) over the (value, vertical axis) plane, in drawing order.

use serde::{Deserialize, Serialize};

use super::axes::{Axis, Window};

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
    /// A window on the TF's third axis ([`Tf2d::third`]) multiplied into the widget's weight
    /// (Kniss's 3D TF); `None`: the whole third axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<Window>,
}

/// The 2D transfer function: any number of widgets over (value, [`Tf2d::axis`]), each
/// optionally windowed on a third field ([`Tf2d::third`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tf2d {
    /// The widgets, in drawing order.
    #[serde(default)]
    pub widgets: Vec<Widget2d>,
    /// What the vertical axis measures: |∇f| (the default), f″ along ∇f or another channel's
    /// value. The widgets' second coordinate (`gradient…`, `center[1]`, `points[k][1]`) is in
    /// this axis's units.
    #[serde(default, skip_serializing_if = "Axis::is_gradient_magnitude")]
    pub axis: Axis,
    /// The field the widgets' [`Widget2d::window`]s select on; `None`: no third axis (windows
    /// are then refused by [`Tf2d::validate`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub third: Option<Axis>,
}

/// Colour of a new widget: white.
pub const DEFAULT_COLOR: [f64; 3] = [1.0; 3];
/// Opacity of a new widget.
pub const DEFAULT_OPACITY: f64 = 0.5;
/// Softness of a new widget: a quarter of its radius fades out.
pub const DEFAULT_SOFTNESS: f64 = 0.25;

impl Widget2d {
    /// A widget of `shape` with the default colour, opacity and softness.
    pub fn new(shape: WidgetShape) -> Self {
        Self {
            shape,
            color: DEFAULT_COLOR,
            opacity: DEFAULT_OPACITY,
            softness: DEFAULT_SOFTNESS,
            window: None,
        }
    }

    /// A Kniss boundary triangle with its apex at (`value`, 0), `half_width` on each side at
    /// `gradient_top`, and no bottom cut-off.
    pub fn triangle(value: f64, gradient_top: f64, half_width: f64) -> Self {
        Self::new(WidgetShape::Triangle {
            value,
            gradient_top,
            half_width,
            gradient_bottom: 0.0,
        })
    }

    /// An axis-aligned box over the value range `value` × gradient range `gradient` (each end
    /// pair is sorted).
    pub fn boxed(value: [f64; 2], gradient: [f64; 2]) -> Self {
        let sorted = |r: [f64; 2]| [r[0].min(r[1]), r[0].max(r[1])];
        Self::new(WidgetShape::Box {
            value: sorted(value),
            gradient: sorted(gradient),
        })
    }

    /// An ellipse at `center` with `radii` (value radius, gradient radius, data units),
    /// rotated by `rotation` radians counter-clockwise in the normalized plane.
    pub fn ellipse(center: [f64; 2], radii: [f64; 2], rotation: f64) -> Self {
        Self::new(WidgetShape::Ellipse {
            center,
            radii,
            rotation,
        })
    }

    /// A polygon through `points` (value, gradient magnitude), in order.
    pub fn polygon(points: Vec<[f64; 2]>) -> Self {
        Self::new(WidgetShape::Polygon { points })
    }

    /// This widget with colour `color` (linear RGB in [0, 1]).
    pub fn with_color(mut self, color: [f64; 3]) -> Self {
        self.color = color;
        self
    }

    /// This widget with peak opacity `opacity`.
    pub fn with_opacity(mut self, opacity: f64) -> Self {
        self.opacity = opacity;
        self
    }

    /// This widget with soft-edge fraction `softness`.
    pub fn with_softness(mut self, softness: f64) -> Self {
        self.softness = softness;
        self
    }

    /// This widget windowed on the TF's third axis by `window`.
    pub fn with_window(mut self, window: Window) -> Self {
        self.window = Some(window);
        self
    }
}

impl Tf2d {
    /// A TF of `widgets`, in drawing order, over (value, |∇f|) with no third axis.
    pub fn new(widgets: Vec<Widget2d>) -> Self {
        Self {
            widgets,
            axis: Axis::GradientMagnitude,
            third: None,
        }
    }

    /// This TF with `axis` as its vertical axis.
    pub fn with_axis(mut self, axis: Axis) -> Self {
        self.axis = axis;
        self
    }

    /// This TF with `third` as the field its widgets' windows select on.
    pub fn with_third(mut self, third: Axis) -> Self {
        self.third = Some(third);
        self
    }

    /// Whether any widget carries a third-axis window that classification applies (a third axis
    /// is set): the TF then needs a 3D table.
    pub fn has_windows(&self) -> bool {
        self.third.is_some() && self.widgets.iter().any(|w| w.window.is_some())
    }

    /// The channels the TF reads besides the value's: those its vertical and third axes name.
    pub fn channels_read(&self) -> Vec<usize> {
        let mut out = Vec::new();
        for axis in [Some(self.axis), self.third].into_iter().flatten() {
            if let Axis::Channel(c) = axis
                && !out.contains(&c)
            {
                out.push(c);
            }
        }
        out
    }
}
