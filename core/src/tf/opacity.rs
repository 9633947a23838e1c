//! vtkPiecewiseFunction's evaluation of opacity nodes with midpoint and sharpness.
//!
//! A port of VTK 9.7's `vtkPiecewiseFunction::GetTable` (`Common/DataModel/vtkPiecewiseFunction.cxx`,
//! which `GetValue` calls with one sample), clamping on:
//! - before the first node the first node's opacity holds, after the last the last one's; no
//!   nodes give 0;
//! - a value exactly on a node takes that node's opacity (VTK advances past a node only while
//!   x > node.x, so x = x₂ ends the interval with s = 1);
//! - between nodes i and i + 1 the curve is shaped by node i's `midpoint` and `sharpness`.

use serde::{Deserialize, Serialize};

fn default_midpoint() -> f64 {
    0.5
}

#[expect(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde's skip_serializing_if passes a reference"
)]
fn is_default_midpoint(m: &f64) -> bool {
    (*m - 0.5).abs() < f64::EPSILON
}

#[expect(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde's skip_serializing_if passes a reference"
)]
fn is_zero(s: &f64) -> bool {
    *s == 0.0
}

/// An opacity node: opacity `a` at data value `x`, and the shape of the curve from this node to
/// the next (vtkPiecewiseFunction's `midpoint` and `sharpness`; 0.5 and 0 mean linear).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpacityNode {
    /// Data value.
    pub x: f64,
    /// Opacity in [0, 1] per `opacity_unit_distance`.
    pub a: f64,
    /// Where, as a fraction of the interval to the next node, the curve reaches the mean of the
    /// two opacities; in [0, 1], default 0.5.
    #[serde(
        default = "default_midpoint",
        skip_serializing_if = "is_default_midpoint"
    )]
    pub midpoint: f64,
    /// 0 = linear; towards 1 the curve flattens at both nodes and steepens at the midpoint
    /// (VTK 9.7: still smooth at 1, no step); in [0, 1], default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sharpness: f64,
}

impl OpacityNode {
    /// A node with linear interpolation to the next one.
    pub fn linear(x: f64, a: f64) -> Self {
        Self {
            x,
            a,
            midpoint: 0.5,
            sharpness: 0.0,
        }
    }
}

/// The largest opacity used when converting to extinction, so that σ stays finite.
pub const MAX_OPACITY: f64 = 1.0 - 1e-6;

/// Extinction coefficient σ (per world unit) of an opacity `a` defined per
/// `opacity_unit_distance` world units, as VTK's ScalarOpacityUnitDistance means it:
/// σ = −ln(1 − min(a, 1 − 10⁻⁶)) / unit.
pub fn extinction(a: f64, opacity_unit_distance: f64) -> f64 {
    let a = a.clamp(0.0, MAX_OPACITY);
    -(1.0 - a).ln() / opacity_unit_distance
}

/// The opacity of `nodes` (sorted by `x`) at data value `x`, as `vtkPiecewiseFunction::GetValue`
/// computes it. A NaN `x` gives the first node's opacity, as in VTK (no comparison moves it
/// past a node).
pub fn opacity_at(nodes: &[OpacityNode], x: f64) -> f64 {
    evaluate(nodes, upper_index(nodes, x), x)
}

/// The number of nodes strictly left of `x`: VTK's `idx` after its `while (x > Nodes[idx]->X)`
/// loop, found by bisection.
fn upper_index(nodes: &[OpacityNode], x: f64) -> usize {
    nodes.partition_point(|n| n.x < x)
}

/// The opacity at `x`, given `idx` = the number of nodes strictly left of `x`.
fn evaluate(nodes: &[OpacityNode], idx: usize, x: f64) -> f64 {
    let (Some(first), Some(last)) = (nodes.first(), nodes.last()) else {
        return 0.0;
    };
    if idx == 0 {
        return first.a;
    }
    let (Some(n1), Some(n2)) = (nodes.get(idx - 1), nodes.get(idx)) else {
        return last.a;
    };
    segment_value(n1, n2, x)
}

