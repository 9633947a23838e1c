//! DICOM reader: a folder of slice files, or an explicit list of them, read as one volume.
//!
//! Each file's attributes are parsed with `dicom-object` up to (not including) the Pixel Data
//! element, so that whatever follows it — real archives carry e.g. megabytes of zero padding
//! after the pixels, which the full parser rejects — does not matter. For the uncompressed
//! transfer syntaxes (implicit / explicit VR little endian, explicit VR big endian) the pixel
//! bytes are then read straight from the file at the offset where the parser stopped; for
//! compressed (encapsulated) ones the whole file is parsed and `dicom-pixeldata` decodes them.
//!
//! Rules:
//! * In a folder, every regular file is tried (not sub-folders). Files without the `DICM`
//!   marker and DICOM files without pixel data (`DICOMDIR`, reports, ...) are skipped quietly; a
//!   file that claims to be DICOM but does not parse is an error. A folder with no image is an
//!   error. In an explicit file list every file must be a DICOM image.
//! * All slices must belong to one series (`SeriesInstanceUID`): when several are present the
//!   error lists each with its slice count instead of guessing which one was meant.
//! * Slices must share `Rows`, `Columns`, `BitsAllocated`, `PixelRepresentation`,
//!   `PixelSpacing` and `ImageOrientationPatient`; `SamplesPerPixel` must be 1, `BitsAllocated` 8 or 16.
//! * Order: by the projection of `ImagePositionPatient` on the slice normal (row cosine × column
//!   cosine) when every slice has both; else by `SliceLocation`; else by `InstanceNumber`; else by
//!   file name. Two slices at the same position (or with the same key) are an error.
//! * Spacing: x = `PixelSpacing[1]` (column spacing), y = `PixelSpacing[0]` (row spacing), 1 when
//!   absent; z = the median gap between sorted positions, else `SpacingBetweenSlices`, else
//!   `SliceThickness`, else 1. A gap more than 1.5× or less than 0.5× the median means a slice
//!   is missing (or a second stack is mixed in) and is an error.
//! * Values: stored type u8, u16 or i16 (8-bit signed is widened to i16); bits above `BitsStored`
//!   are masked (and the sign extended). `RescaleSlope` / `RescaleIntercept` are applied with
//!   [`decode::rescale`] when all slices share them, else each slice is rescaled into f32.
//! * Placement: origin = the first sorted slice's `ImagePositionPatient`, directions = row
//!   cosine, column cosine and normal (DICOM patient space, LPS).
//! * A single file with `NumberOfFrames` > 1 reads as a volume of its frames (spacing from
//!   `SpacingBetweenSlices` / `SliceThickness`); multi-frame files in a series are unsupported.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use dicom_dictionary_std::tags;
use dicom_object::file::ReadPreamble;
use dicom_object::{DefaultDicomObject, OpenFileOptions, Tag};
use dicom_pixeldata::PixelDecoder;

use super::decode::{self, Endian, read_full};
use super::paths::file_name;
use crate::{Limits, LoadError, Orientation, Problem, Progress, Volume, VoxelData, VoxelType};

/// Two slice positions closer than this (in mm along the normal) are the same position.
const SAME_POSITION_MM: f64 = 1e-3;

/// Tolerance on direction cosines shared by the slices.
const COSINE_TOLERANCE: f64 = 1e-3;

/// Relative tolerance on `PixelSpacing` shared by the slices.
const SPACING_TOLERANCE: f64 = 1e-4;

/// Transfer syntax UIDs whose pixel data this reader takes straight from the file.
const IMPLICIT_VR_LE: &str = "1.2.840.10008.1.2";
const EXPLICIT_VR_LE: &str = "1.2.840.10008.1.2.1";
const EXPLICIT_VR_BE: &str = "1.2.840.10008.1.2.2";

