//! Headerless raw volumes: the layout comes from a [`RawSpec`] the caller gives (CLI flags) or
//! from a JSON sidecar `<file>.json` beside the raw file (`head.raw` → `head.raw.json`):
//!
//! ```json
//! {"dims": [256, 256, 128], "type": "u16", "endian": "little", "spacing": [1, 1, 2], "header_bytes": 0}
//! ```
//!
//! `type` is one of `u8`, `u16`, `i16`, `f32`; `endian` (default little), `spacing` (default 1)
//! and `header_bytes` (default 0) are optional, and unknown keys are refused.

use std::ffi::OsString;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::atomic_write::{WriteError, write_atomically};
use crate::io::decode::{DataSpec, Endian, FileType, read_raw_file};
use crate::io::paths::file_name;
use crate::{Limits, LoadError, Problem, Progress, Volume, VoxelType};

/// Largest sidecar read, in bytes (a real one is under 200).
const MAX_SIDECAR_BYTES: u64 = 1 << 16;

/// The layout of a headerless raw file.
#[derive(Clone, Debug, PartialEq)]
pub struct RawSpec {
    /// Voxels along x, y, z.
    pub dims: [u64; 3],
    /// Stored type.
    pub ty: VoxelType,
    /// Byte order.
    pub endian: Endian,
    /// Spacing in world units.
    pub spacing: [f64; 3],
    /// Bytes to skip before the data.
    pub header_bytes: u64,
}

impl RawSpec {
    /// A layout of `dims` voxels of type `ty`: little-endian, spacing 1, no header.
    #[must_use]
    pub fn new(dims: [u64; 3], ty: VoxelType) -> Self {
        Self {
            dims,
            ty,
            endian: Endian::Little,
            spacing: [1.0; 3],
            header_bytes: 0,
        }
    }
}

/// The sidecar as JSON spells it.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    dims: [u64; 3],
    #[serde(rename = "type")]
    ty: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    endian: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    spacing: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    header_bytes: Option<u64>,
}

/// Reads a raw file laid out as `spec` says.
///
/// The file must hold exactly `spec.header_bytes` plus the voxel data: a shorter file is
/// truncated, a longer one means the layout is wrong.
pub fn read(
    path: &Path,
    spec: &RawSpec,
    limits: &Limits,
    progress: &Progress,
) -> Result<Volume, LoadError> {
    let err = |problem| LoadError::new(path, problem);
    progress.check().map_err(|c| err(c.into()))?;
    let count = limits.check_dims(&spec.dims).map_err(err)?;
    if !crate::volume::spacing_is_valid(spec.spacing) {
        return Err(LoadError::header(
            path,
            crate::volume::VolumeError::Spacing(spec.spacing).to_string(),
        ));
    }
    let data_spec = DataSpec {
        count,
        ty: FileType::from(spec.ty),
        endian: spec.endian,
    };
    let Some(expected) = data_spec.byte_len() else {
        return Err(LoadError::header(
            path,
            "the voxel data size overflows 64 bits",
        ));
    };
    let file = File::open(path).map_err(|e| err(Problem::Io(e)))?;
    let len = file.metadata().map_err(|e| err(Problem::Io(e)))?.len();
    let Some(available) = len.checked_sub(spec.header_bytes) else {
        return Err(err(Problem::Truncated { expected, found: 0 }));
    };
    let mut reader = BufReader::with_capacity(super::decode::READ_BUFFER_BYTES, file);
    reader
        .seek(SeekFrom::Start(spec.header_bytes))
        .map_err(|e| err(Problem::Io(e)))?;
    let data = read_raw_file(path, reader, &data_spec, available, progress)?;
    let dims = spec.dims.map(|d| d as usize); // Bounded by `check_dims`.
    Volume::new(file_name(path), dims, spec.spacing, data)
        .map_err(|e| LoadError::header(path, e.to_string()))
}

/// The sidecar path for a raw file: its full name with `.json` appended.
#[must_use]
pub fn sidecar_path(raw_path: &Path) -> PathBuf {
    let mut name = OsString::from(raw_path.as_os_str());
    name.push(".json");
    PathBuf::from(name)
}

/// Reads the `.raw.json` sidecar next to `path`; errors name the sidecar.
pub fn read_sidecar(path: &Path) -> Result<RawSpec, LoadError> {
    let sidecar = sidecar_path(path);
    let file = File::open(&sidecar).map_err(|e| {
        LoadError::header(
            &sidecar,
            format!(
                "cannot read the layout sidecar that the raw file {} needs: {e}",
                path.display()
            ),
        )
    })?;
    let mut text = Vec::new();
    file.take(MAX_SIDECAR_BYTES + 1)
        .read_to_end(&mut text)
        .map_err(|e| LoadError::new(&sidecar, Problem::Io(e)))?;
    if text.len() as u64 > MAX_SIDECAR_BYTES {
        return Err(LoadError::header(
            &sidecar,
            format!("the sidecar is larger than {MAX_SIDECAR_BYTES} bytes"),
        ));
    }
    let parsed: Sidecar = serde_json::from_slice(&text)
        .map_err(|e| LoadError::header(&sidecar, format!("invalid raw layout JSON: {e}")))?;
    let Some(ty) = VoxelType::from_name(&parsed.ty) else {
        return Err(LoadError::new(
            &sidecar,
            Problem::Unsupported(format!(
                "raw voxel type `{}` (expected u8, u16, i16 or f32)",
                parsed.ty
            )),
        ));
    };
    let endian = match parsed.endian.as_deref() {
        None | Some("little") => Endian::Little,
        Some("big") => Endian::Big,
        Some(other) => {
            return Err(LoadError::header(
                &sidecar,
                format!("endian `{other}` is neither `little` nor `big`"),
            ));
        }
    };
    let spacing = parsed.spacing.unwrap_or([1.0; 3]);
    if !crate::volume::spacing_is_valid(spacing) {
        return Err(LoadError::header(
            &sidecar,
            crate::volume::VolumeError::Spacing(spacing).to_string(),
        ));
    }
    Ok(RawSpec {
        dims: parsed.dims,
        ty,
        endian,
        spacing,
        header_bytes: parsed.header_bytes.unwrap_or(0),
    })
}

/// Writes the sidecar describing `spec` next to `raw_path` (atomically) and returns its path.
pub fn write_sidecar(spec: &RawSpec, raw_path: &Path) -> Result<PathBuf, WriteError> {
    let sidecar = sidecar_path(raw_path);
    let json = Sidecar {
        dims: spec.dims,
        ty: spec.ty.name().to_owned(),
        endian: Some(
            match spec.endian {
                Endian::Little => "little",
                Endian::Big => "big",
            }
            .to_owned(),
        ),
        spacing: Some(spec.spacing),
        header_bytes: Some(spec.header_bytes),
    };
    let text =
        serde_json::to_string_pretty(&json).map_err(|e| WriteError::new(&sidecar, e.into()))?;
    write_atomically(&sidecar, |out| {
        out.write_all(text.as_bytes())?;
        out.write_all(b"\n")
    })?;
    Ok(sidecar)
}
