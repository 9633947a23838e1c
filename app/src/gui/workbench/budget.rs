//! The GPU memory budget (View → GPU memory budget): how much texture memory a volume may
//! take. A volume larger than it renders from a brick pool of that size (full resolution where
//! the view needs it) and an OME-Zarr image larger than it opens on a coarse stand-in level.
//! The command line's `--max-texture-mib` sets it for one run; the menu's value is kept in the
//! session and applies on later starts that do not give the flag. [`Budget`] owns it; the
//! window's [`GpuContext`](voltf_render::GpuContext) uploads with it.

use voltf_render::RendererOptions;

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

    /// The session's budget, MiB: kept (the next session saves it again) and applied unless
    /// the command line gave one. Whether the budget changed.
    pub fn restore(&mut self, mib: Option<u32>) -> bool {
        let Some(mib) = mib.filter(|m| BUDGET_RANGE_MIB.contains(m)) else {
            return false;
        };
        self.chosen_mib = Some(mib);
        if self.from_command_line {
            return false;
        }
        self.set_mib(mib);
        true
    }

    /// Makes `mib` (clamped to [`BUDGET_RANGE_MIB`]) the chosen budget; returns it.
    pub fn choose(&mut self, mib: u32) -> u32 {
        let mib = mib.clamp(*BUDGET_RANGE_MIB.start(), *BUDGET_RANGE_MIB.end());
        self.set_mib(mib);
        self.chosen_mib = Some(mib);
        self.edit_mib = None;
        mib
    }

    /// The View menu's budget field and its Apply button: the budget to apply, once clicked
    /// (the workbench then reloads the volume, keeping the transfer function, its undo history
    /// and the camera).
    pub fn menu_ui(&mut self, ui: &mut egui::Ui) -> Option<u32> {
        let mut apply = None;
        ui.menu_button("GPU memory budget", |ui| {
            let current = self.mib();
            let edit = self.edit_mib.get_or_insert(current);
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
                apply = Some(wanted);
                ui.close();
            }
        });
        apply
    }

    fn set_mib(&mut self, mib: u32) {
        self.options.max_texture_bytes = u64::from(mib) << 20;
    }
}
