//! TIFF volumes through the `tiff` crate: a multi-page file (one page per z slice) or a folder
//! of single-page slices sorted naturally (`slice_2.tif` before `slice_10.tif`).
//!
//! An ImageJ hyperstack's `channels=C` makes its pages C channels, channel fastest then z; a
//! page of several samples per pixel (`SamplesPerPixel` > 1, stored contiguously: grey with
//! extra samples, multiband, RGB, RGBA) makes each sample a channel ([`read_file_channels`];
//! [`read_file`] keeps channel 0); several time frames, separate sample planes, and both at
//! once are refused.
//!
//! Grey samples: 8/16-bit unsigned become u8/u16, 16-bit signed i16,
//! 32-bit float f32; 8-bit signed widens to i16, and 32/64-bit integers and 16/64-bit floats
//! become f32 (exact up to 2²⁴). Every page must have the first page's size and type.
//!
//! Spacing: an ImageJ description (`ImageJ=…`, `spacing=` for z, XResolution/YResolution as
//! pixels per unit for x and y, as `tifffile.imwrite(..., imagej=True)` writes), else 1 on
//! every axis; a sidecar or `--spacing` overrides it (see [`super::LoadOptions::spacing`]).

use std::cmp::Ordering;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use super::paths::file_name;
use crate::channels::{self, MAX_CHANNELS, MultiVolume};
use crate::{Limits, LoadError, Problem, Progress, Volume, VoxelData};

/// Whether a file name has a TIFF extension (`.tif`, `.tiff`, any case).
pub fn is_tiff_name(name: &str) -> bool {
    Path::new(name)
        .extension()
        .is_some_and(|ext| ext.eq_ignore_ascii_case("tif") || ext.eq_ignore_ascii_case("tiff"))
}

/// Natural order of file names: runs of digits compare as numbers, the rest as text.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut a, mut b) = (a.as_bytes(), b.as_bytes());
    loop {
        match (a.first(), b.first()) {
            (None, None) => return Ordering::Equal,
            (None, Some(_)) => return Ordering::Less,
            (Some(_), None) => return Ordering::Greater,
            (Some(x), Some(y)) if x.is_ascii_digit() && y.is_ascii_digit() => {
                let split = |s: &[u8]| {
                    s.iter()
                        .position(|c| !c.is_ascii_digit())
                        .unwrap_or(s.len())
                };
                let (na, nb) = (split(a), split(b));
                let (da, db) = (&a[..na], &b[..nb]);
                // Compare without leading zeros: by length, then digit by digit.
                let trim = |d: &[u8]| {
                    let zeros = d.iter().take_while(|&&c| c == b'0').count();
                    d[zeros..].to_vec()
                };
                let (ta, tb) = (trim(da), trim(db));
                let order = ta.len().cmp(&tb.len()).then_with(|| ta.cmp(&tb));
                if order != Ordering::Equal {
                    return order;
                }
                a = &a[na..];
                b = &b[nb..];
            }
            (Some(x), Some(y)) => {
                let order = x.to_ascii_lowercase().cmp(&y.to_ascii_lowercase());
                if order != Ordering::Equal {
                    return order;
                }
                a = &a[1..];
                b = &b[1..];
            }
        }
    }
}

/// The TIFF slices in `dir`, in natural order (empty when there are none).
pub fn slices_in(dir: &Path) -> Result<Vec<PathBuf>, LoadError> {
    let io = |e| LoadError::new(dir, Problem::Io(e));
    let mut files: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let is_slice = path.is_file()
            && path
                .file_name()
                .is_some_and(|n| is_tiff_name(&n.to_string_lossy()));
        if is_slice {
            files.push(path);
        }
    }
    files.sort_by(|a, b| natural_cmp(&file_name(a), &file_name(b)));
    Ok(files)
}

