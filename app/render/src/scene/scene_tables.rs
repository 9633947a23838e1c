//! The tables a frame reads, versioned: a renderer uploads a table again only when its serial
//! number changes ([`Uploaded`](crate::Uploaded)).

use std::sync::Arc;

use voltf_core::environment::{EnvironmentError, Prefiltered};
use voltf_core::labels::{LabelMap, LabelStyle};
use voltf_core::preint::PreintTable;
use voltf_core::preset::Technique;
use voltf_core::tf::{Lut1d, Table2d};

use crate::scene::channel_recipe::ChannelTables;
use crate::scene::field_ranges::FieldRanges;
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

impl<T> Versioned<T> {
    /// `value` as a one-off table: `serial` is both its serial number and its generation.
    pub fn once(serial: u64, value: T) -> Self {
        Self {
            generation: serial,
            serial,
            value: Arc::new(value),
        }
    }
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
    /// [`Renderer::set_iso_values`](crate::Renderer::set_iso_values).
    pub table_iso: Arc<[f64]>,
    /// The environment pre-filtered, for frames lit by one ([`Recipe::environment`]).
    pub environment: Option<Versioned<Prefiltered>>,
    /// A multi-channel image's tables, one per drawn channel (they replace `lut` and
    /// `table`).
    pub channels: Option<Versioned<ChannelTables>>,
    /// A label map drawn with the volume.
    pub labels: Option<Versioned<LabelMap>>,
    /// How the label map's labels are drawn (the preset's `labels`).
    pub label_styles: Option<Versioned<Vec<LabelStyle>>>,
}

impl Default for SceneTables {
    fn default() -> Self {
        Self {
            lut: None,
            table: None,
            tf2d: None,
            table_iso: Arc::new([]),
            environment: None,
            channels: None,
            labels: None,
            label_styles: None,
        }
    }
}

impl SceneTables {
    /// The tables of a one-off frame of `recipe` (`voltf render`, a thumbnail, a test), each
    /// with `serial` as serial number and generation: the LUT; for the 2D TF technique the 2D
    /// TF rasterized over the value range × its axes' extents in `ranges` (the 2D histogram's
    /// axes); and `table`, the pre-integrated table computed from [`Recipe::table`], with the
    /// iso values it shades.
    pub fn of_recipe(
        recipe: &Recipe,
        ranges: &FieldRanges,
        table: Option<PreintTable>,
        serial: u64,
    ) -> Self {
        Self {
            lut: Some(Versioned::once(serial, recipe.lut.clone())),
            tf2d: (recipe.technique() == Technique::Tf2d)
                .then(|| Versioned::once(serial, recipe.tf2d(ranges))),
            table_iso: if table.is_some() {
                recipe.shaded_iso.clone().into()
            } else {
                Arc::new([])
            },
            table: table.map(|t| Versioned::once(serial, t)),
            environment: None,
            channels: None,
            labels: None,
            label_styles: None,
        }
    }

    /// These tables with a multi-channel image's `channels` as `serial`.
    pub fn with_channels(mut self, channels: ChannelTables, serial: u64) -> Self {
        self.channels = Some(Versioned::once(serial, channels));
        self
    }

    /// These tables with [`Recipe::environment`] read and pre-filtered on this thread, as
    /// `serial` (one-off frames and jobs; the live scene reads it on a thread of its own).
    pub fn with_recipe_environment(
        self,
        recipe: &Recipe,
        serial: u64,
    ) -> Result<Self, EnvironmentError> {
        let environment = match &recipe.environment {
            Some(source) => Some(Versioned::once(serial, Prefiltered::new(&source.map()?))),
            None => None,
        };
        Ok(self.with_environment(environment))
    }

    /// These tables with `environment` (pre-filtered from [`Recipe::environment`]).
    pub fn with_environment(mut self, environment: Option<Versioned<Prefiltered>>) -> Self {
        self.environment = environment;
        self
    }
}
