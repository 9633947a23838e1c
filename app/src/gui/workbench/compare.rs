//! Compare mode: the same camera, step and preset drawn with two or three techniques side by
//! side (each a live GPU viewport; each view's shadows and ambient occlusion as the preset has
//! them, off, or on), plus the difference image of the first two and its RMSE.
//!
//! Below the pickers, the exact and fast pre-integrated tables side by side
//! (`compare_tables`). The difference is off the critical path: once the view has been still
//! for a moment, a background job renders both techniques with read-back on the window's own
//! device, from the viewports' uploaded volume ([`GpuContext`]), and compares them; the live
//! viewports never wait for it.

use std::time::{Duration, Instant};

use voltf_core::preset::Preset;

use voltf_render::{
    GpuContext, Image, JobGpu, RenderParams, Scene, SceneTables, SceneVolume, Technique,
};

use super::compare_tables::TableStrip;
use crate::gui::document::Document;
use crate::gui::job::{Job, JobState};
use crate::gui::loaded::Loaded;
use crate::gui::viewport::{TECHNIQUES, Viewport, apply_lighting_override, technique_label};

/// How long the view must be still before the difference is recomputed.
const SETTLE: Duration = Duration::from_millis(400);
/// The side of the difference render, pixels (the difference is a measurement, not the view).
const DIFF_SIZE: u32 = 256;
/// The difference image's gain: |a − b| × this, so small differences are visible.
const DIFF_GAIN: f32 = 4.0;

/// The difference of two renders.
pub struct Difference {
    /// Root-mean-square difference over the RGB channels, in [0, 1] units.
    pub rmse: f64,
    /// |a − b| × gain as an image.
    pub image: egui::ColorImage,
}

/// What the difference depends on.
#[derive(Clone, PartialEq)]
struct DiffKey {
    params: [RenderParams; 2],
    serials: [[Option<u64>; 3]; 2],
}

/// Compare mode's state.
pub struct Compare {
    /// The techniques side by side (2 or 3).
    pub techniques: Vec<Technique>,
    /// Each view's lighting: `None` as the preset has it, `Some(false)` without shadows and
    /// ambient occlusion, `Some(true)` with both (the preset's settings).
    pub lighting: Vec<Option<bool>>,
    /// One viewport per technique (bridge ids 1, 2, 3).
    pub viewports: Vec<Viewport>,
    /// Each viewport's tables.
    pub scenes: Vec<Scene>,
    /// The last difference of the first two.
    pub difference: Option<Difference>,
    /// Why the last difference failed.
    pub difference_error: Option<String>,
    job: Option<Job<Difference>>,
    key: Option<DiffKey>,
    started_for: Option<DiffKey>,
    changed_at: Instant,
    texture: Option<egui::TextureHandle>,
    /// The exact and fast tables side by side.
    pub tables: TableStrip,
}

impl Default for Compare {
    fn default() -> Self {
        let techniques = vec![Technique::Post, Technique::Preintegrated];
        Self {
            lighting: vec![None; 3],
            viewports: (1..=3).map(Viewport::new).collect(),
            scenes: (1..=3).map(|_| Scene::default()).collect(),
            techniques,
            difference: None,
            difference_error: None,
            job: None,
            key: None,
            started_for: None,
            changed_at: Instant::now(),
            texture: None,
            tables: TableStrip::default(),
        }
    }
}

