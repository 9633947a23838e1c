//! OME-Zarr images through the `zarrs` crate: NGFF v0.4 (on Zarr v2) and v0.5 (on Zarr v3),
//! from a local folder or an HTTP(S) URL ([`super::http_store`]).
//!
//! A source is what a user types: `PATH.zarr` or `http://host/…/image.zarr`, optionally with a
//! query `?level=N` (multiscale level, 0 the finest; default the finest whose voxels fit the
//! limits) and `&channel=C&time=T` (index along the non-spatial axes, default 0). The first
//! multiscale of the group is read. Its spatial axes `z`, `y`, `x` (in that order among the axes;
//! the last three axes when an older file names none) become the volume's, x fastest; the
//! spacing is the dataset's `scale` times the multiscale's, the origin its `translation`s.
//! Sample types: uint8, uint16, int16, float32 kept; int8 widened to i16; 32/64-bit integers
//! and float64 stored as f32.

use std::sync::Arc;

use zarrs::array::chunk_cache::{ChunkCache, ChunkCacheDecodedLruSizeLimit};
use zarrs::array::{Array, ArraySubset, CodecOptions, DataType, data_type};
use zarrs::group::Group;
use zarrs::storage::ReadableStorageTraits;

use super::http_store::{HttpStore, Network};
use super::local_store::LocalStore;
use super::zarr_codecs::open_array;

use crate::channels::{MAX_CHANNELS, MultiVolume};
use crate::{Limits, LoadError, Orientation, Problem, Progress, Volume, VoxelData};

/// Storage the reader reads from.
pub type Store = Arc<dyn ReadableStorageTraits>;

/// Whether `spec` names an OME-Zarr image: a `.zarr` folder or URL (with or without a query).
pub fn is_zarr(spec: &str) -> bool {
    let base = spec.split('?').next().unwrap_or(spec);
    let base = base.trim_end_matches('/');
    base.to_ascii_lowercase().ends_with(".zarr")
}

/// A parsed source: where, and which level, channel and time point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Source {
    /// The folder path or URL, without the query.
    pub location: String,
    /// Multiscale level; `None` for the finest that fits.
    pub level: Option<usize>,
    /// Index along a channel axis.
    pub channel: u64,
    /// Index along a time axis.
    pub time: u64,
    /// Timeouts and retries of a remote location's reads.
    pub network: Network,
}

impl Source {
    /// Parses `LOCATION[?level=N][&channel=C][&time=T]`.
    pub fn parse(spec: &str) -> Result<Self, String> {
        let (location, query) = spec.split_once('?').unwrap_or((spec, ""));
        let mut source = Self {
            location: location.to_owned(),
            level: None,
            channel: 0,
            time: 0,
            network: Network::default(),
        };
        for pair in query.split('&').filter(|p| !p.is_empty()) {
            let (key, value) = pair
                .split_once('=')
                .ok_or_else(|| format!("query `{pair}`: expected KEY=VALUE"))?;
            let number: u64 = value
                .parse()
                .map_err(|_| format!("query `{pair}`: {value:?} is not a whole number"))?;
            match key {
                "level" => source.level = Some(usize::try_from(number).unwrap_or(usize::MAX)),
                "channel" => source.channel = number,
                "time" => source.time = number,
                other => {
                    return Err(format!(
                        "unknown query key {other:?} (level, channel, time)"
                    ));
                }
            }
        }
        Ok(source)
    }

    /// The image's name: the last component of its location.
    pub fn name(&self) -> String {
        self.location
            .trim_end_matches('/')
            .rsplit('/')
            .next()
            .unwrap_or(&self.location)
            .to_owned()
    }

    /// Whether the location is an HTTP(S) URL.
    pub fn is_remote(&self) -> bool {
        self.location.starts_with("http://") || self.location.starts_with("https://")
    }

    /// The store of the location.
    pub fn open_store(&self) -> Result<Store, Problem> {
        if self.is_remote() {
            let store = HttpStore::new(&self.location, self.network)
                .map_err(|e| Problem::Header(format!("bad URL: {e}")))?;
            Ok(Arc::new(store))
        } else {
            let store = LocalStore::new(&self.location)
                .map_err(|e| Problem::Io(std::io::Error::new(std::io::ErrorKind::NotFound, e)))?;
            Ok(Arc::new(store))
        }
    }
}

