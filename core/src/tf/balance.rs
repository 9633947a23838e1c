//! Visibility-balanced opacity (Correa & Ma, "Visibility histograms and visibility-driven
//! transfer functions", TVCG 2011): the 1D TF's features, their shares of a frame's visibility
//! histogram, and the TF with each feature's opacity scaled.
//!
//! A **feature** is a maximal run of positive opacity in value order (skin, soft tissue, bone
//! in a three-peak TF). Its **share** is the sum of the visibility histogram's bins it holds
//! (a bin between features counts with the nearest) over the sum of all bins. [`Balance`] scales each feature's opacity
//! heights (node positions, midpoints and colours unchanged) by a factor per feature and updates
//! the factors from measured shares until the shares are proportional to the weights.

use super::Tf1d;

/// Opacities at or below this count as zero when features are delimited.
pub const ZERO_OPACITY: f64 = 1e-6;
/// The shares are balanced when each is within this relative error of its target.
pub const BALANCED_RELATIVE_ERROR: f64 = 0.2;
/// The rounds aim within this relative error of the targets (half the promise, so the result
/// keeps it once written and measured again).
pub const AIM_RELATIVE_ERROR: f64 = 0.5 * BALANCED_RELATIVE_ERROR;
/// The factor update's exponent: each round multiplies a factor by (target / share)^this (the
/// share grows more slowly than the opacity once a feature is dense, faster while it is hidden).
pub const UPDATE_EXPONENT: f64 = 0.8;
/// No factor goes below this (a feature never vanishes).
pub const MIN_FACTOR: f64 = 1e-4;
/// Samples over a feature's range for its largest opacity.
pub const MAX_FACTOR_SAMPLES: usize = 256;

/// One feature: the value range of a run of positive opacity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feature {
    /// From the lower edge of its first positive sample to the upper edge of its last, data
    /// units.
    pub range: [f64; 2],
}

