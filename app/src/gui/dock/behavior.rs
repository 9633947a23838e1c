//! The `egui_tiles` behaviour of the workbench's dock: titles, tooltips, drawing and focus from
//! each pane's [`PaneView`] in the host's registry, every pane with a tab (so each can be
//! dragged).

use egui_tiles::{SimplificationOptions, TileId, Tiles, UiResponse};

use super::pane::{Pane, PaneBackgrounds, PaneHost};

/// The behaviour for one frame, borrowing the host.
pub(super) struct TilesBehavior<'a, H> {
    pub(super) host: &'a mut H,
}

impl<H: PaneHost> egui_tiles::Behavior<Pane> for TilesBehavior<'_, H> {
    fn pane_ui(&mut self, ui: &mut egui::Ui, _tile_id: TileId, pane: &mut Pane) -> UiResponse {
        let Some(view) = H::view(*pane) else {
            return UiResponse::None;
        };
        let rect = ui.max_rect();
        let pressed_here = ui.input(|i| {
            i.pointer.any_pressed() && i.pointer.interact_pos().is_some_and(|p| rect.contains(p))
        });
        if pressed_here {
            view.focused(self.host);
        }
        if H::FRAMED {
            let mut frame = egui::Frame::central_panel(ui.style());
            if self.host.pane_backgrounds() == PaneBackgrounds::WindowClear {
                frame = frame.fill(egui::Color32::TRANSPARENT);
            }
            frame.show(ui, |ui| {
                ui.set_min_size(ui.available_size());
                view.ui(ui, self.host);
            });
        } else {
            view.ui(ui, self.host);
        }
        UiResponse::None
    }

    fn tab_title_for_pane(&mut self, pane: &Pane) -> egui::WidgetText {
        H::view(*pane).map_or("", |v| v.title()).into()
    }

    fn on_tab_button(
        &mut self,
        tiles: &mut Tiles<Pane>,
        tile_id: TileId,
        button_response: egui::Response,
    ) -> egui::Response {
        let Some(view) = tiles.get_pane(&tile_id).and_then(|&pane| H::view(pane)) else {
            return button_response;
        };
        if button_response.clicked() {
            view.focused(self.host);
        }
        button_response.on_hover_text(format!(
            "{} · drag the tab to move the pane, a gap to resize",
            view.tooltip()
        ))
    }

    fn simplification_options(&self) -> SimplificationOptions {
        SimplificationOptions {
            all_panes_must_have_tabs: true,
            ..SimplificationOptions::default()
        }
    }

    fn gap_width(&self, _style: &egui::Style) -> f32 {
        4.0
    }
}
