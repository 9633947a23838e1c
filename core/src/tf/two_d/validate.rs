//! Validation of widgets: what a loaded or edited 2D TF must satisfy before it is rasterized.

use super::axes::Axis;
use super::widget::{Tf2d, Widget2d, WidgetShape};

/// The highest channel index an axis may name (an image has at most 16 channels).
pub const MAX_AXIS_CHANNEL: usize = 15;

/// Why a 2D TF widget was refused. `field` names the offending number as the serialized form
/// spells it (`"radii[1]"`, `"points[3][0]"`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Tf2dError {
    /// A number is NaN or infinite.
    #[error("{field} = {found} is not finite")]
    NonFinite {
        /// The field.
        field: String,
        /// The number.
        found: f64,
    },
    /// A colour channel, the opacity or the softness is outside [0, 1].
    #[error("{field} = {found} is outside [0, 1]")]
    OutsideUnitRange {
        /// The field.
        field: String,
        /// The number.
        found: f64,
    },
    /// A size (radius, half-width, bottom gradient) is negative.
    #[error("{field} = {found} is negative")]
    Negative {
        /// The field.
        field: String,
        /// The number.
        found: f64,
    },
    /// A range has its low end above its high end.
    #[error("{field}: low end {lo} is above high end {hi}")]
    Inverted {
        /// The range (`"value"`, `"gradient"`, `"gradient_bottom..gradient_top"`).
        field: String,
        /// The low end.
        lo: f64,
        /// The high end.
        hi: f64,
    },
    /// A polygon has fewer than three vertices.
    #[error("polygon has {count} points; at least 3 are needed")]
    TooFewPoints {
        /// How many it has.
        count: usize,
    },
    /// A widget carries a third-axis window but the TF names no third axis.
    #[error("widget {index} has a third-axis window but the 2D TF names no \"third\" axis")]
    WindowWithoutAxis {
        /// Index into [`Tf2d::widgets`].
        index: usize,
    },
    /// An axis names a channel beyond [`MAX_AXIS_CHANNEL`].
    #[error("{field} names channel {channel}; channels are 0 to {MAX_AXIS_CHANNEL}")]
    AxisChannel {
        /// `"axis"` or `"third"`.
        field: &'static str,
        /// The channel named.
        channel: usize,
    },
    /// The vertical and the third axis are the same field.
    #[error("the third axis is the vertical axis ({0}): pick another field")]
    SameAxes(String),
    /// Widget `index` of a [`Tf2d`] is invalid.
    #[error("2D TF widget {index}: {error}")]
    Widget {
        /// Index into [`Tf2d::widgets`].
        index: usize,
        /// What is wrong with it.
        error: Box<Tf2dError>,
    },
}

fn finite(field: &str, found: f64) -> Result<(), Tf2dError> {
    if found.is_finite() {
        Ok(())
    } else {
        Err(Tf2dError::NonFinite {
            field: field.to_owned(),
            found,
        })
    }
}

fn unit(field: &str, found: f64) -> Result<(), Tf2dError> {
    finite(field, found)?;
    if (0.0..=1.0).contains(&found) {
        Ok(())
    } else {
        Err(Tf2dError::OutsideUnitRange {
            field: field.to_owned(),
            found,
        })
    }
}

fn non_negative(field: &str, found: f64) -> Result<(), Tf2dError> {
    finite(field, found)?;
    if found >= 0.0 {
        Ok(())
    } else {
        Err(Tf2dError::Negative {
            field: field.to_owned(),
            found,
        })
    }
}

fn ordered(field: &str, range: [f64; 2]) -> Result<(), Tf2dError> {
    finite(&format!("{field}[0]"), range[0])?;
    finite(&format!("{field}[1]"), range[1])?;
    if range[0] <= range[1] {
        Ok(())
    } else {
        Err(Tf2dError::Inverted {
            field: field.to_owned(),
            lo: range[0],
            hi: range[1],
        })
    }
}

impl Widget2d {
    /// Checks that every number is finite, colour, opacity and softness lie in [0, 1], sizes
    /// are non-negative, ranges are ordered (box lo ≤ hi, triangle 0 ≤ `gradient_bottom` ≤
    /// `gradient_top`) and a polygon has at least three vertices.
    pub fn validate(&self) -> Result<(), Tf2dError> {
        for (k, &c) in self.color.iter().enumerate() {
            unit(&format!("color[{k}]"), c)?;
        }
        unit("opacity", self.opacity)?;
        unit("softness", self.softness)?;
        if let Some(window) = &self.window {
            ordered("window.range", window.range)?;
            unit("window.softness", window.softness)?;
        }
        match &self.shape {
            &WidgetShape::Triangle {
                value,
                gradient_top,
                half_width,
                gradient_bottom,
            } => {
                finite("value", value)?;
                finite("gradient_top", gradient_top)?;
                non_negative("half_width", half_width)?;
                non_negative("gradient_bottom", gradient_bottom)?;
                ordered(
                    "gradient_bottom..gradient_top",
                    [gradient_bottom, gradient_top],
                )
            }
            WidgetShape::Box { value, gradient } => {
                ordered("value", *value)?;
                ordered("gradient", *gradient)
            }
            &WidgetShape::Ellipse {
                center,
                radii,
                rotation,
            } => {
                finite("center[0]", center[0])?;
                finite("center[1]", center[1])?;
                non_negative("radii[0]", radii[0])?;
                non_negative("radii[1]", radii[1])?;
                finite("rotation", rotation)
            }
            WidgetShape::Polygon { points } => {
                if points.len() < 3 {
                    return Err(Tf2dError::TooFewPoints {
                        count: points.len(),
                    });
                }
                for (k, p) in points.iter().enumerate() {
                    finite(&format!("points[{k}][0]"), p[0])?;
                    finite(&format!("points[{k}][1]"), p[1])?;
                }
                Ok(())
            }
        }
    }
}

impl Tf2d {
    /// Validates every widget ([`Widget2d::validate`]); the error names the first invalid
    /// widget's index. Axes name channels 0–[`MAX_AXIS_CHANNEL`], the third axis differs from
    /// the vertical one, and windows need a third axis.
    pub fn validate(&self) -> Result<(), Tf2dError> {
        for (field, axis) in [("axis", Some(self.axis)), ("third", self.third)] {
            if let Some(Axis::Channel(channel)) = axis
                && channel > MAX_AXIS_CHANNEL
            {
                return Err(Tf2dError::AxisChannel { field, channel });
            }
        }
        if self.third == Some(self.axis) {
            return Err(Tf2dError::SameAxes(self.axis.label()));
        }
        for (index, widget) in self.widgets.iter().enumerate() {
            if widget.window.is_some() && self.third.is_none() {
                return Err(Tf2dError::WindowWithoutAxis { index });
            }
            widget.validate().map_err(|error| Tf2dError::Widget {
                index,
                error: Box::new(error),
            })?;
        }
        Ok(())
    }
}
