//! The `egui_tiles` behaviour of the workbench's dock: titles from [`Pane::title`], pane drawing
//! and focus through the [`PaneHost`], every pane with a tab (so each can be dragged).

use egui_tiles::{SimplificationOptions, TileId, Tiles, UiResponse};

use super::pane::{Pane, PaneHost};

/// The behaviour for one frame, borrowing the host.
pub(super) struct TilesBehavior<'a> {
    pub(super) host: &'a mut dyn PaneHost,
}

impl egui_tiles::Behavior<Pane> for TilesBehavior<'_> {
    fn pane_ui(&mut self, ui: &mut egui::Ui, _tile_id: TileId, pane: &mut Pane) -> UiResponse {
        let rect = ui.max_rect();
        let pressed_here = ui.input(|i| {
            i.pointer.any_pressed() && i.pointer.interact_pos().is_some_and(|p| rect.contains(p))
        });
        if pressed_here {
            self.host.pane_focused(*pane);
        }
        self.host.pane_ui(ui, *pane);
        UiResponse::None
    }

    fn tab_title_for_pane(&mut self, pane: &Pane) -> egui::WidgetText {
        pane.title().into()
    }

    fn on_tab_button(
        &mut self,
        tiles: &mut Tiles<Pane>,
        tile_id: TileId,
        button_response: egui::Response,
    ) -> egui::Response {
        let Some(&pane) = tiles.get_pane(&tile_id) else {
            return button_response;
        };
        if button_response.clicked() {
            self.host.pane_focused(pane);
        }
        button_response.on_hover_text(format!(
            "{} · drag the tab to move the pane, a gap to resize",
            pane.tooltip()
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
