//! How much of a slow volume frame one UI frame draws: the share ([`FrameBudget`]) that adds
//! about [`WORK_MS`] to a UI frame, so menus, sliders and text fields answer within a couple of
//! UI frames however long the whole volume frame takes (on lavapipe a shaded 2D-TF frame can
//! take seconds, a light-volume rebuild half a second).
//!
//! The pacer measures what the user waits for: the time between two UI frames, with no GPU
//! timer (which egui-wgpu's device need not offer). While a frame is drawn in shares, every
//! [`IDLE_EVERY`]th UI frame draws nothing of it ([`FrameBudget::IDLE`]): those give the UI's
//! own cost; the others give the cost of what they drew on top — per pixel of the frame, or per
//! light pass — smoothed, and the next share is what fits [`WORK_MS`] at that cost. A share
//! never falls below [`MIN_ROWS`] rows or one light pass.

use std::collections::VecDeque;
use std::time::Instant;

use voltf_render::FrameBudget;

use super::report::FrameReport;

/// The GPU work a share adds to a UI frame, ms.
pub const WORK_MS: f64 = 25.0;

/// While a frame is drawn in shares, one UI frame in this many draws nothing of it.
pub const IDLE_EVERY: u64 = 8;

/// The fewest rows in a share.
pub const MIN_ROWS: u32 = 2;

/// How many of the UI's own frame times the pacer keeps (the fastest is the UI's cost).
const UI_SAMPLES: usize = 5;

/// The pacer's state: unit costs, the UI's own cost, and when the last UI frame began.
#[derive(Debug, Default)]
pub struct Pacer {
    /// The work's cost per pixel of the frame and per light pass, ms, smoothed.
    ms_per_pixel: Option<f64>,
    ms_per_pass: Option<f64>,
    /// The last UI frame's start, and how many `prepare` calls the report counted then.
    last: Option<(Instant, u64)>,
    /// Recent times of UI frames that drew nothing (idle shares), ms.
    ui_samples: VecDeque<f64>,
    /// UI frames paced so far.
    frames: u64,
}

impl Pacer {
    /// The share for this UI frame of a frame of `size` pixels, after the last UI frame did
    /// what `report` says; `ms_per_pixel` is the cost of frames drawn whole, if measured.
    /// `in_progress`: a frame or light volume is being drawn in shares (an idle share now and
    /// then measures the UI's own cost).
    pub fn budget(
        &mut self,
        report: &FrameReport,
        now: Instant,
        size: [u32; 2],
        ms_per_pixel: Option<f64>,
        in_progress: bool,
    ) -> FrameBudget {
        if let Some((then, prepares)) = self.last
            && report.prepares == prepares + 1
        {
            self.learn(report, now.duration_since(then).as_secs_f64() * 1e3);
        }
        self.last = Some((now, report.prepares));
        self.frames += 1;
        if in_progress && self.frames.is_multiple_of(IDLE_EVERY) {
            return FrameBudget::IDLE;
        }
        let [width, height] = size.map(|d| d.max(1));
        let rows = (self.share_pixels(ms_per_pixel, size) / f64::from(width)).round() as u32;
        let passes = self.ms_per_pass.map_or(2.0, |m| WORK_MS / m);
        FrameBudget {
            rows: rows.clamp(MIN_ROWS, height.max(MIN_ROWS)),
            light_passes: (passes.round() as u32).max(1),
            keep_started: false,
        }
    }

    /// Learns from a UI frame of `frame_ms` that did what `report` says.
    fn learn(&mut self, report: &FrameReport, frame_ms: f64) {
        let work = report.work;
        let pixels = f64::from(work.rows) * f64::from(work.width);
        if work.idle {
            if self.ui_samples.len() == UI_SAMPLES {
                self.ui_samples.pop_front();
            }
            self.ui_samples.push_back(frame_ms);
            return;
        }
        let work_ms = (frame_ms - self.ui_ms()).max(0.5);
        let smooth = |old: Option<f64>, new: f64| Some(old.map_or(new, |o| 0.6 * o + 0.4 * new));
        match (pixels > 0.0, work.light_passes > 0) {
            (true, false) => self.ms_per_pixel = smooth(self.ms_per_pixel, work_ms / pixels),
            (false, true) => {
                self.ms_per_pass = smooth(self.ms_per_pass, work_ms / f64::from(work.light_passes));
            }
            _ => {}
        }
    }

    /// The UI's own frame time: the fastest of the recent idle shares' (0 before any). The
    /// low end, not the median: an idle frame slowed by other work on the machine would make
    /// the shares' work look free and the next shares grow into long UI frames, while an
    /// underestimate only makes the shares smaller.
    fn ui_ms(&self) -> f64 {
        let fastest = self
            .ui_samples
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if fastest.is_finite() { fastest } else { 0.0 }
    }

