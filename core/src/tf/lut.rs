//! Rasterized 1D transfer functions: N-entry RGBA lookup tables.

/// An N-entry RGBA lookup table over `range`; entry k is the TF at the texel centre
/// x = lo + (hi − lo)(k + 0.5)/N. Colour is not premultiplied.
#[derive(Clone, Debug, PartialEq)]
pub struct Lut1d {
    /// The data-value range the table spans.
    pub range: [f64; 2],
    /// One RGBA entry per texel.
    pub rgba: Vec<[f32; 4]>,
}
