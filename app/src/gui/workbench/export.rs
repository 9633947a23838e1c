//! Exports of the current view and tables ([`Exporter`]), written in background jobs: the view
//! is rendered on the window's own device from the viewport's uploaded volume
//! ([`GpuContext`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context as _;
use voltf_core::preint::{PreintTable, picture};
use voltf_render::{GpuContext, JobGpu, RenderParams, SceneTables, SceneVolume};

use crate::gui::job::{Job, JobState};

/// The exports: the path they write to and the background job writing one.
pub struct Exporter {
    /// The export path field (screenshot, table).
    pub path: String,
    job: Option<Job<String>>,
}

impl Default for Exporter {
    fn default() -> Self {
        Self {
            path: "voltf-view.png".to_owned(),
            job: None,
        }
    }
}

/// What an export of the view renders.
pub struct ViewExport {
    /// The device to render on.
    pub gpu: JobGpu,
    /// The volume drawn.
    pub scene: SceneVolume,
    /// The view's tables.
    pub tables: SceneTables,
    /// The view's frame.
    pub params: RenderParams,
}

impl Exporter {
    /// Whether an export is running.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    /// Renders `view` with read-back and writes it to the path as a PNG, in the background.
    pub fn export_view(&mut self, ctx: &egui::Context, view: ViewExport) -> anyhow::Result<()> {
        let path = PathBuf::from(self.path.trim());
        self.spawn(ctx, move || {
            export_screenshot(
                &path,
                &*view.gpu.context()?,
                &view.scene,
                &view.tables,
                &view.params,
            )?;
            Ok(format!("view written to {}", path.display()))
        })
    }

    /// Writes `table` to the path ([`export_table`]'s layouts), in the background.
    pub fn export_table(
        &mut self,
        ctx: &egui::Context,
        table: Arc<PreintTable>,
    ) -> anyhow::Result<()> {
        let path = PathBuf::from(self.path.trim());
        self.spawn(ctx, move || {
            export_table(&path, &table)?;
            Ok(format!("table written to {}", path.display()))
        })
    }

    /// The finished export's message, or why it failed; `None` while it runs or when none ran.
    pub fn poll(&mut self) -> Option<anyhow::Result<String>> {
        let job = self.job.as_ref()?;
        match job.poll() {
            JobState::Running => None,
            JobState::Done(result) => {
                self.job = None;
                Some(result)
            }
        }
    }

    fn spawn(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce() -> anyhow::Result<String> + Send + 'static,
    ) -> anyhow::Result<()> {
        self.job = Some(Job::spawn("voltf-export", ctx, move |_| work())?);
        Ok(())
    }
}

/// Writes the pre-integrated table to `path`: a PNG (straight alpha, entry (i, j) at pixel
/// (i, N − 1 − j)) when it ends in `.png`, else raw little-endian f32 premultiplied RGBA — the
/// layouts of `voltf preintegrate`.
pub fn export_table(path: &Path, table: &PreintTable) -> anyhow::Result<()> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        let side = u32::try_from(table.size).context("table too large for a PNG")?;
        crate::png::write_rgba8(path, [side, side], &picture::straight_rgba8_rows(table))
    } else {
        Ok(voltf_core::atomic_write::write_bytes(
            path,
            &table.to_f32_le_bytes(),
        )?)
    }
}

/// Renders the view with read-back (off the UI thread: call from a job) on `gpu` and writes it
/// as a PNG.
pub fn export_screenshot(
    path: &Path,
    gpu: &GpuContext,
    scene: &SceneVolume,
    tables: &SceneTables,
    params: &RenderParams,
) -> anyhow::Result<()> {
    let image = gpu.render_image(scene, tables, params)?;
    crate::png::write_rgba8(path, image.size, &image.rgba8)
}
