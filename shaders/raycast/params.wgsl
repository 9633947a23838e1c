// Volume ray casting, stage 1 of 6: the parameters (uniform block, pipeline overrides,
// bindings). The stages are joined in order — params, reconstruct, classify, shade, query,
// march — after fullscreen.wgsl (voltf-render's `shaders::RAYCAST`); `passes/raycast.rs` holds
// the Rust twin of `Params`, checked field by field against this one by naga reflection in a test.
//
// Spaces: clip (wgpu NDC, depth in [0, 1]), world (the volume box centred at the origin, extents
// dims × spacing), volume (texture coordinates, the box is [0, 1]³). The ray parameter t is a
// world distance from the near plane, so the step is in world units whatever the aspect.
//
// The tables are read with textureLoad and interpolated here: rgba32float is not filterable
// without an optional feature. The volume is filtered by the sampler where its format is
// filterable (SAMPLER: r8unorm, and r32float on a device with FLOAT32_FILTERABLE), else by
// eight textureLoads here; the rgba16float gradient texture always is.
//
// imports: none

struct Params {
    world_from_clip: mat4x4<f32>,
    volume_from_world: mat4x4<f32>,
    // Background colour (linear, [0, 1]).
    background_rgb: vec3<f32>,
    // The reconstructed volume channel c is the texel value c · volume_texel_scale +
    // volume_texel_offset (1 and 0 except for PACKED_SHORT_PAIR: 255 and the lowest voxel).
    volume_texel_scale: f32,
    // The clip box in volume space (already intersected with [0, 1]³).
    clip_lo: vec3<f32>,
    // 1: jitter each ray's start by a per-pixel fraction of the step.
    jitter: u32,
    clip_hi: vec3<f32>,
    volume_texel_offset: f32,
    eye_world: vec3<f32>,
    // The world size of one pixel at unit distance from the eye.
    pixel_world_per_distance: f32,
    // The volume box's world extent.
    extent_world: vec3<f32>,
    // Outline width, pixels (0: no outline).
    outline_width_px: f32,
    outline_rgb: vec3<f32>,
    // How many of iso_values are set.
    iso_count: u32,
    // Unit vector towards the light, world space (used when light_fixed is 1; else a headlight).
    to_light_world: vec3<f32>,
    light_fixed: u32,
    // 1 / (2 · voxel spacing), world units: central differences in data units per world unit.
    inv_two_spacing_world: vec3<f32>,
    // A sampled gradient-texture xyz times this is the gradient in texel units per world unit.
    gradient_scale: f32,
    // Up to four iso values in texel units (sorted), for shading at the iso crossing.
    iso_values: vec4<f32>,
    // The enabled clip planes (the first clip_plane_count), volume space: (n, w) keeps the
    // points x with dot(n, x) + w >= 0.
    clip_planes: array<vec4<f32>, 6>,
    // The target size in pixels.
    viewport_px: vec2<f32>,
    // TF coordinates u = texel · scale + offset: the 1D LUT, the pre-integrated table, the 2D
    // TF's value axis and its gradient-magnitude axis (|∇texel| · scale + offset).
    lut_scale: f32,
    lut_offset: f32,
    table_scale: f32,
    table_offset: f32,
    tf2d_value_scale: f32,
    tf2d_value_offset: f32,
    tf2d_gradient_scale: f32,
    tf2d_gradient_offset: f32,
    // The step (world units) and step / opacity unit distance (the opacity-correction exponent).
    step_len_world: f32,
    step_over_unit: f32,
    // The most steps a ray takes.
    max_steps: f32,
    // The table rescale exponent d′/d (1: the table was computed for this step).
    table_rescale: f32,
    // Blinn–Phong coefficients.
    ambient: f32,
    diffuse: f32,
    specular: f32,
    shininess: f32,
    clip_plane_count: u32,
    // The brick edge of the distance texture, volume texels.
    brick_voxels: f32,
    // The light grid (light_volume), texels per axis, and how much its shadow darkens.
    light_dims: vec3<u32>,
    shadow_strength: f32,
    // The occlusion grid (occlusion_volume), texels per axis, and how much it darkens.
    occlusion_dims: vec3<u32>,
    occlusion_strength: f32,
    // One light-grid slice towards the light, volume space: where a sample reads its light, so
    // that a surface is not shadowed by its own texel.
    light_bias: vec3<f32>,
    light_pad: f32,
    // Bricked volumes (BRICKED): the volume's full-resolution texels per axis, the brick edge B
    // in voxels (a pool slot holds B + 2: the brick and a one-voxel border), the page table's
    // bricks per axis (level-0 bricks) and the pool's slots per axis.
    volume_dims: vec3<f32>,
    brick_edge_voxels: u32,
    page_grid: vec3<u32>,
    brick_pad0: u32,
    pool_slots: vec3<u32>,
    brick_pad1: u32,
    // Environment lighting (ENVIRONMENT): the rows of environment_from_world (the map's frame,
    // y up, with the preset's rotation), the radiance scale, the specular look-up's fractional
    // layer and the texture's last layer.
    environment_x: vec3<f32>,
    environment_strength: f32,
    environment_y: vec3<f32>,
    environment_specular_layer: f32,
    environment_z: vec3<f32>,
    environment_last_layer: f32,
    // Multi-channel images (CHANNELS > 1; channels.wgsl): drawn channel i's LUT coordinate is
    // u = texel_i · channel_lut_scale[i] + channel_lut_offset[i] (row i of `lut`), its
    // pre-integrated table's likewise (rows i·n to i·n + n − 1 of `table`).
    channel_lut_scale: vec4<f32>,
    channel_lut_offset: vec4<f32>,
    channel_table_scale: vec4<f32>,
    channel_table_offset: vec4<f32>,
    // Label maps (LABELS; labels.wgsl): the label table's length (labels 0 to label_count − 1),
    // and 1 when the intensity TF is drawn only inside the labels that show it.
    label_count: u32,
    label_restrict: u32,
    label_pad0: u32,
    label_pad1: u32,
    // The 2D TF's axes (TF2D_AXIS_*; classify.wgsl): the vertical one and the third (NONE: the
    // table is one layer), the third's coordinate z = field · tf2d_third_scale +
    // tf2d_third_offset, and the table's layers, stacked vertically in `tf2d`.
    tf2d_axis: u32,
    tf2d_third_axis: u32,
    tf2d_third_scale: f32,
    tf2d_third_offset: f32,
    tf2d_layers: u32,
    tf2d_pad0: u32,
    tf2d_pad1: u32,
    tf2d_pad2: u32,
    // Multi-channel 2D TFs (CHANNELS > 1, CLASSIFY_TF2D; channels.wgsl): drawn channel i's
    // vertical axis (TF2D_AXIS_GRADIENT, _SECOND, _NONE: its 1D TF, or TF2D_AXIS_CHANNEL + j:
    // drawn channel j's value), and its coordinates u = texel_i · u_scale + u_offset,
    // v = field · v_scale + v_offset in its block of rows (i·h to i·h + h − 1) of `tf2d`.
    channel_tf2d_axis: vec4<u32>,
    channel_tf2d_u_scale: vec4<f32>,
    channel_tf2d_u_offset: vec4<f32>,
    channel_tf2d_v_scale: vec4<f32>,
    channel_tf2d_v_offset: vec4<f32>,
    // Their third axes (Kniss's 3D TF; codes as channel_tf2d_axis, NONE: one layer) and the
    // third coordinate w = field · w_scale + w_offset over the tf2d_layers layers of each
    // channel's block (every block holds tf2d_layers layers of equal height).
    channel_tf2d_third_axis: vec4<u32>,
    channel_tf2d_w_scale: vec4<f32>,
    channel_tf2d_w_offset: vec4<f32>,
}

