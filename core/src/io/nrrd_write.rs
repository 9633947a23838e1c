//! NRRD writer: one attached-header `.nrrd` file, raw or gzip, little-endian, written
//! atomically (a temporary file in the same folder, renamed over the target at the end).
//!
//! A volume with an [`Orientation`](crate::Orientation) is written with `space directions`
//! (spacing × direction per axis), `space origin` and its patient frame as `space`; one without
//! is written with `spacings`.
//! [`super::nrrd::read`] reads every file this writes back to an equal volume.

use std::io::Write;
use std::path::Path;

pub use crate::atomic_write::WriteError;
use crate::atomic_write::write_atomically;
use crate::io::decode::Endian;
use crate::{Volume, VoxelData, VoxelType};

/// How [`write()`] encodes the voxel data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NrrdEncoding {
    /// Uncompressed little-endian samples (fastest to read back).
    #[default]
    Raw,
    /// gzip-compressed little-endian samples.
    Gzip,
}

/// Voxels converted and written at a time on a big-endian machine.
const CHUNK_VOXELS: usize = 1 << 20;

/// Writes `volume` to `path` as an attached-header NRRD file.
///
/// The file appears complete or not at all: the data goes to a temporary file beside `path`,
/// which replaces `path` only once everything is written and synced.
pub fn write(volume: &Volume, path: &Path, encoding: NrrdEncoding) -> Result<(), WriteError> {
    let header = header(volume, encoding);
    write_atomically(path, |out| {
        out.write_all(header.as_bytes())?;
        match encoding {
            NrrdEncoding::Raw => write_samples(out, volume.data()),
            NrrdEncoding::Gzip => {
                let mut gz = flate2::write::GzEncoder::new(out, flate2::Compression::default());
                write_samples(&mut gz, volume.data())?;
                gz.finish()?;
                Ok(())
            }
        }
    })
}

/// The header text, ending with the blank line that separates it from the data.
fn header(volume: &Volume, encoding: NrrdEncoding) -> String {
    use std::fmt::Write as _;
    let ty = match volume.voxel_type() {
        VoxelType::U8 => "uint8",
        VoxelType::U16 => "uint16",
        VoxelType::I16 => "int16",
        VoxelType::F32 => "float",
    };
    let [x, y, z] = volume.dims();
    let spacing = volume.spacing();
    let mut h = String::from("NRRD0004\n# Written by voltf\n");
    // Writing to a String cannot fail.
    let _ = writeln!(h, "type: {ty}\ndimension: 3\nsizes: {x} {y} {z}");
    if let Some(o) = volume.orientation() {
        let vector = |v: [f64; 3]| format!("({:?},{:?},{:?})", v[0], v[1], v[2]);
        let directions: Vec<String> = (0..3)
            .map(|axis| vector(o.directions[axis].map(|c| c * spacing[axis])))
            .collect();
        let space = o.frame.map_or_else(
            || "space dimension: 3".to_owned(),
            |f| format!("space: {}", f.nrrd_space()),
        );
        let _ = writeln!(
            h,
            "{space}\nspace directions: {}\nspace origin: {}\nkinds: domain domain domain",
            directions.join(" "),
            vector(o.origin)
        );
    } else {
        let _ = writeln!(
            h,
            "spacings: {:?} {:?} {:?}",
            spacing[0], spacing[1], spacing[2]
        );
    }
    let encoding = match encoding {
        NrrdEncoding::Raw => "raw",
        NrrdEncoding::Gzip => "gzip",
    };
    let _ = writeln!(h, "endian: little\nencoding: {encoding}\n");
    h
}

/// Writes the samples little-endian, converting in chunks on a big-endian machine.
fn write_samples(out: &mut impl Write, data: &VoxelData) -> std::io::Result<()> {
    if Endian::native() == Endian::Little {
        return out.write_all(data.as_bytes());
    }
    let size = data.voxel_type().size_bytes();
    let mut buf = Vec::with_capacity(CHUNK_VOXELS * size);
    for chunk in data.as_bytes().chunks(CHUNK_VOXELS * size) {
        buf.clear();
        for sample in chunk.chunks_exact(size) {
            buf.extend(sample.iter().rev());
        }
        out.write_all(&buf)?;
    }
    Ok(())
}
