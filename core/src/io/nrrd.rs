//! NRRD reader: attached (`.nrrd`) and detached (`.nhdr` + data file) headers, raw, gzip and
//! text encodings, every NRRD scalar type, `spacings` or `space directions` / `space origin`.
//!
//! The header is parsed completely and the dimensions are checked against the [`Limits`]
//! before any voxel buffer is allocated; the voxels are then read with
//! [`read_voxels`], which refuses truncated data and data the header does not account for.
//!
//! `space directions` give each axis's spacing (the vector's length) and direction (the unit
//! vector); they and `space origin` are kept in the coordinates of the file's `space` as written
//! (no conversion between RAS and LPS).
//!
//! Dimension 4 with a first or last axis of size 1 is a 3D volume. Otherwise it reads as
//! channels ([`read_channels`]; [`read`] keeps channel 0): the axis `kinds` marks as not
//! spatial, else a first (fastest) axis of at most [`MAX_CHANNELS`] samples (NRRD's component
//! axis: a voxel's channels side by side), else the last (one 3D volume after the other).

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use crate::channels::{self, ChannelLayout, MAX_CHANNELS, MultiVolume};
use crate::io::decode::{
    Backing, DataSpec, DataStart, EarlyEnd, Endian, FileType, read_raw_file, read_voxels,
    seek_uncompressed,
};
use crate::io::paths::{file_name, resolve_data_file};
use crate::io::text::{next_line, read_text_voxels};
use crate::{Limits, LoadError, Orientation, Problem, Progress, Volume, VoxelData};

/// How the voxel data is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Raw,
    Gzip,
    Text,
}

/// The fields of a NRRD header that voltf uses, as written (per-axis lists not yet reduced to
/// three axes).
#[derive(Debug, Default)]
struct Header {
    ty: Option<FileType>,
    dimension: Option<usize>,
    sizes: Option<Vec<u64>>,
    /// `None` entries are `nan` (unknown) spacings.
    spacings: Option<Vec<Option<f64>>>,
    /// `None` entries are `none` (non-spatial axes).
    directions: Option<Vec<Option<Vec<f64>>>>,
    origin: Option<Vec<f64>>,
    space_dimension: Option<usize>,
    /// The patient frame the `space` field names, if it names one.
    frame: Option<crate::PatientFrame>,
    encoding: Option<Encoding>,
    endian: Option<Endian>,
    byte_skip: i64,
    line_skip: u64,
    data_file: Option<String>,
    /// Each axis's kind (`domain`, `space`, `vector`, `list`, …), lowercase.
    kinds: Option<Vec<String>>,
}

/// Reads a NRRD volume: an attached-header `.nrrd` file or a detached `.nhdr` header whose
/// `data file:` (relative to the header's folder) holds the voxels.
pub fn read(path: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    read_channels(path, limits, progress).map(MultiVolume::into_first)
}

