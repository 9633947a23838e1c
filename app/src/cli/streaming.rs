//! Chunked images read slab by slab: `histogram --streamed`, and any subcommand whose volume is
//! an OME-Zarr image that does not fit in memory (the reader refuses the whole read before
//! allocating it; [`voltf_core::memory`]), which then streams by itself as the workbench does.

use voltf_core::histogram::streamed::{StreamedHistograms, histograms};
use voltf_core::io::zarr;
use voltf_core::{LoadError, Problem, Progress, VoxelType};

use super::volume_args::VolumeArgs;

/// A level's statistics, streamed, with what a subcommand reports of the level.
pub struct Streamed {
    /// The image's name (its folder or the URL's last part), as a whole read names the volume.
    pub name: String,
    /// The level's voxels along x, y, z.
    pub dims: [u64; 3],
    /// The level's spacing.
    pub spacing: [f64; 3],
    /// The voxel type its values are kept as.
    pub voxel_type: VoxelType,
    /// The statistics.
    pub stats: StreamedHistograms,
    /// Seconds to open the image and its level.
    pub open_s: f64,
}

/// The OME-Zarr source of `volume` when `error` is its whole read refused for memory: what a
/// subcommand then streams.
pub fn instead_of<'a>(error: &anyhow::Error, volume: &'a VolumeArgs) -> Option<&'a str> {
    let load = error.downcast_ref::<LoadError>()?;
    let [spec] = volume.volume.as_slice() else {
        return None;
    };
    (matches!(load.problem, Problem::Memory { .. }) && zarr::is_zarr(spec)).then(|| {
        super::common::note(
            std::path::Path::new(spec),
            &format!("{}: streaming the image slab by slab instead", load.problem),
        );
        spec.as_str()
    })
}

/// Streams the 1D histogram and boundary statistics of `bins` and the 2D histogram of `bins ×
/// gradient_bins` of the OME-Zarr `spec` (its finest level, or `?level=N`).
pub fn stream(
    spec: &str,
    bins: usize,
    gradient_bins: usize,
    progress: &Progress,
) -> anyhow::Result<Streamed> {
    let started = std::time::Instant::now();
    let source = zarr::Source::parse(spec).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    let image = zarr::open(&source).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    let reader = image
        .level_reader(source.level.unwrap_or(0))
        .map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    let open_s = started.elapsed().as_secs_f64();
    let stats = histograms(&reader, bins, bins, gradient_bins, progress)
        .map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    Ok(Streamed {
        name: source.name(),
        dims: reader.dims,
        spacing: reader.spacing,
        voxel_type: reader.voxel_type(),
        stats,
        open_s,
    })
}

/// A volume's name and diagonal (world units) without reading its voxels when it is an
/// OME-Zarr (its level's metadata), else from the volume read whole.
pub fn extent(volume: &VolumeArgs, progress: &Progress) -> anyhow::Result<(String, f64)> {
    if let [spec] = volume.volume.as_slice()
        && zarr::is_zarr(spec)
    {
        let source = zarr::Source::parse(spec).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
        let image = zarr::open(&source).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
        let reader = image
            .level_reader(source.level.unwrap_or(0))
            .map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
        let diagonal = (0..3)
            .map(|a| (reader.dims[a] as f64 * reader.spacing[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        return Ok((source.name(), diagonal));
    }
    let loaded = volume.load(progress)?;
    Ok((loaded.name().to_owned(), loaded.diagonal_world()))
}
