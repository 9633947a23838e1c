//! Empty-space skipping, the GPU side: the volume's brick ranges (once per upload, on the
//! texture's own values, bricks of [`brick_voxels_for`] texels), and per classification a distance texture (`r8uint`, one texel per
//! brick: 0 for a brick the classification can colour, else the chessboard distance in bricks
//! to the nearest such brick) that lets a ray leap over the cube of empty bricks around it
//! (`march.wgsl`). Brick ranges and occupancy are voltf-core's [`voltf_core::bricks`].

use std::time::{Duration, Instant};

use voltf_core::bricks::{BrickRanges, distance};
use voltf_core::occupancy::{self, VisibleValues};
use voltf_core::{Progress, Volume};

use crate::error::RenderError;
use crate::volume::texture::{self, VolumeTexture, upload_3d};

/// The smallest brick edge, texels of the volume texture: finer bricks skip more of a sparse
/// TF (on the UNC MRI head with thin peaks, 512² post: 8³ bricks 582 ms, 4³ 384 ms, 2³ 295 ms)
/// but cost more per edit.
pub const MIN_BRICK_VOXELS: usize = 4;

/// The most bricks a grid has: the brick edge doubles until the grid fits, so the occupancy
/// and distances of an edit stay within tens of milliseconds (2²⁰ bricks, 4³ on the 512³
/// phantom, took 353 ms).
pub const MAX_BRICKS: usize = 1 << 18;

/// The brick edge for a texture of `dims`: [`MIN_BRICK_VOXELS`], doubled until at most
/// [`MAX_BRICKS`] bricks.
pub fn brick_voxels_for(dims: [usize; 3]) -> usize {
    let mut brick = MIN_BRICK_VOXELS;
    while dims.iter().map(|d| d.div_ceil(brick)).product::<usize>() > MAX_BRICKS {
        brick *= 2;
    }
    brick
}

/// The brick ranges of one uploaded volume, for each reconstruction filter's support.
#[derive(Clone)]
pub struct BrickGrids {
    /// Widened by 1 texel: what trilinear samples inside a brick read.
    pub trilinear: BrickRanges,
    /// Widened by 2 texels: what the tricubic B-spline reads.
    pub tricubic: BrickRanges,
    /// How long building both took.
    pub build_time: Duration,
}

impl BrickGrids {
    /// The ranges of `texture`'s texels (the volume downsampled as the texture holds it), in
    /// data units.
    pub fn build(volume: &Volume, texture: &VolumeTexture) -> Self {
        let start = Instant::now();
        let dims = texture.dims.map(|d| d as usize);
        let brick = brick_voxels_for(dims);
        let progress = Progress::new();
        let build = |margin| {
            // The texture holds non-finite voxels as the lowest finite value: so must the
            // ranges.
            let ranges = if texture.downsample == 1 && volume.nonfinite() == 0 {
                BrickRanges::new(volume, brick, margin, &progress)
            } else {
                let values = texture::values_f32(volume, texture.downsample);
                BrickRanges::of_voxels(&values, dims, brick, margin, &progress)
            };
            // Never cancelled: the progress handle is our own.
            ranges.unwrap_or_else(|_| BrickRanges {
                brick,
                margin,
                counts: [1, 1, 1],
                ranges: vec![[f32::NEG_INFINITY, f32::INFINITY]],
            })
        };
        let (trilinear, tricubic) = rayon::join(|| build(1), || build(2));
        Self {
            trilinear,
            tricubic,
            build_time: start.elapsed(),
        }
    }

    /// One brick over everything with an unbounded range, for a volume whose values are not
    /// in memory: the classification can colour it, so frames never leap.
    pub fn unknown(dims: [usize; 3]) -> Self {
        let brick = dims.iter().copied().max().unwrap_or(1).max(1);
        let ranges = |margin| BrickRanges {
            brick,
            margin,
            counts: [1, 1, 1],
            ranges: vec![[f32::NEG_INFINITY, f32::INFINITY]],
        };
        Self {
            trilinear: ranges(1),
            tricubic: ranges(2),
            build_time: Duration::ZERO,
        }
    }