/// Reads every channel of a NRRD image: of a 4D file, the axis `kinds` marks as not spatial
/// (first or last), else a first axis of at most [`MAX_CHANNELS`] samples (NRRD's component
/// axis: a voxel's channels side by side), else the last axis (one 3D volume after the other),
/// holds the channels; a first or last axis of size 1 is a 3D volume's layout.
pub fn read_channels(
    path: &Path,
    limits: &Limits,
    progress: &Progress,
) -> Result<MultiVolume, LoadError> {
    let mut reader = super::decode::open_buffered(path, progress)?;
    let (header, header_len) = parse_header(path, &mut reader)?;

    // Everything about the shape is known now: check it before touching the data.
    let Some(ty) = header.ty else {
        return Err(LoadError::header(path, "missing `type` field"));
    };
    let Some(dimension) = header.dimension else {
        return Err(LoadError::header(path, "missing `dimension` field"));
    };
    let Some(sizes) = &header.sizes else {
        return Err(LoadError::header(path, "missing `sizes` field"));
    };
    if sizes.len() != dimension {
        return Err(LoadError::header(
            path,
            format!(
                "`sizes` lists {} axes but `dimension` is {dimension}",
                sizes.len()
            ),
        ));
    }
    let (keep, channels) = spatial_axes(path, sizes, header.kinds.as_deref())?;
    let dims3 = [sizes[keep[0]], sizes[keep[1]], sizes[keep[2]]];
    let voxels = limits
        .check_dims(&dims3)
        .map_err(|problem| LoadError::new(path, problem))?;
    let count = voxels
        .checked_mul(channels.count as u64)
        .filter(|&n| n <= limits.max_voxels)
        .ok_or_else(|| {
            LoadError::new(
                path,
                Problem::Dimensions {
                    dims: sizes.clone(),
                    reason: format!(
                        "{} channels of {voxels} voxels exceed the limit of {} voxels",
                        channels.count, limits.max_voxels
                    ),
                },
            )
        })?;
    let (spacing, orientation) = geometry(path, &header, dimension, keep)?;
    let Some(encoding) = header.encoding else {
        return Err(LoadError::header(path, "missing `encoding` field"));
    };
    // The NRRD format requires `endian` for multi-byte samples in binary encodings (teem and
    // pynrrd refuse the file without it); text samples have no byte order.
    if header.endian.is_none() && ty.size_bytes() > 1 && encoding != Encoding::Text {
        return Err(LoadError::header(
            path,
            format!(
                "missing `endian` field, required for {}-byte samples in a binary encoding",
                ty.size_bytes()
            ),
        ));
    }
    let spec = DataSpec {
        count,
        ty,
        endian: header.endian.unwrap_or_default(),
    };
    if spec.byte_len().is_none() {
        return Err(LoadError::header(
            path,
            "the voxel data size overflows 64 bits",
        ));
    }

    let data = match &header.data_file {
        None => read_data(path, reader, header_len, &header, encoding, &spec, progress)?,
        Some(name) => {
            let data_path = resolve_data_file(path, name, "data file:", "NRRD")?;
            let file = File::open(&data_path).map_err(|e| {
                LoadError::header(
                    path,
                    format!(
                        "cannot open the data file {} named by `data file:`: {e}",
                        data_path.display()
                    ),
                )
            })?;
            read_data(
                &data_path,
                BufReader::with_capacity(super::decode::READ_BUFFER_BYTES, file),
                0,
                &header,
                encoding,
                &spec,
                progress,
            )?
        }
    };

    let dims = dims3.map(|d| d as usize); // Bounded by `check_dims`.
    let data = channels::split(data, voxels as usize, channels.count, channels.layout);
    channels::volumes(&file_name(path), dims, spacing, orientation, data)
        .map_err(|e| LoadError::header(path, e.to_string()))
}

/// A file's channel axis: how many channels and how they lie.
struct ChannelAxis {
    count: usize,
    layout: ChannelLayout,
}

/// Parses the magic and the header lines up to the blank line (or the end of a detached
/// header). Returns the header and its length in bytes.
fn parse_header(path: &Path, reader: &mut impl BufRead) -> Result<(Header, u64), LoadError> {
    let mut consumed = 0;
    let Some(magic) = next_line(path, reader, &mut consumed)? else {
        return Err(LoadError::header(path, "the file is empty"));
    };
    let magic = magic.trim_end();
    let version_ok = magic
        .strip_prefix("NRRD000")
        .is_some_and(|v| v.len() == 1 && v.bytes().all(|b| b.is_ascii_digit()));
    if !version_ok {
        let shown: String = magic.chars().take(16).collect();
        return Err(LoadError::header(
            path,
            format!("not a NRRD file: the first line is `{shown}`, expected `NRRD0001`…`NRRD0005`"),
        ));
    }
    let mut header = Header::default();
    let mut line_no = 1;
    while let Some(line) = next_line(path, reader, &mut consumed)? {
        line_no += 1;
        if line.trim().is_empty() {
            break;
        }
        if line.starts_with('#') {
            continue;
        }
        let Some(colon) = line.find(':') else {
            let shown: String = line.chars().take(40).collect();
            return Err(LoadError::header(
                path,
                format!(
                    "line {line_no}: `{shown}` is neither a `field: value` line, a `key:=value` line nor a `#` comment"
                ),
            ));
        };
        if line[colon + 1..].starts_with('=') {
            continue; // key:=value pairs carry nothing voltf uses.
        }
        let field = line[..colon].trim().to_ascii_lowercase();
        let value = line[colon + 1..].trim();
        parse_field(&mut header, &field, value).map_err(|problem| {
            let problem = match problem {
                Problem::Header(message) => Problem::Header(format!("line {line_no}: {message}")),
                other => other,
            };
            LoadError::new(path, problem)
        })?;
    }
    Ok((header, consumed))
}

/// Stores one `field: value` line in `header`; unknown fields are ignored.
fn parse_field(header: &mut Header, field: &str, value: &str) -> Result<(), Problem> {
    match field {
        "type" => header.ty = Some(parse_type(value)?),
        "encoding" => {
            header.encoding = Some(match value.to_ascii_lowercase().as_str() {
                "raw" => Encoding::Raw,
                "gzip" | "gz" => Encoding::Gzip,
                "text" | "txt" | "ascii" => Encoding::Text,
                other => {
                    return Err(Problem::Unsupported(format!(
                        "NRRD encoding `{other}` (voltf reads raw, gzip and text)"
                    )));
                }
            });
        }
        _ => parse_basic_field(header, field, value).map_err(Problem::Header)?,
    }
    Ok(())
}

