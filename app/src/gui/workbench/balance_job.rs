//! The balance job of the 1D editor's "Balance": the feature opacities scaled until the main
//! view shows them in the proportions of the editor's weights (Correa & Ma 2011,
//! `voltf_core::tf::balance`), on the window's device with the main view's camera and size, off
//! the UI thread; and each feature's share of a visibility histogram.

use voltf_core::Progress;
use voltf_core::preset::{Positions, Preset, Technique};
use voltf_core::tf::Tf1d;
use voltf_core::tf::balance::{self, Balance, Feature};
use voltf_render::{
    JobGpu, Recipe, RenderParams, Renderer, SceneTables, SceneVolume, Uploaded, View,
};

use crate::gui::editors::tf1d::overlay::FeatureShare;
use crate::gui::job::{Job, JobState};

/// Rounds of render and update at most.
pub const MAX_ROUNDS: usize = 40;

/// A running balance: its job and the document generation it started from.
pub struct Balancing {
    job: Job<Balanced>,
    /// The document generation the balance started from.
    pub generation: u64,
}

impl Balancing {
    /// Starts `request` in the background; `ctx` repaints when it is done.
    pub fn spawn(request: Request, generation: u64, ctx: &egui::Context) -> anyhow::Result<Self> {
        let job = Job::spawn("voltf-balance", ctx, move |job| {
            run(&request, &job.progress)
        })?;
        Ok(Self { job, generation })
    }

    /// Asks the job to stop (it stops between rounds).
    pub fn cancel(&self) {
        self.job.cancel();
    }

    /// The result once the job is done.
    pub fn poll(&self) -> Option<anyhow::Result<Balanced>> {
        match self.job.poll() {
            JobState::Running => None,
            JobState::Done(result) => Some(result),
        }
    }
}

/// What a balance found.
pub struct Balanced {
    /// The balanced 1D TF, in the document's positions.
    pub tf: Tf1d,
    /// The shares before.
    pub before: Vec<f64>,
    /// The shares after.
    pub after: Vec<f64>,
    /// Rounds of render and update.
    pub rounds: usize,
}

/// What the job needs: the device, the volume, the view, the preset and the weights.
pub struct Request {
    /// The device.
    pub gpu: JobGpu,
    /// The volume.
    pub scene: SceneVolume,
    /// The document's preset.
    pub preset: Preset,
    /// The main view's camera.
    pub camera: voltf_render::OrbitCamera,
    /// The main view's size, pixels.
    pub size: [u32; 2],
    /// The main view's technique.
    pub technique: Technique,
    /// The extents of the 2D TF's axes (the 2D histograms').
    pub ranges: voltf_render::FieldRanges,
    /// The visibility bins' range (the histograms').
    pub range: [f64; 2],
    /// One weight per feature (extra ones are ignored).
    pub weights: Vec<f64>,
}

/// The features of `preset` and their shares of `visibility` (data units).
pub fn feature_shares(
    preset: &Preset,
    visibility: &voltf_render::passes::query::VisibilityHistogram,
) -> Vec<FeatureShare> {
    let resolved = preset.resolved(visibility.range);
    let features = balance::features(&resolved.tf1d, visibility.range, visibility.bins.len());
    let shares = balance::shares(&features, &visibility.bins, visibility.range);
    features
        .iter()
        .zip(shares)
        .map(|(f, share)| FeatureShare {
            range: f.range,
            share,
        })
        .collect()
}

/// `shares` as "50 % / 50 %".
pub fn percents(shares: &[f64]) -> String {
    let parts: Vec<String> = shares
        .iter()
        .map(|s| format!("{:.0} %", 100.0 * s))
        .collect();
    parts.join(" / ")
}

/// The balance: the CLI's loop (`voltf balance`) on the window's device.
fn run(request: &Request, progress: &Progress) -> anyhow::Result<Balanced> {
    anyhow::ensure!(
        matches!(
            request.technique,
            Technique::Pre | Technique::Post | Technique::Preintegrated
        ),
        "the view's technique {} does not classify by the 1D TF",
        request.technique.name()
    );
    let gpu = request.gpu.clone().context()?;
    let mut renderer = gpu.renderer(&request.scene)?;
    let range = request.range;
    let resolved = request.preset.resolved(range);
    let mut visibility = |tf: &Tf1d| -> anyhow::Result<_> {
        let mut preset = resolved.clone();
        preset.tf1d = tf.clone();
        shares_of(&mut renderer, request, &preset, progress)
    };
    let first = visibility(&resolved.tf1d)?;
    let features = balance::features(&resolved.tf1d, first.range, first.bins.len());
    anyhow::ensure!(
        features.len() >= 2,
        "the 1D TF has {} feature(s); balancing needs two or more",
        features.len()
    );
    anyhow::ensure!(
        request.weights.len() >= features.len(),
        "{} weights for {} features",
        request.weights.len(),
        features.len()
    );
    let weights = &request.weights[..features.len()];
    let before = balance::shares(&features, &first.bins, first.range);
    let mut state = Balance::new(resolved.tf1d.clone(), features, weights);
    let features = state.features.clone();
    progress.set_total(MAX_ROUNDS as u64);
    let (shares, rounds) = state.run(before.clone(), MAX_ROUNDS, |tf| {
        anyhow::ensure!(!progress.is_cancelled(), "cancelled");
        let v = visibility(tf)?;
        progress.advance(1);
        Ok(balance::shares(&features, &v.bins, v.range))
    })?;
    anyhow::ensure!(
        balance::balanced(&shares, &state.targets),
        "after {rounds} rounds the shares are {} for {}: a feature at full opacity cannot \
         show more",
        percents(&shares),
        percents(&state.targets)
    );
    Ok(Balanced {
        tf: in_document_positions(&request.preset, range, &state),
        before,
        after: shares,
        rounds,
    })
}

/// The balanced TF in the document's positions: a relative preset's features mapped back to
/// fractions of its domain before its own nodes are scaled.
fn in_document_positions(preset: &Preset, range: [f64; 2], state: &Balance) -> Tf1d {
    if preset.positions == Positions::Absolute {
        return state.current();
    }
    let [lo, hi] = preset.domain(range);
    let features: Vec<Feature> = state
        .features
        .iter()
        .map(|f| Feature {
            range: f.range.map(|x| (x - lo) / (hi - lo)),
        })
        .collect();
    balance::scaled(&preset.tf1d, &features, &state.factors)
}

/// The visibility histogram of `preset` (absolute positions) in the request's view.
fn shares_of(
    renderer: &mut Renderer,
    request: &Request,
    preset: &Preset,
    progress: &Progress,
) -> anyhow::Result<voltf_render::passes::query::VisibilityHistogram> {
    let volume = request.scene.volume();
    let recipe = Recipe::new(volume, preset, request.technique);
    let table = recipe
        .table
        .as_ref()
        .map(|spec| {
            voltf_core::preint::preintegrate_tf(&spec.tf, &spec.iso, &spec.params, progress)
        })
        .transpose()?;
    let tables = SceneTables::of_recipe(&recipe, &request.ranges, table, 1);
    let synced = Uploaded::default().sync(renderer, volume, &tables, recipe.technique())?;
    let params = RenderParams {
        technique: synced.technique,
        // What a ray sees depends on the opacity alone, not on how it is lit.
        environment: None,
        ..recipe.params(&View {
            camera: request.camera,
            size: request.size,
        })
    };
    Ok(renderer.visibility(&params, request.range)?)
}
