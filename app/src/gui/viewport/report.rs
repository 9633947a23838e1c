//! What the bridge learned about a viewport's frames, shared between the bridge (which writes
//! it from egui-wgpu's callbacks) and the viewport widget (which shows it).
//!
//! Timing: `encode_ms` is CPU time for uploads plus recording the ray-cast pass; the bridge
//! submits that pass itself and `gpu_ms` is the time from that submission until wgpu runs the
//! queue's `on_submitted_work_done` callback — an upper bound on GPU time, since the callback
//! runs at the next device poll (the bridge polls at the start of every `prepare`).

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use voltf_render::Technique;

/// What the bridge learned about a viewport's last frame, shared with the widget.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// Why the last frame could not be drawn (shown as text in the viewport).
    pub error: Option<String>,
    /// Frames encoded so far.
    pub frames: u64,
    /// CPU time of the last encode (uploads + recording), ms.
    pub encode_ms: Option<f64>,
    /// Submission to `on_submitted_work_done` of the last timed frame, ms (an upper bound).
    pub gpu_ms: Option<f64>,
    /// The technique the last frame was drawn with (a fallback may differ from the request).
    pub technique: Option<Technique>,
    /// The document generation of the pre-integrated table in the last frame, if it used one.
    pub table_generation: Option<u64>,
    /// The document generation of the LUT in the last frame.
    pub lut_generation: Option<u64>,
    /// When the last frame was submitted.
    pub submitted_at: Option<Instant>,
    /// The number (see `frames`) of the last frame the GPU reported done, and when that was
    /// noticed.
    pub gpu_done: Option<(u64, Instant)>,
    /// The last few (frame number, done) pairs, oldest first.
    pub gpu_done_log: std::collections::VecDeque<(u64, Instant)>,
    /// The volume texture's downsampling factor (> 1: the volume did not fit the device).
    pub downsample: u32,
    /// A bricked volume's residency at the last frame.
    pub bricks: Option<voltf_render::volume::brick_pool::BrickStatus>,
    /// Why the last brick that failed to load failed, while any stays failed.
    pub brick_failure: Option<String>,
    /// `Some(d′/d)` when the last frame rescaled a table computed for another step.
    pub table_rescale: Option<f64>,
    /// With empty-space skipping, the fraction of bricks left empty.
    pub empty_bricks: Option<f64>,
    /// CPU time of the last pre-classification upload, ms.
    pub preclassify_ms: Option<f64>,
    /// The size of the last frame drawn (or being drawn), pixels.
    pub size: [u32; 2],
    /// The size of the last finished frame, the one shown, pixels.
    pub shown_size: [u32; 2],
    /// The last probe: where it was asked (fractions of the frame) and what it found.
    pub probe: Option<([f64; 2], Option<voltf_render::passes::query::ProbeHit>)>,
    /// The last visibility histogram.
    pub visibility: Option<voltf_render::passes::query::VisibilityHistogram>,
    /// Whether a query is in flight (the widget keeps repainting to pick it up).
    pub queries_pending: bool,
    /// `Some(fraction of rows drawn)` while a frame drawn in bands is unfinished.
    pub refining: Option<f64>,
    /// A path-traced view: the paths per pixel shown and wanted.
    pub path_samples: Option<[u32; 2]>,
    /// `Some(fraction of passes recorded)` while the light or occlusion volume is rebuilt.
    pub lighting: Option<f64>,
    /// The frame being drawn in shares: when its first share was submitted, and the shares so
    /// far.
    pub shares_since: Option<(Instant, u32)>,
    /// The last frame drawn in shares: from its first share's submission until its last was
    /// done, ms, and how many shares (UI frames that drew some of it).
    pub shared_frame: Option<(f64, u32)>,
    /// Calls of the bridge's `prepare` so far (one per UI frame that showed the viewport).
    pub prepares: u64,
    /// What the last `prepare` recorded: rows of the frame and light passes (zeros when it
    /// had nothing to do).
    pub work: Work,
}

/// The GPU work one `prepare` recorded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Rows of the frame drawn (a whole frame's, or a band's).
    pub rows: u32,
    /// The width of those rows, pixels.
    pub width: u32,
    /// Light or occlusion passes.
    pub light_passes: u32,
    /// The UI frame drew nothing of the frame on purpose (an idle share, to measure the UI).
    pub idle: bool,
}

impl FrameReport {
    /// Whether a frame or a light volume is still being drawn in shares, one per UI frame.
    pub fn in_progress(&self) -> bool {
        self.refining.is_some() || self.lighting.is_some()
    }
}

/// How many completed frames [`FrameReport::gpu_done_log`] keeps.
pub const DONE_LOG_LEN: usize = 16;

/// A shared, lockable [`FrameReport`].
pub type SharedReport = Arc<Mutex<FrameReport>>;

/// Reads a shared report (a poisoned lock still holds a usable report).
pub fn read_report(report: &SharedReport) -> FrameReport {
    report
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .clone()
}

/// Changes a shared report under its lock.
pub fn with_report(report: &SharedReport, f: impl FnOnce(&mut FrameReport)) {
    f(&mut report.lock().unwrap_or_else(PoisonError::into_inner));
}
