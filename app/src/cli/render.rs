//! `voltf render VOLUME --preset P --out image.png`: renders a volume offscreen with a preset's
//! transfer function and writes an RGBA8 PNG.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context as _;
use voltf_core::environment::Prefiltered;
use voltf_core::preset::{Light, Preset};
use voltf_core::tf::two_d::Axis;
use voltf_core::{Progress, Volume};
use voltf_render::device::AdapterPreference;
use voltf_render::passes::query::VisibilityHistogram;
use voltf_render::volume::texture::DEFAULT_MAX_TEXTURE_BYTES;
use voltf_render::{
    AnatomicalView, Bricking, ChannelTables, ClipBox, ClipPlane, DrawnChannels, FieldRanges,
    Filter, GpuContext, MAX_CLIP_PLANES, MAX_SHADED_ISO_VALUES, OrbitCamera, Placement, Projection,
    Recipe, RenderParams, Renderer, RendererOptions, SceneTables, SceneVolume, Technique, Uploaded,
    Versioned, View, channel_fields, channel_recipes,
};

use super::common::{self, print_line};
use super::preset_args::PresetSource;
use super::volume_args::VolumeArgs;

/// Arguments of `voltf render`.
#[derive(Debug, clap::Args)]
// `--from`'s help says "preset format" (beside VOLUME, "input" would be ambiguous): the one
// help line that differs from `preintegrate`'s. No trailing period, as clap shows a doc comment.
#[command(mut_arg("from", |arg| arg.help(
    "Preset format (native, paraview, slicer-xml, slicer-vp-json, voreen, inviwo, tuvok-1dt); \
     default by extension, and for `.json` by content"
)))]
pub struct RenderArgs {
    #[command(flatten)]
    volume: VolumeArgs,

    #[command(flatten)]
    preset: PresetSource,

    /// Classification: pre, post, preintegrated, tf2d (the preset's 2D TF over value ×
    /// gradient magnitude), iso (the preset's iso-surfaces alone), or an intensity projection:
    /// mip, minip, average (one value per ray through the 1D TF); or pathtraced (Monte Carlo
    /// scattering through the 1D TF, or the 2D TF when the preset's technique is tf2d, lit by
    /// the environment: see `--samples`); default the preset's `render.technique`.
    #[arg(long, value_parser = parse_technique_arg)]
    technique: Option<TechniqueArg>,

    /// A label map (segmentation) drawn with the volume: an integer volume in any format voltf
    /// reads, on the volume's grid (or placed in the same patient frame: resampled by nearest
    /// neighbour, with a note). Labels are drawn as the preset's `labels` say, else as
    /// `--label-colors` says, else every label in distinct colours.
    #[arg(long, value_name = "PATH")]
    labels: Option<String>,

    /// The label map's names and colours when the preset has no `labels`: a 3D Slicer colour
    /// table (.ctbl, .txt) or an ITK-SNAP label description file.
    #[arg(long, value_name = "FILE", requires = "labels")]
    label_colors: Option<PathBuf>,

    /// Path-traced frames: paths per pixel (with `--technique pathtraced`; default 64).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    samples: Option<u32>,

    /// Path-traced frames: scatterings before a path ends (default 8).
    #[arg(long, value_name = "B", value_parser = clap::value_parser!(u32).range(1..=1000))]
    bounces: Option<u32>,

    /// Path-traced frames: an area light beside the environment, a disc that keeps its place
    /// seen from the camera (a key light); default the preset's `render.path_tracing.light`
    /// (off when absent). Any `--area-light-…` flag turns it on unless this says off.
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    area_light: Option<bool>,

    /// The area light's intensity, ≥ 0: a white surface at the centre facing it shows this
    /// radiance; default the preset's (1).
    #[arg(long, value_name = "I", value_parser = parse_non_negative)]
    area_light_intensity: Option<f64>,

