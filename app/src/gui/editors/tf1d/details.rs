//! The 1D editor's colour bar (colour stops: add, move, pick, remove) and the numbers of the
//! selected node, stop or Gaussian.

use std::ops::RangeInclusive;

use egui::{DragValue, Rect, Sense, Shape, Stroke, pos2, vec2};
use voltf_core::preset::Preset;
use voltf_core::tf::{ColorNode, ColorSpace, Tf1d};

use super::target::TfTarget;
use super::transform::{PlotTransform1d, PositionMap};
use super::{Selection1d, Tf1dEditor, clamp_between};
use crate::gui::document::Document;
use crate::gui::editors::shared::{GRAB_RADIUS, color_moved, color32};

/// Height of the colour bar, points.
const BAR_HEIGHT: f32 = 22.0;

/// The colour stop whose marker is within [`GRAB_RADIUS`] of screen x `pointer_x`, nearest first.
fn hit_color_stop(
    tf: &Tf1d,
    t: &PlotTransform1d,
    map: &PositionMap,
    pointer_x: f32,
) -> Option<usize> {
    tf.colors
        .iter()
        .enumerate()
        .map(|(k, n)| (k, (t.screen_x(map.to_data(n.x)) - pointer_x).abs()))
        .filter(|&(_, d)| d <= GRAB_RADIUS)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
}

impl Tf1dEditor {
    /// Draws the colour bar under the plot (same value axis) and handles its stops: click empty
    /// space to add a stop with the TF's colour there, drag a stop to move it between its
    /// neighbours, click one to select it for the colour picker, right-click to remove it.
    pub(super) fn color_bar_ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        t: &PlotTransform1d,
        map: &PositionMap,
    ) {
        let (rect, response) =
            ui.allocate_exact_size(vec2(t.rect.width(), BAR_HEIGHT), Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "colour bar"));
        self.color_bar = Some(rect);
        let response = response.on_hover_text(
            "Click: add a colour stop · drag a stop: move it · right-click a stop: remove it",
        );

        if response.drag_started() {
            let origin = ui.input(|i| i.pointer.press_origin());
            self.color_drag =
                origin.and_then(|p| hit_color_stop(self.target.tf(doc.preset()), t, map, p.x));
            if let Some(k) = self.color_drag {
                self.selection = Some(Selection1d::Color(k));
                doc.begin_gesture(&format!("move colour stop {k}"));
            }
        }
        if response.dragged()
            && let Some(k) = self.color_drag
            && let Some(pointer) = response.interact_pointer_pos()
        {
            let x = map.from_data(t.value_at(pointer.x));
            doc.edit_merging(&format!("move colour stop {k}"), |p| {
                let colors = &mut self.target.tf_mut(p).colors;
                let lo = k.checked_sub(1).and_then(|j| colors.get(j)).map(|n| n.x);
                let hi = colors.get(k + 1).map(|n| n.x);
                if let Some(node) = colors.get_mut(k) {
                    node.x = clamp_between(x, lo, hi);
                }
            });
        }
        if response.drag_stopped() {
            self.color_drag = None;
            doc.end_gesture();
        }
        if response.clicked()
            && let Some(pointer) = response.interact_pointer_pos()
        {
            if let Some(k) = hit_color_stop(self.target.tf(doc.preset()), t, map, pointer.x) {
                self.selection = Some(Selection1d::Color(k));
            } else {
                let x = map.from_data(t.value_at(pointer.x));
                let rgb = self.target.tf(doc.preset()).color_at(x);
                let k = self
                    .target
                    .tf(doc.preset())
                    .colors
                    .partition_point(|n| n.x <= x);
                doc.edit(&format!("add colour stop {k}"), |p| {
                    self.target.tf_mut(p).colors.insert(k, ColorNode { x, rgb });
                });
                self.selection = Some(Selection1d::Color(k));
            }
        }
        if response.secondary_clicked()
            && let Some(pointer) = response.interact_pointer_pos()
            && let Some(k) = hit_color_stop(self.target.tf(doc.preset()), t, map, pointer.x)
        {
            self.selection = Some(Selection1d::Color(k));
        }
        response.context_menu(|ui| {
            if let Some(Selection1d::Color(k)) = self.selection {
                if ui.button(format!("Remove colour stop {k}")).clicked() {
                    self.delete_selection(doc);
                    ui.close();
                }
            } else {
                ui.label("Right-click a colour stop to remove it");
            }
        });

        paint_color_bar(
            ui,
            rect,
            t,
            self.target.tf(doc.preset()),
            map,
            self.selection,
        );
    }
}

