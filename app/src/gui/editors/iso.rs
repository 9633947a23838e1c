//! The iso-surface table: one row per surface (value, front and back colour, opacity, enabled,
//! remove), a button to add one and a few presets placed by the data range. The 1D editor marks
//! every iso value on its histogram.
//!
//! Rows keep the order the user made while editing (re-sorting under a dragged slider would
//! move the row away from the pointer); core's `IsoTable` sorts when the table is built, and
//! adding a row or a preset sorts the list.

use voltf_core::histogram::{Histogram1d, percentile_range};
use voltf_core::tf::IsoSurface;

use super::shared::{ZOOM_FRACTION, color_moved};
use super::tf1d::transform::PositionMap;
use crate::gui::document::Document;

/// A preset set of iso-surfaces, placed at fractions of the data range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsoPreset {
    /// A translucent skin-coloured surface at 30 % and an opaque bone-white one at 70 % of the
    /// central 99 % of the values.
    SkinAndBone,
    /// Three nested shells at 25, 50 and 75 %, blue to red, increasingly opaque.
    Shells,
}

impl IsoPreset {
    /// Every preset, in menu order.
    pub const ALL: [Self; 2] = [Self::SkinAndBone, Self::Shells];

    /// The menu label.
    pub fn label(self) -> &'static str {
        match self {
            Self::SkinAndBone => "skin + bone",
            Self::Shells => "three shells",
        }
    }

    /// The surfaces over the data values `range` (usually the central 99 % of the voxels), as
    /// (fraction of the range, RGBA) placed at lo + fraction·(hi − lo).
    pub fn surfaces(self, range: [f64; 2]) -> Vec<IsoSurface> {
        let stops: &[(f64, [f64; 4])] = match self {
            Self::SkinAndBone => &[(0.3, [0.93, 0.72, 0.6, 0.35]), (0.7, [1.0, 0.98, 0.9, 1.0])],
            Self::Shells => &[
                (0.25, [0.2, 0.4, 1.0, 0.25]),
                (0.5, [0.3, 0.9, 0.4, 0.5]),
                (0.75, [1.0, 0.3, 0.2, 0.9]),
            ],
        };
        let [lo, hi] = range;
        stops
            .iter()
            .map(|&(t, rgba)| IsoSurface {
                value: lo + t * (hi - lo),
                front: rgba,
                back: darker(rgba),
                enabled: true,
            })
            .collect()
    }
}

/// The back side's default: the front colour at 60 % brightness, same opacity.
fn darker([r, g, b, a]: [f64; 4]) -> [f64; 4] {
    [0.6 * r, 0.6 * g, 0.6 * b, a]
}

fn sort_by_value(iso: &mut [IsoSurface]) {
    iso.sort_by(|a, b| a.value.total_cmp(&b.value));
}