/// Reads every DICOM image file directly inside `dir` as one series (see the module docs for
/// what is skipped and what is an error).
pub fn read_folder(dir: &Path, limits: &Limits, progress: &Progress) -> Result<Volume, LoadError> {
    let io = |e| LoadError::new(dir, Problem::Io(e));
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let path = entry.path();
        // Follows symbolic links: a link to a slice is a slice.
        if path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    read_files(&files, dir, true, limits, progress)
}

/// Reads `files` as one series; `label` names the series in errors that concern no single file
/// (and gives the volume its name).
pub fn read_series(
    files: &[PathBuf],
    label: &Path,
    limits: &Limits,
    progress: &Progress,
) -> Result<Volume, LoadError> {
    read_files(files, label, false, limits, progress)
}

/// Where a slice's pixels are.
#[derive(Clone, Copy, Debug)]
enum PixelSource {
    /// Uncompressed, `length` bytes (as the element header says) at `offset` in the file.
    Native {
        offset: u64,
        length: u64,
        endian: Endian,
    },
    /// Encapsulated (compressed): decode with dicom-pixeldata.
    Encapsulated,
}

/// How the samples are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct SampleFormat {
    bits_allocated: u16,
    bits_stored: u16,
    signed: bool,
}

impl SampleFormat {
    fn bytes(self) -> usize {
        usize::from(self.bits_allocated / 8)
    }

    fn storage(self) -> VoxelType {
        match (self.bits_allocated, self.signed) {
            (8, false) => VoxelType::U8,
            (16, false) => VoxelType::U16,
            _ => VoxelType::I16,
        }
    }
}

/// The attributes of one slice file that matter here.
#[derive(Debug)]
struct Slice {
    path: PathBuf,
    series: String,
    rows: u32,
    columns: u32,
    frames: u32,
    format: SampleFormat,
    pixel_spacing: Option<[f64; 2]>,
    position: Option<[f64; 3]>,
    cosines: Option<[f64; 6]>,
    instance: Option<i64>,
    location: Option<f64>,
    spacing_between: Option<f64>,
    thickness: Option<f64>,
    slope: f64,
    intercept: f64,
    source: PixelSource,
}

fn read_files(
    files: &[PathBuf],
    label: &Path,
    in_folder: bool,
    limits: &Limits,
    progress: &Progress,
) -> Result<Volume, LoadError> {
    let cancelled = |c: crate::Cancelled| LoadError::new(label, c.into());
    if files.is_empty() {
        return Err(LoadError::new(
            label,
            Problem::Series("no files given".into()),
        ));
    }
    let n_files = files.len() as u64;
    progress.set_total(2 * n_files);

    // Pass 1: attributes.
    let mut slices = Vec::new();
    for path in files {
        progress.check().map_err(cancelled)?;
        match read_slice_header(path)? {
            Parsed::Image(slice) => slices.push(*slice),
            Parsed::NotDicom | Parsed::NotImage if in_folder => {}
            Parsed::NotDicom => {
                return Err(LoadError::header(
                    path,
                    "not a DICOM file (no \"DICM\" marker at byte 128 or 0)",
                ));
            }
            Parsed::NotImage => {
                return Err(LoadError::header(path, "a DICOM file without pixel data"));
            }
        }
        progress.advance(1);
    }
    if slices.is_empty() {
        return Err(LoadError::new(
            label,
            Problem::Series(format!(
                "none of the {} files is a DICOM image",
                files.len()
            )),
        ));
    }
    check_one_series(label, &slices)?;
    let n_slices = slices.len() as u64;
    progress.set_total(n_files + n_slices);
    progress.advance(n_files);

    // Order, geometry and the shared layout.
    slices.sort_by(|a, b| a.path.cmp(&b.path));
    check_consistent(&slices)?;
    let geometry = arrange(label, &mut slices)?;
    let first = &slices[0];
    if slices.len() > 1
        && let Some(multi) = slices.iter().find(|s| s.frames > 1)
    {
        return Err(LoadError::new(
            &multi.path,
            Problem::Unsupported(format!(
                "a multi-frame file ({} frames) inside a series of {} files",
                multi.frames,
                slices.len()
            )),
        ));
    }
    let depth = u64::from(first.frames) * n_slices;
    let dims = [u64::from(first.columns), u64::from(first.rows), depth];
    let count = limits
        .check_dims(&dims)
        .map_err(|p| LoadError::new(label, p))?;
    let format = first.format;
    let bytes = count.saturating_mul(format.storage().size_bytes() as u64);
    crate::memory::check(bytes, crate::memory::reserve(bytes))
        .map_err(|p| LoadError::new(label, p))?;
    let count = usize::try_from(count)
        .map_err(|_| LoadError::header(label, "too many voxels for this machine"))?;
    let per_slice = count / slices.len();

    // Pass 2: pixels.
    let mut data = VoxelData::zeroed(format.storage(), count);
    let mut raw = Vec::new();
    for (i, slice) in slices.iter().enumerate() {
        progress.check().map_err(cancelled)?;
        read_pixels(slice, per_slice, &mut raw)?;
        store(
            &mut data,
            i * per_slice,
            per_slice,
            &raw,
            format,
            slice_endian(slice),
        );
        progress.advance(1);
    }

    let data = rescale_slices(data, &slices, per_slice);
    let name = file_name(label);
    let spacing = [
        geometry.spacing[0],
        geometry.spacing[1],
        geometry.spacing[2],
    ];
    let volume = Volume::new(
        name,
        [first.columns as usize, first.rows as usize, depth as usize],
        spacing,
        data,
    )
    .map_err(|e| LoadError::new(label, Problem::Series(e.to_string())))?;
    Ok(match geometry.orientation {
        Some(o) => volume.with_orientation(o),
        None => volume,
    })
}

