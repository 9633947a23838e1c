//! GPU upload formats for a [`PreintTable`]: 32-bit float, 16-bit float (IEEE half) and 8-bit
//! unsigned normalized RGBA.
//!
//! Every format keeps the table's layout — entry (i, j) (front index i, back index j) at entry
//! index j·N + i, so a row of the texture is one back index — and writes the four channels R,
//! G, B, A of an entry next to each other. Byte encodings are little-endian, which is what
//! WebGPU expects in `Queue::write_texture`. The formats match the texture formats
//! `Rgba32Float`, `Rgba16Float` and `Rgba8Unorm`.
//!
//! Which to choose: f32 is exact; f16 has a relative error of at most 2⁻¹¹ (≈ 0.05 %) on
//! normal values, and values below 2⁻¹⁴ lose precision gradually (subnormals down to 2⁻²⁴),
//! which matters only for very transparent segments; rgba8 quantizes to steps of 1/255, which
//! is visible as banding when many transparent segments are composited. A 4096² table is
//! 256 MiB in f32, 128 MiB in f16 and 64 MiB in rgba8.

use half::f16;
use rayon::prelude::*;

use super::PreintTable;

/// Entries converted per parallel task: large enough that task overhead is negligible, small
/// enough that a 64² table still splits across a few threads.
const ENTRIES_PER_TASK: usize = 1 << 12;

/// A format in which a table can be uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TableFormat {
    /// Four little-endian `f32` per entry (texture format `Rgba32Float`), exact.
    F32,
    /// Four little-endian IEEE half floats per entry (`Rgba16Float`), rounded to nearest even.
    F16,
    /// Four bytes per entry (`Rgba8Unorm`): round(255·clamp(v, 0, 1)), NaN as 0.
    Rgba8,
}

impl TableFormat {
    /// Every format, largest first.
    pub const ALL: [Self; 3] = [Self::F32, Self::F16, Self::Rgba8];

    /// Bytes of one channel: 4, 2 or 1.
    pub fn bytes_per_channel(self) -> usize {
        match self {
            Self::F32 => 4,
            Self::F16 => 2,
            Self::Rgba8 => 1,
        }
    }

    /// Bytes of one RGBA entry: 16, 8 or 4.
    pub fn bytes_per_entry(self) -> usize {
        4 * self.bytes_per_channel()
    }

    /// The name used on the command line and in files: `"f32"`, `"f16"` or `"rgba8"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::F16 => "f16",
            Self::Rgba8 => "rgba8",
        }
    }

    /// The format called `name` (see [`TableFormat::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

impl std::fmt::Display for TableFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One f32 channel as 8-bit unorm: round(255·clamp(v, 0, 1)), halves away from zero, NaN → 0.
///
/// The product is formed in f64, where 255·v is exact for every f32 v, so values on either
/// side of a rounding boundary (k + ½)/255 land on the correct side.
fn unorm8(v: f32) -> u8 {
    if v.is_nan() {
        return 0;
    }
    (f64::from(v.clamp(0.0, 1.0)) * 255.0).round() as u8
}

/// Applies `f` to every channel of `rgba` in parallel, writing `W` outputs per channel in
/// channel order, entries in table order.
fn map_channels<T, const W: usize>(rgba: &[[f32; 4]], f: impl Fn(f32) -> [T; W] + Sync) -> Vec<T>
where
    T: Copy + Default + Send,
{
    let mut out = vec![T::default(); rgba.len() * 4 * W];
    out.par_chunks_mut(ENTRIES_PER_TASK * 4 * W)
        .zip(rgba.par_chunks(ENTRIES_PER_TASK))
        .for_each(|(dst, src)| {
            for (dst_channel, &v) in dst.chunks_exact_mut(W).zip(src.iter().flatten()) {
                dst_channel.copy_from_slice(&f(v));
            }
        });
    out
}

impl PreintTable {
    /// N·N·4 IEEE half floats (their bit patterns), in the documented layout; each value
    /// rounded to the nearest half (ties to even), values beyond ±65504 rounding to infinity
    /// as IEEE requires, NaN kept as a NaN.
    pub fn to_f16_bits(&self) -> Vec<u16> {
        map_channels(&self.rgba, |v| [f16::from_f32(v).to_bits()])
    }

    /// N·N·4 bytes, round(255·clamp(v, 0, 1)) per channel with NaN as 0, in the documented
    /// layout: what an `Rgba8Unorm` texture reads back as v to within 1/510.
    pub fn to_rgba8(&self) -> Vec<u8> {
        map_channels(&self.rgba, |v| [unorm8(v)])
    }

    /// The table in `format`, as the little-endian bytes of a texture upload:
    /// N·N·[`TableFormat::bytes_per_entry`] bytes in the documented layout.
    pub fn encode(&self, format: TableFormat) -> Vec<u8> {
        match format {
            TableFormat::F32 => self.to_f32_le_bytes(),
            TableFormat::F16 => {
                map_channels(&self.rgba, |v| f16::from_f32(v).to_bits().to_le_bytes())
            }
            TableFormat::Rgba8 => self.to_rgba8(),
        }
    }
}
