//! A 1D TF in the terms interchange formats hold: one value span shared by the colour and the
//! opacity lists, and piecewise-linear curves where a format has no Gaussians, no opacity shape
//! (midpoint, sharpness) or no colour space but RGB.
//!
//! [`frame()`] puts the TF on data values (or fractions, for a relative preset without a value
//! range) and picks the span every list is written over. [`polyline()`] turns any part of the TF
//! into points that linear interpolation reproduces: exact where the TF is piecewise linear
//! (every node, step and Gaussian edge is a break point, with both one-sided values at a step),
//! refined by bisection elsewhere until linear interpolation is within [`TOLERANCE`], with the
//! largest error measured and reported.

use super::{Positions, Preset, PresetProblem};
use crate::tf::{ColorNode, ColorSpace, OpacityNode, Tf1d};

/// The largest error bisection leaves between a sampled curve and the TF (colour or opacity).
pub(super) const TOLERANCE: f64 = 2.5e-4;

/// How many times an interval is halved at most (2¹⁶ pieces; only steep spots go that deep).
const MAX_DEPTH: u32 = 16;

/// Values closer than this count as equal when deciding whether a break point is a step.
const STEP_EPS: f64 = 1e-12;

/// A preset's 1D TF placed for export.
pub(super) struct Framed {
    /// The TF, on data values unless `relative`.
    pub tf: Tf1d,
    /// The span every list is written over: the value range (`[0, 1]` when relative) widened to
    /// the nodes; without a value range the nodes' and Gaussian supports' span.
    pub span: [f64; 2],
    /// Whether positions are still fractions of the value range (a relative preset with no value
    /// range of its own).
    pub relative: bool,
    /// Whether voltf evaluates the TF itself beyond the span (no value range: a volume's range
    /// may be wider), so a curve stepping at an end keeps its outer value there. With a value
    /// range voltf's tables end at it and hold the end values.
    pub outer_ends: bool,
}

/// Places `preset`'s 1D TF for export: a relative preset with a value range is resolved onto
/// it; one without stays relative over `[0, 1]`. A span f64 cannot hold is an error.
pub(super) fn frame(preset: &Preset) -> Result<Framed, PresetProblem> {
    let relative = preset.positions == Positions::Relative && preset.value_range.is_none();
    let tf = match (preset.positions, preset.value_range) {
        (Positions::Relative, Some(range)) => preset.resolved(range).tf1d,
        _ => preset.tf1d.clone(),
    };
    let base = if relative {
        Some([0.0, 1.0])
    } else {
        preset.value_range
    };
    // A Gaussian reaching past the value range is cut there, as voltf's own tables cut it.
    let supports: Vec<[f64; 2]> = match base {
        Some(_) => Vec::new(),
        None => tf
            .gaussians
            .iter()
            .map(|g| [g.position - g.width.max(0.0), g.position + g.width.max(0.0)])
            .collect(),
    };
    let span = base
        .into_iter()
        .chain(tf.node_span())
        .chain(supports)
        .reduce(|[a, b], [c, d]| [a.min(c), b.max(d)])
        .unwrap_or([0.0, 1.0]);
    let span = if span[1] > span[0] {
        span
    } else {
        [span[0], span[0] + span[0].abs().max(1.0) * 1e-9]
    };
    if !(span[0].is_finite() && span[1].is_finite() && (span[1] - span[0]).is_finite())
        || span[1] <= span[0]
    {
        return Err(PresetProblem::Invalid(format!(
            "the TF spans [{}, {}], which cannot be written as numbers (too wide or too far out)",
            span[0], span[1]
        )));
    }
    Ok(Framed {
        tf,
        span,
        relative,
        outer_ends: base.is_none(),
    })
}

/// `xs` (sorted) made strictly increasing: a position equal to the one before moves 10⁻⁹ of
/// `span`'s width above it. For readers that let a second point at one position replace the
/// first (Slicer's `.vp.json`) or sort without keeping the order of equal positions (ParaView's
/// rescale, `std::sort`): a step becomes a ramp 10⁻⁹ of the span wide.
pub(super) fn strictly_increasing(xs: &mut [f64], span: [f64; 2]) {
    let gap = (span[1] - span[0]) * 1e-9;
    for i in 1..xs.len() {
        if xs[i] <= xs[i - 1] {
            xs[i] = xs[i - 1] + gap;
        }
    }
}

/// Which value of a curve at a break point: the limit from the left, the limit from the right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Side {
    /// The limit from below.
    Left,
    /// The limit from above.
    Right,
}