fn paint_color_bar(
    ui: &egui::Ui,
    rect: Rect,
    t: &PlotTransform1d,
    tf: &Tf1d,
    map: &PositionMap,
    selection: Option<Selection1d>,
) {
    let painter = ui.painter_at(rect.expand(1.0));
    let bar = Rect::from_min_max(rect.min, pos2(rect.right(), rect.bottom() - 7.0));
    let mut mesh = egui::Mesh::default();
    let columns = (rect.width() / 2.0).ceil().max(1.0) as usize;
    let mut sampler = tf.sampler();
    for c in 0..=columns {
        let sx = rect.left() + rect.width() * c as f32 / columns as f32;
        let color = color32(sampler.color_at(map.from_data(t.value_at(sx))), 1.0);
        let base = mesh.vertices.len() as u32;
        mesh.colored_vertex(pos2(sx, bar.top()), color);
        mesh.colored_vertex(pos2(sx, bar.bottom()), color);
        if c > 0 {
            mesh.add_triangle(base - 2, base - 1, base);
            mesh.add_triangle(base - 1, base, base + 1);
        }
    }
    painter.add(Shape::mesh(mesh));
    let visuals = ui.visuals();
    let line = Stroke::new(1.0, visuals.strong_text_color());
    // Sampled colour maps have hundreds of stops: mark them thinly, and the selected one fully.
    let many = tf.colors.len() > 32;
    for (k, n) in tf.colors.iter().enumerate() {
        let x = t.screen_x(map.to_data(n.x));
        if x < rect.left() - 5.0 || x > rect.right() + 5.0 {
            continue;
        }
        let selected = selection == Some(Selection1d::Color(k));
        if many && !selected {
            painter.line_segment(
                [pos2(x, bar.bottom()), pos2(x, rect.bottom() - 3.0)],
                Stroke::new(0.5, line.color),
            );
            continue;
        }
        let fill = if selected {
            visuals.selection.bg_fill
        } else {
            color32(n.rgb, 1.0)
        };
        painter.add(Shape::convex_polygon(
            vec![
                pos2(x, bar.bottom() - 2.0),
                pos2(x + 5.0, rect.bottom()),
                pos2(x - 5.0, rect.bottom()),
            ],
            fill,
            line,
        ));
    }
    painter.rect_stroke(
        bar,
        0.0,
        visuals.widgets.noninteractive.bg_stroke,
        egui::StrokeKind::Inside,
    );
}

impl Tf1dEditor {
    /// The numbers of the selected item: position, opacity, midpoint, sharpness of a node; position
    /// and colour of a stop; position, height, width and biases of a Gaussian. Each change is an
    /// edit of the document; dragging a number is one step.
    pub(super) fn selection_ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        map: &PositionMap,
    ) {
        let target = self.target;
        let span = (map.domain[1] - map.domain[0]).abs().max(f64::MIN_POSITIVE);
        let speed = map.length_from_data(span) / 500.0;
        let Some(selection) = self.selection else {
            ui.weak("Click the plot to add an opacity node, or select a node, stop or Gaussian.");
            return;
        };
        let mut remove = false;
        egui::Grid::new("tf1d_selection")
            .num_columns(2)
            .show(ui, |ui| match selection {
                Selection1d::Opacity(k) => {
                    let tf = target.tf(doc.preset());
                    let Some(&node) = tf.opacity.get(k) else {
                        return;
                    };
                    let span = between_neighbours(k, |j| tf.opacity.get(j).map(|n| n.x));
                    remove = header_row(
                        ui,
                        format!("Opacity node {k}"),
                        "Remove this node (Delete)",
                    );
                    let mut n = node;
                    number_row(
                        ui,
                        "x",
                        "Data value of the node (between its neighbours)",
                        &mut n.x,
                        speed,
                        span,
                    );
                    number_row(
                        ui,
                        "opacity",
                        "Opacity per unit distance, 0 to 1",
                        &mut n.a,
                        0.005,
                        0.0..=1.0,
                    );
                    number_row(
                        ui,
                        "midpoint",
                        "Where the curve to the next node reaches the mean opacity",
                        &mut n.midpoint,
                        0.005,
                        0.0..=1.0,
                    );
                    number_row(
                        ui,
                        "sharpness",
                        "0: linear to the next node; towards 1 flat at the nodes and steep at the midpoint (VTK 9.7)",
                        &mut n.sharpness,
                        0.005,
                        0.0..=1.0,
                    );
                    write_back(doc, &format!("opacity node {k}: numbers"), node, n, |p| {
                        target.tf_mut(p).opacity.get_mut(k)
                    });
                }
                Selection1d::Color(k) => {
                    let tf = target.tf(doc.preset());
                    let Some(&node) = tf.colors.get(k) else {
                        return;
                    };
                    let span = between_neighbours(k, |j| tf.colors.get(j).map(|n| n.x));
                    remove = header_row(
                        ui,
                        format!("Colour stop {k}"),
                        "Remove this stop (Delete)",
                    );
                    let mut n = node;
                    number_row(
                        ui,
                        "x",
                        "Data value of the stop (between its neighbours)",
                        &mut n.x,
                        speed,
                        span,
                    );
                    ui.label("colour");
                    let mut rgb = n.rgb.map(|c| c as f32);
                    let picked = egui::color_picker::color_edit_button_rgb(ui, &mut rgb);
                    picked.widget_info(|| {
                        egui::WidgetInfo::labeled(
                            egui::Role::Button,
                            true,
                            format!("colour stop {k} colour"),
                        )
                    });
                    // Only a changed picker writes back: the f32 round trip must not edit the stop.
                    if picked.on_hover_text("Pick the stop's colour").changed()
                        && color_moved(&n.rgb, &rgb)
                    {
                        n.rgb = rgb.map(f64::from);
                    }
                    ui.end_row();
                    ui.label("interpolation");
                    color_space_ui(ui, doc, target);
                    ui.end_row();
                    write_back(doc, &format!("colour stop {k}: colour"), node, n, |p| {
                        target.tf_mut(p).colors.get_mut(k)
                    });
                }
                Selection1d::Gaussian(k) => {
                    let Some(&g0) = target.tf(doc.preset()).gaussians.get(k) else {
                        return;
                    };
                    remove = header_row(
                        ui,
                        format!("Gaussian {k}"),
                        "Remove this Gaussian (Delete)",
                    );
                    let mut g = g0;
                    let any = f64::NEG_INFINITY..=f64::INFINITY;
                    number_row(
                        ui,
                        "centre",
                        "Data value of the peak",
                        &mut g.position,
                        speed,
                        any,
                    );
                    number_row(
                        ui,
                        "height",
                        "Opacity at the peak, 0 to 1",
                        &mut g.height,
                        0.005,
                        0.0..=1.0,
                    );
                    number_row(
                        ui,
                        "width",
                        "Half-width: zero opacity beyond centre ± width",
                        &mut g.width,
                        speed,
                        0.0..=f64::INFINITY,
                    );
                    number_row(
                        ui,
                        "x bias",
                        "Skews the bump sideways, -1 to 1",
                        &mut g.x_bias,
                        0.005,
                        -1.0..=1.0,
                    );
                    number_row(
                        ui,
                        "y bias",
                        "Flattens (> 0) or sharpens the top, 0 to 2",
                        &mut g.y_bias,
                        0.005,
                        0.0..=2.0,
                    );
                    write_back(doc, &format!("Gaussian {k}: numbers"), g0, g, |p| {
                        target.tf_mut(p).gaussians.get_mut(k)
                    });
                }
            });
        if remove {
            self.delete_selection(doc);
        }
    }
}

