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

/// How far, in opacity, [`suggested_opacity`]'s nodes may leave the emphasis at a bin centre
/// it drops: the curve keeps its shape with a handful of nodes per boundary instead of one per
/// bin.
pub const NODE_TOLERANCE: f64 = 0.01;

/// The boundary-emphasis opacity as TF nodes: the tent b(p(v)) of `height` falling to 0 at
/// ±`width_world` from each boundary's centre, sampled at the bin centres and thinned greedily
/// — a node goes when the line between its kept neighbours passes within [`NODE_TOLERANCE`] of
/// every bin centre it spans — with the first and last bin always kept.
pub fn suggested_opacity(stats: &BoundaryStats, width_world: f64, height: f64) -> Vec<OpacityNode> {
    let alpha = stats.emphasis(width_world, height);
    let centres = stats.centres();
    let n = alpha.len();
    if n == 0 {
        return Vec::new();
    }
    let mut kept = vec![0];
    let mut anchor = 0;
    let mut k = 1;
    while k < n {
        // Extend the segment from the anchor as far as it stays within tolerance.
        let mut end = k;
        while end + 1 < n {
            let next = end + 1;
            let (x0, a0) = (centres[anchor], alpha[anchor]);
            let (x1, a1) = (centres[next], alpha[next]);
            let fits = (anchor + 1..next).all(|j| {
                let t = (centres[j] - x0) / (x1 - x0);
                (a0 + t * (a1 - a0) - alpha[j]).abs() <= NODE_TOLERANCE
            });
            if !fits {
                break;
            }
            end = next;
        }
        kept.push(end);
        anchor = end;
        k = end + 1;
    }
    kept.into_iter()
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
