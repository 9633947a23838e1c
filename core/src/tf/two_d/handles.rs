//! Handles, drags and outlines: the geometry the editor draws and the edits it forwards, as
//! pure functions of a widget and the domain, so the UI holds no geometry of its own.
//!
//! A drag is incremental: the UI passes the pointer's previous and current positions (data
//! coordinates) and the handle moves by their difference. Each drag keeps the shape valid
//! (sizes never negative, a triangle's top never below its bottom, a box's lo never above its
//! hi): a handle pushed past its limit stops there.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use serde::{Deserialize, Serialize};

use super::domain::Domain2d;
use super::widget::{Widget2d, WidgetShape};

/// How far beyond the end of an ellipse's second axis its rotation handle sits, in normalized
/// units, so that it never coincides with the radius handle there.
pub const ROTATE_HANDLE_OFFSET: f64 = 0.05;

/// One side of a box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The low-value (left) edge.
    ValueLo,
    /// The high-value (right) edge.
    ValueHi,
    /// The low-gradient (bottom) edge.
    GradientLo,
    /// The high-gradient (top) edge.
    GradientHi,
}

/// The part of a widget a pointer hit, and what a drag of it moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "target", rename_all = "snake_case")]
pub enum HitTarget {
    /// One of its handles.
    Handle(HandleId),
    /// Its inside: a drag moves the whole widget.
    Body,
}

/// Which handle of a widget: what a drag of it changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "handle", rename_all = "snake_case")]
pub enum HandleId {
    /// Box corner; moves the two edges that meet there.
    Corner {
        /// The corner on the high-value edge.
        value_hi: bool,
        /// The corner on the high-gradient edge.
        gradient_hi: bool,
    },
    /// Midpoint of a box edge; moves that edge.
    Edge {
        /// The edge.
        side: Side,
    },
    /// End of an ellipse axis; sets that radius (the ellipse stays centred).
    Radius {
        /// 0 for the first axis (`radii[0]`), 1 for the second.
        axis: usize,
        /// The end in the axis's negative direction.
        negative: bool,
    },
    /// Beyond the end of an ellipse's second axis; rotates the ellipse about its centre.
    Rotate,
    /// A polygon vertex, by index.
    Vertex {
        /// Index into `points`.
        index: usize,
    },
    /// An end of a triangle's top edge; sets the half-width and the top gradient.
    TopWidth {
        /// The right (high-value) end.
        right: bool,
    },
    /// The middle of a triangle's top edge; sets `gradient_top`.
    TopGradient,
    /// The middle of a triangle's bottom edge (the apex while `gradient_bottom` = 0); sets
    /// `gradient_bottom`.
    BottomGradient,
}

/// How a handle moves, for the UI to choose its glyph and cursor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandleKind {
    /// Moves freely (polygon vertex).
    Move,
    /// Resizes along the value axis only (box left/right edge).
    ResizeValue,
    /// Resizes along the gradient axis only (box bottom/top edge, triangle top and bottom).
    ResizeGradient,
    /// Resizes along both axes (box corner, triangle top corner).
    ResizeCorner,
    /// Resizes along one of the widget's own, possibly rotated, axes (ellipse radius).
    ResizeAxis,
    /// Rotates the widget (ellipse).
    Rotate,
}

/// A handle the editor draws: where it is and what dragging it does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Handle {
    /// Which handle; pass it back in [`HitTarget::Handle`] to drag it.
    pub id: HandleId,
    /// Position in data coordinates (value, gradient magnitude).
    pub pos: [f64; 2],
    /// How it moves.
    pub kind: HandleKind,
}

/// `q` rotated counter-clockwise by the angle whose (sine, cosine) is given.
fn rotate(q: [f64; 2], (sin, cos): (f64, f64)) -> [f64; 2] {
    [cos * q[0] - sin * q[1], sin * q[0] + cos * q[1]]
}

