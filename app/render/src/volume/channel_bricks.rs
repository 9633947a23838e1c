//! The drawn channels of one grid as one brick source for an `rgba16float` pool: each brick's
//! voxels carry every channel at once (channel i in component i, mapped from its range onto
//! [0, 1] as the single channel texture maps it, unused components 0), so the bricked march
//! reconstructs every channel from one page-table look-up and one filtered fetch.

use std::sync::Arc;

use voltf_core::bricks::pyramid::{BrickError, BrickKey, BrickSource};
use voltf_core::preset::MAX_DRAWN_CHANNELS;

/// Components per pooled voxel: the `rgba16float` texel.
pub const COMPONENTS: usize = 4;

/// One brick source per drawn channel (one grid) and each channel's texel mapping.
pub struct ChannelBricks {
    sources: Vec<Arc<dyn BrickSource>>,
    /// Per channel: value = lo + texel · span.
    texels: Vec<[f64; 2]>,
}

impl ChannelBricks {
    /// The channels `sources` (1 to [`MAX_DRAWN_CHANNELS`], of one grid) with their texel
    /// mappings `[lo, span]`; `None` when the counts or grids disagree.
    pub fn new(sources: Vec<Arc<dyn BrickSource>>, texels: Vec<[f64; 2]>) -> Option<Self> {
        let dims = sources.first()?.dims();
        let fits = sources.len() == texels.len()
            && sources.len() <= MAX_DRAWN_CHANNELS
            && sources
                .iter()
                .all(|s| s.dims() == dims && s.components() == 1);
        fits.then_some(Self { sources, texels })
    }
}

impl BrickSource for ChannelBricks {
    fn dims(&self) -> [usize; 3] {
        self.sources[0].dims()
    }

    /// [`COMPONENTS`] texel values per voxel, each channel in [0, 1] over its range.
    fn brick(&self, key: BrickKey) -> Result<Vec<f32>, BrickError> {
        let mut out: Vec<f32> = Vec::new();
        for (i, (source, &[lo, span])) in self.sources.iter().zip(&self.texels).enumerate() {
            let values = source.brick(key)?;
            if out.is_empty() {
                out = vec![0.0; values.len() * COMPONENTS];
            }
            if out.len() != values.len() * COMPONENTS {
                return Err(BrickError(format!(
                    "channel {i}'s brick holds {} voxels, channel 0's {}",
                    values.len(),
                    out.len() / COMPONENTS
                )));
            }
            let (lo, inv) = (lo as f32, (1.0 / span) as f32);
            for (texel, &v) in out.chunks_exact_mut(COMPONENTS).zip(&values) {
                texel[i] = (v - lo) * inv;
            }
        }
        Ok(out)
    }

    fn components(&self) -> usize {
        COMPONENTS
    }
}
