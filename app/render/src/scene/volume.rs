//! What a renderer draws: a volume in memory, or a large image's bricks with a coarse volume
//! standing in for it where a volume is needed (the recipe's value range and step, the
//! placement). Passed explicitly to [`GpuContext`](crate::GpuContext), which uploads the first
//! as a texture (or a pool over its voxels) and the second as a pool over its bricks.

use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::bricks::pyramid::BrickSource;

/// A large image read brick by brick.
#[derive(Clone)]
pub struct BrickedImage {
    /// The coarse level that stands in for the image.
    pub stand_in: Arc<Volume>,
    /// The image's bricks, every level.
    pub source: Arc<dyn BrickSource>,
    /// Level 0's voxel spacing, world units.
    pub spacing: [f64; 3],
}

/// The volume of a scene.
#[derive(Clone)]
pub enum SceneVolume {
    /// Voxels in memory.
    InMemory(Arc<Volume>),
    /// A large image's bricks.
    Bricked(BrickedImage),
}

impl SceneVolume {
    /// The volume, or the stand-in of a bricked image.
    pub fn volume(&self) -> &Arc<Volume> {
        match self {
            Self::InMemory(volume) => volume,
            Self::Bricked(image) => &image.stand_in,
        }
    }
}

impl From<Arc<Volume>> for SceneVolume {
    fn from(volume: Arc<Volume>) -> Self {
        Self::InMemory(volume)
    }
}

impl From<&Arc<Volume>> for SceneVolume {
    fn from(volume: &Arc<Volume>) -> Self {
        Self::InMemory(Arc::clone(volume))
    }
}

impl From<&SceneVolume> for SceneVolume {
    fn from(scene: &SceneVolume) -> Self {
        scene.clone()
    }
}
