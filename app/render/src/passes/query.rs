//! What the ray caster answers besides the colour (`shaders/raycast/query.wgsl`): the
//! visibility histogram of a view (Correa & Ma, "Visibility histograms and visibility-driven
//! transfer functions", IEEE TVCG 17(2), 2011) and the probe of one pixel's ray. Each query is
//! a pass of its own pipeline (the `QUERY` override), so normal frames compile it away and do
//! not change by a bit; the results come back through a small buffer, read back either blocking
//! ([`Renderer::visibility`](crate::Renderer::visibility),
//! [`Renderer::probe`](crate::Renderer::probe)) or without waiting
//! ([`Renderer::start_query`](crate::Renderer::start_query), then
//! [`Renderer::poll_queries`](crate::Renderer::poll_queries) on later frames).

use bytemuck::{Pod, Zeroable};

use crate::passes::uniform_block::uniform_block;

/// The visibility histogram's bins over the value range (the workbench's 1D histogram's).
pub const VISIBILITY_BINS: usize = 256;

/// The fixed-point scale of a contribution α·T in the shader's `atomicAdd` (2¹⁵): a bin of a
/// frame of P pixels with at most S samples per ray holds at most P·(2¹⁵ + S/2) — under 2³² for
/// 256² px and 4096 samples; contributions under 2⁻¹⁶ round to nothing.
pub const VISIBILITY_SCALE: f64 = 32_768.0;

/// The visibility pass's longest side, pixels (the frame's size scaled down to it).
pub const VISIBILITY_MAX_SIDE_PX: u32 = 256;

/// The most samples per ray for which the fixed-point sum cannot overflow at
/// [`VISIBILITY_MAX_SIDE_PX`]² pixels.
pub const VISIBILITY_MAX_SAMPLES: f64 = 4096.0;

/// Which query a ray-casting pass answers (the shader's `QUERY` override).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum QueryKind {
    /// A normal frame.
    #[default]
    None = 0,
    /// The visibility histogram.
    Visibility = 1,
    /// The probe of one ray (a 1×1 px pass).
    Probe = 2,
}

impl QueryKind {
    /// How many kinds the shader knows.
    pub const COUNT: usize = 3;
}

uniform_block! {
    /// The shader's `Query` (`shaders/raycast/query.wgsl`), field for field.
    #[repr(C)]
    #[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
    pub struct QueryRecord {
        /// A sample's bin is ⌊texel · `bin_scale` + `bin_offset`⌋, clamped.
        pub bin_scale: f32,
        /// See `bin_scale`.
        pub bin_offset: f32,
        /// 0: the ray met nothing; 1: it reached opacity ½; 2: the most contributing sample.
        pub probe_found: u32,
        /// The probed sample's value, texel units.
        pub probe_value: f32,
        /// Its position, volume space ([0, 1]³).
        pub probe_position: [f32; 3],
        /// The accumulated opacity after it.
        pub probe_opacity: f32,
        /// Its gradient magnitude, texel units per world unit.
        pub probe_gradient: f32,
        /// Its contribution α·T.
        pub probe_contribution: f32,
        /// Padding.
        pub query_pad: [f32; 2],
        /// Σ round(α·T · [`VISIBILITY_SCALE`]) per bin.
        pub bins: [u32; VISIBILITY_BINS],
    }
}

/// The visibility histogram of a view: per value bin, how much its samples contribute to the
/// image.
#[derive(Clone, Debug, PartialEq)]
pub struct VisibilityHistogram {
    /// The outer bin edges, data units.
    pub range: [f64; 2],
    /// Per bin, Σ α·T of its samples over the pass's pixels divided by their number: the
    /// bin's share of the image's mean opacity (the bins sum to that mean).
    pub bins: Vec<f64>,
    /// The pass's size, pixels.
    pub size_px: [u32; 2],
}

impl VisibilityHistogram {
    /// The sum over the bins: the image's mean opacity, [0, 1].
    pub fn total(&self) -> f64 {
        self.bins.iter().sum()
    }

