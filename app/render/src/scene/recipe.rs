//! The one recipe from a preset to a frame, in two parts: what the renderer needs for (volume,
//! preset, technique) whatever the view — the tables ([`Recipe`], turned into [`SceneTables`]
//! by [`SceneTables::of_recipe`]) — and the frame for a view ([`Recipe::params`]: camera and
//! size). `voltf render`, the workbench's viewport, compare mode, the library's thumbnails and
//! the exports all start here, so a preset looks the same everywhere.
//!
//! The preset is resolved against its value range ([`table_range`]); the 1D LUT has
//! [`PreintegrationSettings::lut_size`] entries; the pre-integrated table is for the frame's
//! `step_len_world` (`render.step` voxels of the smallest spacing), integrating the TF itself
//! (`preint::preintegrate_tf`), with its opacity removed for the iso technique (iso-surfaces
//! alone); the 2D TF is rasterized over
//! (value range, [0, max |∇|]); shading uses the first [`MAX_SHADED_ISO_VALUES`] enabled iso
//! values; shadows and ambient occlusion are the preset's `render.shading.shadows` and
//! `ambient_occlusion` (off when absent), whether or not Blinn–Phong shading is on.
//!
//! [`PreintegrationSettings::lut_size`]: voltf_core::preset::PreintegrationSettings::lut_size
//! [`SceneTables`]: crate::SceneTables
//! [`SceneTables::of_recipe`]: crate::SceneTables::of_recipe

use voltf_core::Volume;
use voltf_core::preint::PreintParams;
use voltf_core::preset::Preset;
use voltf_core::tf::{Domain2d, IsoSurface, Lut1d, Table2d, Tf1d};

use voltf_core::preset::Technique;

use crate::scene::camera::OrbitCamera;
use crate::scene::field_ranges::FieldRanges;
use crate::scene::params::{
    BlinnPhong, EnvironmentParams, MAX_SHADED_ISO_VALUES, Occlusion, PathTrace, RenderParams,
    Shadows,
};
use voltf_core::environment::{Builtin, EnvironmentSource};

/// The path tracer's surface gradient: this fraction of the volume's largest gradient
/// magnitude (collisions at gradients above it scatter off surfaces; below, partly through
/// the phase function).
pub const PATH_SURFACE_FRACTION: f64 = 0.1;

/// The rasterized 2D TF's size, entries per axis.
pub const TF2D_SIZE: usize = 256;

/// Layers of a 2D TF table over its third axis when its widgets carry windows (16 × 256 rows
/// stay within every device's 8192-texel limit).
pub const TF2D_LAYERS: usize = 16;

/// Where a frame is seen from and how large it is: the frame part of the recipe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: OrbitCamera,
    /// The image size, pixels.
    pub size: [u32; 2],
}

/// What a pre-integrated table is computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct TableSpec {
    /// The 1D TF, integrated as it is (no opacity for the iso technique).
    pub tf: Tf1d,
    /// The preset's iso-surfaces.
    pub iso: Vec<IsoSurface>,
    /// Size, range, step, opacity unit distance and mode.
    pub params: PreintParams,
}

/// Everything the renderer needs for a preset on a volume whatever the view, as one value.
#[derive(Clone, Debug)]
pub struct Recipe {
    /// The preset resolved against [`Recipe::range`].
    pub preset: Preset,
    /// The value range the tables span.
    pub range: [f64; 2],
    /// The 1D LUT (post- and pre-classification).
    pub lut: Lut1d,
    /// The pre-integrated table to compute, for the pre-integrated and iso techniques.
    pub table: Option<TableSpec>,
    /// The enabled iso values the shader shades at their crossing (the first
    /// [`MAX_SHADED_ISO_VALUES`]).
    pub shaded_iso: Vec<f64>,
    /// Enabled iso values beyond those, shaded with the segment average.
    pub unshaded_iso: usize,
    /// The environment the frames are lit by (`render.shading.environment` when enabled and
    /// shading is on), to read and pre-filter into [`SceneTables::environment`].
    ///
    /// [`SceneTables::environment`]: crate::SceneTables::environment
    pub environment: Option<EnvironmentSource>,
    /// The frame parameters from the preset, for any view (default camera, size 1 × 1; clip,
    /// outline and filter default): [`Recipe::params`] puts a view in.
    look: RenderParams,
}