fn slice_endian(slice: &Slice) -> Endian {
    match slice.source {
        PixelSource::Native { endian, .. } => endian,
        // dicom-pixeldata decodes into little-endian samples.
        PixelSource::Encapsulated => Endian::Little,
    }
}

/// What a file turned out to be.
enum Parsed {
    Image(Box<Slice>),
    NotDicom,
    NotImage,
}

/// Hands out one byte per call and counts them, so that the parser's buffered reader never
/// reads past what the parser consumed: the count is then the exact offset where it stopped.
struct ByteCounter<R> {
    inner: R,
    count: u64,
}

impl<R: Read> Read for ByteCounter<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let Some(first) = buf.first_mut() else {
            return Ok(0);
        };
        let n = self.inner.read(std::slice::from_mut(first))?;
        self.count += n as u64;
        Ok(n)
    }
}

/// Parses a file's attributes up to its Pixel Data and locates the pixels.
fn read_slice_header(path: &Path) -> Result<Parsed, LoadError> {
    let io = |e| LoadError::new(path, Problem::Io(e));
    let mut file = File::open(path).map_err(io)?;
    let mut head = [0u8; 132];
    let got = read_full(&mut file, &mut head).map_err(io)?;
    let start: u64 = if got == 132 && &head[128..132] == b"DICM" {
        128
    } else if got >= 4 && &head[..4] == b"DICM" {
        0
    } else {
        return Ok(Parsed::NotDicom);
    };
    file.seek(SeekFrom::Start(start)).map_err(io)?;
    let file_len = file.metadata().map_err(io)?.len();
    let mut reader = BufReader::new(file);
    // No declared length may exceed the file before dicom-object allocates it.
    super::dicom_scan::check_declared_lengths(path, &mut reader, file_len)?;
    reader.seek(SeekFrom::Start(start)).map_err(io)?;
    let mut counter = ByteCounter {
        inner: reader,
        count: 0,
    };
    let obj = OpenFileOptions::new()
        .read_until(tags::PIXEL_DATA)
        .read_preamble(ReadPreamble::Never)
        .from_reader(&mut counter)
        .map_err(|e| LoadError::header(path, format!("cannot parse the DICOM attributes: {e}")))?;
    let stop = start + counter.count;
    let mut file = counter.inner.into_inner();

    let ts = obj
        .meta()
        .transfer_syntax()
        .trim_end_matches(['\0', ' '])
        .to_owned();
    let native_endian = match ts.as_str() {
        IMPLICIT_VR_LE | EXPLICIT_VR_LE => Some(Endian::Little),
        EXPLICIT_VR_BE => Some(Endian::Big),
        _ => None,
    };

    // Did the parser stop at a Pixel Data element header? Read back the bytes before `stop`.
    let header_len: u64 = if ts == IMPLICIT_VR_LE { 8 } else { 12 };
    let pixel_length = if stop >= start + header_len && native_endian.is_some() {
        let mut h = [0u8; 12];
        let h = &mut h[..header_len as usize];
        file.seek(SeekFrom::Start(stop - header_len)).map_err(io)?;
        file.read_exact(h).map_err(io)?;
        pixel_element_length(h, ts.as_str())
    } else {
        None
    };
    let source = match (native_endian, pixel_length) {
        (Some(endian), Some(length)) if length != u32::MAX => PixelSource::Native {
            offset: stop,
            length: u64::from(length),
            endian,
        },
        (Some(_), Some(_)) => {
            return Err(LoadError::new(
                path,
                Problem::Unsupported(
                    "encapsulated pixel data under an uncompressed transfer syntax".into(),
                ),
            ));
        }
        (Some(_), None) => return Ok(Parsed::NotImage),
        // Compressed or deflated: the position says nothing; the decoder decides later.
        (None, _) => PixelSource::Encapsulated,
    };
    if obj.get(tags::ROWS).is_none() && obj.get(tags::COLUMNS).is_none() {
        return Ok(Parsed::NotImage);
    }
    slice_from_attributes(path, &obj, source).map(|s| Parsed::Image(Box::new(s)))
}

