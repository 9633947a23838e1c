//! Transfer functions suggested by the data (Kindlmann & Durkin 1998; Engel & Ertl, EG 2002
//! STAR, §6): a boundary-emphasis opacity over the value axis from the position function of
//! [`BoundaryStats`], and one Kniss triangle widget per boundary it finds for the 2D TF.

use crate::histogram::boundary::BoundaryStats;
use crate::tf::{OpacityNode, Widget2d};

/// Bins whose emphasis opacity is below this fraction of the tent's height do not belong to a
/// boundary (they separate the boundaries [`boundaries`] reports).
pub const MIN_BOUNDARY_EMPHASIS: f64 = 0.1;

/// One boundary the statistics show: a run of value bins whose voxels lie within the tent's
/// width of a boundary's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// The value of the run's most emphasised bin (the boundary's centre, p(v) nearest 0).
    pub value: f64,
    /// The values the run spans (outer bin edges).
    pub span: [f64; 2],
    /// The largest mean gradient magnitude in the run (the top of its arc in the 2D histogram),
    /// data units per world unit.
    pub gradient_peak: f64,
}

/// The boundary-emphasis opacity as TF nodes: the tent b(p(v)) of `height` falling to 0 at
/// ±`width_world` from each boundary's centre, at every bin centre where it changes (runs of
/// equal opacity keep their ends only).
pub fn suggested_opacity(stats: &BoundaryStats, width_world: f64, height: f64) -> Vec<OpacityNode> {
    let alpha = stats.emphasis(width_world, height);
    let centres = stats.centres();
    let n = alpha.len();
    (0..n)
        .filter(|&k| {
            // Bit-equal runs (the zeros between boundaries) keep their ends only.
            let same = |j: usize| alpha[j].to_bits() == alpha[k].to_bits();
            let same_before = k > 0 && same(k - 1);
            let same_after = k + 1 < n && same(k + 1);
            !(same_before && same_after)
        })
        .map(|k| OpacityNode::linear(centres[k], alpha[k]))
        .collect()
}

/// The boundaries: maximal runs of bins whose emphasis is at least [`MIN_BOUNDARY_EMPHASIS`]
/// of `height`, in value order.
pub fn boundaries(stats: &BoundaryStats, width_world: f64, height: f64) -> Vec<Boundary> {
    let alpha = stats.emphasis(width_world, height);
    let [lo, hi] = stats.value_range;
    let n = alpha.len();
    let edge = |k: usize| lo + (hi - lo) * k as f64 / n as f64;
    let centres = stats.centres();
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        if alpha[k] < MIN_BOUNDARY_EMPHASIS * height {
            k += 1;
            continue;
        }
        let start = k;
        while k < n && alpha[k] >= MIN_BOUNDARY_EMPHASIS * height {
            k += 1;
        }
        let run = start..k;
        let Some(best) = run.clone().max_by(|&a, &b| alpha[a].total_cmp(&alpha[b])) else {
            continue;
        };
        let gradient_peak = run.clone().map(|j| stats.g[j]).fold(0.0, f64::max);
        out.push(Boundary {
            value: centres[best],
            span: [edge(start), edge(k)],
            gradient_peak,
        });
    }
    out
}

/// Distinct colours for suggested widgets (linear RGB), cycled.
pub const WIDGET_COLORS: [[f64; 3]; 8] = [
    [0.90, 0.30, 0.25],
    [0.25, 0.65, 0.95],
    [0.95, 0.80, 0.25],
    [0.40, 0.85, 0.40],
    [0.80, 0.45, 0.90],
    [0.95, 0.55, 0.20],
    [0.30, 0.85, 0.80],
    [0.95, 0.95, 0.95],
];

/// One Kniss triangle per boundary, in distinct colours: apex at the boundary's centre value
/// on |∇| = 0, its top edge a fifth above the arc's peak gradient, half as wide as the run's
/// value span, with `opacity`.
pub fn suggested_widgets(boundaries: &[Boundary], opacity: f64) -> Vec<Widget2d> {
    boundaries
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let half_width = 0.5 * (b.span[1] - b.span[0]).max(f64::MIN_POSITIVE);
            let mut widget = Widget2d::triangle(b.value, 1.2 * b.gradient_peak, half_width)
                .with_color(WIDGET_COLORS[i % WIDGET_COLORS.len()]);
            widget.opacity = opacity;
            widget
        })
        .collect()
}