/// The features of `tf` over `range`, from its opacity at the centres of `samples` equal
/// intervals (the visibility histogram's bins, or finer).
pub fn features(tf: &Tf1d, range: [f64; 2], samples: usize) -> Vec<Feature> {
    let [lo, hi] = range;
    if samples == 0 || hi <= lo {
        return Vec::new();
    }
    let width = (hi - lo) / samples as f64;
    let mut out = Vec::new();
    let mut start = None;
    for k in 0..=samples {
        let positive = k < samples && tf.opacity_at(lo + (k as f64 + 0.5) * width) > ZERO_OPACITY;
        match (positive, start) {
            (true, None) => start = Some(k),
            (false, Some(first)) => {
                out.push(Feature {
                    range: [lo + first as f64 * width, lo + k as f64 * width],
                });
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Each feature's share of `visibility` (bins over `range`): the bins it holds over all bins,
/// a bin counting with the feature that holds its centre, else the nearest (a ramp's samples
/// spill into the bins beside it), so the shares add up to 1; zeros when the frame shows
/// nothing.
pub fn shares(features: &[Feature], visibility: &[f64], range: [f64; 2]) -> Vec<f64> {
    let total: f64 = visibility.iter().sum();
    let [lo, hi] = range;
    let width = (hi - lo) / visibility.len().max(1) as f64;
    let mut sums = vec![0.0; features.len()];
    for (k, v) in visibility.iter().enumerate() {
        if let Some(i) = owner(features, lo + (k as f64 + 0.5) * width) {
            sums[i] += v;
        }
    }
    sums.into_iter()
        .map(|sum| if total > 0.0 { sum / total } else { 0.0 })
        .collect()
}

/// The feature whose range holds `x`, else the nearest (by distance to its range).
fn owner(features: &[Feature], x: f64) -> Option<usize> {
    let distance = |f: &Feature| (f.range[0] - x).max(x - f.range[1]).max(0.0);
    (0..features.len()).min_by(|&a, &b| distance(&features[a]).total_cmp(&distance(&features[b])))
}

/// `tf` with the opacity of feature `i` scaled by `factors[i]`: every opacity node and
/// Gaussian height of the feature (the nearest feature for one between them) multiplied and
/// clamped to [0, 1]; positions, midpoints, sharpness and colours unchanged.
pub fn scaled(tf: &Tf1d, features: &[Feature], factors: &[f64]) -> Tf1d {
    let mut out = tf.clone();
    for node in &mut out.opacity {
        if node.a > 0.0
            && let Some(i) = owner(features, node.x)
        {
            node.a = (node.a * factors[i]).clamp(0.0, 1.0);
        }
    }
    for g in &mut out.gaussians {
        if let Some(i) = owner(features, g.position) {
            g.height = (g.height * factors[i]).clamp(0.0, 1.0);
        }
    }
    out
}

/// The targets: `weights` normalised to sum 1.
pub fn targets(weights: &[f64]) -> Vec<f64> {
    let sum: f64 = weights.iter().sum();
    weights.iter().map(|w| w / sum).collect()
}

/// Whether every share is within [`BALANCED_RELATIVE_ERROR`] of its target.
pub fn balanced(shares: &[f64], targets: &[f64]) -> bool {
    worst_error(shares, targets) <= BALANCED_RELATIVE_ERROR
}

/// The largest relative error |share − target| / target.
pub fn worst_error(shares: &[f64], targets: &[f64]) -> f64 {
    shares
        .iter()
        .zip(targets)
        .map(|(s, t)| (s - t).abs() / t)
        .fold(0.0, f64::max)
}

/// The iteration's state: the features of the starting TF, their targets and the current
/// factors.
#[derive(Clone, Debug)]
pub struct Balance {
    /// The starting TF.
    pub tf: Tf1d,
    /// Its features.
    pub features: Vec<Feature>,
    /// Each feature's target share.
    pub targets: Vec<f64>,
    /// Each feature's current opacity factor.
    pub factors: Vec<f64>,
}

impl Balance {
    /// Starts from `tf` with `features` and their `weights` (one per feature, positive).
    pub fn new(tf: Tf1d, features: Vec<Feature>, weights: &[f64]) -> Self {
        let n = features.len();
        Self {
            tf,
            features,
            targets: targets(weights),
            factors: vec![1.0; n],
        }
    }

    /// The TF with the current factors.
    pub fn current(&self) -> Tf1d {
        scaled(&self.tf, &self.features, &self.factors)
    }

    /// The largest factor feature `i` can usefully take: the one that brings its largest
    /// opacity (sampled over its range: Gaussians add to the nodes) to 1.
    pub fn max_factor(&self, i: usize) -> f64 {
        let [a, b] = self.features[i].range;
        let peak = (0..=MAX_FACTOR_SAMPLES)
            .map(|k| {
                self.tf
                    .opacity_at(a + (b - a) * k as f64 / MAX_FACTOR_SAMPLES as f64)
            })
            .fold(0.0, f64::max);
        if peak > 0.0 { 1.0 / peak } else { 1.0 }
    }

    /// One update from measured `shares`: each factor × (target / share)^[`UPDATE_EXPONENT`],
    /// within [[`MIN_FACTOR`], [`Balance::max_factor`]]; a feature the frame does not show at
    /// all goes straight to its largest factor. Returns whether any factor changed.
    pub fn update(&mut self, shares: &[f64]) -> bool {
        let mut changed = false;
        for (i, &share) in shares.iter().enumerate().take(self.factors.len()) {
            let ratio = if share > 0.0 {
                (self.targets[i] / share).powf(UPDATE_EXPONENT)
            } else {
                f64::INFINITY
            };
            let next = (self.factors[i] * ratio).clamp(MIN_FACTOR, self.max_factor(i));
            changed |= (next - self.factors[i]).abs() > 1e-12 * self.factors[i];
            self.factors[i] = next;
        }
        changed
    }

    /// Rounds of [`Balance::update`] and `measure` (the shares a frame shows of a TF) from the
    /// measured `shares` until every share is within [`AIM_RELATIVE_ERROR`] of its target, no
    /// factor changes, or `max_rounds` have run. Returns the last shares and the rounds run.
    pub fn run<E>(
        &mut self,
        mut shares: Vec<f64>,
        max_rounds: usize,
        mut measure: impl FnMut(&Tf1d) -> Result<Vec<f64>, E>,
    ) -> Result<(Vec<f64>, usize), E> {
        let mut rounds = 0;
        while worst_error(&shares, &self.targets) > AIM_RELATIVE_ERROR && rounds < max_rounds {
            if !self.update(&shares) {
                break;
            }
            shares = measure(&self.current())?;
            rounds += 1;
        }
        Ok((shares, rounds))
    }
}
