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
//!
//! Then the peaks are sorted out for a real scan (σ is [`BoundaryStats::blur_sigma`]): a peak
//! whose centre value bins are mostly voxels below half its gradient is a material's noise and
//! goes; fragments of one large arc (its votes scatter along it) merge; each boundary is ranked
//! by its voxels × its peak gradient and called strong when that is at least
//! [`STRONG_FRACTION`] of the strongest's; it gets its own σ from its arc's cells.

use crate::histogram::blur::slope_sigma;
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
    /// The values within the tent's width of the centre: ± its peak gradient × the width in
    /// units of its own σ (near its centre a boundary's value changes by |∇f| per world unit).
    pub span: [f64; 2],
    /// The gradient magnitude at the centre (the top of its arc): the voxel-weighted mean of
    /// its votes g_c, data units per world unit.
    pub gradient_peak: f64,
    /// Voxels in the centre cells that voted for it.
    pub voxels: u64,
    /// Its own boundary width σ, world units: [`crate::histogram::blur::slope_sigma`] over the
    /// cells within ±(global σ)·g of its centre, from half to 1.5 × its peak gradient g (the
    /// global σ where they give no estimate).
    pub sigma: f64,
    /// How strongly the data shows it: its voxels × its peak gradient (a boundary many voxels
    /// cross with a steep gradient is what a viewer sees first).
    pub strength: f64,
    /// Whether its strength is at least [`STRONG_FRACTION`] of the strongest's.
    pub strong: bool,
    /// The gradient magnitudes its arc's voxels take in its span's middle half: from the arc's gradient
    /// at ±σ from the centre (e^(−½) of the peak, less a fifth for noise) up to the 95th
    /// percentile of the voxels above that, data units per world unit.
    pub gradient_range: [f64; 2],
}

/// A vote peak whose centre value bins (±1) hold at least this share of voxels below half its
/// peak gradient sits in a material: its "arc" is the material's noise, and it is dropped.
pub const MATERIAL_SHARE: f64 = 0.8;

/// A boundary is strong when its strength is at least this fraction of the strongest's; the
/// others are usually a material's noise or a small structure.
pub const STRONG_FRACTION: f64 = 0.2;
/// Two vote peaks, not both strong, are fragments of one arc (a large-contrast boundary whose
/// votes scatter along it) when their peak gradients are within this ratio...
pub const MERGE_GRADIENT_RATIO: f64 = 0.5;
/// ... and their values closer than this fraction of the arc's contrast Δ = g_c·σ·√(2π) (the
/// mean of the two).
pub const MERGE_CONTRAST_FRACTION: f64 = 0.25;

/// The boundaries, in value order: the connected sets (±2 value bins, ±1 gradient bin) of
/// (value, |∇|) cells with at least [`MIN_CELL_VOXELS`] voxels, a gradient of at least
/// [`MIN_BOUNDARY_GRADIENT`] of the largest, and |p| ≤ [`CENTRE_FRACTION`]·σ — the tops of the
/// 2D histogram's arcs, kept apart by their gradient where their values overlap — holding at
/// least [`MIN_BOUNDARY_FRACTION`] of the voxels and [`MIN_BOUNDARY_VOXELS`]; each split by the
/// peaks of its cells' votes for their boundary's centre (see the module docs and
/// [`SPLIT_FRACTION`]); material noise dropped ([`MATERIAL_SHARE`]), fragments merged
/// ([`MERGE_GRADIENT_RATIO`]), strength and [`Boundary::strong`] set. `width_world` (a width in
/// units of [`BoundaryStats::blur_sigma`]) sets each one's span, scaled by its own σ; `height`
/// is unused here (kept for symmetry with [`super::suggested_opacity`]).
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
            out.push(Boundary {
                value: peak.value,
                span: [peak.value; 2],
                gradient_peak: peak.gradient,
                voxels: peak.voxels,
                sigma: grid.sigma,
                strength: 0.0,
                strong: false,
                gradient_range: [0.0; 2],
            });
        }
    }
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    out.retain(|b| grid.material_share(b) < MATERIAL_SHARE);
    let mut out = merged_fragments(out, grid.sigma);
    let strongest = out.iter().map(|b| b.strength).fold(0.0, f64::max);
    for b in &mut out {
        b.strong = b.strength >= STRONG_FRACTION * strongest;
        // Its own σ from the cells of its arc (within ±σ·g of its centre for the global σ,
        // from half to 1.5 × its peak gradient); its span from that σ.
        let reach = b.gradient_peak * grid.sigma;
        let span = [b.value - reach, b.value + reach];
        let [g_lo, g_hi] = [0.5 * b.gradient_peak, 1.5 * b.gradient_peak];
        let (nv, dg) = (grid.nv, grid.dg);
        let [lo, hi] = stats.value_range;
        let accept = move |k: usize| {
            let v = lo + (hi - lo) * ((k % nv) as f64 + 0.5) / nv as f64;
            let g = ((k / nv) as f64 + 0.5) * dg;
            (span[0]..=span[1]).contains(&v) && (g_lo..=g_hi).contains(&g)
        };
        let own = slope_sigma(stats.cells.view(), stats.value_range, Some(&accept));
        if own > 0.0 {
            b.sigma = own;
        }
        let half = b.gradient_peak * width_world * b.sigma / grid.sigma;
        b.span = [b.value - half, b.value + half];
        b.gradient_range = grid.arc_gradients(b);
    }
    out
}