/// Stores one `field: value` line whose only failure is a malformed value.
fn parse_basic_field(header: &mut Header, field: &str, value: &str) -> Result<(), String> {
    match field {
        "dimension" => {
            header.dimension = Some(
                value
                    .parse()
                    .map_err(|_| format!("dimension `{value}` is not a whole number"))?,
            );
        }
        "kinds" => {
            header.kinds = Some(
                value
                    .split_whitespace()
                    .map(str::to_ascii_lowercase)
                    .collect(),
            );
        }
        "sizes" => {
            let sizes = value
                .split_whitespace()
                .map(|t| {
                    t.parse::<u64>().map_err(|_| {
                        format!("sizes: `{t}` is not a whole number that fits 64 bits")
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            header.sizes = Some(sizes);
        }
        "spacings" => {
            let spacings = value
                .split_whitespace()
                .map(|t| match t.parse::<f64>() {
                    Ok(s) if s.is_nan() => Ok(None),
                    Ok(s) => Ok(Some(s)),
                    Err(_) => Err(format!("spacings: `{t}` is not a number")),
                })
                .collect::<Result<Vec<_>, _>>()?;
            header.spacings = Some(spacings);
        }
        "space directions" => header.directions = Some(parse_vectors(value, true)?),
        "space origin" => {
            let mut vectors = parse_vectors(value, false)?;
            let (Some(Some(origin)), None) = (vectors.pop(), vectors.pop()) else {
                return Err(format!(
                    "space origin `{value}` is not one vector like `(0,0,0)`"
                ));
            };
            header.origin = Some(origin);
        }
        "space" => {
            header.space_dimension = Some(space_dimension(value)?);
            header.frame = crate::PatientFrame::from_nrrd_space(value);
        }
        "space dimension" => {
            header.space_dimension = Some(
                value
                    .parse()
                    .map_err(|_| format!("space dimension `{value}` is not a whole number"))?,
            );
        }
        "endian" => {
            header.endian = Some(match value.to_ascii_lowercase().as_str() {
                "little" => Endian::Little,
                "big" => Endian::Big,
                other => return Err(format!("endian `{other}` is neither `little` nor `big`")),
            });
        }
        "byte skip" => {
            header.byte_skip = value
                .parse()
                .ok()
                .filter(|&n: &i64| n >= -1)
                .ok_or_else(|| format!("byte skip `{value}` is not a whole number ≥ -1"))?;
        }
        "line skip" => {
            header.line_skip = value
                .parse()
                .map_err(|_| format!("line skip `{value}` is not a whole number ≥ 0"))?;
        }
        "data file" | "datafile" => header.data_file = Some(value.to_owned()),
        _ => {}
    }
    Ok(())
}

/// Maps every NRRD spelling of a scalar type to a [`FileType`].
fn parse_type(value: &str) -> Result<FileType, Problem> {
    let normal = value
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_ascii_lowercase();
    Ok(match normal.as_str() {
        "signed char" | "int8" | "int8_t" => FileType::I8,
        "uchar" | "unsigned char" | "uint8" | "uint8_t" => FileType::U8,
        "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => {
            FileType::I16
        }
        "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => FileType::U16,
        "int" | "signed int" | "int32" | "int32_t" => FileType::I32,
        "uint" | "unsigned int" | "uint32" | "uint32_t" => FileType::U32,
        "longlong"
        | "long long"
        | "long long int"
        | "signed long long"
        | "signed long long int"
        | "int64"
        | "int64_t" => FileType::I64,
        "ulonglong" | "unsigned long long" | "unsigned long long int" | "uint64" | "uint64_t" => {
            FileType::U64
        }
        "float" => FileType::F32,
        "double" => FileType::F64,
        _ => return Err(Problem::Unsupported(format!("NRRD type `{value}`"))),
    })
}

/// The dimension of a named NRRD `space`.
fn space_dimension(value: &str) -> Result<usize, String> {
    match value.to_ascii_lowercase().as_str() {
        "right-anterior-superior"
        | "ras"
        | "left-anterior-superior"
        | "las"
        | "left-posterior-superior"
        | "lps"
        | "scanner-xyz"
        | "3d-right-handed"
        | "3d-left-handed" => Ok(3),
        "right-anterior-superior-time"
        | "rast"
        | "left-anterior-superior-time"
        | "last"
        | "left-posterior-superior-time"
        | "lpst"
        | "scanner-xyz-time"
        | "3d-right-handed-time"
        | "3d-left-handed-time" => Ok(4),
        _ => Err(format!("unknown space `{value}`")),
    }
}

/// Parses `(a,b,c) (d,e,f) none …`; `none` is allowed only when `allow_none`.
fn parse_vectors(value: &str, allow_none: bool) -> Result<Vec<Option<Vec<f64>>>, String> {
    let mut out = Vec::new();
    let mut rest = value.trim_start();
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("none") {
            if !allow_none {
                return Err(format!("`none` is not allowed in `{value}`"));
            }
            out.push(None);
            rest = after.trim_start();
            continue;
        }
        let Some(inner) = rest.strip_prefix('(') else {
            return Err(format!("`{value}` is not a list of vectors like `(1,0,0)`"));
        };
        let Some(close) = inner.find(')') else {
            return Err(format!("unclosed `(` in `{value}`"));
        };
        let vector = inner[..close]
            .split(',')
            .map(|t| {
                let t = t.trim();
                t.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("`{t}` in `{value}` is not a finite number"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        out.push(Some(vector));
        rest = inner[close + 1..].trim_start();
    }
    Ok(out)
}

/// Which three axes of `sizes` are the volume's x, y, z, and the channel axis of a 4D file:
/// a first or last axis of size 1 is dropped (a 3D volume's layout); else the axis `kinds`
/// says is not spatial (not `domain` or `space`) when it is the first or the last; else the
/// first axis when it has at most [`MAX_CHANNELS`] samples, then the last.
fn spatial_axes(
    path: &Path,
    sizes: &[u64],
    kinds: Option<&[String]>,
) -> Result<([usize; 3], ChannelAxis), LoadError> {
    let channels = |n: u64, layout| ChannelAxis {
        count: n as usize,
        layout,
    };
    let few = |n: u64| (1..=MAX_CHANNELS as u64).contains(&n);
    let refuse = |why: String| {
        Err(LoadError::new(
            path,
            Problem::Unsupported(format!(
                "NRRD dimension {} with sizes {sizes:?}: {why}",
                sizes.len()
            )),
        ))
    };
    if sizes.len() == 3 {
        return Ok(([0, 1, 2], channels(1, ChannelLayout::Planar)));
    }
    if sizes.len() != 4 {
        return refuse(
            "voltf reads 3D volumes, or 4D with channels along the first or last axis".into(),
        );
    }
    if sizes[3] == 1 {
        return Ok(([0, 1, 2], channels(1, ChannelLayout::Planar)));
    }
    if sizes[0] == 1 {
        return Ok(([1, 2, 3], channels(1, ChannelLayout::Planar)));
    }
    let spatial = |k: &str| k == "domain" || k == "space";
    let axis = match kinds.filter(|k| k.len() == 4) {
        Some(k) if !spatial(&k[0]) && k[1..].iter().all(|k| spatial(k)) => 0,
        Some(k) if !spatial(&k[3]) && k[..3].iter().all(|k| spatial(k)) => 3,
        Some(k) if k.iter().all(|k| spatial(k)) => {
            return refuse("`kinds` makes every axis spatial: voltf reads 3D volumes".into());
        }
        _ if few(sizes[0]) => 0,
        _ => 3,
    };
    if !few(sizes[axis]) {
        return refuse(format!(
            "{} channels along axis {axis}: voltf reads 1 to {MAX_CHANNELS}",
            sizes[axis]
        ));
    }
    Ok(if axis == 0 {
        ([1, 2, 3], channels(sizes[0], ChannelLayout::Interleaved))
    } else {
        ([0, 1, 2], channels(sizes[3], ChannelLayout::Planar))
    })
}

/// Spacing and (when the header places the volume in space) orientation of the kept axes.
fn geometry(
    path: &Path,
    header: &Header,
    dimension: usize,
    keep: [usize; 3],
) -> Result<([f64; 3], Option<Orientation>), LoadError> {
    let bad = |message: String| LoadError::header(path, message);
    if let Some(n) = header.space_dimension
        && n != 3
    {
        return Err(LoadError::new(
            path,
            Problem::Unsupported(format!("NRRD space of dimension {n} (voltf needs 3)")),
        ));
    }
    let origin = match &header.origin {
        None => None,
        Some(o) => {
            let Ok(origin) = <[f64; 3]>::try_from(o.as_slice()) else {
                return Err(bad(format!(
                    "space origin has {} components, expected 3",
                    o.len()
                )));
            };
            Some(origin)
        }
    };
    if let Some(directions) = &header.directions {
        if directions.len() != dimension {
            return Err(bad(format!(
                "`space directions` lists {} axes but `dimension` is {dimension}",
                directions.len()
            )));
        }
        let mut spacing = [1.0; 3];
        let mut units = [[0.0; 3]; 3];
        for (i, &axis) in keep.iter().enumerate() {
            let Some(vector) = &directions[axis] else {
                return Err(bad(format!(
                    "space directions: axis {axis} is `none` but is a spatial axis"
                )));
            };
            let Ok(vector) = <[f64; 3]>::try_from(vector.as_slice()) else {
                return Err(bad(format!(
                    "space directions: axis {axis} has {} components, expected 3",
                    vector.len()
                )));
            };
            let length = vector.iter().map(|c| c * c).sum::<f64>().sqrt();
            if !(length.is_finite() && length > 0.0) {
                return Err(bad(format!(
                    "space directions: axis {axis} has zero length"
                )));
            }
            spacing[i] = length;
            units[i] = vector.map(|c| c / length);
        }
        let orientation = Orientation {
            origin: origin.unwrap_or([0.0; 3]),
            directions: units,
            frame: header.frame,
        };
        return Ok((spacing, Some(orientation)));
    }
    let mut spacing = [1.0; 3];
    if let Some(spacings) = &header.spacings {
        if spacings.len() != dimension {
            return Err(bad(format!(
                "`spacings` lists {} axes but `dimension` is {dimension}",
                spacings.len()
            )));
        }
        for (i, &axis) in keep.iter().enumerate() {
            // `nan` means unknown: keep 1. A negative spacing only flips the axis.
            if let Some(s) = spacings[axis] {
                if !(s.is_finite() && s != 0.0) {
                    return Err(bad(format!("spacings: axis {axis} has spacing {s}")));
                }
                spacing[i] = s.abs();
            }
        }
    }
    let orientation = origin.map(|origin| Orientation {
        origin,
        frame: header.frame,
        ..Orientation::default()
    });
    Ok((spacing, orientation))
}

/// Reads the voxels from `reader`, which is positioned `start` bytes into `path` (after an
/// attached header, or at the start of a detached data file).
fn read_data(
    path: &Path,
    mut reader: BufReader<File>,
    start: u64,
    header: &Header,
    encoding: Encoding,
    spec: &DataSpec,
    progress: &Progress,
) -> Result<VoxelData, LoadError> {
    let io_err = |e| LoadError::new(path, Problem::Io(e));
    let file_len = reader.get_ref().metadata().map_err(io_err)?.len();
    let mut pos = start;
    for skipped in 0..header.line_skip {
        let n = reader.skip_until(b'\n').map_err(io_err)?;
        if n == 0 {
            return Err(LoadError::header(
                path,
                format!(
                    "`line skip: {}` but the data ends after {skipped} lines",
                    header.line_skip
                ),
            ));
        }
        pos += n as u64;
    }
    let remaining = file_len.saturating_sub(pos);
    // Checked by the caller.
    let expected = spec.byte_len().unwrap_or(u64::MAX);
    match encoding {
        Encoding::Raw => {
            let at = if header.byte_skip == -1 {
                DataStart::AtEnd
            } else {
                DataStart::Skip(header.byte_skip as u64)
            };
            let available = seek_uncompressed(path, &mut reader, pos, remaining, expected, at)?;
            read_raw_file(path, reader, spec, available, progress)
        }
        Encoding::Gzip => {
            if header.byte_skip < 0 {
                return Err(LoadError::header(
                    path,
                    "`byte skip: -1` needs raw encoding",
                ));
            }
            let mut decoder = EarlyEnd(flate2::bufread::MultiGzDecoder::new(reader));
            // With compression the byte skip counts decompressed bytes.
            let skip = header.byte_skip as u64;
            let skipped = std::io::copy(&mut (&mut decoder).take(skip), &mut std::io::sink())
                .map_err(|e| LoadError::new(path, Problem::Decompress(e.to_string())))?;
            if skipped < skip {
                return Err(LoadError::new(
                    path,
                    Problem::Truncated { expected, found: 0 },
                ));
            }
            read_voxels(
                path,
                decoder,
                spec,
                Backing::Compressed {
                    compressed: remaining,
                },
                progress,
            )
        }
        Encoding::Text => {
            if header.byte_skip < 0 {
                return Err(LoadError::header(
                    path,
                    "`byte skip: -1` needs raw encoding",
                ));
            }
            let skip = (header.byte_skip as u64).min(remaining);
            reader.seek_relative(skip as i64).map_err(io_err)?;
            read_text_voxels(path, reader, remaining - skip, spec, progress)
        }
    }
}
