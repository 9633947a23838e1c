//! The 1D TF editor: opacity nodes and Gaussians over the value histogram, a colour bar with
//! colour stops, a colour-map picker and the selected item's numbers.
//!
//! The curve drawn is the TF as core evaluates it ([`voltf_core::tf::Tf1d::rgba_at`]), never a
//! re-implementation; the editor only maps pointer positions to values and forwards edits to the
//! [`Document`], one undo step per click or drag.

use egui::{Pos2, Rect, Sense, Shape, Stroke, pos2, vec2};
use voltf_core::histogram::boundary::BoundaryStats;
use voltf_core::histogram::{Histogram1d, log_normalized, percentile_range};
use voltf_core::preset::Preset;
use voltf_core::tf::{Gaussian, OpacityNode, Tf1d, colormap};

pub mod balance_ui;
mod details;
pub mod overlay;
pub mod target;
pub mod transform;

use target::TfTarget;
use transform::{PlotTransform1d, PositionMap};

use super::shared::{GRAB_RADIUS, ZOOM_FRACTION, color32};
use crate::gui::document::Document;

/// The opacity at a suggested boundary's centre, by default.
pub const SUGGEST_HEIGHT: f64 = 0.6;

/// The tent "Suggest" places on each boundary (Kindlmann & Durkin's b): its half width in
/// boundary widths σ and its height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuggestTent {
    /// Half width, in σ.
    pub width_sigmas: f64,
    /// Opacity at a boundary's centre.
    pub height: f64,
}

impl Default for SuggestTent {
    fn default() -> Self {
        Self {
            width_sigmas: 1.0,
            height: SUGGEST_HEIGHT,
        }
    }
}

/// Height of the opacity plot, points.
const PLOT_HEIGHT: f32 = 190.0;

/// What is selected in the 1D editor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection1d {
    /// Opacity node `k`.
    Opacity(usize),
    /// Colour stop `k`.
    Color(usize),
    /// Gaussian `k`.
    Gaussian(usize),
}

/// A draggable thing on the opacity plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle1d {
    /// Opacity node `k` (moves x and a).
    Opacity(usize),
    /// The peak of Gaussian `k` (moves position and height).
    GaussianPeak(usize),
    /// The width handle of Gaussian `k`, drawn at (position + width, height / 2).
    GaussianWidth(usize),
}

impl Handle1d {
    fn selection(self) -> Selection1d {
        match self {
            Self::Opacity(k) => Selection1d::Opacity(k),
            Self::GaussianPeak(k) | Self::GaussianWidth(k) => Selection1d::Gaussian(k),
        }
    }

    fn description(self) -> String {
        match self {
            Self::Opacity(k) => format!("move opacity node {k}"),
            Self::GaussianPeak(k) => format!("move Gaussian {k}"),
            Self::GaussianWidth(k) => format!("resize Gaussian {k}"),
        }
    }
}

/// What the pointer is dragging on the plot.
#[derive(Clone, Copy, Debug, PartialEq)]
enum PlotDrag {
    Handle(Handle1d),
    Pan,
}

/// The 1D editor's own state: view, scales and selection. The TF itself lives in the document.
#[derive(Clone, Debug, Default)]
pub struct Tf1dEditor {
    /// The data values at the plot's left and right edges; `None` shows the preset's domain.
    pub view: Option<[f64; 2]>,
    /// Opacity on a log scale.
    pub log_opacity: bool,
    /// Histogram counts as linear instead of log(1 + count).
    pub linear_histogram: bool,
    /// The selected node, stop or Gaussian.
    pub selection: Option<Selection1d>,
    drag: Option<PlotDrag>,
    color_drag: Option<usize>,
    transform: Option<PlotTransform1d>,
    color_bar: Option<Rect>,
    /// The viewport's visibility histogram and probe, drawn over the plot.
    pub overlay: overlay::Overlay1d,
    /// The tent "Suggest" uses.
    pub suggest: SuggestTent,
    /// The "Balance" row.
    pub balance: balance_ui::BalanceUi,
    /// The TF edited: the volume's or a channel's.
    pub target: TfTarget,
}

