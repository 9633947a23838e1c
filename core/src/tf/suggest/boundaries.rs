//! Finding the boundaries in [`BoundaryStats`]' (value, |∇|) cells.
//!
//! Two steps. First the tops of the 2D histogram's arcs: connected sets of cells whose position
//! p = −σ²h/g is near 0 (Kindlmann & Durkin 1998). Two boundaries that share a material (a thin
//! shell: tissue–bone and bone–organ) have tops that touch, so each set is then split by where
//! its cells say their boundary's centre is: under the model the position function rests on — a
//! step from v₁ to v₂ blurred by a Gaussian of width σ, v = v_c + Δ·(Φ(x/σ) − ½) and
//! g = Δ/(σ√2π)·e^(−x²/2σ²) at signed distance x = p from the centre — a cell of value v,
//! gradient g and position p belongs to the boundary with centre value
//! v_c = v − Δ·(Φ(p/σ) − ½) and peak gradient g_c = g·e^(p²/2σ²), Δ = g_c·σ√2π. Each cell votes
//! with its voxels for (v_c, g_c) (a Hough transform, like the LH histogram's (F_L, F_H) of
//! Šereda et al. 2006 but from local derivatives); a boundary is a peak of the votes.

use crate::histogram::boundary::{BoundaryStats, MIN_BOUNDARY_GRADIENT};

/// A (value, |∇|) cell lies at a boundary's centre when its position |p| = σ²·|h|/g is at most
/// this fraction of σ.
pub const CENTRE_FRACTION: f64 = 0.3;
/// Cells with fewer voxels are left out (noise).
pub const MIN_CELL_VOXELS: u64 = 2;
/// A boundary needs at least this fraction of the volume's voxels at its centre...
pub const MIN_BOUNDARY_FRACTION: f64 = 2e-5;
/// ... and at least this many (fragments at a boundary's fringe are smaller).
pub const MIN_BOUNDARY_VOXELS: u64 = 32;
/// A peak of the votes takes the votes within this many value bins of its heaviest cell...
pub const PEAK_VALUE_BINS: usize = 5;
/// ... and within this many of the vote grid's gradient bins (as many as the cells', over
/// [0, e^(CENTRE_FRACTION²/2)·|∇|max], the largest g_c a centre cell can vote for).
pub const PEAK_GRADIENT_BINS: usize = 6;
/// A set of centre cells splits into one boundary per vote peak holding at least this fraction
/// of its heaviest peak's voxels; lighter peaks are left out (a boundary's votes scatter where
/// thick slices or a small radius bend the model).
pub const SPLIT_FRACTION: f64 = 0.25;

/// One boundary the statistics show: a peak of the centre votes of a connected set of
/// (value, |∇|) cells near the top of an arc of the 2D histogram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// The boundary's centre value: the voxel-weighted mean of its cells' votes v_c.
    pub value: f64,
    /// The values within the tent's width of the centre: ± the centre's gradient × the width
    /// (near its centre a boundary's value changes by |∇f| per world unit).
    pub span: [f64; 2],
    /// The gradient magnitude at the centre (the top of its arc): the voxel-weighted mean of
    /// its votes g_c, data units per world unit.
    pub gradient_peak: f64,
    /// Voxels in the centre cells that voted for it.
    pub voxels: u64,
}

/// The boundaries, in value order: the connected sets (±2 value bins, ±1 gradient bin) of
/// (value, |∇|) cells with at least [`MIN_CELL_VOXELS`] voxels, a gradient of at least
/// [`MIN_BOUNDARY_GRADIENT`] of the largest, and |p| ≤ [`CENTRE_FRACTION`]·σ — the tops of the
/// 2D histogram's arcs, kept apart by their gradient where their values overlap — holding at
/// least [`MIN_BOUNDARY_FRACTION`] of the voxels and [`MIN_BOUNDARY_VOXELS`]; each split by the
/// peaks of its cells' votes for their boundary's centre (see the module docs and
/// [`SPLIT_FRACTION`]). `width_world` sets each one's span; `height` is unused here (kept for
/// symmetry with [`super::suggested_opacity`]).
pub fn boundaries(stats: &BoundaryStats, width_world: f64, _height: f64) -> Vec<Boundary> {
    let Some(grid) = Grid::new(stats) else {
        return Vec::new();
    };
    let total: u64 = stats.counts.iter().sum();
    let mut votes = Votes::new(stats.bins(), grid.ng);
    let mut out = Vec::new();
    for set in grid.centre_sets() {
        let voxels: u64 = set.iter().map(|&k| stats.cells.counts[k]).sum();
        if voxels < MIN_BOUNDARY_VOXELS || (voxels as f64) < MIN_BOUNDARY_FRACTION * total as f64 {
            continue;
        }
        votes.clear();
        for &k in &set {
            if let Some((v_c, g_c)) = grid.vote(k) {
                votes.add(stats, v_c, g_c, grid.vote_dg, stats.cells.counts[k]);
            }
        }
        for peak in votes.peaks() {
            let half = peak.gradient * width_world;
            out.push(Boundary {
                value: peak.value,
                span: [peak.value - half, peak.value + half],
                gradient_peak: peak.gradient,
                voxels: peak.voxels,
            });
        }
    }
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    out
}

