//! The live GPU viewport: a ray-cast frame of the volume with the document's preset, orbit
//! (left drag), pan (right or middle drag), zoom (wheel), reset (button or double-click), the
//! named views A/P/L/R/S/I with an orientation marker, clip planes drawn where they cut the box,
//! and a control row for the preset's render settings (technique, step, shading) with the frame
//! time.
//!
//! Camera moves and clip planes are view state, not undo steps; technique, step and shading are preset render
//! settings and come back from [`Viewport::controls_ui`] as [`RenderEdit`]s for the document.

use std::fmt::Write as _;
use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::preset::{AmbientOcclusion, EnvironmentLight, PathTracing, Preset, Shadows};

pub mod clip_planes;
mod environment_ui;
pub mod gpu_bridge;
mod orientation_marker;
pub mod pacer;
mod path_tracing_ui;
pub mod probe;
pub mod report;

use clip_planes::ClipPlanes;
use gpu_bridge::ViewportCallback;
pub use report::FrameReport;
use report::{SharedReport, read_report};
use voltf_render::{AnatomicalView, OrbitCamera, Placement, Projection, Technique};

use voltf_render::{
    EnvironmentState, FieldRanges, FrameBudget, QueryWants, Scene, SceneVolume, TableState,
};

/// Degrees of orbit per point dragged.
const ORBIT_DEG_PER_POINT: f64 = 0.4;
/// Zoom factor per point of wheel scroll: e^(0.002 · scroll).
const ZOOM_PER_POINT: f64 = 0.002;
/// Elevation limit, degrees (straight above or below flips the view).
const MAX_ELEVATION_DEG: f64 = 89.0;
/// A still frame that takes more shares than this is drawn at half the resolution first.
const STILL_SHARES: f64 = 8.0;
/// How long after the last drag or edit the viewport renders at full resolution again.
const SETTLE_MS: u128 = 400;
/// The lowest resolution scale while interacting (a frame that does not fit one UI frame's
/// share even so is drawn over several). While the user drags or edits, frames are drawn at
/// the resolution that fits one share ([`pacer`]); a full-resolution frame follows once
/// things are still for [`SETTLE_MS`], over as many UI frames as it needs.
const MIN_SCALE: f64 = 0.1;
/// The step slider's range, voxels.
const STEP_RANGE_VOXELS: std::ops::RangeInclusive<f64> = 0.05..=4.0;

/// The techniques the selector offers, with their labels and tooltips.
pub const TECHNIQUES: [(Technique, &str, &str); 8] = [
    (
        Technique::Pre,
        "pre-classified",
        "Classify voxels on the CPU, then filter the colours (blurs edges; colour bleeding)",
    ),
    (
        Technique::Post,
        "post-classified",
        "Filter the scalar, then look up the 1D TF at each sample",
    ),
    (
        Technique::Preintegrated,
        "pre-integrated",
        "Look up the integral of the TF over each segment between two samples (no slab \
         artefacts at large steps)",
    ),
    (
        Technique::Tf2d,
        "2D TF",
        "Classify by value and gradient magnitude with the 2D TF widgets",
    ),
    (
        Technique::Iso,
        "iso-surfaces",
        "Only the preset's iso-surfaces, through the pre-integrated table",
    ),
    (
        Technique::Mip,
        "MIP",
        "Maximum intensity projection: the largest value along each ray, coloured by the 1D \
         TF (its opacity a window)",
    ),
    (
        Technique::Minip,
        "MinIP",
        "Minimum intensity projection: the smallest value along each ray, through the 1D TF",
    ),
    (
        Technique::Average,
        "average",
        "Average intensity (X-ray-like): the mean value along each ray, through the 1D TF",
    ),
];

/// The label of `technique` in the selector.
pub fn technique_label(technique: Technique) -> &'static str {
    TECHNIQUES
        .iter()
        .find(|(t, _, _)| *t == technique)
        .map_or("?", |(_, label, _)| label)
}

/// A change to the preset's render settings made in the viewport.
#[derive(Clone, Debug, PartialEq)]
pub enum RenderEdit {
    /// Classification technique.
    Technique(Technique),
    /// Sampling step, voxels.
    StepVoxels(f64),
    /// Blinn–Phong shading on or off.
    Shading(bool),
    /// Perspective or orthographic projection.
    Projection(Projection),
    /// Volumetric shadows and translucency.
    Shadows(Shadows),
    /// Ambient occlusion.
    AmbientOcclusion(AmbientOcclusion),
    /// Environment lighting.
    Environment(EnvironmentLight),
    /// Path tracing.
    PathTracing(PathTracing),
}

