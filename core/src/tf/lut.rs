//! Rasterized 1D transfer functions: N-entry RGBA lookup tables.
//!
//! Entry k samples the TF at the texel centre x = lo + (hi − lo)(k + 0.5)/N, so that a GPU
//! sampling the table with normalized coordinate (x − lo)/(hi − lo) and linear filtering
//! reproduces the samples exactly at the centres. This convention is binding: the CLI writes
//! tables with it and the renderer reads them with it.

/// An N-entry RGBA lookup table over `range`; entry k is the TF at the texel centre
/// x = lo + (hi − lo)(k + 0.5)/N. Colour is not premultiplied.
#[derive(Clone, Debug, PartialEq)]
pub struct Lut1d {
    /// The data-value range the table spans.
    pub range: [f64; 2],
    /// One RGBA entry per texel.
    pub rgba: Vec<[f32; 4]>,
}

impl Lut1d {
    /// The data value at the centre of texel `k` of an `n`-texel table over `range`:
    /// lo + (hi − lo)(k + 0.5)/n.
    pub fn texel_center(range: [f64; 2], n: usize, k: usize) -> f64 {
        let [lo, hi] = range;
        lo + (hi - lo) * (k as f64 + 0.5) / n as f64
    }

    /// The number of entries.
    pub fn len(&self) -> usize {
        self.rgba.len()
    }

    /// Whether the table has no entries.
    pub fn is_empty(&self) -> bool {
        self.rgba.is_empty()
    }

    /// The data value entry `k` was sampled at (see [`Lut1d::texel_center`]).
    pub fn x_at(&self, k: usize) -> f64 {
        Self::texel_center(self.range, self.len(), k)
    }

    /// The table as N × 4 little-endian `f32`s, RGBA, entry 0 first: the layout of an
    /// `Rgba32Float` texture row and of the CLI's raw table files.
    pub fn to_f32_le_bytes(&self) -> Vec<u8> {
        self.rgba
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect()
    }

    /// The table as 8-bit RGBA: round(255·v), with v clamped to [0, 1] first (NaN gives 0).
    pub fn to_rgba8(&self) -> Vec<[u8; 4]> {
        self.rgba.iter().map(|px| px.map(unorm8)).collect()
    }
}

/// round(255·v) for v clamped to [0, 1]; NaN maps to 0 (the `as` conversion saturates).
fn unorm8(v: f32) -> u8 {
    (f64::from(v).clamp(0.0, 1.0) * 255.0).round() as u8
}
