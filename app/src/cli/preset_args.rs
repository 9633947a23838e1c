//! The preset a subcommand reads: `--preset PATH` (the `preset` subcommands take the file as
//! their first argument instead), `--from FORMAT` and `--name NAME`.

use std::path::{Path, PathBuf};

use voltf_core::preset::{Imported, PresetFormat};

use super::common;

/// `--from FORMAT`: how to read a preset file.
#[derive(Debug, clap::Args)]
pub struct FromArg {
    /// Input format (native, paraview, slicer-xml, slicer-vp-json, voreen, inviwo, tuvok-1dt);
    /// default by extension, and for `.json` by content.
    #[arg(long, value_parser = common::parse_preset_format)]
    pub from: Option<PresetFormat>,
}

/// `--from FORMAT --name NAME`: how to read a preset file and which of its presets.
#[derive(Debug, clap::Args)]
pub struct PresetChoice {
    #[command(flatten)]
    from: FromArg,

    /// Which preset of a file that holds several (default: the first).
    #[arg(long)]
    name: Option<String>,
}

impl PresetChoice {
    /// Reads the chosen preset (by default the first) of `path`, printing one note on stderr
    /// per thing the reader dropped.
    pub fn load(&self, path: &Path) -> anyhow::Result<Imported> {
        let imported = voltf_core::preset::files::load(path, self.from.from, self.name.as_deref())?;
        for dropped in &imported.dropped {
            common::note(path, &format!("(import) {dropped}"));
        }
        Ok(imported)
    }
}

/// `--preset PATH --from FORMAT --name NAME`: the preset `render` and `preintegrate` read.
#[derive(Debug, clap::Args)]
pub struct PresetSource {
    /// Preset file: native voltf JSON or any format `preset` reads.
    #[arg(long)]
    preset: PathBuf,

    #[command(flatten)]
    choice: PresetChoice,
}

impl PresetSource {
    /// The preset file.
    pub fn path(&self) -> &Path {
        &self.preset
    }

    /// Reads the chosen preset, printing what the reader dropped as notes on stderr.
    pub fn load(&self) -> anyhow::Result<Imported> {
        self.choice.load(&self.preset)
    }
}