impl RenderEdit {
    /// The undo-history description ("technique: post").
    pub fn description(&self) -> String {
        match self {
            Self::Technique(t) => format!("technique: {}", t.name()),
            Self::StepVoxels(s) => format!("step: {s:.3} voxels"),
            Self::Shading(on) => format!("shading: {}", if *on { "on" } else { "off" }),
            Self::Projection(p) => format!("projection: {}", projection_name(*p)),
            Self::Shadows(s) if s.enabled => {
                format!("shadows: on, translucency {:.2}", s.softness)
            }
            Self::Shadows(_) => "shadows: off".to_owned(),
            Self::AmbientOcclusion(a) if a.enabled => {
                format!("ambient occlusion: on, radius {:.3}", a.radius)
            }
            Self::AmbientOcclusion(_) => "ambient occlusion: off".to_owned(),
            Self::Environment(e) if e.enabled => format!(
                "environment: {}, strength {:.2}, turned {:.0} deg{}",
                e.map,
                e.strength,
                e.rotation_deg,
                if e.follow_camera {
                    ", following the camera"
                } else {
                    ""
                }
            ),
            Self::Environment(_) => "environment: off".to_owned(),
            Self::PathTracing(p) if p.enabled => format!(
                "path tracing: on, {} paths per pixel{}",
                p.samples,
                if p.light.enabled {
                    ", area light on"
                } else {
                    ""
                }
            ),
            Self::PathTracing(_) => "path tracing: off".to_owned(),
        }
    }

    /// Applies the edit to `preset`.
    pub fn apply(&self, preset: &mut Preset) {
        match self {
            Self::Technique(t) => preset.render.technique = *t,
            Self::StepVoxels(s) => preset.render.step = *s,
            Self::Shading(on) => preset.render.shading.enabled = *on,
            Self::Projection(p) => preset.render.projection = *p,
            Self::Shadows(s) => preset.render.shading.shadows = *s,
            Self::AmbientOcclusion(a) => preset.render.shading.ambient_occlusion = *a,
            Self::PathTracing(p) => preset.render.path_tracing = *p,
            Self::Environment(e) => {
                preset.render.shading.environment = e.clone();
                if e.enabled {
                    // An environment lights shaded frames only.
                    preset.render.shading.enabled = true;
                }
            }
        }
    }
}

/// A Ctrl+drag's window/level of the whole TF, from where the drag began: the shift along the
/// value axis as a fraction of the value range (the drag's width over the view's), and the
/// factor on every opacity (up doubles per view height).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowLevel {
    /// The shift, fractions of the value range.
    pub shift_fraction: f64,
    /// The opacity factor.
    pub opacity_scale: f64,
}

impl WindowLevel {
    /// `preset` window/levelled by this gesture, its value range taken on a volume whose
    /// values span `volume_range`.
    pub fn apply(&self, preset: &Preset, volume_range: [f64; 2]) -> Preset {
        let [lo, hi] = preset.domain(volume_range);
        let shift = if preset.positions == voltf_core::preset::Positions::Relative {
            self.shift_fraction
        } else {
            self.shift_fraction * (hi - lo)
        };
        preset.window_leveled(shift, self.opacity_scale)
    }
}

/// A part of the preset the user edited that the drawn technique does not show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HiddenEdit {
    /// The 2D TF (only the 2D TF technique draws it).
    Tf2d,
    /// The iso table (drawn by the iso and pre-integrated techniques).
    Iso,
}

impl HiddenEdit {
    /// Whether `technique` draws this part.
    fn shown_by(self, technique: Technique) -> bool {
        match self {
            Self::Tf2d => technique == Technique::Tf2d,
            Self::Iso => matches!(technique, Technique::Iso | Technique::Preintegrated),
        }
    }

    /// The technique to switch to.
    fn technique(self) -> Technique {
        match self {
            Self::Tf2d => Technique::Tf2d,
            Self::Iso => Technique::Iso,
        }
    }
}

/// The lighting sliders of the control row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LightSlider {
    /// The shadows' softness.
    Translucency,
    /// The ambient occlusion radius.
    OcclusionRadius,
    /// The environment's strength.
    EnvironmentStrength,
    /// The environment's rotation about up.
    EnvironmentRotation,
    /// The area light's intensity.
    AreaLightIntensity,
    /// The area light's azimuth from the view.
    AreaLightAzimuth,
    /// The area light's elevation from the view.
    AreaLightElevation,
    /// The area light's angular size.
    AreaLightSize,
}

/// Edit-to-frame latency: document edit seen → first frame with its tables submitted.
#[derive(Clone, Copy, Debug, Default)]
pub struct Latency {
    /// The generation measured last.
    pub generation: u64,
    /// Its latency, ms.
    pub ms: f64,
}