/// The value length of a Pixel Data element header, if `h` is one.
fn pixel_element_length(h: &[u8], ts: &str) -> Option<u32> {
    let le = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    match ts {
        IMPLICIT_VR_LE => (h[..4] == [0xE0, 0x7F, 0x10, 0x00]).then(|| le(&h[4..8])),
        EXPLICIT_VR_LE => (h[..4] == [0xE0, 0x7F, 0x10, 0x00]
            && matches!(&h[4..6], b"OW" | b"OB")
            && h[6..8] == [0, 0])
        .then(|| le(&h[8..12])),
        EXPLICIT_VR_BE => (h[..4] == [0x7F, 0xE0, 0x00, 0x10]
            && matches!(&h[4..6], b"OW" | b"OB")
            && h[6..8] == [0, 0])
        .then(|| u32::from_be_bytes([h[8], h[9], h[10], h[11]])),
        _ => None,
    }
}

fn get_str(obj: &DefaultDicomObject, tag: Tag) -> Option<String> {
    let s = obj.get(tag)?.to_str().ok()?;
    let s = s.trim_matches(|c: char| c == '\0' || c.is_whitespace());
    (!s.is_empty()).then(|| s.to_owned())
}

fn get_f64(obj: &DefaultDicomObject, tag: Tag) -> Option<f64> {
    obj.get(tag)?.to_float64().ok().filter(|v| v.is_finite())
}

/// An optional decimal attribute: `None` when absent or empty, an error naming it when present
/// but not a finite number (a broken RescaleSlope must not silently become 1).
fn optional_f64(obj: &DefaultDicomObject, tag: Tag, name: &str) -> Result<Option<f64>, String> {
    let Some(element) = obj.get(tag) else {
        return Ok(None);
    };
    let text = element.to_str().map_err(|e| format!("{name}: {e}"))?;
    if text.trim().is_empty() {
        return Ok(None);
    }
    match element.to_float64() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        _ => Err(format!("{name} {:?} is not a finite number", text.trim())),
    }
}

fn get_floats<const N: usize>(obj: &DefaultDicomObject, tag: Tag) -> Option<[f64; N]> {
    let v = obj.get(tag)?.to_multi_float64().ok()?;
    let a: [f64; N] = v.get(..N)?.try_into().ok()?;
    a.iter().all(|x| x.is_finite()).then_some(a)
}

