//! Compare mode's table strip: the exact and the fast pre-integrated table of the current preset
//! and step side by side (as `voltf preintegrate` writes them as PNGs: straight alpha, front
//! scalar left to right, back scalar bottom to top), with the largest difference and how many
//! fast entries bleed. Computed in a background job whenever the document or the step changes.

use voltf_core::Progress;
use voltf_core::Volume;
use voltf_core::preint::{PreintParams, PreintTable, picture, preintegrate_tf};
use voltf_core::preset::{PreintegrationMode, Preset, Technique};
use voltf_render::scene::recipe::TableSpec;
use voltf_render::{Recipe, step_len_world};

use crate::gui::job::{Job, JobState};

/// The two tables and what separates them.
pub struct TablePair {
    /// Exact, then fast.
    pub tables: [PreintTable; 2],
    /// max |exact − fast| over every entry and channel.
    pub max_difference: f32,
}

/// The strip's state.
#[derive(Default)]
pub struct TableStrip {
    /// The last pair computed.
    pub pair: Option<TablePair>,
    /// Why the last computation failed.
    pub error: Option<String>,
    key: Option<(u64, u64)>,
    job: Option<Job<TablePair>>,
    textures: Option<[egui::TextureHandle; 2]>,
}

impl TableStrip {
    /// Draws the two tables (recomputing them when `generation` or the step changed).
    pub fn ui(&mut self, ui: &mut egui::Ui, preset: &Preset, generation: u64, volume: &Volume) {
        self.poll();
        let step = step_len_world(preset, volume);
        let key = (generation, step.to_bits());
        if self.key != Some(key) && self.job.is_none() {
            self.key = Some(key);
            let spec = Recipe::new(volume, preset, Technique::Preintegrated).table;
            match Job::spawn("voltf-compare-tables", ui.ctx(), move |_| {
                table_pair(spec.as_ref())
            }) {
                Ok(job) => self.job = Some(job),
                Err(e) => self.error = Some(format!("{e:#}")),
            }
        }
        ui.horizontal(|ui| {
            ui.label("pre-integrated table, exact | fast:")
                .on_hover_text(
                    "The preset's table for the current step computed exactly and with the fast \
                     approximation; front scalar left to right, back scalar bottom to top",
                );
            if self.job.is_some() {
                ui.spinner();
            }
            if let Some(e) = &self.error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            let Some(pair) = &self.pair else { return };
            let textures = self.textures.get_or_insert_with(|| {
                std::array::from_fn(|i| {
                    let t = &pair.tables[i];
                    let image = egui::ColorImage::from_rgba_unmultiplied(
                        [t.size, t.size],
                        &picture::straight_rgba8_rows(t),
                    );
                    ui.ctx().load_texture(
                        format!("compare table {i}"),
                        image,
                        egui::TextureOptions::NEAREST,
                    )
                })
            });
            for texture in textures.iter() {
                ui.image((texture.id(), egui::vec2(96.0, 96.0)));
            }
            ui.label(format!(
                "max |exact - fast| = {:.4}; {} fast entries bleed",
                pair.max_difference, pair.tables[1].bleeding_entries
            ))
            .on_hover_text(
                "Largest difference of any premultiplied channel; bleeding: colour > alpha",
            );
        });
    }

    fn poll(&mut self) {
        let Some(job) = &self.job else { return };
        if let JobState::Done(result) = job.poll() {
            self.job = None;
            match result {
                Ok(pair) => {
                    self.pair = Some(pair);
                    self.textures = None;
                    self.error = None;
                }
                Err(e) => self.error = Some(format!("tables: {e:#}")),
            }
        }
    }
}

/// The exact and the fast table of `spec` (the recipe's table for the preset).
fn table_pair(spec: Option<&TableSpec>) -> anyhow::Result<TablePair> {
    let Some(spec) = spec else {
        anyhow::bail!("the recipe has no pre-integrated table");
    };
    let compute = |mode| {
        let params = PreintParams {
            mode,
            ..spec.params
        };
        preintegrate_tf(&spec.tf, &spec.iso, &params, &Progress::new())
    };
    let exact = compute(PreintegrationMode::Exact)?;
    let fast = compute(PreintegrationMode::Fast)?;
    let max_difference = exact
        .rgba
        .iter()
        .zip(&fast.rgba)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0_f32, f32::max);
    Ok(TablePair {
        tables: [exact, fast],
        max_difference,
    })
}
