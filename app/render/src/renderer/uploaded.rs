//! What a renderer has uploaded of a scene's tables ([`SceneTables`]): a table is uploaded
//! again only when its serial number changes.

use std::time::Instant;

use voltf_core::Volume;
use voltf_core::preset::Technique;

use crate::error::RenderError;
use crate::renderer::Renderer;
use crate::scene::scene_tables::SceneTables;

/// The serial numbers a renderer holds, per table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Uploaded {
    /// The 1D LUT's.
    pub lut: Option<u64>,
    /// The pre-integrated table's.
    pub table: Option<u64>,
    /// The 2D TF's.
    pub tf2d: Option<u64>,
    /// The LUT's the pre-classified volume was classified with.
    pub preclassified: Option<u64>,
    /// The environment's.
    pub environment: Option<u64>,
    /// The label map's.
    pub labels: Option<u64>,
    /// The label styles'.
    pub label_styles: Option<u64>,
}

/// What [`Uploaded::sync`] decided for the frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Synced {
    /// The technique to draw: the request, or post-classification while a pre-integrated
    /// table is missing.
    pub technique: Technique,
    /// The document generation of the table drawn, if the frame uses one.
    pub table_generation: Option<u64>,
    /// CPU time of a pre-classification done now, ms.
    pub preclassify_ms: Option<f64>,
    /// The serials the technique reads (the others cleared): equal keys mean an equal frame.
    pub used: Uploaded,
}

impl Uploaded {
    /// Uploads to `renderer` what `technique` reads from `tables` and has changed since the
    /// last call. A missing pre-integrated table (being computed) falls back to
    /// post-classification.
    pub fn sync(
        &mut self,
        renderer: &mut Renderer,
        volume: &Volume,
        tables: &SceneTables,
        technique: Technique,
    ) -> Result<Synced, RenderError> {
        if renderer.channels() > 1 {
            return self.sync_channels(renderer, tables, technique);
        }
        self.sync_labels(renderer, tables)?;
        let mut technique = technique;
        let mut preclassify_ms = None;
        if let Some(lut) = &tables.lut
            && self.lut != Some(lut.serial)
        {
            renderer.set_tf_lut(&lut.value)?;
            self.lut = Some(lut.serial);
        }
        if technique == Technique::Pre
            && let Some(lut) = &tables.lut
            && self.preclassified != Some(lut.serial)
        {
            let t0 = Instant::now();
            renderer.set_preclassified(volume, &lut.value)?;
            preclassify_ms = Some(t0.elapsed().as_secs_f64() * 1e3);
            self.preclassified = Some(lut.serial);
        }
        if let Some(tf2d) = &tables.tf2d
            && self.tf2d != Some(tf2d.serial)
        {
            renderer.set_tf2d(&tf2d.value)?;
            self.tf2d = Some(tf2d.serial);
        }
        if let Some(environment) = &tables.environment
            && self.environment != Some(environment.serial)
        {
            renderer.set_environment(&environment.value)?;
            self.environment = Some(environment.serial);
        }
        let mut table_generation = None;
        if matches!(technique, Technique::Preintegrated | Technique::Iso) {
            match &tables.table {
                Some(table) => {
                    if self.table != Some(table.serial) {
                        renderer.set_preint_table(&table.value)?;
                        renderer.set_iso_values(&tables.table_iso)?;
                        self.table = Some(table.serial);
                    }
                    table_generation = Some(table.generation);
                }
                None => technique = Technique::Post,
            }
        }
        let mut used = *self;
        match technique {
            Technique::Post | Technique::Mip | Technique::Minip | Technique::Average => {
                (used.table, used.tf2d, used.preclassified) = (None, None, None);
            }
            Technique::Pre => (used.lut, used.table, used.tf2d) = (None, None, None),
            Technique::Preintegrated | Technique::Iso => {
                (used.lut, used.tf2d, used.preclassified) = (None, None, None);
            }
            Technique::Tf2d => (used.lut, used.table, used.preclassified) = (None, None, None),
        }
        Ok(Synced {
            technique,
            table_generation,
            preclassify_ms,
            used,
        })
    }

    /// [`Uploaded::sync`] for a multi-channel renderer: the channels' LUTs, their tables for
    /// pre-integration and their 2D TFs for the 2D TF technique (post-classification while
    /// they are missing). The serial numbers are the channel tables' (in `lut`, `table` and
    /// `tf2d`).
    fn sync_channels(
        &mut self,
        renderer: &mut Renderer,
        tables: &SceneTables,
        technique: Technique,
    ) -> Result<Synced, RenderError> {
        let Some(channels) = &tables.channels else {
            return Err(RenderError::MissingTable("the channels' 1D TFs"));
        };
        let mut technique = technique;
        if let Some(environment) = &tables.environment
            && self.environment != Some(environment.serial)
        {
            renderer.set_environment(&environment.value)?;
            self.environment = Some(environment.serial);
        }
        if self.lut != Some(channels.serial) {
            renderer.set_channel_luts(&channels.value.luts)?;
            self.lut = Some(channels.serial);
        }
        let mut table_generation = None;
        if technique == Technique::Preintegrated {
            if channels.value.tables.is_empty() {
                technique = Technique::Post;
            } else {
                if self.table != Some(channels.serial) {
                    renderer.set_channel_tables(&channels.value.tables)?;
                    self.table = Some(channels.serial);
                }
                table_generation = Some(channels.generation);
            }
        }
        if technique == Technique::Tf2d {
            if channels.value.tf2d.iter().all(Option::is_none) {
                // No channel has a 2D TF: each one's 1D TF.
                technique = Technique::Post;
            } else if self.tf2d != Some(channels.serial) {
                renderer.set_channel_tf2d(&channels.value.tf2d)?;
                self.tf2d = Some(channels.serial);
            }
        }
        let mut used = *self;
        used.preclassified = None;
        if technique != Technique::Tf2d {
            used.tf2d = None;
        }
        if technique != Technique::Preintegrated {
            used.table = None;
        }
        Ok(Synced {
            technique,
            table_generation,
            preclassify_ms: None,
            used,
        })
    }

    /// Sets, replaces or clears the label map and its styles when their serials change.
    fn sync_labels(
        &mut self,
        renderer: &mut Renderer,
        tables: &SceneTables,
    ) -> Result<(), RenderError> {
        match &tables.labels {
            Some(map) if self.labels != Some(map.serial) => {
                renderer.set_labels(&map.value)?;
                self.labels = Some(map.serial);
            }
            None if self.labels.is_some() => {
                renderer.clear_labels()?;
                self.labels = None;
            }
            _ => {}
        }
        if let Some(styles) = &tables.label_styles
            && self.label_styles != Some(styles.serial)
        {
            renderer.set_label_styles(&styles.value)?;
            self.label_styles = Some(styles.serial);
        }
        Ok(())
    }
}
