//! The window's end-to-end checks under Xvfb ([`SMOKE_EXIT_VAR`]): close once the first
//! volume, its histograms and a viewport frame are on screen (`1`), or once everything is at
//! full resolution (`converged`: the full-resolution histograms of a large image streamed and
//! every wanted brick resident), printing when each happened (seconds from the window's
//! creation); exit code 1 when loading or
//! rendering failed.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use super::workbench::Workbench;

/// The variable that asks for a smoke exit: `1` or `converged`.
pub const SMOKE_EXIT_VAR: &str = "VOLTF_SMOKE_EXIT";

/// What the smoke exit waits for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Goal {
    FirstFrame,
    Converged,
}

/// A smoke exit in progress.
pub struct Smoke {
    goal: Goal,
    started: Instant,
    first_frame_s: Option<f64>,
    histograms_s: Option<f64>,
    bricks_s: Option<f64>,
    closing: bool,
}

impl Smoke {
    /// The smoke exit [`SMOKE_EXIT_VAR`] asks for, timed from now; `None` without one.
    pub fn from_env() -> Option<Self> {
        let goal = match std::env::var(SMOKE_EXIT_VAR).ok()?.as_str() {
            "1" => Goal::FirstFrame,
            "converged" => Goal::Converged,
            _ => return None,
        };
        Some(Self {
            goal,
            started: Instant::now(),
            first_frame_s: None,
            histograms_s: None,
            bricks_s: None,
            closing: false,
        })
    }

    /// Checks the workbench after a frame: closes the window (through `ctx`) when the goal is
    /// reached or something failed (the failure into `failure`), else asks for another frame.
    pub fn step(
        &mut self,
        workbench: &mut Workbench,
        ctx: &egui::Context,
        failure: &Arc<Mutex<Option<String>>>,
    ) {
        if self.closing {
            return;
        }
        if workbench.is_busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
            return;
        }
        let report = workbench.viewport.report();
        if let Some(error) = workbench.error().map(str::to_owned).or(report.error) {
            *failure.lock().unwrap_or_else(PoisonError::into_inner) = Some(error);
            workbench.confirm_quit();
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let now_s = self.started.elapsed().as_secs_f64();
        let Some(loaded) = workbench.loaded() else {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
            return;
        };
        if report.frames > 0 && report.gpu_ms.is_some() && self.first_frame_s.is_none() {
            self.first_frame_s = Some(now_s);
        }
        let full_histograms = !loaded.stand_in;
        if full_histograms && self.histograms_s.is_none() {
            self.histograms_s = Some(now_s);
        }
        let bricks_converged =
            self.first_frame_s.is_some() && report.bricks.is_none_or(|b| b.converged());
        if bricks_converged && self.bricks_s.is_none() {
            self.bricks_s = Some(now_s);
        }
        let done = match self.goal {
            Goal::FirstFrame => self.first_frame_s.is_some(),
            Goal::Converged => full_histograms && bricks_converged,
        };
        if !done {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
            return;
        }
        if self.goal == Goal::Converged {
            let bricks = report.bricks.map_or("one texture".to_owned(), |b| {
                format!(
                    "{} bricks resident ({} at full resolution) of {} slots",
                    b.resident, b.wanted_full_resolution, b.slots
                )
            });
            #[expect(clippy::print_stderr, reason = "the smoke exit's report")]
            {
                eprintln!(
                    "smoke: first frame {:.1} s, bricks first converged {:.1} s, full-resolution \
                     histograms {:.1} s, converged {now_s:.1} s: {bricks}",
                    self.first_frame_s.unwrap_or(now_s),
                    self.bricks_s.unwrap_or(now_s),
                    self.histograms_s.unwrap_or(now_s),
                );
            }
        }
        self.closing = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}
