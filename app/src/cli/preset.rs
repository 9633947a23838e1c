//! `voltf preset list|show|convert|lut`: read presets in every format users bring, write the
//! ones others read, and rasterize a 1D TF for scripts.

use std::path::PathBuf;

use anyhow::Context as _;
use voltf_core::preset::{self, Imported, PresetFormat};

use super::common::{self, print_line};
use super::preset_args::{FromArg, PresetChoice};

/// Arguments of `voltf preset`.
#[derive(Debug, clap::Args)]
pub struct PresetArgs {
    #[command(subcommand)]
    command: PresetCommand,
}

/// The `preset` subcommands.
#[derive(Debug, clap::Subcommand)]
enum PresetCommand {
    /// Print the names of the presets a file holds, one per line, in file order.
    List {
        /// Preset file.
        file: PathBuf,
        #[command(flatten)]
        from: FromArg,
    },
    /// Print a preset as native voltf JSON.
    Show {
        #[command(flatten)]
        input: PresetInput,
    },
    /// Convert a preset between formats.
    Convert {
        #[command(flatten)]
        input: PresetInput,
        /// Output file (written atomically).
        out: PathBuf,
        /// Output format; default by extension (`.xml` → slicer-xml, `.vp.json`, `.tfi`, `.itf`,
        /// `.1dt`; else native).
        #[arg(long, value_parser = common::parse_preset_format)]
        to: Option<PresetFormat>,
    },
    /// Write the rasterized 1D TF as N×4 little-endian f32 (non-premultiplied RGBA at texel
    /// centres x = LO + (HI − LO)(k + 0.5)/N).
    Lut {
        #[command(flatten)]
        input: PresetInput,
        /// Number of entries N.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_LUT_SIZE as i64))]
        size: u32,
        /// Value range LO HI the table spans (relative presets are placed on it too).
        #[arg(long, num_args = 2, value_names = ["LO", "HI"], allow_negative_numbers = true)]
        range: Vec<f64>,
        /// Output file (written atomically).
        #[arg(long)]
        out: PathBuf,
    },
}

/// The largest `preset lut --size`.
const MAX_LUT_SIZE: u32 = 1 << 16;

/// A preset file, its format and which preset in it.
#[derive(Debug, clap::Args)]
pub struct PresetInput {
    /// Preset file.
    file: PathBuf,
    #[command(flatten)]
    choice: PresetChoice,
}

impl PresetInput {
    /// Reads the selected preset, printing what the reader dropped as notes on stderr.
    pub fn load(&self) -> anyhow::Result<Imported> {
        self.choice.load(&self.file)
    }
}

/// Runs a `preset` subcommand.
pub fn run(args: &PresetArgs) -> anyhow::Result<()> {
    match &args.command {
        PresetCommand::List { file, from } => {
            for imported in preset::files::read_file(file, from.from)? {
                print_line(&imported.preset.name);
            }
            Ok(())
        }
        PresetCommand::Show { input } => {
            let imported = input.load()?;
            let text = preset::native::write(&imported.preset)
                .with_context(|| format!("{}: cannot encode", input.file.display()))?;
            print_line(text.trim_end());
            Ok(())
        }
        PresetCommand::Convert { input, out, to } => {
            let format = preset::files::format_for_writing(out, *to);
            let imported = input.load()?;
            let dropped = preset::files::write_file(out, &imported.preset, format)?;
            for text in &dropped {
                common::note(out, &format!("(export) {text}"));
            }
            Ok(())
        }
        PresetCommand::Lut {
            input,
            size,
            range,
            out,
        } => {
            let &[lo, hi] = range.as_slice() else {
                anyhow::bail!("--range takes two numbers, LO HI");
            };
            anyhow::ensure!(
                lo.is_finite() && hi.is_finite() && lo < hi,
                "--range {lo} {hi}: need finite numbers with LO < HI"
            );
            let imported = input.load()?;
            let tf = imported.preset.resolved([lo, hi]).tf1d;
            let lut = tf.lut([lo, hi], *size as usize);
            Ok(voltf_core::atomic_write::write_bytes(
                out,
                &lut.to_f32_le_bytes(),
            )?)
        }
    }
}
