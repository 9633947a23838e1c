//! The 2D editor's axes (Engel & Ertl, EG 2002 STAR, §6): which field the vertical axis and the
//! third axis read (|∇f| or f″ along ∇f), and the selected widget's window on the third axis
//! (Kniss's 3D TF). Switching the vertical axis keeps each widget where it was in the plane
//! (its vertical coordinates mapped from the old axis's extent onto the new one's).

use voltf_core::histogram::Histogram2d;
use voltf_core::tf::two_d::{Axis, Widget2d, WidgetShape, Window};

use crate::gui::document::Document;

/// The fields the editor offers for the vertical and the third axis.
const CHOICES: [Axis; 2] = [Axis::GradientMagnitude, Axis::SecondDerivative];

/// The histograms the plane may show, one per vertical axis.
pub struct AxisHistograms<'a> {
    /// Value × |∇f|.
    pub gradient: &'a Histogram2d,
    /// Value × f″ along ∇f.
    pub second: &'a Histogram2d,
}

impl AxisHistograms<'_> {
    /// The histogram over (value, `axis`).
    pub fn of(&self, axis: Axis) -> &Histogram2d {
        match axis {
            Axis::SecondDerivative => self.second,
            _ => self.gradient,
        }
    }

    /// The extent of `axis` (its histogram's vertical range).
    pub fn range(&self, axis: Axis) -> [f64; 2] {
        self.of(axis).gradient_range
    }
}

/// The axis's name in the editor.
pub fn axis_name(axis: Axis) -> &'static str {
    match axis {
        Axis::GradientMagnitude => "gradient magnitude",
        Axis::SecondDerivative => "second derivative f'' along the gradient",
        Axis::Channel(_) => "another channel's value",
    }
}

/// The axis's unit.
pub fn axis_unit(axis: Axis) -> &'static str {
    match axis {
        Axis::GradientMagnitude => "data units per world unit",
        Axis::SecondDerivative => "data units per world unit squared",
        Axis::Channel(_) => "that channel's data units",
    }
}

/// The vertical- and third-axis choosers; a change is one undo step.
pub fn axes_ui(ui: &mut egui::Ui, doc: &mut Document, histograms: &AxisHistograms<'_>) {
    let (axis, third) = (doc.preset().tf2d.axis, doc.preset().tf2d.third);
    let (mut new_axis, mut new_third) = (axis, third);
    ui.horizontal_wrapped(|ui| {
        egui::ComboBox::from_label("vertical axis")
            .selected_text(axis_name(axis))
            .show_ui(ui, |ui| {
                for choice in CHOICES {
                    ui.selectable_value(&mut new_axis, choice, axis_name(choice));
                }
            })
            .response
            .on_hover_text("The field the plane's vertical axis and the widgets' heights read");
        egui::ComboBox::from_label("third axis")
            .selected_text(third.map_or("none", axis_name))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut new_third, None, "none");
                for choice in CHOICES.into_iter().filter(|&c| c != axis) {
                    ui.selectable_value(&mut new_third, Some(choice), axis_name(choice));
                }
            })
            .response
            .on_hover_text(
                "A field the widgets' windows select on (Kniss's 3D TF): a widget with a \
                 window colours only samples whose third field lies in it",
            );
    });
    if new_axis != axis {
        let (from, to) = (histograms.range(axis), histograms.range(new_axis));
        doc.edit(
            &format!("2D TF vertical axis: {}", axis_name(new_axis)),
            |p| {
                for widget in &mut p.tf2d.widgets {
                    remap_vertical(widget, from, to);
                }
                p.tf2d.axis = new_axis;
                // The third axis cannot be the vertical one: the two swap.
                if p.tf2d.third == Some(new_axis) {
                    p.tf2d.third = Some(axis);
                    for widget in &mut p.tf2d.widgets {
                        if let Some(window) = &mut widget.window {
                            window.range = window.range.map(|z| remap(z, to, from));
                        }
                    }
                }
            },
        );
    } else if new_third != third {
        let from = third.map(|a| histograms.range(a));
        let to = new_third.map(|a| histograms.range(a));
        let name = new_third.map_or("none", axis_name);
        doc.edit(&format!("2D TF third axis: {name}"), |p| {
            p.tf2d.third = new_third;
            for widget in &mut p.tf2d.widgets {
                match (from, to) {
                    (Some(from), Some(to)) => {
                        if let Some(window) = &mut widget.window {
                            window.range = window.range.map(|z| remap(z, from, to));
                        }
                    }
                    // Without a third axis a window is refused: they go (undo brings them back).
                    _ => widget.window = None,
                }
            }
        });
    }
}

