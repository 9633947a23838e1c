//! `voltf balance VOLUME --preset IN --out OUT.json [--weights W1,W2,…]`: scales each 1D TF
//! feature's opacity until the frame's visibility shares are proportional to the weights
//! (Correa & Ma 2011; `voltf_core::tf::balance`), then prints the shares before and after as
//! JSON: `{"features":[{"range":[lo,hi],"before":s,"after":s,…}…]}`.

use std::sync::Arc;
use std::time::Instant;

use anyhow::Context as _;
use serde_json::json;
use voltf_core::Progress;
use voltf_core::preset::{Positions, native};
use voltf_core::tf::balance::{self, Balance};
use voltf_render::{SceneVolume, Technique};

use super::common::{note, print_line};
use super::render::{RenderArgs, ViewSession};

/// Arguments of `voltf balance`: the view and classification as `voltf render` takes them.
#[derive(Debug, clap::Args)]
#[command(mut_arg("out", |arg| arg.help(
    "Output preset, native JSON, written atomically: the input with each feature's opacity \
     scaled (absolute positions)"
)))]
pub struct BalanceArgs {
    #[command(flatten)]
    render: RenderArgs,

    /// How visible each feature should be, one positive weight per feature in value order
    /// (a feature is a maximal run of positive 1D opacity); default equal.
    #[arg(
        long,
        value_name = "W1,W2,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    weights: Option<Vec<f64>>,

    /// Rounds of render and update at most.
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=1000))]
    rounds: u32,
}

/// Balances, writes the preset and prints the shares.
pub fn run(args: &BalanceArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let progress = Progress::new();
    let render = &args.render;
    let volume = Arc::new(render.volume_args().load(&progress)?);
    let scene = SceneVolume::InMemory(Arc::clone(&volume));
    let source = render.preset_source();
    let imported = source.load()?;
    let range = super::render_query::bin_range(&volume);
    if imported.preset.positions == Positions::Relative {
        note(
            source.path(),
            "relative positions are written as absolute values over the volume's range",
        );
    }
    if let Some(bad) = args
        .weights
        .iter()
        .flatten()
        .find(|x| !(x.is_finite() && **x > 0.0))
    {
        anyhow::bail!("--weights: {bad} is not positive (each feature needs a share)");
    }
    let preset = imported.preset.resolved(range);
    let mut session = ViewSession::open(render, &scene, preset.clone(), &progress)?;
    let technique = session.technique();
    anyhow::ensure!(
        matches!(
            technique,
            Technique::Pre | Technique::Post | Technique::Preintegrated
        ),
        "{}: the technique {} does not classify by the 1D TF; balance needs pre, post or \
         preintegrated",
        source.path().display(),
        technique.name()
    );
    let first = session.visibility(render, &scene, &preset, &progress)?;
    let features = balance::features(&preset.tf1d, first.range, first.bins.len());
    anyhow::ensure!(
        features.len() >= 2,
        "{}: the 1D TF has {} feature(s) (runs of positive opacity); balancing needs two or more",
        source.path().display(),
        features.len()
    );
    let weights = match &args.weights {
        Some(w) if w.len() != features.len() => anyhow::bail!(
            "--weights: {} given for {} features ({})",
            w.len(),
            features.len(),
            ranges_text(&features)
        ),
        Some(w) => w.clone(),
        None => vec![1.0; features.len()],
    };
    let before = balance::shares(&features, &first.bins, first.range);
    let mut state = Balance::new(preset.tf1d.clone(), features, &weights);
    let features = state.features.clone();
    let (shares, rounds) = state.run(before.clone(), args.rounds as usize, |tf| {
        let mut next = preset.clone();
        next.tf1d = tf.clone();
        let v = session.visibility(render, &scene, &next, &progress)?;
        anyhow::Ok(balance::shares(&features, &v.bins, v.range))
    })?;
    if let Some(i) =
        (0..shares.len()).find(|&i| shares[i] == 0.0 && state.factors[i] >= state.max_factor(i))
    {
        anyhow::bail!(
            "{}: the feature over {} shows nowhere in this view, even at full opacity",
            source.path().display(),
            range_text(state.features[i].range)
        );
    }
    anyhow::ensure!(
        balance::balanced(&shares, &state.targets),
        "{}: after {rounds} rounds the shares are {} for targets {} (more than {} % off): a \
         feature at full opacity cannot show more, or one the others hide can show only as \
         much as they give way",
        source.path().display(),
        numbers_text(&shares),
        numbers_text(&state.targets),
        100.0 * balance::BALANCED_RELATIVE_ERROR
    );
    for (i, &b) in before.iter().enumerate() {
        if b < 0.01 * state.targets[i] {
            note(
                source.path(),
                &format!(
                    "the feature over {} was hidden ({:.4} of the frame): it shows because the \
                     features in front of it gave way (opacity × {})",
                    range_text(state.features[i].range),
                    b,
                    numbers_text(&state.factors)
                ),
            );
        }
    }
    let mut out = preset.clone();
    out.tf1d = state.current();
    out.positions = Positions::Absolute;
    let text = native::write(&out)?;
    voltf_core::atomic_write::write_bytes(render.out(), text.as_bytes())
        .with_context(|| format!("{}: cannot write", render.out().display()))?;
    let features: Vec<serde_json::Value> = state
        .features
        .iter()
        .enumerate()
        .map(|(i, f)| {
            json!({
                "range": f.range,
                "before": before[i],
                "after": shares[i],
                "target": state.targets[i],
                "scale": state.factors[i],
            })
        })
        .collect();
    print_line(&json!({ "features": features, "rounds": rounds }).to_string());
    if render.time() {
        print_line(&format!(
            "balance: {rounds} rounds in {:.2} s",
            start.elapsed().as_secs_f64()
        ));
    }
    Ok(())
}

fn range_text(r: [f64; 2]) -> String {
    format!("[{:.4}, {:.4}]", r[0], r[1])
}

fn ranges_text(features: &[balance::Feature]) -> String {
    features
        .iter()
        .map(|f| range_text(f.range))
        .collect::<Vec<_>>()
        .join(", ")
}

fn numbers_text(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}
