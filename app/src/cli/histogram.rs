//! `voltf histogram VOLUME --bins N --gradient-bins M --out FILE.json`: the 1D and 2D
//! histograms and the per-bin boundary statistics.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use serde_json::json;
use voltf_core::histogram::boundary::BoundaryStats;
use voltf_core::histogram::{
    Histogram1d, Histogram2d, MAX_CELLS, histogram_1d, histogram_2d_and_boundary,
};
use voltf_core::{Progress, VoxelType};

use super::streaming;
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

    /// Read an OME-Zarr (its finest level, or `?level=N`) slab by slab instead of whole:
    /// memory is bounded by three chunk-deep slabs (`voltf_core::histogram::streamed`), so
    /// volumes larger than RAM work. The JSON is the same (the boundary means up to the order
    /// of their sums).
    #[arg(long)]
    streamed: bool,

    /// Print the time of each pass and the throughput (voxels per second) on stdout: `histogram:
    /// X×Y×Z voxels in T s (R M voxels/s): load …, 1D …, 2D + boundary … s` (whole), or the
    /// range and counting passes (streamed).
    #[arg(long)]
    time: bool,
}

/// Computes both histograms and writes them.
pub fn run(args: &HistogramArgs) -> anyhow::Result<()> {
    args.volume.check_channel_flag()?;
    // Checked before the volume is read: the product bounds the 2D table's memory.
    let cells = u64::from(args.bins) * u64::from(args.gradient_bins);
    anyhow::ensure!(
        cells <= MAX_CELLS as u64,
        "--bins {} × --gradient-bins {} = {cells} 2D bins; at most {MAX_CELLS}",
        args.bins,
        args.gradient_bins
    );
    let progress = Progress::new();
    if args.streamed {
        return run_streamed(args, &progress);
    }
    let started = Instant::now();
    let volume = match args.volume.load(&progress) {
        Ok(volume) => volume,
        Err(e) => match streaming::instead_of(&e, &args.volume) {
            Some(spec) => return write_streamed(args, spec, &progress),
            None => return Err(e),
        },
    };
    let load_s = started.elapsed().as_secs_f64();
    let h1 = histogram_1d(&volume, args.bins as usize, &progress).context("1D histogram")?;
    let one_d_s = started.elapsed().as_secs_f64() - load_s;
    let (h2, boundary) = histogram_2d_and_boundary(
        &volume,
        args.bins as usize,
        args.gradient_bins as usize,
        &progress,
    )
    .context("2D histogram and boundary statistics")?;
    let joint_s = started.elapsed().as_secs_f64() - load_s - one_d_s;
    let mut json = histogram_json(&h1, &h2, &boundary);
    integer_range(&mut json, h1.range, volume.voxel_type());
    let text = json.to_string();
    voltf_core::atomic_write::write_bytes(&args.out, text.as_bytes())?;
    if args.time {
        print_time(
            volume.dims().map(|d| d as u64),
            started.elapsed().as_secs_f64(),
            &format!("load {load_s:.3} s, 1D {one_d_s:.3} s, 2D + boundary {joint_s:.3} s"),
        );
    }
    Ok(())
}

/// Writes the `histogram` JSON of these statistics to `path` atomically, the range as integers
/// for an integer voxel type (what the command writes).
pub fn write_json(
    path: &std::path::Path,
    h1: &Histogram1d,
    h2: &Histogram2d,
    boundary: &BoundaryStats,
    voxel_type: VoxelType,
) -> anyhow::Result<()> {
    let mut json = histogram_json(h1, h2, boundary);
    integer_range(&mut json, h1.range, voxel_type);
    Ok(voltf_core::atomic_write::write_bytes(
        path,
        json.to_string().as_bytes(),
    )?)
}

/// Integer volumes report an integer range, like `voltf info` (unless numpy's degenerate rule
/// widened a constant volume's range by ±0.5).
fn integer_range(json: &mut serde_json::Value, [lo, hi]: [f64; 2], voxel_type: VoxelType) {
    if voxel_type != VoxelType::F32 && lo.fract() == 0.0 && hi.fract() == 0.0 {
        json["range"] = json!([lo as i64, hi as i64]);
    }
}