impl Tf1dEditor {
    /// The plot transform as last drawn (for tests and for placing things over the plot).
    pub fn transform(&self) -> Option<PlotTransform1d> {
        self.transform
    }

    /// The colour bar's rectangle as last drawn.
    pub fn color_bar_rect(&self) -> Option<Rect> {
        self.color_bar
    }

    /// Draws the editor for `doc` over `histogram`.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        histogram: &Histogram1d,
        boundary: Option<&BoundaryStats>,
    ) {
        self.forget_stale_selection(doc.preset());
        self.target.header_ui(ui, doc.preset());
        let map = self.target.position_map(doc.preset(), histogram.range);
        self.toolbar_ui(ui, doc, histogram, &map);
        // The boundaries and the view's shares are the volume's, not a channel's.
        let own = self.target.is_volume(doc.preset());
        if own {
            balance_ui::balance_ui(ui, &mut self.balance, &self.overlay);
        }
        if let Some(stats) = boundary.filter(|_| own) {
            ui.horizontal(|ui| self.suggest_ui(ui, doc, stats, &map));
        }
        let view = self.view_range(&map);

        let width = ui.available_width().max(120.0);
        let (rect, response) =
            ui.allocate_exact_size(vec2(width, PLOT_HEIGHT), Sense::click_and_drag());
        response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::Role::Canvas, true, "1D transfer function plot")
        });
        let transform = PlotTransform1d {
            rect: rect.shrink2(vec2(0.0, 4.0)),
            view,
            log_opacity: self.log_opacity,
        };
        self.transform = Some(transform);
        self.plot_interaction(ui, &response, doc, &transform, &map);
        self.zoom_and_pan(ui, &response, &transform);
        let response = response.on_hover_text(
            "Click: add an opacity node · drag a node or Gaussian handle: move it · drag empty \
             space: pan · scroll: zoom · double-click: full range · right-click a handle: remove",
        );
        self.context_menu(&response, doc);
        paint_plot(ui, rect, &transform, doc.preset(), &map, histogram, self);
        if own {
            overlay::overlay_ui(&ui.painter_at(rect), &transform, &self.overlay);
        }

        self.color_bar_ui(ui, doc, &transform, &map);
        ui.add_space(4.0);
        self.selection_ui(ui, doc, &map);
    }

    /// Removes the selected item (the Delete key); `false` when nothing was selected.
    pub fn delete_selection(&mut self, doc: &mut Document) -> bool {
        let Some(selection) = self.selection.take() else {
            return false;
        };
        match selection {
            Selection1d::Opacity(k) => doc.edit(&format!("remove opacity node {k}"), |p| {
                if k < self.target.tf_mut(p).opacity.len() {
                    self.target.tf_mut(p).opacity.remove(k);
                }
            }),
            Selection1d::Color(k) => doc.edit(&format!("remove colour stop {k}"), |p| {
                if k < self.target.tf_mut(p).colors.len() {
                    self.target.tf_mut(p).colors.remove(k);
                }
            }),
            Selection1d::Gaussian(k) => doc.edit(&format!("remove Gaussian {k}"), |p| {
                if k < self.target.tf_mut(p).gaussians.len() {
                    self.target.tf_mut(p).gaussians.remove(k);
                }
            }),
        }
        true
    }

    /// The visible value range: the zoomed view or the preset's domain, never empty.
    fn view_range(&self, map: &PositionMap) -> [f64; 2] {
        let [lo, hi] = self.view.unwrap_or(map.domain);
        if hi > lo && lo.is_finite() && hi.is_finite() {
            [lo, hi]
        } else {
            [lo - 0.5, lo + 0.5]
        }
    }

    fn forget_stale_selection(&mut self, preset: &Preset) {
        let tf = self.target.tf(preset);
        let valid = match self.selection {
            Some(Selection1d::Opacity(k)) => k < tf.opacity.len(),
            Some(Selection1d::Color(k)) => k < tf.colors.len(),
            Some(Selection1d::Gaussian(k)) => k < tf.gaussians.len(),
            None => true,
        };
        if !valid {
            self.selection = None;
        }
    }

    fn toolbar_ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        histogram: &Histogram1d,
        map: &PositionMap,
    ) {
        ui.horizontal_wrapped(|ui| {
            egui::ComboBox::from_id_salt("tf1d_colormap")
                .selected_text("Colour map")
                .show_ui(ui, |ui| {
                    for name in colormap::names() {
                        if ui.selectable_label(false, name).clicked()
                            && let Some(map_colors) = colormap::by_name(name)
                        {
                            let range = if map.relative { [0.0, 1.0] } else { map.domain };
                            doc.edit(&format!("colour map {name}"), |p| {
                                map_colors.apply(self.target.tf_mut(p), range);
                            });
                            self.selection = None;
                        }
                    }
                })
                .response
                .on_hover_text("Replace the colour stops with a named colour map over the range");
            if ui
                .button("Zoom to data")
                .on_hover_text("Show the value range holding the central 99 % of the voxels")
                .clicked()
            {
                self.view = Some(percentile_range(histogram, ZOOM_FRACTION));
            }
            if ui
                .button("Full range")
                .on_hover_text("Show the whole value range of the preset")
                .clicked()
            {
                self.view = None;
            }
            ui.checkbox(&mut self.log_opacity, "log opacity")
                .on_hover_text("Opacity axis on a log scale from 0.001 to 1");
            ui.checkbox(&mut self.linear_histogram, "linear counts")
                .on_hover_text("Histogram as voxel counts instead of log(1 + count)");
            ui.checkbox(&mut self.overlay.show_visibility, "visibility")
                .on_hover_text(
                    "Over the histogram, what the view shows of each value (Correa & Ma 2011): \
                     per bin the sum of opacity x transparency in front over its samples, \
                     computed by the ray caster once the view is still, scaled to its largest \
                     bin; the legend gives that bin's share of the whole",
                );
            if ui
                .button("+ Gaussian")
                .on_hover_text("Add a Gaussian opacity bump in the middle of the view")
                .clicked()
            {
                let [lo, hi] = self.view_range(map);
                let centre = map.from_data(0.5 * (lo + hi));
                let width = map.length_from_data(0.1 * (hi - lo));
                let k = self.target.tf(doc.preset()).gaussians.len();
                doc.edit(&format!("add Gaussian {k}"), |p| {
                    self.target
                        .tf_mut(p)
                        .gaussians
                        .push(Gaussian::new(centre, 0.5, width));
                });
                self.selection = Some(Selection1d::Gaussian(k));
            }
        });
    }

    /// "Suggest": the opacity the boundary statistics suggest (Kindlmann & Durkin), the colours
    /// kept, as one undo step.
    fn suggest_ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        stats: &BoundaryStats,
        map: &PositionMap,
    ) {
        let sigma = stats.blur_sigma();
        let SuggestTent {
            width_sigmas,
            height,
        } = self.suggest;
        let clicked = ui
            .add_enabled(sigma > 0.0, egui::Button::new("Suggest"))
            .on_hover_text(format!(
                "Opacity on the boundaries the data shows (Kindlmann & Durkin): {height} at \
                 each boundary's centre, falling to 0 {width_sigmas} boundary widths (σ = \
                 {sigma:.3} world units) away; the Gaussians go, the colours stay"
            ))
            .on_disabled_hover_text("The volume has no gradient, so no boundary to suggest")
            .clicked();
        ui.add(
            egui::DragValue::new(&mut self.suggest.width_sigmas)
                .range(0.25..=4.0)
                .speed(0.02)
                .suffix(" σ"),
        )
        .on_hover_text("Suggest: the tent's half width, in boundary widths σ");
        ui.add(
            egui::DragValue::new(&mut self.suggest.height)
                .range(0.05..=1.0)
                .speed(0.01)
                .prefix("α "),
        )
        .on_hover_text("Suggest: the opacity at each boundary's centre");
        if clicked {
            let nodes: Vec<OpacityNode> =
                voltf_core::tf::suggest::suggested_opacity(stats, width_sigmas * sigma, height)
                    .into_iter()
                    .map(|n| OpacityNode {
                        x: map.from_data(n.x),
                        ..n
                    })
                    .collect();
            doc.edit("suggest opacity from the boundaries", |p| {
                self.target.tf_mut(p).opacity = nodes;
                self.target.tf_mut(p).gaussians.clear();
            });
            self.selection = None;
        }
    }

    fn plot_interaction(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        doc: &mut Document,
        t: &PlotTransform1d,
        map: &PositionMap,
    ) {
        if response.drag_started_by(egui::PointerButton::Primary) {
            let origin = ui.input(|i| i.pointer.press_origin());
            let shift = ui.input(|i| i.modifiers.shift);
            let handle = origin.and_then(|p| hit_handle(self.target.tf(doc.preset()), t, map, p));
            self.drag = match handle {
                Some(h) if !shift => {
                    self.selection = Some(h.selection());
                    doc.begin_gesture(&h.description());
                    Some(PlotDrag::Handle(h))
                }
                _ => Some(PlotDrag::Pan),
            };
        } else if response.drag_started_by(egui::PointerButton::Middle) {
            self.drag = Some(PlotDrag::Pan);
        }
        if response.dragged()
            && let Some(PlotDrag::Handle(handle)) = self.drag
            && let Some(pointer) = response.interact_pointer_pos()
        {
            let value = map.from_data(t.value_at(pointer.x));
            let a = t.opacity_at(pointer.y);
            doc.edit_merging(&handle.description(), |p| {
                drag_handle(self.target.tf_mut(p), handle, value, a);
            });
        }
        if response.drag_stopped() {
            self.drag = None;
            doc.end_gesture();
        }
        if response.double_clicked() {
            self.view = None;
            return;
        }
        if response.clicked()
            && let Some(pointer) = response.interact_pointer_pos()
        {
            if let Some(handle) = hit_handle(self.target.tf(doc.preset()), t, map, pointer) {
                self.selection = Some(handle.selection());
            } else {
                let x = map.from_data(t.value_at(pointer.x));
                let a = t.opacity_at(pointer.y);
                let k = self
                    .target
                    .tf(doc.preset())
                    .opacity
                    .partition_point(|n| n.x <= x);
                doc.edit(&format!("add opacity node {k}"), |p| {
                    self.target
                        .tf_mut(p)
                        .opacity
                        .insert(k, OpacityNode::linear(x, a));
                });
                self.selection = Some(Selection1d::Opacity(k));
            }
        }
        if response.secondary_clicked()
            && let Some(pointer) = response.interact_pointer_pos()
            && let Some(handle) = hit_handle(self.target.tf(doc.preset()), t, map, pointer)
        {
            self.selection = Some(handle.selection());
        }
    }

    fn zoom_and_pan(&mut self, ui: &egui::Ui, response: &egui::Response, t: &PlotTransform1d) {
        let [lo, hi] = t.view;
        if response.dragged() && self.drag == Some(PlotDrag::Pan) {
            let dx = f64::from(response.drag_delta().x / t.rect.width()) * (hi - lo);
            if dx != 0.0 {
                self.view = Some([lo - dx, hi - dx]);
            }
        }
        if response.drag_stopped() {
            self.drag = None;
        }
        if !response.hovered() {
            return;
        }
        let scroll = ui.input_mut(|i| {
            let delta = i.smooth_scroll_delta.y;
            i.smooth_scroll_delta.y = 0.0;
            delta
        });
        let zoom = ui.input(egui::InputState::zoom_delta);
        let factor = f64::from((-scroll * 0.003).exp() / zoom);
        let Some(pointer) = response.hover_pos() else {
            return;
        };
        if (factor - 1.0).abs() > 1e-6 {
            let anchor = t.value_at(pointer.x);
            self.view = Some([
                anchor + (lo - anchor) * factor,
                anchor + (hi - anchor) * factor,
            ]);
        }
    }

    fn context_menu(&mut self, response: &egui::Response, doc: &mut Document) {
        let selection = self.selection;
        response.context_menu(|ui| {
            let Some(selection) = selection else {
                ui.label("Right-click a node or Gaussian to remove it");
                return;
            };
            let label = match selection {
                Selection1d::Opacity(k) => format!("Remove opacity node {k}"),
                Selection1d::Color(k) => format!("Remove colour stop {k}"),
                Selection1d::Gaussian(k) => format!("Remove Gaussian {k}"),
            };
            if ui.button(label).clicked() {
                self.delete_selection(doc);
                ui.close();
            }
        });
    }
}