/// A piecewise-linear curve of `N` channels: points in x order, two points at one x being a
/// step; `max_error` is the largest difference from the TF found between the points (0 where
/// the TF is piecewise linear).
pub(super) struct Polyline<const N: usize> {
    /// (x, value) points.
    pub points: Vec<(f64, [f64; N])>,
    /// The largest difference from the TF, over every channel.
    pub max_error: f64,
    /// Whether any interval had to be sampled.
    pub sampled: bool,
}

/// The points of a curve over `span`: `breaks` (clamped to `span`, its ends added) are where the
/// curve may kink or step; `limit(x, side)` is its one-sided value there and `at(x)` its value
/// between; intervals for which `curved(a, b)` holds are refined by bisection. With
/// `outer_ends`, a curve that steps at an end of the span starts (ends) with its outer value,
/// which readers then hold beyond it.
#[expect(
    clippy::float_cmp,
    reason = "a step is two points at exactly one position"
)]
pub(super) fn polyline<const N: usize>(
    span: [f64; 2],
    outer_ends: bool,
    mut breaks: Vec<f64>,
    curved: &dyn Fn(f64, f64) -> bool,
    at: &dyn Fn(f64) -> [f64; N],
    limit: &dyn Fn(f64, Side) -> [f64; N],
) -> Polyline<N> {
    breaks.retain(|x| x.is_finite());
    for x in &mut breaks {
        *x = x.clamp(span[0], span[1]);
    }
    breaks.extend(span);
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();

    let mut points = Vec::new();
    let mut sampled = false;
    let last = breaks.len() - 1;
    for (i, &x) in breaks.iter().enumerate() {
        if i == 0 && outer_ends {
            points.push((x, limit(x, Side::Left)));
        }
        if i > 0 {
            let a = breaks[i - 1];
            let left = limit(x, Side::Left);
            if curved(a, x) {
                sampled = true;
                let start = limit(a, Side::Right);
                bisect(a, start, x, left, at, 0, &mut points);
            }
            points.push((x, left));
        }
        if i < last || outer_ends {
            let right = limit(x, Side::Right);
            let step = points
                .last()
                .is_none_or(|(px, pv): &(f64, [f64; N])| *px != x || differs(pv, &right));
            if step {
                points.push((x, right));
            }
        }
    }
    let max_error = if sampled { measure(&points, at) } else { 0.0 };
    Polyline {
        points,
        max_error,
        sampled,
    }
}

fn differs<const N: usize>(a: &[f64; N], b: &[f64; N]) -> bool {
    a.iter().zip(b).any(|(p, q)| (p - q).abs() > STEP_EPS)
}

fn lerp<const N: usize>(fa: &[f64; N], fb: &[f64; N], t: f64) -> [f64; N] {
    std::array::from_fn(|c| fa[c] + t * (fb[c] - fa[c]))
}

fn error<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// Pushes the interior points of (a, b) that bring linear interpolation within [`TOLERANCE`]
/// (checked at 7 points of every piece).
fn bisect<const N: usize>(
    a: f64,
    fa: [f64; N],
    b: f64,
    fb: [f64; N],
    at: &dyn Fn(f64) -> [f64; N],
    depth: u32,
    out: &mut Vec<(f64, [f64; N])>,
) {
    if depth >= MAX_DEPTH {
        return;
    }
    let m = 0.5 * (a + b);
    // No room left between the ends (a few ulps apart): stop rather than sample an end.
    if !(a < m && m < b) {
        return;
    }
    let fm = at(m);
    let worst = (1..8)
        .map(|k| {
            let t = f64::from(k) / 8.0;
            let f = if k == 4 { fm } else { at(a + t * (b - a)) };
            error(&f, &lerp(&fa, &fb, t))
        })
        .fold(0.0, f64::max);
    if worst <= TOLERANCE {
        return;
    }
    bisect(a, fa, m, fm, at, depth + 1, out);
    out.push((m, fm));
    bisect(m, fm, b, fb, at, depth + 1, out);
}

