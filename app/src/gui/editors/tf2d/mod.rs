//! The 2D TF editor over the value × |∇| histogram (or value × f″ along ∇f, or for a channel of
//! a multi-channel image value × another channel's value: the vertical axis the TF names), of
//! the volume's 2D TF or the selected channel's: a toolbar that adds triangle, box, ellipse and polygon widgets; select, move,
//! resize and rotate them with their handles; colour, opacity, softness and third-axis window
//! (Kniss's 3D TF) of the selected one; the rasterized 2D TF drawn over the histogram.
//!
//! All geometry is core's ([`voltf_core::tf::two_d`]): hit-testing, handles, drags and
//! outlines are pure functions of the widget and the domain; this file maps screen points to
//! data coordinates, forwards drags to the document and draws what core returns.

use egui::{Pos2, Sense, vec2};
use voltf_core::histogram::Histogram2d;
use voltf_core::histogram::boundary::BoundaryStats;
use voltf_core::preset::{Positions, Preset};
use voltf_core::tf::two_d::{Domain2d, Hit, HitTarget, Widget2d};

pub mod overlay;
mod paint;
pub mod transform;

use paint::Tf2dTextures;
pub use transform::PlotTransform2d;

mod axes;

pub use axes::AxisHistograms;

use super::shared::color_moved;
use super::tf1d::target::TfTarget;
use crate::gui::document::Document;

/// Smallest height of the plot, points.
const PLOT_HEIGHT: f32 = 260.0;
/// Height the toolbar, the axis line and the selected widget's properties take beside the plot
/// in a pane, points: the plot takes the rest of the pane.
const BESIDE_PLOT_HEIGHT: f32 = 240.0;

/// The shapes the toolbar creates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewShape {
    /// Kniss's boundary triangle.
    Triangle,
    /// An axis-aligned box.
    Box,
    /// An ellipse.
    Ellipse,
    /// A polygon (a pentagon to start with; drag its vertices).
    Polygon,
}

impl NewShape {
    /// Every shape, in toolbar order.
    pub const ALL: [Self; 4] = [Self::Triangle, Self::Box, Self::Ellipse, Self::Polygon];

    /// The toolbar label.
    pub fn label(self) -> &'static str {
        match self {
            Self::Triangle => "+ Triangle",
            Self::Box => "+ Box",
            Self::Ellipse => "+ Ellipse",
            Self::Polygon => "+ Polygon",
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Triangle => "triangle",
            Self::Box => "box",
            Self::Ellipse => "ellipse",
            Self::Polygon => "polygon",
        }
    }

    /// The new widget, placed at the middle of `domain` and sized as a fraction of it.
    pub fn widget(self, domain: &Domain2d) -> Widget2d {
        let [v_lo, v_hi] = domain.value;
        let [g_lo, g_hi] = domain.gradient;
        let (dv, dg) = (v_hi - v_lo, g_hi - g_lo);
        let (vc, gc) = (v_lo + 0.5 * dv, g_lo + 0.5 * dg);
        match self {
            Self::Triangle => Widget2d::triangle(vc, g_lo + 0.6 * dg, 0.1 * dv),
            Self::Box => Widget2d::boxed(
                [vc - 0.1 * dv, vc + 0.1 * dv],
                [gc - 0.15 * dg, gc + 0.15 * dg],
            ),
            Self::Ellipse => Widget2d::ellipse([vc, gc], [0.12 * dv, 0.15 * dg], 0.0),
            Self::Polygon => {
                let points = (0..5)
                    .map(|k| {
                        let angle = std::f64::consts::TAU * f64::from(k) / 5.0
                            + std::f64::consts::FRAC_PI_2;
                        [vc + 0.12 * dv * angle.cos(), gc + 0.18 * dg * angle.sin()]
                    })
                    .collect();
                Widget2d::polygon(points)
            }
        }
    }
}

/// The 2D editor's own state; the widgets live in the document.
#[derive(Default)]
pub struct Tf2dEditor {
    /// The selected widget.
    pub selection: Option<usize>,
    drag: Option<(Hit, [f64; 2])>,
    /// The vertices of a polygon being drawn by clicks (data coordinates); `None` when not
    /// drawing.
    pub drawing: Option<Vec<[f64; 2]>>,
    transform: Option<PlotTransform2d>,
    textures: Tf2dTextures,
    /// The height of the pane the editor fills, points (the plot grows with it).
    pub pane_height: Option<f32>,
    /// The viewport's probe at (value, |∇|), data units, drawn as a cross (set by the
    /// workbench each frame).
    pub probe_point: Option<[f64; 2]>,
    /// The TF edited (the volume's or a channel's; the 1D editor's target, set each frame).
    target: TfTarget,
}