/// One resolution level of a multiscale image.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// The array's path in the group.
    pub path: String,
    /// Voxels along x, y, z.
    pub dims: [u64; 3],
    /// Spacing along x, y, z (the axes' units).
    pub spacing: [f64; 3],
    /// World position of voxel (0, 0, 0) along x, y, z.
    pub origin: [f64; 3],
}

/// An opened OME-Zarr image: its levels, finest first, and how its axes map to x, y, z.
pub struct Image {
    store: Store,
    /// The levels, finest first.
    pub levels: Vec<Level>,
    /// The array axis of x, y, z.
    spatial: [usize; 3],
    /// Number of array axes.
    rank: usize,
    /// The axis names (for messages).
    axes: Vec<String>,
    /// The non-spatial axes' indices to read.
    fixed: Vec<(usize, u64)>,
    /// Samples along the channel axis (`c` or `channel…`); 1 without one.
    pub channels: u64,
}

/// Whether an axis name is a channel axis's.
fn is_channel_axis(name: &str) -> bool {
    let name = name.to_ascii_lowercase();
    name == "c" || name.starts_with("channel")
}

/// Opens the image at `source` (metadata only).
pub fn open(source: &Source) -> Result<Image, Problem> {
    let store = source.open_store()?;
    let group = Group::open(store.clone(), "/")
        .map_err(|e| Problem::Header(format!("not a Zarr group: {e}")))?;
    let attributes = group.attributes();
    // v0.5 nests the NGFF metadata under "ome"; v0.4 has it at the top.
    let ngff = attributes
        .get("ome")
        .and_then(|o| o.as_object())
        .unwrap_or(attributes);
    let multiscale = ngff
        .get("multiscales")
        .and_then(|m| m.as_array())
        .and_then(|m| m.first())
        .and_then(|m| m.as_object())
        .ok_or_else(|| Problem::Header("no OME-Zarr `multiscales` in the group".into()))?;
    let datasets = multiscale
        .get("datasets")
        .and_then(|d| d.as_array())
        .filter(|d| !d.is_empty())
        .ok_or_else(|| Problem::Header("the multiscale lists no datasets".into()))?;
    let mut global: Option<Transforms> = None;
    let mut levels = Vec::new();
    let mut layout: Option<(usize, Vec<String>, [usize; 3])> = None;
    let mut channels = 1;
    for dataset in datasets {
        let path = dataset
            .get("path")
            .and_then(|p| p.as_str())
            .ok_or_else(|| Problem::Header("a dataset without a path".into()))?;
        let array = open_array(&store, &format!("/{}", path.trim_start_matches('/')))
            .map_err(|e| Problem::Header(format!("dataset {path:?}: {e}")))?;
        let shape = array.shape().to_vec();
        let rank = shape.len();
        if layout.is_none() {
            let names = axis_names(multiscale.get("axes"), rank)?;
            let spatial = spatial_axes(&names)?;
            channels = names
                .iter()
                .position(|n| is_channel_axis(n))
                .map_or(1, |a| shape[a]);
            layout = Some((rank, names, spatial));
        }
        let Some((first_rank, _, spatial)) = &layout else {
            continue;
        };
        if rank != *first_rank {
            return Err(Problem::Header(format!(
                "dataset {path:?} has {rank} axes, the first {first_rank}"
            )));
        }
        let global = match global {
            Some(ref known) => known,
            None => global.insert(transforms(
                multiscale.get("coordinateTransformations"),
                rank,
                "the multiscale's",
            )?),
        };
        let own = transforms(
            dataset.get("coordinateTransformations"),
            rank,
            &format!("dataset {path:?}'s"),
        )?;
        let scale = |axis: usize| own.scale(axis) * global.scale(axis);
        let offset =
            |axis: usize| own.translation(axis) * global.scale(axis) + global.translation(axis);
        levels.push(Level {
            path: path.to_owned(),
            dims: spatial.map(|a| shape[a]),
            spacing: spatial.map(scale),
            origin: spatial.map(offset),
        });
    }
    let Some((rank, axes, spatial)) = layout else {
        return Err(Problem::Header("the multiscale lists no datasets".into()));
    };
    let fixed = (0..rank)
        .filter(|a| !spatial.contains(a))
        .map(|a| {
            let name = axes[a].to_ascii_lowercase();
            let index = if is_channel_axis(&name) {
                source.channel
            } else if name == "t" || name.starts_with("time") {
                source.time
            } else {
                0
            };
            (a, index)
        })
        .collect();
    Ok(Image {
        store,
        levels,
        spatial,
        rank,
        axes,
        fixed,
        channels,
    })
}

