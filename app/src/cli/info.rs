//! `voltf info VOLUME`: one JSON object describing the volume.

use serde_json::json;
use voltf_core::{Progress, Volume};

use super::common;
use super::volume_args::VolumeArgs;

/// Arguments of `voltf info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    #[command(flatten)]
    volume: VolumeArgs,
}

/// Prints `{"dims", "spacing", "type", "range", "nonfinite"}`.
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let volume = args.volume.load(&Progress::new())?;
    common::print_line(&info_json(&volume).to_string());
    Ok(())
}

/// The `info` JSON of a volume (the contract in the README).
pub fn info_json(volume: &Volume) -> serde_json::Value {
    json!({
        "dims": volume.dims(),
        "spacing": volume.spacing(),
        "type": volume.voxel_type().name(),
        "range": range_json(volume),
        "nonfinite": volume.nonfinite(),
    })
}

/// `[min, max]`, as integers for integer voxel types.
pub fn range_json(volume: &Volume) -> serde_json::Value {
    let [lo, hi] = volume.range();
    if volume.voxel_type() == voltf_core::VoxelType::F32 {
        json!([lo, hi])
    } else {
        json!([lo as i64, hi as i64])
    }
}
