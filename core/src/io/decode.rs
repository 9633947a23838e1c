//! Reading voxel data of a file's sample type into voltf's stored types, with size checks
//! before any allocation and without an extra copy when the types already agree.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use crate::{LoadError, Problem, Progress, VoxelData, VoxelType};

/// Byte order of multi-byte samples in a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Endian {
    /// Least significant byte first (x86, most files).
    #[default]
    Little,
    /// Most significant byte first.
    Big,
}

impl Endian {
    /// The byte order of this machine.
    pub fn native() -> Self {
        if cfg!(target_endian = "big") {
            Self::Big
        } else {
            Self::Little
        }
    }
}

/// A sample type as files store it. Types voltf does not store natively are converted on
/// load: i8 → i16; i32, u32, i64, u64 and f64 → f32 (with the precision of f32).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileType {
    /// Signed 8-bit.
    I8,
    /// Unsigned 8-bit.
    U8,
    /// Signed 16-bit.
    I16,
    /// Unsigned 16-bit.
    U16,
    /// Signed 32-bit.
    I32,
    /// Unsigned 32-bit.
    U32,
    /// Signed 64-bit.
    I64,
    /// Unsigned 64-bit.
    U64,
    /// 32-bit IEEE float.
    F32,
    /// 64-bit IEEE float.
    F64,
}

impl FileType {
    /// Bytes per sample in the file.
    pub fn size_bytes(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::I64 | Self::U64 | Self::F64 => 8,
        }
    }

    /// The type voltf stores such samples as.
    pub fn storage(self) -> VoxelType {
        match self {
            Self::U8 => VoxelType::U8,
            Self::I8 | Self::I16 => VoxelType::I16,
            Self::U16 => VoxelType::U16,
            Self::I32 | Self::U32 | Self::I64 | Self::U64 | Self::F32 | Self::F64 => VoxelType::F32,
        }
    }
}

impl From<VoxelType> for FileType {
    fn from(ty: VoxelType) -> Self {
        match ty {
            VoxelType::U8 => Self::U8,
            VoxelType::U16 => Self::U16,
            VoxelType::I16 => Self::I16,
            VoxelType::F32 => Self::F32,
        }
    }
}

/// How the voxel bytes are laid out in a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DataSpec {
    /// Number of samples.
    pub count: u64,
    /// Sample type in the file.
    pub ty: FileType,
    /// Byte order in the file.
    pub endian: Endian,
}

impl DataSpec {
    /// Checks that the voxels as kept, and beside them the file's bytes when they are
    /// converted, may still be allocated ([`crate::memory::check`]), before they are.
    pub fn check_memory(&self) -> Result<(), Problem> {
        let storage = self.ty.storage();
        let stored = self.count.saturating_mul(storage.size_bytes() as u64);
        let bytes = if FileType::from(storage) == self.ty {
            stored
        } else {
            stored.saturating_add(self.byte_len().unwrap_or(u64::MAX))
        };
        crate::memory::check(bytes, crate::memory::reserve(bytes))
    }

    /// Total bytes of voxel data; `None` on overflow.
    pub fn byte_len(&self) -> Option<u64> {
        self.count.checked_mul(self.ty.size_bytes() as u64)
    }
}

/// Where the stream comes from, so the reader knows how much it can back before allocating.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backing {
    /// Uncompressed: exactly this many bytes remain in the stream.
    Raw {
        /// Bytes left in the file from the start of the voxel data.
        available: u64,
    },
    /// Compressed: the compressed stream has at most this many bytes.
    Compressed {
        /// Bytes of compressed data.
        compressed: u64,
    },
}

/// Deflate cannot expand more than about 1032:1; anything claiming more is a lying header.
const MAX_DEFLATE_RATIO: u64 = 1032;

/// Capacity of the buffered readers in front of voxel data: large reads keep an inflater fed
/// in big pieces (8 KiB reads cost about 30 % on a gzip NRRD).
pub const READ_BUFFER_BYTES: usize = 1 << 20;

