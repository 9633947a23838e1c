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

/// Prints `{"dims", "spacing", "type", "range", "nonfinite", "channels", "channel_ranges"}`
/// (`type`, `range` and `nonfinite` of channel 0, or of `--channel`'s; `channel_ranges` every
/// channel's), and for an
/// OME-Zarr image `"levels"`: every multiscale level's `path`, `dims` and `spacing`, finest
/// first (the other keys describe the level read: the finest within the size limits, or
/// `?level=N`).
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    args.volume.check_channel_flag()?;
    let zarr = match args.volume.volume.as_slice() {
        [spec] if voltf_core::io::zarr::is_zarr(spec) => Some(spec),
        _ => None,
    };
    let Some(spec) = zarr else {
        let image = args.volume.load_channels(&Progress::new())?;
        let shown = args.volume.channel.unwrap_or(0);
        let Some(channel) = image.channels().get(shown) else {
            anyhow::bail!(
                "{}: --channel {shown}, but the image has {} channel(s)",
                args.volume.volume[0],
                image.len()
            );
        };
        let mut json = info_json(channel);
        json["channels"] = json!(image.len());
        json["channel_ranges"] = json!(image.channels().iter().map(range_json).collect::<Vec<_>>());
        common::print_line(&json.to_string());
        return Ok(());
    };
    // OME-Zarr: the keys describe the level and channel the other subcommands read (the
    // query's channel, else 0); the channel count is the metadata's, and the ranges those of
    // every channel at the finest level where they fit together (null past 16 channels).
    let mut json = match args.volume.load(&Progress::new()) {
        Ok(volume) => info_json(&volume),
        Err(e) => match super::streaming::instead_of(&e, &args.volume) {
            Some(spec) => {
                streamed_info_json(&super::streaming::stream(spec, 1, 1, &Progress::new())?)
            }
            None => return Err(e),
        },
    };
    let source =
        voltf_core::io::zarr::Source::parse(spec).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    let image = voltf_core::io::zarr::open(&source).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    let channels = if voltf_core::io::zarr::names_channel(spec) {
        1
    } else {
        image.channels
    };
    json["channels"] = json!(channels);
    json["channel_ranges"] = if channels == 1 {
        json!([json["range"]])
    } else if channels <= voltf_core::channels::MAX_CHANNELS as u64 {
        match args.volume.load_channels(&Progress::new()) {
            Ok(all) => json!(all.channels().iter().map(range_json).collect::<Vec<_>>()),
            Err(_) => serde_json::Value::Null,
        }
    } else {
        serde_json::Value::Null
    };
    let levels: Vec<serde_json::Value> = image
        .levels
        .iter()
        .map(|l| json!({"path": l.path, "dims": l.dims, "spacing": l.spacing}))
        .collect();
    json["levels"] = json!(levels);
    common::print_line(&json.to_string());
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

/// The `info` JSON of an image too large for memory, from its streamed statistics.
fn streamed_info_json(streamed: &super::streaming::Streamed) -> serde_json::Value {
    let [lo, hi] = streamed.stats.range;
    // The range of a volume without a finite voxel, as `Volume` has it.
    let range = if lo <= hi { [lo, hi] } else { [0.0, 0.0] };
    json!({
        "dims": streamed.dims,
        "spacing": streamed.spacing,
        "type": streamed.voxel_type.name(),
        "range": range_of(range, streamed.voxel_type),
        "nonfinite": streamed.stats.nonfinite,
    })
}

/// `[min, max]`, as integers for integer voxel types.
pub fn range_json(volume: &Volume) -> serde_json::Value {
    range_of(volume.range(), volume.voxel_type())
}

/// `range` as JSON, as integers for integer voxel types.
fn range_of([lo, hi]: [f64; 2], voxel_type: voltf_core::VoxelType) -> serde_json::Value {
    if voxel_type == voltf_core::VoxelType::F32 {
        json!([lo, hi])
    } else {
        json!([lo as i64, hi as i64])
    }
}