// Branches and loop bounds on uniform values read them through runtime_u32 / runtime_f32.
// lavapipe before Mesa 23.1 specialises a large shader on the uniforms its conditions read
// ("inline uniforms", lvp_inline_uniforms.c) and compiles a new variant at every draw or
// dispatch whose uniforms were rebound, never freeing the one it replaces: 1–2 MiB of resident
// memory per frame. A condition that also depends on opaque_zero, which each entry point sets
// from a built-in (always 0, unknown to any compiler), is not inlined; the values are unchanged.
var<private> opaque_zero: u32;

fn runtime_u32(x: u32) -> u32 {
    return x | opaque_zero;
}

fn runtime_f32(x: f32) -> f32 {
    return x + f32(opaque_zero);
}

// The classification (CLASSIFY_*), fixed per pipeline so that only its branch is compiled.
override CLASSIFY: u32 = 0u;
// Blinn–Phong on or off, fixed per pipeline for the same reason.
override SHADING: bool = false;
// The reconstruction filter: 0 trilinear, 1 tricubic B-spline (Sigg & Hadwiger).
override FILTER: u32 = 0u;
// Trilinear reconstruction (and the B-spline's eight trilinear fetches) through the linear
// sampler, one fetch, instead of eight textureLoads: fixed per pipeline, since lavapipe would
// run both on a uniform's branch.
override SAMPLER: bool = false;
// How the volume texture holds voxels (passes/raycast.rs `TexelPacking`), chosen on CPU
// adapters, whose sampler reads a filter's eight texels one lane at a time (llvmpipe: 64 scalar
// byte loads per 8-ray group for r8unorm): PACKED_NEIGHBOURHOOD (u8 voxels) holds each voxel's
// 2 × 2 neighbourhood in the xy plane (r: (x, y), g: (x + 1, y), b: (x, y + 1),
// a: (x + 1, y + 1), clamped at the edge), so a trilinear sample is two textureLoads, of slices
// z and z + 1; PACKED_SHORT_PAIR (16-bit voxels) holds the voxel and its +x neighbour as
// offsets from the lowest voxel, low byte first (r, g: (x, y); b, a: (x + 1, y)), four loads.
// Either is one 32-bit gather per load. The weights are the shader's, as in trilinear_loads.
override PACKED: u32 = 0u;
const PACKED_NEIGHBOURHOOD: u32 = 1u;
const PACKED_SHORT_PAIR: u32 = 2u;
// Gradients from the precomputed texture (one filtered fetch) instead of central differences
// of the reconstructed field (six reconstructions).
override GRADIENT_TEXTURE: bool = false;
// Empty-space skipping: leap over bricks brick_distance marks empty.
override SKIPPING: bool = false;
// Volumetric shadows from light_volume, and ambient occlusion from occlusion_volume.
override SHADOWS: bool = false;
override OCCLUSION: bool = false;
// The volume is a pool of bricks behind a page table (virtual texturing, the report's §9):
// `volume` is the pool and every reconstruction reads through `page_table`.
override BRICKED: bool = false;
// Shading lit by the environment's pre-filtered maps (shade.wgsl) instead of the light's
// Blinn–Phong terms (Engel & Ertl, EG 2002 STAR, §5.3).
override ENVIRONMENT: bool = false;

