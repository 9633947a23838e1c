//! The GPU memory budget (View → GPU memory budget): how much texture memory a volume may
//! take. A volume larger than it renders from a brick pool of that size (full resolution where
//! the view needs it) and an OME-Zarr image larger than it opens on a coarse stand-in level.
//! The command line's `--max-texture-mib` sets it for one run; the menu's value is kept in the
//! session and applies on later starts that do not give the flag. [`Budget`] owns it; the
//! window's [`GpuContext`](voltf_render::GpuContext) uploads with it.

use voltf_render::RendererOptions;

use super::Workbench;

/// The smallest and largest budget the menu offers, MiB.
pub const BUDGET_RANGE_MIB: std::ops::RangeInclusive<u32> = 16..=65_536;

/// The budget the workbench uploads and opens volumes with.
#[derive(Clone, Debug, Default)]
pub struct Budget {
    options: RendererOptions,
    /// The command line gave it for this run: the session's does not replace it.
    from_command_line: bool,
    /// The budget the user chose (menu or session), MiB, kept in the session.
    chosen_mib: Option<u32>,
    /// The menu's field while it edits the budget.
    edit_mib: Option<u32>,
}

impl Budget {
    /// The command line's budget, bytes.
    pub fn from_command_line(max_texture_bytes: u64) -> Self {
        Self {
            options: RendererOptions {
                max_texture_bytes,
                ..RendererOptions::default()
            },
            from_command_line: true,
            ..Self::default()
        }
    }

    /// The options uploads use.
    pub fn options(&self) -> RendererOptions {
        self.options
    }

    /// The budget, bytes: a volume larger than it is bricked.
    pub fn max_texture_bytes(&self) -> u64 {
        self.options.max_texture_bytes
    }

    /// The budget, MiB.
    pub fn mib(&self) -> u32 {
        u32::try_from(self.options.max_texture_bytes >> 20).unwrap_or(u32::MAX)
    }

    /// The budget the user chose, MiB, for the session file.
    pub fn chosen_mib(&self) -> Option<u32> {
        self.chosen_mib
    }

    fn set_mib(&mut self, mib: u32) {
        self.options.max_texture_bytes = u64::from(mib) << 20;
    }
}

impl Workbench {
    /// The session's budget: kept (the next session saves it again) and applied unless the
    /// command line gave one.
    pub(super) fn restore_budget(&mut self, mib: Option<u32>) {
        let Some(mib) = mib.filter(|m| BUDGET_RANGE_MIB.contains(m)) else {
            return;
        };
        self.budget.chosen_mib = Some(mib);
        if !self.budget.from_command_line {
            self.budget.set_mib(mib);
            self.share_budget();
        }
    }

    /// Gives the window's context the budget for its later uploads.
    fn share_budget(&self) {
        if let Some(gpu) = &self.gpu {
            gpu.current().set_options(self.budget.options());
        }
    }

    /// The View menu's budget field and its Apply button (which reloads the volume, keeping
    /// the transfer function, its undo history and the camera).
    pub(super) fn budget_menu_ui(&mut self, ui: &mut egui::Ui) {
        ui.menu_button("GPU memory budget", |ui| {
            let current = self.budget.mib();
            let edit = self.budget.edit_mib.get_or_insert(current);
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
        self.budget.set_mib(mib);
        self.budget.chosen_mib = Some(mib);
        self.budget.edit_mib = None;
        self.share_budget();
        if let Some(source) = self.loaded.as_ref().map(|l| l.source.clone()) {
            self.reload_keeps_view = true;
            self.open(ctx, &source);
        }
        self.toast(format!("GPU memory budget {mib} MiB"));
    }
}
