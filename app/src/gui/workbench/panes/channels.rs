//! The channels pane: a multi-channel image's channels — which the 1D editor edits, which are
//! drawn (up to four together), each one's colour, name and histogram — every change one undo
//! step of the preset's `channels`.

use egui::{Color32, Rect, Sense, pos2, vec2};
use voltf_core::histogram::{Histogram1d, log_normalized};
use voltf_core::preset::{
    ChannelTf, MAX_DRAWN_CHANNELS, Positions, Preset, default_channel, default_channels,
};
use voltf_core::tf::ColorNode;

use crate::gui::document::Document;
use crate::gui::editors::tf1d::target::TfTarget;
use crate::gui::pane_view::PaneView;
use crate::gui::workbench::Workbench;

/// The size of a channel's histogram, points.
const SPARK_SIZE: egui::Vec2 = vec2(72.0, 18.0);

/// The channels pane.
pub struct ChannelsPane;

impl PaneView<Workbench> for ChannelsPane {
    fn title(&self) -> &'static str {
        "Channels"
    }

    fn tooltip(&self) -> &'static str {
        "A multi-channel image's channels: each one's TF, visibility, colour and name"
    }

    fn ui(&self, ui: &mut egui::Ui, bench: &mut Workbench) {
        let Some(loaded) = &bench.loaded else {
            ui.label("Open a volume.");
            return;
        };
        let Some(channels) = &loaded.channels else {
            ui.label(
                "The volume has one channel. A multi-channel image (OME-Zarr with a c axis, an \
                 ImageJ hyperstack or multi-sample TIFF, NRRD, NIfTI or MetaImage with \
                 channels) lists its channels here, each with its own TF.",
            );
            return;
        };
        let histograms = &channels.histograms;
        if bench.doc.preset().channels.is_empty() {
            ui.label(
                "The preset classifies channel 0 alone (it lists no channels). Give each \
                 channel its own TF to draw them together.",
            );
            if ui
                .button("Give each channel its own TF")
                .on_hover_text("Each channel's own opacity ramp in its own colour")
                .clicked()
            {
                let entries = default_channels(histograms, loaded.volume.diagonal_world());
                bench.doc.edit("give each channel its own TF", |p| {
                    p.channels = entries;
                });
                bench.editors.tf1d.target = TfTarget::Channel(0);
            }
            return;
        }
        let visible = bench
            .doc
            .preset()
            .channels
            .iter()
            .filter(|e| e.visible)
            .count();
        ui.label(format!(
            "{visible} of {} channels drawn (at most {MAX_DRAWN_CHANNELS} together); the 1D \
             editor edits the one marked \"edit\".",
            histograms.len()
        ));
        ui.separator();
        egui::ScrollArea::vertical()
            .id_salt("channels")
            .show(ui, |ui| {
                channels_ui(
                    ui,
                    &mut bench.doc,
                    &mut bench.editors.tf1d.target,
                    histograms,
                    loaded.volume.diagonal_world(),
                );
            });
    }
}