// How many channels of a multi-channel image the volume texture holds (rgba16float, one per
// component) and every sample classifies (channels.wgsl); 1: the scalar volume.
override CHANNELS: u32 = 1u;
// A label map is drawn with the volume (labels.wgsl).
override LABELS: bool = false;

const CLASSIFY_POST: u32 = 0u;
const CLASSIFY_TABLE: u32 = 1u;
const CLASSIFY_PRE: u32 = 2u;
const CLASSIFY_TF2D: u32 = 3u;
// Intensity projections: one value per ray through the 1D TF.
const CLASSIFY_MIP: u32 = 4u;
const CLASSIFY_MINIP: u32 = 5u;
const CLASSIFY_AVERAGE: u32 = 6u;
const FILTER_TRICUBIC: u32 = 1u;
const OPAQUE_ENOUGH: f32 = 0.99;

// The bindings, grouped by how often they change (passes/raycast_groups.rs): group 0 per
// pass (the uniforms), group 1 per volume, group 2 per table, group 3 per light grid and
// query (shade.wgsl, query.wgsl; the light passes' own outputs in light.wgsl).
@group(0) @binding(0) var<uniform> params: Params;

@group(1) @binding(0) var volume: texture_3d<f32>;
// Linear for r8unorm volumes; a non-filtering (nearest) sampler, unused, for r32float.
@group(1) @binding(1) var volume_sampler: sampler;
// Precomputed voxel gradients (rgba16float, xyz / gradient_scale), filtered by gradient_sampler.
@group(1) @binding(2) var gradients: texture_3d<f32>;
@group(1) @binding(3) var gradient_sampler: sampler;
// Per level-0 brick (x fastest): the pool slot of the finest resident brick covering it (low 24
// bits) and that brick's level (high 8 bits; level L halves the resolution L times). Bound to a
// one-entry placeholder when the volume is one texture.
@group(1) @binding(4) var<storage, read> page_table: array<u32>;

@group(2) @binding(0) var lut: texture_2d<f32>;
@group(2) @binding(1) var table: texture_2d<f32>;
// The pre-classified volume: RGBA with colour premultiplied by the TF opacity.
@group(2) @binding(2) var classified: texture_3d<f32>;
// The 2D TF over (value, |∇|): non-premultiplied RGBA, x = value, y = gradient magnitude.
@group(2) @binding(3) var tf2d: texture_2d<f32>;
// Per brick of brick_voxels³ texels: 0 where the classification may colour a sample, else the
// chessboard distance in bricks to the nearest such brick (every brick nearer is empty).
@group(2) @binding(4) var brick_distance: texture_3d<u32>;
