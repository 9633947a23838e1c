//! The 2D editor's axes (Engel & Ertl, EG 2002 STAR, §6): which field the vertical axis and the
//! third axis read (|∇f|, f″ along ∇f, or — for a channel of a multi-channel image — another
//! channel's value, ParaView's 2D TF over two arrays), and the selected widget's window on the
//! third axis (Kniss's 3D TF). Switching the vertical axis keeps each widget where it was in
//! the plane (its vertical coordinates mapped from the old axis's extent onto the new one's).

use voltf_core::histogram::Histogram2d;
use voltf_core::tf::two_d::{Axis, Widget2d, WidgetShape, Window};

use crate::gui::document::Document;
use crate::gui::editors::tf1d::target::TfTarget;

/// The fields the editor offers for every TF's vertical and third axis.
const FIELDS: [Axis; 2] = [Axis::GradientMagnitude, Axis::SecondDerivative];

/// The planes the editor may show for the TF it edits: one histogram per vertical axis where
/// it is known, and every axis's extent.
pub struct AxisHistograms<'a> {
    /// Value × |∇f|, once computed.
    pub gradient: Option<&'a Histogram2d>,
    /// Value × f″ along ∇f, once computed.
    pub second: Option<&'a Histogram2d>,
    /// For a channel: every other channel c with the joint histogram (value, c's value), once
    /// computed, and c's value range.
    pub channels: Vec<(usize, Option<&'a Histogram2d>, [f64; 2])>,
    /// The extents of |∇f| and f″ where their histograms are not known yet.
    pub gradient_range: [f64; 2],
    /// See `gradient_range`.
    pub second_range: [f64; 2],
    /// The data range of the edited field's values (the value axis).
    pub value_range: [f64; 2],
    /// Why a plane has no histogram yet (its progress), shown under the plot.
    pub status: Option<String>,
}

impl<'a> AxisHistograms<'a> {
    /// The planes of a one-channel volume (or of a multi-channel image's channel 0 without a
    /// channel list): its value × |∇f| and value × f″ histograms.
    pub fn of_volume(gradient: &'a Histogram2d, second: &'a Histogram2d) -> Self {
        Self {
            gradient: Some(gradient),
            second: Some(second),
            channels: Vec::new(),
            gradient_range: gradient.gradient_range,
            second_range: second.gradient_range,
            value_range: gradient.value_range,
            status: None,
        }
    }

    /// The histogram over (value, `axis`), when known.
    pub fn of(&self, axis: Axis) -> Option<&Histogram2d> {
        match axis {
            Axis::GradientMagnitude => self.gradient,
            Axis::SecondDerivative => self.second,
            Axis::Channel(c) => self.channels.iter().find(|e| e.0 == c).and_then(|e| e.1),
        }
    }

    /// The extent of `axis`: its histogram's vertical range, else the field's extent.
    pub fn range(&self, axis: Axis) -> [f64; 2] {
        if let Some(h) = self.of(axis) {
            return h.gradient_range;
        }
        match axis {
            Axis::GradientMagnitude => self.gradient_range,
            Axis::SecondDerivative => self.second_range,
            Axis::Channel(c) => self
                .channels
                .iter()
                .find(|e| e.0 == c)
                .map_or([0.0, 1.0], |e| e.2),
        }
    }

    /// The axes the vertical (and the third) axis may read.
    fn choices(&self) -> Vec<Axis> {
        FIELDS
            .into_iter()
            .chain(self.channels.iter().map(|e| Axis::Channel(e.0)))
            .collect()
    }

    /// The plane over (value, `axis`): its histogram, or an empty one over the axes' extents
    /// while it is computed.
    pub fn plane(&self, axis: Axis) -> Histogram2d {
        self.of(axis).cloned().unwrap_or_else(|| Histogram2d {
            value_range: self.value_range,
            gradient_range: self.range(axis),
            value_bins: 1,
            gradient_bins: 1,
            counts: vec![0],
        })
    }
}

/// The axis's name in the editor.
pub fn axis_name(axis: Axis) -> String {
    match axis {
        Axis::GradientMagnitude => "gradient magnitude".to_owned(),
        Axis::SecondDerivative => "second derivative f'' along the gradient".to_owned(),
        Axis::Channel(c) => format!("channel {c}'s value"),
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
pub fn axes_ui(
    ui: &mut egui::Ui,
    doc: &mut Document,
    target: TfTarget,
    histograms: &AxisHistograms<'_>,
) {
    let tf = target.tf2d(doc.preset());
    let (axis, third) = (tf.axis, tf.third);
    let (mut new_axis, mut new_third) = (axis, third);
    ui.horizontal_wrapped(|ui| {
        egui::ComboBox::from_label("vertical axis")
            .selected_text(axis_name(axis))
            .show_ui(ui, |ui| {
                for choice in histograms.choices() {
                    ui.selectable_value(&mut new_axis, choice, axis_name(choice));
                }
            })
            .response
            .on_hover_text("The field the plane's vertical axis and the widgets' heights read");
        egui::ComboBox::from_label("third axis")
            .selected_text(third.map_or_else(|| "none".to_owned(), axis_name))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut new_third, None, "none");
                for choice in histograms.choices().into_iter().filter(|&c| c != axis) {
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
                let tf = target.tf2d_mut(p);
                for widget in &mut tf.widgets {
                    remap_vertical(widget, from, to);
                }
                tf.axis = new_axis;
                // The third axis cannot be the vertical one: the two swap.
                if tf.third == Some(new_axis) {
                    tf.third = Some(axis);
                    for widget in &mut tf.widgets {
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
        let name = new_third.map_or_else(|| "none".to_owned(), axis_name);
        doc.edit(&format!("2D TF third axis: {name}"), |p| {
            let tf = target.tf2d_mut(p);
            tf.third = new_third;
            for widget in &mut tf.widgets {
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
pub fn window_ui(
    ui: &mut egui::Ui,
    doc: &mut Document,
    target: TfTarget,
    k: usize,
    histograms: &AxisHistograms<'_>,
) {
    let tf = target.tf2d(doc.preset());
    let Some(third) = tf.third else {
        ui.weak("Pick a third axis above to window widgets on a third field.");
        return;
    };
    let Some(widget) = tf.widgets.get(k) else {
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
            if let Some(slot) = target.tf2d_mut(p).widgets.get_mut(k) {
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
