//! The 1D editor's "Balance" row, shown with the visibility: a weight per feature and the
//! button; the workbench runs the balance (`workbench/balance_link.rs`) and reports here.

use super::overlay::Overlay1d;

/// The row's state.
#[derive(Clone, Debug, Default)]
pub struct BalanceUi {
    /// How visible each feature should be, in value order: one per feature the overlay shows
    /// (the row resizes it, new ones 1).
    pub weights: Vec<f64>,
    /// Set by the button; the workbench takes it.
    pub requested: bool,
    /// Set by "Cancel" while a balance runs; the workbench takes it.
    pub cancel_requested: bool,
    /// Whether a balance runs.
    pub running: bool,
    /// The last balance's outcome, short (shown in the row).
    pub status: Option<String>,
    /// Its details (the shares before and after, or the whole error), shown on hover.
    pub detail: Option<String>,
}

/// The weights and "Balance", for the features `overlay` measured (two or more).
pub fn balance_ui(ui: &mut egui::Ui, balance: &mut BalanceUi, overlay: &Overlay1d) {
    {
        let features = overlay.shares.len();
        if !overlay.show_visibility || features < 2 {
            return;
        }
        balance.weights.resize(features, 1.0);
        ui.horizontal(|ui| {
            ui.label("weights")
                .on_hover_text("How visible each feature (a run of positive opacity) should be");
            for (k, w) in balance.weights.iter_mut().enumerate() {
                ui.add(
                    egui::DragValue::new(w)
                        .range(0.01..=100.0)
                        .speed(0.05)
                        .max_decimals(2),
                )
                .on_hover_text(format!("feature {}: {:.0} % now", k + 1, {
                    100.0 * overlay.shares[k].share
                }));
            }
            if ui
                .add_enabled(!balance.running, egui::Button::new("Balance"))
                .on_hover_text(
                    "Scale each feature's opacity (heights only) until this view shows the \
                     features in the weights' proportions, within 20 % (Correa & Ma 2011); one \
                     undo step",
                )
                .clicked()
            {
                balance.requested = true;
            }
            if balance.running
                && ui
                    .button("Cancel")
                    .on_hover_text("Stop the balance; the preset stays as it is")
                    .clicked()
            {
                balance.cancel_requested = true;
            }
            if let Some(status) = &balance.status {
                let label = ui.add(egui::Label::new(status).truncate());
                if let Some(detail) = &balance.detail {
                    label.on_hover_text(detail);
                }
            }
        });
    }
}