/// Opens a volume file for reading through a [`READ_BUFFER_BYTES`] buffer, after checking for
/// cancellation: the common start of the header-and-data readers.
pub(crate) fn open_buffered(
    path: &Path,
    progress: &Progress,
) -> Result<std::io::BufReader<std::fs::File>, LoadError> {
    progress
        .check()
        .map_err(|c| LoadError::new(path, c.into()))?;
    let file = std::fs::File::open(path).map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    Ok(std::io::BufReader::with_capacity(READ_BUFFER_BYTES, file))
}

/// Where uncompressed voxel data starts after a header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DataStart {
    /// This many bytes after the header.
    Skip(u64),
    /// The data is the last `expected` bytes of the file (MetaImage `HeaderSize = -1`, NRRD
    /// `byte skip: -1`).
    AtEnd,
}

/// Seeks `reader` (reading `path`) to `expected` bytes of uncompressed voxel data placed `at`
/// after offset `start`, from where `remaining` bytes reach the end of the file; returns the
/// bytes available from the data's start. A file too short for the data is `Truncated`.
pub(crate) fn seek_uncompressed(
    path: &Path,
    reader: &mut impl Seek,
    start: u64,
    remaining: u64,
    expected: u64,
    at: DataStart,
) -> Result<u64, LoadError> {
    let skip = match at {
        DataStart::Skip(skip) => skip,
        DataStart::AtEnd => remaining.checked_sub(expected).ok_or_else(|| {
            LoadError::new(
                path,
                Problem::Truncated {
                    expected,
                    found: remaining,
                },
            )
        })?,
    };
    if skip > remaining {
        return Err(LoadError::new(
            path,
            Problem::Truncated { expected, found: 0 },
        ));
    }
    reader
        .seek(SeekFrom::Start(start + skip))
        .map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    Ok(remaining - skip)
}

/// Bytes read between progress updates and cancellation checks.
const CHUNK_BYTES: usize = 8 << 20;

/// Reads `spec.count` samples from `reader` into voltf's storage type.
///
/// Sizes are checked against `backing` before allocating; after the samples the stream must be
/// exhausted (more data means the header's dimensions or type are wrong). `progress` is
/// advanced by bytes read.
pub fn read_voxels(
    path: &Path,
    mut reader: impl Read,
    spec: &DataSpec,
    backing: Backing,
    progress: &Progress,
) -> Result<VoxelData, LoadError> {
    let err = |problem| LoadError::new(path, problem);
    let expected = expected_bytes(path, spec, backing)?;
    let data = decode_samples(path, spec, expected, progress, |buf| {
        fill(path, &mut reader, buf, progress)
    })?;

    // Anything left means the header undercounts the data.
    let mut probe = [0u8; 1];
    match reader.read(&mut probe) {
        Ok(0) => {}
        Ok(_) => {
            let extra = 1 + std::io::copy(&mut reader, &mut std::io::sink()).unwrap_or(0);
            return Err(err(Problem::SizeMismatch {
                expected,
                found: expected + extra,
            }));
        }
        Err(e) => return Err(err(Problem::Decompress(e.to_string()))),
    }
    Ok(data)
}

/// The bytes `spec` asks for, checked against what `backing` holds (exactly that much raw
/// data; compressed data that could inflate to it).
fn expected_bytes(path: &Path, spec: &DataSpec, backing: Backing) -> Result<u64, LoadError> {
    let err = |problem| LoadError::new(path, problem);
    let Some(expected) = spec.byte_len() else {
        return Err(err(Problem::Header("voxel data size overflows".into())));
    };
    match backing {
        Backing::Raw { available } => {
            if available < expected {
                return Err(err(Problem::Truncated {
                    expected,
                    found: available,
                }));
            }
            if available > expected {
                return Err(err(Problem::SizeMismatch {
                    expected,
                    found: available,
                }));
            }
        }
        Backing::Compressed { compressed } => {
            if expected > compressed.saturating_mul(MAX_DEFLATE_RATIO).max(1 << 20) {
                return Err(err(Problem::Header(format!(
                    "{compressed} bytes of compressed data cannot hold the {expected} bytes the header asks for"
                ))));
            }
        }
    }
    Ok(expected)
}