impl Image {
    /// Reads channel `c` from now on (the channel axis's index; no-op without one).
    pub fn set_channel(&mut self, c: u64) {
        for (axis, index) in &mut self.fixed {
            if is_channel_axis(&self.axes[*axis]) {
                *index = c;
            }
        }
    }
}

impl Image {
    /// The finest level whose size `limits` accept.
    pub fn finest_fitting(&self, limits: &Limits) -> Option<usize> {
        (0..self.levels.len()).find(|&k| limits.check_dims(&self.levels[k].dims).is_ok())
    }

    /// Reads level `k` into a volume named `name`, slab by slab along z (progress counts
    /// slices; cancellation is checked between slabs).
    pub fn read_level(
        &self,
        k: usize,
        name: &str,
        limits: &Limits,
        progress: &Progress,
    ) -> Result<Volume, Problem> {
        let Some(level) = self.levels.get(k) else {
            return Err(Problem::Header(format!(
                "level {k} does not exist (the image has {})",
                self.levels.len()
            )));
        };
        let reader = self.level_reader(k)?;
        let count = limits.check_dims(&level.dims)?;
        let [nx, ny, nz] = level.dims;
        let slab_z = self.slab_depth(&reader.array, nx * ny);
        // The volume, and one slab being decoded beside it.
        let slab = slab_z.min(nz) * nx * ny;
        let bytes = count
            .saturating_add(slab)
            .saturating_mul(reader.kind.bytes());
        crate::memory::check(bytes, crate::memory::reserve(bytes))?;
        progress.set_total(nz);
        let mut data = reader
            .kind
            .empty(usize::try_from(count).unwrap_or(usize::MAX));
        let mut z = 0;
        while z < nz {
            progress.check()?;
            let depth = slab_z.min(nz - z);
            let subset = reader.subset([0, 0, z], [nx, ny, z + depth]);
            reader.kind.append(&*reader.array, &subset, &mut data)?;
            progress.advance(depth);
            z += depth;
        }
        let dims = level.dims.map(|d| d as usize);
        let orientation = Orientation {
            origin: level.origin,
            ..Orientation::default()
        };
        Volume::new(name, dims, level.spacing, data)
            .map(|v| v.with_orientation(orientation))
            .map_err(|e| Problem::Header(e.to_string()))
    }

    /// Slices per slab: the chunks' depth along z, at least enough for 4 MiB of voxels.
    fn slab_depth<T: ?Sized + ReadableStorageTraits>(&self, array: &Array<T>, slice: u64) -> u64 {
        let chunk_z = array
            .chunk_shape(&vec![0; self.rank])
            .ok()
            .and_then(|c| c.get(self.spatial[2]).map(|d| d.get()))
            .unwrap_or(1);
        let min_slices = (1_u64 << 22).div_ceil(slice.max(1));
        chunk_z * min_slices.div_ceil(chunk_z).max(1)
    }
}

/// One level of an image opened for reading boxes and slabs of it (never the whole level at
/// once): the streamed histograms' [`SlabSource`](crate::histogram::streamed::SlabSource) and the bricks' reader.
pub struct LevelReader {
    array: Arc<Array<dyn ReadableStorageTraits>>,
    /// Decoded chunks kept for boxes that share them (bricks), when asked for.
    cache: Option<ChunkCacheDecodedLruSizeLimit>,
    kind: SampleKind,
    /// The level's voxels along x, y, z.
    pub dims: [u64; 3],
    /// The level's spacing.
    pub spacing: [f64; 3],
    spatial: [usize; 3],
    rank: usize,
    fixed: Vec<(usize, u64)>,
    chunk_z: u64,
}

