//! A volume larger than one texture, on the GPU as bricks (virtual texturing; the report's §9 on
//! texture memory): a fixed pool texture of slots, each one brick of
//! [`BRICK_EDGE`]³ voxels with its one-voxel border,
//! at any level of the volume's octree ([`voltf_core::bricks::pyramid`]), and a page table
//! that names, per level-0 brick, the slot of the finest resident brick covering it
//! (`trilinear_bricked` in `reconstruct.wgsl` reads through it).
//!
//! Which bricks are wanted is decided per frame ([`wanted_bricks`]): from the root down, the
//! brick whose level-L voxels cover the most pixels is refined first, a brick the
//! classification cannot colour anywhere below it is never refined, and refinement stops when
//! the pool is full. Wanted bricks load on a worker thread; a frame uses what is resident
//! (coarser bricks fill in), and a still view converges to the wanted set. A slot not wanted
//! by the current view is reused, least recently wanted first. A brick that fails to load
//! (a network error past its retries) is not asked for again until
//! [`BrickPool::retry_failed`]; its coarser ancestors stand in, and the status counts it.

use std::collections::{BinaryHeap, HashMap, HashSet};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex, PoisonError};

use glam::{DMat4, DVec3};
use rayon::prelude::*;
use voltf_core::bricks::BrickRanges;
use voltf_core::bricks::pyramid::{
    BRICK_EDGE, BrickError, BrickKey, BrickSource, brick_grid, coarsest_level,
};
use voltf_core::occupancy::VisibleValues;

use crate::error::{RenderError, captured};
use crate::volume::channel_bricks;

/// Voxels per slot edge: the brick and its border.
pub const SLOT_EDGE: usize = BRICK_EDGE + 2;

/// What a frame's view asks of the bricks.
#[derive(Clone, Copy, Debug)]
pub struct BrickView {
    /// The eye, world space.
    pub eye_world: DVec3,
    /// Volume space ([0, 1]³) to world.
    pub world_from_volume: DMat4,
    /// One pixel's world size at unit distance from the eye.
    pub pixel_world_per_distance: f64,
    /// The level-0 voxel spacing, world units.
    pub spacing_world: [f64; 3],
}

/// How far the pool is from what the view wants.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BrickStatus {
    /// Bricks the view wants (the pool's slot count at most).
    pub wanted: usize,
    /// Of those, how many are resident.
    pub resident: usize,
    /// Wanted bricks at level 0 (full resolution).
    pub wanted_full_resolution: usize,
    /// The pool's slots.
    pub slots: usize,
    /// Wanted bricks whose load failed (coarser ones stand in until a retry).
    pub failed: usize,
    /// Counts the pool's changes: the same generation, the same bricks resident.
    pub generation: u64,
}

impl BrickStatus {
    /// Nothing more will arrive without a retry: every wanted brick is resident or failed.
    pub fn settled(&self) -> bool {
        self.resident + self.failed >= self.wanted
    }

    /// Every wanted brick is resident: the image is what the budget allows.
    pub fn converged(&self) -> bool {
        self.resident == self.wanted
    }
}

/// A loaded brick, or why not.
type Loaded = (BrickKey, Result<Vec<f32>, BrickError>);

/// The residency state, behind the pool's lock.
struct Residency {
    resident: HashMap<BrickKey, u32>,
    slot_key: Vec<Option<BrickKey>>,
    /// The update count at which each slot was last wanted.
    last_wanted: Vec<u64>,
    pending: HashSet<BrickKey>,
    updates: u64,
    /// How many times the page table was rewritten (bricks arrived).
    page_writes: u64,
    requests: Sender<Vec<BrickKey>>,
    results: Receiver<Loaded>,
    /// Bricks whose load failed: not asked for again until [`BrickPool::retry_failed`].
    failed: HashSet<BrickKey>,
    /// Why the last of them failed.
    failure: Option<String>,
    /// Why the pool cannot go on (the loader stopped).
    error: Option<String>,
}

impl Residency {
    /// Asks the loader for `keys` (marked pending).
    fn request(&mut self, keys: &[BrickKey]) {
        if keys.is_empty() {
            return;
        }
        if self.requests.send(keys.to_vec()).is_ok() {
            self.pending.extend(keys.iter().copied());
        } else if self.error.is_none() {
            self.error = Some("the brick loader stopped".to_owned());
        }
    }
}

