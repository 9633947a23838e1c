//! A live scene: an edited preset as the tables a viewport draws — the 1D LUT, the
//! pre-integrated table (through a [`TableEngine`], never on the caller's thread), the
//! rasterized 2D TF — all from one [`Recipe`] (as `voltf render` uses it). A table is
//! requested only when generation, step or technique change and picked up by polling, never
//! waited for. Every table carries the document generation it shows and a serial number.

use std::sync::Arc;
use std::time::Instant;

use voltf_core::Volume;
use voltf_core::labels::LabelMap;
use voltf_core::preint::LinearTf;
use voltf_core::preint::engine::{RequestId, TableEngine, TableRequest};
use voltf_core::preset::Preset;
use voltf_core::preset::Technique;

use crate::scene::camera::OrbitCamera;
use crate::scene::channel_recipe::{ChannelTables, channel_recipes};
use crate::scene::channel_table_job::ChannelTableJob;
use crate::scene::environment_loader::{EnvironmentLoader, EnvironmentState};
use crate::scene::field_ranges::FieldRanges;
use crate::scene::params::RenderParams;
use crate::scene::recipe::{Recipe, TableSpec, View, step_len_world};
use crate::scene::scene_tables::{SceneTables, Versioned};
use crate::scene::volume::DrawnChannels;

/// Where the pre-integrated table stands.
#[derive(Clone, Debug, PartialEq)]
pub enum TableState {
    /// The technique needs no table.
    NotNeeded,
    /// Requested, not ready; the fraction done when known.
    Pending(Option<f32>),
    /// The table for the current document and step is uploaded.
    Ready {
        /// Computation time, ms (0 from the cache).
        compute_ms: f64,
        /// Whether it came from the engine's cache.
        from_cache: bool,
    },
    /// The engine could not compute it.
    Failed(String),
}

/// What the channels' tables were last made for: the generation, technique, step, drawn
/// channels and their gradient and f″ extents.
type ChannelsKey = (u64, Technique, u64, Vec<usize>, Vec<u64>);

/// What the scene asked the engine for last.
struct Requested {
    id: RequestId,
    iso: Arc<[f64]>,
    generation: u64,
    step_len_world: f64,
    iso_only: bool,
}

/// The tables for one volume and document, kept up to date by [`Scene::update`].
pub struct Scene {
    engine: Result<TableEngine, String>,
    seen: Option<(u64, Technique, u64)>,
    next_serial: u64,
    tables: SceneTables,
    recipe: Option<Recipe>,
    requested: Option<Requested>,
    /// The pre-integrated table's state.
    pub table_state: TableState,
    /// When the current document generation was first seen (for edit-to-frame latency).
    pub generation_seen_at: Option<(u64, Instant)>,
    environment: EnvironmentLoader,
    /// The label map drawn with the volume ([`Scene::set_label_map`]).
    label_map: Option<Versioned<LabelMap>>,
    /// What the channels' tables were made for: the generation, technique, step and channels.
    channels_seen: Option<ChannelsKey>,
    /// The field extents the 2D TF table was rasterized over.
    tf2d_ranges: Option<FieldRanges>,
    /// The channels' pre-integrated tables being computed, and since when.
    channel_job: Option<(ChannelTableJob, Instant)>,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            engine: TableEngine::new().map_err(|e| format!("cannot start the table engine: {e}")),
            seen: None,
            next_serial: 1,
            tables: SceneTables::default(),
            recipe: None,
            requested: None,
            table_state: TableState::NotNeeded,
            generation_seen_at: None,
            environment: EnvironmentLoader::default(),
            label_map: None,
            channels_seen: None,
            tf2d_ranges: None,
            channel_job: None,
        }
    }
}