/// Reads a multi-page TIFF file, one page per z slice (channel 0 of an ImageJ hyperstack).
pub fn read_file(path: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    read_file_channels(path, limits, progress).map(MultiVolume::into_first)
}

/// Reads every channel of a multi-page TIFF file: an ImageJ hyperstack's `channels=C` (its
/// pages in ImageJ's order, channel fastest, then z), else one page per z slice.
pub fn read_file_channels(
    path: &Path,
    limits: &Limits,
    progress: &Progress,
) -> Result<MultiVolume, LoadError> {
    let err = |problem| LoadError::new(path, problem);
    let mut decoder = open(path, limits)?;
    // Count the pages first (their directories only), so the size is checked before any voxel
    // is decoded.
    let mut pages = 1_u64;
    while decoder.more_images() {
        decoder.next_image().map_err(|e| err(tiff_problem(&e)))?;
        pages += 1;
        if pages > limits.max_dim {
            return Err(err(Problem::Dimensions {
                dims: vec![0, 0, pages],
                reason: format!("more than {} pages", limits.max_dim),
            }));
        }
    }
    decoder
        .seek_to_image(0)
        .map_err(|e| err(tiff_problem(&e)))?;
    let first = Page::read_header(&mut decoder).map_err(err)?;
    let page_channels = imagej_channels(&mut decoder, pages).map_err(err)?;
    let samples = u64::from(first.samples);
    if samples > 1 && page_channels > 1 {
        return Err(err(Problem::Unsupported(format!(
            "ImageJ's channels={page_channels} and {samples} samples per pixel: voltf reads \
             channels as pages or as samples, not both"
        ))));
    }
    let slices = pages / page_channels;
    let channels = page_channels * samples;
    let count = limits
        .check_dims(&[u64::from(first.width), u64::from(first.height), slices])
        .map_err(err)?;
    let total = count
        .checked_mul(channels)
        .filter(|&n| n <= limits.max_voxels)
        .ok_or_else(|| {
            err(Problem::Dimensions {
                dims: vec![
                    u64::from(first.width),
                    u64::from(first.height),
                    slices,
                    channels,
                ],
                reason: format!(
                    "{channels} channels of {count} voxels exceed the limit of {} voxels",
                    limits.max_voxels
                ),
            })
        })?;
    // A multi-sample page is decoded, converted and split while the stacks grow: two more
    // copies of a page beside them.
    let page_values = u64::from(first.width)
        .saturating_mul(u64::from(first.height))
        .saturating_mul(samples);
    let transient = if samples > 1 {
        page_values.saturating_mul(2)
    } else {
        0
    };
    first
        .check_memory(total.saturating_add(transient))
        .map_err(err)?;
    let spacing = imagej_spacing(&mut decoder).unwrap_or([1.0; 3]);
    progress.set_total(pages);
    let mut stacks: Vec<Stack> = (0..channels).map(|_| Stack::default()).collect();
    for page in 0..pages {
        progress.check().map_err(|c| err(c.into()))?;
        if page > 0 {
            decoder.next_image().map_err(|e| err(tiff_problem(&e)))?;
        }
        let header = Page::read_header(&mut decoder).map_err(err)?;
        header.same_as(&first, page).map_err(err)?;
        let pixels = decoder.read_image().map_err(|e| err(tiff_problem(&e)))?;
        if samples > 1 {
            // One pixel's samples side by side: one slice of each channel.
            let page_voxels = first.width as usize * first.height as usize;
            let slice = convert(pixels);
            if slice.len() != page_voxels * samples as usize {
                return Err(err(Problem::Truncated {
                    expected: page_voxels as u64 * samples,
                    found: slice.len() as u64,
                }));
            }
            let parts = channels::split(
                slice,
                page_voxels,
                samples as usize,
                channels::ChannelLayout::Interleaved,
            );
            for (stack, part) in stacks.iter_mut().zip(parts) {
                stack.push_slice(part, page_voxels).map_err(err)?;
            }
        } else {
            stacks[(page % page_channels) as usize]
                .push(pixels, &first)
                .map_err(err)?;
        }
        progress.advance(1);
    }
    let dims = [first.width as usize, first.height as usize, slices as usize];
    let data = stacks.into_iter().map(Stack::finish).collect();
    channels::volumes(&file_name(path), dims, spacing, None, data)
        .map_err(|e| err(Problem::Header(e.to_string())))
}

