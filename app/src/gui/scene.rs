//! The document's preset as GPU tables: the 1D LUT, the pre-integrated table (through a
//! [`TableEngine`], never on the UI thread), the rasterized 2D TF, and the render parameters.
//!
//! The same steps as `voltf render` (app/src/cli/render.rs): resolve the preset against the
//! volume's range, LUT of `max(preintegration.size, MIN_LUT_SIZE)` entries, table for the
//! frame's `step_len_world`, 2D TF over (value range, [0, max |∇|]), iso alone by zeroing the
//! LUT's opacity.

use std::sync::Arc;
use std::time::Instant;

use voltf_core::Volume;
use voltf_core::histogram::Histogram2d;
use voltf_core::preint::engine::{RequestId, TableEngine, TableRequest};
use voltf_core::preint::{PreintParams, PreintTable};
use voltf_core::preset::Preset;
use voltf_core::tf::{Domain2d, Lut1d, Table2d};

use crate::cli::preintegrate::MIN_LUT_SIZE;
use crate::render::{BlinnPhong, MAX_SHADED_ISO_VALUES, OrbitCamera, RenderParams, Technique};

/// The rasterized 2D TF's size, entries per axis (as `voltf render`).
pub const TF2D_SIZE: usize = 256;

/// A table with the document generation it was computed from and a serial number that changes
/// whenever the table does (the bridge uploads on a new serial).
#[derive(Clone, Debug)]
pub struct Versioned<T> {
    /// The document generation the table shows.
    pub generation: u64,
    /// Unique per table the scene produced.
    pub serial: u64,
    /// The table.
    pub value: Arc<T>,
}

/// The tables of one scene, cheap to clone into a paint callback.
#[derive(Clone, Debug)]
pub struct SceneTables {
    /// The 1D TF (post- and pre-classification).
    pub lut: Option<Versioned<Lut1d>>,
    /// The pre-integrated table (pre-integrated or iso technique) with its step.
    pub table: Option<Versioned<PreintTable>>,
    /// The rasterized 2D TF.
    pub tf2d: Option<Versioned<Table2d>>,
    /// The enabled iso values the table holds (at most `MAX_SHADED_ISO_VALUES`), for
    /// `Renderer::set_iso_values`.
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
    requested: Option<Requested>,
    /// The pre-integrated table's state.
    pub table_state: TableState,
    /// When the current document generation was first seen (for edit-to-frame latency).
    pub generation_seen_at: Option<(u64, Instant)>,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            engine: TableEngine::new().map_err(|e| format!("cannot start the table engine: {e}")),
            seen: None,
            next_serial: 1,
            tables: SceneTables::default(),
            requested: None,
            table_state: TableState::NotNeeded,
            generation_seen_at: None,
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
        histogram_2d: &Histogram2d,
        technique: Technique,
    ) {
        let step = step_len_world(preset, volume);
        let key = (generation, technique, step.to_bits());
        if self.generation_seen_at.is_none_or(|(g, _)| g != generation) {
            self.generation_seen_at = Some((generation, Instant::now()));
        }
        if self.seen != Some(key) {
            let range = crate::render::table_range(preset, volume);
            let resolved = preset.resolved(range);
            let lut_size = resolved.render.preintegration.size.max(MIN_LUT_SIZE);
            let lut = resolved.tf1d.lut(range, lut_size);
            let regenerate = self.seen.is_none_or(|(g, _, _)| g != generation);
            if regenerate || self.tables.lut.is_none() {
                self.tables.lut = Some(self.versioned(generation, lut.clone()));
            }
            if technique == Technique::Tf2d
                && (regenerate
                    || self
                        .tables
                        .tf2d
                        .as_ref()
                        .is_none_or(|t| t.generation != generation))
            {
                let gmax = histogram_2d.gradient_range[1];
                let domain = Domain2d {
                    value: range,
                    gradient: [0.0, if gmax > 0.0 { gmax } else { 1.0 }],
                };
                let raster = resolved.tf2d.rasterize(&domain, TF2D_SIZE, TF2D_SIZE);
                self.tables.tf2d = Some(self.versioned(generation, raster));
            }
            if matches!(technique, Technique::Preintegrated | Technique::Iso) {
                self.request_table(&resolved, lut, range, step, generation, technique);
            } else {
                self.table_state = TableState::NotNeeded;
            }
            self.seen = Some(key);
        }
        self.poll_table();
    }

    /// The tables to draw with.
    pub fn tables(&self) -> &SceneTables {
        &self.tables
    }

    /// Whether the engine is computing a table for the newest request.
    pub fn is_pending(&self) -> bool {
        matches!(self.table_state, TableState::Pending(_))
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
        preset: &Preset,
        mut lut: Lut1d,
        range: [f64; 2],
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
        if iso_only {
            for entry in &mut lut.rgba {
                entry[3] = 0.0;
            }
        }
        let params = PreintParams {
            opacity_unit_distance: preset.opacity_unit_distance,
            mode: preset.render.preintegration.mode,
            ..PreintParams::new(preset.render.preintegration.size, range, step)
        };
        let iso: Vec<f64> = preset
            .iso
            .iter()
            .filter(|s| s.enabled)
            .map(|s| s.value)
            .take(MAX_SHADED_ISO_VALUES)
            .collect();
        let id = engine.request(TableRequest {
            lut: Arc::new(lut),
            iso: preset.iso.clone().into(),
            params,
        });
        self.requested = Some(Requested {
            id,
            iso: iso.into(),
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

/// The frame's sampling step: `render.step` voxels of the smallest spacing, world units.
pub fn step_len_world(preset: &Preset, volume: &Volume) -> f64 {
    let min_spacing = volume.spacing().into_iter().fold(f64::INFINITY, f64::min);
    preset.render.step * min_spacing
}

/// The frame parameters for `preset` (size set later by the bridge).
pub fn render_params(
    preset: &Preset,
    volume: &Volume,
    camera: OrbitCamera,
    technique: Technique,
) -> RenderParams {
    let shading = preset.render.shading;
    let bg = preset.render.background;
    RenderParams {
        camera,
        technique,
        step_len_world: step_len_world(preset, volume),
        opacity_unit_distance: preset.opacity_unit_distance,
        shading: shading.enabled,
        lighting: BlinnPhong {
            ambient: shading.ambient as f32,
            diffuse: shading.diffuse as f32,
            specular: shading.specular as f32,
            shininess: shading.shininess as f32,
        },
        light: shading.light,
        jitter: preset.render.jitter,
        background: [bg[0] as f32, bg[1] as f32, bg[2] as f32],
        ..Default::default()
    }
}

/// Renders one frame of `volume` with `tables` on `device` and reads it back (exports and the
/// compare difference; off the UI thread).
pub fn render_with_readback(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    volume: &Volume,
    tables: &SceneTables,
    params: &RenderParams,
) -> anyhow::Result<crate::render::Image> {
    let mut renderer = crate::render::Renderer::new(device, queue, volume)?;
    if let Some(lut) = &tables.lut {
        renderer.set_tf_lut(&lut.value)?;
        if params.technique == Technique::Pre {
            renderer.set_preclassified(volume, &lut.value)?;
        }
    }
    if let Some(table) = &tables.table {
        renderer.set_preint_table(&table.value)?;
        renderer.set_iso_values(&tables.table_iso)?;
    }
    if let Some(tf2d) = &tables.tf2d {
        renderer.set_tf2d(&tf2d.value)?;
    }
    Ok(renderer.render(params)?)
}
