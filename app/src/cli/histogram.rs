//! `voltf histogram VOLUME --bins N --gradient-bins M --out FILE.json`: the 1D and 2D
//! histograms and the per-bin boundary statistics.

use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::json;
use voltf_core::Progress;
use voltf_core::histogram::boundary::{BoundaryStats, boundary_stats};
use voltf_core::histogram::{Histogram1d, Histogram2d, MAX_CELLS, histogram_1d, histogram_2d};

use super::volume_args::VolumeArgs;

/// Arguments of `voltf histogram`.
#[derive(Debug, clap::Args)]
pub struct HistogramArgs {
    #[command(flatten)]
    volume: VolumeArgs,

    /// Value bins over [min, max] of the finite voxels.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    bins: u32,

    /// Gradient-magnitude bins over [0, max |∇|].
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    gradient_bins: u32,

    /// Output JSON file (written atomically).
    #[arg(long)]
    out: PathBuf,
}

/// Computes both histograms and writes them.
pub fn run(args: &HistogramArgs) -> anyhow::Result<()> {
    // Checked before the volume is read: the product bounds the 2D table's memory.
    let cells = u64::from(args.bins) * u64::from(args.gradient_bins);
    anyhow::ensure!(
        cells <= MAX_CELLS as u64,
        "--bins {} × --gradient-bins {} = {cells} 2D bins; at most {MAX_CELLS}",
        args.bins,
        args.gradient_bins
    );
    let progress = Progress::new();
    let volume = args.volume.load(&progress)?;
    let h1 = histogram_1d(&volume, args.bins as usize, &progress).context("1D histogram")?;
    let h2 = histogram_2d(
        &volume,
        args.bins as usize,
        args.gradient_bins as usize,
        &progress,
    )
    .context("2D histogram")?;
    let boundary =
        boundary_stats(&volume, args.bins as usize, &progress).context("boundary statistics")?;
    let mut json = histogram_json(&h1, &h2, &boundary);
    // Integer volumes report an integer range, like `voltf info` (unless numpy's degenerate
    // rule widened a constant volume's range by ±0.5).
    let [lo, hi] = h1.range;
    if volume.voxel_type() != voltf_core::VoxelType::F32 && lo.fract() == 0.0 && hi.fract() == 0.0 {
        json["range"] = json!([lo as i64, hi as i64]);
    }
    let text = json.to_string();
    Ok(voltf_core::atomic_write::write_bytes(
        &args.out,
        text.as_bytes(),
    )?)
}

/// The `histogram` JSON (the contract in the README): `gradient.counts[g][v]` counts the
/// voxels in value bin v and gradient bin g; `boundary.g[v]` and `boundary.h[v]` are the mean
/// gradient magnitude and second directional derivative of value bin v, `boundary.sigma` the
/// boundary width they imply (Kindlmann & Durkin).
pub fn histogram_json(
    h1: &Histogram1d,
    h2: &Histogram2d,
    boundary: &BoundaryStats,
) -> serde_json::Value {
    let rows: Vec<&[u64]> = h2.counts.chunks(h2.value_bins).collect();
    json!({
        "range": h1.range,
        "bins": h1.counts.len(),
        "counts": h1.counts,
        "gradient": {
            "range": h2.gradient_range,
            "bins": h2.gradient_bins,
            "counts": rows,
        },
        "boundary": {
            "g": boundary.g,
            "h": boundary.h,
            "sigma": boundary.sigma(),
        },
    })
}