    /// The largest bin.
    pub fn max(&self) -> f64 {
        self.bins.iter().copied().fold(0.0, f64::max)
    }
}

/// Which sample the probe reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeKind {
    /// The first sample where the accumulated opacity reaches ½.
    HalfOpacity,
    /// The ray never reaches ½: the sample with the largest contribution α·T.
    MostContributing,
}

/// What the probe found along one pixel's ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeHit {
    /// Which sample this is.
    pub kind: ProbeKind,
    /// Its value, data units.
    pub value: f64,
    /// Its gradient magnitude, data units per world unit (as the 2D histogram's axis).
    pub gradient_magnitude: f64,
    /// Its position, volume space ([0, 1]³ is the box).
    pub position_volume: [f64; 3],
    /// Its position in voxel indices of the volume (voxel centres at integers).
    pub voxel: [f64; 3],
    /// Its position in world units, the box's centre at the origin, along the volume's axes.
    pub world: [f64; 3],
    /// The accumulated opacity after it.
    pub accumulated_opacity: f64,
    /// Its contribution α·T.
    pub contribution: f64,
}

/// The visibility pass's size for a frame of `size` px: scaled so its longer side is at most
/// [`VISIBILITY_MAX_SIDE_PX`], the aspect kept.
pub fn visibility_size(size: [u32; 2]) -> [u32; 2] {
    let longest = size[0].max(size[1]).max(1);
    if longest <= VISIBILITY_MAX_SIDE_PX {
        return size;
    }
    let scale = f64::from(VISIBILITY_MAX_SIDE_PX) / f64::from(longest);
    size.map(|s| ((f64::from(s) * scale).round() as u32).max(1))
}

/// The record a query pass starts from: zero counts, the bins of `range` (data units) for a
/// volume whose texel times `value_per_texel` is its value.
pub(crate) fn initial_record(range: [f64; 2], value_per_texel: f64) -> QueryRecord {
    let span = range[1] - range[0];
    let per_bin = VISIBILITY_BINS as f64 / span;
    QueryRecord {
        bin_scale: (value_per_texel * per_bin) as f32,
        bin_offset: (-range[0] * per_bin) as f32,
        ..QueryRecord::zeroed()
    }
}

/// The visibility histogram in `record`, of a pass of `size_px` over `range`.
pub(crate) fn decode_visibility(
    record: &QueryRecord,
    range: [f64; 2],
    size_px: [u32; 2],
) -> VisibilityHistogram {
    let pixels = f64::from(size_px[0]) * f64::from(size_px[1]);
    VisibilityHistogram {
        range,
        bins: record
            .bins
            .iter()
            .map(|&b| f64::from(b) / VISIBILITY_SCALE / pixels)
            .collect(),
        size_px,
    }
}

/// The volume's geometry the probe's position is given in.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ProbeFrame {
    /// The box's world extent.
    pub extent_world: [f64; 3],
    /// The volume's own voxel spacing (before any downsampling), world units.
    pub spacing_world: [f64; 3],
    /// A texel times this is the value.
    pub value_per_texel: f64,
}

/// The probe's finding in `record`, in data units; `None` when the ray met nothing.
pub(crate) fn decode_probe(record: &QueryRecord, frame: &ProbeFrame) -> Option<ProbeHit> {
    let kind = match record.probe_found {
        1 => ProbeKind::HalfOpacity,
        2 => ProbeKind::MostContributing,
        _ => return None,
    };
    let p = record.probe_position.map(f64::from);
    let e = frame.extent_world;
    let s = frame.spacing_world;
    Some(ProbeHit {
        kind,
        value: f64::from(record.probe_value) * frame.value_per_texel,
        gradient_magnitude: f64::from(record.probe_gradient) * frame.value_per_texel,
        position_volume: p,
        voxel: std::array::from_fn(|i| p[i] * e[i] / s[i] - 0.5),
        world: std::array::from_fn(|i| (p[i] - 0.5) * e[i]),
        accumulated_opacity: f64::from(record.probe_opacity),
        contribution: f64::from(record.probe_contribution),
    })
}
