//! The 1D transfer function: colour nodes, opacity nodes and Gaussian primitives over data values.
//!
//! Evaluation follows VTK so that ParaView presets look the same here: opacity nodes as
//! `vtkPiecewiseFunction` ([`super::opacity`]), colour nodes as `vtkColorTransferFunction` in the
//! TF's [`ColorSpace`] ([`super::color_space`]), both clamped to the end nodes' values outside
//! them; the vtk.js Gaussians ([`super::gaussian`]) are added to the opacity. [`Tf1d::lut`]
//! rasterizes the whole TF into a [`Lut1d`] at texel centres.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::color_space::ColorSegment;
use super::color_space::ColorSpace;
use super::gaussian::Gaussian;
use super::lut::Lut1d;
use super::opacity::{self, OpacityCursor, OpacityNode};

/// A colour node: colour `rgb` (linear, in [0, 1]) at data value `x`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColorNode {
    /// Data value.
    pub x: f64,
    /// Red, green, blue in [0, 1].
    pub rgb: [f64; 3],
}

/// The 1D transfer function: non-premultiplied colour and opacity as functions of the data value.
///
/// Node lists are kept sorted by `x`. Outside the nodes the first/last value holds (VTK's
/// clamping). Opacity is the node curve plus the Gaussians, clamped to [0, 1].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tf1d {
    /// Space in which colours are interpolated.
    #[serde(default)]
    pub color_space: ColorSpace,
    /// Colour nodes, sorted by `x`.
    #[serde(default)]
    pub colors: Vec<ColorNode>,
    /// Opacity nodes, sorted by `x`.
    #[serde(default)]
    pub opacity: Vec<OpacityNode>,
    /// Gaussian opacity primitives, added to the node opacity.
    #[serde(default)]
    pub gaussians: Vec<Gaussian>,
}

// ---------------------------------------------------------------------------------------------
// Evaluation.

impl Tf1d {
    /// Opacity at data value `x`: the opacity-node curve (vtkPiecewiseFunction's, see
    /// [`super::opacity`]) plus every Gaussian, clamped to [0, 1]. Gaussians *add* to the node
    /// curve and to each other (vtk.js's widget takes their maximum instead), so that a Gaussian
    /// lifts whatever lies under it. No nodes and no Gaussians give 0.
    pub fn opacity_at(&self, x: f64) -> f64 {
        self.combine_opacity(opacity::opacity_at(&self.opacity, x), x)
    }

    /// Colour at data value `x`, interpolated in [`Tf1d::color_space`] between the colour nodes
    /// around it (vtkColorTransferFunction's linear interpolation, see [`super::color_space`]);
    /// the first/last node's colour outside them. No colour nodes give black, as
    /// `vtkColorTransferFunction::GetColor` does.
    pub fn color_at(&self, x: f64) -> [f64; 3] {
        ColorCursor::new(&self.colors, self.color_space).color_at(x)
    }

    /// Colour and opacity at data value `x`, not premultiplied.
    pub fn rgba_at(&self, x: f64) -> [f64; 4] {
        let [r, g, b] = self.color_at(x);
        [r, g, b, self.opacity_at(x)]
    }

    /// Extinction coefficient σ (per world unit) at data value `x`, the opacity being defined per
    /// `opacity_unit_distance` world units ([`opacity::extinction`]).
    pub fn extinction_at(&self, x: f64, opacity_unit_distance: f64) -> f64 {
        opacity::extinction(self.opacity_at(x), opacity_unit_distance)
    }