impl Scene {
    /// Brings the tables up to date with `preset` at `generation` for `technique` (and always
    /// the LUT): cheap tables at once, the pre-integrated one requested from the engine and
    /// picked up by later calls. Call every frame.
    pub fn update(
        &mut self,
        preset: &Preset,
        generation: u64,
        volume: &Volume,
        ranges: &FieldRanges,
        technique: Technique,
    ) {
        let step = step_len_world(preset, volume);
        let key = (generation, technique, step.to_bits());
        if self.generation_seen_at.is_none_or(|(g, _)| g != generation) {
            self.generation_seen_at = Some((generation, Instant::now()));
        }
        let ranges_changed =
            technique == Technique::Tf2d && self.tf2d_ranges.as_ref() != Some(ranges);
        if self.seen != Some(key) || ranges_changed {
            let recipe = Recipe::new(volume, preset, technique);
            let regenerate = self.seen.is_none_or(|(g, _, _)| g != generation);
            if regenerate || self.tables.lut.is_none() {
                self.tables.lut = Some(self.versioned(generation, recipe.lut.clone()));
            }
            if technique == Technique::Tf2d
                && (regenerate
                    || ranges_changed
                    || self
                        .tables
                        .tf2d
                        .as_ref()
                        .is_none_or(|t| t.generation != generation))
            {
                let raster = recipe.tf2d(ranges);
                self.tables.tf2d = Some(self.versioned(generation, raster));
                self.tf2d_ranges = Some(ranges.clone());
            }
            match &recipe.table {
                Some(spec) => {
                    let spec = spec.clone();
                    let shaded: Arc<[f64]> = recipe.shaded_iso.clone().into();
                    self.request_table(spec, shaded, step, generation, technique);
                }
                None => self.table_state = TableState::NotNeeded,
            }
            self.environment.want(recipe.environment.as_ref());
            self.recipe = Some(recipe);
            self.seen = Some(key);
        }
        self.tables.labels.clone_from(&self.label_map);
        let styles_stale = self
            .tables
            .label_styles
            .as_ref()
            .is_none_or(|s| s.generation != generation);
        if styles_stale {
            self.tables.label_styles = Some(self.versioned(generation, preset.labels.clone()));
        }
        self.poll_table();
        self.environment.poll(&mut self.next_serial);
        self.tables.environment = self.environment.ready().map(|(serial, value)| Versioned {
            generation: serial,
            serial,
            value,
        });
    }

    /// Brings the channels' tables up to date after [`Scene::update`]: each channel of
    /// `drawn` classified by its entry of `preset` (its LUT; for pre-integration its table,
    /// requested from a worker thread and picked up by later calls; for the 2D TF technique
    /// its 2D TF over its extents in `fields`, as [`channel_recipes`] takes them); no channel
    /// tables when `drawn` is `None` (a one-channel view). Call every frame.
    pub fn update_channels(
        &mut self,
        drawn: Option<&DrawnChannels>,
        preset: &Preset,
        generation: u64,
        technique: Technique,
        fields: &FieldRanges,
    ) {
        let Some(drawn) = drawn else {
            self.tables.channels = None;
            self.channels_seen = None;
            self.channel_job = None;
            return;
        };
        let step = drawn
            .channels()
            .first()
            .map_or(0.0, |(_, v)| step_len_world(preset, v));
        let key = (
            generation,
            technique,
            step.to_bits(),
            drawn.channel_numbers(),
            fields
                .channel_gradient_max
                .iter()
                .chain(fields.channel_second_derivative.iter().flatten())
                .map(|g| g.to_bits())
                .collect::<Vec<_>>(),
        );
        if self.channels_seen.as_ref() == Some(&key) {
            self.poll_channel_tables();
            return;
        }
        let (mut tables, specs) = ChannelTables::without_tables(
            channel_recipes(preset, drawn, technique, fields),
            technique,
        );
        // The request it replaces stops.
        self.channel_job = None;
        if !specs.is_empty() {
            match ChannelTableJob::start(specs) {
                Ok(job) => {
                    // Until the new tables arrive the previous ones classify (a TF edit's
                    // frame lags a table behind, as the scalar one does), if made for the same
                    // step and channels; else the view is drawn post-classified.
                    tables.tables = self
                        .tables
                        .channels
                        .as_ref()
                        .filter(|_| {
                            self.channels_seen.as_ref().is_some_and(|seen| {
                                seen.1 == technique && seen.2 == key.2 && seen.3 == key.3
                            })
                        })
                        .map(|c| c.value.tables.clone())
                        .unwrap_or_default();
                    self.channel_job = Some((job, Instant::now()));
                }
                Err(e) => self.table_state = TableState::Failed(e),
            }
        }
        self.tables.channels = Some(self.versioned(generation, tables));
        self.channels_seen = Some(key);
        self.poll_channel_tables();
    }

