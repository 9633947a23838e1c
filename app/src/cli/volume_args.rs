//! The `VOLUME` argument shared by every subcommand, with the flags a headerless raw file needs.

use anyhow::Context as _;
use voltf_core::channels::MultiVolume;
use voltf_core::io::{Endian, LoadOptions, RawSpec};
use voltf_core::{Progress, Volume, VoxelType};

/// Which volume to read.
#[derive(Debug, clap::Args)]
pub struct VolumeArgs {
    /// A volume file (.nrrd .nhdr .mha .mhd .nii .nii.gz .dcm .tif .tiff .raw), a folder of
    /// DICOM or TIFF slices, several DICOM files of one series, or `sample:NAME[?size=N]`
    /// (hydrogen, marschner-lobb, phantom).
    #[arg(required = true, num_args = 1..)]
    pub volume: Vec<String>,

    /// Voxel spacing along x,y,z in world units, replacing the file's (or its
    /// `VOLUME.spacing.json` sidecar's): for files that do not carry one, such as TIFF stacks.
    #[arg(long, value_name = "SX,SY,SZ", value_delimiter = ',')]
    pub spacing: Option<Vec<f64>>,

    /// Which channel of a multi-channel image to use, from 0 (`voltf info` counts them);
    /// default 0. An OME-Zarr image names its channel in the path instead (`….zarr?channel=C`).
    #[arg(long, value_name = "C")]
    pub channel: Option<usize>,

    /// Raw file: voxels along x,y,z (makes VOLUME a headerless raw file).
    #[arg(long, value_name = "X,Y,Z", value_delimiter = ',')]
    pub raw_dims: Option<Vec<u64>>,

    /// Raw file: voxel type.
    #[arg(long, value_name = "u8|u16|i16|f32", requires = "raw_dims")]
    pub raw_type: Option<String>,

    /// Raw file: spacing along x,y,z in world units (default 1,1,1).
    #[arg(
        long,
        value_name = "SX,SY,SZ",
        value_delimiter = ',',
        requires = "raw_dims"
    )]
    pub raw_spacing: Option<Vec<f64>>,

    /// Raw file: byte order.
    #[arg(
        long,
        value_name = "little|big",
        default_value = "little",
        requires = "raw_dims"
    )]
    pub raw_endian: String,

    /// Raw file: bytes to skip before the voxels.
    #[arg(long, value_name = "BYTES", default_value_t = 0, requires = "raw_dims")]
    pub raw_header_bytes: u64,
}

impl VolumeArgs {
    /// The raw layout given by the `--raw-*` flags, if any.
    pub fn raw_spec(&self) -> anyhow::Result<Option<RawSpec>> {
        let Some(dims) = &self.raw_dims else {
            return Ok(None);
        };
        let dims: [u64; 3] = dims.as_slice().try_into().map_err(|_| {
            anyhow::anyhow!("--raw-dims needs three numbers X,Y,Z, got {}", dims.len())
        })?;
        let type_name = self
            .raw_type
            .as_deref()
            .context("--raw-type is required with --raw-dims")?;
        let ty = VoxelType::from_name(type_name)
            .with_context(|| format!("--raw-type {type_name:?}: expected u8, u16, i16 or f32"))?;
        let endian = match self.raw_endian.as_str() {
            "little" => Endian::Little,
            "big" => Endian::Big,
            other => anyhow::bail!("--raw-endian {other:?}: expected little or big"),
        };
        let spacing = match &self.raw_spacing {
            None => [1.0; 3],
            Some(s) => s.as_slice().try_into().map_err(|_| {
                anyhow::anyhow!(
                    "--raw-spacing needs three numbers SX,SY,SZ, got {}",
                    s.len()
                )
            })?,
        };
        Ok(Some(RawSpec {
            dims,
            ty,
            endian,
            spacing,
            header_bytes: self.raw_header_bytes,
        }))
    }

    /// Every channel of the image (one for a file without a channel axis, and for DICOM).
    pub fn load_channels(&self, progress: &Progress) -> anyhow::Result<MultiVolume> {
        if self.volume.len() > 1 {
            return self.load_one(progress).map(MultiVolume::single);
        }
        let options = self.options()?;
        Ok(voltf_core::io::load_channels(
            &self.volume[0],
            &options,
            progress,
        )?)
    }

    /// The load options the flags give.
    fn options(&self) -> anyhow::Result<LoadOptions> {
        let spacing = match &self.spacing {
            None => None,
            Some(s) => Some(<[f64; 3]>::try_from(s.as_slice()).map_err(|_| {
                anyhow::anyhow!("--spacing needs three numbers SX,SY,SZ, got {}", s.len())
            })?),
        };
        Ok(LoadOptions {
            raw: self.raw_spec()?,
            spacing,
            ..LoadOptions::default()
        })
    }

    /// Refuses `--channel` for an OME-Zarr image, which names its channel in its path.
    pub fn check_channel_flag(&self) -> anyhow::Result<()> {
        if let (Some(c), [spec]) = (self.channel, self.volume.as_slice()) {
            anyhow::ensure!(
                !voltf_core::io::zarr::is_zarr(spec),
                "{spec}: name an OME-Zarr image's channel in its path (…?channel={c}), not with \
                 --channel"
            );
        }
        Ok(())
    }

    /// Loads the volume: `--channel`'s channel of a multi-channel image, else channel 0.
    pub fn load(&self, progress: &Progress) -> anyhow::Result<Volume> {
        self.check_channel_flag()?;
        if let Some(c) = self.channel {
            let spec = &self.volume[0];
            let image = self.load_channels(progress)?;
            let count = image.len();
            return image.into_channels().into_iter().nth(c).ok_or_else(|| {
                anyhow::anyhow!(
                    "{spec}: --channel {c}, but the image has {count} channel{} (0 to {})",
                    if count == 1 { "" } else { "s" },
                    count - 1
                )
            });
        }
        self.load_one(progress)
    }

    /// Loads channel 0 of the volume (every file of a DICOM list).
    fn load_one(&self, progress: &Progress) -> anyhow::Result<Volume> {
        let options = self.options()?;
        let volume = if self.volume.len() > 1 {
            anyhow::ensure!(
                options.raw.is_none(),
                "--raw-dims takes one file, not {}",
                self.volume.len()
            );
            let files: Vec<_> = self.volume.iter().map(std::path::PathBuf::from).collect();
            voltf_core::io::load_dicom_files(&files, &options, progress)?
        } else {
            voltf_core::io::load(&self.volume[0], &options, progress)?
        };
        Ok(volume)
    }
}
