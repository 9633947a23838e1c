//! What a frame depends on besides the volume and its tables ([`RenderParams`]: camera,
//! technique, step, shading, light, clip box, outline, filter), and how a renderer uploads its
//! volume ([`RendererOptions`]).

use crate::scene::camera::OrbitCamera;
use voltf_core::preset::{Light, Projection, Technique};

/// The default budget for one volume texture (or brick pool): 1 GiB.
pub const DEFAULT_MAX_TEXTURE_BYTES: u64 = 1 << 30;

/// The most samples one ray takes, whatever the step.
pub const MAX_STEPS_PER_RAY: u32 = 1 << 20;

/// The bounding-box outline's width, pixels.
pub const OUTLINE_WIDTH_PX: f32 = 1.5;

/// The most iso values the shader knows for shading at the iso crossing.
pub const MAX_SHADED_ISO_VALUES: usize = 4;

/// How the scalar field is reconstructed between voxels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// Trilinear interpolation (interpolating, C0).
    #[default]
    Trilinear,
    /// The tricubic uniform B-spline (approximating, C2) from eight trilinear fetches (Sigg &
    /// Hadwiger). Where the volume's format is filterable the fetches use the linear sampler,
    /// else each is eight `textureLoad`s and trilinear weights in the shader (slower; see
    /// [`Renderer::tricubic_uses_sampler`](crate::Renderer::tricubic_uses_sampler)).
    TricubicBspline,
}

/// An axis-aligned box in volume-normalized coordinates ([0, 1]³ is the whole volume).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipBox {
    /// The minimum corner.
    pub min: [f64; 3],
    /// The maximum corner.
    pub max: [f64; 3],
}

impl Default for ClipBox {
    fn default() -> Self {
        Self {
            min: [0.0; 3],
            max: [1.0; 3],
        }
    }
}

/// A clip plane in volume-normalized coordinates: it keeps the side its normal points to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipPlane {
    /// A point on the plane.
    pub point: [f64; 3],
    /// The normal (any non-zero length), towards the kept side.
    pub normal: [f64; 3],
    /// Whether the plane clips.
    pub enabled: bool,
}

impl Default for ClipPlane {
    fn default() -> Self {
        Self {
            point: [0.5; 3],
            normal: [1.0, 0.0, 0.0],
            enabled: false,
        }
    }
}

/// Blinn–Phong coefficients (headlight).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlinnPhong {
    /// Ambient coefficient.
    pub ambient: f32,
    /// Diffuse coefficient.
    pub diffuse: f32,
    /// Specular coefficient.
    pub specular: f32,
    /// Specular exponent.
    pub shininess: f32,
}

impl Default for BlinnPhong {
    fn default() -> Self {
        Self {
            ambient: 0.2,
            diffuse: 0.7,
            specular: 0.3,
            shininess: 32.0,
        }
    }
}

/// Environment lighting of a frame: the renderer's environment
/// ([`Renderer::set_environment`](crate::Renderer::set_environment)) replaces the light's
/// Blinn–Phong terms in shaded frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvironmentParams {
    /// The radiance scale, ≥ 0.
    pub strength: f32,
    /// Turns the environment about up, degrees.
    pub rotation_deg: f64,
    /// The environment fixed to the camera instead of the scene.
    pub follow_camera: bool,
}

/// How a path-traced frame is sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathTrace {
    /// Paths per pixel of the converged frame.
    pub samples: u32,
    /// Scatterings before a path ends.
    pub max_bounces: u32,
    /// The gradient magnitude, as a fraction of the volume's largest, at and above which a
    /// collision always scatters off a surface (Lambertian around the gradient); below it
    /// with the probability |∇| / (fraction · largest), else through the isotropic phase
    /// function.
    pub surface_fraction: f64,
    /// Seeds the random numbers: the same seed, the same frame.
    pub seed: u32,
    /// The area light beside the environment; `None`: the environment alone.
    pub light: Option<voltf_core::preset::AreaLight>,
}

/// Volumetric shadows of a frame (`light_volume`): each sample's light is scaled by the light's
/// transmittance from the volume's boundary to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shadows {
    /// How much of the light a fully opaque occluder takes away, [0, 1].
    pub strength: f32,
    /// Forward scattering (translucency): the per-voxel blur of the light as it travels, in
    /// [0, 1] texels. 0 gives hard shadows.
    pub softness: f32,
}

