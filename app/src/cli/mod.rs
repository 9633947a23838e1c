//! The command line: `voltf [VOLUME]` opens the workbench ([`crate::entry`] starts it), the
//! subcommands work headless.
//!
//! The JSON printed by `info` and written by `histogram` is a contract other tools read; see
//! the README.

pub mod balance;
mod common;
mod convert;
pub mod histogram;
pub mod info;
pub mod preintegrate;
pub mod preset;
mod preset_args;
pub mod render;
mod render_labels;
mod render_query;
mod streaming;
pub mod suggest;
mod volume_args;

pub use preset_args::PresetChoice;
pub use volume_args::VolumeArgs;

/// `voltf`: design transfer functions for direct volume rendering.
#[derive(Debug, clap::Parser)]
#[command(name = "voltf", version, about, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// Volume to open in the workbench (default `sample:phantom`): a file, a DICOM folder or
    /// `sample:NAME[?size=N]`.
    pub volume: Option<String>,

    /// The workbench's GPU budget for the volume, MiB (default 1024): a volume larger than it
    /// (or than the device's 3D texture size) renders from a brick pool of this size.
    #[arg(long, value_name = "MIB")]
    pub max_texture_mib: Option<f64>,

    /// Open the workbench with this preset (native voltf JSON or any format `preset` reads)
    /// instead of the volume's default one.
    #[arg(long, value_name = "FILE")]
    pub preset: Option<std::path::PathBuf>,

    /// With `--preset`: its format and which of its presets.
    #[command(flatten)]
    pub preset_choice: PresetChoice,

    /// Draw this label map (segmentation) with the volume in the workbench, as File ▸ "Open
    /// label map…" does.
    #[arg(long, value_name = "PATH")]
    pub labels: Option<String>,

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
    Render(Box<render::RenderArgs>),
    /// Write a preset whose opacity emphasises the boundaries the data shows (Kindlmann &
    /// Durkin), with `--2d` one 2D TF widget per boundary.
    Suggest(suggest::SuggestArgs),
    /// Scale each 1D TF feature's opacity until the frame shows them in the proportions asked
    /// (Correa & Ma's visibility histogram); print the shares before and after as JSON.
    Balance(Box<balance::BalanceArgs>),
}

/// Runs a headless subcommand.
pub fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Info(args) => info::run(&args),
        Command::Histogram(args) => histogram::run(&args),
        Command::Convert(args) => convert::run(&args),
        Command::Preset(args) => preset::run(&args),
        Command::Preintegrate(args) => preintegrate::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Suggest(args) => suggest::run(&args),
        Command::Balance(args) => balance::run(&args),
    }
}