/// The handle nearest to `pointer` within [`GRAB_RADIUS`]; opacity nodes win ties.
pub fn hit_handle(
    tf: &Tf1d,
    t: &PlotTransform1d,
    map: &PositionMap,
    pointer: Pos2,
) -> Option<Handle1d> {
    let nodes = tf
        .opacity
        .iter()
        .enumerate()
        .map(|(k, n)| (Handle1d::Opacity(k), t.point(map.to_data(n.x), n.a)));
    let peaks = tf.gaussians.iter().enumerate().map(|(k, g)| {
        (
            Handle1d::GaussianPeak(k),
            t.point(map.to_data(g.position), g.height),
        )
    });
    let widths = tf
        .gaussians
        .iter()
        .enumerate()
        .map(|(k, g)| (Handle1d::GaussianWidth(k), gaussian_width_point(g, t, map)));
    nodes
        .chain(peaks)
        .chain(widths)
        .map(|(h, p)| (h, p.distance(pointer)))
        .filter(|&(_, d)| d <= GRAB_RADIUS)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(h, _)| h)
}

/// Where the width handle of `g` is drawn: (position + width, height / 2).
pub fn gaussian_width_point(g: &Gaussian, t: &PlotTransform1d, map: &PositionMap) -> Pos2 {
    t.point(map.to_data(g.position + g.width), 0.5 * g.height)
}

