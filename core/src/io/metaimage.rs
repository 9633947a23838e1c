//! `MetaImage` reader: `.mha` (voxels after `ElementDataFile = LOCAL`) and `.mhd` with a separate
//! data file (relative to the header's folder); raw or zlib-compressed (`CompressedData = True`),
//! binary or ASCII, either byte order.
//!
//! Keys are matched case-insensitively. The dimensions are checked against the [`Limits`]
//! before any voxel buffer is allocated, and the voxels are read with [`read_voxels`], which
//! refuses truncated data and data the header does not account for.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use crate::channels::{self, ChannelLayout, MAX_CHANNELS, MultiVolume};
use crate::io::decode::{
    Backing, DataSpec, DataStart, EarlyEnd, Endian, FileType, read_raw_file, read_voxels,
    seek_uncompressed,
};
use crate::io::paths::{file_name, resolve_data_file};
use crate::io::text::{next_line, read_text_voxels};
use crate::{Limits, LoadError, Orientation, Problem, Progress, Volume, VoxelData};

/// Where the voxels are.
#[derive(Debug)]
enum DataFile {
    /// Right after the header line `ElementDataFile = LOCAL`.
    Local,
    /// In this file.
    Separate(PathBuf),
}

/// The keys of a `MetaImage` header that voltf uses.
#[derive(Debug, Default)]
struct Header {
    ndims: Option<usize>,
    dims: Option<Vec<u64>>,
    ty: Option<FileType>,
    spacing: Option<Vec<f64>>,
    size: Option<Vec<f64>>,
    origin: Option<Vec<f64>>,
    matrix: Option<Vec<f64>>,
    big_endian: Option<bool>,
    compressed: bool,
    compressed_size: Option<u64>,
    binary: bool,
    data_offset: Option<i64>,
    channels: Option<u64>,
    /// An `AnatomicalOrientation` was given: the file is a patient image, and MetaImage (as ITK
    /// writes it) places patient images in LPS whatever that field's letters say.
    anatomical: bool,
}

/// Reads a `MetaImage` volume (`.mha` or `.mhd`).
pub fn read(path: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    read_channels(path, limits, progress).map(MultiVolume::into_first)
}

/// Reads every channel of a MetaImage: `ElementNumberOfChannels` (1 to [`MAX_CHANNELS`])
/// samples per voxel, side by side.
pub fn read_channels(
    path: &Path,
    limits: &Limits,
    progress: &Progress,
) -> Result<MultiVolume, LoadError> {
    let mut reader = super::decode::open_buffered(path, progress)?;
    let (header, data_file, header_len) = parse_header(path, &mut reader)?;
    let bad = |message: String| LoadError::header(path, message);

    let Some(dims) = &header.dims else {
        return Err(bad("missing `DimSize`".into()));
    };
    let ndims = header.ndims.unwrap_or(dims.len());
    if ndims != dims.len() {
        return Err(bad(format!(
            "`DimSize` lists {} axes but `NDims` is {ndims}",
            dims.len()
        )));
    }
    // A 4D image whose last (slowest) axis has size 1 is laid out like a 3D one.
    let dims3 = match dims.as_slice() {
        [x, y, z] | [x, y, z, 1] => [*x, *y, *z],
        _ => {
            return Err(LoadError::new(
                path,
                Problem::Unsupported(format!(
                    "MetaImage with NDims = {ndims} and DimSize {dims:?}: voltf reads 3D volumes"
                )),
            ));
        }
    };
    let voxels = limits
        .check_dims(&dims3)
        .map_err(|problem| LoadError::new(path, problem))?;
    let channels = header.channels.unwrap_or(1);
    if !(1..=MAX_CHANNELS as u64).contains(&channels) {
        return Err(LoadError::new(
            path,
            Problem::Unsupported(format!(
                "ElementNumberOfChannels = {channels}: voltf reads 1 to {MAX_CHANNELS}"
            )),
        ));
    }
    let count = voxels
        .checked_mul(channels)
        .filter(|&n| n <= limits.max_voxels)
        .ok_or_else(|| {
            LoadError::new(
                path,
                Problem::Dimensions {
                    dims: dims.clone(),
                    reason: format!(
                        "{channels} channels of {voxels} voxels exceed the limit of {} voxels",
                        limits.max_voxels
                    ),
                },
            )
        })?;
    let Some(ty) = header.ty else {
        return Err(bad("missing `ElementType`".into()));
    };
    let spacing = spacing(path, &header, ndims)?;
    let orientation = orientation(path, &header, ndims)?;
    let spec = DataSpec {
        count,
        ty,
        endian: if header.big_endian.unwrap_or(false) {
            Endian::Big
        } else {
            Endian::Little
        },
    };
    if spec.byte_len().is_none() {
        return Err(bad("the voxel data size overflows 64 bits".into()));
    }

    let data = match &data_file {
        DataFile::Local => read_data(path, reader, header_len, &header, &spec, progress)?,
        DataFile::Separate(data_path) => {
            let file = File::open(data_path).map_err(|e| {
                bad(format!(
                    "cannot open the data file {} named by `ElementDataFile`: {e}",
                    data_path.display()
                ))
            })?;
            read_data(
                data_path,
                BufReader::with_capacity(super::decode::READ_BUFFER_BYTES, file),
                0,
                &header,
                &spec,
                progress,
            )?
        }
    };

    let dims = dims3.map(|d| d as usize); // Bounded by `check_dims`.
    let data = channels::split(
        data,
        voxels as usize,
        channels as usize,
        ChannelLayout::Interleaved,
    );
    channels::volumes(&file_name(path), dims, spacing, orientation, data)
        .map_err(|e| bad(e.to_string()))
}

