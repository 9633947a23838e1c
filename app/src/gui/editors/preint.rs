//! The pre-integration panel: the current N × N table as two images (premultiplied colour, α),
//! its mode and size (preset render settings, so edits of the document), the segment length,
//! the computation time and, in fast mode, how many entries bled colour beyond α.

use egui::{ColorImage, TextureHandle, TextureOptions, vec2};
use voltf_core::preint::PreintTable;
use voltf_core::preset::PreintegrationMode;

use crate::gui::document::Document;

/// The pre-integrated table the workbench computed for the document, for the preview panel.
pub struct TableInfo<'a> {
    /// The newest finished table, if any.
    pub table: Option<&'a PreintTable>,
    /// How long it took to compute, in milliseconds.
    pub compute_ms: Option<f64>,
    /// Whether a newer table is being computed.
    pub pending: bool,
}

/// The table sizes offered (N of an N × N table).
pub const SIZES: [usize; 6] = [64, 128, 256, 512, 1024, 2048];

/// The panel's own state: zoom and the textures of the table shown.
pub struct PreintPanel {
    /// Points per table entry of the images (1 = one point per entry; 0 = fit the width).
    pub zoom: f32,
    /// Show the images with their brightest entry as white ([`table_images`]).
    pub stretch: bool,
    textures: Option<TableTextures>,
}

/// The textures of the table shown: what they were made from (table, stretch), colour and α
/// images, and their brightness scales.
type TableTextures = ((TableKey, bool), [TextureHandle; 2], [f32; 2]);

/// What identifies a table for the texture cache: its size, parameters and a few entries.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TableKey {
    size: usize,
    mode: PreintegrationMode,
    range: [f64; 2],
    step_len_world: f64,
    probe: [[f32; 4]; 3],
}

impl TableKey {
    fn of(table: &PreintTable) -> Self {
        let n = table.size.max(1);
        let probe_at = |k: usize| table.rgba.get(k).copied().unwrap_or_default();
        Self {
            size: table.size,
            mode: table.params.mode,
            range: table.params.range,
            step_len_world: table.params.step_len_world,
            probe: [
                probe_at(n / 3),
                probe_at(n * n / 2 + n / 5),
                probe_at(n * n - 1),
            ],
        }
    }
}

/// The table as two images, front index along x, back index up (row j = back index j drawn
/// from the bottom): premultiplied colour over black, and α as grey. With `stretch`, each image
/// is scaled so its largest entry is white (thin segments of a faint TF are nearly black
/// otherwise); the scales are returned with the images (1 without `stretch`).
pub fn table_images(table: &PreintTable, stretch: bool) -> ([ColorImage; 2], [f32; 2]) {
    let n = table.size;
    let (max_rgb, max_a) = table
        .rgba
        .iter()
        .fold((0.0_f32, 0.0_f32), |(m, ma), [r, g, b, a]| {
            (m.max(*r).max(*g).max(*b), ma.max(*a))
        });
    let scale = |max: f32| if stretch && max > 0.0 { 1.0 / max } else { 1.0 };
    let scales = [scale(max_rgb), scale(max_a)];
    let mut color = Vec::with_capacity(n * n);
    let mut alpha = Vec::with_capacity(n * n);
    for row in (0..n).rev() {
        for i in 0..n {
            let [r, g, b, a] = table.at(i, row);
            let byte = |v: f32, k: usize| (v * scales[k]).clamp(0.0, 1.0).mul_add(255.0, 0.5) as u8;
            color.push(egui::Color32::from_rgb(byte(r, 0), byte(g, 0), byte(b, 0)));
            alpha.push(egui::Color32::from_gray(byte(a, 1)));
        }
    }
    (
        [
            ColorImage::new([n, n], color),
            ColorImage::new([n, n], alpha),
        ],
        scales,
    )
}

