//! The GPU memory budget (View → GPU memory budget): how much texture memory a volume may
//! take. A volume larger than it renders from a brick pool of that size (full resolution where
//! the view needs it) and an OME-Zarr image larger than it opens on a coarse stand-in level.
//! The command line's `--max-texture-mib` sets it for one run; the menu's value is kept in the
//! session and applies on later starts that do not give the flag.

use voltf_render::RendererOptions;
use voltf_render::gpu_context::{has_session_options, session_options, set_session_options};

use super::Workbench;

/// The smallest and largest budget the menu offers, MiB.
pub const BUDGET_RANGE_MIB: std::ops::RangeInclusive<u32> = 16..=65_536;

/// The budget the uploads use now, MiB.
pub fn current_budget_mib() -> u32 {
    u32::try_from(session_options().max_texture_bytes >> 20).unwrap_or(u32::MAX)
}

/// Makes `mib` the budget of later uploads.
fn set_budget(mib: u32) {
    set_session_options(RendererOptions {
        max_texture_bytes: u64::from(mib) << 20,
        ..session_options()
    });
}

impl Workbench {
    /// The session's budget: kept (the next session saves it again) and applied unless the
    /// command line gave one.
    pub(super) fn restore_budget(&mut self, mib: Option<u32>) {
        let Some(mib) = mib.filter(|m| BUDGET_RANGE_MIB.contains(m)) else {
            return;
        };
        self.budget_mib = Some(mib);
        if !has_session_options() {
            set_budget(mib);
        }
    }

    /// The View menu's budget field and its Apply button (which reloads the volume, keeping
    /// the transfer function, its undo history and the camera).
    pub(super) fn budget_menu_ui(&mut self, ui: &mut egui::Ui) {
        ui.menu_button("GPU memory budget", |ui| {
            let current = current_budget_mib();
            let edit = self.budget_edit_mib.get_or_insert(current);
            ui.label(format!("Now {current} MiB"));
            ui.add(
                egui::DragValue::new(edit)
                    .range(BUDGET_RANGE_MIB)
                    .speed(16)
                    .suffix(" MiB"),
            )
            .on_hover_text(
                "Texture memory a volume may take: a larger one renders from bricks of a pool \
                 this size, at full resolution where the view needs it",
            );
            let wanted = *edit;
            if ui
                .add_enabled(wanted != current, egui::Button::new("Apply"))
                .on_hover_text("Reloads the volume with the new budget")
                .clicked()
            {
                self.apply_budget(ui.ctx(), wanted);
                ui.close();
            }
        });
    }

    /// Sets the budget to `mib` and reloads the open volume under it.
    pub fn apply_budget(&mut self, ctx: &egui::Context, mib: u32) {
        let mib = mib.clamp(*BUDGET_RANGE_MIB.start(), *BUDGET_RANGE_MIB.end());
        set_budget(mib);
        self.budget_mib = Some(mib);
        self.budget_edit_mib = None;
        if let Some(source) = self.loaded.as_ref().map(|l| l.source.clone()) {
            self.reload_keeps_view = true;
            self.open(ctx, &source);
        }
        self.toast(format!("GPU memory budget {mib} MiB"));
    }
}