    /// Where the area light stands, seen from the volume's centre: degrees to the right of
    /// and above the direction towards the camera; default the preset's (-45,45: upper left).
    #[arg(
        long,
        value_name = "AZ,EL",
        value_parser = parse_angles,
        allow_hyphen_values = true
    )]
    area_light_direction: Option<[f64; 2]>,

    /// The area light's angular diameter seen from the centre, degrees in (0, 170] (larger:
    /// softer shadows); default the preset's (20).
    #[arg(long, value_name = "DEG", value_parser = parse_light_size)]
    area_light_size: Option<f64>,

    /// Sampling step in voxels (multiples of the smallest voxel spacing); default the preset's
    /// `render.step`.
    #[arg(long, value_parser = parse_positive)]
    step: Option<f64>,

    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "512x512", value_parser = parse_size)]
    size: [u32; 2],

    /// Look from the patient's side A, P, L, R, S or I (anterior, posterior, left, right,
    /// superior, inferior); `--azimuth` and `--elevation` then turn from it. Default: A for a
    /// volume with a patient frame (DICOM, NIfTI, NRRD with an anatomical `space`).
    #[arg(long, value_name = "A|P|L|R|S|I", value_parser = parse_view)]
    view: Option<AnatomicalView>,

    /// Camera azimuth about the vertical axis, degrees (from the view; without a view or a
    /// patient frame, 30).
    #[arg(long, allow_negative_numbers = true)]
    azimuth: Option<f64>,

    /// Camera elevation above the horizontal plane, degrees (from the view; without a view or
    /// a patient frame, 20).
    #[arg(long, allow_negative_numbers = true)]
    elevation: Option<f64>,

    /// Zoom: 1 fits the volume's bounding sphere; larger comes closer.
    #[arg(long, default_value_t = 1.0, value_parser = parse_positive)]
    zoom: f64,

    /// Projection: perspective (30° vertical field of view) or orthographic (parallel rays,
    /// framing what the perspective view shows at the volume's centre). Default: the preset's.
    #[arg(long, value_name = "perspective|orthographic", value_parser = parse_projection)]
    projection: Option<Projection>,

    /// Background colour, linear RGB in [0, 1]; default the preset's `render.background`.
    #[arg(long, value_name = "R,G,B", value_parser = parse_rgb)]
    background: Option<[f32; 3]>,

    /// Blinn–Phong shading; default the preset's `render.shading.enabled`.
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    shading: Option<bool>,

    /// The light: `headlight`, or `X,Y,Z` for a light fixed in world space travelling along
    /// that direction (y up); default the preset's `render.shading.light`.
    #[arg(long, value_name = "headlight|X,Y,Z", value_parser = parse_light, allow_hyphen_values = true)]
    light: Option<Box<Light>>,

    /// Light shaded frames by an environment instead of the light's Blinn–Phong terms
    /// (Engel & Ertl, EG 2002 STAR, §5.3): `studio`, `sky`, the path of an equirectangular
    /// Radiance `.hdr` or PNG file, or `off`. Turns shading on unless `--shading off`.
    /// Default: the preset's `render.shading.environment` (off when absent).
    #[arg(long, value_name = "studio|sky|PATH|off")]
    environment: Option<String>,

    /// The environment's radiance scale, ≥ 0; default the preset's (1).
    #[arg(long, value_name = "S", value_parser = parse_non_negative)]
    environment_strength: Option<f64>,

    /// Turns the environment about the scene's up axis, degrees (counter-clockwise seen from
    /// above); default the preset's (0).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = parse_finite)]
    environment_rotation: Option<f64>,

    /// Volumetric shadows from the light (a headlight's travel along the view direction);
    /// default the preset's `render.shading.shadows` (off when absent).
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    shadows: Option<bool>,

    /// How much of the light an opaque occluder takes away, [0, 1]; default the preset's (1).
    #[arg(long, value_name = "S", value_parser = parse_unit)]
    shadow_strength: Option<f64>,

    /// Translucency (forward scattering): the light's blur per voxel it travels, [0, 1];
    /// 0 gives hard shadows; default the preset's (0).
    #[arg(long, value_name = "S", value_parser = parse_unit)]
    shadow_softness: Option<f64>,

    /// Ambient occlusion from the classified opacity around each sample; default the preset's
    /// `render.shading.ambient_occlusion` (off when absent).
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    ao: Option<bool>,

    /// The ambient occlusion radius, world units; default the preset's (6).
    #[arg(long, value_name = "WORLD", value_parser = parse_positive)]
    ao_radius: Option<f64>,

    /// How much full occlusion darkens, [0, 1]; default the preset's (0.8).
    #[arg(long, value_name = "S", value_parser = parse_unit)]
    ao_strength: Option<f64>,

    /// Clip box in volume-normalized coordinates: rays march only inside it.
    #[arg(long, value_name = "X0,Y0,Z0,X1,Y1,Z1", value_parser = parse_clip)]
    clip: Option<Box<ClipBox>>,

    /// A clip plane through (PX, PY, PZ) with normal (NX, NY, NZ), volume-normalized
    /// coordinates like `--clip`: rays keep only the side the normal points to. Repeatable,
    /// up to six.
    #[arg(
        long = "clip-plane",
        value_name = "PX,PY,PZ,NX,NY,NZ",
        value_parser = parse_clip_plane,
        allow_hyphen_values = true
    )]
    clip_planes: Vec<ClipPlane>,

    /// Draw the volume's bounding box in this colour (linear RGB in [0, 1]); edges behind
    /// the volume are dimmed by the material in front of them.
    #[arg(long, value_name = "R,G,B", value_parser = parse_rgb)]
    outline: Option<[f32; 3]>,

    /// Reconstruction filter: trilinear or tricubic (the cubic B-spline).
    #[arg(long, default_value = "trilinear", value_parser = parse_filter)]
    filter: Filter,

    /// Gradients for the 2D TF and shading: `texture` (precomputed, eight bytes per voxel) or
    /// `on-the-fly` (central differences in the shader); default the renderer's.
    #[arg(long, value_parser = parse_gradients)]
    gradients: Option<bool>,

    /// The volume texture's budget, MiB (default 1024); a larger volume, or one longer than
    /// the device's 3D texture size, renders from a brick pool of this size at full
    /// resolution where the budget allows (see `--bricks`).
    #[arg(long, value_name = "MIB", value_parser = parse_positive)]
    max_texture_mib: Option<f64>,

    /// `auto`: bricks when the volume does not fit one texture; `always`; `never`: box
    /// downsample until it fits (with a note).
    #[arg(long, default_value = "auto", value_parser = parse_bricking)]
    bricks: Bricking,

    /// Jitter each ray's start by a per-pixel fraction of the step (rings become fine noise);
    /// default the preset's `render.jitter` (absent: on except for preintegrated and iso).
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    jitter: Option<bool>,

    /// Empty-space skipping: rays leap over bricks the classification leaves empty (the same
    /// image; `off` to compare the time).
    #[arg(
        long,
        value_name = "on|off",
        default_value = "on",
        value_parser = parse_on_off,
        action = clap::ArgAction::Set
    )]
    empty_space_skipping: bool,

    /// On a CPU adapter, each texel holds a u8 voxel's 2 × 2 neighbourhood (a trilinear sample
    /// is two texel loads) or a u16 or i16 voxel with its +x neighbour (four loads); the same
    /// image up to rounding, `off` to compare the time. No effect on a GPU.
    #[arg(
        long,
        value_name = "on|off",
        default_value = "on",
        value_parser = parse_on_off,
        action = clap::ArgAction::Set
    )]
    packed_texels: bool,

    /// Which adapter: hardware (a GPU when there is one) or cpu (lavapipe, the tests' choice).
    #[arg(long, default_value = "hardware", value_parser = parse_adapter)]
    adapter: AdapterPreference,

    /// Render this many frames (the last is written).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    frames: u32,

    /// Print `render: WxH TECHNIQUE median X.XX ms over K frames (ADAPTER)` on stdout (render
    /// and read-back, without uploads and table computation).
    #[arg(long)]
    time: bool,

    /// Probe the ray through pixel X,Y of the frame (from the top-left corner) and print it as
    /// JSON: the sample where the opacity reaches ½, else the most contributing one.
    #[arg(long, value_name = "X,Y", value_parser = super::render_query::parse_pixel)]
    probe: Option<[f64; 2]>,

    /// Write the frame's visibility histogram (Correa & Ma: Σ α·T per value bin, 256 bins over
    /// the volume's range) as JSON.
    #[arg(long, value_name = "FILE.json")]
    visibility: Option<PathBuf>,

    /// Output PNG (RGBA8, straight alpha 255), written atomically.
    #[arg(long)]
    out: PathBuf,
}