    /// A sampler for many evaluations at increasing data values (one sweep over the nodes).
    pub fn sampler(&self) -> Tf1dSampler<'_> {
        Tf1dSampler {
            tf: self,
            opacity: OpacityCursor::new(&self.opacity),
            color: ColorCursor::new(&self.colors, self.color_space),
        }
    }

    /// The `n`-entry lookup table over `range`: entry k is [`Tf1d::rgba_at`] at the texel centre
    /// x = lo + (hi − lo)(k + 0.5)/n ([`Lut1d::texel_center`]). The texels are evaluated in one
    /// sweep over the sorted nodes, each colour interval converted to its space once.
    pub fn lut(&self, range: [f64; 2], n: usize) -> Lut1d {
        let mut sampler = self.sampler();
        let rgba = (0..n)
            .map(|k| {
                let x = Lut1d::texel_center(range, n, k);
                sampler.rgba_at(x).map(|v| v as f32)
            })
            .collect();
        Lut1d { range, rgba }
    }

    fn combine_opacity(&self, node_opacity: f64, x: f64) -> f64 {
        let bumps: f64 = self.gaussians.iter().map(|g| g.opacity_at(x)).sum();
        (node_opacity + bumps).clamp(0.0, 1.0)
    }
}

/// Evaluates a [`Tf1d`] at a sequence of data values, remembering the node intervals of the last
/// one, so that increasing values (LUT texels, a plotted curve) take one sweep over the nodes.
/// Values out of order are still evaluated correctly, only more slowly. Every value equals the
/// matching [`Tf1d`] method's.
#[derive(Clone, Debug)]
pub struct Tf1dSampler<'a> {
    tf: &'a Tf1d,
    opacity: OpacityCursor<'a>,
    color: ColorCursor<'a>,
}

impl Tf1dSampler<'_> {
    /// [`Tf1d::opacity_at`].
    pub fn opacity_at(&mut self, x: f64) -> f64 {
        let node_opacity = self.opacity.opacity_at(x);
        self.tf.combine_opacity(node_opacity, x)
    }

    /// [`Tf1d::color_at`].
    pub fn color_at(&mut self, x: f64) -> [f64; 3] {
        self.color.color_at(x)
    }

    /// [`Tf1d::rgba_at`].
    pub fn rgba_at(&mut self, x: f64) -> [f64; 4] {
        let [r, g, b] = self.color_at(x);
        [r, g, b, self.opacity_at(x)]
    }
}

/// Colour nodes evaluated as `vtkColorTransferFunction::GetTable` walks them: `idx` is the number
/// of nodes strictly left of x, and the interval's end points are converted to the colour space
/// once per interval.
#[derive(Clone, Debug)]
struct ColorCursor<'a> {
    nodes: &'a [ColorNode],
    space: ColorSpace,
    idx: usize,
    /// The prepared interval ending at node `.0`.
    segment: Option<(usize, ColorSegment)>,
}

impl<'a> ColorCursor<'a> {
    fn new(nodes: &'a [ColorNode], space: ColorSpace) -> Self {
        Self {
            nodes,
            space,
            idx: 0,
            segment: None,
        }
    }

    fn color_at(&mut self, x: f64) -> [f64; 3] {
        let behind = self.idx > 0 && !self.nodes.get(self.idx - 1).is_some_and(|n| n.x < x);
        if behind {
            self.idx = self.nodes.partition_point(|n| n.x < x);
        } else {
            while self.nodes.get(self.idx).is_some_and(|n| x > n.x) {
                self.idx += 1;
            }
        }
        let idx = self.idx;
        let (Some(first), Some(last)) = (self.nodes.first(), self.nodes.last()) else {
            return [0.0; 3];
        };
        if idx == 0 {
            return first.rgb;
        }
        let (Some(n1), Some(n2)) = (self.nodes.get(idx - 1), self.nodes.get(idx)) else {
            return last.rgb;
        };
        // Our colour nodes carry no midpoint or sharpness: VTK's midpoint remap at 0.5 is the
        // identity (exactly, in floating point), and its linear branch applies.
        let s = (x - n1.x) / (n2.x - n1.x);
        let segment = match self.segment {
            Some((end, segment)) if end == idx => segment,
            _ => {
                let segment = self.space.segment(n1.rgb, n2.rgb);
                self.segment = Some((idx, segment));
                segment
            }
        };
        segment.at(s)
    }
}

