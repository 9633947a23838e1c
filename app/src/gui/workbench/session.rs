//! The session file: the volume, the preset (native JSON), the camera, the arrangement of the panes and the
//! recent volumes, autosaved atomically to `session.json` in the config directory
//! (`VOLTF_CONFIG_DIR`, else `$XDG_CONFIG_HOME/voltf`, else `~/.config/voltf`).
//!
//! `clean_exit` is written `false` while the window runs and `true` when it closes normally, so
//! a start that finds `false` knows the last run crashed or was killed and offers to restore.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};
use voltf_core::preset::Preset;
use voltf_render::OrbitCamera;

use crate::gui::dock::Dock;

/// The environment variable that overrides the config directory (tests use it).
pub const CONFIG_DIR_VAR: &str = "VOLTF_CONFIG_DIR";
/// The preset library's folder in the config directory.
pub const LIBRARY_DIR: &str = "library";
/// The session file's name in the config directory.
pub const SESSION_FILE: &str = "session.json";

/// The camera as the session stores it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraState {
    /// Azimuth, degrees.
    pub azimuth_deg: f64,
    /// Elevation, degrees.
    pub elevation_deg: f64,
    /// Zoom factor.
    pub zoom: f64,
    /// Pan, half view heights (as [`OrbitCamera::pan`]).
    #[serde(default)]
    pub pan: [f64; 2],
}

impl CameraState {
    /// The state of `camera`.
    pub fn new(camera: OrbitCamera) -> Self {
        Self {
            azimuth_deg: camera.azimuth_deg,
            elevation_deg: camera.elevation_deg,
            zoom: camera.zoom,
            pan: camera.pan,
        }
    }

    /// The orbit camera.
    pub fn camera(&self) -> OrbitCamera {
        OrbitCamera {
            azimuth_deg: self.azimuth_deg,
            elevation_deg: self.elevation_deg,
            zoom: self.zoom,
            pan: self.pan,
        }
    }
}

/// Everything the session file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// What was open (path or `sample:…`).
    pub volume: Option<String>,
    /// The preset being edited, native voltf JSON.
    pub preset_json: Option<String>,
    /// Whether the preset had unsaved changes.
    pub preset_dirty: bool,
    /// The camera.
    pub camera: Option<CameraState>,
    /// The arrangement of the window's panes (`None`: the default).
    #[serde(default)]
    pub dock: Option<Dock>,
    /// Recent volumes, newest first.
    pub recent: Vec<String>,
    /// The GPU memory budget chosen in the View menu, MiB (`None`: the default).
    #[serde(default)]
    pub gpu_budget_mib: Option<u32>,
    /// False while a window runs; true after a normal close.
    pub clean_exit: bool,
}

impl Default for Session {
    fn default() -> Self {
        Self {
            volume: None,
            preset_json: None,
            preset_dirty: false,
            camera: None,
            dock: None,
            recent: Vec::new(),
            gpu_budget_mib: None,
            clean_exit: true,
        }
    }
}

impl Session {
    /// The preset stored in the session, if any and readable.
    pub fn preset(&self) -> Option<Preset> {
        let text = self.preset_json.as_ref()?;
        let mut imported = voltf_core::preset::native::read(text).ok()?;
        (!imported.is_empty()).then(|| imported.swap_remove(0).preset)
    }

    /// Whether the session has something a crash would lose.
    pub fn worth_restoring(&self) -> bool {
        !self.clean_exit && self.volume.is_some()
    }
}

/// The config directory.
pub fn config_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os(CONFIG_DIR_VAR) {
        return Some(PathBuf::from(dir));
    }
    if let Some(dir) = std::env::var_os("XDG_CONFIG_HOME") {
        return Some(PathBuf::from(dir).join("voltf"));
    }
    std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".config").join("voltf"))
}

/// The session file's path.
pub fn session_path() -> Option<PathBuf> {
    config_dir().map(|d| d.join(SESSION_FILE))
}

/// Reads the session from `path`; a missing file is an empty session, a broken one an error.
pub fn load(path: &Path) -> anyhow::Result<Session> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Session::default()),
        Err(e) => return Err(e).with_context(|| format!("{}: cannot read", path.display())),
    };
    serde_json::from_str(&text).with_context(|| format!("{}: not a voltf session", path.display()))
}

/// Writes the session to `path` atomically, creating the directory.
pub fn save(path: &Path, session: &Session) -> anyhow::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the directory", dir.display()))?;
    }
    let json = serde_json::to_string_pretty(session)?;
    Ok(voltf_core::atomic_write::write_bytes(
        path,
        json.as_bytes(),
    )?)
}

/// A preset as native JSON for the session.
pub fn preset_json(preset: &Preset) -> Option<String> {
    voltf_core::preset::native::write(preset).ok()
}