impl Default for PreintPanel {
    fn default() -> Self {
        Self {
            zoom: 0.0,
            stretch: true,
            textures: None,
        }
    }
}

impl PreintPanel {
    /// Draws the panel for `doc` and the table the workbench computed for it.
    pub fn ui(&mut self, ui: &mut egui::Ui, doc: &mut Document, info: &TableInfo<'_>) {
        settings_ui(ui, doc);
        ui.separator();
        ui.horizontal(|ui| {
            if info.pending {
                ui.add(egui::Spinner::new())
                    .on_hover_text("A table for the current TF is being computed");
                ui.label("computing…");
            }
            if let Some(ms) = info.compute_ms {
                ui.label(format!("computed in {ms:.1} ms"))
                    .on_hover_text("Wall time of the last table computation (0 when cached)");
            }
        });
        let Some(table) = info.table else {
            ui.weak("No table yet.");
            return;
        };
        ui.label(format!(
            "{n} × {n} entries · {mode} · segment length {d:.4} world units · range [{lo:.4}, {hi:.4}]",
            n = table.size,
            mode = mode_name(table.params.mode),
            d = table.params.step_len_world,
            lo = table.params.range[0],
            hi = table.params.range[1],
        ));
        if table.params.mode == PreintegrationMode::Fast {
            let total = table.size * table.size;
            let percent = 100.0 * table.bleeding_entries as f64 / total.max(1) as f64;
            ui.label(format!(
                "{} of {total} entries ({percent:.2} %) bleed colour beyond α{}",
                table.bleeding_entries,
                if table.params.clamp_fast {
                    " (clamped)"
                } else {
                    ""
                }
            ))
            .on_hover_text(
                "The fast approximation ignores attenuation inside a segment, so a colour \
                 channel can exceed α; exact mode never does",
            );
        }
        ui.horizontal(|ui| {
            ui.label("zoom");
            ui.add(
                egui::Slider::new(&mut self.zoom, 0.0..=8.0).custom_formatter(|z, _| {
                    if z <= 0.0 {
                        "fit".into()
                    } else {
                        format!("{z:.1}×")
                    }
                }),
            )
            .on_hover_text("Points per table entry; 0 fits the panel width");
        });
        ui.checkbox(&mut self.stretch, "stretch brightness")
            .on_hover_text("Scale each image so its brightest entry is white");
        let key = (TableKey::of(table), self.stretch);
        if self.textures.as_ref().is_none_or(|(k, _, _)| *k != key) {
            let ([color, alpha], scales) = table_images(table, self.stretch);
            let ctx = ui.ctx();
            let options = TextureOptions::NEAREST;
            self.textures = Some((
                key,
                [
                    ctx.load_texture("preint_color", color, options),
                    ctx.load_texture("preint_alpha", alpha, options),
                ],
                scales,
            ));
        }
        let Some((_, [color, alpha], scales)) = &self.textures else {
            return;
        };
        let captions = [
            caption("colour (premultiplied)", scales[0]),
            caption("α", scales[1]),
        ];
        let side = if self.zoom <= 0.0 {
            ((ui.available_width() - 16.0) / 2.0).max(32.0)
        } else {
            self.zoom * table.size as f32
        };
        egui::ScrollArea::both()
            .id_salt("preint_images")
            .max_height(side + 40.0)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    for (texture, caption) in [color, alpha].into_iter().zip(&captions) {
                        ui.vertical(|ui| {
                            ui.label(caption);
                            ui.add(egui::Image::new(texture).fit_to_exact_size(vec2(side, side)))
                                .on_hover_text(
                                    "Front scalar to the right, back scalar up; the diagonal is \
                                     a segment of constant value",
                                );
                        });
                    }
                });
            });
    }
}

fn caption(what: &str, scale: f32) -> String {
    if scale < 1.05 {
        what.to_owned()
    } else {
        format!("{what} ×{scale:.1}")
    }
}