/// The `expected` bytes of `spec`'s samples that `fill_bytes` writes, in voltf's storage type:
/// straight into the final buffer when the file's type is the storage type (no copy beyond
/// decompression), else through a byte buffer converted after.
fn decode_samples(
    path: &Path,
    spec: &DataSpec,
    expected: u64,
    progress: &Progress,
    fill_bytes: impl FnOnce(&mut [u8]) -> Result<(), LoadError>,
) -> Result<VoxelData, LoadError> {
    let err = |problem| LoadError::new(path, problem);
    let count = usize::try_from(spec.count)
        .map_err(|_| err(Problem::Header("too many voxels for this machine".into())))?;
    progress.set_total(expected);
    let storage = spec.ty.storage();
    spec.check_memory().map_err(err)?;
    if FileType::from(storage) == spec.ty {
        let mut data = VoxelData::zeroed(storage, count);
        fill_bytes(data.as_bytes_mut())?;
        if spec.endian != Endian::native() {
            swap_in_place(&mut data);
        }
        Ok(data)
    } else {
        let mut bytes = vec![0u8; expected as usize];
        fill_bytes(&mut bytes)?;
        Ok(convert(&bytes, spec.ty, spec.endian, storage))
    }
}

/// [`read_voxels`] of `available` uncompressed bytes in a plain file, `reader` positioned at
/// their start: positioned reads of disjoint chunks straight into the final buffer, on every
/// core at once, so the kernel's copies from the page cache and the first touches of the
/// buffer's pages run in parallel (a sequential read leaves one core copying). Where the
/// platform has no positioned reads, [`read_voxels`] itself.
pub(crate) fn read_raw_file(
    path: &Path,
    mut reader: std::io::BufReader<std::fs::File>,
    spec: &DataSpec,
    available: u64,
    progress: &Progress,
) -> Result<VoxelData, LoadError> {
    if !cfg!(any(unix, windows)) {
        return read_voxels(path, reader, spec, Backing::Raw { available }, progress);
    }
    let expected = expected_bytes(path, spec, Backing::Raw { available })?;
    let offset = reader
        .stream_position()
        .map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    let file = reader.into_inner();
    decode_samples(path, spec, expected, progress, |buf| {
        fill_at(path, &file, offset, buf, progress)
    })
}

/// Fills `out` from `file` at `offset`, chunks in parallel; a short file is truncation.
fn fill_at(
    path: &Path,
    file: &std::fs::File,
    offset: u64,
    out: &mut [u8],
    progress: &Progress,
) -> Result<(), LoadError> {
    use rayon::prelude::*;
    let expected = out.len() as u64;
    out.par_chunks_mut(CHUNK_BYTES)
        .enumerate()
        .try_for_each(|(i, chunk)| {
            progress
                .check()
                .map_err(|c| LoadError::new(path, c.into()))?;
            let at = (i * CHUNK_BYTES) as u64;
            read_exact_at(file, chunk, offset + at).map_err(|e| {
                let problem = if e.kind() == std::io::ErrorKind::UnexpectedEof {
                    Problem::Truncated {
                        expected,
                        found: at,
                    }
                } else {
                    classify_read_error(e)
                };
                LoadError::new(path, problem)
            })?;
            progress.advance(chunk.len() as u64);
            Ok(())
        })
}

/// Fills `buf` from `file` at `offset` without moving a shared cursor.
#[cfg(unix)]
fn read_exact_at(file: &std::fs::File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
}