impl Image {
    /// Level `k` for reading by boxes and slabs.
    pub fn level_reader(&self, k: usize) -> Result<LevelReader, Problem> {
        let Some(level) = self.levels.get(k) else {
            return Err(Problem::Header(format!(
                "level {k} does not exist (the image has {})",
                self.levels.len()
            )));
        };
        let array = open_array(&self.store, &format!("/{}", level.path))
            .map_err(|e| Problem::Header(format!("dataset {:?}: {e}", level.path)))?;
        let shape = array.shape().to_vec();
        for &(axis, index) in &self.fixed {
            if index >= shape[axis] {
                return Err(Problem::Header(format!(
                    "index {index} along axis {:?} of length {}",
                    self.axes[axis], shape[axis]
                )));
            }
        }
        let kind = SampleKind::of(array.data_type())?;
        let chunk_z = array
            .chunk_shape(&vec![0; self.rank])
            .ok()
            .and_then(|c| c.get(self.spatial[2]).map(|d| d.get()))
            .unwrap_or(1);
        Ok(LevelReader {
            array: Arc::new(array),
            cache: None,
            kind,
            dims: level.dims,
            spacing: level.spacing,
            spatial: self.spatial,
            rank: self.rank,
            fixed: self.fixed.clone(),
            chunk_z,
        })
    }
}

impl LevelReader {
    /// The voxel type the level's values are kept as in a [`Volume`].
    pub fn voxel_type(&self) -> crate::VoxelType {
        match self.kind {
            SampleKind::U8 => crate::VoxelType::U8,
            SampleKind::U16 => crate::VoxelType::U16,
            SampleKind::I16 | SampleKind::I8 => crate::VoxelType::I16,
            _ => crate::VoxelType::F32,
        }
    }

    /// Keeps up to `bytes` of decoded chunks (least recently used out first) for later boxes:
    /// a brick of 32³ reads parts of up to eight chunks, which its neighbours read again.
    #[must_use]
    pub fn with_chunk_cache(mut self, bytes: u64) -> Self {
        self.cache = Some(ChunkCacheDecodedLruSizeLimit::new(
            Arc::clone(&self.array),
            bytes,
        ));
        self
    }

    /// Whether the level's voxels are read as u8.
    pub fn is_u8(&self) -> bool {
        self.kind == SampleKind::U8
    }

    /// The voxels of the box `[lo, hi)` (x, y, z; x fastest) in the stored type (as
    /// [`read`] converts it).
    pub fn read_box(&self, lo: [u64; 3], hi: [u64; 3]) -> Result<VoxelData, Problem> {
        if (0..3).any(|a| lo[a] >= hi[a] || hi[a] > self.dims[a]) {
            return Err(Problem::Header(format!(
                "box {lo:?}..{hi:?} is not inside the level's {:?} voxels",
                self.dims
            )));
        }
        let count = (0..3).map(|a| hi[a] - lo[a]).product::<u64>();
        let mut data = self.kind.empty(usize::try_from(count).unwrap_or(0));
        let subset = self.subset(lo, hi);
        match &self.cache {
            Some(cache) => self.kind.append(cache, &subset, &mut data)?,
            None => self.kind.append(&*self.array, &subset, &mut data)?,
        }
        Ok(data)
    }

    /// The array subset of the box `[lo, hi)` (x, y, z) at the fixed indices of the other
    /// axes.
    fn subset(&self, lo: [u64; 3], hi: [u64; 3]) -> ArraySubset {
        let ranges: Vec<std::ops::Range<u64>> = (0..self.rank)
            .map(|a| {
                if let Some(k) = self.spatial.iter().position(|&s| s == a) {
                    lo[k]..hi[k]
                } else {
                    let index = self
                        .fixed
                        .iter()
                        .find(|(axis, _)| *axis == a)
                        .map_or(0, |(_, i)| *i);
                    index..index + 1
                }
            })
            .collect();
        ArraySubset::new_with_ranges(&ranges)
    }
}

impl crate::histogram::streamed::SlabSource for LevelReader {
    fn dims(&self) -> [usize; 3] {
        self.dims.map(|d| d as usize)
    }

    fn spacing(&self) -> [f64; 3] {
        self.spacing
    }

    fn slab_depth(&self) -> usize {
        // Whole chunks along z, so no chunk is decoded twice; thinner when a chunk's depth of
        // slices would exceed 256 MiB of voxels.
        let slice = (self.dims[0] * self.dims[1]).max(1);
        let most = ((1u64 << 28) / (slice * self.kind.bytes())).max(1);
        usize::try_from(self.chunk_z.clamp(1, most)).unwrap_or(1)
    }

    fn read_slices(&self, z: std::ops::Range<usize>) -> Result<VoxelData, Problem> {
        let [nx, ny, _] = self.dims;
        self.read_box([0, 0, z.start as u64], [nx, ny, z.end as u64])
    }

