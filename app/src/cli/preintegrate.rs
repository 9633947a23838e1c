//! `voltf preintegrate --preset P --step D --out FILE`: the pre-integrated table of a preset's
//! 1D TF (and iso-surfaces) as raw little-endian f32, or as a PNG to look at.

use std::path::PathBuf;
use std::time::Instant;

/// `--time` computes the table at least this many times …
const TIMED_RUNS: usize = 5;
/// … and for at least this long (a benchmark's warm-up), then reports the fastest run.
const TIMED_FOR: std::time::Duration = std::time::Duration::from_millis(500);

use anyhow::Context as _;
use voltf_core::Progress;
use voltf_core::preint::{self, PreintParams, PreintegrationMode};
use voltf_core::preset::{Positions, Preset};

use super::common::{self, print_line};
use super::preset_args::PresetSource;

/// Arguments of `voltf preintegrate`.
#[derive(Debug, clap::Args)]
#[command(after_long_help = OUTPUT_HELP)]
pub struct PreintegrateArgs {
    #[command(flatten)]
    preset: PresetSource,

    /// Table size N (N × N entries); default the preset's `render.preintegration.size`.
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=4096))]
    size: Option<u32>,

    /// Exact (with attenuation inside the segment) or fast (Engel–Kraus–Ertl); default the
    /// preset's `render.preintegration.mode`.
    #[arg(long, value_parser = parse_mode)]
    mode: Option<PreintegrationMode>,

    /// Segment length d in world units (the ray-casting step; opacities are per the preset's
    /// `opacity_unit_distance`).
    #[arg(long, value_parser = parse_step, allow_negative_numbers = true)]
    step: f64,

    /// Value range LO HI the table spans (relative presets are placed on it unless they carry
    /// their own `value_range`); default the preset's `value_range`, else the TF's node span
    /// ([0, 1] for relative presets).
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], allow_negative_numbers = true)]
    range: Vec<f64>,

    /// Leave the preset's iso-surfaces out of the table.
    #[arg(long)]
    no_iso: bool,

    /// Fast mode: clamp colour channels to α (hides colour bleeding).
    #[arg(long)]
    clamp: bool,

    /// Print `preintegrate: N×N MODE in X.XX ms` on stdout: the table computation alone, the
    /// fastest of at least five runs over at least 0.5 s (the first, in a fresh process's new
    /// memory, is noted on stderr).
    #[arg(long)]
    time: bool,

    /// Output file, written atomically: N·N·4 little-endian f32, or a PNG when it ends in
    /// `.png` (see below).
    #[arg(long)]
    out: PathBuf,
}

/// The output layouts, shown by `voltf preintegrate --help`.
const OUTPUT_HELP: &str = "\
Output:
  Entry (i, j) has front scalar s_f = LO + (HI - LO)(i + 0.5)/N and back scalar
  s_b = LO + (HI - LO)(j + 0.5)/N.
  Raw (any name not ending in .png): N*N*4 little-endian f32, premultiplied RGBA; entry (i, j)
  starts at float ((j*N) + i)*4, i.e. rows are back indices.
  PNG: N x N RGBA8 with straight (non-premultiplied) alpha, as PNG defines it: colour C/alpha
  (clamped to [0, 1]) and alpha, rounded to 8 bits. Column x = i (s_f grows to the right), row
  from the top y = N - 1 - j (s_b grows upwards): j = 0 is the BOTTOM row, so the image reads
  like a plot with s_f on x and s_b on y.

The TF enters as its 1D table of max(N, 1024) entries over [LO, HI], read with linear
interpolation between texel centres, as the renderer's 1D texture is: the table is exact for
that function.";

fn parse_mode(name: &str) -> Result<PreintegrationMode, String> {
    match name {
        "exact" => Ok(PreintegrationMode::Exact),
        "fast" => Ok(PreintegrationMode::Fast),
        _ => Err(format!("unknown mode {name:?}; one of exact, fast")),
    }
}

fn parse_step(text: &str) -> Result<f64, String> {
    let step: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if step.is_finite() && step > 0.0 {
        Ok(step)
    } else {
        Err("need a positive length in world units".to_owned())
    }
}

fn mode_name(mode: PreintegrationMode) -> &'static str {
    match mode {
        PreintegrationMode::Exact => "exact",
        PreintegrationMode::Fast => "fast",
    }
}