impl Compare {
    /// Draws the technique pickers, the side-by-side viewports and the difference (each with
    /// `labels`, the main view's label map); camera moves in any of them move `main`'s camera,
    /// which all share.
    #[allow(
        clippy::too_many_arguments,
        reason = "the one call site hands over each part of the main view the columns follow"
    )]
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        main: &mut Viewport,
        loaded: &Loaded,
        drawn: (&SceneVolume, Option<&Preset>),
        doc: &Document,
        gpu: &JobGpu,
        labels: Option<&std::sync::Arc<voltf_core::labels::LabelMap>>,
    ) {
        let (scene, derived) = drawn;
        self.poll_job();
        // Every column draws the main view's label map.
        for scene in &mut self.scenes {
            scene.follow_label_map(labels.cloned());
        }
        ui.horizontal(|ui| {
            for (i, technique) in self.techniques.iter_mut().enumerate() {
                egui::ComboBox::from_id_salt(("compare technique", i))
                    .selected_text(technique_label(*technique))
                    .show_ui(ui, |ui| {
                        for (t, label, tip) in TECHNIQUES {
                            ui.selectable_value(technique, t, label).on_hover_text(tip);
                        }
                    })
                    .response
                    .on_hover_text(format!("Technique of view {}", i + 1));
                let lighting = &mut self.lighting[i];
                egui::ComboBox::from_id_salt(("compare lighting", i))
                    .selected_text(lighting_label(*lighting))
                    .show_ui(ui, |ui| {
                        for choice in [None, Some(false), Some(true)] {
                            ui.selectable_value(lighting, choice, lighting_label(choice));
                        }
                    })
                    .response
                    .on_hover_text(format!(
                        "Shadows and ambient occlusion of view {}: as the preset has them, off, \
                         or on with the preset's settings (same technique twice, off and on: \
                         the difference shows what they add)",
                        i + 1
                    ));
            }
            if self.techniques.len() < 3 {
                if ui
                    .button("+ view")
                    .on_hover_text("Add a third technique")
                    .clicked()
                {
                    self.techniques.push(Technique::Pre);
                }
            } else if ui
                .button("- view")
                .on_hover_text("Back to two techniques")
                .clicked()
            {
                self.techniques.pop();
            }
            match (&self.difference, &self.job) {
                (_, Some(_)) => {
                    ui.spinner();
                    ui.label("computing the difference");
                }
                (Some(d), None) => {
                    ui.label(format!("RMSE(1, 2) = {:.4}", d.rmse))
                        .on_hover_text(
                            "Root-mean-square difference of views 1 and 2 over RGB in [0, 1], \
                         rendered at 256² with read-back",
                        );
                }
                (None, None) => {}
            }
            if let Some(e) = &self.difference_error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
        });

        let preset = derived.unwrap_or(doc.preset());
        let generation = doc.generation();
        self.tables.ui(ui, preset, generation, scene.volume());
        let n = self.techniques.len();
        let camera = main.camera;
        let mut new_view = None;
        ui.columns(n + 1, |columns| {
            for (i, column) in columns.iter_mut().take(n).enumerate() {
                let viewport = &mut self.viewports[i];
                viewport.camera = camera;
                viewport.clip = main.clip.clone();
                viewport.skip_empty_space = main.skip_empty_space;
                viewport.show_debug = main.show_debug;
                viewport.technique_override = Some(self.techniques[i]);
                viewport.lighting_override = self.lighting[i];
                column.label(format!(
                    "{}{}",
                    technique_label(self.techniques[i]),
                    match self.lighting[i] {
                        Some(true) => ", shadows + AO",
                        Some(false) => ", unlit",
                        None => "",
                    }
                ));
                viewport.view_ui(
                    column,
                    &mut self.scenes[i],
                    scene,
                    &loaded.field_ranges(),
                    preset,
                    generation,
                );
                if viewport.camera != camera {
                    new_view = Some(viewport.camera);
                }
            }
            let column = &mut columns[n];
            column.label("|1 - 2| x 4");
            if let Some(d) = &self.difference {
                let texture = self.texture.get_or_insert_with(|| {
                    column.ctx().load_texture(
                        "compare difference",
                        d.image.clone(),
                        egui::TextureOptions::LINEAR,
                    )
                });
                let side = column.available_width().min(column.available_height());
                column.image((texture.id(), egui::vec2(side, side)));
            }
        });
        if let Some(c) = new_view {
            main.camera = c;
        }
        self.maybe_start_difference(ui.ctx(), scene, main, preset, gpu);
    }

    fn maybe_start_difference(
        &mut self,
        ctx: &egui::Context,
        scene: &SceneVolume,
        main: &Viewport,
        preset: &Preset,
        gpu: &JobGpu,
    ) {
        let size = [DIFF_SIZE, DIFF_SIZE];
        let (Some(first), Some(second)) = (
            self.scenes[0].render_params(main.camera, size),
            self.scenes[1].render_params(main.camera, size),
        ) else {
            return;
        };
        let mut params = [first, second];
        for (p, lighting) in params.iter_mut().zip(&self.lighting) {
            p.clip_planes = main.clip.params();
            apply_lighting_override(p, preset, *lighting);
        }
        let tables: [SceneTables; 2] = std::array::from_fn(|i| self.scenes[i].tables().clone());
        let serials = std::array::from_fn(|i| {
            let t = &tables[i];
            [
                t.lut.as_ref().map(|v| v.serial),
                t.table.as_ref().map(|v| v.serial),
                t.tf2d.as_ref().map(|v| v.serial),
            ]
        });
        let key = DiffKey { params, serials };
        if self.key.as_ref() != Some(&key) {
            self.key = Some(key);
            self.changed_at = Instant::now();
            ctx.request_repaint_after(SETTLE);
            return;
        }
        if self.started_for.as_ref() == Some(&key) || self.job.is_some() {
            return;
        }
        let ready = self.scenes.iter().take(2).all(|s| !s.is_pending());
        if self.changed_at.elapsed() < SETTLE || !ready {
            ctx.request_repaint_after(SETTLE);
            return;
        }
        let scene = scene.clone();
        let gpu = gpu.clone();
        self.difference_error = None;
        match Job::spawn("voltf-compare", ctx, move |_| {
            difference(&*gpu.context()?, &scene, &tables, &params)
        }) {
            Ok(job) => self.job = Some(job),
            Err(e) => self.difference_error = Some(format!("{e:#}")),
        }
        self.started_for = Some(key);
    }

    fn poll_job(&mut self) {
        let Some(job) = &self.job else { return };
        if let JobState::Done(result) = job.poll() {
            self.job = None;
            match result {
                Ok(d) => {
                    self.difference = Some(d);
                    self.texture = None;
                }
                Err(e) => self.difference_error = Some(format!("difference: {e:#}")),
            }
        }
    }
}