/// The cells' axes and the centre criterion.
struct Grid<'a> {
    stats: &'a BoundaryStats,
    sigma: f64,
    /// Value bins, gradient bins.
    nv: usize,
    ng: usize,
    /// Gradient bin width of the cells and of the vote grid, data units per world unit.
    dg: f64,
    vote_dg: f64,
    /// Centre cells.
    mask: Vec<bool>,
}

impl<'a> Grid<'a> {
    fn new(stats: &'a BoundaryStats) -> Option<Self> {
        let cells = &stats.cells;
        let (nv, ng) = (stats.bins(), cells.gradient_bins);
        let sigma = stats.sigma();
        if nv == 0 || ng == 0 || sigma <= 0.0 || cells.gradient_max <= 0.0 {
            return None;
        }
        let dg = cells.gradient_max / ng as f64;
        let vote_dg = dg * (0.5 * CENTRE_FRACTION * CENTRE_FRACTION).exp();
        let mut grid = Self {
            stats,
            sigma,
            nv,
            ng,
            dg,
            vote_dg,
            mask: Vec::new(),
        };
        let top = (0..ng)
            .rev()
            .find(|&j| (0..nv).any(|i| cells.counts[i + nv * j] >= MIN_CELL_VOXELS))
            .map_or(0.0, |j| grid.g_of(j));
        grid.mask = (0..nv * ng)
            .map(|k| {
                let g = grid.g_of(k / nv);
                cells.counts[k] >= MIN_CELL_VOXELS
                    && g >= MIN_BOUNDARY_GRADIENT * top
                    && sigma * sigma * cells.h[k].abs() / g <= CENTRE_FRACTION * sigma
            })
            .collect();
        Some(grid)
    }

    /// The gradient at the centre of gradient bin `j`.
    fn g_of(&self, j: usize) -> f64 {
        (j as f64 + 0.5) * self.dg
    }

    /// The connected sets of centre cells (cell indices), by flood fill.
    fn centre_sets(&self) -> Vec<Vec<usize>> {
        let (nv, ng) = (self.nv, self.ng);
        let mut seen = vec![false; nv * ng];
        let mut sets = Vec::new();
        for start in 0..nv * ng {
            if !self.mask[start] || seen[start] {
                continue;
            }
            seen[start] = true;
            let mut stack = vec![start];
            let mut set = Vec::new();
            while let Some(k) = stack.pop() {
                set.push(k);
                let (i, j) = (k % nv, k / nv);
                for (di, dj) in NEIGHBOURS {
                    let (Some(ni), Some(nj)) = (i.checked_add_signed(di), j.checked_add_signed(dj))
                    else {
                        continue;
                    };
                    if ni < nv && nj < ng {
                        let n = ni + nv * nj;
                        if self.mask[n] && !seen[n] {
                            seen[n] = true;
                            stack.push(n);
                        }
                    }
                }
            }
            sets.push(set);
        }
        sets
    }

    /// Cell `k`'s vote: its boundary's centre value and peak gradient (module docs).
    fn vote(&self, k: usize) -> Option<(f64, f64)> {
        let sigma = self.sigma;
        let g = self.g_of(k / self.nv);
        let [lo, hi] = self.stats.value_range;
        let v = lo + (hi - lo) * ((k % self.nv) as f64 + 0.5) / self.nv as f64;
        let x = -sigma * sigma * self.stats.cells.h[k] / g;
        let g_c = g * (0.5 * (x / sigma).powi(2)).exp();
        let delta = g_c * sigma * (2.0 * std::f64::consts::PI).sqrt();
        let v_c = v - delta * (phi(x / sigma) - 0.5);
        (v_c.is_finite() && g_c.is_finite()).then_some((v_c, g_c))
    }
}

