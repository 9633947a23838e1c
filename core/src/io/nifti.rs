//! NIfTI-1 reader: `.nii`, `.nii.gz` and `.hdr`/`.img` pairs (either half possibly gzipped).
//!
//! The 348-byte header is checked by hand (size, magic, byte order) and its fields decoded with
//! the `nifti` crate's [`nifti::NiftiHeader`] parser, which reads a fixed layout and never
//! allocates by what the header says. The voxels are read with [`decode::read_voxels`] straight
//! into voltf's storage type (no detour through ndarray / f32), after the dimensions have been
//! checked against the [`Limits`] and against what the file can hold.
//!
//! What is taken from the header:
//! * `dim`: `dim[0]` must be 3 to 7 with every axis beyond the fourth of length 1;
//!   `dim[1..=3]` are the volume's x, y, z and `dim[4]` (1 to [`MAX_CHANNELS`]) its channels
//!   ([`read_channels`]; [`read`] keeps channel 0).
//! * `datatype`: 2 (u8), 4 (i16), 8 (i32 → f32), 16 (f32), 64 (f64 → f32), 256 (i8 → i16),
//!   512 (u16), 768 (u32 → f32), 1024 (i64 → f32), 1280 (u64 → f32); anything else
//!   (complex, RGB, ...) is unsupported. `bitpix` is not trusted (the datatype decides).
//! * `pixdim[1..=3]` → spacing (absolute values). All three zero (files that never set them)
//!   means 1; a zero, non-finite or absurd value on some axes only is an error.
//! * `scl_slope`/`scl_inter` are applied with [`decode::rescale`] when the slope is finite and
//!   non-zero (slope 1 and intercept 0 change nothing).
//! * Placement: the sform (`srow_*`) when `sform_code > 0`, else the qform quaternion (with
//!   `pixdim[0]` as qfac) when `qform_code > 0`, else none. The origin is the translation and
//!   the directions the normalised columns, in the file's own world space (`RAS+` by the standard).

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use flate2::bufread::MultiGzDecoder;

use super::decode::{self, Backing, DataSpec, Endian, FileType};
use super::paths::file_name;
use crate::channels::{self, ChannelLayout, MAX_CHANNELS, MultiVolume};
use crate::{Limits, LoadError, Orientation, PatientFrame, Problem, Progress, Volume, VoxelData};

/// Size of a NIfTI-1 header in bytes.
const HEADER_BYTES: usize = 348;

/// Largest accepted spacing (in file units): anything above is a garbage header.
const MAX_SPACING: f64 = 1e9;

/// Reads a NIfTI-1 volume from `path`: a `.nii` / `.nii.gz` file, or the `.hdr` (`.hdr.gz`)
/// half of a pair whose voxels are in the `.img` (`.img.gz`) beside it.
pub fn read(path: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    read_channels(path, limits, progress).map(MultiVolume::into_first)
}

/// Reads every channel of a NIfTI-1 image: `dim[4]` (when more than 1, at most
/// [`MAX_CHANNELS`]) is the channel axis, each channel one 3D volume after the other.
pub fn read_channels(
    path: &Path,
    limits: &Limits,
    progress: &Progress,
) -> Result<MultiVolume, LoadError> {
    let name = file_name(path);
    let (mut header_stream, header_len) = open_stream(path)?;
    let header = read_header(path, &mut header_stream)?;
    let layout = Layout::from_header(path, &header, limits)?;

    let pair = header.magic == *nifti::header::MAGIC_CODE_NI1;
    let data = if pair {
        drop(header_stream);
        let img = image_path(path)?;
        let (mut stream, len) = open_stream(&img)?;
        read_data(&img, &mut stream, len, 0, &layout, progress)?
    } else {
        read_data(
            path,
            &mut header_stream,
            header_len,
            HEADER_BYTES as u64,
            &layout,
            progress,
        )?
    };
    // `rescale` leaves the data alone for a zero or non-finite slope and for (1, 0).
    let data = decode::rescale(
        data,
        f64::from(header.scl_slope),
        f64::from(header.scl_inter),
    );
    let voxels = layout.dims.iter().product();
    let data = channels::split(data, voxels, layout.channels, ChannelLayout::Planar);
    channels::volumes(
        &name,
        layout.dims,
        layout.spacing,
        orientation(&header),
        data,
    )
    .map_err(|e| LoadError::header(path, e.to_string()))
}

/// An open file, decompressed when its name ends in `.gz`, with its size on disk.
struct Stream {
    inner: Box<dyn Read>,
    gz: bool,
}

