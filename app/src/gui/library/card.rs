//! One thumbnail card of the library: the picture (or a placeholder while it renders), the
//! name under it; clicking applies the preset.

use egui::{Rect, Sense, vec2};

use super::thumbnails::THUMBNAIL_PX;

/// Draws a card for `name`; the response is clicked when the user applies it.
pub(super) fn card_ui(
    ui: &mut egui::Ui,
    name: &str,
    hint: &str,
    texture: Option<&egui::TextureHandle>,
    failed: Option<&str>,
) -> egui::Response {
    let side = THUMBNAIL_PX as f32;
    ui.vertical(|ui| {
        ui.set_width(side);
        let (rect, response) = ui.allocate_exact_size(vec2(side, side), Sense::click());
        let label = format!("Apply preset {name}");
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, &label));
        let visuals = ui.style().interact(&response);
        if let Some(t) = texture {
            let uv = Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            ui.painter().image(t.id(), rect, uv, egui::Color32::WHITE);
        } else {
            ui.painter()
                .rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
            let text = if failed.is_some() {
                "failed"
            } else {
                "rendering…"
            };
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                text,
                egui::FontId::proportional(11.0),
                ui.visuals().weak_text_color(),
            );
        }
        ui.painter()
            .rect_stroke(rect, 2.0, visuals.bg_stroke, egui::StrokeKind::Inside);
        ui.add(egui::Label::new(egui::RichText::new(name).small()).truncate());
        let tip = match failed {
            Some(e) => format!("{name} ({hint}); the thumbnail failed: {e}"),
            None => format!("{name} ({hint}): click to apply (one undo step)"),
        };
        response.on_hover_text(tip)
    })
    .inner
}
