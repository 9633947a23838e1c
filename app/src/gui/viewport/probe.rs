//! Probing by pointing: the probe of the ray under the pointer (a GPU query that never blocks
//! a frame: asked in one frame, shown when it arrives), its readout beside the pointer, the
//! visibility histogram asked for once the view is still, Shift+click "classify here", and a
//! plain click that picks a label while a label map is drawn, handed to the workbench
//! ([`Probing::take_classify`], [`Probing::take_picked`]).

use egui::{Color32, Rect, pos2, vec2};
use voltf_render::QueryWants;
use voltf_render::passes::query::{ProbeHit, ProbeKind};

use super::report::FrameReport;
use crate::gui::style::PROBE_COLOR;

/// The viewport's probing state.
#[derive(Clone, Debug)]
pub struct Probing {
    /// Probe the ray under the pointer while hovering.
    pub enabled: bool,
    /// Ask for the visibility histogram of still frames (the 1D editor shows it).
    pub want_visibility: bool,
    /// The pointer over the image, as fractions of its width and height.
    hover_at: Option<[f64; 2]>,
    /// The probe under the pointer, once it arrived for where the pointer is.
    pub hit: Option<ProbeHit>,
    /// A Shift+click whose probe has not arrived yet.
    click_at: Option<[f64; 2]>,
    /// A Shift+click's probe, for the workbench to classify.
    classify: Option<ProbeHit>,
    /// A plain click picks what it points at (a label of the label map) while this is on.
    pub picking: bool,
    /// A plain click whose probe has not arrived yet.
    pick_at: Option<[f64; 2]>,
    /// A plain click's probe, for the workbench to pick the label there.
    picked: Option<ProbeHit>,
}

impl Default for Probing {
    fn default() -> Self {
        Self {
            enabled: true,
            want_visibility: false,
            hover_at: None,
            hit: None,
            click_at: None,
            classify: None,
            picking: false,
            pick_at: None,
            picked: None,
        }
    }
}

/// Whether two probe points are the same request (bit for bit: a point is a key, not a
/// measurement).
fn same_point(a: [f64; 2], b: Option<[f64; 2]>) -> bool {
    b.is_some_and(|b| a.map(f64::to_bits) == b.map(f64::to_bits))
}

/// `pos` as fractions of `rect` from its top-left corner.
fn fraction_in(rect: Rect, pos: egui::Pos2) -> [f64; 2] {
    let size = rect.size().max(vec2(1.0, 1.0));
    [
        f64::from((pos.x - rect.left()) / size.x),
        f64::from((pos.y - rect.top()) / size.y),
    ]
}

impl Probing {
    /// Reads the pointer over `response` (the image in `rect`): the point to probe, the
    /// probe that arrived in `report`, and a Shift+click.
    pub fn input(&mut self, ui: &egui::Ui, response: &egui::Response, report: &FrameReport) {
        let rect = response.rect;
        self.hover_at = response
            .hover_pos()
            .filter(|_| self.enabled && !response.dragged())
            .map(|p| fraction_in(rect, p));
        let arrived = report
            .probe
            .filter(|(at, _)| same_point(*at, self.hover_at));
        let before = self.hit;
        if let Some((_, hit)) = arrived {
            self.hit = hit;
        } else if self.hover_at.is_none() {
            self.hit = None;
        }
        if self.hit != before {
            // The editors (drawn before the viewport) show it on the next frame.
            ui.ctx().request_repaint();
        }
        if response.clicked()
            && ui.input(|i| i.modifiers.shift)
            && let Some(p) = response.interact_pointer_pos()
        {
            self.click_at = Some(fraction_in(rect, p));
        }
        if response.clicked()
            && self.picking
            && !ui.input(|i| i.modifiers.shift)
            && let Some(p) = response.interact_pointer_pos()
        {
            self.pick_at = Some(fraction_in(rect, p));
        }
        if let Some(at) = self.click_at
            && let Some((probed, hit)) = report.probe
            && same_point(probed, Some(at))
        {
            self.classify = hit;
            self.click_at = None;
        }
        if let Some(at) = self.pick_at
            && let Some((probed, hit)) = report.probe
            && same_point(probed, Some(at))
        {
            self.picked = hit;
            self.pick_at = None;
        }
    }

    /// The queries to run with this frame: the probe under the pointer (or at a pending
    /// Shift+click), and the visibility histogram over `value_range` when asked for and the
    /// view is `still`.
    pub fn wants(&self, still: bool, value_range: [f64; 2]) -> QueryWants {
        QueryWants {
            probe_at: self.click_at.or(self.pick_at).or(self.hover_at),
            visibility_range: (self.want_visibility && still).then_some(value_range),
        }
    }

    /// Whether a probe is asked for and has not arrived (keep repainting).
    pub fn waiting(&self, report: &FrameReport) -> bool {
        let asked = self.click_at.or(self.pick_at).or(self.hover_at);
        asked.is_some() && report.probe.is_none_or(|(at, _)| !same_point(at, asked))
    }

    /// The probe a Shift+click asked to classify, once.
    pub fn take_classify(&mut self) -> Option<ProbeHit> {
        self.classify.take()
    }

    /// The probe a plain click asked to pick at (while [`Probing::picking`]), once.
    pub fn take_picked(&mut self) -> Option<ProbeHit> {
        self.picked.take()
    }

    /// The probe's readout beside the pointer.
    pub fn readout_ui(&self, ui: &egui::Ui, rect: Rect) {
        let (Some(hit), Some(at)) = (self.hit, self.hover_at) else {
            return;
        };
        let text = readout_text(&hit);
        let painter = ui.painter_at(rect);
        let galley = painter.layout_no_wrap(
            text,
            egui::FontId::monospace(12.0),
            ui.visuals().strong_text_color(),
        );
        let pointer = pos2(
            rect.left() + at[0] as f32 * rect.width(),
            rect.top() + at[1] as f32 * rect.height(),
        );
        let size = galley.size() + vec2(12.0, 8.0);
        let mut min = pointer + vec2(16.0, 16.0);
        if min.x + size.x > rect.right() {
            min.x = pointer.x - 16.0 - size.x;
        }
        if min.y + size.y > rect.bottom() {
            min.y = pointer.y - 16.0 - size.y;
        }
        let frame = Rect::from_min_size(min, size);
        painter.rect_filled(
            frame,
            3.0,
            ui.visuals().extreme_bg_color.gamma_multiply(0.9),
        );
        painter.rect_stroke(
            frame,
            3.0,
            egui::Stroke::new(1.0, PROBE_COLOR),
            egui::StrokeKind::Inside,
        );
        painter.galley(min + vec2(6.0, 4.0), galley, Color32::WHITE);
        painter.circle_stroke(pointer, 4.0, egui::Stroke::new(1.5, PROBE_COLOR));
    }
}

/// The readout's lines for `hit`.
pub fn readout_text(hit: &ProbeHit) -> String {
    let [vx, vy, vz] = hit.voxel;
    let [wx, wy, wz] = hit.world;
    let which = match hit.kind {
        ProbeKind::HalfOpacity => {
            format!("opacity reaches 1/2 here ({:.2})", hit.accumulated_opacity)
        }
        ProbeKind::MostContributing => format!(
            "never 1/2: most contributing sample (a*T {:.3})",
            hit.contribution
        ),
    };
    format!(
        "value {:.4}   |grad| {:.4}\nvoxel ({vx:.1}, {vy:.1}, {vz:.1})\nworld ({wx:.2}, {wy:.2}, \
         {wz:.2})\n{which}\nShift+click: classify here",
        hit.value, hit.gradient_magnitude
    )
}
