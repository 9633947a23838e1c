//! Opening a volume in the workbench: the [`Loader`](super::loader::Loader)'s job started, its
//! result installed (a fresh document, scene and camera), and the GPU budget it opens under.

use voltf_render::Scene;

use super::{MAX_RECENT, Workbench};
use crate::gui::document::Document;
use crate::gui::editors::tf1d::target::TfTarget;
use crate::gui::loaded::Loaded;
use voltf_core::preset::{default_channels, default_preset};

impl Workbench {
    /// Starts loading `source` (path, DICOM folder or `sample:…`) in the background.
    pub fn open(&mut self, ctx: &egui::Context, source: &str) {
        source.clone_into(&mut self.volume_text);
        if let Err(e) = self
            .loader
            .open(ctx, source, self.budget.max_texture_bytes())
        {
            self.error = Some(format!("{e:#}"));
        }
    }

    /// Sets the GPU memory budget to `mib` and reloads the open volume under it (the document,
    /// its undo history and the camera stay).
    pub fn apply_budget(&mut self, ctx: &egui::Context, mib: u32) {
        let mib = self.budget.choose(mib);
        self.share_budget();
        if let Some(source) = self.loaded.as_ref().map(|l| l.source.clone()) {
            self.reload_keeps_view = true;
            self.open(ctx, &source);
        }
        self.toast(format!("GPU memory budget {mib} MiB"));
    }

    /// Gives the window's context the budget for its later uploads.
    pub(super) fn share_budget(&self) {
        if let Some(gpu) = &self.gpu {
            gpu.current().set_options(self.budget.options());
        }
    }

    /// Starts streaming a stand-in's full-resolution histograms once the viewport has drawn
    /// (or cannot draw), and replaces the stand-in's with them once they are done.
    pub(super) fn poll_stats_job(&mut self, ctx: &egui::Context) {
        let report = self.viewport.report();
        let drawn = report.frames > 0 || report.error.is_some() || self.gpu.is_none();
        if let Some(error) = self.loader.poll_stats(ctx, drawn, self.loaded.as_mut()) {
            self.error = Some(error);
        }
    }

    pub(super) fn poll_job(&mut self) {
        match self.loader.poll() {
            Some(Ok(loaded)) => self.install_loaded(loaded),
            Some(Err(e)) => {
                self.error = Some(format!("{e:#}"));
                // The command line's label map was for that volume.
                self.first_labels = None;
            }
            None => {}
        }
    }

    /// Shows a freshly loaded volume: the command line's preset for the first one, else a new
    /// default preset unless the current one has unsaved edits; fresh tables, the source in the
    /// recent list.
    pub(super) fn install_loaded(&mut self, loaded: Loaded) {
        self.error = None;
        let same = self.loaded.as_ref().map(|l| l.source.as_str()) == Some(loaded.source.as_str());
        if std::mem::take(&mut self.reload_keeps_view) && same {
            // The same volume again (a new GPU budget): the document and the view stay; the
            // label map is closed (the upload may now be bricked).
            self.scene = Scene::default();
            self.label_map_name = None;
            self.label_job = None;
            self.loaded = Some(loaded);
            return;
        }
        // A balance measured on the volume before is not this one's.
        if let Some(balancing) = self.balancing.take() {
            balancing.cancel();
        }
        self.editors.tf1d.balance = crate::gui::editors::tf1d::balance_ui::BalanceUi::default();
        // The 1D editor edits the new volume's own TF, or a multi-channel image's first channel.
        self.editors.tf1d.target = if loaded.channels.is_some() {
            TfTarget::Channel(0)
        } else {
            TfTarget::Volume
        };
        self.shares_seen = None;
        let restore = self.session.take_pending_for(&loaded.source);
        if let Some(restore) = &restore {
            if let Some(preset) = restore.preset() {
                if restore.preset_dirty {
                    // Still unsaved: one undo step away from the volume's default preset.
                    self.doc = Document::new(new_preset(&loaded));
                    self.doc.replace("restored session", preset);
                } else {
                    self.doc = Document::new(preset);
                }
            }
            match restore.camera {
                Some(camera) => self.viewport.camera = camera.camera(),
                None => self.viewport.reset_view(&loaded.volume),
            }
        } else {
            // A new volume starts from its default view (anterior for a patient volume).
            self.viewport.reset_view(&loaded.volume);
        }
        if restore.is_none() && !self.doc.is_dirty() {
            self.doc = Document::new(new_preset(&loaded));
        }
        if let Some(preset) = self.first_preset.take() {
            // The command line's preset wins over the default and the session's.
            self.doc = Document::new(preset);
        }
        // A new volume draws no label map (the old one was on the old grid).
        self.scene = Scene::default();
        self.channel_view = super::channel_view::ChannelView::default();
        self.label_map_name = None;
        self.label_job = None;
        self.recent.retain(|s| s != &loaded.source);
        self.recent.insert(0, loaded.source.clone());
        self.recent.truncate(MAX_RECENT);
        self.loaded = Some(loaded);
    }

    pub(super) fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()));
        if let Some(path) = dropped {
            self.open(ctx, &path.to_string_lossy());
        }
    }
}

/// The preset a newly opened volume starts with: the default from its histogram, and for a
/// multi-channel image one entry per channel (its own ramp, in its own colour).
fn new_preset(loaded: &Loaded) -> voltf_core::preset::Preset {
    let diagonal = loaded.volume.diagonal_world();
    let mut preset = default_preset(&loaded.histogram_1d, diagonal);
    if let Some(channels) = &loaded.channels {
        preset.channels = default_channels(&channels.histograms, diagonal);
    }
    preset
}