/// The range the table spans: `--range`, else the preset's `value_range`, else (absolute
/// presets) the TF's node span or (relative presets) [0, 1], the fractions' own domain.
fn table_range(args: &PreintegrateArgs, preset: &Preset) -> anyhow::Result<[f64; 2]> {
    let [lo, hi] = if args.range.is_empty() {
        if let Some(range) = preset.value_range {
            range
        } else if preset.positions == Positions::Relative {
            [0.0, 1.0]
        } else {
            let Some(span) = preset.tf1d.node_span() else {
                anyhow::bail!(
                    "{}: the preset has no value_range and its TF no nodes; pass --range LO HI",
                    args.preset.path().display()
                );
            };
            anyhow::ensure!(
                span[0] < span[1],
                "{}: the preset has no value_range and its TF nodes span only {}; pass --range \
                 LO HI",
                args.preset.path().display(),
                span[0]
            );
            span
        }
    } else {
        let &[lo, hi] = args.range.as_slice() else {
            anyhow::bail!("--range takes two numbers, LO HI");
        };
        anyhow::ensure!(
            lo.is_finite() && hi.is_finite() && lo < hi,
            "--range {lo} {hi}: need finite numbers with LO < HI"
        );
        [lo, hi]
    };
    Ok([lo, hi])
}

/// Computes the table and writes it.
pub fn run(args: &PreintegrateArgs) -> anyhow::Result<()> {
    let imported = args.preset.load()?;
    let range = table_range(args, &imported.preset)?;
    let preset = imported.preset.resolved(range);
    let size = args
        .size
        .map_or(preset.render.preintegration.size, |n| n as usize);
    let mode = args.mode.unwrap_or(preset.render.preintegration.mode);
    let iso = if args.no_iso {
        &[][..]
    } else {
        preset.iso.as_slice()
    };
    let params = PreintParams {
        opacity_unit_distance: preset.opacity_unit_distance,
        mode,
        clamp_fast: args.clamp,
        ..PreintParams::new(size, range, args.step)
    };

    // Start the worker threads first: `--time` reports the table computation, as in the
    // workbench, whose pool is long running, not the process's one-off thread start.
    rayon::broadcast(|_| ());
    let compute = || {
        common::preintegrate_preset(
            args.preset.path(),
            &preset.name,
            &preset.tf1d,
            iso,
            &params,
            &Progress::new(),
        )
    };
    // With `--time` the table is computed at least TIMED_RUNS times and for TIMED_FOR, and
    // the fastest run is reported, as a benchmark does: the first runs in a fresh process pay
    // for what a long-running one (the workbench) has warm, above all a page fault per 4 KiB
    // of new memory. The first run's time goes to stderr.
    let began = Instant::now();
    let mut runs = 0;
    let mut first = None;
    let mut fastest = std::time::Duration::MAX;
    let mut table = None;
    while runs == 0 || (args.time && (runs < TIMED_RUNS || began.elapsed() < TIMED_FOR)) {
        drop(table.take());
        let start = Instant::now();
        table = Some(compute()?);
        let elapsed = start.elapsed();
        first.get_or_insert(elapsed);
        fastest = fastest.min(elapsed);
        runs += 1;
    }
    let (Some(table), Some(first)) = (table, first) else {
        anyhow::bail!("no table was computed");
    };
    let elapsed = fastest;

    match mode {
        PreintegrationMode::Fast => {
            let action = if args.clamp {
                "clamped to α (--clamp)"
            } else {
                "left as computed; --clamp clamps them"
            };
            common::note(
                args.preset.path(),
                &format!(
                    "fast pre-integration: {} of {} entries bleed (colour > α on some channel), \
                     {action}",
                    table.bleeding_entries,
                    size * size
                ),
            );
        }
        PreintegrationMode::Exact if args.clamp => {
            common::note(
                args.preset.path(),
                "--clamp has no effect in exact mode (colour never exceeds α)",
            );
        }
        PreintegrationMode::Exact => {}
    }

    let is_png = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        let side = u32::try_from(table.size).context("table too large for a PNG")?;
        crate::png::write_rgba8(
            &args.out,
            [side, side],
            &preint::picture::straight_rgba8_rows(&table),
        )?;
    } else {
        voltf_core::atomic_write::write_bytes(&args.out, &table.to_f32_le_bytes())?;
    }

    if args.time {
        common::note(
            args.preset.path(),
            &format!(
                "{runs} runs; the first, in fresh memory, took {:.2} ms; stdout has the \
                 fastest",
                first.as_secs_f64() * 1e3
            ),
        );
        print_line(&format!(
            "preintegrate: {size}×{size} {} in {:.2} ms",
            mode_name(mode),
            elapsed.as_secs_f64() * 1e3
        ));
    }
    Ok(())
}