impl Read for Stream {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.inner.read(buf)
    }
}

fn open_stream(path: &Path) -> Result<(Stream, u64), LoadError> {
    let io = |e| LoadError::new(path, Problem::Io(e));
    let file = File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    let gz = path
        .file_name()
        .is_some_and(|n| n.to_string_lossy().to_ascii_lowercase().ends_with(".gz"));
    let reader = BufReader::with_capacity(decode::READ_BUFFER_BYTES, file);
    let inner: Box<dyn Read> = if gz {
        Box::new(MultiGzDecoder::new(reader))
    } else {
        Box::new(reader)
    };
    Ok((Stream { inner, gz }, len))
}

/// The `.img` (or `.img.gz`) beside a `.hdr` (or `.hdr.gz`).
fn image_path(path: &Path) -> Result<PathBuf, LoadError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let lower = name.to_ascii_lowercase();
    // ASCII lower-casing keeps byte lengths, so the stem's length carries over to `name`.
    let Some(stem_len) = [".hdr.gz", ".hdr"]
        .iter()
        .find_map(|suffix| lower.strip_suffix(suffix).map(str::len))
    else {
        return Err(LoadError::header(
            path,
            "the magic \"ni1\" says the voxels are in a separate .img file, but this file is not named .hdr",
        ));
    };
    let stem = &name[..stem_len];
    let candidates = [".img", ".img.gz", ".IMG", ".IMG.GZ"];
    candidates
        .iter()
        .map(|ext| path.with_file_name(format!("{stem}{ext}")))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            LoadError::new(
                path,
                Problem::Header(format!(
                    "the voxel file {stem}.img (or {stem}.img.gz) is missing"
                )),
            )
        })
}

/// Reads and checks the 348-byte header.
fn read_header(path: &Path, stream: &mut Stream) -> Result<nifti::NiftiHeader, LoadError> {
    let mut bytes = [0u8; HEADER_BYTES];
    let mut got = 0;
    while got < HEADER_BYTES {
        match stream.read(&mut bytes[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) if stream.gz => {
                return Err(LoadError::new(path, Problem::Decompress(e.to_string())));
            }
            Err(e) => return Err(LoadError::new(path, Problem::Io(e))),
        }
    }
    if got < HEADER_BYTES {
        return Err(LoadError::header(
            path,
            format!(
                "the file holds {got} bytes, too short for a NIfTI-1 header ({HEADER_BYTES} bytes)"
            ),
        ));
    }
    let size_le = i32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
    let size_be = i32::from_be_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
    if size_le == 540 || size_be == 540 {
        return Err(LoadError::new(
            path,
            Problem::Unsupported("NIfTI-2 file (only NIfTI-1 is read)".into()),
        ));
    }
    let magic = &bytes[344..348];
    if magic != nifti::header::MAGIC_CODE_NIP1 && magic != nifti::header::MAGIC_CODE_NI1 {
        return Err(LoadError::header(
            path,
            format!(
                "not a NIfTI-1 file: the magic at byte 344 is {:?}, expected \"n+1\" or \"ni1\"",
                String::from_utf8_lossy(magic).trim_end_matches('\0')
            ),
        ));
    }
    if size_le != 348 && size_be != 348 {
        return Err(LoadError::header(
            path,
            format!("sizeof_hdr is {size_le}, expected 348"),
        ));
    }
    let mut header = nifti::NiftiHeader::from_reader(&bytes[..])
        .map_err(|e| LoadError::header(path, e.to_string()))?;
    // The crate guesses the byte order from dim[0]; sizeof_hdr decides it unambiguously.
    header.endianness = if size_le == 348 {
        nifti::Endianness::Little
    } else {
        nifti::Endianness::Big
    };
    if header.sizeof_hdr != 348 {
        // The crate's guess disagreed with sizeof_hdr: dim[0] is out of range in both orders.
        return Err(LoadError::header(
            path,
            "dim[0] is not between 1 and 7 in the byte order sizeof_hdr implies",
        ));
    }
    Ok(header)
}

/// What the header says about the voxels.
struct Layout {
    dims: [usize; 3],
    /// Channels along the 4th axis (1: a scalar volume).
    channels: usize,
    spacing: [f64; 3],
    spec: DataSpec,
    vox_offset: u64,
}