/// One row per channel of the image: its entry in the preset, or a button to add one.
fn channels_ui(
    ui: &mut egui::Ui,
    doc: &mut Document,
    target: &mut TfTarget,
    histograms: &[Histogram1d],
    diagonal_world: f64,
) {
    let preset = doc.preset().clone();
    let visible = preset.channels.iter().filter(|e| e.visible).count();
    egui::Grid::new("channel rows")
        .striped(true)
        .show(ui, |ui| {
            ui.label("edit");
            ui.label("show");
            ui.label("colour");
            ui.label("channel");
            ui.label("histogram");
            ui.end_row();
            for (c, histogram) in histograms.iter().enumerate() {
                let Some(row) = preset.channels.iter().find(|e| e.channel == c) else {
                    absent_row_ui(ui, doc, c, histogram, diagonal_world);
                    continue;
                };
                let editing = *target == TfTarget::Channel(c);
                let edit = ui
                    .radio(editing, "")
                    .on_hover_text("The 1D editor edits this channel's TF");
                edit.widget_info(|| {
                    egui::WidgetInfo::selected(
                        egui::Role::RadioButton,
                        true,
                        editing,
                        format!("edit channel {c}"),
                    )
                });
                if edit.clicked() {
                    *target = TfTarget::Channel(c);
                }
                let mut edited = row.clone();
                let full = !row.visible && visible >= MAX_DRAWN_CHANNELS;
                ui.add_enabled(!full, egui::Checkbox::without_text(&mut edited.visible))
                    .on_hover_text("Draw this channel")
                    .on_disabled_hover_text(format!(
                        "{MAX_DRAWN_CHANNELS} channels are drawn already: hide one first"
                    ))
                    .widget_info(|| {
                        egui::WidgetInfo::selected(
                            egui::Role::CheckBox,
                            true,
                            edited.visible,
                            format!("channel {c} visible"),
                        )
                    });
                let shown = channel_rgb(row, histogram.range);
                let mut rgb = shown.map(|v| v as f32);
                let colour = egui::color_picker::color_edit_button_rgb(ui, &mut rgb);
                colour.widget_info(|| {
                    egui::WidgetInfo::labeled(
                        egui::Role::Button,
                        true,
                        format!("channel {c} colour"),
                    )
                });
                let colour = colour.on_hover_text(
                "The channel's colour: every colour stop of its TF takes it (its opacity stays)",
            );
                if colour.changed() {
                    let rgb = rgb.map(f64::from);
                    let [lo, hi] = row.domain(histogram.range);
                    let (lo, hi) = if preset.positions == Positions::Relative {
                        (0.0, 1.0)
                    } else {
                        (lo, hi)
                    };
                    edited.tf1d.colors = vec![ColorNode { x: lo, rgb }, ColorNode { x: hi, rgb }];
                }
                ui.horizontal(|ui| {
                    ui.label(format!("{c}"));
                    ui.add(egui::TextEdit::singleline(&mut edited.name).desired_width(64.0))
                        .on_hover_text("The channel's name (one undo step per name)")
                        .widget_info(|| {
                            egui::WidgetInfo::labeled(
                                egui::Role::TextInput,
                                true,
                                format!("channel {c} name"),
                            )
                        });
                });
                sparkline_ui(ui, histogram, shown);
                ui.end_row();
                if edited != *row {
                    let what = what_changed(row, &edited);
                    doc.edit_merging(&format!("channel {c}: {what}"), |p| {
                        if let Some(slot) = p.channels.iter_mut().find(|e| e.channel == c) {
                            *slot = edited;
                        }
                    });
                }
            }
        });
}

/// A channel of the image the preset does not list (not drawn): its number, its histogram and
/// a button that lists it, hidden, with its own default TF.
fn absent_row_ui(
    ui: &mut egui::Ui,
    doc: &mut Document,
    c: usize,
    histogram: &Histogram1d,
    diagonal_world: f64,
) {
    ui.label("");
    ui.label("");
    ui.label("");
    let add = ui
        .button(format!("{c}: add"))
        .on_hover_text("The preset does not list this channel, so it is not drawn: list it");
    sparkline_ui(ui, histogram, [0.6; 3]);
    ui.end_row();
    if add.clicked() {
        let mut entry = default_channel(c, histogram, diagonal_world);
        entry.visible = false;
        doc.edit(&format!("list channel {c}"), |p: &mut Preset| {
            let at = p.channels.partition_point(|e| e.channel < c);
            p.channels.insert(at, entry);
        });
    }
}

/// The colour a channel is shown in: its TF's colour at the top of its range.
fn channel_rgb(entry: &ChannelTf, data_range: [f64; 2]) -> [f64; 3] {
    if let Some(last) = entry.tf1d.colors.last() {
        last.rgb
    } else {
        let [_, hi] = entry.domain(data_range);
        entry.tf1d.color_at(hi)
    }
}

/// A channel's histogram, log counts, in its colour.
fn sparkline_ui(ui: &mut egui::Ui, histogram: &Histogram1d, rgb: [f64; 3]) {
    let (rect, _) = ui.allocate_exact_size(SPARK_SIZE, Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
    let heights = log_normalized(&histogram.counts);
    let n = heights.len().max(1) as f32;
    let [r, g, b] = rgb.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    let color = Color32::from_rgb(r, g, b).gamma_multiply(0.8);
    for (k, &h) in heights.iter().enumerate() {
        if h <= 0.0 {
            continue;
        }
        let x0 = rect.left() + rect.width() * k as f32 / n;
        let x1 = rect.left() + rect.width() * (k + 1) as f32 / n;
        let top = rect.bottom() - h * rect.height();
        painter.rect_filled(
            Rect::from_min_max(pos2(x0, top), pos2(x1.max(x0 + 0.5), rect.bottom())),
            0.0,
            color,
        );
    }
}

/// The undo step's name for a row's change.
fn what_changed(before: &ChannelTf, after: &ChannelTf) -> &'static str {
    if before.visible != after.visible {
        "visibility"
    } else if before.tf1d != after.tf1d {
        "colour"
    } else {
        "name"
    }
}