/// The `--time` line: the volume's size, the whole time and throughput, then each pass.
fn print_time(dims: [u64; 3], seconds: f64, passes: &str) {
    let voxels = dims.iter().product::<u64>() as f64;
    super::common::print_line(&format!(
        "histogram: {}×{}×{} voxels in {seconds:.3} s ({:.1} M voxels/s): {passes}",
        dims[0],
        dims[1],
        dims[2],
        voxels / seconds / 1e6
    ));
}

/// `--streamed`: the histograms of an OME-Zarr level read slab by slab.
fn run_streamed(args: &HistogramArgs, progress: &Progress) -> anyhow::Result<()> {
    let [spec] = args.volume.volume.as_slice() else {
        anyhow::bail!("--streamed reads one OME-Zarr image");
    };
    anyhow::ensure!(
        voltf_core::io::zarr::is_zarr(spec),
        "{spec}: --streamed reads OME-Zarr images (….zarr folders or URLs)"
    );
    write_streamed(args, spec, progress)
}

/// Streams the histograms of the OME-Zarr `spec` and writes them (and the time).
fn write_streamed(args: &HistogramArgs, spec: &str, progress: &Progress) -> anyhow::Result<()> {
    let start = Instant::now();
    let streamed = streaming::stream(
        spec,
        args.bins as usize,
        args.gradient_bins as usize,
        progress,
    )?;
    let stats = &streamed.stats;
    let mut json = histogram_json(&stats.one_d, &stats.two_d, &stats.boundary);
    integer_range(&mut json, stats.one_d.range, streamed.voxel_type);
    voltf_core::atomic_write::write_bytes(&args.out, json.to_string().as_bytes())?;
    if args.time {
        let [range_s, count_s] = stats.pass_seconds;
        print_time(
            streamed.dims,
            start.elapsed().as_secs_f64(),
            &format!(
                "streamed: open {:.3} s, range pass {range_s:.3} s, counting pass (1D, 2D, \
                 boundary) {count_s:.3} s",
                streamed.open_s
            ),
        );
    }
    Ok(())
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
            "counts": boundary.counts,
            "cells": {
                "gradient_bins": boundary.cells.gradient_bins,
                "gradient_max": boundary.cells.gradient_max,
                "counts": boundary.cells.counts,
                "h": boundary.cells.h,
            },
        },
    })
}

/// The 1D histogram and boundary statistics of a `histogram` JSON file (this command's, the
/// streamed pass's or `voltf.dask.statistics`'s): what `suggest --statistics` and the workbench
/// use instead of counting a huge image again.
pub fn read_statistics(path: &std::path::Path) -> anyhow::Result<(Histogram1d, BoundaryStats)> {
    #[derive(serde::Deserialize)]
    struct Cells {
        gradient_bins: usize,
        gradient_max: f64,
        counts: Vec<u64>,
        h: Vec<Option<f64>>,
    }
    #[derive(serde::Deserialize)]
    struct Boundary {
        g: Vec<Option<f64>>,
        h: Vec<Option<f64>>,
        counts: Vec<u64>,
        cells: Cells,
    }
    #[derive(serde::Deserialize)]
    struct File {
        range: [f64; 2],
        counts: Vec<u64>,
        boundary: Boundary,
    }
    let text = voltf_core::preset::format::read_text(path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let file: File = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: not a voltf histogram file with boundary cells ({e}); write it with voltf \
             histogram or voltf.dask.statistics(…, out=…)",
            path.display()
        )
    })?;
    let bins = file.counts.len();
    let b = file.boundary;
    let cells = bins * b.cells.gradient_bins;
    anyhow::ensure!(
        bins > 0
            && b.g.len() == bins
            && b.h.len() == bins
            && b.counts.len() == bins
            && b.cells.counts.len() == cells
            && b.cells.h.len() == cells
            && file.range[0].is_finite()
            && file.range[1].is_finite()
            && file.range[0] <= file.range[1],
        "{}: the histogram's lists do not agree in length ({bins} bins), or its range is not finite",
        path.display()
    );
    let numbers = |v: Vec<Option<f64>>| v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
    let stats = BoundaryStats {
        value_range: file.range,
        g: numbers(b.g),
        h: numbers(b.h),
        counts: b.counts,
        cells: voltf_core::histogram::boundary::Cells {
            gradient_bins: b.cells.gradient_bins,
            gradient_max: b.cells.gradient_max,
            counts: b.cells.counts,
            h: numbers(b.cells.h),
        },
    };
    let histogram = Histogram1d {
        range: file.range,
        counts: file.counts,
    };
    Ok((histogram, stats))
}