/// What `--technique` names: a classification of the ray caster, or path tracing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TechniqueArg {
    /// The ray caster with this classification.
    RayCast(Technique),
    /// The path tracer.
    PathTraced,
}

/// Paths per pixel of `--technique pathtraced` without `--samples` (or the preset's).
const DEFAULT_SAMPLES: u32 = 64;

fn parse_technique_arg(name: &str) -> Result<TechniqueArg, String> {
    if name == "pathtraced" {
        return Ok(TechniqueArg::PathTraced);
    }
    parse_technique(name).map(TechniqueArg::RayCast)
}

impl RenderArgs {
    /// The classification `--technique` asks for (`None`: the preset's). Path tracing
    /// classifies through the 2D TF when the preset's technique is `tf2d`, else the 1D TF.
    fn technique_for(&self, preset: &Preset) -> Technique {
        match self.technique {
            Some(TechniqueArg::RayCast(t)) => t,
            Some(TechniqueArg::PathTraced) if preset.render.technique == Technique::Tf2d => {
                Technique::Tf2d
            }
            Some(TechniqueArg::PathTraced) => Technique::Post,
            None => preset.render.technique,
        }
    }
}

fn parse_technique(name: &str) -> Result<Technique, String> {
    Technique::from_name(name).ok_or_else(|| {
        format!(
            "unknown technique {name:?}; one of pre, post, preintegrated, tf2d, iso, mip, \
             minip, average, pathtraced"
        )
    })
}

fn parse_positive(text: &str) -> Result<f64, String> {
    let v: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err("need a positive number".to_owned())
    }
}

fn parse_non_negative(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a finite number ≥ 0")),
    }
}

fn parse_finite(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{text:?} is not a finite number")),
    }
}

fn parse_angles(text: &str) -> Result<[f64; 2], String> {
    let Some((a, b)) = text.split_once(',') else {
        return Err(format!("{text:?}: expected AZ,EL in degrees"));
    };
    Ok([parse_finite(a)?, parse_finite(b)?])
}

fn parse_light_size(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 170.0 => Ok(v),
        _ => Err(format!("{text:?} is not an angle in (0, 170] degrees")),
    }
}

fn parse_unit(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("{text:?} is not a number in [0, 1]")),
    }
}

fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let Some((w, h)) = text.split_once(['x', 'X', '×']) else {
        return Err(format!("{text:?}: expected WxH, e.g. 512x512"));
    };
    let parse = |s: &str| -> Result<u32, String> {
        match s.trim().parse::<u32>() {
            Ok(n) if (1..=16384).contains(&n) => Ok(n),
            _ => Err(format!(
                "{text:?}: sides must be whole numbers in 1..=16384"
            )),
        }
    };
    Ok([parse(w)?, parse(h)?])
}

fn parse_rgb(text: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = text.split(',').collect();
    let &[r, g, b] = parts.as_slice() else {
        return Err(format!("{text:?}: expected R,G,B"));
    };
    let parse = |s: &str| -> Result<f32, String> {
        match s.trim().parse::<f32>() {
            Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
            _ => Err(format!("{text:?}: each channel must be a number in [0, 1]")),
        }
    };
    Ok([parse(r)?, parse(g)?, parse(b)?])
}

fn parse_bricking(text: &str) -> Result<Bricking, String> {
    match text {
        "auto" => Ok(Bricking::WhenTooLarge),
        "always" => Ok(Bricking::Always),
        "never" => Ok(Bricking::Never),
        _ => Err(format!("{text:?}: expected auto, always or never")),
    }
}

fn parse_on_off(text: &str) -> Result<bool, String> {
    match text {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("{text:?}: expected on or off")),
    }
}

/// Boxed, as `parse_clip`: keeps `RenderArgs` small beside the other subcommands.
fn parse_light(text: &str) -> Result<Box<Light>, String> {
    if text == "headlight" {
        return Ok(Box::new(Light::Headlight));
    }
    let parts = parse_numbers(text)?;
    let &[x, y, z] = parts.as_slice() else {
        return Err(format!("{text:?}: expected headlight or X,Y,Z"));
    };
    if !(x.is_finite() && y.is_finite() && z.is_finite()) || x == 0.0 && y == 0.0 && z == 0.0 {
        return Err(format!(
            "{text:?}: the direction must be finite and non-zero"
        ));
    }
    Ok(Box::new(Light::Fixed {
        direction: [x, y, z],
    }))
}