/// The channels an ImageJ hyperstack's description gives its `pages` (1 without one): at
/// most [`MAX_CHANNELS`], dividing the pages; a hyperstack of several time frames is refused.
fn imagej_channels(decoder: &mut Decoder<BufReader<File>>, pages: u64) -> Result<u64, Problem> {
    let Ok(description) = decoder.get_tag_ascii_string(Tag::ImageDescription) else {
        return Ok(1);
    };
    if !description.starts_with("ImageJ=") {
        return Ok(1);
    }
    let field = |key: &str| {
        description.lines().find_map(|line| {
            let (k, v) = line.split_once('=')?;
            (k.trim() == key).then(|| v.trim().parse::<u64>().ok())?
        })
    };
    if let Some(frames) = field("frames").filter(|&f| f > 1) {
        return Err(Problem::Unsupported(format!(
            "an ImageJ hyperstack of {frames} time frames (voltf reads one 3D image)"
        )));
    }
    let channels = field("channels").unwrap_or(1);
    if !(1..=MAX_CHANNELS as u64).contains(&channels) {
        return Err(Problem::Header(format!(
            "ImageJ's channels={channels}: 1 to {MAX_CHANNELS} are read"
        )));
    }
    if !pages.is_multiple_of(channels) {
        return Err(Problem::Header(format!(
            "ImageJ's channels={channels} do not divide the file's {pages} pages"
        )));
    }
    Ok(channels)
}

/// Reads a folder's TIFF slices (`files`, in z order; the first page of each).
pub fn read_slices(
    dir: &Path,
    files: &[PathBuf],
    limits: &Limits,
    progress: &Progress,
) -> Result<Volume, LoadError> {
    let Some(first_file) = files.first() else {
        return Err(LoadError::new(
            dir,
            Problem::Series("no .tif or .tiff slices".into()),
        ));
    };
    let mut decoder = open(first_file, limits)?;
    let first = Page::read_header(&mut decoder).map_err(|p| LoadError::new(first_file, p))?;
    if first.samples > 1 {
        return Err(LoadError::new(
            first_file,
            Problem::Unsupported(format!(
                "{} samples per pixel: a folder of slices is read as grey slices of one sample",
                first.samples
            )),
        ));
    }
    let count = limits
        .check_dims(&[
            u64::from(first.width),
            u64::from(first.height),
            files.len() as u64,
        ])
        .map_err(|p| LoadError::new(dir, p))?;
    first
        .check_memory(count)
        .map_err(|p| LoadError::new(dir, p))?;
    let spacing = imagej_spacing(&mut decoder).unwrap_or([1.0; 3]);
    progress.set_total(files.len() as u64);
    let mut stack = Stack::default();
    for (z, file) in files.iter().enumerate() {
        let err = |problem| LoadError::new(file, problem);
        progress.check().map_err(|c| err(c.into()))?;
        let mut decoder = open(file, limits)?;
        let header = Page::read_header(&mut decoder).map_err(err)?;
        header.same_as(&first, z as u64).map_err(err)?;
        let pixels = decoder.read_image().map_err(|e| err(tiff_problem(&e)))?;
        stack.push(pixels, &first).map_err(err)?;
        progress.advance(1);
    }
    let dims = [first.width as usize, first.height as usize, files.len()];
    Volume::new(file_name(dir), dims, spacing, stack.finish())
        .map_err(|e| LoadError::new(dir, Problem::Header(e.to_string())))
}