/// The largest difference between the points' linear interpolation and `at`, at 8 positions
/// inside every piece (between the ones bisection checked).
fn measure<const N: usize>(points: &[(f64, [f64; N])], at: &dyn Fn(f64) -> [f64; N]) -> f64 {
    points
        .windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .flat_map(|w| {
            (0..8).map(move |k| {
                let t = (f64::from(k) + 0.5) / 8.0;
                let x = w[0].0 + t * (w[1].0 - w[0].0);
                error(&at(x), &lerp(&w[0].1, &w[1].1, t))
            })
        })
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// The TF's curves.

/// The one-sided values of a node list at `x`: at a position several nodes share, the first
/// node's value from the left and the last one's from the right; elsewhere `None`.
fn node_limit<T>(nodes: &[T], x: f64, key: impl Fn(&T) -> f64, side: Side) -> Option<&T> {
    let first = nodes.partition_point(|n| key(n) < x);
    let end = nodes.partition_point(|n| key(n) <= x);
    if first == end {
        return None;
    }
    match side {
        Side::Left => nodes.get(first),
        Side::Right => nodes.get(end - 1),
    }
}

/// The opacity just beside `x`: the nodes' one-sided value where nodes sit at `x`, and the
/// Gaussians an ulp inside or outside where `x` is one's edge (the bump steps there).
#[expect(
    clippy::float_cmp,
    reason = "an edge is a break point copied from the Gaussian, so it is equal exactly"
)]
pub(super) fn opacity_side(tf: &Tf1d, x: f64, side: Side) -> f64 {
    let on_edge = tf
        .gaussians
        .iter()
        .any(|g| x == g.position - g.width || x == g.position + g.width);
    let node = node_limit(&tf.opacity, x, |n| n.x, side);
    if node.is_none() && !on_edge {
        return tf.opacity_at(x);
    }
    let node = node.map_or_else(|| crate::tf::opacity::opacity_at(&tf.opacity, x), |n| n.a);
    let beside = match (on_edge, side) {
        (false, _) => x,
        (true, Side::Left) => x.next_down(),
        (true, Side::Right) => x.next_up(),
    };
    let bumps: f64 = tf.gaussians.iter().map(|g| g.opacity_at(beside)).sum();
    (node + bumps).clamp(0.0, 1.0)
}

/// The colour just beside `x`.
pub(super) fn color_limit(tf: &Tf1d, x: f64, side: Side) -> [f64; 3] {
    match node_limit(&tf.colors, x, |n| n.x, side) {
        Some(node) => node.rgb,
        None => tf.color_at(x),
    }
}

/// Where the opacity may kink or step: its nodes and the Gaussians' edges and peaks.
fn opacity_breaks(tf: &Tf1d) -> Vec<f64> {
    let nodes = tf.opacity.iter().map(|n| n.x);
    let gaussians = tf
        .gaussians
        .iter()
        .flat_map(|g| [g.position - g.width, g.position, g.position + g.width]);
    nodes.chain(gaussians).collect()
}

/// Whether the opacity between neighbouring break points `a` < `b` is not a straight line: a
/// Gaussian covers it, or (when `shapes` is false) the node interval holding it is shaped.
fn opacity_curved(tf: &Tf1d, a: f64, b: f64, shapes: bool) -> bool {
    let bump = tf
        .gaussians
        .iter()
        .any(|g| g.width > 0.0 && g.position - g.width < b && g.position + g.width > a);
    if bump {
        return true;
    }
    if shapes {
        return false;
    }
    let idx = tf.opacity.partition_point(|n| n.x <= a);
    idx > 0 && idx < tf.opacity.len() && !is_linear(&tf.opacity[idx - 1])
}

/// Whether a node starts a straight piece (midpoint ½, sharpness 0).
fn is_linear(node: &OpacityNode) -> bool {
    node.sharpness == 0.0 && (node.midpoint - 0.5).abs() < 1e-12
}

/// Whether colours between neighbouring break points `a` < `b` are not a straight line in RGB.
fn color_curved(tf: &Tf1d, a: f64, b: f64) -> bool {
    tf.color_space != ColorSpace::Rgb
        && tf.colors.first().is_some_and(|n| n.x <= a)
        && tf.colors.last().is_some_and(|n| n.x >= b)
}

/// The opacity as points with neither Gaussians nor shapes (`shapes` false) — or with shapes
/// kept as nodes where the format holds them and no Gaussian is present.
pub(super) fn opacity_polyline(framed: &Framed, shapes: bool) -> Polyline<1> {
    let tf = &framed.tf;
    polyline(
        framed.span,
        framed.outer_ends,
        opacity_breaks(tf),
        &|a, b| opacity_curved(tf, a, b, shapes),
        &|x| [tf.opacity_at(x)],
        &|x, side| [opacity_side(tf, x, side)],
    )
}

/// The colours as RGB points (linear interpolation in RGB).
pub(super) fn color_polyline(framed: &Framed) -> Polyline<3> {
    let tf = &framed.tf;
    polyline(
        framed.span,
        framed.outer_ends,
        tf.colors.iter().map(|n| n.x).collect(),
        &|a, b| color_curved(tf, a, b),
        &|x| tf.color_at(x),
        &|x, side| color_limit(tf, x, side),
    )
}