/// The colour interpolation space of the TF (shown with a selected colour stop).
fn color_space_ui(ui: &mut egui::Ui, doc: &mut Document, target: TfTarget) {
    let space = target.tf(doc.preset()).color_space;
    egui::ComboBox::from_id_salt("tf1d_color_space")
        .selected_text(format!("{} colours", space.label()))
        .show_ui(ui, |ui| {
            for candidate in ColorSpace::ALL {
                if ui
                    .selectable_label(candidate == space, candidate.label())
                    .clicked()
                {
                    doc.edit(&format!("colour space {}", candidate.label()), |p| {
                        target.tf_mut(p).color_space = candidate;
                    });
                }
            }
        })
        .response
        .on_hover_text("The space colours are interpolated in between the stops");
}

/// The selection grid's first row: the item's `title` and a Remove button hovering `hover`;
/// true when the button was clicked.
fn header_row(ui: &mut egui::Ui, title: String, hover: &str) -> bool {
    ui.strong(title);
    let clicked = ui.button("Remove").on_hover_text(hover).clicked();
    ui.end_row();
    clicked
}

/// The x range node `k` may take between its neighbours (`x_of(j)`: node j's x, `None` past
/// either end, which leaves that side open).
fn between_neighbours(k: usize, x_of: impl Fn(usize) -> Option<f64>) -> RangeInclusive<f64> {
    let lo = k
        .checked_sub(1)
        .and_then(&x_of)
        .unwrap_or(f64::NEG_INFINITY);
    let hi = x_of(k + 1).unwrap_or(f64::INFINITY);
    lo..=hi
}

/// After the rows: `new` (the edited copy of `old`) over the item `slot` finds, as the merging
/// edit `description`, when the rows changed it.
fn write_back<T: Copy + PartialEq>(
    doc: &mut Document,
    description: &str,
    old: T,
    new: T,
    slot: impl FnOnce(&mut Preset) -> Option<&mut T>,
) {
    if new != old {
        doc.edit_merging(description, |p| {
            if let Some(slot) = slot(p) {
                *slot = new;
            }
        });
    }
}

/// A row of the selection grid: `label` and a number dragged at `speed` within `range`, both
/// hovering `tooltip`.
fn number_row(
    ui: &mut egui::Ui,
    label: &str,
    tooltip: &str,
    value: &mut f64,
    speed: f64,
    range: RangeInclusive<f64>,
) {
    let label = ui.label(label).on_hover_text(tooltip);
    ui.add(
        DragValue::new(value)
            .speed(speed)
            .range(range)
            .max_decimals(6),
    )
    .labelled_by(label.id)
    .on_hover_text(tooltip);
    ui.end_row();
}
