//! The tables a frame reads, versioned, and what a renderer has uploaded of them: a table is
//! uploaded again only when its serial number changes.

use std::sync::Arc;
use std::time::Instant;

use voltf_core::Volume;
use voltf_core::preint::PreintTable;
use voltf_core::tf::{Lut1d, Table2d};

use voltf_core::preset::Technique;

use crate::error::RenderError;
use crate::renderer::Renderer;
use crate::scene::recipe::Recipe;

/// A table with the document generation it was computed from and a serial number that changes
/// whenever the table does.
#[derive(Clone, Debug)]
pub struct Versioned<T> {
    /// The document generation the table shows.
    pub generation: u64,
    /// Unique per table its producer made.
    pub serial: u64,
    /// The table.
    pub value: Arc<T>,
}

/// The tables of one scene, cheap to clone into a paint callback or a job.
#[derive(Clone, Debug)]
pub struct SceneTables {
    /// The 1D TF (post- and pre-classification).
    pub lut: Option<Versioned<Lut1d>>,
    /// The pre-integrated table (pre-integrated or iso technique).
    pub table: Option<Versioned<PreintTable>>,
    /// The rasterized 2D TF.
    pub tf2d: Option<Versioned<Table2d>>,
    /// The enabled iso values the table holds (at most
    /// [`MAX_SHADED_ISO_VALUES`](crate::MAX_SHADED_ISO_VALUES)), for
    /// [`Renderer::set_iso_values`].
    pub table_iso: Arc<[f64]>,
}

impl Default for SceneTables {
    fn default() -> Self {
        Self {
            lut: None,
            table: None,
            tf2d: None,
            table_iso: Arc::new([]),
        }
    }
}

impl SceneTables {
    /// The tables of a one-off frame of `recipe` (`voltf render`, a thumbnail, a test), each
    /// with `serial` as serial number and generation: the LUT; for the 2D TF technique the 2D
    /// TF rasterized over the value range × [0, `gradient_max`] (the 2D histogram's gradient
    /// axis); and `table`, the pre-integrated table computed from [`Recipe::table`], with the
    /// iso values it shades.
    pub fn of_recipe(
        recipe: &Recipe,
        gradient_max: f64,
        table: Option<PreintTable>,
        serial: u64,
    ) -> Self {
        let versioned = |value| Versioned {
            generation: serial,
            serial,
            value: Arc::new(value),
        };
        Self {
            lut: Some(versioned(recipe.lut.clone())),
            tf2d: (recipe.technique() == Technique::Tf2d).then(|| Versioned {
                generation: serial,
                serial,
                value: Arc::new(recipe.tf2d(gradient_max)),
            }),
            table_iso: if table.is_some() {
                recipe.shaded_iso.clone().into()
            } else {
                Arc::new([])
            },
            table: table.map(|t| Versioned {
                generation: serial,
                serial,
                value: Arc::new(t),
            }),
        }
    }
}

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
}
