//! OME-Zarr images too large for one texture, for `voltf render` and the workbench: the
//! renderer reads bricks of every multiscale level ([`ZarrBricks`]) while a coarse level, given
//! the finest level's spacing, stands in for the volume where a volume is needed (the recipe's
//! value range and step, the histograms until the full-resolution ones are streamed).

use std::sync::Arc;

use anyhow::anyhow;
use voltf_core::bricks::pyramid::BrickSource;
use voltf_core::io::zarr::{self, Source};
use voltf_core::io::zarr_bricks::ZarrBricks;
use voltf_core::{Limits, Progress, Volume};
use voltf_render::{Bricking, SceneVolume};

/// The most voxels of the level read whole as the stand-in.
const STAND_IN_VOXELS: u64 = 1 << 24;

/// A bricked image: where its bricks come from and its finest level's spacing.
#[derive(Clone)]
pub struct BrickedImage {
    /// The bricks (the workbench gives them their level-0 ranges once streamed).
    pub source: Arc<ZarrBricks>,
    /// The finest level's voxel spacing.
    pub spacing: [f64; 3],
}

impl BrickedImage {
    /// What a renderer draws of the image, with `stand_in` standing in for it.
    pub fn scene_volume(&self, stand_in: &Arc<Volume>) -> SceneVolume {
        SceneVolume::Bricked(voltf_render::BrickedImage {
            stand_in: Arc::clone(stand_in),
            source: Arc::clone(&self.source) as Arc<dyn BrickSource>,
            spacing: self.spacing,
        })
    }
}

/// For an OME-Zarr `spec` without `?level=` whose finest level would not fit `max_bytes` as a
/// texture (or with `bricking` always), the stand-in volume (the finest level within both
/// `max_bytes` and 16 M voxels, else the coarsest) and the bricks; `None` for
/// anything else (loaded as usual). With `finest_spacing` the stand-in takes the finest level's
/// spacing (the recipe's step is then the full resolution's; its extent is not the image's),
/// else it keeps its own (its extent is the image's, for the workbench's view and overlays).
pub fn open_bricked(
    spec: &str,
    bricking: Bricking,
    max_bytes: u64,
    finest_spacing: bool,
    progress: &Progress,
) -> anyhow::Result<Option<(Volume, BrickedImage)>> {
    if bricking == Bricking::Never || !zarr::is_zarr(spec) {
        return Ok(None);
    }
    let source = Source::parse(spec).map_err(|e| anyhow!("{spec}: {e}"))?;
    if source.level.is_some() {
        return Ok(None);
    }
    let image = zarr::open(&source).map_err(|e| anyhow!("{spec}: {e}"))?;
    let Some(finest) = image.levels.first() else {
        anyhow::bail!("{spec}: the image has no levels");
    };
    let voxels = finest.dims.iter().product::<u64>();
    // r32float texels for every type but u8 (the reader keeps u8 as u8).
    let reader = image.level_reader(0).map_err(|e| anyhow!("{spec}: {e}"))?;
    let bytes_per_voxel = if reader.is_u8() { 1 } else { 4 };
    if bricking == Bricking::WhenTooLarge && voxels.saturating_mul(bytes_per_voxel) <= max_bytes {
        return Ok(None);
    }
    let spacing = finest.spacing;
    // The finest level that fits both the budget and the stand-in's voxel cap.
    let stand_in_level = (0..image.levels.len())
        .find(|&k| {
            let voxels = image.levels[k].dims.iter().product::<u64>();
            voxels <= STAND_IN_VOXELS && voxels.saturating_mul(bytes_per_voxel) <= max_bytes
        })
        .unwrap_or(image.levels.len() - 1);
    let name = source.name();
    let limits = Limits::default();
    let mut stand_in = image
        .read_level(stand_in_level, &name, &limits, progress)
        .map_err(|e| anyhow!("{spec}: {e}"))?;
    if finest_spacing {
        stand_in = stand_in
            .with_spacing(spacing)
            .map_err(|e| anyhow!("{spec}: {e}"))?;
    }
    let bricks = ZarrBricks::new(&image, &limits, progress).map_err(|e| anyhow!("{spec}: {e}"))?;
    Ok(Some((
        stand_in,
        BrickedImage {
            source: Arc::new(bricks),
            spacing,
        },
    )))
}
