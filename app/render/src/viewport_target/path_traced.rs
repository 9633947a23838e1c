//! A path-traced view in a viewport: each [`ViewportTarget::prepare`] adds one path per pixel
//! to a band of rows (the budget's rows); after each full pass the estimate so far is shown,
//! until the frame has its paths per pixel. Then nothing more is drawn until the view, the
//! tables or the settings change, which starts the estimate again.

use std::time::Instant;

use crate::error::RenderError;
use crate::gpu_context::GpuContext;
use crate::passes::blit::Blit;
use crate::renderer::uploaded::Uploaded;
use crate::scene::params::{PathTrace, RenderParams};
use crate::viewport_target::{FrameBudget, PreparedFrame, ViewportTarget};

/// Where the path-traced view stands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PathProgress {
    /// The frame it estimates.
    key: (RenderParams, Uploaded),
    /// The first row of the next band.
    next_row: u32,
    /// Full passes (paths per pixel) shown.
    passes: u32,
}

impl ViewportTarget {
    /// The next band of `key`'s path-traced frame, or `None` once it has all its paths.
    pub(super) fn prepare_path_traced(
        &mut self,
        gpu: &GpuContext,
        blit: &Blit,
        key: (RenderParams, Uploaded),
        trace: &PathTrace,
        budget: Option<FrameBudget>,
        mut frame: PreparedFrame,
        start: Instant,
    ) -> Result<Option<PreparedFrame>, RenderError> {
        let params = key.0;
        let restart = self.path.is_none_or(|p| p.key != key);
        if restart {
            self.path = Some(PathProgress {
                key,
                next_row: 0,
                passes: 0,
            });
        }
        let Some(mut progress) = self.path else {
            return Ok(None);
        };
        if progress.passes >= trace.samples {
            return Ok(None);
        }
        let height = params.size[1];
        let rows = budget.map_or(height, |b| b.rows.max(1));
        let first = progress.next_row;
        let end = first.saturating_add(rows).min(height);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("viewport path trace"),
            });
        let finished =
            self.renderer
                .encode_path_band(&mut encoder, &params, trace, [first, end], restart)?;
        frame.encode_ms = start.elapsed().as_secs_f64() * 1e3;
        gpu.queue.submit([encoder.finish()]);
        gpu.health.take_error()?;
        if let Some(passes) = finished {
            progress.passes = passes;
            progress.next_row = 0;
            if let Some(view) = self.renderer.frame_view() {
                self.binding.bind_frame(&gpu.device, blit, view);
            }
            self.last_frame = Some(key);
        } else {
            progress.next_row = end;
        }
        self.path = Some(progress);
        frame.drawn_rows = end - first;
        frame.path_samples = Some([progress.passes, trace.samples]);
        frame.refining = (progress.passes < trace.samples).then(|| {
            (f64::from(progress.passes) + f64::from(progress.next_row) / f64::from(height))
                / f64::from(trace.samples)
        });
        Ok(Some(frame))
    }
}
