//! A spacing the user gives in place of the file's: `--spacing` ([`super::LoadOptions::spacing`])
//! or a sidecar `PATH.spacing.json` holding `{"spacing": [sx, sy, sz]}` (world units), beside
//! the file or folder.

use std::io::Read as _;
use std::path::{Path, PathBuf};

use crate::{LoadError, Problem, Volume};

/// A sidecar larger than this is refused.
const MAX_SIDECAR_BYTES: u64 = 64 * 1024;

/// The sidecar of `path`: its name with `.spacing.json` appended.
pub fn sidecar_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".spacing.json");
    PathBuf::from(name)
}

/// `volume` with the spacing `given` names, else the one in `path`'s sidecar (when `sidecar`
/// and one exists), else as read.
pub(crate) fn apply(
    volume: Volume,
    path: &Path,
    given: Option<[f64; 3]>,
    sidecar: bool,
) -> Result<Volume, LoadError> {
    let (spacing, source, by) = match given {
        Some(spacing) => (spacing, path.to_path_buf(), " (given by --spacing)"),
        None if sidecar => {
            let side = sidecar_path(path);
            if !side.is_file() {
                return Ok(volume);
            }
            (read_sidecar(&side)?, side, "")
        }
        None => return Ok(volume),
    };
    volume
        .with_spacing(spacing)
        .map_err(|e| LoadError::new(source, Problem::Spacing(format!("{e}{by}"))))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    spacing: [f64; 3],
}

fn read_sidecar(path: &Path) -> Result<[f64; 3], LoadError> {
    let file = std::fs::File::open(path).map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    let mut text = Vec::new();
    file.take(MAX_SIDECAR_BYTES + 1)
        .read_to_end(&mut text)
        .map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    if text.len() as u64 > MAX_SIDECAR_BYTES {
        return Err(LoadError::header(
            path,
            format!("the sidecar is larger than {MAX_SIDECAR_BYTES} bytes"),
        ));
    }
    let parsed: Sidecar = serde_json::from_slice(&text).map_err(|e| {
        LoadError::header(
            path,
            format!("invalid spacing JSON (expected {{\"spacing\": [sx, sy, sz]}}): {e}"),
        )
    })?;
    Ok(parsed.spacing)
}