/// Opens a TIFF decoder whose buffers may hold one slice of the largest size `limits` allow and
/// the file can back ([`MAX_COMPRESSION_RATIO`] times its length): the crate applies the same
/// bound to the value arrays of the tags, which a lying count would otherwise size.
fn open(path: &Path, limits: &Limits) -> Result<Decoder<BufReader<File>>, LoadError> {
    let file = File::open(path).map_err(|e| LoadError::new(path, Problem::Io(e)))?;
    let file_len = file
        .metadata()
        .map_err(|e| LoadError::new(path, Problem::Io(e)))?
        .len();
    let mut tiff_limits = tiff::decoder::Limits::default();
    // One slice of at most max_dim² 8-byte samples, and no more than max_voxels of them.
    let slice_bytes = limits
        .max_dim
        .saturating_mul(limits.max_dim)
        .min(limits.max_voxels)
        .saturating_mul(8)
        .min(file_len.saturating_mul(MAX_COMPRESSION_RATIO).max(1 << 20));
    tiff_limits.decoding_buffer_size = usize::try_from(slice_bytes).unwrap_or(usize::MAX);
    tiff_limits.intermediate_buffer_size = tiff_limits
        .intermediate_buffer_size
        .min(tiff_limits.decoding_buffer_size);
    Decoder::new(BufReader::new(file))
        .map(|d| d.with_limits(tiff_limits))
        .map_err(|e| LoadError::new(path, tiff_problem(&e)))
}

/// The largest ratio of a page's pixel bytes to its compressed bytes accepted (LZW's codes
/// reach about 2700:1 on constant data, deflate's 1032:1).
pub const MAX_COMPRESSION_RATIO: u64 = 4096;

/// A page's size and sample type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Page {
    width: u32,
    height: u32,
    color: tiff::ColorType,
    /// Samples per pixel (1 for grey).
    samples: u16,
}

impl Page {
    /// Checks that `count` voxels of this page's sample size (as kept: 8 bits in one byte, 16
    /// in two, 32 as f32) and the stack's growth beside them may still be allocated.
    fn check_memory(&self, count: u64) -> Result<(), Problem> {
        let bits = u64::from(bit_depth(self.color).unwrap_or(32));
        let bytes = count.saturating_mul(bits.div_ceil(8).clamp(1, 4));
        crate::memory::check(bytes, crate::memory::reserve(bytes))
    }

    fn read_header(decoder: &mut Decoder<BufReader<File>>) -> Result<Self, Problem> {
        let (width, height) = decoder.dimensions().map_err(|e| tiff_problem(&e))?;
        let color = decoder.colortype().map_err(|e| tiff_problem(&e))?;
        let samples = match color {
            tiff::ColorType::Gray(_) => 1,
            tiff::ColorType::GrayA(_) => 2,
            tiff::ColorType::RGB(_) => 3,
            tiff::ColorType::RGBA(_) => 4,
            tiff::ColorType::Multiband { num_samples, .. }
                if (1..=MAX_CHANNELS as u16).contains(&num_samples) =>
            {
                num_samples
            }
            _ => {
                return Err(Problem::Unsupported(format!(
                    "TIFF pixels {color:?}: voltf reads grey, multiband (up to {MAX_CHANNELS} \
                     samples), RGB and RGBA pages"
                )));
            }
        };
        let tagged = decoder
            .find_tag_unsigned::<u16>(Tag::SamplesPerPixel)
            .map_err(|e| tiff_problem(&e))?
            .unwrap_or(1);
        if tagged != samples {
            return Err(Problem::Unsupported(format!(
                "TIFF pixels {color:?} with SamplesPerPixel {tagged}: voltf reads each sample \
                 as a channel only when the colour type names them all"
            )));
        }
        let planar = decoder
            .find_tag_unsigned::<u16>(Tag::PlanarConfiguration)
            .map_err(|e| tiff_problem(&e))?
            .unwrap_or(1);
        if samples > 1 && planar != 1 {
            return Err(Problem::Unsupported(format!(
                "{samples} samples per pixel in separate planes (PlanarConfiguration {planar}); \
                 voltf reads them stored contiguously"
            )));
        }
        let page = Self {
            width,
            height,
            color,
            samples,
        };
        page.check_backed(decoder)?;
        Ok(page)
    }