/// The lighting picker's text for a view's override.
fn lighting_label(lighting: Option<bool>) -> &'static str {
    match lighting {
        None => "lighting: preset",
        Some(false) => "unlit",
        Some(true) => "shadows + AO",
    }
}

/// Renders both frames with read-back on `gpu` and compares them.
fn difference(
    gpu: &GpuContext,
    scene: &SceneVolume,
    tables: &[SceneTables; 2],
    params: &[RenderParams; 2],
) -> anyhow::Result<Difference> {
    let images: Vec<Image> = tables
        .iter()
        .zip(params)
        .map(|(t, p)| gpu.render_image(scene, t, p))
        .collect::<Result<_, _>>()?;
    Ok(compare_images(&images[0], &images[1]))
}

/// RMSE over RGB and the amplified absolute difference image of two same-size frames.
pub fn compare_images(a: &Image, b: &Image) -> Difference {
    let [w, h] = a.size;
    let mut sum = 0.0_f64;
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for (pa, pb) in a.rgba8.chunks_exact(4).zip(b.rgba8.chunks_exact(4)) {
        let mut rgb = [0_u8; 3];
        for c in 0..3 {
            let d = (f32::from(pa[c]) - f32::from(pb[c])) / 255.0;
            sum += f64::from(d * d);
            rgb[c] = ((d.abs() * DIFF_GAIN).min(1.0) * 255.0).round() as u8;
        }
        pixels.push(egui::Color32::from_rgb(rgb[0], rgb[1], rgb[2]));
    }
    let n = (a.rgba8.len() / 4).max(1) * 3;
    Difference {
        rmse: (sum / n as f64).sqrt(),
        image: egui::ColorImage::new([w as usize, h as usize], pixels),
    }
}