/// Comma-separated numbers.
fn parse_numbers(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|e| format!("{text:?}: {e}"))
        })
        .collect()
}

/// Boxed: keeps `RenderArgs` small beside the other subcommands.
fn parse_clip(text: &str) -> Result<Box<ClipBox>, String> {
    let parts = parse_numbers(text)?;
    let &[x0, y0, z0, x1, y1, z1] = parts.as_slice() else {
        return Err(format!("{text:?}: expected X0,Y0,Z0,X1,Y1,Z1"));
    };
    let clip = ClipBox {
        min: [x0, y0, z0],
        max: [x1, y1, z1],
    };
    for axis in 0..3 {
        let (lo, hi) = (clip.min[axis], clip.max[axis]);
        if !((0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi) && lo < hi) {
            return Err(format!(
                "{text:?}: each axis needs 0 ≤ min < max ≤ 1 (axis {axis}: {lo}, {hi})"
            ));
        }
    }
    Ok(Box::new(clip))
}

fn parse_clip_plane(text: &str) -> Result<ClipPlane, String> {
    let parts = parse_numbers(text)?;
    let &[px, py, pz, nx, ny, nz] = parts.as_slice() else {
        return Err(format!("{text:?}: expected PX,PY,PZ,NX,NY,NZ"));
    };
    if !parts.iter().all(|v| v.is_finite()) || nx.abs() + ny.abs() + nz.abs() <= 0.0 {
        return Err(format!(
            "{text:?}: needs finite numbers and a non-zero normal"
        ));
    }
    Ok(ClipPlane {
        point: [px, py, pz],
        normal: [nx, ny, nz],
        enabled: true,
    })
}

fn parse_projection(text: &str) -> Result<Projection, String> {
    match text {
        "perspective" => Ok(Projection::Perspective),
        "orthographic" => Ok(Projection::Orthographic),
        _ => Err(format!("{text:?}: expected perspective or orthographic")),
    }
}

fn parse_view(text: &str) -> Result<AnatomicalView, String> {
    AnatomicalView::from_letter(text)
        .ok_or_else(|| format!("{text:?}: expected A, P, L, R, S or I"))
}

/// The camera: the named view (A for a patient volume) turned by azimuth and elevation, or
/// without one the default orbit.
fn camera(args: &RenderArgs, volume: &Volume) -> OrbitCamera {
    let patient = Placement::of(volume).patient;
    let view = args.view.or(patient.then_some(AnatomicalView::Anterior));
    let [azimuth_deg, elevation_deg] = if let Some(view) = view {
        let [a, e] = view.angles_deg();
        [
            a + args.azimuth.unwrap_or(0.0),
            e + args.elevation.unwrap_or(0.0),
        ]
    } else {
        let d = OrbitCamera::default();
        [
            args.azimuth.unwrap_or(d.azimuth_deg),
            args.elevation.unwrap_or(d.elevation_deg),
        ]
    };
    OrbitCamera {
        azimuth_deg,
        elevation_deg,
        zoom: args.zoom,
        pan: [0.0; 2],
    }
}

fn parse_filter(text: &str) -> Result<Filter, String> {
    match text {
        "trilinear" => Ok(Filter::Trilinear),
        "tricubic" => Ok(Filter::TricubicBspline),
        _ => Err(format!("{text:?}: expected trilinear or tricubic")),
    }
}

/// `texture` → true, `on-the-fly` → false.
fn parse_gradients(text: &str) -> Result<bool, String> {
    match text {
        "texture" => Ok(true),
        "on-the-fly" => Ok(false),
        _ => Err(format!("{text:?}: expected texture or on-the-fly")),
    }
}

fn parse_adapter(text: &str) -> Result<AdapterPreference, String> {
    match text {
        "hardware" => Ok(AdapterPreference::Hardware),
        "cpu" => Ok(AdapterPreference::Cpu),
        _ => Err(format!("{text:?}: expected hardware or cpu")),
    }
}

/// Renders and writes the image.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let progress = Progress::new();
    args.volume.check_channel_flag()?;
    let imported = args.preset.load()?;
    if !imported.preset.channels.is_empty() {
        let (scene, preset) = channel_scene(args, imported.preset, &progress)?;
        return run_scene(args, &scene, preset, &progress);
    }
    let bricked = match args.volume.volume.as_slice() {
        [spec] => crate::large_image::open_bricked(
            spec,
            args.bricks,
            max_texture_bytes(args),
            true,
            &progress,
        )?,
        _ => None,
    };
    let scene = match bricked {
        Some((stand_in, image)) => image.scene_volume(&Arc::new(stand_in)),
        None => SceneVolume::InMemory(Arc::new(args.volume.load(&progress)?)),
    };
    run_scene(args, &scene, imported.preset, &progress)
}

/// The scene of a preset with `channels`: every channel it shows, drawn together, or the one
/// channel it shows as a scalar volume with that channel's preset.
fn channel_scene(
    args: &RenderArgs,
    preset: Preset,
    progress: &Progress,
) -> anyhow::Result<(SceneVolume, Preset)> {
    let spec = &args.volume.volume[0];
    anyhow::ensure!(
        args.volume.channel.is_none(),
        "{}: --channel picks one channel, but the preset lists its channels (\"channels\"); \
         give one or the other",
        args.preset.path().display()
    );
    let image = args.volume.load_channels(progress)?;
    let drawn = DrawnChannels::of_preset(image.into_channels(), &preset)
        .map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    if let [(channel, volume)] = drawn.channels() {
        let one = preset
            .channel_preset(*channel)
            .ok_or_else(|| anyhow::anyhow!("{spec}: channel {channel} is not in the preset"))?;
        return Ok((SceneVolume::InMemory(Arc::clone(volume)), one));
    }
    Ok((SceneVolume::Channels(drawn), preset))
}