/// Colour and opacity as RGBA points at shared positions, linear in RGBA between them (Voreen's
/// keys, Inviwo's points).
pub(super) fn rgba_polyline(framed: &Framed) -> Polyline<4> {
    let tf = &framed.tf;
    let mut breaks = opacity_breaks(tf);
    breaks.extend(tf.colors.iter().map(|n| n.x));
    polyline(
        framed.span,
        framed.outer_ends,
        breaks,
        &|a, b| opacity_curved(tf, a, b, false) || color_curved(tf, a, b),
        &|x| tf.rgba_at(x),
        &|x, side| {
            let [r, g, b] = color_limit(tf, x, side);
            [r, g, b, opacity_side(tf, x, side)]
        },
    )
}

/// An RGBA key: position, value from the left, and a different value from the right at a step.
pub(super) struct Key {
    /// Position.
    pub x: f64,
    /// Value (the left one at a step).
    pub left: [f64; 4],
    /// The value from the right, where the curve steps at `x`.
    pub right: Option<[f64; 4]>,
}

/// The points of an RGBA polyline as keys: points sharing a position become one split key.
#[expect(
    clippy::float_cmp,
    reason = "a step is two points at exactly one position"
)]
pub(super) fn keys(points: &[(f64, [f64; 4])]) -> Vec<Key> {
    let mut keys: Vec<Key> = Vec::with_capacity(points.len());
    for &(x, v) in points {
        match keys.last_mut() {
            Some(key) if key.x == x => key.right = Some(v),
            _ => keys.push(Key {
                x,
                left: v,
                right: None,
            }),
        }
    }
    keys
}

/// `nodes` with a node at each end of `span` holding the end value, so that the list spans it.
pub(super) fn extend_colors(nodes: &[ColorNode], span: [f64; 2]) -> Vec<ColorNode> {
    let (Some(first), Some(last)) = (nodes.first(), nodes.last()) else {
        // No colour nodes: voltf draws black (as vtkColorTransferFunction does).
        return span
            .iter()
            .map(|&x| ColorNode { x, rgb: [0.0; 3] })
            .collect();
    };
    let mut out = Vec::with_capacity(nodes.len() + 2);
    if first.x > span[0] {
        out.push(ColorNode {
            x: span[0],
            rgb: first.rgb,
        });
    }
    out.extend_from_slice(nodes);
    if last.x < span[1] {
        out.push(ColorNode {
            x: span[1],
            rgb: last.rgb,
        });
    }
    out
}

/// `nodes` with a node at each end of `span` holding the end value (a flat, linear piece).
pub(super) fn extend_opacity(nodes: &[OpacityNode], span: [f64; 2]) -> Vec<OpacityNode> {
    let (Some(first), Some(last)) = (nodes.first(), nodes.last()) else {
        return span.iter().map(|&x| OpacityNode::linear(x, 0.0)).collect();
    };
    let mut out = Vec::with_capacity(nodes.len() + 2);
    if first.x > span[0] {
        out.push(OpacityNode::linear(span[0], first.a));
    }
    out.extend_from_slice(nodes);
    if last.x < span[1] {
        out.push(OpacityNode::linear(span[1], last.a));
    }
    out
}

/// The note for an RGBA polyline that had to be sampled (Voreen, Inviwo: linear RGBA only).
pub(super) fn rgba_note(tf: &Tf1d, line: &Polyline<4>, format: &str) -> Option<String> {
    if !line.sampled {
        return None;
    }
    let mut why = Vec::new();
    if !tf.gaussians.is_empty() {
        why.push("Gaussians".to_owned());
    }
    if tf.opacity.iter().any(|n| !is_linear(n)) {
        why.push("opacity midpoint/sharpness".to_owned());
    }
    if tf.color_space != ColorSpace::Rgb {
        why.push(format!("{} colour interpolation", tf.color_space.label()));
    }
    Some(sampled_note(
        "the TF",
        &format!("{format} holds no {}", why.join(", no ")),
        line.points.len(),
        line.max_error,
    ))
}

/// The sentence an exporter adds when a curve had to be sampled.
pub(super) fn sampled_note(what: &str, why: &str, points: usize, max_error: f64) -> String {
    format!(
        "{what} is sampled into {points} linear points ({why}); largest difference from voltf's \
         curve {max_error:.1e}"
    )
}
