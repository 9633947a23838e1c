//! [`SessionKeeper`]: the session file's state — where it is, when it was last written and
//! with what, the crashed session offered for restoring (its dialog) and the one being
//! restored. The workbench gives it snapshots; it decides when to write them.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::session::{self, Session};

/// How often the session is autosaved (when it changed).
const AUTOSAVE_INTERVAL: Duration = Duration::from_secs(2);

/// The session file and its autosave.
#[derive(Default)]
pub struct SessionKeeper {
    path: Option<PathBuf>,
    /// A crashed session the user may restore (shown as a dialog).
    offer: Option<Session>,
    /// The session being restored: applied once its volume is loaded.
    pending: Option<Session>,
    last_saved: Option<(Instant, Session)>,
}

impl SessionKeeper {
    /// Keeps the session at `path` (`None`: no session).
    pub fn set_path(&mut self, path: Option<PathBuf>) {
        self.path = path;
    }

    /// Where the session is autosaved; `None` disables the session.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The crashed session offered for restoring, while the dialog shows.
    pub fn offer(&self) -> Option<&Session> {
        self.offer.as_ref()
    }

    /// Offers `previous` for restoring.
    pub fn offer_restore(&mut self, previous: Session) {
        self.offer = Some(previous);
    }

    /// Marks `previous` as being restored (its volume is loading).
    pub fn restore_after_load(&mut self, previous: Session) {
        self.pending = Some(previous);
    }

    /// The session being restored, once its volume `source` is loaded.
    pub fn take_pending_for(&mut self, source: &str) -> Option<Session> {
        self.pending
            .take()
            .filter(|r| r.volume.as_deref() == Some(source))
    }

    /// Writes `snapshot` (atomically) and remembers it; `Ok` without a session.
    pub fn save(&mut self, snapshot: Session) -> anyhow::Result<()> {
        let Some(path) = &self.path else {
            return Ok(());
        };
        let result = session::save(path, &snapshot);
        self.last_saved = Some((Instant::now(), snapshot));
        result
    }

    /// Whether an autosave may be due now: a session is kept, no restore is offered, and the
    /// last write is two seconds old (or none was made).
    pub fn autosave_may_be_due(&self) -> bool {
        self.path.is_some()
            && self.offer.is_none()
            && self
                .last_saved
                .as_ref()
                .is_none_or(|(at, _)| at.elapsed() >= AUTOSAVE_INTERVAL)
    }

    /// Whether `snapshot` differs from what was last written.
    pub fn changed(&self, snapshot: &Session) -> bool {
        self.last_saved.as_ref().is_none_or(|(_, s)| s != snapshot)
    }

    /// The restore dialog: the session to restore once the user chose Restore (the offer is
    /// forgotten on either choice).
    pub fn offer_ui(&mut self, ctx: &egui::Context) -> Option<Session> {
        let offer = self.offer.as_ref()?;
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
            Some(true) => self.offer.take(),
            Some(false) => {
                self.offer = None;
                None
            }
            None => None,
        }
    }
}
