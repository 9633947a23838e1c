//! The session: start, autosave and save it (atomically), and offer to restore the previous
//! one after a crash.

use std::path::PathBuf;

use super::Workbench;
use super::session::{self, CameraState, Session};
use crate::gui::dock::Dock;

impl Workbench {
    /// Reads the session at `path` (the dock's layout, the recent volumes and the GPU budget apply at once; a session that did
    /// not end cleanly is offered for restoring) and marks it running.
    pub fn start_session(&mut self, path: Option<PathBuf>) {
        self.session.set_path(path);
        let Some(path) = self.session.path().map(std::path::Path::to_path_buf) else {
            return;
        };
        if let Some(dir) = path.parent() {
            self.library.set_user_dir(dir.join(session::LIBRARY_DIR));
        }
        match session::load(&path) {
            Ok(previous) => {
                if let Some(dock) = previous.dock.clone().filter(Dock::is_complete) {
                    self.dock = dock;
                }
                self.recent.clone_from(&previous.recent);
                if self.budget.restore(previous.gpu_budget_mib) {
                    self.share_budget();
                }
                if previous.worth_restoring() {
                    self.session.offer_restore(previous);
                }
            }
            Err(e) => self.toast(format!("session not restored: {e:#}")),
        }
        self.save_session(false);
    }

    /// What the session file would hold now.
    pub fn session_snapshot(&self, clean_exit: bool) -> Session {
        Session {
            volume: self.loaded.as_ref().map(|l| l.source.clone()),
            preset_json: self
                .loaded
                .as_ref()
                .and_then(|_| session::preset_json(self.doc.preset())),
            preset_dirty: self.doc.is_dirty(),
            camera: Some(CameraState::new(self.viewport.camera)),
            dock: Some(self.dock.clone()),
            recent: self.recent.clone(),
            gpu_budget_mib: self.budget.chosen_mib(),
            clean_exit,
        }
    }

    /// Writes the session now (`clean_exit` true when the window closes normally).
    pub fn save_session(&mut self, clean_exit: bool) {
        if self.session.path().is_none() {
            return;
        }
        let snapshot = self.session_snapshot(clean_exit);
        if let Err(e) = self.session.save(snapshot) {
            self.toast(format!("session not saved: {e:#}"));
        }
    }

    pub(super) fn autosave(&mut self) {
        if self.session.autosave_may_be_due() && self.session.changed(&self.session_snapshot(false))
        {
            self.save_session(false);
        }
    }

    /// Restores `previous`: opens its volume, then applies its preset and camera when loaded.
    pub fn restore(&mut self, ctx: &egui::Context, previous: Session) {
        if let Some(volume) = previous.volume.clone() {
            self.session.restore_after_load(previous);
            self.open(ctx, &volume);
        }
    }

    pub(super) fn restore_ui(&mut self, ctx: &egui::Context) {
        if let Some(previous) = self.session.offer_ui(ctx) {
            self.restore(ctx, previous);
        }
    }
}