/// Applies a drag of `handle` to (`value` in preset positions, opacity `a`). Opacity nodes stay
/// between their neighbours, so the node list stays sorted and indices stay valid.
pub fn drag_handle(tf: &mut Tf1d, handle: Handle1d, value: f64, a: f64) {
    match handle {
        Handle1d::Opacity(k) => {
            let lo = k
                .checked_sub(1)
                .and_then(|j| tf.opacity.get(j))
                .map(|n| n.x);
            let hi = tf.opacity.get(k + 1).map(|n| n.x);
            let Some(node) = tf.opacity.get_mut(k) else {
                return;
            };
            node.x = clamp_between(value, lo, hi);
            node.a = a.clamp(0.0, 1.0);
        }
        Handle1d::GaussianPeak(k) => {
            let Some(g) = tf.gaussians.get_mut(k) else {
                return;
            };
            g.position = value;
            g.height = a.clamp(0.0, 1.0);
        }
        Handle1d::GaussianWidth(k) => {
            let Some(g) = tf.gaussians.get_mut(k) else {
                return;
            };
            g.width = (value - g.position).abs();
        }
    }
}

/// `value` clamped to `[lo, hi]` where each bound is optional.
pub fn clamp_between(value: f64, lo: Option<f64>, hi: Option<f64>) -> f64 {
    let value = lo.map_or(value, |lo| value.max(lo));
    hi.map_or(value, |hi| value.min(hi))
}