/// The curve from `n1` to `n2` at `x` (n1.x < x ≤ n2.x), shaped by `n1`'s midpoint and sharpness:
/// the body of the interpolation branch of `vtkPiecewiseFunction::GetTable`.
pub fn segment_value(n1: &OpacityNode, n2: &OpacityNode, x: f64) -> f64 {
    let (y1, y2) = (n1.a, n2.a);
    // VTK moves the midpoint away from the ends to avoid dividing by zero below.
    let midpoint = n1.midpoint.clamp(0.00001, 0.99999);
    let sharpness = n1.sharpness;

    // A first normalized position in [0, 1], then remapped linearly so that s = 0.5 falls on the
    // midpoint, where the curve passes through (y1 + y2)/2.
    let mut s = (x - n1.x) / (n2.x - n1.x);
    s = if s < midpoint {
        0.5 * s / midpoint
    } else {
        0.5 + 0.5 * (s - midpoint) / (1.0 - midpoint)
    };

    // VTK 9.7 has no step case: sharpness 1 is the Hermite below with flat tangents and the
    // position pushed to the ends by the power 11 (older VTK and vtk.js switch from y1 to y2
    // at the midpoint above 0.99).
    // Nearly no sharpness: piecewise linear.
    if sharpness < 0.01 {
        return (1.0 - s) * y1 + s * y2;
    }

    // In between, VTK's modified Hermite curve: first compress s towards the ends so the curve
    // gets closer to a step as sharpness grows …
    let exponent = 1.0 + 10.0 * sharpness;
    if s < 0.5 {
        s = 0.5 * (s * 2.0).powf(exponent);
    } else if s > 0.5 {
        s = 1.0 - 0.5 * ((1.0 - s) * 2.0).powf(exponent);
    }
    // … then a cubic Hermite with one tangent at both ends, (1 − sharpness)(y2 − y1).
    let ss = s * s;
    let sss = ss * s;
    let h1 = 2.0 * sss - 3.0 * ss + 1.0;
    let h2 = -2.0 * sss + 3.0 * ss;
    let h3 = sss - 2.0 * ss + s;
    let h4 = sss - ss;
    let t = (1.0 - sharpness) * (y2 - y1);
    let value = h1 * y1 + h2 * y2 + h3 * t + h4 * t;
    // VTK's final check that the curve stays within the two opacities.
    value.clamp(y1.min(y2), y1.max(y2))
}

/// Evaluates sorted opacity nodes at a sequence of positions, remembering the interval of the
/// last one so that increasing positions (a LUT's texels) take one sweep over the nodes, as
/// `vtkPiecewiseFunction::GetTable` does. Positions out of order are still right (the cursor
/// falls back to bisection).
#[derive(Clone, Debug)]
pub struct OpacityCursor<'a> {
    nodes: &'a [OpacityNode],
    /// The number of nodes strictly left of the last position.
    idx: usize,
}

impl<'a> OpacityCursor<'a> {
    /// A cursor at the start of `nodes` (sorted by `x`).
    pub fn new(nodes: &'a [OpacityNode]) -> Self {
        Self { nodes, idx: 0 }
    }

    /// The opacity at `x`; the same value as [`opacity_at`].
    pub fn opacity_at(&mut self, x: f64) -> f64 {
        let behind = self.idx > 0 && !self.nodes.get(self.idx - 1).is_some_and(|n| n.x < x);
        if behind {
            // x moved left of the interval (or is NaN): start over.
            self.idx = upper_index(self.nodes, x);
        } else {
            while self.nodes.get(self.idx).is_some_and(|n| x > n.x) {
                self.idx += 1;
            }
        }
        evaluate(self.nodes, self.idx, x)
    }
}