    /// Refuses a page whose pixels the file cannot hold: uncompressed, its strips or tiles must
    /// have the bytes the size asks for; compressed, the size may be at most
    /// [`MAX_COMPRESSION_RATIO`] times their bytes. Checked before the decoder allocates.
    fn check_backed(&self, decoder: &mut Decoder<BufReader<File>>) -> Result<(), Problem> {
        let bits = bit_depth(self.color).unwrap_or(8);
        let needed = u64::from(self.width)
            .saturating_mul(u64::from(self.height))
            .saturating_mul(u64::from(self.samples))
            .saturating_mul(u64::from(bits).div_ceil(8));
        let file_len = decoder
            .inner()
            .get_ref()
            .metadata()
            .map_err(Problem::Io)?
            .len();
        let counts = decoder
            .get_tag_u64_vec(Tag::StripByteCounts)
            .or_else(|_| decoder.get_tag_u64_vec(Tag::TileByteCounts))
            .map_err(|e| tiff_problem(&e))?;
        let stored = counts
            .iter()
            .fold(0_u64, |sum, &c| sum.saturating_add(c))
            .min(file_len);
        let compression = decoder
            .find_tag_unsigned::<u16>(Tag::Compression)
            .map_err(|e| tiff_problem(&e))?
            .unwrap_or(1);
        let backed = if compression == 1 {
            // Tiles may pad past the image's edge, so more is fine.
            stored >= needed
        } else {
            needed <= stored.saturating_mul(MAX_COMPRESSION_RATIO)
        };
        if backed {
            return Ok(());
        }
        Err(Problem::Truncated {
            expected: needed,
            found: stored,
        })
    }

    fn same_as(&self, first: &Self, page: u64) -> Result<(), Problem> {
        if self == first {
            return Ok(());
        }
        Err(Problem::Series(format!(
            "slice {page} is {}×{} {:?}, the first {}×{} {:?}",
            self.width, self.height, self.color, first.width, first.height, first.color
        )))
    }
}

/// The slices decoded so far, in the first slice's voxel type.
#[derive(Default)]
struct Stack {
    data: Option<VoxelData>,
}

impl Stack {
    fn push(&mut self, pixels: DecodingResult, page: &Page) -> Result<(), Problem> {
        self.push_slice(convert(pixels), page.width as usize * page.height as usize)
    }

    /// Appends one channel's slice of `voxels` values (a multi-sample page split).
    fn push_slice(&mut self, slice: VoxelData, voxels: usize) -> Result<(), Problem> {
        if slice.len() != voxels {
            return Err(Problem::Truncated {
                expected: voxels as u64,
                found: slice.len() as u64,
            });
        }
        match (&mut self.data, slice) {
            (None, slice) => self.data = Some(slice),
            (Some(VoxelData::U8(all)), VoxelData::U8(s)) => all.extend_from_slice(&s),
            (Some(VoxelData::U16(all)), VoxelData::U16(s)) => all.extend_from_slice(&s),
            (Some(VoxelData::I16(all)), VoxelData::I16(s)) => all.extend_from_slice(&s),
            (Some(VoxelData::F32(all)), VoxelData::F32(s)) => all.extend_from_slice(&s),
            _ => return Err(Problem::Series("slices of different sample types".into())),
        }
        Ok(())
    }

    fn finish(self) -> VoxelData {
        self.data.unwrap_or(VoxelData::U8(Vec::new()))
    }
}

