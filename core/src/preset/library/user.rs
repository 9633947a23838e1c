//! The user's presets: native preset files (`*.json`) in one folder, saved atomically, listed
//! in name order; a file that does not read is reported by name and skipped.

use std::path::{Path, PathBuf};

use super::super::{Preset, PresetError, PresetFormat, PresetProblem, files};

/// The most presets of one name told apart by a number (the next overwrites the last).
const MAX_SAME_NAME: usize = 10_000;
/// Largest library file read, bytes (a preset is a few kilobytes).
const MAX_FILE_BYTES: u64 = 4 << 20;

/// A preset in the user's library.
#[derive(Clone, Debug, PartialEq)]
pub struct UserPreset {
    /// Its file.
    pub path: PathBuf,
    /// The preset.
    pub preset: Preset,
}

/// The folder of the user's presets.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UserLibrary {
    dir: PathBuf,
}

impl UserLibrary {
    /// The library in `dir` (created on the first save).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The presets in the folder, sorted by name, and the files that could not be read. A
    /// missing folder is an empty library.
    pub fn list(&self) -> (Vec<UserPreset>, Vec<PresetError>) {
        let Ok(entries) = std::fs::read_dir(&self.dir) else {
            return (Vec::new(), Vec::new());
        };
        let mut presets = Vec::new();
        let mut errors = Vec::new();
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json") && p.is_file())
            .collect();
        paths.sort();
        for path in paths {
            match read(&path) {
                Ok(preset) => presets.push(UserPreset { path, preset }),
                Err(e) => errors.push(e),
            }
        }
        presets.sort_by(|a, b| a.preset.name.cmp(&b.preset.name).then(a.path.cmp(&b.path)));
        (presets, errors)
    }

    /// Saves `preset` as a new file named after it (a number appended when the name is taken).
    pub fn save(&self, preset: &Preset) -> Result<UserPreset, PresetError> {
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| PresetError::new(&self.dir, PresetProblem::Io(e)))?;
        let path = self.free_path(&preset.name, None);
        files::write_file(&path, preset, PresetFormat::Native)?;
        Ok(UserPreset {
            path,
            preset: preset.clone(),
        })
    }

    /// Renames `entry` to `name`: the preset's name and its file (the new file is written
    /// before the old one is removed).
    pub fn rename(&self, entry: &UserPreset, name: &str) -> Result<UserPreset, PresetError> {
        let preset = Preset {
            name: name.to_owned(),
            ..entry.preset.clone()
        };
        let path = self.free_path(name, Some(&entry.path));
        files::write_file(&path, &preset, PresetFormat::Native)?;
        if path != entry.path {
            remove(&entry.path)?;
        }
        Ok(UserPreset { path, preset })
    }

    /// Deletes `entry`'s file.
    pub fn delete(&self, entry: &UserPreset) -> Result<(), PresetError> {
        remove(&entry.path)
    }

    /// A file for `name` that no other preset uses (`own` may be reused).
    fn free_path(&self, name: &str, own: Option<&Path>) -> PathBuf {
        let stem = file_stem(name);
        (1..=MAX_SAME_NAME)
            .map(|k| {
                let file = if k == 1 {
                    format!("{stem}.json")
                } else {
                    format!("{stem}-{k}.json")
                };
                self.dir.join(file)
            })
            .find(|p| Some(p.as_path()) == own || !p.exists())
            .unwrap_or_else(|| self.dir.join(format!("{stem}-{}.json", MAX_SAME_NAME + 1)))
    }
}

/// A file stem for a preset name: letters and digits kept (lower-cased), runs of anything else
/// as one `-`; "preset" for a name with none.
pub fn file_stem(name: &str) -> String {
    let mut stem = String::new();
    for c in name.chars() {
        if c.is_alphanumeric() {
            stem.extend(c.to_lowercase());
        } else if !stem.is_empty() && !stem.ends_with('-') {
            stem.push('-');
        }
    }
    let stem = stem.trim_end_matches('-');
    let stem: String = stem.chars().take(64).collect();
    if stem.is_empty() {
        "preset".to_owned()
    } else {
        stem
    }
}

fn read(path: &Path) -> Result<Preset, PresetError> {
    let len = std::fs::metadata(path)
        .map_err(|e| PresetError::new(path, PresetProblem::Io(e)))?
        .len();
    if len > MAX_FILE_BYTES {
        return Err(PresetError::new(
            path,
            PresetProblem::Format(format!(
                "{len} bytes: larger than a library preset can be ({MAX_FILE_BYTES})"
            )),
        ));
    }
    Ok(files::load(path, Some(PresetFormat::Native), None)?.preset)
}

fn remove(path: &Path) -> Result<(), PresetError> {
    std::fs::remove_file(path).map_err(|e| PresetError::new(path, PresetProblem::Io(e)))
}