fn paint_plot(
    ui: &egui::Ui,
    rect: Rect,
    t: &PlotTransform1d,
    preset: &Preset,
    map: &PositionMap,
    histogram: &Histogram1d,
    editor: &Tf1dEditor,
) {
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 2.0, visuals.extreme_bg_color);

    // Histogram bars.
    let heights: Vec<f64> = if editor.linear_histogram {
        let max = histogram.counts.iter().copied().max().unwrap_or(0).max(1) as f64;
        histogram.counts.iter().map(|&c| c as f64 / max).collect()
    } else {
        log_normalized(&histogram.counts)
            .into_iter()
            .map(f64::from)
            .collect()
    };
    let [h_lo, h_hi] = histogram.range;
    let bin_width = (h_hi - h_lo) / heights.len().max(1) as f64;
    let bar_color = visuals.weak_text_color().gamma_multiply(0.45);
    for (k, &h) in heights.iter().enumerate() {
        let x0 = t.screen_x(h_lo + bin_width * k as f64);
        let x1 = t.screen_x(h_lo + bin_width * (k + 1) as f64);
        if x1 < rect.left() || x0 > rect.right() || h <= 0.0 {
            continue;
        }
        let top = t.rect.bottom() - (h as f32) * t.rect.height();
        painter.rect_filled(
            Rect::from_min_max(pos2(x0, top), pos2(x1.max(x0 + 1.0), t.rect.bottom())),
            0.0,
            bar_color,
        );
    }

    // The TF, evaluated by core at every other screen column, filled with its colour.
    let tf = editor.target.tf(preset);
    let mut sampler = tf.sampler();
    let mut mesh = egui::Mesh::default();
    let mut curve = Vec::new();
    let columns = (rect.width() / 2.0).ceil().max(1.0) as usize;
    for c in 0..=columns {
        let sx = rect.left() + rect.width() * c as f32 / columns as f32;
        let rgba = sampler.rgba_at(map.from_data(t.value_at(sx)));
        let top = pos2(sx, t.screen_y(rgba[3]));
        curve.push(top);
        let color = color32([rgba[0], rgba[1], rgba[2]], 0.75);
        let base = mesh.vertices.len() as u32;
        mesh.colored_vertex(top, color);
        mesh.colored_vertex(pos2(sx, t.rect.bottom()), color);
        if c > 0 {
            mesh.add_triangle(base - 2, base - 1, base);
            mesh.add_triangle(base - 1, base, base + 1);
        }
    }
    painter.add(Shape::mesh(mesh));
    painter.add(Shape::line(
        curve,
        Stroke::new(1.5, visuals.strong_text_color()),
    ));

    // Iso-surface markers (the volume's).
    let iso: &[voltf_core::tf::IsoSurface] = if editor.target.is_volume(preset) {
        &preset.iso
    } else {
        &[]
    };
    for iso in iso {
        let x = t.screen_x(map.to_data(iso.value));
        let color = color32([iso.front[0], iso.front[1], iso.front[2]], 1.0);
        let stroke = Stroke::new(if iso.enabled { 1.5 } else { 0.5 }, color);
        painter.extend(Shape::dashed_line(
            &[pos2(x, rect.top()), pos2(x, rect.bottom())],
            stroke,
            4.0,
            3.0,
        ));
    }

    // Handles.
    let line = Stroke::new(1.0, visuals.strong_text_color());
    let handle_fill = visuals.widgets.inactive.bg_fill;
    let selected_fill = visuals.selection.bg_fill;
    for (k, n) in tf.opacity.iter().enumerate() {
        let fill = if editor.selection == Some(Selection1d::Opacity(k)) {
            selected_fill
        } else {
            handle_fill
        };
        painter.circle(t.point(map.to_data(n.x), n.a), 5.0, fill, line);
    }
    for (k, g) in tf.gaussians.iter().enumerate() {
        let fill = if editor.selection == Some(Selection1d::Gaussian(k)) {
            selected_fill
        } else {
            handle_fill
        };
        let peak = t.point(map.to_data(g.position), g.height);
        let side = gaussian_width_point(g, t, map);
        painter.line_segment([pos2(peak.x, side.y), side], Stroke::new(1.0, line.color));
        painter.rect(
            Rect::from_center_size(peak, vec2(9.0, 9.0)),
            0.0,
            fill,
            line,
            egui::StrokeKind::Middle,
        );
        painter.add(Shape::convex_polygon(
            vec![
                side + vec2(0.0, -5.0),
                side + vec2(5.0, 0.0),
                side + vec2(0.0, 5.0),
                side + vec2(-5.0, 0.0),
            ],
            fill,
            line,
        ));
    }
    painter.rect_stroke(
        rect,
        2.0,
        visuals.widgets.noninteractive.bg_stroke,
        egui::StrokeKind::Inside,
    );
}