/// The bits per sample of a page's colour type (`None` for one voltf does not read).
fn bit_depth(color: tiff::ColorType) -> Option<u8> {
    match color {
        tiff::ColorType::Gray(b)
        | tiff::ColorType::GrayA(b)
        | tiff::ColorType::RGB(b)
        | tiff::ColorType::RGBA(b)
        | tiff::ColorType::Multiband { bit_depth: b, .. } => Some(b),
        _ => None,
    }
}

/// A decoded page as voxel data (module docs: which types widen).
#[allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    reason = "32/64-bit samples become f32, as the module documents"
)]
fn convert(pixels: DecodingResult) -> VoxelData {
    match pixels {
        DecodingResult::U8(v) => VoxelData::U8(v),
        DecodingResult::U16(v) => VoxelData::U16(v),
        DecodingResult::I16(v) => VoxelData::I16(v),
        DecodingResult::F32(v) => VoxelData::F32(v),
        DecodingResult::I8(v) => VoxelData::I16(v.into_iter().map(i16::from).collect()),
        DecodingResult::U32(v) => VoxelData::F32(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::I32(v) => VoxelData::F32(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::U64(v) => VoxelData::F32(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::I64(v) => VoxelData::F32(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::F16(v) => VoxelData::F32(v.into_iter().map(f32::from).collect()),
        DecodingResult::F64(v) => VoxelData::F32(v.into_iter().map(|x| x as f32).collect()),
    }
}

/// The spacing an ImageJ description gives (None without one).
fn imagej_spacing(decoder: &mut Decoder<BufReader<File>>) -> Option<[f64; 3]> {
    let description = decoder.get_tag_ascii_string(Tag::ImageDescription).ok()?;
    if !description.starts_with("ImageJ=") {
        return None;
    }
    let field = |key: &str| {
        description.lines().find_map(|line| {
            let (k, v) = line.split_once('=')?;
            (k.trim() == key).then(|| v.trim().parse::<f64>().ok())?
        })
    };
    // Resolution is pixels per unit; spacing is its inverse.
    let mut per_unit = |tag: Tag| -> Option<f64> {
        let value = decoder.get_tag(tag).ok()?;
        let (n, d) = match value {
            tiff::decoder::ifd::Value::Rational(n, d) => (f64::from(n), f64::from(d)),
            other => (other.into_f64().ok()?, 1.0),
        };
        (n > 0.0 && d > 0.0).then(|| d / n)
    };
    let sx = per_unit(Tag::XResolution).unwrap_or(1.0);
    let sy = per_unit(Tag::YResolution).unwrap_or(sx);
    let sz = field("spacing").unwrap_or(1.0);
    let spacing = [sx, sy, sz];
    crate::volume::spacing_is_valid(spacing).then_some(spacing)
}

/// A TIFF decoding error as a problem: the crate's message on one line.
fn tiff_problem(error: &tiff::TiffError) -> Problem {
    match error {
        tiff::TiffError::IoError(e) => Problem::Io(std::io::Error::new(e.kind(), e.to_string())),
        tiff::TiffError::UnsupportedError(e) => Problem::Unsupported(format!("TIFF {e}")),
        tiff::TiffError::LimitsExceeded => Problem::Dimensions {
            dims: Vec::new(),
            reason: "a TIFF page exceeds the size limit".into(),
        },
        other => Problem::Header(format!("TIFF: {other}")),
    }
}

#[cfg(test)]
mod tests {
    use super::natural_cmp;
    use std::cmp::Ordering;

    #[test]
    fn natural_order() {
        assert_eq!(natural_cmp("slice_2.tif", "slice_10.tif"), Ordering::Less);
        assert_eq!(
            natural_cmp("slice_010.tif", "slice_9.tif"),
            Ordering::Greater
        );
        assert_eq!(natural_cmp("a1b2", "a1b10"), Ordering::Less);
        assert_eq!(natural_cmp("A.tif", "a.tif"), Ordering::Equal);
        assert_eq!(natural_cmp("s", "s1"), Ordering::Less);
    }
}