    /// The grid for a filter.
    pub fn for_filter(&self, tricubic: bool) -> &BrickRanges {
        if tricubic {
            &self.tricubic
        } else {
            &self.trilinear
        }
    }
}

/// A classification's distance texture.
pub struct SkipTexture {
    /// The `r8uint` view, one texel per brick.
    pub view: wgpu::TextureView,
    /// The fraction of bricks nothing in which is coloured.
    pub empty_fraction: f64,
    /// How long occupancy and distances took on the CPU.
    pub build_time: Duration,
}

impl SkipTexture {
    /// The distance texture of `bricks` under `visible`, with each brick's largest gradient
    /// magnitude when the frame's gradients are bounded by it (the 2D TF from the gradient
    /// texture).
    /// `also_occupied`, one per brick, marks bricks occupied whatever `visible` says (a label
    /// map's bricks that hold a label boundary).
    pub fn build(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bricks: &BrickRanges,
        visible: &VisibleValues,
        gradient_max: Option<&[f32]>,
        also_occupied: Option<&[bool]>,
    ) -> Result<Self, RenderError> {
        let start = Instant::now();
        let mut occupied = match gradient_max {
            Some(g) if g.len() == bricks.len() => visible.occupancy_with_gradients(bricks, g),
            _ => visible.occupancy(bricks),
        };
        if let Some(extra) = also_occupied.filter(|e| e.len() == occupied.len()) {
            for (slot, &one) in occupied.iter_mut().zip(extra) {
                *slot |= one;
            }
        }
        Self::of_occupancy(device, queue, &occupied, bricks.counts, start)
    }

    /// The distance texture of a multi-channel image: a brick is occupied when any channel's
    /// classification may colour it (channel i's `bricks[i]` under `visible[i]`; one grid), or
    /// when `labels` marks it (a label boundary in it).
    pub fn build_channels(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bricks: &[&BrickRanges],
        visible: &[VisibleValues],
        labels: Option<&[bool]>,
    ) -> Result<Self, RenderError> {
        let start = Instant::now();
        let Some(first) = bricks.first() else {
            return Self::placeholder(device, queue);
        };
        let mut occupied = vec![false; first.len()];
        for (ranges, visible) in bricks.iter().zip(visible) {
            for (slot, one) in occupied.iter_mut().zip(visible.occupancy(ranges)) {
                *slot |= one;
            }
        }
        if let Some(labels) = labels.filter(|l| l.len() == occupied.len()) {
            for (slot, &boundary) in occupied.iter_mut().zip(labels) {
                *slot |= boundary;
            }
        }
        Self::of_occupancy(device, queue, &occupied, first.counts, start)
    }

    /// Distances from `occupied` (bricks of `counts`, x fastest), uploaded; `start` times it.
    fn of_occupancy(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        occupied: &[bool],
        counts: [usize; 3],
        start: Instant,
    ) -> Result<Self, RenderError> {
        let distances = distance::chessboard(occupied, counts);
        let build_time = start.elapsed();
        let dims = counts.map(|c| c as u32);
        Ok(Self {
            view: upload(device, queue, dims, &distances)?,
            empty_fraction: occupancy::empty_fraction(occupied),
            build_time,
        })
    }

    /// One brick at distance 0: a frame that does not skip binds it.
    pub fn placeholder(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Self, RenderError> {
        Ok(Self {
            view: upload(device, queue, [1, 1, 1], &[0])?,
            empty_fraction: 0.0,
            build_time: Duration::ZERO,
        })
    }
}

fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    dims: [u32; 3],
    distances: &[u8],
) -> Result<wgpu::TextureView, RenderError> {
    let texture = upload_3d(
        device,
        queue,
        "brick distances",
        wgpu::TextureFormat::R8Uint,
        dims,
        1,
        distances,
    )?;
    Ok(texture.create_view(&wgpu::TextureViewDescriptor::default()))
}