/// The plane the editor shows for `preset` over `histogram`: the preset's value domain (the
/// unit interval for relative presets) × the histogram's gradient range.
pub fn editor_domain(preset: &Preset, histogram: &Histogram2d) -> Domain2d {
    target_domain(preset, TfTarget::Volume, histogram)
}

/// [`editor_domain`] for the TF `target` names: a channel's own value domain.
fn target_domain(preset: &Preset, target: TfTarget, histogram: &Histogram2d) -> Domain2d {
    let map = target.position_map(preset, histogram.value_range);
    let value = if map.relative { [0.0, 1.0] } else { map.domain };
    Domain2d::new(value, histogram.gradient_range)
}

impl Tf2dEditor {
    /// "Suggest widgets": one triangle per boundary the statistics show, in distinct colours,
    /// replacing the widgets, as one undo step.
    fn suggest_ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        stats: &BoundaryStats,
        histogram: &Histogram2d,
    ) {
        let sigma = stats.blur_sigma();
        let clicked = ui
            .add_enabled(sigma > 0.0, egui::Button::new("Suggest widgets"))
            .on_hover_text(
                "One triangle per strong boundary the data shows (Kindlmann & Durkin): apex at \
                 the boundary's centre value, sized to its arc in the 2D histogram (about σ \
                 each side of the centre, above the materials' noise); replaces the widgets",
            )
            .on_disabled_hover_text("The volume has no gradient, so no boundary to suggest")
            .clicked();
        if !clicked {
            return;
        }
        let found = voltf_core::tf::suggest::boundaries(stats, sigma, super::tf1d::SUGGEST_HEIGHT);
        let mut widgets =
            voltf_core::tf::suggest::suggested_widgets(&found, super::tf1d::SUGGEST_HEIGHT);
        // A relative preset places widgets on [0, 1] over its domain.
        let preset = doc.preset();
        if preset.positions == Positions::Relative {
            let [lo, hi] = preset.domain(histogram.value_range);
            let span = (hi - lo).max(f64::MIN_POSITIVE);
            for w in &mut widgets {
                if let voltf_core::tf::WidgetShape::Triangle {
                    value, half_width, ..
                } = &mut w.shape
                {
                    *value = (*value - lo) / span;
                    *half_width /= span;
                }
            }
        }
        doc.edit(
            &format!("suggest {} boundary widgets", widgets.len()),
            |p| p.tf2d.widgets = widgets,
        );
        self.selection = None;
    }

    /// The plot transform as last drawn.
    pub fn transform(&self) -> Option<PlotTransform2d> {
        self.transform
    }

    /// Draws the editor of `target`'s 2D TF in `doc` over the histogram of its vertical axis
    /// in `histograms`; `boundary` offers "Suggest widgets" (the volume's TF only).
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        target: TfTarget,
        histograms: &AxisHistograms<'_>,
        boundary: Option<&BoundaryStats>,
    ) {
        if self.target != target {
            self.target = target;
            self.selection = None;
            self.drawing = None;
        }
        target.header_ui(ui, doc.preset());
        axes::axes_ui(ui, doc, target, histograms);
        let plane = histograms.plane(target.tf2d(doc.preset()).axis);
        let histogram = &plane;
        if self
            .selection
            .is_some_and(|k| k >= target.tf2d(doc.preset()).widgets.len())
        {
            self.selection = None;
        }
        let domain = target_domain(doc.preset(), target, histogram);
        ui.horizontal_wrapped(|ui| {
            for shape in NewShape::ALL {
                if ui
                    .button(shape.label())
                    .on_hover_text(format!(
                        "Add a {} widget in the middle of the plane",
                        shape.name()
                    ))
                    .clicked()
                {
                    let k = target.tf2d(doc.preset()).widgets.len();
                    let widget = shape.widget(&domain);
                    doc.edit(&format!("add {} widget", shape.name()), |p| {
                        target.tf2d_mut(p).widgets.push(widget);
                    });
                    self.selection = Some(k);
                }
            }
            self.drawing_toolbar_ui(ui, doc);
            if let Some(stats) = boundary.filter(|_| target.is_volume(doc.preset())) {
                self.suggest_ui(ui, doc, stats, histogram);
            }
        });
        let width = ui.available_width().max(120.0);
        let height = self
            .pane_height
            .map_or(PLOT_HEIGHT, |h| (h - BESIDE_PLOT_HEIGHT).max(PLOT_HEIGHT));
        let (rect, response) = ui.allocate_exact_size(vec2(width, height), Sense::click_and_drag());
        response.widget_info(|| {
            egui::WidgetInfo::labeled(egui::Role::Canvas, true, "2D transfer function plot")
        });
        let transform = PlotTransform2d { rect, domain };
        self.transform = Some(transform);
        self.interaction(ui, &response, doc, &transform);
        let response = response.on_hover_text(
            "Drag a widget to move it, a handle to resize or rotate it · click to select · \
             right-click or Delete to remove",
        );
        let selection = self.selection;
        response.context_menu(|ui| {
            if let Some(k) = selection {
                if ui.button(format!("Remove widget {k}")).clicked() {
                    self.delete_selection(doc);
                    ui.close();
                }
            } else {
                ui.label("Right-click a widget to remove it");
            }
        });
        let drawing = self.drawing.clone();
        paint::plot_ui(
            ui,
            &transform,
            target.tf2d(doc.preset()),
            doc.preset().positions == Positions::Relative,
            (doc.generation(), target.channel(doc.preset())),
            histogram,
            self.selection,
            &mut self.textures,
        );
        if let Some([value, gradient]) = self.probe_point.filter(|_| target.is_volume(doc.preset()))
        {
            let map = crate::gui::editors::tf1d::transform::PositionMap::new(
                doc.preset(),
                histogram.value_range,
            );
            overlay::probe_cross_ui(
                &ui.painter_at(rect),
                &transform,
                [map.from_data(value), gradient],
            );
        }
        if let Some(points) = drawing {
            let painter = ui.painter_at(rect);
            let screen: Vec<Pos2> = points.iter().map(|&p| transform.screen(p)).collect();
            let stroke = egui::Stroke::new(1.5, egui::Color32::from_rgb(120, 220, 120));
            painter.add(egui::Shape::line(screen.clone(), stroke));
            for p in screen {
                painter.circle_filled(p, 3.5, stroke.color);
            }
        }
        let axis = target.tf2d(doc.preset()).axis;
        ui.label(format!(
            "value [{:.4}, {:.4}] to the right · {} [{:.4}, {:.4}] up ({})",
            domain.value[0],
            domain.value[1],
            axes::axis_name(axis),
            domain.gradient[0],
            domain.gradient[1],
            axes::axis_unit(axis),
        ));
        if let Some(status) = &histograms.status {
            ui.weak(status);
        }
        self.properties_ui(ui, doc);
        if let Some(k) = self.selection {
            axes::window_ui(ui, doc, target, k, histograms);
        }
    }

    /// Removes the selected widget; `false` when none was selected.
    pub fn delete_selection(&mut self, doc: &mut Document) -> bool {
        let Some(k) = self.selection.take() else {
            return false;
        };
        let target = self.target;
        doc.edit(&format!("remove widget {k}"), |p| {
            let widgets = &mut target.tf2d_mut(p).widgets;
            if k < widgets.len() {
                widgets.remove(k);
            }
        });
        true
    }

    fn drawing_toolbar_ui(&mut self, ui: &mut egui::Ui, doc: &mut Document) {
        let Some(points) = &self.drawing else {
            if ui
                .button("Draw polygon")
                .on_hover_text("Click vertices on the plot, then Finish (or Enter); Escape cancels")
                .clicked()
            {
                self.drawing = Some(Vec::new());
                self.selection = None;
            }
            return;
        };
        let count = points.len();
        ui.label(format!("{count} vertices"));
        let finish = ui
            .add_enabled(count >= 3, egui::Button::new("Finish"))
            .on_hover_text("Close the polygon (at least 3 vertices)")
            .clicked()
            || (count >= 3 && ui.input(|i| i.key_pressed(egui::Key::Enter)));
        let cancel = ui
            .button("Cancel")
            .on_hover_text("Stop drawing (Escape)")
            .clicked()
            || ui.input(|i| i.key_pressed(egui::Key::Escape));
        if finish && let Some(points) = self.drawing.take() {
            let target = self.target;
            let k = target.tf2d(doc.preset()).widgets.len();
            doc.edit("draw polygon widget", |p| {
                target.tf2d_mut(p).widgets.push(Widget2d::polygon(points));
            });
            self.selection = Some(k);
        } else if cancel {
            self.drawing = None;
        }
    }

    fn interaction(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        doc: &mut Document,
        t: &PlotTransform2d,
    ) {
        if let Some(points) = &mut self.drawing {
            if response.clicked()
                && let Some(pointer) = response.interact_pointer_pos()
            {
                points.push(t.data(pointer));
            }
            return;
        }
        let target = self.target;
        let hit_at = |doc: &Document, s: Pos2| {
            target
                .tf2d(doc.preset())
                .hit_test(t.data(s), &t.domain, t.tolerance_normalized())
        };
        if response.drag_started_by(egui::PointerButton::Primary)
            && let Some(origin) = ui.input(|i| i.pointer.press_origin())
        {
            self.drag = hit_at(doc, origin).map(|hit| (hit, t.data(origin)));
            if let Some((hit, _)) = self.drag {
                self.selection = Some(hit.widget);
                doc.begin_gesture(&drag_description(hit));
            }
        }
        if response.dragged()
            && let Some((hit, last)) = self.drag
            && let Some(pointer) = response.interact_pointer_pos()
        {
            let now = t.data(pointer);
            let domain = t.domain;
            doc.edit_merging(&drag_description(hit), |p| {
                if let Some(widget) = target.tf2d_mut(p).widgets.get_mut(hit.widget) {
                    widget.drag(hit.target, last, now, &domain);
                }
            });
            self.drag = Some((hit, now));
        }
        if response.drag_stopped() {
            self.drag = None;
            doc.end_gesture();
        }
        if (response.clicked() || response.secondary_clicked())
            && let Some(pointer) = response.interact_pointer_pos()
        {
            self.selection = hit_at(doc, pointer).map(|hit| hit.widget);
        }
    }

    #[allow(
        clippy::float_cmp,
        reason = "which field an edit changed: exact inequality is the question"
    )]
    fn properties_ui(&mut self, ui: &mut egui::Ui, doc: &mut Document) {
        let Some(k) = self.selection else {
            ui.weak("Add a widget with the toolbar, or click one to select it.");
            return;
        };
        let target = self.target;
        let Some(widget) = target.tf2d(doc.preset()).widgets.get(k).cloned() else {
            return;
        };
        let mut edited = widget.clone();
        let mut remove = false;
        egui::Grid::new("tf2d_properties")
            .num_columns(2)
            .show(ui, |ui| {
                ui.strong(format!("Widget {k}: {}", shape_name(&widget)));
                remove = ui
                    .button("Remove")
                    .on_hover_text("Remove this widget (Delete)")
                    .clicked();
                ui.end_row();
                ui.label("colour");
                let mut rgb = widget.color.map(|c| c as f32);
                let picked = egui::color_picker::color_edit_button_rgb(ui, &mut rgb);
                picked.widget_info(|| {
                    egui::WidgetInfo::labeled(
                        egui::Role::Button,
                        true,
                        format!("widget {k} colour"),
                    )
                });
                if picked.on_hover_text("The widget's colour").changed()
                    && color_moved(&widget.color, &rgb)
                {
                    edited.color = rgb.map(f64::from);
                }
                ui.end_row();
                let label = ui.label("opacity");
                ui.add(egui::Slider::new(&mut edited.opacity, 0.0..=1.0).max_decimals(3))
                    .labelled_by(label.id)
                    .on_hover_text("Peak opacity inside the widget");
                ui.end_row();
                let label = ui.label("softness");
                ui.add(egui::Slider::new(&mut edited.softness, 0.0..=1.0).max_decimals(3))
                    .labelled_by(label.id)
                    .on_hover_text(
                        "Fraction of the shape taken by the soft edge; 0 is a hard edge",
                    );
                ui.end_row();
            });
        if remove {
            self.delete_selection(doc);
            return;
        }
        if edited != widget {
            let what = if edited.color != widget.color {
                "colour"
            } else if edited.opacity != widget.opacity {
                "opacity"
            } else {
                "softness"
            };
            doc.edit_merging(&format!("widget {k}: {what}"), |p| {
                if let Some(slot) = target.tf2d_mut(p).widgets.get_mut(k) {
                    *slot = edited;
                }
            });
        }
    }
}

fn drag_description(hit: Hit) -> String {
    match hit.target {
        HitTarget::Body => format!("move widget {}", hit.widget),
        HitTarget::Handle(_) => format!("reshape widget {}", hit.widget),
    }
}

fn shape_name(widget: &Widget2d) -> &'static str {
    use voltf_core::tf::WidgetShape;
    match widget.shape {
        WidgetShape::Triangle { .. } => "triangle",
        WidgetShape::Box { .. } => "box",
        WidgetShape::Ellipse { .. } => "ellipse",
        WidgetShape::Polygon { .. } => "polygon",
    }
}
