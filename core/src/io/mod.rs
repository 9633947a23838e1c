//! Reading volumes from files (NRRD, MetaImage, NIfTI-1, DICOM series, TIFF files and stacks,
//! VTK image data, raw) and built-in samples, and writing NRRD.
//!
//! [`load`] takes what a user types: a file path, a folder (of TIFF slices, else DICOM files), an
//! OME-Zarr folder or URL (`….zarr[?level=N]`, see [`zarr`]) or `sample:NAME?size=N`, and picks the reader by extension (or by the file's magic bytes when the
//! extension says nothing). A spacing from [`LoadOptions::spacing`] or a sidecar
//! (`PATH.spacing.json`, `{"spacing": [sx, sy, sz]}`) replaces the file's. [`load_channels`]
//! keeps every channel of an image with a channel axis (a 4D NRRD or NIfTI, a MetaImage's
//! channels, an ImageJ hyperstack TIFF, an OME-Zarr's `c` axis), where [`load`] keeps channel 0.

pub mod decode;
pub mod dicom;
mod dicom_scan;
pub mod http_store;
mod local_store;
pub mod metaimage;
pub mod nifti;
pub mod nrrd;
pub mod nrrd_write;
mod paths;
pub mod raw;
mod spacing;
mod text;
pub mod tiff;
pub mod vtk;
pub mod zarr;
pub mod zarr_bricks;
mod zarr_codecs;

use std::path::{Path, PathBuf};

pub use decode::{Endian, FileType};
pub use raw::RawSpec;
pub use spacing::sidecar_path as spacing_sidecar_path;

use crate::channels::MultiVolume;
use crate::{Limits, LoadError, Problem, Progress, Volume};

/// Options for [`load`].
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Size limits checked before allocating.
    pub limits: Limits,
    /// Layout of a headerless raw file; without it a `.raw` file needs a `.raw.json` sidecar.
    pub raw: Option<RawSpec>,
    /// Voxel spacing along x, y, z in world units, replacing what the file (or a sidecar)
    /// says: for formats whose files do not carry it (TIFF stacks).
    pub spacing: Option<[f64; 3]>,
}

/// The file formats voltf reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// NRRD, attached (`.nrrd`) or detached (`.nhdr`).
    Nrrd,
    /// MetaImage (`.mha`, or `.mhd` with its data file).
    MetaImage,
    /// NIfTI-1 (`.nii`, `.nii.gz`).
    Nifti,
    /// A DICOM file or a folder of them.
    Dicom,
    /// Headerless raw samples.
    Raw,
    /// A TIFF file, its pages the z slices.
    Tiff,
    /// VTK XML image data (`.vti`).
    Vti,
    /// Legacy VTK structured points (`.vtk`).
    LegacyVtk,
}

/// Loads a volume from what a user typed: a path to a file, a DICOM folder, or
/// `sample:NAME[?size=N]`.
pub fn load(spec: &str, options: &LoadOptions, progress: &Progress) -> Result<Volume, LoadError> {
    if let Some(rest) = spec.strip_prefix("sample:") {
        let sample = crate::sample::SampleSpec::parse(rest)
            .map_err(|message| LoadError::new(spec, Problem::Header(message)))?;
        let volume = sample
            .generate(options.limits, progress)
            .map_err(|problem| LoadError::new(spec, problem))?;
        return spacing::apply(volume, Path::new(spec), options.spacing, false);
    }
    if zarr::is_zarr(spec) {
        let volume = zarr::read(spec, &options.limits, progress)?;
        return spacing::apply(volume, Path::new(spec), options.spacing, false);
    }
    load_path(Path::new(spec), options, progress)
}

/// Loads every channel of an image: a NRRD's or NIfTI's channel axis (see
/// [`nrrd::read_channels`], [`nifti::read_channels`]), a MetaImage's
/// `ElementNumberOfChannels` ([`metaimage::read_channels`]), an ImageJ hyperstack's channels
/// ([`tiff::read_file_channels`]), an OME-Zarr's `c` axis unless the
/// query names one channel ([`zarr::read_channels`]); every other source is one channel, as
/// [`load`] reads it. Each channel gets the spacing [`load`] would give the volume.
pub fn load_channels(
    spec: &str,
    options: &LoadOptions,
    progress: &Progress,
) -> Result<MultiVolume, LoadError> {
    let path = Path::new(spec);
    if zarr::is_zarr(spec) {
        let image = zarr::read_channels(spec, &options.limits, progress)?;
        let channels = image
            .into_channels()
            .into_iter()
            .map(|v| spacing::apply(v, path, options.spacing, false))
            .collect::<Result<Vec<_>, _>>()?;
        return MultiVolume::new(channels).map_err(|e| LoadError::header(path, e.to_string()));
    }
    let format = if spec.starts_with("sample:") || options.raw.is_some() || path.is_dir() {
        None
    } else {
        detect_format(path)?
    };
    let image = match format {
        Some(Format::Nrrd) => nrrd::read_channels(path, &options.limits, progress)?,
        Some(Format::Nifti) => nifti::read_channels(path, &options.limits, progress)?,
        Some(Format::Tiff) => tiff::read_file_channels(path, &options.limits, progress)?,
        Some(Format::MetaImage) => metaimage::read_channels(path, &options.limits, progress)?,
        _ => return load(spec, options, progress).map(MultiVolume::single),
    };
    let channels = image
        .into_channels()
        .into_iter()
        .map(|v| spacing::apply(v, path, options.spacing, true))
        .collect::<Result<Vec<_>, _>>()?;
    MultiVolume::new(channels).map_err(|e| LoadError::header(path, e.to_string()))
}