/// One viewport: camera and the bridge's report; it draws the [`Scene`] its owner hands it.
#[expect(
    clippy::struct_excessive_bools,
    reason = "independent view switches, each a checkbox"
)]
pub struct Viewport {
    /// The bridge's key for this viewport's renderer.
    pub id: u64,
    /// The orbit camera.
    pub camera: OrbitCamera,
    /// The clip planes (view state, like the camera).
    pub clip: ClipPlanes,
    /// Leap over empty space (the same image; off to compare the frame time).
    pub skip_empty_space: bool,
    /// When the scene it drew last first saw its document generation.
    generation_seen_at: Option<(u64, std::time::Instant)>,
    /// Show the debug overlay (frame times, table state, latency).
    pub show_debug: bool,
    /// The last measured edit-to-frame latency.
    pub latency: Option<Latency>,
    /// The technique to draw instead of the preset's (compare mode).
    pub technique_override: Option<Technique>,
    /// Shadows and ambient occlusion forced off (`Some(false)`) or on with the preset's
    /// settings (`Some(true)`) instead of as the preset has them (compare mode).
    pub lighting_override: Option<bool>,
    /// Lower the resolution when frames are slow (off for reproducible snapshots).
    pub adaptive_resolution: bool,
    /// Draw a frame, and a light-volume rebuild, a share per UI frame ([`pacer`]), the last
    /// finished frame shown meanwhile; off, each UI frame waits for a whole frame.
    pub progressive: bool,
    /// Show timings (frame time, table time); off for reproducible snapshots.
    pub show_timings: bool,
    report: SharedReport,
    step_drag: Option<f64>,
    /// A lighting slider being dragged and its value (committed as one edit on release).
    light_drag: Option<(LightSlider, f64)>,
    /// The environment path being typed.
    environment_path: String,
    /// The Ctrl+drag window/level under way (from the drag's start), if any.
    pub window_level: Option<WindowLevel>,
    /// Set when a Ctrl+drag ends; [`Viewport::take_window_level_end`] clears it.
    window_level_ended: bool,
    /// The 2D TF and iso table as the control row last saw them, to notice edits the technique
    /// cannot show.
    seen_tables: Option<(
        String,
        voltf_core::tf::Tf2d,
        Vec<voltf_core::tf::IsoSurface>,
    )>,
    /// An edit the drawn technique does not show, named until the technique changes.
    pub hidden_edit: Option<HiddenEdit>,
    settle_repaints: u32,
    frames_seen: u64,
    measured_generation: Option<u64>,
    /// The rect of the image last frame (for tests and screenshots).
    pub last_rect: Option<egui::Rect>,
    /// That rect in physical pixels: the full-resolution frame's size, whatever resolution
    /// the frame on screen was drawn at (`[0, 0]` before the first layout).
    pub full_size_px: [u32; 2],
    ms_per_pixel: Option<f64>,
    /// The share of a slow frame each UI frame draws.
    pacer: pacer::Pacer,
    last_interaction: Option<std::time::Instant>,
    /// The probe under the pointer, the visibility request and Shift+click "classify here".
    pub probing: probe::Probing,
    /// Retry was pressed: the next frame asks again for the bricks that failed to load.
    retry_bricks: bool,
}

impl Viewport {
    /// A viewport with the bridge key `id` and the default camera.
    pub fn new(id: u64) -> Self {
        Self {
            id,
            camera: OrbitCamera::default(),
            clip: ClipPlanes::default(),
            skip_empty_space: true,
            generation_seen_at: None,
            show_debug: false,
            latency: None,
            technique_override: None,
            lighting_override: None,
            adaptive_resolution: true,
            progressive: true,
            show_timings: true,
            report: SharedReport::default(),
            step_drag: None,
            light_drag: None,
            environment_path: String::new(),
            window_level: None,
            window_level_ended: false,
            seen_tables: None,
            hidden_edit: None,
            settle_repaints: 0,
            frames_seen: 0,
            measured_generation: None,
            last_rect: None,
            full_size_px: [0, 0],
            ms_per_pixel: None,
            pacer: pacer::Pacer::default(),
            last_interaction: None,
            probing: probe::Probing::default(),
            retry_bricks: false,
        }
    }

    /// The bridge's report on the last frame.
    pub fn report(&self) -> FrameReport {
        read_report(&self.report)
    }

    /// Whether the last drag, edit or pending table is more than `SETTLE_MS` ago (frames are
    /// then drawn at full resolution).
    pub fn is_settled(&self) -> bool {
        let recent = |at: std::time::Instant| at.elapsed().as_millis() < SETTLE_MS;
        !self.last_interaction.is_some_and(recent)
            && !self.generation_seen_at.is_some_and(|(_, at)| recent(at))
    }

    /// Back to the default camera of `volume` (the anterior view for a patient volume; no
    /// pan).
    pub fn reset_view(&mut self, volume: &Volume) {
        self.camera = OrbitCamera::default_for(&Placement::of(volume));
    }

    /// Looks from `view`, keeping zoom and pan.
    pub fn look_from(&mut self, view: AnatomicalView) {
        let [azimuth_deg, elevation_deg] = view.angles_deg();
        self.camera.azimuth_deg = azimuth_deg;
        self.camera.elevation_deg = elevation_deg;
    }

    /// The technique this viewport draws.
    pub fn technique(&self, preset: &Preset) -> Technique {
        self.technique_override.unwrap_or(preset.render.technique)
    }