impl Recipe {
    /// The recipe for `preset` on `volume` drawn with `technique` (the preset's
    /// `render.technique` unless the caller overrides it).
    pub fn new(volume: &Volume, preset: &Preset, technique: Technique) -> Self {
        let range = table_range(preset, volume);
        let preset = preset.resolved(range);
        let lut = preset
            .tf1d
            .lut(range, preset.render.preintegration.lut_size());
        let step_len_world = step_len_world(&preset, volume);
        let table = matches!(technique, Technique::Preintegrated | Technique::Iso).then(|| {
            let mut tf = preset.tf1d.clone();
            if technique == Technique::Iso {
                // Iso-surfaces alone: the volume-rendering part is off.
                tf.opacity.clear();
                tf.gaussians.clear();
            }
            TableSpec {
                tf,
                iso: preset.iso.clone(),
                params: PreintParams {
                    opacity_unit_distance: preset.opacity_unit_distance,
                    mode: preset.render.preintegration.mode,
                    ..PreintParams::new(preset.render.preintegration.size, range, step_len_world)
                },
            }
        });
        let enabled: Vec<f64> = preset
            .iso
            .iter()
            .filter(|s| s.enabled)
            .map(|s| s.value)
            .collect();
        let shaded = enabled.len().min(MAX_SHADED_ISO_VALUES);
        let shading = &preset.render.shading;
        let bg = preset.render.background;
        // The path tracer's light is the environment: the studio unless one is on.
        let tracing = preset.render.path_tracing;
        let lit_by_environment = shading.enabled && shading.environment.enabled;
        let environment_light = lit_by_environment || tracing.enabled;
        let look = RenderParams {
            size: [1, 1],
            camera: OrbitCamera::default(),
            technique,
            step_len_world,
            opacity_unit_distance: preset.opacity_unit_distance,
            shading: shading.enabled,
            lighting: BlinnPhong {
                ambient: shading.ambient as f32,
                diffuse: shading.diffuse as f32,
                specular: shading.specular as f32,
                shininess: shading.shininess as f32,
            },
            light: shading.light,
            jitter: preset.render.jitters(technique),
            shadows: shading.shadows.enabled.then_some(Shadows {
                strength: shading.shadows.strength as f32,
                softness: shading.shadows.softness as f32,
            }),
            occlusion: shading.ambient_occlusion.enabled.then_some(Occlusion {
                radius_world: shading.ambient_occlusion.radius,
                strength: shading.ambient_occlusion.strength as f32,
            }),
            projection: preset.render.projection,
            background: [bg[0] as f32, bg[1] as f32, bg[2] as f32],
            environment: environment_light.then_some(EnvironmentParams {
                strength: shading.environment.strength as f32,
                rotation_deg: shading.environment.rotation_deg,
                follow_camera: shading.environment.follow_camera,
            }),
            path_trace: tracing.enabled.then_some(PathTrace {
                samples: tracing.samples,
                max_bounces: tracing.bounces,
                surface_fraction: PATH_SURFACE_FRACTION,
                seed: 1,
                light: tracing.light.enabled.then_some(tracing.light),
            }),
            ..RenderParams::default()
        };
        let environment = if lit_by_environment {
            Some(EnvironmentSource::parse(&shading.environment.map))
        } else {
            tracing
                .enabled
                .then_some(EnvironmentSource::Builtin(Builtin::Studio))
        };
        Self {
            range,
            lut,
            table,
            shaded_iso: enabled[..shaded].to_vec(),
            unshaded_iso: enabled.len() - shaded,
            environment,
            look,
            preset,
        }
    }

    /// The technique the recipe is for.
    pub fn technique(&self) -> Technique {
        self.look.technique
    }

    /// The frame parameters for `view` (clip, outline and filter default).
    pub fn params(&self, view: &View) -> RenderParams {
        RenderParams {
            camera: view.camera,
            size: view.size,
            ..self.look
        }
    }

    /// The 2D TF's domain for a |∇f| axis: the value range × [0, `gradient_max`] (the 2D
    /// histogram's gradient axis; [0, 1] for a constant volume).
    pub fn tf2d_domain(&self, gradient_max: f64) -> Domain2d {
        self.tf2d_domain_over(&FieldRanges::gradient(gradient_max))
    }

    /// The 2D TF's domain: the value range × the extent of its vertical axis's field.
    pub fn tf2d_domain_over(&self, ranges: &FieldRanges) -> Domain2d {
        Domain2d {
            value: self.range,
            gradient: ranges.range(self.preset.tf2d.axis),
        }
    }

    /// The preset's 2D TF rasterized over [`Recipe::tf2d_domain_over`]; with third-axis windows
    /// in [`TF2D_LAYERS`] layers over the third field's extent.
    pub fn tf2d(&self, ranges: &FieldRanges) -> Table2d {
        let tf = &self.preset.tf2d;
        let domain = self.tf2d_domain_over(ranges);
        match tf.third {
            Some(third) if tf.has_windows() => tf.rasterize_3d(
                &domain,
                ranges.range(third),
                TF2D_SIZE,
                TF2D_SIZE,
                TF2D_LAYERS,
            ),
            _ => tf.rasterize(&domain, TF2D_SIZE, TF2D_SIZE),
        }
    }
}

/// The value range the tables span for `preset` on `volume`: the preset's domain (its
/// `value_range`, else the volume's), widened by half a unit each way when it is empty (a
/// constant volume), so every table has low < high.
pub fn table_range(preset: &Preset, volume: &Volume) -> [f64; 2] {
    let [lo, hi] = preset.domain(volume.range());
    if lo < hi {
        [lo, hi]
    } else {
        [lo - 0.5, hi + 0.5]
    }
}

/// The frame's sampling step: `render.step` voxels of the smallest spacing, world units.
pub fn step_len_world(preset: &Preset, volume: &Volume) -> f64 {
    preset.render.step * volume.min_spacing()
}