/// Parses `Key = Value` lines up to and including `ElementDataFile`, which must come last.
fn parse_header(
    path: &Path,
    reader: &mut BufReader<File>,
) -> Result<(Header, DataFile, u64), LoadError> {
    let mut header = Header {
        binary: true,
        ..Header::default()
    };
    let mut consumed = 0;
    let mut line_no = 0;
    loop {
        let Some(line) = next_line(path, reader, &mut consumed)? else {
            let message = if line_no == 0 {
                "the file is empty".to_owned()
            } else {
                "the header ends without an `ElementDataFile` line".to_owned()
            };
            return Err(LoadError::header(path, message));
        };
        line_no += 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let bad = |message: String| LoadError::header(path, format!("line {line_no}: {message}"));
        let Some((key, value)) = trimmed.split_once('=') else {
            let shown: String = trimmed.chars().take(40).collect();
            return Err(bad(format!("`{shown}` is not a `Key = Value` line")));
        };
        let key = key.trim().to_ascii_lowercase();
        let value = value.trim();
        if key == "elementdatafile" {
            let data_file = data_file(path, value)?;
            return Ok((header, data_file, consumed));
        }
        parse_key(&mut header, &key, value).map_err(|problem| match problem {
            Problem::Header(message) => bad(message),
            other => LoadError::new(path, other),
        })?;
    }
}

