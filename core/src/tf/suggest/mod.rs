//! Transfer functions suggested by the data (Kindlmann & Durkin 1998; Engel & Ertl, EG 2002
//! STAR, §6): a boundary-emphasis opacity over the value axis from the position function of
//! [`BoundaryStats`], and one Kniss triangle widget per strong boundary it finds for the 2D TF,
//! sized to its arc (the boundaries themselves are found and ranked in `boundaries.rs`).

mod boundaries;

pub use boundaries::{
    Boundary, CENTRE_FRACTION, MATERIAL_SHARE, MERGE_CONTRAST_FRACTION, MERGE_GRADIENT_RATIO,
    MIN_BOUNDARY_FRACTION, MIN_BOUNDARY_VOXELS, MIN_CELL_VOXELS, PEAK_GRADIENT_BINS,
    PEAK_VALUE_BINS, SPLIT_FRACTION, STRONG_FRACTION, boundaries,
};

use crate::histogram::boundary::BoundaryStats;
use crate::tf::{OpacityNode, Widget2d};

/// How far, in opacity, [`suggested_opacity`]'s nodes may leave the emphasis at a bin centre
/// it drops: the curve keeps its shape with a handful of nodes per boundary instead of one per
/// bin.
pub const NODE_TOLERANCE: f64 = 0.01;

/// The boundary-emphasis opacity as TF nodes: for each strong one of [`boundaries`] a tent of `height`
/// at its centre falling to 0 at ±`width_world` (its `span`) — Kindlmann & Durkin's b(p) with
/// the position taken per boundary, linearised at its centre, since the 1D p(v) mixes the
/// boundaries whose value spans overlap — the largest tent at each bin centre, thinned greedily
/// (a node goes when the line between its kept neighbours passes within [`NODE_TOLERANCE`] of
/// every bin centre it spans), the first and last bin always kept. Bins where the 1D statistics
/// see no boundary ([`BoundaryStats::position`] is `None`: their mean gradient is a
/// material's) stay clear, so a boundary whose values pass a material's does not colour it: each
/// tent covers only the run of boundary bins around its centre (what lies past a material
/// would be a stray shoulder, not this boundary), and a boundary whose centre bin is a
/// material's gets none (the value axis alone cannot show it: the 2D TF can).
pub fn suggested_opacity(stats: &BoundaryStats, width_world: f64, height: f64) -> Vec<OpacityNode> {
    let found: Vec<Boundary> = boundaries(stats, width_world, height)
        .into_iter()
        .filter(|b| b.strong)
        .collect();
    let centres = stats.centres();
    let open: Vec<bool> = stats.position().iter().map(Option::is_some).collect();
    let [lo, hi] = stats.value_range;
    let mut alpha = vec![0.0_f64; centres.len()];
    for b in &found {
        let w = 0.5 * (b.span[1] - b.span[0]);
        let bin = ((b.value - lo) / (hi - lo) * centres.len() as f64).floor();
        if w <= 0.0 || !(0.0..centres.len() as f64).contains(&bin) || !open[bin as usize] {
            continue;
        }
        let bin = bin as usize;
        let run_start = (0..=bin)
            .rev()
            .take_while(|&k| open[k])
            .last()
            .unwrap_or(bin);
        let run_end = (bin..centres.len())
            .take_while(|&k| open[k])
            .last()
            .unwrap_or(bin);
        for k in run_start..=run_end {
            let a = height * (1.0 - (centres[k] - b.value).abs() / w).max(0.0);
            alpha[k] = alpha[k].max(a);
        }
    }
    thinned(&centres, &alpha)
}

fn thinned(centres: &[f64], alpha: &[f64]) -> Vec<OpacityNode> {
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

/// One Kniss triangle per strong boundary ([`Boundary::strong`]), in distinct colours, sized to its arc: apex at the
/// boundary's centre value on |∇| = 0, so that it takes the voxels within about σ of the
/// boundary's centre at every gradient (near the centre a voxel at distance x has value
/// v_c + |∇f|·x); its top edge at the top of the arc's voxels, where it spans the boundary's
/// value spread (±σ·|∇f| at the arc's peak gradient, scaled to the top edge), and nothing below
/// the arc's gradient at ±σ (Kniss's shift: a material's noise lies there), with `opacity`.
pub fn suggested_widgets(boundaries: &[Boundary], opacity: f64) -> Vec<Widget2d> {
    boundaries
        .iter()
        .filter(|b| b.strong)
        .enumerate()
        .map(|(i, b)| {
            let [bottom, top] = b.gradient_range;
            let spread = 0.5 * (b.span[1] - b.span[0]).max(f64::MIN_POSITIVE);
            let half_width = spread * top / b.gradient_peak.max(f64::MIN_POSITIVE);
            let mut widget = Widget2d::new(crate::tf::WidgetShape::Triangle {
                value: b.value,
                gradient_top: top,
                half_width,
                gradient_bottom: bottom.min(top),
            })
            .with_color(WIDGET_COLORS[i % WIDGET_COLORS.len()]);
            widget.opacity = opacity;
            widget
        })
        .collect()
}