/// The pool texture, the page table and the residency of one bricked volume.
pub struct BrickPool {
    texture: wgpu::Texture,
    /// A view of the pool texture (bound where the single texture would be).
    pub view: wgpu::TextureView,
    /// The page table (`u32` per level-0 brick, x fastest).
    pub page_table: wgpu::Buffer,
    /// Slots per axis.
    pub slots_per_axis: [u32; 3],
    /// Level-0 bricks per axis.
    pub page_grid: [u32; 3],
    format: wgpu::TextureFormat,
    dims: [usize; 3],
    coarsest: u32,
    /// Level-0 brick ranges (margin 1) per channel when known at the start: what the
    /// classification may colour (else, for a scalar source, the source's once it has them).
    ranges: Vec<BrickRanges>,
    /// Values per voxel: 1, or [`channel_bricks::COMPONENTS`] for a channel pool.
    components: usize,
    /// Where the bricks come from (the loader thread holds it too).
    source: Arc<dyn BrickSource>,
    state: Mutex<Residency>,
}

impl BrickPool {
    /// The most slots a pool of `format` texels holds within `max_bytes` and the device's 3D
    /// texture size, arranged per axis; `None` when not even the root and its children fit.
    pub fn slots_for(max_bytes: u64, bytes_per_texel: u64, max_dim: u32) -> Option<[u32; 3]> {
        let per_slot = (SLOT_EDGE as u64).pow(3) * bytes_per_texel;
        let per_axis = u64::from(max_dim) / SLOT_EDGE as u64;
        let count = (max_bytes / per_slot).min(per_axis.pow(3));
        if count < 9 {
            return None;
        }
        // As cubic as the count allows: x and y up to the cube root, z takes the rest.
        let edge = ((count as f64).cbrt().floor() as u64).clamp(1, per_axis);
        let nx = edge;
        let ny = (count / nx).min(edge.max(1)).min(per_axis);
        let nz = (count / (nx * ny)).min(per_axis);
        Some([nx as u32, ny as u32, nz as u32])
    }

