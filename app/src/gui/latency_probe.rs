//! The edit-to-frame latency probe (`VOLTF_LATENCY_PROBE=N`): once the volume and its table are
//! on screen, the app makes N small TF edits one after another, each through the document as a
//! user's edit would go, and times each from the edit to the GPU finishing the first frame that
//! shows the new pre-integrated table (table computed by the engine, noticed by the UI, uploaded
//! and encoded by the bridge, submitted, reported done). Then it prints the figures on stderr
//! and closes the window. The debug overlay shows the same latency for real edits.

use std::time::Instant;

use super::workbench::Workbench;
use voltf_render::TableState;

/// The environment variable that turns the probe on (the number of edits).
pub const LATENCY_PROBE_VAR: &str = "VOLTF_LATENCY_PROBE";

/// The probe's state.
pub struct LatencyProbe {
    edits: usize,
    /// The generation waited for, when it was made, and the first frame that showed it.
    waiting: Option<(u64, Instant, Option<u64>)>,
    /// Latencies so far, ms.
    pub results_ms: Vec<f64>,
    /// UI frames drawn while waiting, per edit.
    pub ui_frames: Vec<u32>,
    /// The GPU time (upper bound) and size of the frame that showed each edit.
    pub frames: Vec<(f64, [u32; 2])>,
    frames_waited: u32,
}

impl LatencyProbe {
    /// The probe asked for by the environment, if any.
    pub fn from_env() -> Option<Self> {
        let edits = std::env::var(LATENCY_PROBE_VAR).ok()?.trim().parse().ok()?;
        Some(Self {
            edits,
            waiting: None,
            results_ms: Vec::new(),
            ui_frames: Vec::new(),
            frames: Vec::new(),
            frames_waited: 0,
        })
    }

    /// Advances the probe after a frame; returns true when it is done.
    pub fn step(&mut self, workbench: &mut Workbench, ctx: &egui::Context) -> bool {
        ctx.request_repaint_after(std::time::Duration::from_millis(16));
        workbench.viewport.show_debug = true;
        if workbench.is_busy() || workbench.loaded().is_none() {
            return false;
        }
        let report = workbench.viewport.report();
        self.frames_waited += 1;
        if let Some((generation, edited_at, shown_in)) = &mut self.waiting {
            if shown_in.is_none() && report.table_generation == Some(*generation) {
                *shown_in = Some(report.frames);
            }
            let Some(shown_in) = *shown_in else {
                return false;
            };
            // The completion of the first frame that showed the edit (or, if it fell out of the
            // log, of the first later one: frames finish in order, so an upper bound).
            let done = report
                .gpu_done_log
                .iter()
                .find(|(frame, _)| *frame >= shown_in)
                .copied();
            let Some((_, done_at)) = done else {
                return false;
            };
            let edited_at = *edited_at;
            self.ui_frames.push(self.frames_waited);
            self.frames
                .push((report.gpu_ms.unwrap_or(f64::NAN), report.size));
            self.results_ms
                .push(done_at.duration_since(edited_at).as_secs_f64() * 1e3);
            self.waiting = None;
        } else if !matches!(workbench.scene.table_state, TableState::Ready { .. })
            || report.gpu_done.is_none()
        {
            return false;
        }
        if self.results_ms.len() >= self.edits {
            return true;
        }
        // Alternate the top opacity by ±0.01 so that every edit needs a new table (and the
        // engine's cache cannot answer it: the k-th edit's value is new each time).
        let k = self.results_ms.len() as f64;
        workbench.doc.edit("latency probe", |p| {
            if let Some(last) = p.tf1d.opacity.last_mut() {
                last.a = (0.3 + 0.01 * (k % 40.0)).clamp(0.0, 1.0);
            }
        });
        self.waiting = Some((workbench.doc.generation(), Instant::now(), None));
        self.frames_waited = 0;
        false
    }

    /// "edit-to-frame latency: median X ms, min Y, max Z over N edits".
    pub fn summary(&self) -> String {
        let mut v = self.results_ms.clone();
        v.sort_by(f64::total_cmp);
        let Some((&min, &max)) = v.first().zip(v.last()) else {
            return "edit-to-frame latency: no edits measured".to_owned();
        };
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let ui_frames = median(self.ui_frames.iter().map(|&n| f64::from(n)).collect());
        let gpu_ms = median(self.frames.iter().map(|f| f.0).collect());
        let size = self.frames.last().map_or([0, 0], |f| f.1);
        format!(
            "edit-to-frame latency: median {:.1} ms, min {min:.1} ms, max {max:.1} ms over {} \
             edits; median {ui_frames:.0} UI frames per edit; the frame showing the edit: \
             median {gpu_ms:.1} ms submission to done, last {}x{} px",
            v[v.len() / 2],
            v.len(),
            size[0],
            size[1]
        )
    }
}