/// The selected widget `k`'s window on the third axis: on or off, its range and soft edges.
pub fn window_ui(ui: &mut egui::Ui, doc: &mut Document, k: usize, histograms: &AxisHistograms<'_>) {
    let Some(third) = doc.preset().tf2d.third else {
        ui.weak("Pick a third axis above to window widgets on a third field.");
        return;
    };
    let Some(widget) = doc.preset().tf2d.widgets.get(k) else {
        return;
    };
    let [lo, hi] = histograms.range(third);
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let old = widget.window;
    let mut on = old.is_some();
    let mut window = old.unwrap_or(Window::new([lo + 0.25 * span, hi - 0.25 * span], 0.25));
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut on, format!("window on {}", axis_name(third)))
            .on_hover_text("Colour only the samples whose third field lies in the window");
        if on {
            let speed = span / 200.0;
            let [mut a, mut b] = window.range;
            ui.add(egui::DragValue::new(&mut a).speed(speed).prefix("from "))
                .on_hover_text(axis_unit(third));
            ui.add(egui::DragValue::new(&mut b).speed(speed).prefix("to "))
                .on_hover_text(axis_unit(third));
            window.range = [a.min(b), a.max(b)];
            let label = ui.label("softness");
            ui.add(egui::Slider::new(&mut window.softness, 0.0..=1.0).max_decimals(3))
                .labelled_by(label.id)
                .on_hover_text("Fraction of the half-window each soft edge takes; 0 is hard");
        }
    });
    let new = on.then_some(window);
    if new != old {
        doc.edit_merging(&format!("widget {k}: window"), |p| {
            if let Some(slot) = p.tf2d.widgets.get_mut(k) {
                slot.window = new;
            }
        });
    }
}

/// `y` on the extent `from` mapped to the same fraction of `to` (unchanged when `from` is
/// empty).
fn remap(y: f64, from: [f64; 2], to: [f64; 2]) -> f64 {
    let span = from[1] - from[0];
    if span > 0.0 && span.is_finite() {
        to[0] + (y - from[0]) / span * (to[1] - to[0])
    } else {
        y
    }
}

/// A widget's vertical coordinates mapped from the extent `from` onto `to` (its place in the
/// plane kept); a triangle stays above 0, as it must.
fn remap_vertical(widget: &mut Widget2d, from: [f64; 2], to: [f64; 2]) {
    let at = |y: f64| remap(y, from, to);
    let scale = if from[1] > from[0] {
        (to[1] - to[0]) / (from[1] - from[0])
    } else {
        1.0
    };
    match &mut widget.shape {
        WidgetShape::Triangle {
            gradient_top,
            gradient_bottom,
            ..
        } => {
            *gradient_top = at(*gradient_top).max(0.0);
            *gradient_bottom = at(*gradient_bottom).clamp(0.0, *gradient_top);
        }
        WidgetShape::Box { gradient, .. } => *gradient = gradient.map(at),
        WidgetShape::Ellipse { center, radii, .. } => {
            center[1] = at(center[1]);
            radii[1] = (radii[1] * scale).abs();
        }
        WidgetShape::Polygon { points } => {
            for p in points {
                p[1] = at(p[1]);
            }
        }
    }
}