    /// A pool of `slots_per_axis` for `source`, texels of `format` (`r8unorm` or `r32float`
    /// for a scalar source, `rgba16float` for [`ChannelBricks`](channel_bricks::ChannelBricks)),
    /// the root loaded before it returns; `ranges` are the level-0 bricks' value ranges, one
    /// per channel, if known (refinement then skips what the classification cannot colour).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        source: Arc<dyn BrickSource>,
        format: wgpu::TextureFormat,
        slots_per_axis: [u32; 3],
        ranges: Vec<BrickRanges>,
    ) -> Result<Self, RenderError> {
        let dims = source.dims();
        let components = source.components();
        let expected = if format == wgpu::TextureFormat::Rgba16Float {
            channel_bricks::COMPONENTS
        } else {
            1
        };
        if components != expected {
            return Err(RenderError::Volume {
                dims,
                why: format!("{components} values per voxel for a pool of {format:?} texels"),
            });
        }
        let grid = brick_grid(dims, 0);
        let page_grid = grid.map(|g| g as u32);
        let edge = SLOT_EDGE as u32;
        let texture = captured(device, || {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("brick pool"),
                size: wgpu::Extent3d {
                    width: slots_per_axis[0] * edge,
                    height: slots_per_axis[1] * edge,
                    depth_or_array_layers: slots_per_axis[2] * edge,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })
        .map_err(|e| RenderError::Volume {
            dims,
            why: format!("the device refused the brick pool: {e}"),
        })?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let pages = grid.iter().product::<usize>();
        let page_table = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("page table"),
            size: (pages.max(1) * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let slot_count = slots_per_axis
            .iter()
            .map(|&n| n as usize)
            .product::<usize>();
        let (requests, results) = spawn_loader(Arc::clone(&source))?;
        let pool = Self {
            texture,
            view,
            page_table,
            slots_per_axis,
            page_grid,
            format,
            dims,
            coarsest: coarsest_level(dims),
            ranges,
            components,
            source,
            state: Mutex::new(Residency {
                resident: HashMap::new(),
                slot_key: vec![None; slot_count],
                last_wanted: vec![0; slot_count],
                pending: HashSet::new(),
                updates: 0,
                page_writes: 0,
                requests,
                results,
                failed: HashSet::new(),
                failure: None,
                error: None,
            }),
        };
        // The root, so every page has a brick from the first frame on.
        let root = pool.root();
        let mut state = pool.lock();
        state.request(&[root]);
        pool.receive(queue, &mut state, &[root], true)?;
        if !state.resident.contains_key(&root) {
            let why = state
                .failure
                .clone()
                .or_else(|| state.error.clone())
                .unwrap_or_else(|| "not loaded".to_owned());
            return Err(RenderError::Volume {
                dims,
                why: format!("the coarsest brick: {why}"),
            });
        }
        pool.write_page_table(queue, &state);
        drop(state);
        Ok(pool)
    }

    /// The pool texture.
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    /// The pool's slot count.
    pub fn slot_count(&self) -> usize {
        self.slots_per_axis.iter().map(|&n| n as usize).product()
    }

    /// The octree's root.
    fn root(&self) -> BrickKey {
        BrickKey {
            level: self.coarsest as u8,
            index: [0; 3],
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Residency> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Brings the pool towards what `view` wants under `visible` (what each channel's
    /// classification may colour, one per channel; `None`: anything): uploads the bricks loaded since the last call, asks the
    /// loader for the missing ones and rewrites the page table. With `wait` it returns only
    /// when every wanted brick is resident (offscreen renders); else at once (the viewport
    /// asks again on the next frame while [`BrickStatus::settled`] is false). A failed brick
    /// fails a waiting update; otherwise it is counted and its ancestors stand in.
    pub fn update(
        &self,
        queue: &wgpu::Queue,
        view: &BrickView,
        visible: Option<&[VisibleValues]>,
        wait: bool,
    ) -> Result<BrickStatus, RenderError> {
        let may_colour = self.colourable(visible);
        let wanted = wanted_bricks(
            self.dims,
            self.slot_count(),
            |key| footprint_px(self.dims, view, key),
            |key| may_colour.as_ref().is_none_or(|m| m.any_below(key)),
        );
        let mut state = self.lock();
        state.updates += 1;
        let now = state.updates;
        for key in &wanted {
            if let Some(&slot) = state.resident.get(key) {
                state.last_wanted[slot as usize] = now;
            }
        }
        let missing: Vec<BrickKey> = wanted
            .iter()
            .filter(|k| {
                !state.resident.contains_key(k)
                    && !state.pending.contains(k)
                    && !state.failed.contains(k)
            })
            .copied()
            .collect();
        state.request(&missing);
        let changed = self.receive(queue, &mut state, &wanted, wait)?;
        if changed {
            self.write_page_table(queue, &state);
            state.page_writes += 1;
        }
        if let Some(why) = &state.error {
            return Err(RenderError::Volume {
                dims: self.dims,
                why: format!("bricks can no longer load: {why}"),
            });
        }
        let failed = wanted.iter().filter(|k| state.failed.contains(k)).count();
        // A render that waits for its bricks is wrong without them; a viewport shows what it
        // has.
        if wait && failed > 0 {
            return Err(RenderError::Volume {
                dims: self.dims,
                why: format!(
                    "a brick failed to load: {}",
                    state.failure.as_deref().unwrap_or("unknown")
                ),
            });
        }
        Ok(BrickStatus {
            wanted: wanted.len(),
            resident: wanted
                .iter()
                .filter(|k| state.resident.contains_key(k))
                .count(),
            wanted_full_resolution: wanted.iter().filter(|k| k.level == 0).count(),
            slots: self.slot_count(),
            failed,
            generation: state.page_writes,
        })
    }

    /// Why the last brick that failed to load failed, while any stays failed.
    pub fn failure(&self) -> Option<String> {
        let state = self.lock();
        if state.failed.is_empty() {
            None
        } else {
            state.failure.clone()
        }
    }

    /// Asks again, on the next update, for the bricks whose load failed.
    pub fn retry_failed(&self) {
        let mut state = self.lock();
        state.failed.clear();
        state.failure = None;
    }

    /// Which level-0 bricks the classification may colour, per level (`None` when the ranges,
    /// given or the source's since, or the classification are unknown: everything may). A
    /// brick of several channels may be coloured when any channel's may.
    fn colourable(&self, visible: Option<&[VisibleValues]>) -> Option<Colourable> {
        let visible = visible?;
        let late;
        let ranges: Vec<&BrickRanges> = if self.ranges.is_empty() {
            late = self.source.ranges()?;
            vec![&*late]
        } else {
            self.ranges.iter().collect()
        };
        if ranges.len() != visible.len() {
            return None;
        }
        let level0: Vec<bool> = (0..ranges[0].ranges.len())
            .into_par_iter()
            .map(|b| {
                ranges
                    .iter()
                    .zip(visible)
                    .any(|(r, v)| r.ranges.get(b).is_some_and(|&r| v.any_in(r)))
            })
            .collect();
        Some(Colourable::new(self.dims, self.coarsest, &level0))
    }

    /// Uploads loaded bricks (all of the wanted ones with `wait`); whether any arrived.
    fn receive(
        &self,
        queue: &wgpu::Queue,
        state: &mut Residency,
        wanted: &[BrickKey],
        wait: bool,
    ) -> Result<bool, RenderError> {
        let wanted_set: HashSet<BrickKey> = wanted.iter().copied().collect();
        let mut changed = false;
        loop {
            let waiting = wait && wanted.iter().any(|k| state.pending.contains(k));
            let next = if waiting {
                let received = state.results.recv().ok();
                if received.is_none() {
                    state
                        .error
                        .get_or_insert_with(|| "the brick loader stopped".to_owned());
                }
                received
            } else {
                state.results.try_recv().ok()
            };
            let Some((key, loaded)) = next else {
                break;
            };
            state.pending.remove(&key);
            let values = match loaded {
                Ok(values) => values,
                Err(e) => {
                    state.failed.insert(key);
                    state.failure = Some(e.0);
                    continue;
                }
            };
            if state.resident.contains_key(&key) {
                continue;
            }
            let Some(slot) = free_slot(state, &wanted_set) else {
                continue;
            };
            self.upload(queue, slot, &values)?;
            if let Some(old) = state.slot_key[slot as usize].replace(key) {
                state.resident.remove(&old);
            }
            state.resident.insert(key, slot);
            state.last_wanted[slot as usize] = state.updates;
            changed = true;
        }
        Ok(changed)
    }

    /// Writes one brick into `slot`.
    fn upload(&self, queue: &wgpu::Queue, slot: u32, values: &[f32]) -> Result<(), RenderError> {
        let expected = SLOT_EDGE.pow(3) * self.components;
        if values.len() != expected {
            return Err(RenderError::Volume {
                dims: self.dims,
                why: format!("a brick of {} values, not {expected}", values.len()),
            });
        }
        let [nx, ny, _] = self.slots_per_axis;
        let xyz = [slot % nx, (slot / nx) % ny, slot / (nx * ny)];
        let edge = SLOT_EDGE as u32;
        let (bytes, bytes_per_texel): (Vec<u8>, u32) = match self.format {
            wgpu::TextureFormat::R8Unorm => (
                values
                    .iter()
                    .map(|v| v.round().clamp(0.0, 255.0) as u8)
                    .collect(),
                1,
            ),
            wgpu::TextureFormat::Rgba16Float => {
                let halves: Vec<half::f16> =
                    values.iter().map(|&v| half::f16::from_f32(v)).collect();
                (bytemuck::cast_slice(&halves).to_vec(), 8)
            }
            _ => (bytemuck::cast_slice(values).to_vec(), 4),
        };
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: xyz[0] * edge,
                    y: xyz[1] * edge,
                    z: xyz[2] * edge,
                },
                aspect: wgpu::TextureAspect::All,
            },
            &bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(edge * bytes_per_texel),
                rows_per_image: Some(edge),
            },
            wgpu::Extent3d {
                width: edge,
                height: edge,
                depth_or_array_layers: edge,
            },
        );
        Ok(())
    }

    /// Each level-0 brick's entry: the finest resident brick on its path to the root.
    fn write_page_table(&self, queue: &wgpu::Queue, state: &Residency) {
        let [gx, gy, gz] = self.page_grid;
        let mut pages = vec![0u32; (gx * gy * gz) as usize];
        let resident = &state.resident;
        pages
            .par_chunks_mut((gx * gy) as usize)
            .enumerate()
            .for_each(|(z, slab)| {
                for y in 0..gy {
                    for x in 0..gx {
                        let mut entry = 0;
                        for level in 0..=self.coarsest {
                            let key = BrickKey {
                                level: level as u8,
                                index: [x >> level, y >> level, z as u32 >> level],
                            };
                            if let Some(&slot) = resident.get(&key) {
                                entry = slot | (level << 24);
                                break;
                            }
                        }
                        slab[(y * gx + x) as usize] = entry;
                    }
                }
            });
        queue.write_buffer(&self.page_table, 0, bytemuck::cast_slice(&pages));
    }
}