    /// The control row: technique, step, shading, reset, frame time. Returns the render-setting
    /// edits the user made.
    pub fn controls_ui(
        &mut self,
        ui: &mut egui::Ui,
        preset: &Preset,
        volume: &Volume,
    ) -> Vec<RenderEdit> {
        let mut edits = Vec::new();
        self.hidden_edit_ui(ui, preset, volume, &mut edits);
        ui.horizontal_wrapped(|ui| {
            let current = preset.render.technique;
            egui::ComboBox::from_id_salt(("technique", self.id))
                .selected_text(technique_label(current))
                .show_ui(ui, |ui| {
                    for (technique, label, tip) in TECHNIQUES {
                        if ui
                            .selectable_label(current == technique, label)
                            .on_hover_text(tip)
                            .clicked()
                            && technique != current
                        {
                            edits.push(RenderEdit::Technique(technique));
                        }
                    }
                })
                .response
                .on_hover_text("Classification technique (a preset render setting)");

            let min_spacing = volume.min_spacing();
            let mut step = self.step_drag.unwrap_or(preset.render.step);
            let slider = ui
                .add(
                    egui::Slider::new(&mut step, STEP_RANGE_VOXELS)
                        .logarithmic(true)
                        .text("step (voxels)")
                        .max_decimals(3),
                )
                .on_hover_text(
                    "Distance between samples along each ray, in voxels of the smallest \
                     spacing; the pre-integrated table is recomputed for each step",
                );
            if slider.dragged() {
                self.step_drag = Some(step);
            } else if slider.changed() || slider.drag_stopped() {
                self.step_drag = None;
                if (step - preset.render.step).abs() > 1e-12 {
                    edits.push(RenderEdit::StepVoxels(step));
                }
            }
            ui.label(format!("= {:.4} world", step * min_spacing))
                .on_hover_text("The step in world units (voxel spacing × step)");

            let mut shading = preset.render.shading.enabled;
            if ui
                .checkbox(&mut shading, "shading")
                .on_hover_text(
                    "Blinn-Phong shading from on-the-fly gradients (headlight), or the \
                     environment's light",
                )
                .changed()
            {
                edits.push(RenderEdit::Shading(shading));
            }
            let mut orthographic = preset.render.projection == Projection::Orthographic;
            if ui
                .checkbox(&mut orthographic, "orthographic")
                .on_hover_text(
                    "Parallel projection: sizes do not shrink with depth (a preset render \
                     setting)",
                )
                .changed()
            {
                edits.push(RenderEdit::Projection(if orthographic {
                    Projection::Orthographic
                } else {
                    Projection::Perspective
                }));
            }
            if ui
                .button("Reset view")
                .on_hover_text("Back to the default camera (or double-click the view)")
                .clicked()
            {
                self.reset_view(volume);
            }
            let patient = Placement::of(volume).patient;
            // The views, the debug switch and the frame time on a row of their own.
            ui.end_row();
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = 2.0;
                for view in AnatomicalView::ALL {
                    let tip = if patient {
                        format!("Look from the patient's {}", view_side(view))
                    } else {
                        format!(
                            "Look from the {} (the volume has no patient frame: its axes are \
                             taken as the scene's)",
                            view_side(view)
                        )
                    };
                    if ui.small_button(view.letter()).on_hover_text(tip).clicked() {
                        self.look_from(view);
                    }
                }
            });
            ui.checkbox(&mut self.show_debug, "debug")
                .on_hover_text("Show frame times, table state and edit-to-frame latency");
            ui.checkbox(&mut self.skip_empty_space, "skip empty")
                .on_hover_text(
                    "Rays leap over bricks the TF leaves transparent: the same image, faster \
                     (off to compare the frame time)",
                );
            self.lighting_ui(ui, preset, volume, &mut edits);
        });
        let placement = Placement::of(volume);
        let extent = volume_extent(volume);
        self.clip
            .controls_ui(ui, self.id, &self.camera, extent, &placement);
        edits
    }

    /// One line when the user edits the 2D TF or the iso table while the technique cannot show
    /// it, with a button that switches to one that does.
    fn hidden_edit_ui(
        &mut self,
        ui: &mut egui::Ui,
        preset: &Preset,
        volume: &Volume,
        edits: &mut Vec<RenderEdit>,
    ) {
        let technique = self.technique(preset);
        let tables = (
            volume.name().to_owned(),
            preset.tf2d.clone(),
            preset.iso.clone(),
        );
        // A newly opened volume brings its own preset: not an edit.
        if let Some((_, tf2d, iso)) = self.seen_tables.as_ref().filter(|s| s.0 == tables.0) {
            if *tf2d != tables.1 {
                self.hidden_edit = Some(HiddenEdit::Tf2d);
            } else if *iso != tables.2 {
                self.hidden_edit = Some(HiddenEdit::Iso);
            }
        }
        self.seen_tables = Some(tables);
        if self.hidden_edit.is_some_and(|h| h.shown_by(technique)) {
            self.hidden_edit = None;
        }
        let Some(hidden) = self.hidden_edit else {
            return;
        };
        ui.horizontal(|ui| {
            let what = match hidden {
                HiddenEdit::Tf2d => "the 2D TF",
                HiddenEdit::Iso => "the iso-surfaces",
            };
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!(
                    "{} does not show {what}, which you edited",
                    technique_label(technique)
                ),
            );
            let target = hidden.technique();
            if ui
                .button(format!("Switch to {}", technique_label(target)))
                .clicked()
            {
                edits.push(RenderEdit::Technique(target));
            }
            if ui.small_button("x").on_hover_text("Dismiss").clicked() {
                self.hidden_edit = None;
            }
        });
    }

    /// Shadows (with translucency), ambient occlusion and environment lighting: preset render
    /// settings, one undo step per toggle or slider release.
    fn lighting_ui(
        &mut self,
        ui: &mut egui::Ui,
        preset: &Preset,
        volume: &Volume,
        edits: &mut Vec<RenderEdit>,
    ) {
        let shadows = preset.render.shading.shadows;
        let mut on = shadows.enabled;
        if ui
            .checkbox(&mut on, "shadows")
            .on_hover_text(
                "Volumetric shadows: each sample lit by the light's transmittance through the \
                 classified volume (the fixed light, or the view direction with a headlight)",
            )
            .changed()
        {
            edits.push(RenderEdit::Shadows(Shadows {
                enabled: on,
                ..shadows
            }));
        }
        if shadows.enabled
            && let Some(softness) = self.light_slider_ui(
                ui,
                LightSlider::Translucency,
                shadows.softness,
                0.0..=1.0,
                "translucency",
                "Forward scattering: light spreads into the shadow as it travels (0: hard \
                 shadows)",
            )
        {
            edits.push(RenderEdit::Shadows(Shadows {
                softness,
                ..shadows
            }));
        }
        let ao = preset.render.shading.ambient_occlusion;
        let mut on = ao.enabled;
        if ui
            .checkbox(&mut on, "AO")
            .on_hover_text(
                "Ambient occlusion: darker where the classified volume closes in around a \
                 sample (pits, creases)",
            )
            .changed()
        {
            edits.push(RenderEdit::AmbientOcclusion(AmbientOcclusion {
                enabled: on,
                ..ao
            }));
        }
        if ao.enabled {
            let extent = volume_extent(volume);
            let max_radius = 0.25 * extent.iter().copied().fold(0.0, f64::max);
            let min_radius = volume.min_spacing();
            if let Some(radius) = self.light_slider_ui(
                ui,
                LightSlider::OcclusionRadius,
                ao.radius,
                min_radius..=max_radius.max(2.0 * min_radius),
                "AO radius (world)",
                "How far around a sample occluders count, world units",
            ) {
                edits.push(RenderEdit::AmbientOcclusion(AmbientOcclusion {
                    radius,
                    ..ao
                }));
            }
        }
        if let Some(environment) = self.environment_ui(ui, preset) {
            edits.push(RenderEdit::Environment(environment));
        }
        if let Some(tracing) = self.path_tracing_ui(ui, preset) {
            edits.push(RenderEdit::PathTracing(tracing));
        }
    }

    /// A lighting slider whose drag is one edit: the new value on release, else `None`.
    fn light_slider_ui(
        &mut self,
        ui: &mut egui::Ui,
        which: LightSlider,
        current: f64,
        range: std::ops::RangeInclusive<f64>,
        text: &str,
        tip: &str,
    ) -> Option<f64> {
        let mut value = match self.light_drag {
            Some((w, v)) if w == which => v,
            _ => current,
        };
        let slider = ui
            .add(
                egui::Slider::new(&mut value, range)
                    .text(text)
                    .max_decimals(2),
            )
            .on_hover_text(tip);
        if slider.dragged() {
            self.light_drag = Some((which, value));
            None
        } else if slider.changed() || slider.drag_stopped() {
            self.light_drag = None;
            ((value - current).abs() > 1e-12).then_some(value)
        } else {
            None
        }
    }

    /// The image of `scene` (brought up to date here), filling the available space; handles
    /// camera input. `generation` is the document's.
    pub fn view_ui(
        &mut self,
        ui: &mut egui::Ui,
        scene: &mut Scene,
        scene_volume: &SceneVolume,
        ranges: &FieldRanges,
        preset: &Preset,
        generation: u64,
    ) {
        let volume = scene_volume.volume();
        let technique = self.technique(preset);
        scene.update(preset, generation, volume, ranges, technique);
        let drawn = match scene_volume {
            SceneVolume::Channels(drawn) => Some(drawn),
            _ => None,
        };
        scene.update_channels(drawn, preset, generation, technique, ranges);
        self.generation_seen_at = scene.generation_seen_at;
        let (rect, response) = ui.allocate_exact_size(
            ui.available_size().max(egui::vec2(16.0, 16.0)),
            egui::Sense::click_and_drag(),
        );
        self.last_rect = Some(rect);
        self.handle_input(ui, &response, volume);

        let report = self.report();
        self.track_latency(&report, generation);
        self.probing.input(ui, &response, &report);

        let ppp = ui.ctx().pixels_per_point();
        let width_px = (rect.width() * ppp).round().max(1.0);
        let height_px = (rect.height() * ppp).round().max(1.0);
        self.full_size_px = [width_px as u32, height_px as u32];
        if let (Some(gpu_ms), [w, h]) = (report.gpu_ms, report.size)
            && w * h > 0
            && report.refining.is_none()
            && report.work.rows == h
        {
            // Milliseconds per pixel of the last frame drawn whole, smoothed.
            let per_pixel = (report.encode_ms.unwrap_or(0.0) + gpu_ms) / f64::from(w * h);
            self.ms_per_pixel = Some(
                self.ms_per_pixel
                    .map_or(per_pixel, |old| 0.5 * old + 0.5 * per_pixel),
            );
        }
        if response.dragged() || scene.is_pending() {
            self.last_interaction = Some(std::time::Instant::now());
        }
        let interacting = !self.is_settled();
        // While things move, a frame small enough to be drawn in one share: each UI frame
        // then shows the latest change.
        let full_px = f64::from(width_px * height_px);
        let share_px = self
            .pacer
            .share_pixels(self.ms_per_pixel, [width_px as u32, height_px as u32]);
        let scale = if !self.adaptive_resolution || share_px >= full_px {
            1.0
        } else if interacting {
            (share_px / full_px).sqrt().clamp(MIN_SCALE, 1.0) as f32
        } else if full_px > STILL_SHARES * share_px
            && f64::from(report.shown_size[0]) < 0.5 * f64::from(width_px) - 1.0
        {
            // A still frame that takes many shares: one at half the resolution first.
            0.5
        } else {
            1.0
        };
        if interacting {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(SETTLE_MS as u64));
        }
        let size = [
            ((width_px * scale).round() as u32).max(1),
            ((height_px * scale).round() as u32).max(1),
        ];
        let Some(mut params) = scene.render_params(self.camera, size) else {
            return;
        };
        params.clip_planes = self.clip.params();
        params.empty_space_skipping = self.skip_empty_space;
        // A headlight's light volume follows the camera once the view settles.
        params.lighting_may_lag = interacting;
        apply_lighting_override(&mut params, preset, self.lighting_override);
        let callback = ViewportCallback {
            viewport_id: self.id,
            scene: scene_volume.clone(),
            tables: scene.tables().clone(),
            params,
            rect_px: [
                (rect.min.x * ppp).round(),
                (rect.min.y * ppp).round(),
                width_px,
                height_px,
            ],
            // The probe and the visibility histogram read one scalar field.
            queries: if drawn.is_some() {
                QueryWants::default()
            } else {
                self.probing.wants(
                    !interacting && !technique.is_intensity_projection(),
                    ranges.value_range,
                )
            },
            report: Arc::clone(&self.report),
            retry_bricks: std::mem::take(&mut self.retry_bricks),
            budget: self.progressive.then(|| FrameBudget {
                keep_started: interacting,
                ..self.pacer.budget(
                    &report,
                    std::time::Instant::now(),
                    size,
                    self.ms_per_pixel,
                    report.in_progress(),
                )
            }),
        };
        if report.in_progress() {
            // The frame or its light volume is drawn a share per UI frame.
            ui.ctx().request_repaint();
        }
        ui.painter()
            .add(egui_wgpu::Callback::new_paint_callback(rect, callback));
        if report.queries_pending || self.probing.waiting(&report) {
            // Query results arrive on later frames.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(30));
        }

        let mut notes = Vec::new();
        if let Some(error) = &report.error {
            notes.push((error.clone(), ui.visuals().error_fg_color));
        }
        match &scene.table_state {
            TableState::Pending(fraction) if report.technique != Some(technique) => {
                notes.push((
                    format!(
                        "computing the pre-integrated table{} - showing post-classification",
                        fraction.map_or(String::new(), |f| format!(" ({:.0} %)", f * 100.0))
                    ),
                    ui.visuals().warn_fg_color,
                ));
            }
            TableState::Failed(e) => {
                notes.push((format!("table: {e}"), ui.visuals().error_fg_color));
            }
            _ => {}
        }
        if let Some([shown, wanted]) = report.path_samples {
            notes.push((
                format!("path traced: {shown} of {wanted} paths per pixel"),
                ui.visuals().text_color(),
            ));
        }
        match scene.environment_state() {
            EnvironmentState::Pending => notes.push((
                "reading the environment - lit by the light meanwhile".to_owned(),
                ui.visuals().warn_fg_color,
            )),
            EnvironmentState::Failed(e) => {
                notes.push((format!("environment: {e}"), ui.visuals().error_fg_color));
            }
            EnvironmentState::NotNeeded | EnvironmentState::Ready => {}
        }
        if let Some(ratio) = report.table_rescale {
            notes.push((
                format!(
                    "table rescaled from another step (x{ratio:.2}) until the new one is computed"
                ),
                ui.visuals().warn_fg_color,
            ));
        }
        let brick_failure = report
            .bricks
            .filter(|b| b.failed > 0)
            .zip(report.brick_failure.as_ref());
        if let Some((bricks, why)) = brick_failure {
            notes.push((
                format!(
                    "{} bricks failed to load; coarser ones stand in: {why}",
                    bricks.failed
                ),
                ui.visuals().error_fg_color,
            ));
        }
        if let Some(bricks) = report.bricks
            && !bricks.settled()
        {
            notes.push((
                format!(
                    "loading bricks: {} of {} ({} slots)",
                    bricks.resident, bricks.wanted, bricks.slots
                ),
                ui.visuals().warn_fg_color,
            ));
            // Each frame uploads what the loader read meanwhile.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(30));
        }
        if report.downsample > 1 {
            notes.push((
                format!("volume downsampled ×{} to fit the GPU", report.downsample),
                ui.visuals().warn_fg_color,
            ));
        }
        let mut y = rect.top() + 6.0;
        for (text, color) in notes {
            let galley = ui.painter().layout(
                text,
                egui::FontId::proportional(13.0),
                color,
                rect.width() - 12.0,
            );
            let height = galley.size().y;
            ui.painter()
                .galley(egui::pos2(rect.left() + 6.0, y), galley, color);
            y += height + 2.0;
        }
        if brick_failure.is_some() {
            let retry =
                egui::Rect::from_min_size(egui::pos2(rect.left() + 6.0, y), egui::vec2(64.0, 20.0));
            if ui
                .put(retry, egui::Button::new("Retry"))
                .on_hover_text("Ask the server again for the bricks that failed")
                .clicked()
            {
                self.retry_bricks = true;
                ui.ctx().request_repaint();
            }
        }
        let placement = Placement::of(volume);
        self.clip.outline_ui(
            ui.painter(),
            rect,
            &self.camera,
            volume_extent(volume),
            &placement,
            params.projection,
        );
        orientation_marker::orientation_marker_ui(ui.painter(), rect, &self.camera, &placement);
        if self.show_debug {
            self.debug_overlay_ui(ui, rect, &report, scene);
        }
        self.probing.readout_ui(ui, rect);

        if report.frames != self.frames_seen {
            self.frames_seen = report.frames;
            self.settle_repaints = 3;
        }
        if scene.is_pending() {
            // The engine does not wake the UI: poll it at about the display rate.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(16));
        } else if self.settle_repaints > 0 {
            self.settle_repaints = self.settle_repaints.saturating_sub(1);
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(60));
        }
    }

    fn handle_input(&mut self, ui: &egui::Ui, response: &egui::Response, volume: &Volume) {
        if response.double_clicked() {
            self.reset_view(volume);
            return;
        }
        let ctrl = ui.input(|i| i.modifiers.command);
        if response.dragged_by(egui::PointerButton::Primary)
            && (ctrl || self.window_level.is_some())
        {
            // Window/level: right moves the TF up the value axis, up scales its opacities.
            let d = response.drag_delta();
            let size = response.rect.size().max(egui::vec2(1.0, 1.0));
            let wl = self.window_level.get_or_insert(WindowLevel {
                shift_fraction: 0.0,
                opacity_scale: 1.0,
            });
            wl.shift_fraction += f64::from(d.x / size.x);
            wl.opacity_scale *= (-f64::from(d.y / size.y) * std::f64::consts::LN_2).exp();
            return;
        }
        if self.window_level.is_some() && !response.dragged() {
            self.window_level = None;
            self.window_level_ended = true;
        }
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            self.camera.azimuth_deg -= f64::from(d.x) * ORBIT_DEG_PER_POINT;
            self.camera.elevation_deg = (self.camera.elevation_deg
                + f64::from(d.y) * ORBIT_DEG_PER_POINT)
                .clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG);
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            // A drag across half the view's height pans by one half height: the volume
            // follows the pointer at the orbit's centre.
            let d = response.drag_delta();
            let half_height = f64::from(response.rect.height().max(1.0)) / 2.0;
            self.camera.pan[0] -= f64::from(d.x) / half_height;
            self.camera.pan[1] += f64::from(d.y) / half_height;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom = (self.camera.zoom * (f64::from(scroll) * ZOOM_PER_POINT).exp())
                    .clamp(0.05, 50.0);
            }
        }
    }

    /// Whether a Ctrl+drag window/level ended since the last call.
    pub fn take_window_level_end(&mut self) -> bool {
        std::mem::take(&mut self.window_level_ended)
    }

    /// Records the edit-to-frame latency once the bridge has submitted a frame showing the
    /// current generation's tables.
    fn track_latency(&mut self, report: &FrameReport, generation: u64) {
        let Some((seen_generation, seen_at)) = self.generation_seen_at else {
            return;
        };
        if seen_generation != generation || self.measured_generation == Some(generation) {
            return;
        }
        let shown = match report.technique {
            Some(Technique::Preintegrated | Technique::Iso) => report.table_generation,
            Some(_) => report.lut_generation,
            None => None,
        };
        let (Some(shown), Some(submitted_at)) = (shown, report.submitted_at) else {
            return;
        };
        if shown == generation && submitted_at >= seen_at {
            let ms = submitted_at.duration_since(seen_at).as_secs_f64() * 1e3
                + report.gpu_ms.unwrap_or(0.0);
            self.latency = Some(Latency { generation, ms });
            self.measured_generation = Some(generation);
        }
    }

    fn debug_overlay_ui(
        &self,
        ui: &egui::Ui,
        rect: egui::Rect,
        report: &FrameReport,
        scene: &Scene,
    ) {
        let table = match &scene.table_state {
            TableState::NotNeeded => "not needed".to_owned(),
            TableState::Pending(f) => format!(
                "pending{}",
                f.map_or(String::new(), |f| format!(" {:.0} %", f * 100.0))
            ),
            TableState::Ready {
                compute_ms,
                from_cache,
            } => {
                if *from_cache {
                    "ready (cache)".to_owned()
                } else {
                    format!("ready ({compute_ms:.1} ms)")
                }
            }
            TableState::Failed(e) => format!("failed: {e}"),
        };
        let latency = self.latency.map_or("-".to_owned(), |l| {
            format!("{:.1} ms (gen {})", l.ms, l.generation)
        });
        let mut progress = match (report.refining, report.lighting) {
            (_, Some(l)) => format!("\nlight volume {:.0} %", 100.0 * l),
            (Some(r), None) => format!("\nrefining {:.0} %", 100.0 * r),
            (None, None) => String::new(),
        };
        if report.in_progress() {
            let w = report.work;
            let _ = write!(
                progress,
                " ({} rows, {} passes per UI frame)",
                w.rows, w.light_passes
            );
        }
        let text = format!(
            "frame {}×{} #{}{progress}\nencode {}  gpu {}\ntechnique {}\ntable {table}\nedit-to-frame {latency}{}{}",
            report.size[0],
            report.size[1],
            report.frames,
            ms_text(report.encode_ms),
            ms_text(report.gpu_ms),
            report.technique.map_or("-", Technique::name),
            report
                .preclassify_ms
                .map_or(String::new(), |ms| format!("\npre-classify {ms:.1} ms")),
            report.empty_bricks.map_or(String::new(), |f| format!(
                "\nempty bricks {:.0} %",
                100.0 * f
            )),
        );
        let galley = ui.painter().layout_no_wrap(
            text,
            egui::FontId::monospace(12.0),
            egui::Color32::from_rgb(220, 230, 160),
        );
        let pos = egui::pos2(
            rect.right() - galley.size().x - 8.0,
            rect.bottom() - galley.size().y - 8.0,
        );
        ui.painter().rect_filled(
            egui::Rect::from_min_size(pos, galley.size()).expand(4.0),
            4.0,
            egui::Color32::from_black_alpha(170),
        );
        ui.painter().galley(pos, galley, egui::Color32::WHITE);
    }
}