    /// Picks up the channels' pre-integrated tables once computed.
    fn poll_channel_tables(&mut self) {
        let Some((job, started)) = &self.channel_job else {
            return;
        };
        let Some(result) = job.poll() else {
            self.table_state = TableState::Pending(None);
            return;
        };
        let compute_ms = started.elapsed().as_secs_f64() * 1e3;
        self.channel_job = None;
        let Some(current) = &self.tables.channels else {
            return;
        };
        let mut value = ChannelTables::clone(&current.value);
        let generation = current.generation;
        match result {
            Ok(tables) => {
                value.tables = tables;
                self.table_state = TableState::Ready {
                    compute_ms,
                    from_cache: false,
                };
            }
            Err(e) => {
                value.tables.clear();
                self.table_state = TableState::Failed(e);
            }
        }
        self.tables.channels = Some(self.versioned(generation, value));
    }

    /// The frame parameters for `camera` and `size` from the last [`Scene::update`]'s recipe
    /// (`None` before the first).
    /// While the environment is being read (or could not be), the frame is ray cast and lit
    /// by the light.
    pub fn render_params(&self, camera: OrbitCamera, size: [u32; 2]) -> Option<RenderParams> {
        let mut params = self
            .recipe
            .as_ref()
            .map(|r| r.params(&View { camera, size }))?;
        if self.tables.environment.is_none() {
            // Ray cast, lit by the light, until the environment is in.
            params.environment = None;
            params.path_trace = None;
        }
        Some(params)
    }

    /// Where the environment the preset asks for stands.
    pub fn environment_state(&self) -> EnvironmentState {
        self.environment.state()
    }

    /// Draws `map` with the volume (on its grid), or no label map; its labels are drawn as
    /// the preset's `labels` say.
    pub fn set_label_map(&mut self, map: Option<Arc<LabelMap>>) {
        self.label_map = map.map(|value| {
            let serial = self.next_serial;
            self.next_serial += 1;
            Versioned {
                generation: serial,
                serial,
                value,
            }
        });
    }

    /// Whether a label map is drawn.
    pub fn has_label_map(&self) -> bool {
        self.label_map.is_some()
    }

    /// The label map drawn, if any.
    pub fn label_map(&self) -> Option<&LabelMap> {
        self.label_map.as_ref().map(|m| m.value.as_ref())
    }

    /// The label map drawn, shared (for other scenes of the same volume to draw it too).
    pub fn shared_label_map(&self) -> Option<Arc<LabelMap>> {
        self.label_map.as_ref().map(|m| Arc::clone(&m.value))
    }

    /// Draws `map` unless this scene draws that very map already (compared by identity).
    pub fn follow_label_map(&mut self, map: Option<Arc<LabelMap>>) {
        let same = match (&self.label_map, &map) {
            (Some(mine), Some(theirs)) => Arc::ptr_eq(&mine.value, theirs),
            (None, None) => true,
            _ => false,
        };
        if !same {
            self.set_label_map(map);
        }
    }

    /// The tables to draw with.
    pub fn tables(&self) -> &SceneTables {
        &self.tables
    }

    /// Whether the engine is computing a table for the newest request, or the environment is
    /// being read.
    pub fn is_pending(&self) -> bool {
        matches!(self.table_state, TableState::Pending(_))
            || self.channel_job.is_some()
            || self.environment.state() == EnvironmentState::Pending
    }

    /// The time the engine took for the current table, ms.
    pub fn compute_ms(&self) -> Option<f64> {
        match self.table_state {
            TableState::Ready { compute_ms, .. } => Some(compute_ms),
            _ => None,
        }
    }

    fn versioned<T>(&mut self, generation: u64, value: T) -> Versioned<T> {
        let serial = self.next_serial;
        self.next_serial += 1;
        Versioned {
            generation,
            serial,
            value: Arc::new(value),
        }
    }

    fn request_table(
        &mut self,
        spec: TableSpec,
        shaded_iso: Arc<[f64]>,
        step: f64,
        generation: u64,
        technique: Technique,
    ) {
        let iso_only = technique == Technique::Iso;
        if self.requested.as_ref().is_some_and(|r| {
            r.generation == generation
                && r.step_len_world.to_bits() == step.to_bits()
                && r.iso_only == iso_only
        }) {
            return;
        }
        let engine = match &self.engine {
            Ok(engine) => engine,
            Err(e) => {
                self.table_state = TableState::Failed(e.clone());
                return;
            }
        };
        let id = engine.request(TableRequest {
            tf: Arc::new(LinearTf::from_tf1d(
                &spec.tf,
                spec.params.range,
                spec.params.size,
            )),
            iso: spec.iso.into(),
            params: spec.params,
        });
        self.requested = Some(Requested {
            id,
            iso: shaded_iso,
            generation,
            step_len_world: step,
            iso_only,
        });
        self.table_state = TableState::Pending(None);
    }