/// Ambient occlusion of a frame (`light_volume`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Occlusion {
    /// How far occluders count, world units.
    pub radius_world: f64,
    /// How much full occlusion darkens, [0, 1].
    pub strength: f32,
}

/// Everything one frame depends on besides the volume and the tables.
#[derive(Clone, Copy, Debug, PartialEq)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "independent switches of one frame, as the CLI's flags"
)]
pub struct RenderParams {
    /// Width and height, pixels.
    pub size: [u32; 2],
    /// The camera.
    pub camera: OrbitCamera,
    /// Classification.
    pub technique: Technique,
    /// Distance between samples along the ray, world units. The pre-integrated table must
    /// have been computed for this step.
    pub step_len_world: f64,
    /// The world distance at which a TF opacity is reached: post-classification corrects each
    /// sample's opacity to 1 − (1 − a)^(step / this). Pre-integrated tables carry their own
    /// (set in `PreintParams`), so the table must have been computed with the same value.
    pub opacity_unit_distance: f64,
    /// Blinn–Phong shading from on-the-fly central differences. Post- and pre-classification
    /// and the 2D TF shade each sample with its gradient; a pre-integrated segment is shaded
    /// with the gradient at its iso crossing when it crosses one of the values given to
    /// [`Renderer::set_iso_values`](crate::Renderer::set_iso_values), else with the average of its front and back gradients
    /// (the front one kept from the previous sample; a segment after an unshaded one has only
    /// its back gradient). One gradient per shaded sample in every technique.
    pub shading: bool,
    /// The shading coefficients.
    pub lighting: BlinnPhong,
    /// The light: a headlight, or fixed in the scene (the direction its rays travel).
    pub light: Light,
    /// Rays march only through this box (intersected with the volume's).
    pub clip: ClipBox,
    /// … and only on the kept side of each enabled plane.
    /// (Six, [`MAX_CLIP_PLANES`](crate::MAX_CLIP_PLANES): the literal works around a rustc
    /// 1.95 ICE on closures copying a struct whose array length is a path constant.)
    pub clip_planes: [ClipPlane; 6],
    /// Draw the volume box's edges in this colour (linear RGB), [`OUTLINE_WIDTH_PX`] wide:
    /// edges where rays enter the box are drawn over the volume, edges where they leave it are
    /// drawn behind it, so material in front dims them and opaque material hides them.
    pub outline: Option<[f32; 3]>,
    /// The scalar reconstruction filter. A tricubic frame takes its gradients from central
    /// differences of the B-spline, not from the gradient texture.
    pub filter: Filter,
    /// When the frame's step differs from the pre-integrated table's, rescale the table's
    /// entries instead of failing with [`RenderError::StepMismatch`](crate::RenderError::StepMismatch): for a table computed
    /// at d and a frame at d′, α′ = 1 − (1 − α)^(d′/d), C′ = C·α′/α. Exact for constant
    /// segments (the table's diagonal); elsewhere it treats the segment as homogeneous, which
    /// it is not. Meant for the UI while the exact table is recomputed;
    /// [`Renderer::last_frame`](crate::Renderer::last_frame) says whether the frame was rescaled.
    pub allow_table_rescale: bool,
    /// Jitter each ray's start by a deterministic per-pixel fraction of the step.
    pub jitter: bool,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Rays leap over bricks the classification leaves empty (post, pre, pre-integrated, iso
    /// and the 2D TF; the intensity projections read every sample). The image is the same
    /// either way (`tests/tests/gpu/skipping.rs`); only the time differs.
    pub empty_space_skipping: bool,
    /// Volumetric shadows from [`RenderParams::light`] (a headlight's travel along the view
    /// direction); `None`: off. Not for the intensity projections.
    pub shadows: Option<Shadows>,
    /// Ambient occlusion; `None`: off. Not for the intensity projections.
    pub occlusion: Option<Occlusion>,
    /// Let the light volume lag: keep one built for another light direction or softness
    /// instead of rebuilding it for this frame (the viewport sets it while the camera moves, so
    /// a headlight's shadows follow when the view settles); a new classification rebuilds it
    /// anyway.
    pub lighting_may_lag: bool,
    /// Background colour, linear RGB in [0, 1].
    pub background: [f32; 3],
    /// Light shaded frames by the environment instead of [`RenderParams::light`]'s
    /// Blinn–Phong terms; `None`: the light.
    pub environment: Option<EnvironmentParams>,
    /// Path-trace the frame ([`Renderer::render_path_traced`](crate::Renderer::render_path_traced),
    /// or pass by pass in a viewport) instead of ray casting it; `None`: ray cast.
    pub path_trace: Option<PathTrace>,
}

impl Default for RenderParams {
    fn default() -> Self {
        Self {
            size: [512, 512],
            camera: OrbitCamera::default(),
            technique: Technique::Post,
            step_len_world: 1.0,
            opacity_unit_distance: 1.0,
            shading: false,
            lighting: BlinnPhong::default(),
            light: Light::Headlight,
            clip: ClipBox::default(),
            clip_planes: [ClipPlane::default(); 6],
            outline: None,
            filter: Filter::Trilinear,
            allow_table_rescale: false,
            jitter: false,
            projection: Projection::Perspective,
            empty_space_skipping: true,
            shadows: None,
            occlusion: None,
            lighting_may_lag: false,
            background: [0.0; 3],
            environment: None,
            path_trace: None,
        }
    }
}

/// When a volume is uploaded as bricks behind a page table
/// ([`BrickPool`](crate::volume::brick_pool::BrickPool)) rather than as one texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bricking {
    /// Never: a volume that does not fit is box downsampled.
    Never,
    /// When the volume exceeds the texture budget or the device's 3D texture size (the default):
    /// the pool renders it at full resolution where the budget allows.
    WhenTooLarge,
    /// Always (tests and comparisons).
    Always,
}