/// Moves the lo or hi end of `range` by `delta`, stopping at the other end.
fn move_end(range: &mut [f64; 2], hi: bool, delta: f64) {
    if hi {
        range[1] = (range[1] + delta).max(range[0]);
    } else {
        range[0] = (range[0] + delta).min(range[1]);
    }
}

/// An ellipse handle's position in the normalized plane: the end of an axis, or the rotation
/// handle.
fn ellipse_handle_normalized(
    center_n: [f64; 2],
    radii_n: [f64; 2],
    rotation: f64,
    id: HandleId,
) -> Option<[f64; 2]> {
    let local = match id {
        HandleId::Radius { axis, negative } => {
            let sign = if negative { -1.0 } else { 1.0 };
            match axis {
                0 => [sign * radii_n[0], 0.0],
                1 => [0.0, sign * radii_n[1]],
                _ => return None,
            }
        }
        HandleId::Rotate => [0.0, radii_n[1] + ROTATE_HANDLE_OFFSET],
        _ => return None,
    };
    let offset = rotate(local, rotation.sin_cos());
    Some([center_n[0] + offset[0], center_n[1] + offset[1]])
}

impl Widget2d {
    /// The widget's handles, in a fixed order per shape (box: corners then edges; ellipse:
    /// radius ends then rotation; triangle: top corners, top, bottom; polygon: vertices).
    pub fn handles(&self, domain: &Domain2d) -> Vec<Handle> {
        let handle = |id, pos, kind| Handle { id, pos, kind };
        match &self.shape {
            &WidgetShape::Triangle {
                value,
                gradient_top,
                half_width,
                gradient_bottom,
            } => vec![
                handle(
                    HandleId::TopWidth { right: false },
                    [value - half_width, gradient_top],
                    HandleKind::ResizeCorner,
                ),
                handle(
                    HandleId::TopWidth { right: true },
                    [value + half_width, gradient_top],
                    HandleKind::ResizeCorner,
                ),
                handle(
                    HandleId::TopGradient,
                    [value, gradient_top],
                    HandleKind::ResizeGradient,
                ),
                handle(
                    HandleId::BottomGradient,
                    [value, gradient_bottom],
                    HandleKind::ResizeGradient,
                ),
            ],
            WidgetShape::Box { value, gradient } => {
                let mid = [
                    0.5 * (value[0] + value[1]),
                    0.5 * (gradient[0] + gradient[1]),
                ];
                let mut out = Vec::with_capacity(8);
                for (gradient_hi, value_hi) in
                    [(false, false), (false, true), (true, true), (true, false)]
                {
                    out.push(handle(
                        HandleId::Corner {
                            value_hi,
                            gradient_hi,
                        },
                        [
                            value[usize::from(value_hi)],
                            gradient[usize::from(gradient_hi)],
                        ],
                        HandleKind::ResizeCorner,
                    ));
                }
                for (side, pos, kind) in [
                    (Side::ValueLo, [value[0], mid[1]], HandleKind::ResizeValue),
                    (Side::ValueHi, [value[1], mid[1]], HandleKind::ResizeValue),
                    (
                        Side::GradientLo,
                        [mid[0], gradient[0]],
                        HandleKind::ResizeGradient,
                    ),
                    (
                        Side::GradientHi,
                        [mid[0], gradient[1]],
                        HandleKind::ResizeGradient,
                    ),
                ] {
                    out.push(handle(HandleId::Edge { side }, pos, kind));
                }
                out
            }
            &WidgetShape::Ellipse {
                center,
                radii,
                rotation,
            } => {
                let center_n = domain.to_normalized(center);
                let radii_n = domain.lengths_to_normalized([radii[0].abs(), radii[1].abs()]);
                let ids = [
                    (
                        HandleId::Radius {
                            axis: 0,
                            negative: false,
                        },
                        HandleKind::ResizeAxis,
                    ),
                    (
                        HandleId::Radius {
                            axis: 0,
                            negative: true,
                        },
                        HandleKind::ResizeAxis,
                    ),
                    (
                        HandleId::Radius {
                            axis: 1,
                            negative: false,
                        },
                        HandleKind::ResizeAxis,
                    ),
                    (
                        HandleId::Radius {
                            axis: 1,
                            negative: true,
                        },
                        HandleKind::ResizeAxis,
                    ),
                    (HandleId::Rotate, HandleKind::Rotate),
                ];
                ids.into_iter()
                    .filter_map(|(id, kind)| {
                        let q = ellipse_handle_normalized(center_n, radii_n, rotation, id)?;
                        Some(handle(id, domain.from_normalized(q), kind))
                    })
                    .collect()
            }
            WidgetShape::Polygon { points } => points
                .iter()
                .enumerate()
                .map(|(index, &pos)| handle(HandleId::Vertex { index }, pos, HandleKind::Move))
                .collect(),
        }
    }

