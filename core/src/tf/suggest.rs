//! Transfer functions suggested by the data (Kindlmann & Durkin 1998; Engel & Ertl, EG 2002
//! STAR, §6): a boundary-emphasis opacity over the value axis from the position function of
//! [`BoundaryStats`], and one Kniss triangle widget per boundary it finds for the 2D TF.

use crate::histogram::boundary::{BoundaryStats, MIN_BOUNDARY_GRADIENT};
use crate::tf::{OpacityNode, Widget2d};

/// A (value, |∇|) cell lies at a boundary's centre when its position |p| = σ²·|h|/g is at most
/// this fraction of σ.
pub const CENTRE_FRACTION: f64 = 0.3;
/// Cells with fewer voxels are left out (noise).
pub const MIN_CELL_VOXELS: u64 = 2;
/// A boundary needs at least this fraction of the volume's voxels at its centre...
pub const MIN_BOUNDARY_FRACTION: f64 = 2e-5;
/// ... and at least this many (fragments at a boundary's fringe are smaller).
pub const MIN_BOUNDARY_VOXELS: u64 = 32;

/// One boundary the statistics show: a connected set of (value, |∇|) cells near the centre of
/// an arc of the 2D histogram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// The boundary's centre value: the voxel-weighted mean value of its centre cells.
    pub value: f64,
    /// The values within the tent's width of the centre: ± the centre's gradient × the width
    /// (near its centre a boundary's value changes by |∇f| per world unit).
    pub span: [f64; 2],
    /// The largest gradient magnitude at the centre (the top of its arc), data units per world
    /// unit.
    pub gradient_peak: f64,
    /// Voxels in the centre cells.
    pub voxels: u64,
}

/// How far, in opacity, [`suggested_opacity`]'s nodes may leave the emphasis at a bin centre
/// it drops: the curve keeps its shape with a handful of nodes per boundary instead of one per
/// bin.
pub const NODE_TOLERANCE: f64 = 0.01;

/// The boundary-emphasis opacity as TF nodes: for each of [`boundaries`] a tent of `height`
/// at its centre falling to 0 at ±`width_world` (its `span`) — Kindlmann & Durkin's b(p) with
/// the position taken per boundary, linearised at its centre, since the 1D p(v) mixes the
/// boundaries whose value spans overlap — the largest tent at each bin centre, thinned greedily
/// (a node goes when the line between its kept neighbours passes within [`NODE_TOLERANCE`] of
/// every bin centre it spans), the first and last bin always kept. Bins where the 1D statistics
/// see no boundary ([`BoundaryStats::position`] is `None`: their mean gradient is a
/// material's) stay clear, so a boundary whose values pass a material's does not colour it.
pub fn suggested_opacity(stats: &BoundaryStats, width_world: f64, height: f64) -> Vec<OpacityNode> {
    let found = boundaries(stats, width_world, height);
    let centres = stats.centres();
    let position = stats.position();
    let alpha: Vec<f64> = centres
        .iter()
        .zip(&position)
        .map(|(&v, p)| {
            if p.is_none() {
                // Mostly homogeneous material: clear, whatever boundary passes its value.
                return 0.0;
            }
            found
                .iter()
                .map(|b| {
                    let w = 0.5 * (b.span[1] - b.span[0]);
                    if w > 0.0 {
                        height * (1.0 - (v - b.value).abs() / w).max(0.0)
                    } else {
                        0.0
                    }
                })
                .fold(0.0, f64::max)
        })
        .collect();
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

/// The boundaries, in value order: the connected sets (±2 value bins, ±1 gradient bin) of
/// (value, |∇|) cells with at least [`MIN_CELL_VOXELS`] voxels, a gradient of at least
/// [`MIN_BOUNDARY_GRADIENT`] of the largest, and |p| ≤ [`CENTRE_FRACTION`]·σ — the tops of the
/// 2D histogram's arcs, kept apart by their gradient where their values overlap — holding at
/// least [`MIN_BOUNDARY_FRACTION`] of the voxels and [`MIN_BOUNDARY_VOXELS`]. `width_world`
/// sets each one's span; `height` is unused here (kept for symmetry with
/// [`suggested_opacity`]).
pub fn boundaries(stats: &BoundaryStats, width_world: f64, _height: f64) -> Vec<Boundary> {
    let cells = &stats.cells;
    let nv = stats.bins();
    let ng = cells.gradient_bins;
    let sigma = stats.sigma();
    if nv == 0 || ng == 0 || sigma <= 0.0 || cells.gradient_max <= 0.0 {
        return Vec::new();
    }
    let dg = cells.gradient_max / ng as f64;
    let g_of = |j: usize| (j as f64 + 0.5) * dg;
    let top = (0..ng)
        .rev()
        .find(|&j| (0..nv).any(|i| cells.counts[i + nv * j] >= MIN_CELL_VOXELS))
        .map_or(0.0, g_of);
    let centre = |i: usize, j: usize| {
        let k = i + nv * j;
        let g = g_of(j);
        cells.counts[k] >= MIN_CELL_VOXELS
            && g >= MIN_BOUNDARY_GRADIENT * top
            && sigma * sigma * cells.h[k].abs() / g <= CENTRE_FRACTION * sigma
    };
    let mask: Vec<bool> = (0..nv * ng).map(|k| centre(k % nv, k / nv)).collect();
    let total: u64 = stats.counts.iter().sum();
    let values = stats.centres();
    let mut seen = vec![false; nv * ng];
    let mut out = Vec::new();
    for start in 0..nv * ng {
        if !mask[start] || seen[start] {
            continue;
        }
        // One connected set, by a flood fill.
        seen[start] = true;
        let mut stack = vec![start];
        let (mut voxels, mut weighted, mut peak) = (0_u64, 0.0, 0.0_f64);
        while let Some(k) = stack.pop() {
            let (i, j) = (k % nv, k / nv);
            let c = cells.counts[k];
            voxels += c;
            weighted += c as f64 * values[i];
            peak = peak.max(g_of(j));
            for (di, dj) in NEIGHBOURS {
                let (Some(ni), Some(nj)) = (i.checked_add_signed(di), j.checked_add_signed(dj))
                else {
                    continue;
                };
                if ni < nv && nj < ng {
                    let n = ni + nv * nj;
                    if mask[n] && !seen[n] {
                        seen[n] = true;
                        stack.push(n);
                    }
                }
            }
        }
        if voxels < MIN_BOUNDARY_VOXELS || (voxels as f64) < MIN_BOUNDARY_FRACTION * total as f64 {
            continue;
        }
        let value = weighted / voxels as f64;
        let half = peak * width_world;
        out.push(Boundary {
            value,
            span: [value - half, value + half],
            gradient_peak: peak,
            voxels,
        });
    }
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    out
}

/// The cells a centre cell connects to: ±2 value bins (a sparse boundary leaves single value
/// bins empty) and ±1 gradient bin.
const NEIGHBOURS: [(isize, isize); 14] = [
    (-2, -1),
    (-1, -1),
    (0, -1),
    (1, -1),
    (2, -1),
    (-2, 0),
    (-1, 0),
    (1, 0),
    (2, 0),
    (-2, 1),
    (-1, 1),
    (0, 1),
    (1, 1),
    (2, 1),
];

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
/// on |∇| = 0, its top edge a fifth above the arc's peak gradient, half as wide as the
/// boundary's span, with `opacity`.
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
