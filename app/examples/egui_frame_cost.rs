//! What one egui frame costs on this machine's wgpu adapter, with none of voltf's UI: two side
//! panels of 30 labels and a central panel, repainted continuously, the window as large as
//! the workbench's (1400 × 860 points). Prints the median and 90th percentile of the time
//! between frames over 120 frames after 30 warm-up frames, then exits. The floor under every
//! workbench UI frame (docs/PERFORMANCE.md, "Input-to-paint latency").
//!
//! ```sh
//! cargo run --release -p voltf --example egui_frame_cost [-- WIDTHxHEIGHT]
//! ```

#![expect(clippy::print_stdout, reason = "the benchmark's report")]

use std::time::Instant;

/// Frames not counted (start-up, shader compiles).
const WARM_UP: usize = 30;
/// Frames counted.
const COUNTED: usize = 120;

/// The continuously repainting app and the frame intervals seen so far, ms.
struct FrameCost {
    last: Option<Instant>,
    intervals_ms: Vec<f64>,
    frames: usize,
}

impl eframe::App for FrameCost {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        if let Some(last) = self.last
            && self.frames > WARM_UP
        {
            self.intervals_ms.push((now - last).as_secs_f64() * 1e3);
        }
        self.last = Some(now);
        self.frames += 1;
        if self.intervals_ms.len() == COUNTED {
            let mut t = self.intervals_ms.clone();
            t.sort_by(f64::total_cmp);
            let size = ui.ctx().content_rect().size();
            println!(
                "egui frame interval at {:.0}x{:.0} points: median {:.1} ms, p90 {:.1} ms over {COUNTED} frames",
                size.x,
                size.y,
                t[COUNTED / 2],
                t[COUNTED * 9 / 10]
            );
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        let labels = |ui: &mut egui::Ui| {
            for i in 0..30 {
                ui.label(format!("label {i} with some text"));
            }
        };
        egui::Panel::left("left").show(ui, labels);
        egui::Panel::right("right").show(ui, labels);
        egui::CentralPanel::default().show(ui, |ui| ui.label(format!("frame {}", self.frames)));
        ui.ctx().request_repaint();
    }
}

fn main() -> eframe::Result {
    let size = std::env::args()
        .nth(1)
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some([w.parse().ok()?, h.parse().ok()?])
        })
        .unwrap_or([1400.0, 860.0]);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size(size),
        // As the workbench (app/src/gui/mod.rs).
        dithering: false,
        ..Default::default()
    };
    eframe::run_native(
        "egui frame cost",
        options,
        Box::new(|_| {
            Ok(Box::new(FrameCost {
                last: None,
                intervals_ms: Vec::new(),
                frames: 0,
            }))
        }),
    )
}
