//! Legacy VTK (`.vtk`) `DATASET STRUCTURED_POINTS`: `DIMENSIONS`, `SPACING` (or
//! `ASPECT_RATIO`), `ORIGIN`, then `POINT_DATA n` and one `SCALARS name type [1]` (an optional
//! `LOOKUP_TABLE` line), in `ASCII` or `BINARY` (big-endian, as VTK writes it).

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use super::legacy_type;
use crate::io::decode::{Backing, DataSpec, Endian, read_voxels};
use crate::io::paths::file_name;
use crate::io::text::{next_line, read_text_voxels};
use crate::{Limits, LoadError, Orientation, Problem, Progress, Volume};

/// Reads a legacy `.vtk` file of structured points.
pub fn read(path: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    let header = |message: String| LoadError::header(path, message);
    let err = |problem| LoadError::new(path, problem);
    progress.check().map_err(|c| err(c.into()))?;
    let file = std::fs::File::open(path).map_err(|e| err(Problem::Io(e)))?;
    let file_len = file.metadata().map_err(|e| err(Problem::Io(e)))?.len();
    let mut reader = BufReader::new(file);
    let mut consumed = 0_u64;
    let mut line = || next_line(path, &mut reader, &mut consumed);
    let first = line()?.unwrap_or_default();
    if !first.starts_with("# vtk DataFile") {
        return Err(header(
            "not a legacy VTK file (no `# vtk DataFile` line)".into(),
        ));
    }
    let _title = line()?;
    let binary = match line()?
        .unwrap_or_default()
        .trim()
        .to_ascii_uppercase()
        .as_str()
    {
        "ASCII" => false,
        "BINARY" => true,
        other => return Err(header(format!("expected ASCII or BINARY, found {other:?}"))),
    };
    let mut dims: Option<Vec<u64>> = None;
    let mut spacing = [1.0; 3];
    let mut origin = [0.0; 3];
    let mut points: Option<u64> = None;
    let ty;
    loop {
        let Some(text) = line()? else {
            return Err(header("the file ends before its SCALARS".into()));
        };
        let words: Vec<&str> = text.split_whitespace().collect();
        let Some(&key) = words.first() else {
            continue;
        };
        let three = |what: &str| -> Result<[f64; 3], LoadError> {
            let v: Vec<f64> = words[1..]
                .iter()
                .map(|w| w.parse())
                .collect::<Result<_, _>>()
                .map_err(|_| header(format!("{what} needs three numbers")))?;
            <[f64; 3]>::try_from(v).map_err(|_| header(format!("{what} needs three numbers")))
        };
        match key.to_ascii_uppercase().as_str() {
            "DATASET" => {
                let kind = words.get(1).copied().unwrap_or("");
                if !kind.eq_ignore_ascii_case("STRUCTURED_POINTS") {
                    return Err(err(Problem::Unsupported(format!(
                        "VTK dataset {kind} (voltf reads STRUCTURED_POINTS)"
                    ))));
                }
            }
            "DIMENSIONS" => {
                let v: Vec<u64> = words[1..]
                    .iter()
                    .map(|w| w.parse())
                    .collect::<Result<_, _>>()
                    .map_err(|_| header("DIMENSIONS needs three integers".into()))?;
                if v.len() != 3 {
                    return Err(header("DIMENSIONS needs three integers".into()));
                }
                dims = Some(v);
            }
            "SPACING" | "ASPECT_RATIO" => spacing = three("SPACING")?,
            "ORIGIN" => origin = three("ORIGIN")?,
            "POINT_DATA" => {
                points = Some(
                    words
                        .get(1)
                        .and_then(|w| w.parse().ok())
                        .ok_or_else(|| header("POINT_DATA needs a count".into()))?,
                );
            }
            "CELL_DATA" if points.is_none() => {
                return Err(err(Problem::Unsupported(
                    "VTK cell data (voltf reads point SCALARS)".into(),
                )));
            }
            "SCALARS" => {
                let name = words.get(2).copied().unwrap_or("");
                ty = legacy_type(name).ok_or_else(|| {
                    err(Problem::Unsupported(format!("VTK scalar type {name:?}")))
                })?;
                if let Some(&components) = words.get(3)
                    && components != "1"
                {
                    return Err(err(Problem::Unsupported(format!(
                        "SCALARS with {components} components (voltf reads one)"
                    ))));
                }
                break;
            }
            "FIELD" | "VECTORS" | "TENSORS" | "NORMALS" | "COLOR_SCALARS" => {
                return Err(err(Problem::Unsupported(format!(
                    "VTK {key} before the SCALARS (voltf reads a file whose first point array is SCALARS)"
                ))));
            }
            _ => {}
        }
    }
    let dims = dims.ok_or_else(|| header("no DIMENSIONS".into()))?;
    let count = limits.check_dims(&dims).map_err(err)?;
    if points.is_some_and(|p| p != count) {
        return Err(header(format!(
            "POINT_DATA {} but DIMENSIONS give {count} points",
            points.unwrap_or(0)
        )));
    }
    // An optional LOOKUP_TABLE line comes next; peek for it.
    {
        let buffered = reader.fill_buf().map_err(|e| err(Problem::Io(e)))?;
        let upper: Vec<u8> = buffered
            .iter()
            .take(12)
            .map(u8::to_ascii_uppercase)
            .collect();
        if upper.starts_with(b"LOOKUP_TABLE") {
            next_line(path, &mut reader, &mut consumed)?;
        }
    }
    let spec = DataSpec {
        count,
        ty,
        endian: Endian::Big,
    };
    spec.check_memory().map_err(err)?;
    let available = file_len.saturating_sub(consumed);
    let data = if binary {
        let expected = spec
            .byte_len()
            .ok_or_else(|| header("voxel data size overflows".into()))?;
        if available < expected {
            return Err(err(Problem::Truncated {
                expected,
                found: available,
            }));
        }
        // Other attributes may follow the scalars: read just the scalars' bytes.
        read_voxels(
            path,
            reader.take(expected),
            &spec,
            Backing::Raw {
                available: expected,
            },
            progress,
        )?
    } else {
        read_text_voxels(path, reader, available, &spec, progress)?
    };
    let dims = [dims[0] as usize, dims[1] as usize, dims[2] as usize];
    let orientation = Orientation {
        origin,
        ..Orientation::default()
    };
    Volume::new(file_name(path), dims, spacing, data)
        .map(|v| v.with_orientation(orientation))
        .map_err(|e| header(e.to_string()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn legacy_types() {
        use super::legacy_type;
        use crate::io::decode::FileType;
        assert_eq!(legacy_type("unsigned_short"), Some(FileType::U16));
        assert_eq!(legacy_type("FLOAT"), Some(FileType::F32));
        assert_eq!(legacy_type("bit"), None);
    }
}