    fn voxel_bytes(&self) -> u64 {
        self.kind.bytes()
    }
}

/// Reads the OME-Zarr `spec` (see the module docs) within `limits`.
pub fn read(spec: &str, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    let err = |problem| LoadError::new(spec, problem);
    let source = Source::parse(spec).map_err(|m| err(Problem::Header(m)))?;
    let image = open(&source).map_err(err)?;
    let level = level_to_read(&source, &image, limits, "the image").map_err(err)?;
    image
        .read_level(level, &source.name(), limits, progress)
        .map_err(err)
}

/// Whether `spec`'s query names a channel (`channel=C`).
pub fn names_channel(spec: &str) -> bool {
    spec.split_once('?')
        .is_some_and(|(_, q)| q.split('&').any(|p| p.starts_with("channel=")))
}

/// The level `source` names, else the finest of `image` within `limits`.
fn level_to_read(
    source: &Source,
    image: &Image,
    limits: &Limits,
    what: &str,
) -> Result<usize, Problem> {
    match source.level {
        Some(k) => Ok(k),
        None => image
            .finest_fitting(limits)
            .ok_or_else(|| Problem::Dimensions {
                dims: image
                    .levels
                    .last()
                    .map(|l| l.dims.to_vec())
                    .unwrap_or_default(),
                reason: format!("no level of {what} fits the size limits"),
            }),
    }
}

/// Reads every channel of the OME-Zarr `spec` (all of its channel axis unless the query names
/// one with `channel=C`) at the finest level whose channels together fit `limits`.
pub fn read_channels(
    spec: &str,
    limits: &Limits,
    progress: &Progress,
) -> Result<MultiVolume, LoadError> {
    let err = |problem| LoadError::new(spec, problem);
    let source = Source::parse(spec).map_err(|m| err(Problem::Header(m)))?;
    let mut image = open(&source).map_err(err)?;
    let count = if names_channel(spec) {
        1
    } else {
        image.channels
    };
    if count > MAX_CHANNELS as u64 {
        return Err(err(Problem::Unsupported(format!(
            "{count} channels: at most {MAX_CHANNELS} are read together (name one with \
             ?channel=C)"
        ))));
    }
    let together = Limits {
        max_voxels: limits.max_voxels / count.max(1),
        ..*limits
    };
    let what = if count > 1 {
        format!("the image's {count} channels")
    } else {
        "the image".to_owned()
    };
    let level = level_to_read(&source, &image, &together, &what).map_err(err)?;
    if count <= 1 {
        return image
            .read_level(level, &source.name(), limits, progress)
            .map(MultiVolume::single)
            .map_err(err);
    }
    let mut channels = Vec::with_capacity(count as usize);
    for c in 0..count {
        image.set_channel(c);
        channels.push(
            image
                .read_level(level, &source.name(), &together, progress)
                .map_err(err)?,
        );
    }
    MultiVolume::new(channels).map_err(|e| err(Problem::Header(e.to_string())))
}

/// The axis names, or `z, y, x` for the last three when the metadata names none (v0.3).
fn axis_names(axes: Option<&serde_json::Value>, rank: usize) -> Result<Vec<String>, Problem> {
    let Some(axes) = axes.and_then(|a| a.as_array()) else {
        if rank < 3 {
            return Err(Problem::Header(format!(
                "{rank} axes: a volume needs three"
            )));
        }
        let mut names: Vec<String> = (0..rank - 3).map(|k| format!("axis{k}")).collect();
        names.extend(["z", "y", "x"].map(String::from));
        return Ok(names);
    };
    if axes.len() != rank {
        return Err(Problem::Header(format!(
            "{} axes named for an array of {rank}",
            axes.len()
        )));
    }
    Ok(axes
        .iter()
        .map(|a| {
            a.get("name")
                .and_then(|n| n.as_str())
                .or_else(|| a.as_str())
                .unwrap_or("")
                .to_owned()
        })
        .collect())
}