impl Layout {
    fn from_header(
        path: &Path,
        h: &nifti::NiftiHeader,
        limits: &Limits,
    ) -> Result<Self, LoadError> {
        let err = |problem| LoadError::new(path, problem);
        // dim is signed in the specification; the crate reads it unsigned.
        let dim: Vec<i64> = h.dim.iter().map(|&d| i64::from(d as i16)).collect();
        let rank = dim[0];
        let as_u64 = |v: &[i64]| v.iter().map(|&d| d.max(0) as u64).collect::<Vec<_>>();
        if !(3..=7).contains(&rank) {
            return Err(err(Problem::Dimensions {
                dims: as_u64(&dim[1..]),
                reason: format!(
                    "dim[0] is {rank}: only 3D volumes (dim[0] = 3, or more with extra axes of length 1) are read"
                ),
            }));
        }
        let rank = rank as usize;
        if let Some(extra) = dim[5.min(rank + 1)..=rank].iter().find(|&&d| d != 1) {
            return Err(err(Problem::Dimensions {
                dims: as_u64(&dim[1..=rank]),
                reason: format!(
                    "a 5th or higher axis of length {extra}: voltf reads 3D volumes with channels \
                     along the 4th axis (dim[5..] must be 1)"
                ),
            }));
        }
        let channels = if rank >= 4 { dim[4] } else { 1 };
        if !(1..=MAX_CHANNELS as i64).contains(&channels) {
            return Err(err(Problem::Dimensions {
                dims: as_u64(&dim[1..=rank]),
                reason: format!(
                    "a 4th axis of length {channels}: read as channels, 1 to {MAX_CHANNELS}"
                ),
            }));
        }
        let channels = channels as usize;
        if dim[1..=3].iter().any(|&d| d <= 0) {
            return Err(err(Problem::Dimensions {
                dims: as_u64(&dim[1..=3]),
                reason: format!("dim[1..=3] = {:?} has a zero or negative axis", &dim[1..=3]),
            }));
        }
        let xyz = as_u64(&dim[1..=3]);
        let count = limits.check_dims(&xyz).map_err(err)?;
        let count = count
            .checked_mul(channels as u64)
            .filter(|&n| n <= limits.max_voxels)
            .ok_or_else(|| {
                err(Problem::Dimensions {
                    dims: as_u64(&dim[1..=4.min(rank)]),
                    reason: format!(
                        "{channels} channels of {count} voxels exceed the limit of {} voxels",
                        limits.max_voxels
                    ),
                })
            })?;

        let ty = match h.datatype {
            2 => FileType::U8,
            4 => FileType::I16,
            8 => FileType::I32,
            16 => FileType::F32,
            64 => FileType::F64,
            256 => FileType::I8,
            512 => FileType::U16,
            768 => FileType::U32,
            1024 => FileType::I64,
            1280 => FileType::U64,
            code => {
                let what = match code {
                    1 => "binary (1 bit)",
                    32 => "complex64",
                    128 => "RGB24",
                    1536 => "float128",
                    1792 => "complex128",
                    2048 => "complex256",
                    2304 => "RGBA32",
                    _ => "unknown",
                };
                return Err(err(Problem::Unsupported(format!(
                    "NIfTI datatype {code} ({what})"
                ))));
            }
        };

        let vox = f64::from(h.vox_offset);
        if !vox.is_finite() || vox < 0.0 || vox.fract() != 0.0 || vox > 1e12 {
            return Err(err(Problem::Header(format!(
                "vox_offset {} is not a non-negative whole number",
                h.vox_offset
            ))));
        }
        let vox_offset = vox as u64;
        if h.magic == *nifti::header::MAGIC_CODE_NIP1 && vox_offset < HEADER_BYTES as u64 {
            return Err(err(Problem::Header(format!(
                "vox_offset {vox_offset} points inside the {HEADER_BYTES}-byte header"
            ))));
        }

        let raw = [h.pixdim[1], h.pixdim[2], h.pixdim[3]].map(|p| f64::from(p).abs());
        let spacing = if raw.iter().all(|&p| p == 0.0) {
            [1.0; 3]
        } else if raw
            .iter()
            .all(|&p| p <= MAX_SPACING && crate::volume::spacing_is_valid([p; 3]))
        {
            raw
        } else {
            return Err(err(Problem::Header(format!(
                "pixdim[1..=3] = {:?} must be from {:e} to {MAX_SPACING:e} on every axis",
                [h.pixdim[1], h.pixdim[2], h.pixdim[3]],
                crate::volume::MIN_SPACING
            ))));
        };

        let endian = match h.endianness {
            nifti::Endianness::Little => Endian::Little,
            nifti::Endianness::Big => Endian::Big,
        };
        Ok(Self {
            dims: [xyz[0] as usize, xyz[1] as usize, xyz[2] as usize],
            channels,
            spacing,
            spec: DataSpec { count, ty, endian },
            vox_offset,
        })
    }
}