/// A slot for a new brick: a free one, else the least recently wanted slot not wanted now
/// (never the root's: it is always wanted).
fn free_slot(state: &Residency, wanted: &HashSet<BrickKey>) -> Option<u32> {
    if let Some(free) = state.slot_key.iter().position(Option::is_none) {
        return Some(free as u32);
    }
    state
        .slot_key
        .iter()
        .enumerate()
        .filter(|(_, k)| k.is_some_and(|k| !wanted.contains(&k)))
        .min_by_key(|(i, _)| state.last_wanted[*i])
        .map(|(i, _)| i as u32)
}

/// The loader thread: reads each batch of requested bricks in parallel and sends them back.
fn spawn_loader(
    source: Arc<dyn BrickSource>,
) -> Result<(Sender<Vec<BrickKey>>, Receiver<Loaded>), RenderError> {
    let (requests, inbox) = mpsc::channel::<Vec<BrickKey>>();
    let (outbox, results) = mpsc::channel::<Loaded>();
    std::thread::Builder::new()
        .name("brick loader".to_owned())
        .spawn(move || {
            while let Ok(batch) = inbox.recv() {
                let sent = batch
                    .par_iter()
                    .try_for_each(|&key| outbox.send((key, source.brick(key))).map_err(|_| ()));
                if sent.is_err() {
                    break;
                }
            }
        })
        .map_err(|e| RenderError::Params(format!("no thread for the brick loader: {e}")))?;
    Ok((requests, results))
}

