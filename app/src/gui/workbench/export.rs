//! Exports of the current view and tables, written in background jobs: the view is rendered
//! on the window's own device from the viewport's uploaded volume ([`GpuContext`]).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use voltf_core::preint::{PreintTable, picture};
use voltf_render::{GpuContext, JobGpu, RenderParams, SceneTables, SceneVolume};

use super::Workbench;
use crate::gui::job::{Job, JobState};
use crate::gui::viewport::gpu_bridge::WindowGpu;

impl Workbench {
    /// The device a job renders on: the window's, else a headless one with the budget.
    pub fn job_gpu(&self) -> JobGpu {
        JobGpu {
            window: self.gpu.as_ref().map(WindowGpu::current),
            options: self.budget.options(),
        }
    }

    /// Writes the current view to the export path as a PNG, in the background.
    pub fn export_view(&mut self, ctx: &egui::Context) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        let report = self.viewport.report();
        let technique = report
            .technique
            .unwrap_or_else(|| self.viewport.technique(self.doc.preset()));
        let size = if report.size[0] > 0 {
            report.size
        } else {
            [512, 512]
        };
        let Some(params) = self.scene.render_params(self.viewport.camera, size) else {
            return;
        };
        let params = RenderParams {
            technique,
            ..params
        };
        let tables = self.scene.tables().clone();
        let scene = loaded.scene.clone();
        let gpu = self.job_gpu();
        let path = PathBuf::from(self.export_path.trim());
        self.spawn_export(ctx, move || {
            export_screenshot(&path, &*gpu.context()?, &scene, &tables, &params)?;
            Ok(format!("view written to {}", path.display()))
        });
    }

    /// Runs `work` as the export job (its message or error shows when it is done).
    pub(super) fn spawn_export(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce() -> anyhow::Result<String> + Send + 'static,
    ) {
        match Job::spawn("voltf-export", ctx, move |_| work()) {
            Ok(job) => self.export_job = Some(job),
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    /// Whether an export is running.
    pub fn is_exporting(&self) -> bool {
        self.export_job.is_some()
    }

    pub(super) fn poll_export(&mut self) {
        let Some(job) = &self.export_job else { return };
        if let JobState::Done(result) = job.poll() {
            self.export_job = None;
            match result {
                Ok(message) => self.toast(message),
                Err(e) => self.error = Some(format!("export: {e:#}")),
            }
        }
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
