//! Paths the readers share: a volume's name from its file, and the data file a detached header
//! names.

use std::path::{Path, PathBuf};

use crate::{LoadError, Problem};

/// The name a volume read from `path` gets: its file name.
pub(crate) fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Resolves the data file a header names (`data file:` in NRRD, `ElementDataFile` in
/// MetaImage) against the header's folder. `format` names the format in the error for the
/// multi-file forms (`LIST`, `%d` patterns), which voltf does not read.
pub(crate) fn resolve_data_file(
    header: &Path,
    name: &str,
    field: &str,
    format: &str,
) -> Result<PathBuf, LoadError> {
    let upper = name.to_ascii_uppercase();
    if upper == "LIST" || upper.starts_with("LIST ") || name.contains('%') {
        return Err(LoadError::new(
            header,
            Problem::Unsupported(format!(
                "multi-file {format} data (`{field} {name}`): voltf reads one data file"
            )),
        ));
    }
    if name.is_empty() {
        return Err(LoadError::header(header, format!("`{field}` is empty")));
    }
    let data = Path::new(name);
    let data = if data.is_absolute() {
        data.to_path_buf()
    } else {
        header.parent().unwrap_or_else(|| Path::new("")).join(data)
    };
    if data.is_dir() {
        return Err(LoadError::header(
            header,
            format!("`{field} {name}` names a directory, not a data file"),
        ));
    }
    Ok(data)
}