/// How many pixels one of `key`'s voxels covers seen from `view` (at the brick's nearest
/// point; an eye inside the brick counts as very close).
pub fn footprint_px(dims: [usize; 3], view: &BrickView, key: BrickKey) -> f64 {
    let [lo, hi] = key.voxel_box(dims);
    let to_volume =
        |v: [usize; 3]| DVec3::from_array(std::array::from_fn(|a| v[a] as f64 / dims[a] as f64));
    let (lo_w, hi_w) = (
        view.world_from_volume.transform_point3(to_volume(lo)),
        view.world_from_volume.transform_point3(to_volume(hi)),
    );
    let (a, b) = (lo_w.min(hi_w), lo_w.max(hi_w));
    let nearest = view.eye_world.clamp(a, b);
    let distance = (nearest - view.eye_world).length().max(1e-6);
    let voxel_world =
        view.spacing_world.iter().copied().fold(0.0, f64::max) * f64::from(1u32 << key.level);
    voxel_world / (distance * view.pixel_world_per_distance.max(1e-12))
}

/// The bricks to keep resident within `slots`: the root, then children of the brick with the
/// largest `footprint` (pixels per voxel) first, skipping bricks `may_colour` rules out, while
/// a brick's children all fit. In the order they were chosen (the loading order).
pub fn wanted_bricks(
    dims: [usize; 3],
    slots: usize,
    footprint: impl Fn(BrickKey) -> f64,
    may_colour: impl Fn(BrickKey) -> bool,
) -> Vec<BrickKey> {
    /// A refinement candidate ordered by footprint (the key breaks ties, for determinism).
    #[derive(PartialEq)]
    struct Candidate(f64, BrickKey);
    impl Eq for Candidate {}
    impl PartialOrd for Candidate {
        fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Candidate {
        fn cmp(&self, other: &Self) -> std::cmp::Ordering {
            self.0
                .total_cmp(&other.0)
                .then_with(|| other.1.cmp(&self.1))
        }
    }
    let root = BrickKey {
        level: coarsest_level(dims) as u8,
        index: [0; 3],
    };
    let mut wanted = vec![root];
    let mut heap = BinaryHeap::from([Candidate(footprint(root), root)]);
    while let Some(Candidate(_, key)) = heap.pop() {
        if key.level == 0 || !may_colour(key) {
            continue;
        }
        let children: Vec<BrickKey> = key
            .children(dims)
            .into_iter()
            .filter(|&c| may_colour(c))
            .collect();
        if wanted.len() + children.len() > slots {
            continue;
        }
        for child in children {
            wanted.push(child);
            heap.push(Candidate(footprint(child), child));
        }
    }
    wanted
}

/// Per level, which bricks hold a level-0 brick the classification may colour.
struct Colourable {
    grids: Vec<[usize; 3]>,
    flags: Vec<Vec<bool>>,
}

impl Colourable {
    fn new(dims: [usize; 3], coarsest: u32, level0: &[bool]) -> Self {
        let mut grids = vec![brick_grid(dims, 0)];
        let mut flags = vec![level0.to_vec()];
        for level in 1..=coarsest {
            let grid = brick_grid(dims, level);
            let (fine_grid, fine) = (grids[grids.len() - 1], &flags[flags.len() - 1]);
            let mut out = vec![false; grid.iter().product()];
            for z in 0..fine_grid[2] {
                for y in 0..fine_grid[1] {
                    for x in 0..fine_grid[0] {
                        if fine[(z * fine_grid[1] + y) * fine_grid[0] + x] {
                            out[((z / 2) * grid[1] + y / 2) * grid[0] + x / 2] = true;
                        }
                    }
                }
            }
            grids.push(grid);
            flags.push(out);
        }
        Self { grids, flags }
    }

    /// Whether brick `key` holds a level-0 brick that may be coloured.
    fn any_below(&self, key: BrickKey) -> bool {
        let level = usize::from(key.level);
        let (Some(grid), Some(flags)) = (self.grids.get(level), self.flags.get(level)) else {
            return true;
        };
        let [x, y, z] = key.index.map(|i| i as usize);
        flags
            .get((z * grid[1] + y) * grid[0] + x)
            .copied()
            .unwrap_or(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refinement_fills_the_budget_where_the_classification_colours() {
        let dims = [240, 240, 240];
        // 8 × 8 × 8 level-0 bricks; the root is level 3.
        let unlimited = wanted_bricks(dims, usize::MAX, |_| 1.0, |_| true);
        assert_eq!(unlimited.len(), 1 + 8 + 64 + 512);
        // Only the bricks of the slab z = 0 may be coloured: the root, then 4 + 16 + 64 of it.
        let slab = |k: BrickKey| k.index[2] == 0;
        let sheet = wanted_bricks(dims, usize::MAX, |_| 1.0, slab);
        assert_eq!(sheet.len(), 1 + 4 + 16 + 64);
        assert!(sheet.iter().all(|k| k.index[2] == 0));
        // A budget of 30 slots: the root, its 8 children, then two bricks' children.
        let small = wanted_bricks(dims, 30, |k| f64::from(k.index[0]), |_| true);
        assert_eq!(small.len(), 1 + 8 + 16);
        // Largest footprint first: the children of a level-2 brick at x index 1, then those of
        // one of its children at x index 3 (footprint 3), which fill the budget.
        assert!(small[9..17].iter().all(|k| k.level == 1 && k.index[0] >= 2));
        assert!(small[17..].iter().all(|k| k.level == 0 && k.index[0] >= 6));
    }

    #[test]
    fn pools_fit_the_budget_and_the_texture_limit() {
        let slots = BrickPool::slots_for(1 << 30, 4, 2048).unwrap();
        let count: u64 = slots.iter().map(|&n| u64::from(n)).product();
        assert!(count * (SLOT_EDGE as u64).pow(3) * 4 <= 1 << 30);
        assert!(count >= 7000, "{slots:?}");
        assert!(slots.iter().all(|&n| n as usize * SLOT_EDGE <= 2048));
        assert!(BrickPool::slots_for(100_000, 4, 2048).is_none());
    }
}
