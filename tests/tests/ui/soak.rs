//! A long session in the real app (wgpu harness): seeded random TF edits, undo and redo,
//! technique and lighting switches, clip-plane moves, camera orbits and volume reloads, each
//! followed by a drawn frame. After a warm-up the device's live GPU buffers and its GPU memory
//! (buffers and textures, wgpu's counters) stay flat, the session folder holds only the
//! session file (no stale temporary file), the autosaved session always parses, and the
//! process's resident memory does not climb: its least-squares slope over the actions after the
//! warm-up stays below [`RESIDENT_SLOPE_KIB`] per action.
//!
//! CI runs [`CI_ACTIONS`] actions; `VOLTF_SOAK_ACTIONS=3000 cargo test --release -p
//! voltf-tests --test ui soak -- --nocapture` is the long soak (README, Reliability). Both
//! print their figures.

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the figures are printed"
)]

use std::path::Path;
use std::time::Instant;

use egui_kittest::Harness;
use voltf::gui::WorkbenchApp;
use voltf::gui::session;
use voltf_core::preset::Technique;
use voltf_core::tf::OpacityNode;
use voltf_render::ClipPlane;
use voltf_tests::gpu::test_gpu;

use crate::app_support::step_until;

/// Actions of the soak CI runs.
const CI_ACTIONS: usize = 120;

/// The most resident memory may grow per action after the warm-up, KiB (the slope of a
/// least-squares line through a sample every 10 actions). A frame that leaked what lavapipe's
/// per-draw shader variants did (1.5–2 MiB) is three times over it; what stays is the
/// allocator's noise and the reloads between two volumes of different sizes.
const RESIDENT_SLOPE_KIB: f64 = 512.0;

/// The least-squares slope of y over x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let cov: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let var: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    cov / var
}

/// The volumes reloads alternate between.
const VOLUMES: [&str; 2] = ["sample:phantom?size=40", "sample:marschner-lobb?size=36"];

/// xorshift64*: the same session on every run.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) % n.max(1)
    }

    fn unit(&mut self) -> f64 {
        self.below(1 << 20) as f64 / f64::from(1 << 20)
    }
}

/// The process's resident memory, KiB (`VmRSS`).
fn resident_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

/// What is measured after each group of actions.
#[derive(Clone, Copy, Debug)]
struct Sample {
    resident_kib: u64,
    /// Live GPU buffers.
    buffers: isize,
    /// Bytes of GPU memory in buffers and in textures.
    buffer_bytes: isize,
    texture_bytes: isize,
}

fn sample(harness: &Harness<'_, WorkbenchApp>) -> Sample {
    let gpu = harness.state().workbench.gpu().unwrap().current();
    let counters = gpu.device.get_internal_counters();
    Sample {
        resident_kib: resident_kib(),
        buffers: counters.hal.buffers.read(),
        buffer_bytes: counters.hal.buffer_memory.read(),
        texture_bytes: counters.hal.texture_memory.read(),
    }
}

/// One random action.
fn act(harness: &mut Harness<'_, WorkbenchApp>, rng: &mut Rng, reloads: &mut usize) {
    let ctx = harness.ctx.clone();
    let wb = &mut harness.state_mut().workbench;
    let range = wb.loaded().map_or([0.0, 1.0], |l| l.histogram_1d.range);
    let value = |u: f64| range[0] + u * (range[1] - range[0]);
    match rng.below(100) {
        // TF edits: move, add or drop an opacity node.
        0..=39 => {
            let (u, a, which) = (rng.unit(), rng.unit(), rng.below(8) as usize);
            let x = value(u);
            wb.doc.edit("soak: opacity", |p| {
                let nodes = &mut p.tf1d.opacity;
                match which {
                    0 if nodes.len() > 2 => {
                        nodes.remove(nodes.len() / 2);
                    }
                    1 => nodes.push(OpacityNode::linear(x, a)),
                    _ => {
                        let count = nodes.len().max(1);
                        if let Some(n) = nodes.get_mut(which % count) {
                            n.a = a;
                        }
                    }
                }
                nodes.sort_by(|p, q| p.x.total_cmp(&q.x));
            });
        }
        40..=49 => {
            if rng.below(2) == 0 {
                wb.doc.undo();
            } else {
                wb.doc.redo();
            }
        }
        50..=61 => {
            let technique = Technique::ALL[rng.below(Technique::ALL.len() as u64) as usize];
            wb.doc
                .edit("soak: technique", |p| p.render.technique = technique);
        }
        62..=73 => {
            let (which, u) = (rng.below(4), rng.unit());
            wb.doc.edit("soak: lighting", |p| {
                let s = &mut p.render.shading;
                match which {
                    0 => s.shadows.enabled = !s.shadows.enabled,
                    1 => s.ambient_occlusion.enabled = !s.ambient_occlusion.enabled,
                    2 => s.enabled = !s.enabled,
                    _ => s.shadows.strength = u,
                }
            });
        }
        74..=85 => {
            let planes = &mut wb.viewport.clip.planes;
            match rng.below(3) {
                0 if planes.len() < 2 => planes.push(ClipPlane {
                    point: [0.5; 3],
                    normal: [rng.unit() - 0.5, rng.unit() - 0.5, 1.0],
                    enabled: true,
                }),
                1 => {
                    planes.pop();
                }
                _ => {
                    if let Some(p) = planes.first_mut() {
                        p.point = [rng.unit(), rng.unit(), rng.unit()];
                    }
                }
            }
        }
        86..=97 => {
            wb.viewport.camera.azimuth_deg += 30.0 * (rng.unit() - 0.5);
            wb.viewport.camera.elevation_deg = 60.0 * (rng.unit() - 0.5);
        }
        _ => {
            *reloads += 1;
            wb.open(&ctx, VOLUMES[*reloads % VOLUMES.len()]);
            step_until(harness, "the reload", |app| {
                !app.workbench.is_busy() && app.workbench.loaded().is_some()
            });
        }
    }
}