    /// Applies a drag of `target` from `from` to `to` (data coordinates): the body moves by
    /// `to − from` (a triangle only along the value axis, since its apex stays at |∇| = 0), a
    /// handle moves by that much and the shape follows it within its limits. Returns whether
    /// the target belongs to this shape (a handle of another shape kind changes nothing).
    pub fn drag(
        &mut self,
        target: HitTarget,
        from: [f64; 2],
        to: [f64; 2],
        domain: &Domain2d,
    ) -> bool {
        let delta = [to[0] - from[0], to[1] - from[1]];
        let HitTarget::Handle(id) = target else {
            self.translate(delta);
            return true;
        };
        match (&mut self.shape, id) {
            (
                WidgetShape::Triangle {
                    gradient_top,
                    half_width,
                    gradient_bottom,
                    ..
                },
                HandleId::TopWidth { right },
            ) => {
                let grow = if right { delta[0] } else { -delta[0] };
                *half_width = (*half_width + grow).max(0.0);
                *gradient_top = (*gradient_top + delta[1]).max(*gradient_bottom);
            }
            (
                WidgetShape::Triangle {
                    gradient_top,
                    gradient_bottom,
                    ..
                },
                HandleId::TopGradient,
            ) => *gradient_top = (*gradient_top + delta[1]).max(*gradient_bottom),
            (
                WidgetShape::Triangle {
                    gradient_top,
                    gradient_bottom,
                    ..
                },
                HandleId::BottomGradient,
            ) => *gradient_bottom = (*gradient_bottom + delta[1]).clamp(0.0, gradient_top.max(0.0)),
            (
                WidgetShape::Box { value, gradient },
                HandleId::Corner {
                    value_hi,
                    gradient_hi,
                },
            ) => {
                move_end(value, value_hi, delta[0]);
                move_end(gradient, gradient_hi, delta[1]);
            }
            (WidgetShape::Box { value, gradient }, HandleId::Edge { side }) => match side {
                Side::ValueLo => move_end(value, false, delta[0]),
                Side::ValueHi => move_end(value, true, delta[0]),
                Side::GradientLo => move_end(gradient, false, delta[1]),
                Side::GradientHi => move_end(gradient, true, delta[1]),
            },
            (
                WidgetShape::Ellipse {
                    center,
                    radii,
                    rotation,
                },
                HandleId::Radius { .. } | HandleId::Rotate,
            ) => {
                let center_n = domain.to_normalized(*center);
                let radii_n = domain.lengths_to_normalized([radii[0].abs(), radii[1].abs()]);
                let Some(q) = ellipse_handle_normalized(center_n, radii_n, *rotation, id) else {
                    return false;
                };
                let step = domain.lengths_to_normalized(delta);
                let rel = [q[0] + step[0] - center_n[0], q[1] + step[1] - center_n[1]];
                match id {
                    HandleId::Radius { axis, negative } => {
                        // The new radius is the handle's distance along its own axis, so a
                        // drag across the axis neither changes it nor tilts the ellipse.
                        let (sin, cos) = rotation.sin_cos();
                        let dir = if axis == 0 { [cos, sin] } else { [-sin, cos] };
                        let sign = if negative { -1.0 } else { 1.0 };
                        let along = sign * (rel[0] * dir[0] + rel[1] * dir[1]);
                        let mut lengths = radii_n;
                        lengths[axis] = along.max(0.0);
                        radii[axis] = domain.lengths_from_normalized(lengths)[axis];
                    }
                    _ => {
                        if rel != [0.0, 0.0] {
                            let angle = rel[1].atan2(rel[0]) - FRAC_PI_2;
                            *rotation = (angle + PI).rem_euclid(TAU) - PI;
                        }
                    }
                }
            }
            (WidgetShape::Polygon { points }, HandleId::Vertex { index }) => {
                let Some(p) = points.get_mut(index) else {
                    return false;
                };
                p[0] += delta[0];
                p[1] += delta[1];
            }
            _ => return false,
        }
        true
    }