/// Skips from `position` (bytes already consumed) to `vox_offset` and reads the voxels.
fn read_data(
    path: &Path,
    stream: &mut Stream,
    file_len: u64,
    position: u64,
    layout: &Layout,
    progress: &Progress,
) -> Result<VoxelData, LoadError> {
    let Some(expected) = layout.spec.byte_len() else {
        return Err(LoadError::header(path, "voxel data size overflows"));
    };
    let skip = layout.vox_offset.saturating_sub(position);
    let backing = if stream.gz {
        Backing::Compressed {
            compressed: file_len,
        }
    } else {
        let Some(available) = file_len.checked_sub(layout.vox_offset) else {
            return Err(LoadError::new(
                path,
                Problem::Truncated { expected, found: 0 },
            ));
        };
        Backing::Raw { available }
    };
    if skip > 0 {
        let skipped = std::io::copy(&mut stream.by_ref().take(skip), &mut std::io::sink())
            .map_err(|e| {
                LoadError::new(
                    path,
                    if stream.gz {
                        Problem::Decompress(e.to_string())
                    } else {
                        Problem::Io(e)
                    },
                )
            })?;
        if skipped < skip {
            return Err(LoadError::new(
                path,
                Problem::Truncated { expected, found: 0 },
            ));
        }
    }
    decode::read_voxels(path, stream, &layout.spec, backing, progress)
}

/// The placement from the sform, else the qform, else none.
fn orientation(h: &nifti::NiftiHeader) -> Option<Orientation> {
    if h.sform_code > 0
        && let Some(o) = sform_orientation(h)
    {
        return Some(o);
    }
    if h.qform_code > 0 {
        return qform_orientation(h);
    }
    None
}

fn sform_orientation(h: &nifti::NiftiHeader) -> Option<Orientation> {
    let rows = [h.srow_x, h.srow_y, h.srow_z].map(|r| r.map(f64::from));
    let origin = [rows[0][3], rows[1][3], rows[2][3]];
    let columns = [0, 1, 2].map(|j| [rows[0][j], rows[1][j], rows[2][j]]);
    let directions = [
        normalized(columns[0])?,
        normalized(columns[1])?,
        normalized(columns[2])?,
    ];
    origin.iter().all(|v| v.is_finite()).then_some(Orientation {
        origin,
        directions,
        frame: Some(PatientFrame::Ras),
    })
}

fn qform_orientation(h: &nifti::NiftiHeader) -> Option<Orientation> {
    let (b, c, d) = (
        f64::from(h.quatern_b),
        f64::from(h.quatern_c),
        f64::from(h.quatern_d),
    );
    if ![b, c, d].iter().all(|v| v.is_finite()) {
        return None;
    }
    let sum = b * b + c * c + d * d;
    // As in nifti1_io: a slightly over-long (b, c, d) means a 180° rotation (a = 0).
    let (a, b, c, d) = if sum > 1.0 {
        let n = sum.sqrt();
        (0.0, b / n, c / n, d / n)
    } else {
        ((1.0 - sum).sqrt(), b, c, d)
    };
    let qfac = if h.pixdim[0] < 0.0 { -1.0 } else { 1.0 };
    let r = [
        [
            a * a + b * b - c * c - d * d,
            2.0 * (b * c - a * d),
            2.0 * (b * d + a * c),
        ],
        [
            2.0 * (b * c + a * d),
            a * a + c * c - b * b - d * d,
            2.0 * (c * d - a * b),
        ],
        [
            2.0 * (b * d - a * c),
            2.0 * (c * d + a * b),
            a * a + d * d - b * b - c * c,
        ],
    ];
    let column = |j: usize, sign: f64| [r[0][j] * sign, r[1][j] * sign, r[2][j] * sign];
    let directions = [
        normalized(column(0, 1.0))?,
        normalized(column(1, 1.0))?,
        normalized(column(2, qfac))?,
    ];
    let origin = [h.quatern_x, h.quatern_y, h.quatern_z].map(f64::from);
    origin.iter().all(|v| v.is_finite()).then_some(Orientation {
        origin,
        directions,
        frame: Some(PatientFrame::Ras),
    })
}

fn normalized(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n.is_finite() && n > 0.0).then(|| v.map(|x| x / n))
}