// ---------------------------------------------------------------------------------------------
// Editing and checking.

impl Tf1d {
    /// Sorts colour and opacity nodes by `x`, keeping the order of nodes at the same `x` (a
    /// stable sort, so a step made of two nodes at one value stays a step). Gaussians keep
    /// their order, which does not matter to the sum.
    pub fn sort(&mut self) {
        self.colors.sort_by(|a, b| a.x.total_cmp(&b.x));
        self.opacity.sort_by(|a, b| a.x.total_cmp(&b.x));
    }

    /// Checks the ranges the fields document: finite positions, colours, opacities, midpoints
    /// and sharpnesses in [0, 1], Gaussian widths finite and ≥ 0, heights in [0, 1], `x_bias` in
    /// [−1, 1] and `y_bias` in [0, 2]. The first problem found is returned, naming the node and
    /// the field.
    ///
    /// Node order is not checked, so that a reader can validate what it read and then
    /// [`Tf1d::sort`]; evaluation assumes sorted nodes ([`Tf1d::is_sorted`]).
    pub fn validate(&self) -> Result<(), TfError> {
        use TfItem::{ColorNode as C, Gaussian as G, OpacityNode as O};
        for (index, node) in self.colors.iter().enumerate() {
            finite(C, index, "x", node.x)?;
            for (field, value) in ["rgb[0]", "rgb[1]", "rgb[2]"].into_iter().zip(node.rgb) {
                in_range(C, index, field, value, [0.0, 1.0])?;
            }
        }
        for (index, node) in self.opacity.iter().enumerate() {
            finite(O, index, "x", node.x)?;
            in_range(O, index, "a", node.a, [0.0, 1.0])?;
            in_range(O, index, "midpoint", node.midpoint, [0.0, 1.0])?;
            in_range(O, index, "sharpness", node.sharpness, [0.0, 1.0])?;
        }
        for (index, g) in self.gaussians.iter().enumerate() {
            finite(G, index, "position", g.position)?;
            finite(G, index, "width", g.width)?;
            if g.width < 0.0 {
                return Err(TfError::NegativeWidth {
                    index,
                    value: g.width,
                });
            }
            in_range(G, index, "height", g.height, [0.0, 1.0])?;
            in_range(G, index, "x_bias", g.x_bias, [-1.0, 1.0])?;
            in_range(G, index, "y_bias", g.y_bias, [0.0, 2.0])?;
        }
        Ok(())
    }

    /// Whether both node lists are sorted by `x` (equal positions allowed), as evaluation
    /// assumes.
    pub fn is_sorted(&self) -> bool {
        self.colors.is_sorted_by(|a, b| a.x <= b.x) && self.opacity.is_sorted_by(|a, b| a.x <= b.x)
    }

    /// The data value span of the colour and opacity nodes together, `[min x, max x]`; `None`
    /// when there are no nodes. Gaussians are not included.
    pub fn node_span(&self) -> Option<[f64; 2]> {
        let xs = self.colors.iter().map(|n| n.x);
        let xs = xs.chain(self.opacity.iter().map(|n| n.x));
        xs.fold(None, |span, x| match span {
            None => Some([x, x]),
            Some([lo, hi]) => Some([lo.min(x), hi.max(x)]),
        })
    }

