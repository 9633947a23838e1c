//! The command-line interface: `voltf [VOLUME]` opens the workbench, subcommands work headless.
//!
//! The JSON printed by `info` and written by `histogram` is a contract other tools read; see
//! the README.

mod convert;
pub mod histogram;
pub mod info;
pub mod preintegrate;
pub mod preset;
pub mod render;
mod volume_args;

pub use volume_args::VolumeArgs;

/// `voltf`: design transfer functions for direct volume rendering.
#[derive(Debug, clap::Parser)]
#[command(name = "voltf", version, about, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// Volume to open in the workbench (default `sample:phantom`): a file, a DICOM folder or
    /// `sample:NAME[?size=N]`.
    pub volume: Option<String>,

    /// A subcommand; without one the workbench window opens.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The headless subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Print a volume's dimensions, spacing, type and value range as JSON.
    Info(info::InfoArgs),
    /// Write the 1D value histogram and the 2D value × gradient-magnitude histogram as JSON.
    Histogram(histogram::HistogramArgs),
    /// Save a volume as NRRD (raw or gzip).
    Convert(convert::ConvertArgs),
    /// List, show, convert and rasterize transfer-function presets.
    Preset(preset::PresetArgs),
    /// Write a preset's pre-integrated table (N×N premultiplied RGBA, raw f32 or PNG).
    Preintegrate(preintegrate::PreintegrateArgs),
    /// Render a volume offscreen with a preset's transfer function to an RGBA8 PNG.
    Render(render::RenderArgs),
}

/// Runs what the command line asked for.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        None => crate::gui::run(cli.volume.as_deref().unwrap_or(crate::gui::DEFAULT_VOLUME)),
        Some(Command::Info(args)) => info::run(&args),
        Some(Command::Histogram(args)) => histogram::run(&args),
        Some(Command::Convert(args)) => convert::run(&args),
        Some(Command::Preset(args)) => preset::run(&args),
        Some(Command::Preintegrate(args)) => preintegrate::run(&args),
        Some(Command::Render(args)) => render::run(&args),
    }
}

/// Parses a `--from`/`--to` preset format name.
fn parse_preset_format(name: &str) -> Result<voltf_core::preset::PresetFormat, String> {
    use voltf_core::preset::PresetFormat;
    PresetFormat::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = PresetFormat::ALL.iter().map(|f| f.name()).collect();
        format!(
            "unknown preset format {name:?}; one of {}",
            names.join(", ")
        )
    })
}

/// A note on stderr, one line, so stdout stays the result: `note: PATH: TEXT`.
fn note(path: &std::path::Path, text: &str) {
    #[expect(
        clippy::print_stderr,
        reason = "notes say what was dropped or approximated"
    )]
    {
        eprintln!("note: {}: {text}", path.display());
    }
}

/// Reads preset `name` (or the first) from `path`, printing one note per thing the reader
/// dropped.
fn load_preset(
    path: &std::path::Path,
    format: Option<voltf_core::preset::PresetFormat>,
    name: Option<&str>,
) -> anyhow::Result<voltf_core::preset::Imported> {
    let imported = voltf_core::preset::files::load(path, format, name)?;
    for dropped in &imported.dropped {
        note(path, &format!("(import) {dropped}"));
    }
    Ok(imported)
}

/// Prints one line of output on stdout (the CLI's results go there, errors to stderr).
fn print_line(text: &str) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    // A closed pipe (e.g. `| head`) is not worth an error message.
    let _ = writeln!(out, "{text}");
}