/// Stores one `Key = Value` pair (key lower-cased); unknown keys are ignored.
fn parse_key(header: &mut Header, key: &str, value: &str) -> Result<(), Problem> {
    let header_err = |message: String| Problem::Header(message);
    let whole = |v: &str| {
        v.parse::<u64>()
            .map_err(|_| header_err(format!("{key} = `{v}` is not a whole number")))
    };
    let numbers = |v: &str| {
        v.split_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| header_err(format!("{key}: `{t}` is not a finite number")))
            })
            .collect::<Result<Vec<_>, _>>()
    };
    let boolean = |v: &str| match v.to_ascii_lowercase().as_str() {
        "true" | "1" | "yes" => Ok(true),
        "false" | "0" | "no" => Ok(false),
        _ => Err(header_err(format!(
            "{key} = `{v}` is neither True nor False"
        ))),
    };
    match key {
        "ndims" => header.ndims = Some(whole(value)? as usize),
        "dimsize" => {
            let dims = value
                .split_whitespace()
                .map(|t| {
                    t.parse::<u64>().map_err(|_| {
                        header_err(format!(
                            "DimSize: `{t}` is not a whole number that fits 64 bits"
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            header.dims = Some(dims);
        }
        "elementtype" => header.ty = Some(parse_type(value)?),
        "elementspacing" => header.spacing = Some(numbers(value)?),
        "elementsize" => header.size = Some(numbers(value)?),
        "offset" | "position" | "origin" => header.origin = Some(numbers(value)?),
        "transformmatrix" | "orientation" | "rotation" => header.matrix = Some(numbers(value)?),
        "binarydatabyteordermsb" | "elementbyteordermsb" => {
            header.big_endian = Some(boolean(value)?);
        }
        "binarydata" => header.binary = boolean(value)?,
        "compresseddata" => header.compressed = boolean(value)?,
        "compresseddatasize" => header.compressed_size = Some(whole(value)?),
        "headersize" => {
            header.data_offset = Some(value.parse::<i64>().ok().filter(|&n| n >= -1).ok_or_else(
                || header_err(format!("HeaderSize = `{value}` is not a whole number ≥ -1")),
            )?);
        }
        "elementnumberofchannels" => header.channels = Some(whole(value)?),
        "anatomicalorientation" => header.anatomical = !value.trim().starts_with('?'),
        _ => {}
    }
    Ok(())
}

/// Maps a `MET_*` element type to a [`FileType`].
fn parse_type(value: &str) -> Result<FileType, Problem> {
    Ok(match value.to_ascii_uppercase().as_str() {
        "MET_CHAR" | "MET_INT8" => FileType::I8,
        "MET_UCHAR" | "MET_UINT8" => FileType::U8,
        "MET_SHORT" | "MET_INT16" => FileType::I16,
        "MET_USHORT" | "MET_UINT16" => FileType::U16,
        // MetaIO's MET_LONG and MET_ULONG are 4 bytes.
        "MET_INT" | "MET_LONG" | "MET_INT32" => FileType::I32,
        "MET_UINT" | "MET_ULONG" | "MET_UINT32" => FileType::U32,
        "MET_LONG_LONG" | "MET_INT64" => FileType::I64,
        "MET_ULONG_LONG" | "MET_UINT64" => FileType::U64,
        "MET_FLOAT" => FileType::F32,
        "MET_DOUBLE" => FileType::F64,
        _ => {
            return Err(Problem::Unsupported(format!(
                "MetaImage ElementType `{value}`"
            )));
        }
    })
}

/// Resolves an `ElementDataFile` value.
fn data_file(path: &Path, value: &str) -> Result<DataFile, LoadError> {
    if value.eq_ignore_ascii_case("local") {
        return Ok(DataFile::Local);
    }
    resolve_data_file(path, value, "ElementDataFile =", "MetaImage").map(DataFile::Separate)
}

/// The first three of `ElementSpacing` (or `ElementSize`), 1 when absent.
fn spacing(path: &Path, header: &Header, ndims: usize) -> Result<[f64; 3], LoadError> {
    let (key, values) = match (&header.spacing, &header.size) {
        (Some(s), _) => ("ElementSpacing", s),
        (None, Some(s)) => ("ElementSize", s),
        (None, None) => return Ok([1.0; 3]),
    };
    if values.len() != ndims {
        return Err(LoadError::header(
            path,
            format!("{key} has {} values but NDims is {ndims}", values.len()),
        ));
    }
    let spacing = [values[0], values[1], values[2]];
    if !spacing.iter().all(|s| *s > 0.0) {
        return Err(LoadError::header(
            path,
            format!("{key} {values:?} must be positive"),
        ));
    }
    Ok(spacing)
}

/// The orientation, when the header gives an origin or a direction matrix.
fn orientation(
    path: &Path,
    header: &Header,
    ndims: usize,
) -> Result<Option<Orientation>, LoadError> {
    if header.origin.is_none() && header.matrix.is_none() {
        return Ok(None);
    }
    let mut orientation = Orientation {
        frame: header.anatomical.then_some(crate::PatientFrame::Lps),
        ..Orientation::default()
    };
    if let Some(origin) = &header.origin {
        if origin.len() != ndims {
            return Err(LoadError::header(
                path,
                format!("Offset has {} values but NDims is {ndims}", origin.len()),
            ));
        }
        orientation.origin = [origin[0], origin[1], origin[2]];
    }
    if let Some(matrix) = &header.matrix {
        if matrix.len() != ndims * ndims {
            return Err(LoadError::header(
                path,
                format!(
                    "TransformMatrix has {} values, expected {}",
                    matrix.len(),
                    ndims * ndims
                ),
            ));
        }
        for axis in 0..3 {
            let row = [
                matrix[axis * ndims],
                matrix[axis * ndims + 1],
                matrix[axis * ndims + 2],
            ];
            let length = row.iter().map(|c| c * c).sum::<f64>().sqrt();
            if !(length.is_finite() && length > 0.0) {
                return Err(LoadError::header(
                    path,
                    format!("TransformMatrix: the direction of axis {axis} has zero length"),
                ));
            }
            orientation.directions[axis] = row.map(|c| c / length);
        }
    }
    Ok(Some(orientation))
}

/// Reads the voxels from `reader`, positioned `start` bytes into `path`.
fn read_data(
    path: &Path,
    mut reader: BufReader<File>,
    start: u64,
    header: &Header,
    spec: &DataSpec,
    progress: &Progress,
) -> Result<VoxelData, LoadError> {
    let io_err = |e| LoadError::new(path, Problem::Io(e));
    let file_len = reader.get_ref().metadata().map_err(io_err)?.len();
    let remaining = file_len.saturating_sub(start);
    // Checked by the caller.
    let expected = spec.byte_len().unwrap_or(u64::MAX);
    if header.compressed {
        let compressed = match header.compressed_size {
            Some(size) if size < remaining => {
                return Err(LoadError::header(
                    path,
                    format!(
                        "CompressedDataSize = {size} but {remaining} bytes of data follow the header"
                    ),
                ));
            }
            Some(size) if size > remaining => {
                return Err(LoadError::new(
                    path,
                    Problem::Truncated {
                        expected: size,
                        found: remaining,
                    },
                ));
            }
            _ => remaining,
        };
        let mut decoder = EarlyEnd(flate2::bufread::ZlibDecoder::new(reader));
        let data = read_voxels(
            path,
            &mut decoder,
            spec,
            Backing::Compressed { compressed },
            progress,
        )?;
        let used = decoder.0.total_in();
        if used < compressed {
            return Err(LoadError::header(
                path,
                format!(
                    "{} bytes follow the end of the compressed voxel data",
                    compressed - used
                ),
            ));
        }
        return Ok(data);
    }
    let at = match header.data_offset {
        Some(-1) => DataStart::AtEnd,
        Some(n) => DataStart::Skip(n as u64),
        None => DataStart::Skip(0),
    };
    let available = seek_uncompressed(path, &mut reader, start, remaining, expected, at)?;
    if header.binary {
        read_raw_file(path, reader, spec, available, progress)
    } else {
        read_text_voxels(path, reader.take(available), available, spec, progress)
    }
}
