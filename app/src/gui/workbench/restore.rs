//! The session: start, autosave and save it (atomically), and offer to restore the previous
//! one after a crash.

use std::path::PathBuf;
use std::time::Instant;

use super::session::{self, CameraState, Session};
use super::{AUTOSAVE_INTERVAL, Workbench};
use crate::gui::dock::Dock;

impl Workbench {
    /// Reads the session at `path` (the dock's layout, the recent volumes and the GPU budget apply at once; a session that did
    /// not end cleanly is offered for restoring) and marks it running.
    pub fn start_session(&mut self, path: Option<PathBuf>) {
        self.session_path = path;
        let Some(path) = &self.session_path else {
            return;
        };
        if let Some(dir) = path.parent() {
            self.library.set_user_dir(dir.join(session::LIBRARY_DIR));
        }
        match session::load(path) {
            Ok(previous) => {
                if let Some(dock) = previous.dock.clone().filter(Dock::is_complete) {
                    self.dock = dock;
                }
                self.recent.clone_from(&previous.recent);
                if self.budget.restore(previous.gpu_budget_mib) {
                    self.share_budget();
                }
                if previous.worth_restoring() {
                    self.restore_offer = Some(previous);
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
        let Some(path) = self.session_path.clone() else {
            return;
        };
        let snapshot = self.session_snapshot(clean_exit);
        if let Err(e) = session::save(&path, &snapshot) {
            self.toast(format!("session not saved: {e:#}"));
        }
        self.last_autosave = Some((Instant::now(), snapshot));
    }

    pub(super) fn autosave(&mut self) {
        if self.session_path.is_none() || self.restore_offer.is_some() {
            return;
        }
        if let Some((at, saved)) = &self.last_autosave
            && (at.elapsed() < AUTOSAVE_INTERVAL || *saved == self.session_snapshot(false))
        {
            return;
        }
        self.save_session(false);
    }

    /// Restores `previous`: opens its volume, then applies its preset and camera when loaded.
    pub fn restore(&mut self, ctx: &egui::Context, previous: Session) {
        if let Some(volume) = previous.volume.clone() {
            self.pending_restore = Some(previous);
            self.open(ctx, &volume);
        }
    }

    pub(super) fn restore_ui(&mut self, ctx: &egui::Context) {
        let Some(offer) = &self.restore_offer else {
            return;
        };
        let volume = offer.volume.clone().unwrap_or_default();
        let mut choice = None;
        egui::Window::new("Restore the last session?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label(format!(
                    "voltf did not close normally last time. Restore {volume} with its preset{} \
                     and camera?",
                    if offer.preset_dirty {
                        " (unsaved changes)"
                    } else {
                        ""
                    }
                ));
                ui.horizontal(|ui| {
                    if ui
                        .button("Restore")
                        .on_hover_text("Open that volume with its preset and camera")
                        .clicked()
                    {
                        choice = Some(true);
                    }
                    if ui
                        .button("Discard")
                        .on_hover_text("Start fresh; the old session is forgotten")
                        .clicked()
                    {
                        choice = Some(false);
                    }
                });
            });
        match choice {
            Some(true) => {
                if let Some(offer) = self.restore_offer.take() {
                    self.restore(ctx, offer);
                }
            }
            Some(false) => self.restore_offer = None,
            None => {}
        }
    }
}