fn get_uint(obj: &DefaultDicomObject, tag: Tag) -> Option<u32> {
    obj.get(tag)?.to_int::<u32>().ok()
}

fn slice_from_attributes(
    path: &Path,
    obj: &DefaultDicomObject,
    source: PixelSource,
) -> Result<Slice, LoadError> {
    let bad = |what: String| LoadError::header(path, what);
    let need = |tag: Tag, name: &str| {
        get_uint(obj, tag).ok_or_else(|| bad(format!("{name} is missing or not a number")))
    };
    let rows = need(tags::ROWS, "Rows")?;
    let columns = need(tags::COLUMNS, "Columns")?;
    if rows == 0 || columns == 0 {
        return Err(LoadError::new(
            path,
            Problem::Dimensions {
                dims: vec![u64::from(columns), u64::from(rows)],
                reason: "Rows or Columns is zero".into(),
            },
        ));
    }
    let samples = get_uint(obj, tags::SAMPLES_PER_PIXEL).unwrap_or(1);
    if samples != 1 {
        return Err(LoadError::new(
            path,
            Problem::Unsupported(format!(
                "SamplesPerPixel {samples} (only single-channel images are read)"
            )),
        ));
    }
    if let Some(photometric) = get_str(obj, tags::PHOTOMETRIC_INTERPRETATION)
        && !photometric.starts_with("MONOCHROME")
    {
        return Err(LoadError::new(
            path,
            Problem::Unsupported(format!(
                "PhotometricInterpretation {photometric} (only MONOCHROME1/2 are read)"
            )),
        ));
    }
    let bits_allocated = need(tags::BITS_ALLOCATED, "BitsAllocated")?;
    if bits_allocated != 8 && bits_allocated != 16 {
        return Err(LoadError::new(
            path,
            Problem::Unsupported(format!(
                "BitsAllocated {bits_allocated} (only 8 or 16 are read)"
            )),
        ));
    }
    let bits_stored = get_uint(obj, tags::BITS_STORED).unwrap_or(bits_allocated);
    if bits_stored == 0 || bits_stored > bits_allocated {
        return Err(bad(format!(
            "BitsStored {bits_stored} does not fit BitsAllocated {bits_allocated}"
        )));
    }
    let signed = match get_uint(obj, tags::PIXEL_REPRESENTATION).unwrap_or(0) {
        0 => false,
        1 => true,
        other => return Err(bad(format!("PixelRepresentation {other} (must be 0 or 1)"))),
    };
    let frames = match get_str(obj, tags::NUMBER_OF_FRAMES) {
        None => 1,
        Some(s) => match s.parse::<u32>() {
            Ok(n) if n >= 1 => n,
            _ => {
                return Err(bad(format!(
                    "NumberOfFrames {s:?} is not a positive number"
                )));
            }
        },
    };
    let pixel_spacing = get_floats::<2>(obj, tags::PIXEL_SPACING)
        .or_else(|| get_floats::<2>(obj, tags::IMAGER_PIXEL_SPACING));
    if let Some(ps) = pixel_spacing
        && !ps.iter().all(|&v| v > 0.0)
    {
        return Err(bad(format!("PixelSpacing {ps:?} must be positive")));
    }
    let slope = optional_f64(obj, tags::RESCALE_SLOPE, "RescaleSlope")
        .map_err(&bad)?
        .unwrap_or(1.0);
    let intercept = optional_f64(obj, tags::RESCALE_INTERCEPT, "RescaleIntercept")
        .map_err(&bad)?
        .unwrap_or(0.0);
    let positive = |v: Option<f64>| v.filter(|&x| x > 0.0);
    Ok(Slice {
        path: path.to_path_buf(),
        series: get_str(obj, tags::SERIES_INSTANCE_UID).unwrap_or_default(),
        rows,
        columns,
        frames,
        format: SampleFormat {
            bits_allocated: bits_allocated as u16,
            bits_stored: bits_stored as u16,
            signed,
        },
        pixel_spacing,
        position: get_floats::<3>(obj, tags::IMAGE_POSITION_PATIENT),
        cosines: get_floats::<6>(obj, tags::IMAGE_ORIENTATION_PATIENT),
        instance: get_str(obj, tags::INSTANCE_NUMBER).and_then(|s| s.parse().ok()),
        location: get_f64(obj, tags::SLICE_LOCATION),
        spacing_between: positive(get_f64(obj, tags::SPACING_BETWEEN_SLICES)),
        thickness: positive(get_f64(obj, tags::SLICE_THICKNESS)),
        slope: if slope == 0.0 { 1.0 } else { slope },
        intercept,
        source,
    })
}