/// Loads a volume from a file or a folder (TIFF slices or a DICOM series), with the spacing of
/// [`LoadOptions::spacing`] or the path's sidecar where there is one.
pub fn load_path(
    path: &Path,
    options: &LoadOptions,
    progress: &Progress,
) -> Result<Volume, LoadError> {
    let volume = read_path(path, options, progress)?;
    spacing::apply(volume, path, options.spacing, true)
}

fn read_path(path: &Path, options: &LoadOptions, progress: &Progress) -> Result<Volume, LoadError> {
    let limits = &options.limits;
    if let Some(raw) = &options.raw {
        return raw::read(path, raw, limits, progress);
    }
    let meta = std::fs::metadata(path).map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    if meta.is_dir() {
        let slices = tiff::slices_in(path)?;
        if !slices.is_empty() {
            return tiff::read_slices(path, &slices, limits, progress);
        }
        return dicom::read_folder(path, limits, progress);
    }
    let Some(format) = detect_format(path)? else {
        return Err(LoadError::new(
            path,
            Problem::Unsupported(
                "file format: expected .nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz, .hdr, .dcm, .tif, .tiff, .vti, \
                 .vtk, a folder of DICOM or TIFF slices, or .raw with a layout (a .raw.json sidecar or --raw-* flags)"
                    .into(),
            ),
        ));
    };
    match format {
        Format::Nrrd => nrrd::read(path, limits, progress),
        Format::MetaImage => metaimage::read(path, limits, progress),
        Format::Nifti => nifti::read(path, limits, progress),
        Format::Dicom => dicom::read_series(&[path.to_path_buf()], path, limits, progress),
        Format::Tiff => tiff::read_file(path, limits, progress),
        Format::Vti => vtk::vti::read(path, limits, progress),
        Format::LegacyVtk => vtk::legacy::read(path, limits, progress),
        Format::Raw => {
            let spec = raw::read_sidecar(path)?;
            raw::read(path, &spec, limits, progress)
        }
    }
}

/// Loads one volume from an explicit list of DICOM slice files.
pub fn load_dicom_files(
    files: &[PathBuf],
    options: &LoadOptions,
    progress: &Progress,
) -> Result<Volume, LoadError> {
    let label = files
        .first()
        .map_or_else(|| PathBuf::from("(no files)"), Clone::clone);
    let volume = dicom::read_series(files, &label, &options.limits, progress)?;
    spacing::apply(volume, &label, options.spacing, false)
}

/// Picks the format from the extension, falling back to the file's magic bytes.
pub fn detect_format(path: &Path) -> Result<Option<Format>, LoadError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let by_ext = [
        (".nrrd", Format::Nrrd),
        (".nhdr", Format::Nrrd),
        (".mha", Format::MetaImage),
        (".mhd", Format::MetaImage),
        (".nii", Format::Nifti),
        (".nii.gz", Format::Nifti),
        (".hdr", Format::Nifti),
        (".hdr.gz", Format::Nifti),
        (".dcm", Format::Dicom),
        (".dicom", Format::Dicom),
        (".raw", Format::Raw),
        (".tif", Format::Tiff),
        (".tiff", Format::Tiff),
        (".vti", Format::Vti),
        (".vtk", Format::LegacyVtk),
    ];
    if let Some((_, f)) = by_ext.iter().find(|(ext, _)| name.ends_with(ext)) {
        return Ok(Some(*f));
    }
    // Sniff the first bytes.
    let mut head = vec![0u8; 352];
    let n = {
        use std::io::Read;
        let mut file =
            std::fs::File::open(path).map_err(|e| LoadError::new(path, Problem::Io(e)))?;
        let mut got = 0;
        loop {
            match file.read(&mut head[got..]) {
                Ok(0) => break got,
                Ok(k) => {
                    got += k;
                    if got == head.len() {
                        break got;
                    }
                }
                Err(e) => return Err(LoadError::new(path, Problem::Io(e))),
            }
        }
    };
    let head = &head[..n];
    // Classic and BigTIFF, either byte order.
    if [b"II*\0", b"MM\0*", b"II+\0", b"MM\0+"]
        .iter()
        .any(|magic| head.starts_with(*magic))
    {
        return Ok(Some(Format::Tiff));
    }
    if head.starts_with(b"# vtk DataFile") {
        return Ok(Some(Format::LegacyVtk));
    }
    let text_head = String::from_utf8_lossy(head);
    if text_head.contains("<VTKFile") && text_head.contains("ImageData") {
        return Ok(Some(Format::Vti));
    }
    if head.starts_with(b"NRRD") {
        return Ok(Some(Format::Nrrd));
    }
    if head.len() >= 132 && &head[128..132] == b"DICM" {
        return Ok(Some(Format::Dicom));
    }
    if head.len() >= 348 && (&head[344..348] == b"n+1\0" || &head[344..348] == b"ni1\0") {
        return Ok(Some(Format::Nifti));
    }
    let text = String::from_utf8_lossy(head);
    if text.starts_with("ObjectType") || text.starts_with("NDims") {
        return Ok(Some(Format::MetaImage));
    }
    Ok(None)
}