/// The array axes of x, y, z: named so, with z before y before x.
fn spatial_axes(names: &[String]) -> Result<[usize; 3], Problem> {
    let find = |n: &str| names.iter().position(|a| a.eq_ignore_ascii_case(n));
    let (Some(x), Some(y), Some(z)) = (find("x"), find("y"), find("z")) else {
        return Err(Problem::Unsupported(format!(
            "OME-Zarr axes {names:?}: a volume needs z, y and x"
        )));
    };
    if !(z < y && y < x) {
        return Err(Problem::Unsupported(format!(
            "OME-Zarr axes {names:?}: voltf reads z, y, x in that order"
        )));
    }
    if x + 1 != names.len() {
        return Err(Problem::Unsupported(format!(
            "OME-Zarr axes {names:?}: x must be the last (fastest) axis"
        )));
    }
    Ok([x, y, z])
}

/// A list of coordinate transformations: the product of its scales and the sum of its
/// translations (applied in order: a translation after a scale is not scaled).
struct Transforms {
    scale: Option<Vec<f64>>,
    translation: Option<Vec<f64>>,
}

impl Transforms {
    /// The scale along array axis `axis` (1 without a scale).
    fn scale(&self, axis: usize) -> f64 {
        self.scale.as_ref().map_or(1.0, |s| s[axis])
    }

    /// The translation along array axis `axis` (0 without one).
    fn translation(&self, axis: usize) -> f64 {
        self.translation.as_ref().map_or(0.0, |t| t[axis])
    }
}

/// The scale and translation of a `coordinateTransformations` list over `rank` axes; `what`
/// names the list's owner in messages. NGFF 0.4: "The length of the scale and translation array
/// MUST be the same as the length of axes" — a shorter, longer or non-numeric list is refused,
/// not dropped.
fn transforms(
    value: Option<&serde_json::Value>,
    rank: usize,
    what: &str,
) -> Result<Transforms, Problem> {
    let mut out = Transforms {
        scale: None,
        translation: None,
    };
    let Some(list) = value.and_then(|v| v.as_array()) else {
        return Ok(out);
    };
    let numbers = |t: &serde_json::Value, key: &str| -> Result<Vec<f64>, Problem> {
        let list = t.get(key).and_then(|v| v.as_array()).ok_or_else(|| {
            Problem::Header(format!(
                "{what} {key} transformation has no list of numbers"
            ))
        })?;
        let values: Option<Vec<f64>> = list.iter().map(serde_json::Value::as_f64).collect();
        let values = values.ok_or_else(|| {
            Problem::Header(format!(
                "{what} {key} {list:?} holds a value that is not a number"
            ))
        })?;
        if values.len() != rank {
            return Err(Problem::Header(format!(
                "{what} {key} has {} values for {rank} axes (NGFF: one per axis)",
                values.len()
            )));
        }
        Ok(values)
    };
    for t in list {
        match t.get("type").and_then(|v| v.as_str()) {
            Some("scale") => {
                let s = numbers(t, "scale")?;
                if !s.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(Problem::Header(format!(
                        "{what} scale {s:?} must be positive"
                    )));
                }
                out.scale = Some(s);
            }
            Some("translation") => {
                let t = numbers(t, "translation")?;
                if !t.iter().all(|v| v.is_finite()) {
                    return Err(Problem::Header(format!(
                        "{what} translation {t:?} must be finite"
                    )));
                }
                out.translation = Some(t);
            }
            Some("identity") | None => {}
            Some(other) => {
                return Err(Problem::Unsupported(format!(
                    "OME-Zarr transformation {other:?}"
                )));
            }
        }
    }
    Ok(out)
}

/// How a Zarr data type is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SampleKind {
    U8,
    U16,
    I16,
    F32,
    I8,
    I32,
    U32,
    I64,
    U64,
    F64,
}

impl SampleKind {
    fn of(ty: &DataType) -> Result<Self, Problem> {
        let table = [
            (data_type::uint8(), Self::U8),
            (data_type::uint16(), Self::U16),
            (data_type::int16(), Self::I16),
            (data_type::float32(), Self::F32),
            (data_type::int8(), Self::I8),
            (data_type::int32(), Self::I32),
            (data_type::uint32(), Self::U32),
            (data_type::int64(), Self::I64),
            (data_type::uint64(), Self::U64),
            (data_type::float64(), Self::F64),
        ];
        table
            .into_iter()
            .find(|(t, _)| t == ty)
            .map(|(_, k)| k)
            .ok_or_else(|| Problem::Unsupported(format!("Zarr data type {ty:?}")))
    }

    /// Bytes per voxel as stored in a [`VoxelData`].
    fn bytes(self) -> u64 {
        match self {
            Self::U8 => 1,
            Self::U16 | Self::I16 | Self::I8 => 2,
            _ => 4,
        }
    }