/// Refuses a mix of series, listing each with its slice count.
fn check_one_series(label: &Path, slices: &[Slice]) -> Result<(), LoadError> {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for s in slices {
        *counts.entry(s.series.as_str()).or_default() += 1;
    }
    if counts.len() <= 1 {
        return Ok(());
    }
    let mut list: Vec<(&str, usize)> = counts.into_iter().collect();
    list.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    let shown: Vec<String> = list
        .iter()
        .take(10)
        .map(|(uid, n)| {
            let uid = if uid.is_empty() {
                "(no SeriesInstanceUID)"
            } else {
                uid
            };
            format!("{uid} ({n} slices)")
        })
        .collect();
    let more = if list.len() > 10 {
        format!(" and {} more", list.len() - 10)
    } else {
        String::new()
    };
    Err(LoadError::new(
        label,
        Problem::Series(format!(
            "the files belong to {} series: {}{more}; load the files of one series",
            list.len(),
            shown.join(", ")
        )),
    ))
}

/// Checks that every slice has the first one's layout.
fn check_consistent(slices: &[Slice]) -> Result<(), LoadError> {
    let first = &slices[0];
    for s in &slices[1..] {
        let differ = |what: &str, a: String, b: String| {
            Err(LoadError::new(
                &s.path,
                Problem::Series(format!(
                    "{what} is {b} here but {a} in {}",
                    first.path.display()
                )),
            ))
        };
        if (s.rows, s.columns) != (first.rows, first.columns) {
            return differ(
                "Rows×Columns",
                format!("{}×{}", first.rows, first.columns),
                format!("{}×{}", s.rows, s.columns),
            );
        }
        if s.format != first.format {
            let show = |f: SampleFormat| {
                format!(
                    "{} bits ({} stored, {})",
                    f.bits_allocated,
                    f.bits_stored,
                    if f.signed { "signed" } else { "unsigned" }
                )
            };
            return differ("the sample format", show(first.format), show(s.format));
        }
        let same_spacing = match (first.pixel_spacing, s.pixel_spacing) {
            (None, None) => true,
            (Some(a), Some(b)) => a
                .iter()
                .zip(&b)
                .all(|(x, y)| (x - y).abs() <= SPACING_TOLERANCE * x.abs().max(y.abs())),
            _ => false,
        };
        if !same_spacing {
            return differ(
                "PixelSpacing",
                format!("{:?}", first.pixel_spacing),
                format!("{:?}", s.pixel_spacing),
            );
        }
    }
    Ok(())
}