    /// The pixels a share draws: what fits [`WORK_MS`] at the measured cost (the pacer's, or
    /// else `ms_per_pixel`), or a 32nd of a frame of `size` before anything is measured (the
    /// first share of a slow view then costs one slow UI frame, and the next is measured).
    pub fn share_pixels(&self, ms_per_pixel: Option<f64>, size: [u32; 2]) -> f64 {
        self.ms_per_pixel
            .or(ms_per_pixel)
            .filter(|m| *m > 0.0)
            .map_or(f64::from(size[0]) * f64::from(size[1]) / 32.0, |m| {
                WORK_MS / m
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::viewport::report::Work;
    use std::time::Duration;

    fn report(prepares: u64, rows: u32, light_passes: u32, idle: bool) -> FrameReport {
        FrameReport {
            prepares,
            work: Work {
                rows,
                width: 100,
                light_passes,
                idle,
            },
            ..FrameReport::default()
        }
    }

    #[test]
    fn a_share_is_what_fits_the_work_time_on_top_of_the_uis_own_cost() {
        let mut pacer = Pacer::default();
        let t0 = Instant::now();
        let ms = |n| t0 + Duration::from_millis(n);
        let size = [100, 1000];
        // Frames drawn whole cost 0.01 ms per pixel: 25 ms in 25 rows of 100 pixels.
        let first = pacer.budget(&report(0, 0, 0, false), t0, size, Some(0.01), true);
        assert_eq!(first.rows, 25);
        // Shares of 25 rows take 25 ms (no UI cost measured yet): 0.01 ms per pixel still.
        let mut at = 0;
        for n in 1..=6 {
            at += 25;
            let b = pacer.budget(&report(n, 25, 0, false), ms(at), size, None, true);
            assert_eq!(b.rows, 25);
        }
        at += 25;
        let idle = pacer.budget(&report(7, 25, 0, false), ms(at), size, None, true);
        assert_eq!(idle, FrameBudget::IDLE, "every 8th share is idle");
        // The idle frame took 60 ms: the UI's own cost.
        at += 60;
        let after_idle = pacer.budget(&report(8, 0, 0, true), ms(at), size, None, true);
        assert_eq!(after_idle.rows, 25);
        // The next 25 rows take 60 + 50 ms: 0.02 ms per pixel, smoothed to 0.014: 17.9 rows.
        at += 110;
        let slower = pacer.budget(&report(9, 25, 0, false), ms(at), size, None, true);
        assert_eq!(slower.rows, 18);
        // A UI frame without a prepare in between (the viewport hidden) teaches nothing.
        let same = pacer.budget(&report(9, 0, 0, false), ms(at + 900), size, None, true);
        assert_eq!(same.rows, slower.rows);
    }

    #[test]
    #[expect(clippy::float_cmp, reason = "the samples themselves are returned")]
    fn the_uis_own_cost_is_its_fastest_recent_idle_frame() {
        let mut pacer = Pacer::default();
        assert_eq!(pacer.ui_ms(), 0.0);
        // Idle frames slowed by other work on the machine do not raise the UI's cost (which
        // would make the shares' work look free).
        pacer.ui_samples.extend([300.0, 60.0, 310.0, 290.0]);
        assert_eq!(pacer.ui_ms(), 60.0);
    }

    #[test]
    fn light_passes_are_paced_and_never_below_one() {
        let mut pacer = Pacer::default();
        let t0 = Instant::now();
        let ms = |n| t0 + Duration::from_millis(n);
        let size = [100, 1000];
        let first = pacer.budget(&report(0, 0, 0, false), t0, size, None, false);
        assert_eq!(first.light_passes, 2);
        assert_eq!(
            first.rows, 31,
            "a 32nd of the frame before anything is measured"
        );
        // Two passes in 10 ms (no UI cost measured yet): 5 ms each, so five fit.
        let grown = pacer.budget(&report(1, 0, 2, false), ms(10), size, None, false);
        assert_eq!(grown.light_passes, 5);
        // Five passes that took 2 s: one.
        let slow = pacer.budget(&report(2, 0, 5, false), ms(2010), size, None, false);
        assert_eq!(slow.light_passes, 1);
        // Not in progress: no idle shares.
        for n in 3..20 {
            let b = pacer.budget(
                &report(n, 0, 0, false),
                ms(2010 + n * 50),
                size,
                None,
                false,
            );
            assert_ne!(b, FrameBudget::IDLE);
        }
    }
}
