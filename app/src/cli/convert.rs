//! `voltf convert VOLUME --out FILE.nrrd [--gzip]`: save any readable volume as NRRD.

use std::path::PathBuf;

use voltf_core::Progress;
use voltf_core::io::nrrd_write::{NrrdEncoding, write};

use super::volume_args::VolumeArgs;

/// Arguments of `voltf convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    volume: VolumeArgs,

    /// Output `.nrrd` file (written atomically).
    #[arg(long)]
    out: PathBuf,

    /// Compress the voxel data with gzip.
    #[arg(long)]
    gzip: bool,
}

/// Loads and writes.
pub fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    let volume = args.volume.load(&Progress::new())?;
    let encoding = if args.gzip {
        NrrdEncoding::Gzip
    } else {
        NrrdEncoding::Raw
    };
    write(&volume, &args.out, encoding)?;
    Ok(())
}