    /// This TF with every position mapped linearly from `from` to `to` (x = from\[0\] ↦ to\[0\],
    /// x = from\[1\] ↦ to\[1\]): node positions, Gaussian positions, and Gaussian widths scaled by
    /// |to span / from span|. Use it to carry a TF to a volume with another value range.
    ///
    /// A reversing map (one range increasing, the other decreasing) keeps the result sorted and
    /// the same shape: node lists are reversed, each interval's midpoint and sharpness move to
    /// the node that now starts it (midpoint m becoming 1 − m), and Gaussian `x_bias` changes
    /// sign. An empty or non-finite `from` (from\[0\] = from\[1\]) returns an unchanged copy.
    pub fn rescaled(&self, from: [f64; 2], to: [f64; 2]) -> Tf1d {
        let from_span = from[1] - from[0];
        let to_span = to[1] - to[0];
        let width_scale = (to_span / from_span).abs();
        if !width_scale.is_finite() || from_span == 0.0 {
            return self.clone();
        }
        // (1 − t)·to[0] + t·to[1] lands exactly on to[0] and to[1] at the ends.
        let map = |x: f64| {
            let t = (x - from[0]) / from_span;
            (1.0 - t) * to[0] + t * to[1]
        };
        let reversing = (from_span < 0.0) != (to_span < 0.0);

        let mut colors: Vec<ColorNode> = self
            .colors
            .iter()
            .map(|n| ColorNode {
                x: map(n.x),
                rgb: n.rgb,
            })
            .collect();
        let mut opacity: Vec<OpacityNode> = self
            .opacity
            .iter()
            .map(|n| OpacityNode { x: map(n.x), ..*n })
            .collect();
        let gaussians = self
            .gaussians
            .iter()
            .map(|g| Gaussian {
                position: map(g.position),
                width: g.width * width_scale,
                x_bias: if reversing { -g.x_bias } else { g.x_bias },
                ..*g
            })
            .collect();

        if reversing {
            colors.reverse();
            opacity.reverse();
            // Node j now starts the interval that old node n − 2 − j started (the new node j + 1
            // is old node n − 2 − j); the last node keeps the unused shape of the old last node.
            let shapes: Vec<(f64, f64)> =
                opacity.iter().map(|n| (n.midpoint, n.sharpness)).collect();
            let count = opacity.len();
            for (j, node) in opacity.iter_mut().enumerate() {
                let source = if j + 1 < count { j + 1 } else { 0 };
                let Some(&(midpoint, sharpness)) = shapes.get(source) else {
                    continue;
                };
                node.midpoint = 1.0 - midpoint;
                node.sharpness = sharpness;
            }
        }
        Tf1d {
            color_space: self.color_space,
            colors,
            opacity,
            gaussians,
        }
    }
}

/// What a [`TfError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TfItem {
    /// An entry of [`Tf1d::colors`].
    ColorNode,
    /// An entry of [`Tf1d::opacity`].
    OpacityNode,
    /// An entry of [`Tf1d::gaussians`].
    Gaussian,
}

impl fmt::Display for TfItem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::ColorNode => "colour node",
            Self::OpacityNode => "opacity node",
            Self::Gaussian => "Gaussian",
        })
    }
}

/// A 1D transfer function that [`Tf1d::validate`] refuses: which entry (by index in its list),
/// which field, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TfError {
    /// A position or width is infinite or NaN.
    #[error("{item} {index}: {field} = {value} is not a finite number")]
    NotFinite {
        /// The kind of entry.
        item: TfItem,
        /// Its index in its list.
        index: usize,
        /// The field.
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// A field lies outside its documented range (NaN included).
    #[error("{item} {index}: {field} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The kind of entry.
        item: TfItem,
        /// Its index in its list.
        index: usize,
        /// The field.
        field: &'static str,
        /// The value found.
        value: f64,
        /// The smallest allowed value.
        min: f64,
        /// The largest allowed value.
        max: f64,
    },
    /// A Gaussian has a negative width.
    #[error("Gaussian {index}: width = {value} is negative")]
    NegativeWidth {
        /// Its index in [`Tf1d::gaussians`].
        index: usize,
        /// The width found.
        value: f64,
    },
}

fn finite(item: TfItem, index: usize, field: &'static str, value: f64) -> Result<(), TfError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TfError::NotFinite {
            item,
            index,
            field,
            value,
        })
    }
}

fn in_range(
    item: TfItem,
    index: usize,
    field: &'static str,
    value: f64,
    [min, max]: [f64; 2],
) -> Result<(), TfError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(TfError::OutOfRange {
            item,
            index,
            field,
            value,
            min,
            max,
        })
    }
}