    /// Moves the whole widget by `delta` (data coordinates); a triangle moves only along the
    /// value axis, its apex staying at |∇| = 0.
    pub fn translate(&mut self, delta: [f64; 2]) {
        match &mut self.shape {
            WidgetShape::Triangle { value, .. } => *value += delta[0],
            WidgetShape::Box { value, gradient } => {
                for v in value {
                    *v += delta[0];
                }
                for g in gradient {
                    *g += delta[1];
                }
            }
            WidgetShape::Ellipse { center, .. } => {
                center[0] += delta[0];
                center[1] += delta[1];
            }
            WidgetShape::Polygon { points } => {
                for p in points {
                    p[0] += delta[0];
                    p[1] += delta[1];
                }
            }
        }
    }

    /// The hard boundary as a closed polyline in data coordinates (the last point repeats the
    /// first). `segments` (at least 3) is the number of sides an ellipse is drawn with; other
    /// shapes are exact polygons and ignore it. A triangle with `gradient_bottom` > 0 is the
    /// trapezoid it covers.
    pub fn outline(&self, domain: &Domain2d, segments: usize) -> Vec<[f64; 2]> {
        let mut out = match &self.shape {
            &WidgetShape::Triangle {
                value,
                gradient_top,
                half_width,
                gradient_bottom,
            } => {
                let bottom_half = if gradient_top > 0.0 {
                    half_width * gradient_bottom / gradient_top
                } else {
                    half_width
                };
                let mut out = vec![[value - bottom_half, gradient_bottom]];
                if bottom_half != 0.0 {
                    out.push([value + bottom_half, gradient_bottom]);
                }
                out.push([value + half_width, gradient_top]);
                out.push([value - half_width, gradient_top]);
                out
            }
            WidgetShape::Box { value, gradient } => vec![
                [value[0], gradient[0]],
                [value[1], gradient[0]],
                [value[1], gradient[1]],
                [value[0], gradient[1]],
            ],
            &WidgetShape::Ellipse {
                center,
                radii,
                rotation,
            } => {
                let center_n = domain.to_normalized(center);
                let radii_n = domain.lengths_to_normalized([radii[0].abs(), radii[1].abs()]);
                let sin_cos = rotation.sin_cos();
                let segments = segments.max(3);
                (0..segments)
                    .map(|k| {
                        let t = TAU * k as f64 / segments as f64;
                        let offset = rotate([radii_n[0] * t.cos(), radii_n[1] * t.sin()], sin_cos);
                        domain.from_normalized([center_n[0] + offset[0], center_n[1] + offset[1]])
                    })
                    .collect()
            }
            WidgetShape::Polygon { points } => points.clone(),
        };
        if let Some(&first) = out.first() {
            out.push(first);
        }
        out
    }
}
