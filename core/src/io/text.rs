//! Text helpers shared by the readers of text-header formats (NRRD, MetaImage): header lines
//! read under a size cap, and voxel data stored as text numbers.

use std::io::{BufRead, Read};
use std::path::Path;

use crate::io::decode::{Backing, DataSpec, Endian, FileType, read_voxels};
use crate::{LoadError, Problem, Progress, VoxelData};

/// Longest header accepted, in bytes: real NRRD and MetaImage headers are a few hundred bytes,
/// and the cap keeps a binary file without a blank line from being read as one huge header.
const MAX_HEADER_BYTES: u64 = 1 << 20;

/// Reads one header line (without its line ending), counting the bytes consumed; `None` at the
/// end of the file.
pub(crate) fn next_line(
    path: &Path,
    reader: &mut impl BufRead,
    consumed: &mut u64,
) -> Result<Option<String>, LoadError> {
    let left = MAX_HEADER_BYTES.saturating_sub(*consumed);
    let mut buf = Vec::new();
    let n = reader
        .by_ref()
        .take(left)
        .read_until(b'\n', &mut buf)
        .map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    *consumed += n as u64;
    if buf.last() == Some(&b'\n') {
        buf.pop();
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    } else if n as u64 == left {
        return Err(LoadError::header(
            path,
            format!(
                "the header is longer than {MAX_HEADER_BYTES} bytes (is this really a text header?)"
            ),
        ));
    } else if n == 0 {
        return Ok(None);
    }
    Ok(Some(String::from_utf8_lossy(&buf).into_owned()))
}

/// Reads `spec.count` whitespace- (or comma-) separated numbers from `reader`, which holds
/// `available` bytes, and stores them as [`read_voxels`] would (`spec.endian` is ignored).
pub(crate) fn read_text_voxels(
    path: &Path,
    reader: impl Read,
    available: u64,
    spec: &DataSpec,
    progress: &Progress,
) -> Result<VoxelData, LoadError> {
    // Every number takes at least one character and one separator (the last may lack it).
    if spec.count > available.saturating_add(1) / 2 {
        return Err(LoadError::new(
            path,
            Problem::Truncated {
                expected: spec.count.saturating_mul(2).saturating_sub(1),
                found: available,
            },
        ));
    }
    let mut text = Vec::new();
    reader
        .take(available)
        .read_to_end(&mut text)
        .map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    progress
        .check()
        .map_err(|c| LoadError::new(path, c.into()))?;
    let size = spec.ty.size_bytes();
    // Bounded by the check above: at most 4 bytes of binary per byte of text.
    let mut bytes = Vec::with_capacity(spec.count as usize * size);
    let mut found = 0u64;
    let tokens = text
        .split(|b| b.is_ascii_whitespace() || *b == b',')
        .filter(|t| !t.is_empty());
    for token in tokens {
        found += 1;
        if found > spec.count {
            continue; // Counted for the error below.
        }
        let token = String::from_utf8_lossy(token);
        push_text_sample(&mut bytes, spec.ty, &token).ok_or_else(|| {
            LoadError::header(
                path,
                format!(
                    "text data: value {found} `{token}` is not a valid {:?} sample",
                    spec.ty
                ),
            )
        })?;
    }
    if found != spec.count {
        return Err(LoadError::header(
            path,
            format!(
                "text data holds {found} values but the header needs {}",
                spec.count
            ),
        ));
    }
    let native = DataSpec {
        endian: Endian::native(),
        ..*spec
    };
    let available = bytes.len() as u64;
    read_voxels(
        path,
        bytes.as_slice(),
        &native,
        Backing::Raw { available },
        progress,
    )
}

/// Parses one text sample of type `ty` and appends its native-endian bytes.
fn push_text_sample(bytes: &mut Vec<u8>, ty: FileType, token: &str) -> Option<()> {
    macro_rules! push {
        ($t:ty) => {
            bytes.extend_from_slice(&token.parse::<$t>().ok()?.to_ne_bytes())
        };
    }
    match ty {
        FileType::I8 => push!(i8),
        FileType::U8 => push!(u8),
        FileType::I16 => push!(i16),
        FileType::U16 => push!(u16),
        FileType::I32 => push!(i32),
        FileType::U32 => push!(u32),
        FileType::I64 => push!(i64),
        FileType::U64 => push!(u64),
        FileType::F32 => push!(f32),
        FileType::F64 => push!(f64),
    }
    Some(())
}