/// Fills `buf` from `file` at `offset` (Windows' positioned reads).
#[cfg(windows)]
fn read_exact_at(file: &std::fs::File, mut buf: &mut [u8], mut offset: u64) -> std::io::Result<()> {
    while !buf.is_empty() {
        match std::os::windows::fs::FileExt::seek_read(file, buf, offset) {
            Ok(0) => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            Ok(n) => {
                buf = &mut buf[n..];
                offset += n as u64;
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// No positioned reads here: [`read_raw_file`] reads sequentially instead.
#[cfg(not(any(unix, windows)))]
fn read_exact_at(_: &std::fs::File, _: &mut [u8], _: u64) -> std::io::Result<()> {
    Err(std::io::ErrorKind::Unsupported.into())
}

/// Fills `out` from `reader` in chunks, reporting a short stream as truncation.
fn fill(
    path: &Path,
    reader: &mut impl Read,
    out: &mut [u8],
    progress: &Progress,
) -> Result<(), LoadError> {
    let expected = out.len() as u64;
    let mut done = 0usize;
    while done < out.len() {
        progress
            .check()
            .map_err(|c| LoadError::new(path, c.into()))?;
        let end = (done + CHUNK_BYTES).min(out.len());
        let want = end - done;
        let n = read_full(reader, &mut out[done..end])
            .map_err(|e| LoadError::new(path, classify_read_error(e)))?;
        done += n;
        progress.advance(n as u64);
        if n < want {
            return Err(LoadError::new(
                path,
                Problem::Truncated {
                    expected,
                    found: done as u64,
                },
            ));
        }
    }
    Ok(())
}

/// Like `read_exact` but returns how much it got before the end of the stream.
pub(crate) fn read_full(reader: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match reader.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

fn classify_read_error(e: std::io::Error) -> Problem {
    match e.kind() {
        std::io::ErrorKind::InvalidData | std::io::ErrorKind::InvalidInput => {
            Problem::Decompress(e.to_string())
        }
        _ => Problem::Io(e),
    }
}

fn swap_in_place(data: &mut VoxelData) {
    match data {
        VoxelData::U8(_) => {}
        VoxelData::U16(v) => v.iter_mut().for_each(|x| *x = x.swap_bytes()),
        VoxelData::I16(v) => v.iter_mut().for_each(|x| *x = x.swap_bytes()),
        VoxelData::F32(v) => v
            .iter_mut()
            .for_each(|x| *x = f32::from_bits(x.to_bits().swap_bytes())),
    }
}

/// Converts file samples to the storage type (i8 → i16, wide types → f32).
fn convert(bytes: &[u8], ty: FileType, endian: Endian, storage: VoxelType) -> VoxelData {
    macro_rules! samples {
        ($t:ty, $n:literal) => {
            bytes.chunks_exact($n).map(|c| {
                let mut a = [0u8; $n];
                a.copy_from_slice(c);
                match endian {
                    Endian::Little => <$t>::from_le_bytes(a),
                    Endian::Big => <$t>::from_be_bytes(a),
                }
            })
        };
    }
    match (ty, storage) {
        (FileType::I8, VoxelType::I16) => {
            VoxelData::I16(bytes.iter().map(|&b| i16::from(b as i8)).collect())
        }
        (FileType::I32, _) => VoxelData::F32(samples!(i32, 4).map(|v| v as f32).collect()),
        (FileType::U32, _) => VoxelData::F32(samples!(u32, 4).map(|v| v as f32).collect()),
        (FileType::I64, _) => VoxelData::F32(samples!(i64, 8).map(|v| v as f32).collect()),
        (FileType::U64, _) => VoxelData::F32(samples!(u64, 8).map(|v| v as f32).collect()),
        (FileType::F64, _) => VoxelData::F32(samples!(f64, 8).map(|v| v as f32).collect()),
        // Same-type reads never get here; keep a correct path anyway.
        (FileType::U8, _) => VoxelData::U8(bytes.to_vec()),
        (FileType::U16, _) => VoxelData::U16(samples!(u16, 2).collect()),
        (FileType::I16, _) => VoxelData::I16(samples!(i16, 2).collect()),
        (FileType::F32, _) => VoxelData::F32(samples!(f32, 4).collect()),
        (FileType::I8, _) => VoxelData::I16(bytes.iter().map(|&b| i16::from(b as i8)).collect()),
    }
}

/// Applies `value · slope + intercept` (NIfTI `scl_*`, DICOM rescale), keeping the integer type
/// when the result still fits it exactly, converting to f32 otherwise.
pub fn rescale(data: VoxelData, slope: f64, intercept: f64) -> VoxelData {
    // Exact comparisons on purpose: slope 0 means "no scaling" in NIfTI, and only the exact
    // identity may skip the conversion.
    #[expect(clippy::float_cmp, reason = "exact sentinel values")]
    let identity = slope == 0.0 || (slope == 1.0 && intercept == 0.0);
    if !slope.is_finite() || !intercept.is_finite() || identity {
        return data;
    }
    let integral = slope.fract() == 0.0 && intercept.fract() == 0.0;
    let map = |v: f64| v * slope + intercept;
    if integral {
        let fits_i16 = |lo: f64, hi: f64| {
            let (a, b) = (map(lo), map(hi));
            a.min(b) >= f64::from(i16::MIN) && a.max(b) <= f64::from(i16::MAX)
        };
        match &data {
            VoxelData::U8(v) if fits_i16(0.0, 255.0) => {
                return VoxelData::I16(v.iter().map(|&x| map(f64::from(x)) as i16).collect());
            }
            VoxelData::I16(v)
                if fits_i16(-32768.0, 32767.0) || {
                    let (lo, hi) = v
                        .iter()
                        .fold((i16::MAX, i16::MIN), |(a, b), &x| (a.min(x), b.max(x)));
                    fits_i16(f64::from(lo), f64::from(hi))
                } =>
            {
                return VoxelData::I16(v.iter().map(|&x| map(f64::from(x)) as i16).collect());
            }
            _ => {}
        }
    }
    let to_f32 = |x: f64| map(x) as f32;
    match data {
        VoxelData::U8(v) => VoxelData::F32(v.iter().map(|&x| to_f32(f64::from(x))).collect()),
        VoxelData::U16(v) => VoxelData::F32(v.iter().map(|&x| to_f32(f64::from(x))).collect()),
        VoxelData::I16(v) => VoxelData::F32(v.iter().map(|&x| to_f32(f64::from(x))).collect()),
        VoxelData::F32(v) => VoxelData::F32(v.iter().map(|&x| to_f32(f64::from(x))).collect()),
    }
}

/// Wraps a decompressor so that a compressed stream cut short reads as a decompression error
/// ("ends early") rather than as an operating-system read error.
pub(crate) struct EarlyEnd<R>(pub(crate) R);

impl<R: Read> Read for EarlyEnd<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(buf).map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("the compressed stream ends early (truncated file?): {e}"),
                )
            } else {
                e
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(bytes: &[u8], spec: DataSpec) -> Result<VoxelData, LoadError> {
        read_voxels(
            Path::new("t.raw"),
            bytes,
            &spec,
            Backing::Raw {
                available: bytes.len() as u64,
            },
            &Progress::new(),
        )
    }

    #[test]
    fn endian_and_conversion() {
        let spec = DataSpec {
            count: 2,
            ty: FileType::U16,
            endian: Endian::Big,
        };
        assert_eq!(
            read(&[1, 2, 0, 5], spec).unwrap(),
            VoxelData::U16(vec![258, 5])
        );
        let spec = DataSpec {
            count: 2,
            ty: FileType::I8,
            endian: Endian::Little,
        };
        assert_eq!(read(&[0xff, 7], spec).unwrap(), VoxelData::I16(vec![-1, 7]));
        let spec = DataSpec {
            count: 1,
            ty: FileType::I32,
            endian: Endian::Little,
        };
        assert_eq!(
            read(&(-70_000i32).to_le_bytes(), spec).unwrap(),
            VoxelData::F32(vec![-70_000.0])
        );
    }

    #[test]
    fn size_errors_name_the_file() {
        let spec = DataSpec {
            count: 4,
            ty: FileType::U16,
            endian: Endian::Little,
        };
        let e = read(&[0; 7], spec).unwrap_err();
        assert!(
            matches!(
                e.problem,
                Problem::Truncated {
                    expected: 8,
                    found: 7
                }
            ),
            "{e}"
        );
        assert!(e.to_string().starts_with("t.raw: truncated"), "{e}");
        let e = read(&[0; 9], spec).unwrap_err();
        assert!(matches!(e.problem, Problem::SizeMismatch { .. }), "{e}");
        // A compressed stream that ends early is truncation too.
        let e = read_voxels(
            Path::new("t.gz"),
            &[0u8; 3][..],
            &spec,
            Backing::Compressed { compressed: 3 },
            &Progress::new(),
        )
        .unwrap_err();
        assert!(
            matches!(
                e.problem,
                Problem::Truncated {
                    expected: 8,
                    found: 3
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn rescale_keeps_integers_when_they_fit() {
        assert_eq!(
            rescale(VoxelData::I16(vec![0, 2000]), 1.0, -1024.0),
            VoxelData::I16(vec![-1024, 976])
        );
        assert_eq!(
            rescale(VoxelData::U8(vec![0, 10]), 0.5, 1.0),
            VoxelData::F32(vec![1.0, 6.0])
        );
    }
}