fn mode_name(mode: PreintegrationMode) -> &'static str {
    match mode {
        PreintegrationMode::Exact => "exact",
        PreintegrationMode::Fast => "fast",
    }
}

/// Mode, size and step: preset render settings, so each change is an undoable edit.
fn settings_ui(ui: &mut egui::Ui, doc: &mut Document) {
    let settings = doc.preset().render.preintegration;
    ui.horizontal_wrapped(|ui| {
        ui.label("mode");
        for mode in [PreintegrationMode::Exact, PreintegrationMode::Fast] {
            if ui
                .selectable_label(settings.mode == mode, mode_name(mode))
                .on_hover_text(match mode {
                    PreintegrationMode::Exact => "The integrals with attenuation inside a segment",
                    PreintegrationMode::Fast => {
                        "Engel–Kraus–Ertl's approximation: faster, may bleed colour"
                    }
                })
                .clicked()
            {
                doc.edit(&format!("pre-integration: {}", mode_name(mode)), |p| {
                    p.render.preintegration.mode = mode;
                });
            }
        }
        ui.separator();
        ui.label("size N");
        for size in SIZES {
            if ui
                .selectable_label(settings.size == size, format!("{size}"))
                .on_hover_text("The table has N × N entries; larger resolves sharper TFs")
                .clicked()
            {
                doc.edit(&format!("pre-integration size {size}"), |p| {
                    p.render.preintegration.size = size;
                });
            }
        }
        ui.separator();
        let mut step = doc.preset().render.step;
        let label = ui.label("step (voxels)");
        let response = ui
            .add(
                egui::DragValue::new(&mut step)
                    .speed(0.01)
                    .range(0.05..=4.0)
                    .max_decimals(3),
            )
            .labelled_by(label.id)
            .on_hover_text("Ray step = segment length, in multiples of the smallest voxel spacing");
        if response.changed() {
            doc.edit_merging("render step", |p| p.render.step = step);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use voltf_core::preint::PreintParams;

    #[test]
    fn images_put_the_back_index_up_and_keep_the_entries() {
        let n = 3;
        let rgba: Vec<[f32; 4]> = (0..n * n)
            .map(|k| {
                let v = k as f32 / 8.0;
                [v, 0.0, 0.0, v]
            })
            .collect();
        let table = PreintTable {
            size: n,
            params: PreintParams::new(n, [0.0, 1.0], 1.0),
            rgba,
            bleeding_entries: 0,
        };
        let ([color, alpha], scales) = table_images(&table, false);
        assert!(scales.iter().all(|&s| (s - 1.0).abs() < f32::EPSILON));
        // The image's top-left pixel is front 0, back n − 1: entry index (n − 1)·n.
        let top_left = table.at(0, n - 1)[3];
        assert_eq!(
            alpha.pixels[0],
            egui::Color32::from_gray((top_left * 255.0).round() as u8)
        );
        // Bottom-right is front n − 1, back 0: entry n − 1.
        let bottom_right = table.at(n - 1, 0)[0];
        assert_eq!(
            color.pixels[n * n - 1],
            egui::Color32::from_rgb((bottom_right * 255.0).round() as u8, 0, 0)
        );
        // Stretched, the largest α (entry n·n − 1 = 1.0) and red (same) map to 255, and the
        // others scale by the same factor.
        let ([color, alpha], scales) = table_images(&table, true);
        let max = (n * n - 1) as f32 / 8.0;
        assert!((scales[1] - 1.0 / max).abs() < 1e-6);
        assert_eq!(
            alpha.pixels[n - 1],
            egui::Color32::from_gray(255),
            "top right: (n − 1, n − 1)"
        );
        let expected = ((top_left / max) * 255.0).round() as u8;
        assert_eq!(alpha.pixels[0], egui::Color32::from_gray(expected));
        assert_eq!(color.pixels[n - 1], egui::Color32::from_rgb(255, 0, 0));
    }
}
