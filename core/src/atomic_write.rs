//! Writing a file so that a crash never leaves a half-written one: the bytes go to a
//! temporary file in the same folder, which is synced and renamed over the target only once
//! everything is written. Volumes, sidecars, presets, tables, images and the session all go
//! through [`write_atomically`].
//!
//! A process killed mid-write leaves its temporary file (`.NAME.PID-N.tmp`) behind; the next
//! successful write of `NAME` removes those of processes no longer running (on Linux, by
//! `/proc/PID`; elsewhere, those older than a day).

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

/// Where no process table can be asked: a temporary file older than this is stale.
const STALE_AFTER: Duration = Duration::from_hours(24);

/// A file could not be written: `path` is the file being written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    /// The file that was being written.
    pub path: PathBuf,
    /// What the operating system reported.
    #[source]
    pub source: std::io::Error,
}

impl WriteError {
    /// Builds an error for `path`.
    pub fn new(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self {
            path: path.into(),
            source,
        }
    }
}

/// Runs `fill` on a temporary file in `path`'s folder, then syncs it and renames it to `path`;
/// on any failure the temporary file is removed and `path` is left as it was.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let err = |e| WriteError::new(path, e);
    let Some(name) = path.file_name() else {
        return Err(err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path names no file",
        )));
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let (temp, file) = loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp = folder.join(format!(
            ".{}.{}-{n}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        match OpenOptions::new().write(true).create_new(true).open(&temp) {
            Ok(file) => break (temp, file),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(err(e)),
        }
    };
    let result = (|| {
        let mut out = BufWriter::with_capacity(1 << 20, file);
        fill(&mut out)?;
        let file = out
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temp, path)
    })();
    if let Err(e) = result {
        // Best effort: the write already failed, report that error.
        let _ = std::fs::remove_file(&temp);
        return Err(err(e));
    }
    remove_stale_temporaries(folder, &name.to_string_lossy());
    Ok(())
}

/// Removes the temporary files of earlier writes of `name` in `folder` whose process is gone
/// (best effort: a file that cannot be read or removed stays).
fn remove_stale_temporaries(folder: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|f| f.strip_suffix(".tmp"))
        else {
            continue;
        };
        let Some(pid) = rest
            .split_once('-')
            .filter(|(_, n)| n.parse::<u64>().is_ok())
            .and_then(|(pid, _)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        let stale = match process_is_running(pid) {
            Some(running) => !running,
            None => entry
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| SystemTime::now().duration_since(t).ok())
                .is_some_and(|age| age > STALE_AFTER),
        };
        if stale {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Whether process `pid` runs (`None`: this platform cannot tell cheaply).
fn process_is_running(pid: u32) -> Option<bool> {
    if pid == std::process::id() {
        return Some(true);
    }
    if cfg!(target_os = "linux") {
        Some(Path::new("/proc").join(pid.to_string()).exists())
    } else {
        None
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomically(path, |out| out.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces_without_leaving_temporary_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.json");
        write_bytes(&path, b"one").unwrap();
        write_bytes(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let missing = dir.path().join("missing/out.json");
        let error = write_bytes(&missing, b"x").unwrap_err();
        assert_eq!(error.path, missing);
    }

    #[test]
    fn a_write_removes_the_temporaries_of_dead_writers_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.json");
        // Linux PIDs stop at 2^22: this writer is dead. This process's own may be writing.
        let dead = dir.path().join(".out.json.999999999-3.tmp");
        let ours = dir
            .path()
            .join(format!(".out.json.{}-77.tmp", std::process::id()));
        let other_file = dir.path().join(".other.json.999999999-3.tmp");
        let not_ours = dir.path().join(".out.json.notes.tmp");
        for p in [&dead, &ours, &other_file, &not_ours] {
            std::fs::write(p, b"partial").unwrap();
        }
        write_bytes(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(dead.exists(), !cfg!(target_os = "linux"));
        assert!(ours.exists() && other_file.exists() && not_ours.exists());
    }

    #[test]
    fn a_failed_fill_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keep.txt");
        write_bytes(&path, b"old").unwrap();
        let result = write_atomically(&path, |out| {
            out.write_all(b"partial")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(result.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