/// The volume box's world extent (dims × spacing), as the renderer frames it.
/// Shadows and ambient occlusion of `params` forced off (`Some(false)`) or on with `preset`'s
/// strengths, softness and radius (`Some(true)`); `None` leaves them as the preset has them.
pub fn apply_lighting_override(
    params: &mut voltf_render::RenderParams,
    preset: &Preset,
    lighting: Option<bool>,
) {
    let Some(on) = lighting else {
        return;
    };
    let shading = &preset.render.shading;
    params.shadows = on.then_some(voltf_render::Shadows {
        strength: shading.shadows.strength as f32,
        softness: shading.shadows.softness as f32,
    });
    params.occlusion = on.then_some(voltf_render::Occlusion {
        radius_world: shading.ambient_occlusion.radius,
        strength: shading.ambient_occlusion.strength as f32,
    });
}

fn volume_extent(volume: &Volume) -> [f64; 3] {
    let (dims, spacing) = (volume.dims(), volume.spacing());
    [0, 1, 2].map(|a| dims[a] as f64 * spacing[a])
}

fn ms_text(ms: Option<f64>) -> String {
    ms.map_or("-".to_owned(), |ms| format!("{ms:.1} ms"))
}

/// The last frame's time for the status line: CPU encode, and submission until the GPU reported
/// the work done (an upper bound: noticed at the next device poll); for a frame drawn a share per
/// UI frame, from its first share's submission until its last was done, and how many shares.
pub fn frame_time_text(report: &FrameReport) -> String {
    if let Some((ms, shares)) = report.shared_frame
        && shares > 1
    {
        return format!("frame {:.2} s in {shares} UI frames", ms / 1e3);
    }
    match (report.encode_ms, report.gpu_ms) {
        (Some(encode), Some(gpu)) => {
            format!("frame {:.1} ms (encode {encode:.1} ms)", encode + gpu)
        }
        (Some(encode), None) => format!("encode {encode:.1} ms"),
        _ => "no frame yet".to_owned(),
    }
}

/// The side a view looks from, in words.
fn view_side(view: AnatomicalView) -> &'static str {
    match view {
        AnatomicalView::Anterior => "front (anterior)",
        AnatomicalView::Posterior => "back (posterior)",
        AnatomicalView::Left => "left",
        AnatomicalView::Right => "right",
        AnatomicalView::Superior => "top (superior)",
        AnatomicalView::Inferior => "bottom (inferior)",
    }
}

/// "perspective" or "orthographic".
fn projection_name(projection: Projection) -> &'static str {
    match projection {
        Projection::Perspective => "perspective",
        Projection::Orthographic => "orthographic",
    }
}