/// The boundaries (in value order) with the fragments of one arc merged (see
/// [`MERGE_GRADIENT_RATIO`]): values and peak gradients voxel-weighted, voxels summed; each with
/// its strength. Two strong peaks are never merged: two boundaries that share a material (a
/// bone shell between tissue and an organ) lie as close as one arc's fragments.
fn merged_fragments(sorted: Vec<Boundary>, sigma: f64) -> Vec<Boundary> {
    let contrast = |g: f64| g * sigma * (2.0 * std::f64::consts::PI).sqrt();
    let strength = |b: &Boundary| b.voxels as f64 * b.gradient_peak;
    let strongest = sorted.iter().map(strength).fold(0.0, f64::max);
    let strong = |b: &Boundary| strength(b) >= STRONG_FRACTION * strongest;
    let mut out: Vec<(Boundary, bool)> = Vec::with_capacity(sorted.len());
    for b in sorted {
        let b_strong = strong(&b);
        if let Some((last, last_strong)) = out.last_mut() {
            let ratio =
                last.gradient_peak.min(b.gradient_peak) / last.gradient_peak.max(b.gradient_peak);
            let reach = MERGE_CONTRAST_FRACTION
                * 0.5
                * (contrast(last.gradient_peak) + contrast(b.gradient_peak));
            if !(*last_strong && b_strong)
                && ratio >= MERGE_GRADIENT_RATIO
                && b.value - last.value <= reach
            {
                let (wa, wb) = (last.voxels as f64, b.voxels as f64);
                last.value = (wa * last.value + wb * b.value) / (wa + wb);
                last.gradient_peak = (wa * last.gradient_peak + wb * b.gradient_peak) / (wa + wb);
                last.voxels += b.voxels;
                *last_strong |= b_strong;
                continue;
            }
        }
        out.push((b, b_strong));
    }
    out.into_iter()
        .map(|(mut b, _)| {
            b.strength = strength(&b);
            b
        })
        .collect()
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
        let sigma = stats.blur_sigma();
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

    /// The value bin of `v`, clamped.
    fn bin_of(&self, v: f64) -> usize {
        let [lo, hi] = self.stats.value_range;
        (((v - lo) / (hi - lo) * self.nv as f64).floor().max(0.0) as usize).min(self.nv - 1)
    }

    /// The share of the voxels of `b`'s centre value bins (±1) below half its peak gradient.
    fn material_share(&self, b: &Boundary) -> f64 {
        let centre = self.bin_of(b.value);
        let (mut below, mut all) = (0_u64, 0_u64);
        for i in centre.saturating_sub(1)..(centre + 2).min(self.nv) {
            for j in 0..self.ng {
                let n = self.stats.cells.counts[i + self.nv * j];
                all += n;
                if self.g_of(j) < 0.5 * b.gradient_peak {
                    below += n;
                }
            }
        }
        if all == 0 {
            1.0
        } else {
            below as f64 / all as f64
        }
    }

    /// [`Boundary::gradient_range`] over the value bins of `b.span`'s middle half.
    fn arc_gradients(&self, b: &Boundary) -> [f64; 2] {
        let bottom = 0.8 * (-0.5_f64).exp() * b.gradient_peak;
        let quarter = 0.25 * (b.span[1] - b.span[0]);
        let (first, last) = (
            self.bin_of(b.value - quarter),
            self.bin_of(b.value + quarter),
        );
        let rows: Vec<u64> = (0..self.ng)
            .map(|j| {
                if self.g_of(j) < bottom {
                    0
                } else {
                    (first..=last)
                        .map(|i| self.stats.cells.counts[i + self.nv * j])
                        .sum()
                }
            })
            .collect();
        let total: u64 = rows.iter().sum();
        let mut seen = 0;
        let mut top = 1.2 * b.gradient_peak;
        for (j, n) in rows.iter().enumerate() {
            seen += n;
            if total > 0 && seen as f64 >= 0.95 * total as f64 {
                top = (j as f64 + 1.0) * self.dg;
                break;
            }
        }
        [bottom, top.max(1.05 * b.gradient_peak)]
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