    fn poll_table(&mut self) {
        let (Ok(engine), Some(requested)) = (&self.engine, &self.requested) else {
            return;
        };
        if !matches!(self.table_state, TableState::Pending(_)) {
            return;
        }
        let Some(result) = engine.poll() else {
            self.table_state = TableState::Pending(engine.progress());
            return;
        };
        if result.id != requested.id {
            return;
        }
        let generation = requested.generation;
        match result.table {
            Ok(table) => {
                let serial = self.next_serial;
                self.next_serial += 1;
                self.tables.table = Some(Versioned {
                    generation,
                    serial,
                    value: table,
                });
                self.tables.table_iso = Arc::clone(&requested.iso);
                self.table_state = TableState::Ready {
                    compute_ms: result.compute_ms,
                    from_cache: result.from_cache,
                };
            }
            Err(e) => self.table_state = TableState::Failed(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::time::{Duration, Instant};

    use voltf_core::preset::{ChannelTf, Preset, Technique};
    use voltf_core::tf::Tf1d;
    use voltf_core::{Progress, Volume, VoxelData};

    use super::{Scene, TableState};
    use crate::scene::channel_recipe::{ChannelTables, channel_recipes};
    use crate::scene::field_ranges::FieldRanges;
    use crate::scene::volume::DrawnChannels;

    fn channel(name: &str, scale: f32) -> Arc<Volume> {
        let data = (0..8 * 8 * 8).map(|i| (i % 8) as f32 * scale).collect();
        Arc::new(Volume::new(name, [8; 3], [1.0; 3], VoxelData::F32(data)).unwrap())
    }

    /// The channels' pre-integrated tables are not computed in `update_channels`: it returns
    /// with the LUTs and no table (the view draws post-classified), the scene is pending, and
    /// later calls pick up exactly the tables a direct build makes.
    #[test]
    fn channel_tables_arrive_from_a_worker() {
        let mut preset = Preset {
            channels: vec![
                ChannelTf::new(0, Tf1d::default()),
                ChannelTf::new(1, Tf1d::default()),
            ],
            ..Preset::default()
        };
        preset.render.technique = Technique::Preintegrated;
        let image = [channel("a", 1.0), channel("b", 3.0)];
        let drawn = DrawnChannels::of_shared(&image, &preset).unwrap();
        let fields = FieldRanges::default();
        let technique = Technique::Preintegrated;
        let mut scene = Scene::default();
        scene.update_channels(Some(&drawn), &preset, 1, technique, &fields);
        let first = scene.tables().channels.clone().unwrap();
        assert_eq!(first.value.luts.len(), 2);
        if first.value.tables.is_empty() {
            assert!(scene.is_pending());
            assert_eq!(scene.table_state, TableState::Pending(None));
        }
        let (want, failed) = ChannelTables::build(
            channel_recipes(&preset, &drawn, technique, &fields),
            technique,
            &Progress::new(),
        );
        assert!(failed.is_none());
        let deadline = Instant::now() + Duration::from_secs(20);
        while scene.is_pending() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(2));
            scene.update_channels(Some(&drawn), &preset, 1, technique, &fields);
        }
        assert!(matches!(scene.table_state, TableState::Ready { .. }));
        let got = scene.tables().channels.clone().unwrap();
        assert_eq!(got.generation, 1);
        assert!(
            got.serial > first.serial,
            "the arrival is a new table serial"
        );
        assert_eq!(got.value.tables.len(), 2);
        for (g, w) in got.value.tables.iter().zip(&want.tables) {
            assert_eq!(g.rgba, w.rgba);
        }
        // An edit keeps the previous tables (same step, same channels) until its own arrive.
        scene.update_channels(Some(&drawn), &preset, 2, technique, &fields);
        let during = scene.tables().channels.clone().unwrap();
        assert_eq!(during.generation, 2);
        assert_eq!(during.value.tables.len(), 2);
    }
}