    fn empty(self, capacity: usize) -> VoxelData {
        match self {
            Self::U8 => VoxelData::U8(Vec::with_capacity(capacity)),
            Self::U16 => VoxelData::U16(Vec::with_capacity(capacity)),
            Self::I16 | Self::I8 => VoxelData::I16(Vec::with_capacity(capacity)),
            _ => VoxelData::F32(Vec::with_capacity(capacity)),
        }
    }

    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        reason = "32/64-bit samples become f32, as the module documents"
    )]
    fn append(
        self,
        array: &impl Fetch,
        subset: &ArraySubset,
        data: &mut VoxelData,
    ) -> Result<(), Problem> {
        let (a, s) = (array, subset);
        match (self, data) {
            (Self::U8, VoxelData::U8(d)) => extend(d, a.fetch::<u8>(s)?),
            (Self::U16, VoxelData::U16(d)) => extend(d, a.fetch::<u16>(s)?),
            (Self::I16, VoxelData::I16(d)) => extend(d, a.fetch::<i16>(s)?),
            (Self::I8, VoxelData::I16(d)) => {
                d.extend(a.fetch::<i8>(s)?.into_iter().map(i16::from));
            }
            (Self::F32, VoxelData::F32(d)) => extend(d, a.fetch::<f32>(s)?),
            (Self::I32, VoxelData::F32(d)) => {
                d.extend(a.fetch::<i32>(s)?.into_iter().map(|v| v as f32));
            }
            (Self::U32, VoxelData::F32(d)) => {
                d.extend(a.fetch::<u32>(s)?.into_iter().map(|v| v as f32));
            }
            (Self::I64, VoxelData::F32(d)) => {
                d.extend(a.fetch::<i64>(s)?.into_iter().map(|v| v as f32));
            }
            (Self::U64, VoxelData::F32(d)) => {
                d.extend(a.fetch::<u64>(s)?.into_iter().map(|v| v as f32));
            }
            (Self::F64, VoxelData::F32(d)) => {
                d.extend(a.fetch::<f64>(s)?.into_iter().map(|v| v as f32));
            }
            _ => return Err(Problem::Header("inconsistent sample type".into())),
        }
        Ok(())
    }
}

/// Appends `fetched` to `data`; moves it in when `data` is empty (one copy and one fresh
/// allocation fewer: the usual read of one box).
fn extend<T>(data: &mut Vec<T>, fetched: Vec<T>) {
    if data.is_empty() {
        *data = fetched;
    } else {
        data.extend(fetched);
    }
}

/// Reads the elements of an array subset: from the store, or through a chunk cache.
trait Fetch {
    /// The subset's elements, C order.
    fn fetch<E: zarrs::array::ElementOwned>(&self, subset: &ArraySubset)
    -> Result<Vec<E>, Problem>;
}

impl<T: ?Sized + ReadableStorageTraits + 'static> Fetch for Array<T> {
    fn fetch<E: zarrs::array::ElementOwned>(
        &self,
        subset: &ArraySubset,
    ) -> Result<Vec<E>, Problem> {
        self.retrieve_array_subset::<Vec<E>>(subset)
            .map_err(|e| Problem::Decompress(e.to_string()))
    }
}

impl Fetch for ChunkCacheDecodedLruSizeLimit {
    fn fetch<E: zarrs::array::ElementOwned>(
        &self,
        subset: &ArraySubset,
    ) -> Result<Vec<E>, Problem> {
        ChunkCache::retrieve_array_subset::<Vec<E>>(self, subset, &CodecOptions::default())
            .map_err(|e| Problem::Decompress(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::{Source, is_zarr};

    #[test]
    fn sources() {
        assert!(is_zarr("a/b.ome.zarr"));
        assert!(is_zarr("http://127.0.0.1:9/x.zarr/?level=2"));
        assert!(!is_zarr("a.nrrd"));
        let s = Source::parse("http://h/x.zarr?level=2&channel=1").unwrap();
        assert_eq!(s.location, "http://h/x.zarr");
        assert_eq!((s.level, s.channel, s.time), (Some(2), 1, 0));
        assert!(s.is_remote());
        assert!(Source::parse("x.zarr?level=-1").is_err());
        assert!(Source::parse("x.zarr?zoom=1").is_err());
    }
}