#[allow(
    clippy::float_cmp,
    reason = "which field an edit changed: exact inequality is the question"
)]
/// Draws the iso table of `doc` and applies its edits; values are shown and entered as data
/// values over the histogram's range.
pub fn iso_table_ui(ui: &mut egui::Ui, doc: &mut Document, histogram: &Histogram1d) {
    let map = PositionMap::new(doc.preset(), histogram.range);
    let data_range = percentile_range(histogram, ZOOM_FRACTION);
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("+ Iso-surface")
            .on_hover_text("Add a surface at the middle of the data range")
            .clicked()
        {
            let value = map.from_data(0.5 * (data_range[0] + data_range[1]));
            doc.edit("add iso-surface", |p| {
                p.iso.push(IsoSurface {
                    value,
                    front: [0.9, 0.9, 0.9, 1.0],
                    back: [0.55, 0.55, 0.55, 1.0],
                    enabled: true,
                });
                sort_by_value(&mut p.iso);
            });
        }
        ui.menu_button("Presets", |ui| {
            for preset in IsoPreset::ALL {
                if ui
                    .button(preset.label())
                    .on_hover_text(
                        "Replace the iso-surfaces, placed by the central 99 % of the data",
                    )
                    .clicked()
                {
                    let surfaces: Vec<IsoSurface> = preset
                        .surfaces(data_range)
                        .into_iter()
                        .map(|s| IsoSurface {
                            value: map.from_data(s.value),
                            ..s
                        })
                        .collect();
                    doc.edit(&format!("iso preset {}", preset.label()), |p| {
                        p.iso = surfaces;
                    });
                    ui.close();
                }
            }
        })
        .response
        .on_hover_text("Sets of iso-surfaces placed by the data range");
        if ui
            .add_enabled(!doc.preset().iso.is_empty(), egui::Button::new("Clear"))
            .on_hover_text("Remove every iso-surface")
            .clicked()
        {
            doc.edit("clear iso-surfaces", |p| p.iso.clear());
        }
    });
    if doc.preset().iso.is_empty() {
        ui.weak("No iso-surfaces. The Iso technique paints them through the pre-integrated table.");
        return;
    }
    let [lo, hi] = map.domain;
    let mut remove = None;
    // Three short lines per surface, so the table fits a narrow side panel.
    let rows = doc.preset().iso.clone();
    for (k, row) in rows.iter().enumerate() {
        let mut edited = *row;
        egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.strong(format!("{k}"));
                let on = ui
                    .checkbox(&mut edited.enabled, "")
                    .on_hover_text("Paint this surface (off keeps the row)");
                on.widget_info(|| {
                    egui::WidgetInfo::selected(
                        egui::Role::CheckBox,
                        true,
                        edited.enabled,
                        format!("iso {k} enabled"),
                    )
                });
                let mut value = map.to_data(row.value);
                // Leave room for the number box and the remove button.
                ui.spacing_mut().slider_width = (ui.available_width() - 150.0).max(40.0);
                let slider = ui
                    .add(
                        egui::Slider::new(&mut value, lo.min(hi)..=hi.max(lo))
                            .clamping(egui::SliderClamping::Never)
                            .max_decimals(4),
                    )
                    .on_hover_text("Data value of the surface (type any value in the number)");
                slider.widget_info(|| {
                    egui::WidgetInfo::slider(true, value, format!("iso {k} value"))
                });
                if slider.changed() {
                    edited.value = map.from_data(value);
                }
                if ui
                    .button("Remove")
                    .on_hover_text(format!("Remove iso-surface {k}"))
                    .clicked()
                {
                    remove = Some(k);
                }
            });
            ui.horizontal(|ui| {
                ui.label("front");
                color_button_ui(ui, &mut edited.front, &format!("iso {k} front colour"))
                    .on_hover_text("Colour seen where the value increases along the ray");
                ui.label("back");
                color_button_ui(ui, &mut edited.back, &format!("iso {k} back colour"))
                    .on_hover_text("Colour seen where the value decreases along the ray");
            });
            ui.horizontal(|ui| {
                ui.label("opacity");
                let mut alpha = edited.front[3];
                ui.spacing_mut().slider_width = (ui.available_width() - 60.0).max(40.0);
                let opacity = ui
                    .add(egui::Slider::new(&mut alpha, 0.0..=1.0).max_decimals(2))
                    .on_hover_text("Opacity of both sides");
                opacity.widget_info(|| {
                    egui::WidgetInfo::slider(true, alpha, format!("iso {k} opacity"))
                });
                if opacity.changed() {
                    edited.front[3] = alpha;
                    edited.back[3] = alpha;
                }
            });
        });
        if edited != *row {
            let what = if edited.value != row.value {
                "value"
            } else if edited.front != row.front && edited.back != row.back {
                "opacity"
            } else if edited.front != row.front {
                "front colour"
            } else if edited.back != row.back {
                "back colour"
            } else {
                "enabled"
            };
            doc.edit_merging(&format!("iso {k}: {what}"), |p| {
                if let Some(slot) = p.iso.get_mut(k) {
                    *slot = edited;
                }
            });
        }
    }
    if let Some(k) = remove {
        doc.edit(&format!("remove iso-surface {k}"), |p| {
            if k < p.iso.len() {
                p.iso.remove(k);
            }
        });
    }
}

/// A colour button for the RGB of `rgba` (opacity is its own column), labelled `label` for
/// screen readers and tests.
fn color_button_ui(ui: &mut egui::Ui, rgba: &mut [f64; 4], label: &str) -> egui::Response {
    let mut rgb = [rgba[0], rgba[1], rgba[2]].map(|c| c as f32);
    let response = egui::color_picker::color_edit_button_rgb(ui, &mut rgb);
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, label));
    if response.changed() && color_moved(&rgba[..3], &rgb) {
        for (slot, c) in rgba.iter_mut().zip(rgb) {
            *slot = f64::from(c);
        }
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_placed_by_the_range() {
        let surfaces = IsoPreset::SkinAndBone.surfaces([100.0, 300.0]);
        assert_eq!(surfaces.len(), 2);
        assert!((surfaces[0].value - 160.0).abs() < 1e-12);
        assert!((surfaces[1].value - 240.0).abs() < 1e-12);
        let shells = IsoPreset::Shells.surfaces([0.0, 1.0]);
        let values: Vec<f64> = shells.iter().map(|s| s.value).collect();
        assert_eq!(values, [0.25, 0.5, 0.75]);
        for s in surfaces.iter().chain(&shells) {
            assert!(s.enabled);
            assert!(
                s.front
                    .iter()
                    .chain(&s.back)
                    .all(|c| (0.0..=1.0).contains(c))
            );
        }
    }
}