/// Renders `scene` with `preset`, writes the image and answers the queries.
fn run_scene(
    args: &RenderArgs,
    scene: &SceneVolume,
    preset: Preset,
    progress: &Progress,
) -> anyhow::Result<()> {
    let volume = scene.volume();
    let label_styles = preset.labels.clone();
    let mut frame = prepare(args, scene, preset, progress)?;
    attach_labels(args, &mut frame, volume, &label_styles, progress)?;
    let mut frame_ms = Vec::with_capacity(args.frames as usize);
    let mut image = None;
    for _ in 0..args.frames {
        let start = Instant::now();
        image = Some(frame.draw()?);
        frame_ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    // An error outside the renderer's scopes (or a lost device) fails the command, not the
    // process.
    let image = frame
        .gpu
        .finish(Ok(image))
        .with_context(|| format!("{}: cannot render", volume.name()))?;
    let Some(image) = image else {
        anyhow::bail!("no frame was rendered");
    };
    crate::png::write_rgba8(&args.out, image.size, &image.rgba8)?;
    super::render_query::run(
        &mut frame.renderer,
        volume,
        &frame.params,
        args.probe,
        args.visibility.as_deref(),
        args.time,
    )?;
    if args.time {
        print_times(
            args,
            &mut frame.renderer,
            &frame.params,
            &frame_ms,
            &frame.gpu.device.adapter_info().name,
        )?;
    }
    Ok(())
}

/// One frame of `voltf render` for a volume and a preset already in memory (the Python
/// module's `render`): the same recipe, tables, camera and renderer as [`run`], `args`' volume,
/// preset and output paths unused. Returns the size and the RGBA8 pixels (rows from the top).
pub fn render_image(
    args: &RenderArgs,
    volume: Arc<Volume>,
    preset: Preset,
) -> anyhow::Result<([u32; 2], Vec<u8>)> {
    anyhow::ensure!(
        preset.channels.is_empty(),
        "the preset lists channels (\"channels\"): give the image's channels (voltf.load_channels)"
    );
    render_scene_image(args, &SceneVolume::InMemory(volume), preset)
}

/// [`render_image`] of a multi-channel image (its channels, one grid, in order) with a preset
/// whose `channels` say what is drawn (the Python module's `render` of a channel list).
pub fn render_channels_image(
    args: &RenderArgs,
    channels: Vec<Volume>,
    preset: Preset,
) -> anyhow::Result<([u32; 2], Vec<u8>)> {
    anyhow::ensure!(
        !preset.channels.is_empty(),
        "the preset lists no channels: give one volume, or a preset with \"channels\""
    );
    let drawn = DrawnChannels::of_preset(channels, &preset).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let [(channel, volume)] = drawn.channels() {
        let one = preset
            .channel_preset(*channel)
            .ok_or_else(|| anyhow::anyhow!("channel {channel} is not in the preset"))?;
        return render_scene_image(args, &SceneVolume::InMemory(Arc::clone(volume)), one);
    }
    render_scene_image(args, &SceneVolume::Channels(drawn), preset)
}

/// One frame of `scene` with `preset` (and `args`' label map): the size and the pixels.
fn render_scene_image(
    args: &RenderArgs,
    scene: &SceneVolume,
    preset: Preset,
) -> anyhow::Result<([u32; 2], Vec<u8>)> {
    let progress = Progress::new();
    let label_styles = preset.labels.clone();
    let mut frame = prepare(args, scene, preset, &progress)?;
    attach_labels(args, &mut frame, scene.volume(), &label_styles, &progress)?;
    let image = frame.draw();
    let image = frame
        .gpu
        .finish(Ok(image))
        .with_context(|| format!("{}: cannot render", scene.volume().name()))??;
    Ok((image.size, image.rgba8))
}

/// `voltf render`'s arguments from words as its command line has them (after `render`), for
/// callers that are not the command line (the Python module): the same flags, defaults and
/// checks; a usage error is clap's message.
pub fn render_args(words: &[String]) -> anyhow::Result<RenderArgs> {
    #[derive(clap::Parser)]
    #[command(name = "voltf render")]
    struct Words {
        #[command(flatten)]
        args: RenderArgs,
    }
    let words = std::iter::once("render".to_owned()).chain(words.iter().cloned());
    // clap's first line ("error: unexpected argument '--viewx' found") is the message.
    let parsed = <Words as clap::Parser>::try_parse_from(words).map_err(|e| {
        let text = e.render().to_string();
        let line = text.lines().next().unwrap_or_default();
        anyhow::anyhow!("{}", line.trim_start_matches("error: "))
    })?;
    Ok(parsed.args)
}

fn max_texture_bytes(args: &RenderArgs) -> u64 {
    args.max_texture_mib
        .map_or(DEFAULT_MAX_TEXTURE_BYTES, |mib| (mib * 1_048_576.0) as u64)
}

/// A renderer with the scene uploaded and the frame's parameters.
struct Prepared {
    gpu: GpuContext,
    renderer: Renderer,
    params: RenderParams,
}

impl Prepared {
    /// One frame: ray cast, or path-traced.
    fn draw(&mut self) -> Result<voltf_render::Image, voltf_render::RenderError> {
        match &self.params.path_trace {
            Some(trace) => self.renderer.render_path_traced(&self.params, trace),
            None => self.renderer.render(&self.params),
        }
    }
}

/// The preset with the command line's overrides, the tables, the camera, a headless GPU and a
/// renderer with everything uploaded.
fn prepare(
    args: &RenderArgs,
    scene: &SceneVolume,
    mut preset: Preset,
    progress: &Progress,
) -> anyhow::Result<Prepared> {
    let volume = scene.volume();
    let technique = args.technique_for(&preset);
    apply_overrides(args, &mut preset);
    let tracing_flags = args.samples.is_some()
        || args.bounces.is_some()
        || args.area_light.is_some()
        || args.area_light_intensity.is_some()
        || args.area_light_direction.is_some()
        || args.area_light_size.is_some();
    if !preset.render.path_tracing.enabled && tracing_flags {
        anyhow::bail!("--samples, --bounces and --area-light… are for --technique pathtraced");
    }
    let view = View {
        camera: camera(args, volume),
        size: args.size,
    };
    if args.view.is_some() && !Placement::of(volume).patient {
        common::note(
            Path::new(volume.name()),
            "the volume has no patient frame: the view letters take its axes as the scene's \
             (A looks from +z, L from +x, S from +y)",
        );
    }
    let recipe = Recipe::new(volume, &preset, technique);
    let mut tables = recipe_tables(args, &recipe, volume, progress)?;
    if let SceneVolume::Channels(drawn) = scene {
        tables = tables.with_channels(
            channel_tables(args, &preset, drawn, technique, progress)?,
            1,
        );
    }
    let params = frame_params(args, &recipe, &view)?;
    prepare_gpu(args, scene, &tables, &params)
}

/// `--labels`' map on `frame`'s renderer, drawn as `styles` (the preset's `labels`) or
/// `--label-colors` say; refused for frames that draw no label surfaces.
fn attach_labels(
    args: &RenderArgs,
    frame: &mut Prepared,
    volume: &Volume,
    styles: &[voltf_core::preset::LabelStyle],
    progress: &Progress,
) -> anyhow::Result<()> {
    let Some(spec) = &args.labels else {
        return Ok(());
    };
    if frame.params.technique.is_intensity_projection() || frame.params.path_trace.is_some() {
        anyhow::bail!(
            "--labels draws label surfaces in the ray cast's post, preintegrated, pre and tf2d \
             frames; not in an intensity projection or a path-traced frame"
        );
    }
    super::render_labels::attach(
        &mut frame.renderer,
        volume,
        spec,
        args.label_colors.as_deref(),
        styles,
        progress,
    )
}

/// The tables of every channel `drawn` shows, from `preset` (with the command line's
/// overrides): each channel's LUT, its pre-integrated table for the pre-integrated technique,
/// and its 2D TF for the 2D TF technique.
fn channel_tables(
    args: &RenderArgs,
    preset: &Preset,
    drawn: &DrawnChannels,
    technique: Technique,
    progress: &Progress,
) -> anyhow::Result<ChannelTables> {
    let fields = if technique == Technique::Tf2d {
        channel_fields(preset, drawn, progress).map_err(|_| anyhow::anyhow!("cancelled"))?
    } else {
        FieldRanges::default()
    };
    let recipes = channel_recipes(preset, drawn, technique, &fields);
    let (tables, failed) = ChannelTables::build(recipes, technique, progress);
    if let Some(e) = failed {
        anyhow::bail!(
            "{}: cannot pre-integrate preset {:?}: {e}",
            args.preset.path().display(),
            preset.name
        );
    }
    Ok(tables)
}

/// `preset` with the command line's overrides of its render settings.
fn apply_overrides(args: &RenderArgs, preset: &mut Preset) {
    if let Some(step) = args.step {
        preset.render.step = step;
    }
    if let Some(projection) = args.projection {
        preset.render.projection = projection;
    }
    if let Some(jitter) = args.jitter {
        preset.render.jitter = Some(jitter);
    }
    // `--technique pathtraced` path-traces (64 paths per pixel unless the preset or
    // `--samples` says); another technique ray casts.
    let tracing = &mut preset.render.path_tracing;
    match args.technique {
        Some(TechniqueArg::PathTraced) if !tracing.enabled => {
            tracing.enabled = true;
            tracing.samples = DEFAULT_SAMPLES;
        }
        Some(TechniqueArg::RayCast(_)) => tracing.enabled = false,
        _ => {}
    }
    tracing.samples = args.samples.unwrap_or(tracing.samples);
    tracing.bounces = args.bounces.unwrap_or(tracing.bounces);
    let light = &mut tracing.light;
    let light_flags = args.area_light_intensity.is_some()
        || args.area_light_direction.is_some()
        || args.area_light_size.is_some();
    light.enabled = args.area_light.unwrap_or(light.enabled || light_flags);
    light.intensity = args.area_light_intensity.unwrap_or(light.intensity);
    if let Some([azimuth, elevation]) = args.area_light_direction {
        (light.azimuth_deg, light.elevation_deg) = (azimuth, elevation);
    }
    light.size_deg = args.area_light_size.unwrap_or(light.size_deg);
    let lighting = &mut preset.render.shading;
    lighting.shadows.enabled = args.shadows.unwrap_or(lighting.shadows.enabled);
    lighting.shadows.strength = args.shadow_strength.unwrap_or(lighting.shadows.strength);
    lighting.shadows.softness = args.shadow_softness.unwrap_or(lighting.shadows.softness);
    let ao = &mut lighting.ambient_occlusion;
    ao.enabled = args.ao.unwrap_or(ao.enabled);
    ao.radius = args.ao_radius.unwrap_or(ao.radius);
    ao.strength = args.ao_strength.unwrap_or(ao.strength);
    let environment = &mut lighting.environment;
    match args.environment.as_deref() {
        Some("off") => environment.enabled = false,
        Some(map) => {
            environment.enabled = true;
            map.clone_into(&mut environment.map);
            lighting.enabled = true;
        }
        None => {}
    }
    let environment = &mut lighting.environment;
    environment.strength = args.environment_strength.unwrap_or(environment.strength);
    environment.rotation_deg = args
        .environment_rotation
        .unwrap_or(environment.rotation_deg);
    lighting.enabled = args.shading.unwrap_or(lighting.enabled);
}

/// A headless GPU and a renderer of `scene` with `tables` uploaded.
fn prepare_gpu(
    args: &RenderArgs,
    scene: &SceneVolume,
    tables: &SceneTables,
    params: &RenderParams,
) -> anyhow::Result<Prepared> {
    let volume = scene.volume();
    let gpu = GpuContext::headless(
        args.adapter,
        RendererOptions {
            max_texture_bytes: max_texture_bytes(args),
            gradient_texture: args
                .gradients
                .unwrap_or(RendererOptions::default().gradient_texture),
            bricking: args.bricks,
            pack_neighbours: args.packed_texels,
            ..RendererOptions::default()
        },
    )?;
    let (renderer, params) = gpu
        .prepared(scene, tables, params)
        .with_context(|| format!("{}: cannot render", volume.name()))?;
    upload_notes(args, &renderer, volume);
    if params.technique.is_intensity_projection()
        && (params.shadows.is_some() || params.occlusion.is_some())
    {
        common::note(
            args.preset.path(),
            "shadows and ambient occlusion light the DVR techniques; an intensity projection \
             shows values, not light",
        );
    }
    Ok(Prepared {
        gpu,
        renderer,
        params,
    })
}

/// The recipe's tables for one frame: the 2D TF over the volume's gradient magnitudes (as the
/// 2D histogram's axis) and the pre-integrated table, with notes on the iso-surfaces.
fn recipe_tables(
    args: &RenderArgs,
    recipe: &Recipe,
    volume: &Volume,
    progress: &Progress,
) -> anyhow::Result<SceneTables> {
    let ranges = if recipe.technique() == Technique::Tf2d {
        let gradient_max = voltf_core::gradient::max_gradient_magnitude(volume, progress)
            .map_err(|_| anyhow::anyhow!("cancelled"))?;
        let tf = &recipe.preset.tf2d;
        let reads_second = [Some(tf.axis), tf.third].contains(&Some(Axis::SecondDerivative));
        if reads_second {
            FieldRanges::of(volume, gradient_max)
        } else {
            FieldRanges::gradient(gradient_max)
        }
    } else {
        FieldRanges::default()
    };
    let preset = &recipe.preset;
    let table = match &recipe.table {
        Some(spec) => {
            if recipe.technique() == Technique::Iso && preset.iso.iter().all(|s| !s.enabled) {
                common::note(args.preset.path(), "the preset has no enabled iso-surface");
            }
            if recipe.unshaded_iso > 0 {
                common::note(
                    args.preset.path(),
                    &format!(
                        "{} iso-surfaces; shading uses the crossing gradient for the first \
                         {MAX_SHADED_ISO_VALUES}, the segment average for the others",
                        recipe.shaded_iso.len() + recipe.unshaded_iso
                    ),
                );
            }
            Some(common::preintegrate_preset(
                args.preset.path(),
                &preset.name,
                &spec.tf,
                &spec.iso,
                &spec.params,
                progress,
            )?)
        }
        None => None,
    };
    let environment = match &recipe.environment {
        Some(source) => {
            let start = Instant::now();
            let map = source.map()?;
            let read_ms = start.elapsed().as_secs_f64() * 1e3;
            let start = Instant::now();
            let prefiltered = Prefiltered::new(&map);
            if args.time {
                print_line(&format!(
                    "environment: {} ({}×{}) read in {read_ms:.1} ms, pre-filtered in {:.1} ms",
                    source.text(),
                    map.width(),
                    map.height(),
                    start.elapsed().as_secs_f64() * 1e3
                ));
            }
            Some(Versioned::once(1, prefiltered))
        }
        None => None,
    };
    Ok(SceneTables::of_recipe(recipe, &ranges, table, 1).with_environment(environment))
}

/// The recipe's frame for `view` with the command line's overrides.
fn frame_params(args: &RenderArgs, recipe: &Recipe, view: &View) -> anyhow::Result<RenderParams> {
    anyhow::ensure!(
        args.clip_planes.len() <= MAX_CLIP_PLANES,
        "--clip-plane: at most {MAX_CLIP_PLANES} planes, {} given",
        args.clip_planes.len()
    );
    let mut clip_planes = [ClipPlane::default(); MAX_CLIP_PLANES];
    clip_planes[..args.clip_planes.len()].copy_from_slice(&args.clip_planes);
    let base = recipe.params(view);
    Ok(RenderParams {
        shading: args.shading.unwrap_or(base.shading),
        light: args.light.as_deref().copied().unwrap_or(base.light),
        clip: args.clip.as_deref().copied().unwrap_or_default(),
        clip_planes,
        outline: args.outline,
        filter: args.filter,
        empty_space_skipping: args.empty_space_skipping,
        background: args.background.unwrap_or(base.background),
        ..base
    })
}

/// Notes on how the volume was uploaded (gradients, filtering, downsampling).
fn upload_notes(args: &RenderArgs, renderer: &Renderer, volume: &Volume) {
    // A multi-channel view takes every channel's gradient by central differences.
    if args
        .gradients
        .unwrap_or(RendererOptions::default().gradient_texture)
        && !renderer.has_gradient_texture()
        && renderer.channels() == 1
    {
        common::note(
            Path::new(volume.name()),
            "the gradient texture would exceed the texture budget; gradients by central \
             differences (slower)",
        );
    }
    if args.filter == Filter::TricubicBspline && !renderer.tricubic_uses_sampler() {
        common::note(
            Path::new(volume.name()),
            "this voxel type is not filterable on the device: the tricubic filter's eight \
             trilinear fetches are computed in the shader (same image, slower)",
        );
    }
    let uploaded = renderer.volume_texture();
    if uploaded.downsample > 1 {
        common::note(
            Path::new(volume.name()),
            &format!(
                "downsampled by {} to {}×{}×{} voxels to fit the device",
                uploaded.downsample, uploaded.dims[0], uploaded.dims[1], uploaded.dims[2]
            ),
        );
    }
}

/// `--time`'s lines: the frame time, the bricks, the lighting build and empty space.
fn print_times(
    args: &RenderArgs,
    renderer: &mut Renderer,
    params: &RenderParams,
    frame_ms: &[f64],
    adapter: &str,
) -> anyhow::Result<()> {
    let mut frame_ms = frame_ms.to_vec();

    {
        frame_ms.sort_by(f64::total_cmp);
        let median = frame_ms[frame_ms.len() / 2];
        let technique = if let Some(trace) = params.path_trace {
            let samples = trace.samples;
            let paths = f64::from(samples) * f64::from(args.size[0]) * f64::from(args.size[1]);
            format!(
                "pathtraced ({} classification, {samples} paths per pixel, {:.0} ns per path)",
                params.technique.name(),
                median * 1e6 / paths
            )
        } else {
            params.technique.name().to_owned()
        };
        print_line(&format!(
            "render: {}×{} {technique} median {median:.2} ms over {} frames ({})",
            args.size[0],
            args.size[1],
            frame_ms.len(),
            adapter
        ));
        if let (Some(status), Some(pool)) =
            (renderer.last_frame().bricks, &renderer.gpu_volume().pool)
        {
            print_line(&format!(
                "bricks: {} of {} wanted resident ({} at full resolution), {} slots of {}³ \
                 voxels, page table {}×{}×{}",
                status.resident,
                status.wanted,
                status.wanted_full_resolution,
                status.slots,
                voltf_render::volume::brick_pool::SLOT_EDGE,
                pool.page_grid[0],
                pool.page_grid[1],
                pool.page_grid[2]
            ));
        }
        // The path tracer's light is the environment, not the light volumes.
        if params.path_trace.is_none()
            && let Some(build) = renderer.lighting_build_time(params)?
        {
            print_line(&format!(
                "lighting: {}{}{} built in {:.2} ms",
                if params.shadows.is_some() {
                    "light volume"
                } else {
                    ""
                },
                if params.shadows.is_some() && params.occlusion.is_some() {
                    " and "
                } else {
                    ""
                },
                if params.occlusion.is_some() {
                    "occlusion volume"
                } else {
                    ""
                },
                build.as_secs_f64() * 1e3
            ));
        }
        if let Some(empty) = renderer.last_frame().empty_bricks {
            let bricks = renderer
                .gpu_volume()
                .bricks
                .for_filter(args.filter == Filter::TricubicBspline);
            print_line(&format!(
                "empty space: {:.1} % of {} bricks of {}³ texels empty{} (ranges built in {:.1} ms, \
                 occupancy and distances in {:.1} ms)",
                100.0 * empty,
                bricks.len(),
                bricks.brick,
                if empty < voltf_render::MIN_EMPTY_FRACTION {
                    ", too few to leap"
                } else {
                    ""
                },
                renderer.gpu_volume().bricks.build_time.as_secs_f64() * 1e3,
                renderer.last_frame().occupancy_ms.unwrap_or(0.0)
            ));
        }
    }
    Ok(())
}

impl RenderArgs {
    /// The volume to render.
    pub fn volume_args(&self) -> &VolumeArgs {
        &self.volume
    }

    /// Where the preset comes from.
    pub fn preset_source(&self) -> &PresetSource {
        &self.preset
    }

    /// The output path (`voltf balance`: the balanced preset).
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Whether `--time` was given.
    pub fn time(&self) -> bool {
        self.time
    }
}

/// One view prepared once whose preset can change: its visibility histogram for successive
/// presets on one device and renderer (`voltf balance`).
pub struct ViewSession {
    prepared: Prepared,
    technique: Technique,
}

impl ViewSession {
    /// The view `args` describe of `scene`, drawn with `preset` (and the overrides `args`
    /// give).
    pub fn open(
        args: &RenderArgs,
        scene: &SceneVolume,
        preset: Preset,
        progress: &Progress,
    ) -> anyhow::Result<Self> {
        let technique = args.technique_for(&preset);
        Ok(Self {
            prepared: prepare(args, scene, preset, progress)?,
            technique,
        })
    }

    /// The classification the view draws with.
    pub fn technique(&self) -> Technique {
        self.prepared.params.technique
    }

    /// The frame's visibility histogram with `preset`'s tables (the same overrides applied),
    /// over the volume's finite range.
    pub fn visibility(
        &mut self,
        args: &RenderArgs,
        scene: &SceneVolume,
        preset: &Preset,
        progress: &Progress,
    ) -> anyhow::Result<VisibilityHistogram> {
        let volume = scene.volume();
        let mut preset = preset.clone();
        apply_overrides(args, &mut preset);
        let recipe = Recipe::new(volume, &preset, self.technique);
        let tables = recipe_tables(args, &recipe, volume, progress)?;
        let prepared = &mut self.prepared;
        Uploaded::default()
            .sync(
                &mut prepared.renderer,
                volume,
                &tables,
                prepared.params.technique,
            )
            .with_context(|| format!("{}: cannot upload the tables", volume.name()))?;
        let visibility = prepared
            .renderer
            .visibility(&prepared.params, super::render_query::bin_range(volume));
        prepared
            .gpu
            .finish(visibility)
            .with_context(|| format!("{}: cannot compute the visibility", volume.name()))
    }
}