/// The standard normal distribution function.
fn phi(x: f64) -> f64 {
    0.5 * (1.0 + libm::erf(x / std::f64::consts::SQRT_2))
}

/// Votes of one set: voxels and sums of v_c and g_c per (value bin, vote gradient bin).
struct Votes {
    nv: usize,
    ng: usize,
    mass: Vec<u64>,
    sum_v: Vec<f64>,
    sum_g: Vec<f64>,
}

/// One peak of the votes.
struct Peak {
    value: f64,
    gradient: f64,
    voxels: u64,
}

impl Votes {
    fn new(nv: usize, ng: usize) -> Self {
        Self {
            nv,
            ng,
            mass: vec![0; nv * ng],
            sum_v: vec![0.0; nv * ng],
            sum_g: vec![0.0; nv * ng],
        }
    }

    fn clear(&mut self) {
        self.mass.fill(0);
        self.sum_v.fill(0.0);
        self.sum_g.fill(0.0);
    }

    /// The votes summed over each cell's 3 × 3 neighbourhood.
    fn smoothed(&self) -> Vec<u64> {
        let (nv, ng) = (self.nv, self.ng);
        (0..nv * ng)
            .map(|k| {
                let (i, j) = (k % nv, k / nv);
                let mut sum = 0;
                for jj in j.saturating_sub(1)..(j + 2).min(ng) {
                    for ii in i.saturating_sub(1)..(i + 2).min(nv) {
                        sum += self.mass[ii + nv * jj];
                    }
                }
                sum
            })
            .collect()
    }

    /// Adds `voxels` votes for (v_c, g_c); votes outside the value range are dropped.
    fn add(&mut self, stats: &BoundaryStats, v_c: f64, g_c: f64, dg: f64, voxels: u64) {
        let [lo, hi] = stats.value_range;
        let i = ((v_c - lo) / (hi - lo) * self.nv as f64).floor();
        let j = (g_c / dg).floor();
        if !(0.0..self.nv as f64).contains(&i) || !(0.0..self.ng as f64).contains(&j) {
            return;
        }
        let k = i as usize + self.nv * j as usize;
        self.mass[k] += voxels;
        self.sum_v[k] += voxels as f64 * v_c;
        self.sum_g[k] += voxels as f64 * g_c;
    }

    /// Greedy peaks: the heaviest cell takes the votes in its window (±[`PEAK_VALUE_BINS`],
    /// ±[`PEAK_GRADIENT_BINS`]), then the next heaviest left; peaks lighter than
    /// [`SPLIT_FRACTION`] of the first, or than [`MIN_BOUNDARY_VOXELS`], are scatter.
    fn peaks(&mut self) -> Vec<Peak> {
        let smoothed = self.smoothed();
        let mut taken = vec![false; self.mass.len()];
        let mut windows: Vec<(u64, f64, f64)> = Vec::new();
        // The densest cell left, by its 3 × 3 neighbourhood's votes.
        while let Some((heaviest, &density)) = smoothed
            .iter()
            .enumerate()
            .filter(|&(k, _)| !taken[k])
            .max_by_key(|(_, m)| **m)
        {
            if density == 0 {
                break;
            }
            let (i0, j0) = (heaviest % self.nv, heaviest / self.nv);
            let mut window = (0_u64, 0.0, 0.0);
            let mut local_max = true;
            for j in
                j0.saturating_sub(PEAK_GRADIENT_BINS)..(j0 + PEAK_GRADIENT_BINS + 1).min(self.ng)
            {
                for i in i0.saturating_sub(PEAK_VALUE_BINS)..(i0 + PEAK_VALUE_BINS + 1).min(self.nv)
                {
                    let k = i + self.nv * j;
                    // A shoulder of a denser peak taken before is no peak of its own.
                    local_max &= smoothed[k] <= density;
                    if !taken[k] {
                        taken[k] = true;
                        window.0 += self.mass[k];
                        window.1 += self.sum_v[k];
                        window.2 += self.sum_g[k];
                    }
                }
            }
            if local_max && window.0 > 0 {
                windows.push(window);
            }
        }
        let Some(&first) = windows.first() else {
            return Vec::new();
        };
        let threshold = SPLIT_FRACTION * first.0 as f64;
        windows
            .into_iter()
            .filter(|w| w.0 as f64 >= threshold && w.0 >= MIN_BOUNDARY_VOXELS)
            .map(|(voxels, sum_v, sum_g)| Peak {
                value: sum_v / voxels as f64,
                gradient: sum_g / voxels as f64,
                voxels,
            })
            .collect()
    }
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