/// How a [`Renderer`](crate::Renderer) uploads and reads its volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererOptions {
    /// The byte budget of the volume texture (or of the brick pool); a volume that does not
    /// fit is bricked ([`Bricking`]) or else box downsampled until it fits.
    pub max_texture_bytes: u64,
    /// When the volume is kept as bricks in a pool instead of one texture.
    pub bricking: Bricking,
    /// Filter the volume with a linear sampler, one fetch per sample, instead of eight
    /// `textureLoad`s and trilinear weights in the shader, where the format is filterable
    /// (`r8unorm`; `r32float` on a device with `FLOAT32_FILTERABLE`, which
    /// [`optional_features`](crate::device::optional_features) asks for). On by default: on
    /// lavapipe post-classified frames took half the time (`docs/PERFORMANCE.md`). The
    /// sampler's weights may carry less precision than the shader's (8 fractional bits on
    /// lavapipe and most GPUs): images differ by rounding.
    pub sampler_filtering: bool,
    /// Precompute the volume's gradients into an `rgba16float` texture (eight bytes per voxel,
    /// computed on the CPU when the renderer is made) for the 2D TF and shading, instead of
    /// central differences of the reconstructed field in the shader (six reconstructions per
    /// gradient). On by default: on lavapipe it made 2D TF and shaded frames about 3× faster
    /// (`docs/PERFORMANCE.md`). When the texture would exceed `max_texture_bytes` the renderer
    /// uses central differences ([`Renderer::has_gradient_texture`](crate::Renderer::has_gradient_texture) says which).
    pub gradient_texture: bool,
    /// On a CPU adapter (lavapipe, WARP), pack neighbouring voxels into one `rgba8unorm`
    /// texel ([`TexelPacking`](crate::TexelPacking): a u8 voxel's 2 × 2
    /// neighbourhood, or a 16-bit voxel and its +x neighbour), so that a trilinear sample is
    /// two or four `textureLoad`s, each one 32-bit gather, instead of the sampler's eight texel
    /// reads, which a CPU sampler makes one lane at a time. Four times the plain texture's
    /// bytes for u8 voxels, the same for 16-bit ones; used only at full resolution within
    /// `max_texture_bytes`, else the plain format. The images match the shader's own
    /// trilinear filter (`sampler_filtering` off) up to rounding. On by default
    /// (`docs/PERFORMANCE.md`).
    pub pack_neighbours: bool,
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            max_texture_bytes: DEFAULT_MAX_TEXTURE_BYTES,
            sampler_filtering: true,
            gradient_texture: true,
            pack_neighbours: true,
            bricking: Bricking::WhenTooLarge,
        }
    }
}

const _: () = assert!(crate::passes::raycast::MAX_CLIP_PLANES == 6);