/// Spacing and placement of the sorted stack.
struct Geometry {
    spacing: [f64; 3],
    orientation: Option<Orientation>,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalized(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(v, v).sqrt();
    (n.is_finite() && n > 1e-6).then(|| v.map(|x| x / n))
}

/// Sorts `slices` in place (they arrive in file-name order) and derives the spacing and the
/// placement.
fn arrange(label: &Path, slices: &mut Vec<Slice>) -> Result<Geometry, LoadError> {
    let first = &slices[0];
    let in_plane = first.pixel_spacing.map_or([1.0, 1.0], |ps| [ps[1], ps[0]]);
    let fallback_z = first.spacing_between.or(first.thickness).unwrap_or(1.0);

    // Direction cosines shared by all slices, when every slice has them.
    let axes = match slices.iter().map(|s| s.cosines).collect::<Option<Vec<_>>>() {
        Some(all) => {
            let c = all[0];
            for (s, other) in slices.iter().zip(&all).skip(1) {
                if c.iter()
                    .zip(other)
                    .any(|(a, b)| (a - b).abs() > COSINE_TOLERANCE)
                {
                    return Err(LoadError::new(
                        &s.path,
                        Problem::Series(format!(
                            "ImageOrientationPatient {other:?} differs from {c:?} in {}",
                            slices[0].path.display()
                        )),
                    ));
                }
            }
            let row = normalized([c[0], c[1], c[2]]);
            let col = normalized([c[3], c[4], c[5]]);
            match (row, col) {
                (Some(row), Some(col)) => normalized(cross(row, col)).map(|n| [row, col, n]),
                _ => None,
            }
        }
        None => None,
    };
    let positions: Option<Vec<[f64; 3]>> = slices.iter().map(|s| s.position).collect();

    // The sort key and whether its differences are distances.
    let (keys, what, spatial): (Option<Vec<f64>>, &str, bool) = match (axes, &positions) {
        (Some(axes), Some(p)) => (
            Some(p.iter().map(|&x| dot(x, axes[2])).collect()),
            "ImagePositionPatient",
            true,
        ),
        _ => match slices
            .iter()
            .map(|s| s.location)
            .collect::<Option<Vec<_>>>()
        {
            Some(l) => (Some(l), "SliceLocation", true),
            None => (
                slices
                    .iter()
                    .map(|s| s.instance.map(|i| i as f64))
                    .collect(),
                "InstanceNumber",
                false,
            ),
        },
    };

    let mut z = fallback_z;
    if let Some(keys) = keys
        && slices.len() > 1
    {
        // A stable sort: equal keys keep file-name order (and are refused below).
        let mut keyed: Vec<(f64, Slice)> = keys.into_iter().zip(slices.drain(..)).collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        let tolerance = if spatial { SAME_POSITION_MM } else { 0.5 };
        for w in keyed.windows(2) {
            if w[1].0 - w[0].0 < tolerance {
                return Err(LoadError::new(
                    label,
                    Problem::Series(format!(
                        "{} and {} have the same {what} ({})",
                        w[0].1.path.display(),
                        w[1].1.path.display(),
                        w[0].0
                    )),
                ));
            }
        }
        if spatial {
            let mut gaps: Vec<f64> = keyed.windows(2).map(|w| w[1].0 - w[0].0).collect();
            gaps.sort_by(f64::total_cmp);
            let median = gaps[gaps.len() / 2];
            for w in keyed.windows(2) {
                let gap = w[1].0 - w[0].0;
                if gap > 1.5 * median || gap < 0.5 * median {
                    return Err(LoadError::new(
                        label,
                        Problem::Series(format!(
                            "uneven slice spacing: {} and {} are {gap} apart along the slice normal \
                             but the usual gap is {median} (a missing slice, or two stacks mixed)",
                            w[0].1.path.display(),
                            w[1].1.path.display(),
                        )),
                    ));
                }
            }
            z = median;
        }
        slices.extend(keyed.into_iter().map(|(_, s)| s));
    }

    let orientation = match (axes, slices[0].position) {
        (Some(directions), Some(origin)) if positions.is_some() => Some(Orientation {
            origin,
            directions,
            frame: Some(crate::PatientFrame::Lps),
        }),
        _ => None,
    };
    if !(z.is_finite() && z > 0.0) {
        z = 1.0;
    }
    Ok(Geometry {
        spacing: [in_plane[0], in_plane[1], z],
        orientation,
    })
}

/// Reads one slice's raw samples (all its frames) into `raw`.
fn read_pixels(slice: &Slice, voxels: usize, raw: &mut Vec<u8>) -> Result<(), LoadError> {
    let path = slice.path.as_path();
    let io = |e| LoadError::new(path, Problem::Io(e));
    let Some(expected) = voxels.checked_mul(slice.format.bytes()) else {
        return Err(LoadError::header(path, "pixel data size overflows"));
    };
    match slice.source {
        PixelSource::Native { offset, length, .. } => {
            let mut file = File::open(path).map_err(io)?;
            let file_len = file.metadata().map_err(io)?.len();
            let available = file_len.saturating_sub(offset).min(length);
            if length < expected as u64 || available < expected as u64 {
                return Err(LoadError::new(
                    path,
                    Problem::Truncated {
                        expected: expected as u64,
                        found: available,
                    },
                ));
            }
            raw.clear();
            raw.resize(expected, 0);
            file.seek(SeekFrom::Start(offset)).map_err(io)?;
            file.read_exact(raw).map_err(io)?;
        }
        PixelSource::Encapsulated => {
            let obj = OpenFileOptions::new().open_file(path).map_err(|e| {
                LoadError::header(path, format!("cannot parse the DICOM file: {e}"))
            })?;
            let decoded = obj
                .decode_pixel_data()
                .map_err(|e| LoadError::new(path, Problem::Decompress(e.to_string())))?;
            let bytes = decoded.data();
            if bytes.len() < expected {
                return Err(LoadError::new(
                    path,
                    Problem::Truncated {
                        expected: expected as u64,
                        found: bytes.len() as u64,
                    },
                ));
            }
            raw.clear();
            raw.extend_from_slice(&bytes[..expected]);
        }
    }
    Ok(())
}

/// Writes one slice's samples into `data[start..start + len]`, masking the bits above
/// `BitsStored` and extending the sign of signed samples.
fn store(
    data: &mut VoxelData,
    start: usize,
    len: usize,
    raw: &[u8],
    format: SampleFormat,
    endian: Endian,
) {
    let unused = format.bits_allocated - format.bits_stored;
    let word = |c: &[u8]| match endian {
        Endian::Little => u16::from_le_bytes([c[0], c[1]]),
        Endian::Big => u16::from_be_bytes([c[0], c[1]]),
    };
    match data {
        VoxelData::U8(v) => {
            let mask = 0xFFu8 >> unused;
            for (out, &b) in v[start..start + len].iter_mut().zip(raw) {
                *out = b & mask;
            }
        }
        VoxelData::U16(v) => {
            let mask = 0xFFFFu16 >> unused;
            for (out, c) in v[start..start + len].iter_mut().zip(raw.chunks_exact(2)) {
                *out = word(c) & mask;
            }
        }
        VoxelData::I16(v) if format.bits_allocated == 8 => {
            for (out, &b) in v[start..start + len].iter_mut().zip(raw) {
                *out = i16::from(((b << unused) as i8) >> unused);
            }
        }
        VoxelData::I16(v) => {
            for (out, c) in v[start..start + len].iter_mut().zip(raw.chunks_exact(2)) {
                *out = ((word(c) << unused) as i16) >> unused;
            }
        }
        VoxelData::F32(_) => {}
    }
}

/// Applies the slices' rescale: one [`decode::rescale`] when they share it, else each slice
/// into f32 with its own.
fn rescale_slices(data: VoxelData, slices: &[Slice], per_slice: usize) -> VoxelData {
    let (slope, intercept) = (slices[0].slope, slices[0].intercept);
    if slices.iter().all(|s| {
        s.slope.to_bits() == slope.to_bits() && s.intercept.to_bits() == intercept.to_bits()
    }) {
        return decode::rescale(data, slope, intercept);
    }
    let mut out = Vec::with_capacity(data.len());
    for (i, s) in slices.iter().enumerate() {
        let range = i * per_slice..(i + 1) * per_slice;
        let map = |v: f64| (v * s.slope + s.intercept) as f32;
        match &data {
            VoxelData::U8(v) => out.extend(v[range].iter().map(|&x| map(f64::from(x)))),
            VoxelData::U16(v) => out.extend(v[range].iter().map(|&x| map(f64::from(x)))),
            VoxelData::I16(v) => out.extend(v[range].iter().map(|&x| map(f64::from(x)))),
            VoxelData::F32(v) => out.extend(v[range].iter().map(|&x| map(f64::from(x)))),
        }
    }
    VoxelData::F32(out)
}