/// The session folder holds the session file and nothing else; the file parses.
fn check_session(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| n == "session.json"),
        "stale files: {names:?}"
    );
    if !names.is_empty() {
        session::load(&dir.join("session.json")).unwrap();
    }
}

#[test]
fn a_long_session_keeps_memory_and_gpu_resources_flat() {
    if test_gpu("soak").is_none() {
        return;
    }
    let actions: usize = std::env::var("VOLTF_SOAK_ACTIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CI_ACTIONS);
    let dir = tempfile::tempdir().unwrap();
    let session_path = dir.path().join("session.json");
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1000.0, 700.0))
        .wgpu()
        .build_eframe(move |cc| WorkbenchApp::with_session(cc, VOLUMES[0], Some(session_path)));
    step_until(&mut harness, "the first volume", |app| {
        !app.workbench.is_busy() && app.workbench.loaded().is_some()
    });
    let mut rng = Rng(0x5eed_50a4);
    let mut reloads = 0;
    let started = Instant::now();
    let warm_up = actions / 4;
    let mut after_warm_up: Option<Sample> = None;
    let mut peak = None::<Sample>;
    let mut sessions_checked = 0;
    let mut resident: Vec<(f64, f64)> = Vec::new();
    for k in 1..=actions {
        act(&mut harness, &mut rng, &mut reloads);
        harness.step();
        harness.render().expect("the wgpu harness renders");
        if k >= warm_up && k % 10 == 0 {
            resident.push((k as f64, resident_kib() as f64));
        }
        if k % 20 == 0 {
            check_session(dir.path());
            sessions_checked += 1;
            let now = sample(&harness);
            if k >= warm_up {
                let base = *after_warm_up.get_or_insert(now);
                let top = peak.get_or_insert(now);
                top.resident_kib = top.resident_kib.max(now.resident_kib);
                top.buffers = top.buffers.max(now.buffers);
                top.buffer_bytes = top.buffer_bytes.max(now.buffer_bytes);
                top.texture_bytes = top.texture_bytes.max(now.texture_bytes);
                eprintln!("soak {k}: {now:?} (after warm-up {base:?})");
            }
        }
    }
    harness.state_mut().workbench.save_session(false);
    check_session(dir.path());
    let (base, top) = (after_warm_up.unwrap(), peak.unwrap());
    let resident_slope_kib = slope(&resident);
    eprintln!(
        "soak: {actions} actions ({reloads} reloads) in {:.0} s; after warm-up → peak: resident \
         {} → {} MiB (slope {resident_slope_kib:.0} KiB per action), buffers {} → {}, buffer \
         memory {} → {} KiB, texture memory {} → {} KiB; {sessions_checked} session files parsed",
        started.elapsed().as_secs_f64(),
        base.resident_kib >> 10,
        top.resident_kib >> 10,
        base.buffers,
        top.buffers,
        base.buffer_bytes >> 10,
        top.buffer_bytes >> 10,
        base.texture_bytes >> 10,
        top.texture_bytes >> 10,
    );
    // Flat: GPU buffers and GPU memory never exceed the warm-up's by more than one volume's
    // worth (the two volumes differ in size; a reload replaces the textures and tables, a
    // lighting rebuild reuses its grid); resident memory does not climb with the frames.
    assert!(
        resident_slope_kib < RESIDENT_SLOPE_KIB,
        "resident memory climbs {resident_slope_kib:.0} KiB per action: {resident:?}"
    );
    assert!(top.buffers <= base.buffers + 8, "{base:?} → {top:?}");
    assert!(
        top.buffer_bytes <= base.buffer_bytes + (8 << 20),
        "{base:?} → {top:?}"
    );
    assert!(
        top.texture_bytes <= base.texture_bytes + (16 << 20),
        "{base:?} → {top:?}"
    );
}
