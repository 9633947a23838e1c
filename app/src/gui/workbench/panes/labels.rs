//! The labels pane: the label map drawn with the volume (File ▸ "Open label map…") and its
//! labels — visibility, colour, opacity, name, and whether the volume's TF shows inside each —
//! every change one undo step of the preset's `labels`; the selected label (clicked here or on
//! its surface in the viewport) is highlighted.

use voltf_core::preset::{LabelStyle, default_label_styles};

use crate::gui::document::Document;
use crate::gui::pane_view::PaneView;
use crate::gui::workbench::Workbench;

/// The labels pane.
pub struct LabelsPane;

impl PaneView<Workbench> for LabelsPane {
    fn title(&self) -> &'static str {
        "Labels"
    }

    fn tooltip(&self) -> &'static str {
        "The label map drawn with the volume: each label's visibility, colour, opacity and name"
    }

    fn ui(&self, ui: &mut egui::Ui, bench: &mut Workbench) {
        match bench.label_map_name().map(str::to_owned) {
            Some(name) => {
                ui.horizontal(|ui| {
                    ui.label(format!("Label map: {name}"));
                    if ui
                        .button("Close")
                        .on_hover_text("Stop drawing the label map (its styles stay in the preset)")
                        .clicked()
                    {
                        bench.close_label_map();
                    }
                });
            }
            None if bench.label_map_pending() => {
                ui.label("Reading the label map…");
            }
            None => {
                ui.label(
                    "No label map. File / Open label map… draws a segmentation with the volume.",
                );
            }
        }
        // Labels of the map the preset does not style (hidden until styled).
        let unstyled: Vec<u16> = bench.scene.label_map().map_or_else(Vec::new, |map| {
            let styled = &bench.doc.preset().labels;
            map.present()
                .iter()
                .copied()
                .filter(|&l| styled.iter().all(|s| s.label != u32::from(l)))
                .collect()
        });
        if !unstyled.is_empty()
            && ui
                .button(format!("Style the map's {} other label(s)", unstyled.len()))
                .on_hover_text("Labels the preset does not list are hidden: give each a colour")
                .clicked()
        {
            let styles = default_label_styles(&unstyled);
            bench
                .doc
                .edit("style the map's labels", |p| p.labels.extend(styles));
        }
        ui.separator();
        let scroll_to = std::mem::take(&mut bench.label_pick.from_viewport);
        let mut selected = bench.label_pick.label;
        egui::ScrollArea::vertical()
            .id_salt("labels")
            .show(ui, |ui| {
                labels_ui(ui, &mut bench.doc, &mut selected, scroll_to);
            });
        bench.label_pick.label = selected;
    }
}

/// One row per label of the preset; `selected` is highlighted (and scrolled to when
/// `scroll_to`), and a click on a row's number selects it.
fn labels_ui(ui: &mut egui::Ui, doc: &mut Document, selected: &mut Option<u32>, scroll_to: bool) {
    let rows = doc.preset().labels.clone();
    if rows.is_empty() {
        ui.label("The preset styles no labels; labels it does not list are hidden.");
        return;
    }
    let restricted = rows.iter().any(|r| r.show_intensity);
    egui::Grid::new("label rows").striped(true).show(ui, |ui| {
        ui.label("show");
        ui.label("colour");
        ui.label("opacity");
        ui.label("TF inside");
        ui.label("label");
        ui.end_row();
        for row in &rows {
            let mut edited = row.clone();
            let l = row.label;
            ui.checkbox(&mut edited.visible, "")
                .on_hover_text("Draw this label's surface")
                .widget_info(|| {
                    egui::WidgetInfo::selected(
                        egui::Role::CheckBox,
                        true,
                        edited.visible,
                        format!("label {l} visible"),
                    )
                });
            let mut rgb = edited.rgb.map(|c| c as f32);
            let colour = egui::color_picker::color_edit_button_rgb(ui, &mut rgb);
            colour.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Button, true, format!("label {l} colour"))
            });
            if colour.changed() {
                edited.rgb = rgb.map(f64::from);
            }
            let opacity = ui
                .add(egui::Slider::new(&mut edited.opacity, 0.0..=1.0).max_decimals(2))
                .on_hover_text("The surface's opacity at each crossing");
            opacity.widget_info(|| {
                egui::WidgetInfo::slider(true, edited.opacity, format!("label {l} opacity"))
            });
            ui.checkbox(&mut edited.show_intensity, "")
                .on_hover_text(if restricted {
                    "The volume's TF is drawn inside the checked labels only"
                } else {
                    "Draw the volume's TF inside this label only (and the other checked labels)"
                });
            ui.horizontal(|ui| {
                let number = ui
                    .selectable_label(*selected == Some(l), format!("{l}"))
                    .on_hover_text("Select this label (a click on its surface does too)");
                if number.clicked() {
                    *selected = Some(l);
                }
                if scroll_to && *selected == Some(l) {
                    number.scroll_to_me(Some(egui::Align::Center));
                }
                ui.add(egui::TextEdit::singleline(&mut edited.name).desired_width(120.0))
                    .on_hover_text("The label's name (one undo step per name)")
                    .widget_info(|| {
                        egui::WidgetInfo::labeled(
                            egui::Role::TextInput,
                            true,
                            format!("label {l} name"),
                        )
                    });
            });
            ui.end_row();
            if edited != *row {
                let what = what_changed(row, &edited);
                doc.edit_merging(&format!("label {l}: {what}"), |p| {
                    if let Some(slot) = p.labels.iter_mut().find(|s| s.label == l) {
                        *slot = edited;
                    }
                });
            }
        }
    });
}

/// The undo step's name for a row's change.
fn what_changed(before: &LabelStyle, after: &LabelStyle) -> &'static str {
    if before.visible != after.visible {
        "visibility"
    } else if before
        .rgb
        .iter()
        .zip(after.rgb)
        .any(|(a, b)| a.to_bits() != b.to_bits())
    {
        "colour"
    } else if before.opacity.to_bits() != after.opacity.to_bits() {
        "opacity"
    } else if before.show_intensity != after.show_intensity {
        "TF inside"
    } else {
        "name"
    }
}
