//! The label map of the workbench: File ▸ "Open label map…" reads a segmentation on a job
//! thread (any volume reader), puts it on the volume's grid (resampled by nearest neighbour
//! through the patient frames when it lies elsewhere) and hands it to the main viewport's
//! scene; a preset without `labels` gets one style per label of the map (one undo step).

use std::sync::Arc;

use voltf_core::labels::LabelMap;
use voltf_core::preset::default_label_styles;
use voltf_render::SceneVolume;

use super::Workbench;
use crate::gui::job::{Job, JobState};

impl Workbench {
    /// Starts reading the label map at `path` for the loaded volume.
    pub fn open_label_map(&mut self, ctx: &egui::Context, path: &str) {
        let Some(loaded) = &self.loaded else {
            self.toast("open a volume before its label map");
            return;
        };
        if !matches!(loaded.scene, SceneVolume::InMemory(_)) {
            self.toast("a label map is drawn with a volume in one texture; this one is bricked");
            return;
        }
        let volume = Arc::clone(&loaded.volume);
        let spec = path.to_owned();
        let job = Job::spawn("voltf-label-map", ctx, move |job| {
            job.set_stage("reading the label map");
            let file = voltf_core::io::load(
                &spec,
                &voltf_core::io::LoadOptions::default(),
                &job.progress,
            )?;
            let (map, same_grid) =
                LabelMap::on_grid_of(&file, &volume).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
            let name = std::path::Path::new(&spec)
                .file_name()
                .map_or_else(|| spec.clone(), |n| n.to_string_lossy().into_owned());
            let name = if same_grid {
                name
            } else {
                format!("{name} (resampled onto the volume's grid)")
            };
            Ok((name, Arc::new(map)))
        });
        match job {
            Ok(job) => self.label_job = Some(job),
            Err(e) => self.toast(format!("cannot read the label map: {e}")),
        }
    }

    /// Picks up a finished label map.
    pub(super) fn poll_label_job(&mut self) {
        let Some(job) = &self.label_job else { return };
        let JobState::Done(result) = job.poll() else {
            return;
        };
        self.label_job = None;
        match result {
            Ok((name, map)) => {
                if self.doc.preset().labels.is_empty() {
                    let styles = default_label_styles(map.present());
                    self.doc.edit("label map's labels", |p| p.labels = styles);
                }
                self.scene.set_label_map(Some(map));
                self.toast(format!("label map {name}"));
                self.label_map_name = Some(name);
            }
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    /// The label map to open with the first volume (the command line's `--labels`).
    pub fn set_first_labels(&mut self, path: Option<String>) {
        self.first_labels = path;
    }

    /// Stops drawing the label map.
    pub fn close_label_map(&mut self) {
        self.scene.set_label_map(None);
        self.label_map_name = None;
    }

    /// The label map drawn, by file name.
    pub fn label_map_name(&self) -> Option<&str> {
        self.label_map_name.as_deref()
    }

    /// Whether a label map is being read.
    pub fn label_map_pending(&self) -> bool {
        self.label_job.is_some()
    }
}
