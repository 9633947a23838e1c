//! `voltf suggest VOLUME --out preset.json [--2d]`: a preset whose opacity the data suggests
//! (Kindlmann & Durkin's boundary emphasis), or with `--2d` one triangle widget per boundary.

use std::path::PathBuf;

use anyhow::Context as _;
use voltf_core::Progress;
use voltf_core::histogram::boundary::{BoundaryStats, boundary_stats};
use voltf_core::histogram::{Histogram1d, histogram_1d};
use voltf_core::preset::{Preset, Technique, default_preset, native};
use voltf_core::tf::suggest::{Boundary, boundaries, suggested_opacity, suggested_widgets};

use super::common::print_line;
use super::volume_args::VolumeArgs;

/// Arguments of `voltf suggest`.
#[derive(Debug, clap::Args)]
pub struct SuggestArgs {
    #[command(flatten)]
    volume: VolumeArgs,

    /// Value bins of the boundary statistics.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(2..=65_536))]
    bins: u32,

    /// The emphasis tent's half width, in boundary widths σ (estimated from the data).
    #[arg(long, default_value_t = 1.0, value_parser = positive)]
    width: f64,

    /// The emphasis tent's height: the opacity at a boundary's centre, (0, 1].
    #[arg(long, default_value_t = 0.6, value_parser = unit)]
    height: f64,

    /// Also place one triangle widget per boundary in the 2D TF and make the 2D TF the
    /// preset's technique.
    #[arg(long = "2d")]
    two_d: bool,

    /// Output preset, native JSON (written atomically).
    #[arg(long)]
    out: PathBuf,

    /// Take the histogram and boundary statistics from this `voltf histogram` JSON (the
    /// streamed pass's, or a cluster's from `voltf.dask.statistics(…, out=FILE)`) instead of
    /// counting VOLUME; VOLUME then gives only its name and extent (an OME-Zarr is not read).
    #[arg(long, value_name = "FILE.json")]
    statistics: Option<PathBuf>,
}

fn positive(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a positive number")),
    }
}

fn unit(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 1.0 => Ok(v),
        _ => Err(format!("{text:?} is not a number in (0, 1]")),
    }
}

/// A suggested preset, with the boundary width σ and the boundaries it emphasises.
pub struct Suggestion {
    /// The preset: the default colour map, opacity tents at the boundaries (and with `two_d`
    /// one triangle widget per boundary, the 2D TF its technique).
    pub preset: Preset,
    /// The boundary width σ, world units.
    pub sigma: f64,
    /// The boundaries found.
    pub boundaries: Vec<Boundary>,
}

/// The preset `voltf suggest` writes for a volume called `name` with these statistics: tents
/// `width` σ wide and `height` high at each boundary.
pub fn suggest(
    name: &str,
    diagonal_world: f64,
    histogram: &Histogram1d,
    stats: &BoundaryStats,
    width: f64,
    height: f64,
    two_d: bool,
) -> anyhow::Result<Suggestion> {
    let sigma = stats.blur_sigma();
    anyhow::ensure!(
        sigma > 0.0,
        "{name}: the volume has no boundary to suggest (its gradient is zero everywhere)"
    );
    let width_world = width * sigma;
    let mut preset = default_preset(histogram, diagonal_world);
    preset.name = format!("suggested for {name}");
    preset.value_range = Some(stats.value_range);
    preset.tf1d.opacity = suggested_opacity(stats, width_world, height);
    preset.tf1d.gaussians.clear();
    let boundaries = boundaries(stats, width_world, height);
    if two_d {
        preset.tf2d.widgets = suggested_widgets(&boundaries, height);
        preset.render.technique = Technique::Tf2d;
    }
    Ok(Suggestion {
        preset,
        sigma,
        boundaries,
    })
}

/// Computes the statistics, builds the preset and writes it; prints σ and the boundaries.
pub fn run(args: &SuggestArgs) -> anyhow::Result<()> {
    args.volume.check_channel_flag()?;
    let progress = Progress::new();
    let bins = args.bins as usize;
    if let Some(file) = &args.statistics {
        let (histogram, stats) = super::histogram::read_statistics(file)?;
        if histogram.counts.len() != args.bins as usize {
            super::common::note(
                file,
                &format!(
                    "the file's {} bins are used (--bins {} applies when counting)",
                    histogram.counts.len(),
                    args.bins
                ),
            );
        }
        let (name, diagonal_world) = super::streaming::extent(&args.volume, &progress)?;
        return write_suggestion(args, &name, diagonal_world, &histogram, &stats);
    }
    let (name, diagonal_world, histogram, stats) = match args.volume.load(&progress) {
        Ok(volume) => (
            volume.name().to_owned(),
            volume.diagonal_world(),
            histogram_1d(&volume, bins, &progress).context("1D histogram")?,
            boundary_stats(&volume, bins, &progress).context("boundary statistics")?,
        ),
        Err(e) => match super::streaming::instead_of(&e, &args.volume) {
            Some(spec) => {
                let streamed = super::streaming::stream(spec, bins, 1, &progress)?;
                let extent = std::array::from_fn::<f64, 3, _>(|a| {
                    streamed.dims[a] as f64 * streamed.spacing[a]
                });
                (
                    streamed.name,
                    extent.iter().map(|e| e * e).sum::<f64>().sqrt(),
                    streamed.stats.one_d,
                    streamed.stats.boundary,
                )
            }
            None => return Err(e),
        },
    };
    write_suggestion(args, &name, diagonal_world, &histogram, &stats)
}

/// Builds the suggestion from the statistics, prints σ and the boundaries, writes the preset.
fn write_suggestion(
    args: &SuggestArgs,
    name: &str,
    diagonal_world: f64,
    histogram: &Histogram1d,
    stats: &BoundaryStats,
) -> anyhow::Result<()> {
    let suggestion = suggest(
        name,
        diagonal_world,
        histogram,
        stats,
        args.width,
        args.height,
        args.two_d,
    )?;
    let (preset, sigma, found) = (suggestion.preset, suggestion.sigma, suggestion.boundaries);
    print_line(&format!(
        "suggest: sigma {sigma:.4} world units, {} boundaries",
        found.len()
    ));
    for b in &found {
        print_line(&format!(
            "boundary: value {:.4} (values {:.4}–{:.4}), peak |grad| {:.4}, sigma {:.4}, {} voxels, strength {:.3e}{}",
            b.value,
            b.span[0],
            b.span[1],
            b.gradient_peak,
            b.sigma,
            b.voxels,
            b.strength,
            if b.strong { ", strong" } else { "" }
        ));
    }
    let text = native::write(&preset)?;
    Ok(voltf_core::atomic_write::write_bytes(
        &args.out,
        text.as_bytes(),
    )?)
}
