//! A seeded mutation harness over every reader (NRRD, MetaImage, NIfTI, DICOM, TIFF, VTK,
//! OME-Zarr on Zarr v2 and v3 with each codec and a sharded array, raw and its sidecar, and each
//! preset format): small valid seed files (hand-written to each format's specification, or the
//! real files in `tests/data/`) mutated thousands of times
//! (truncations, byte flips, splices, duplicated spans, numbers replaced with extremes), each
//! checked against the input contract: no panic, an error or a sane volume/preset, and bounded
//! memory — the peak allocation while reading stays under 512 MiB + 16 × the input's size,
//! measured with a counting global allocator.
//!
//! `VOLTF_MUTATIONS=N` sets the mutations per seed (default 1000, about 20 s in CI); the
//! seed of the generator is fixed, so a failure names a case that reruns. A process abort (an
//! allocation that fails) names nothing: `VOLTF_MUTATION_TRACE=1` prints each case before it
//! is read and keeps its input at `$TMPDIR/voltf-trace-input`.

#![allow(
    unsafe_code,
    reason = "the counting allocator forwards to the system allocator"
)]
#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the case counts are printed"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::copy_folder;
use voltf_core::io::LoadOptions;
use voltf_core::preset::{PresetFormat, files};
use voltf_core::{Progress, Volume};

// The OME-Zarr helpers of the `all` binary (this one uses its folder copy).
#[path = "all/common.rs"]
#[expect(dead_code, reason = "the mutation harness uses only the folder copy")]
mod common;

/// The system allocator, counting the bytes live and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// Counts `bytes` more as live, raising the peak.
fn grew(bytes: usize) {
    let live = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

// SAFETY: every call forwards to `System` with the caller's arguments; the counters only
// observe sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                grew(new_size - layout.size());
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The counters are process-wide, so the tests that read them take turns: one test's
/// allocations must not count as another's.
static MEASURING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Waits for this test's turn to measure; the turn lasts as long as the guard.
fn measuring() -> std::sync::MutexGuard<'static, ()> {
    MEASURING
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// xorshift64*: a fixed, dependency-free generator so every case reruns.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const EXTREMES: [&str; 10] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "4294967296",
    "18446744073709551617",
    "nan",
    "1e-39",
    "65537",
    "999999999",
];

/// One mutation of `seed`.
fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = seed.to_vec();
    let rounds = 1 + rng.below(3);
    for _ in 0..rounds {
        match rng.below(5) {
            0 => {
                let at = rng.below(b.len() + 1);
                b.truncate(at);
            }
            1 => {
                for _ in 0..=rng.below(8) {
                    if !b.is_empty() {
                        let at = rng.below(b.len());
                        b[at] ^= 1 << rng.below(8);
                    }
                }
            }
            2 if !b.is_empty() => {
                // Splice a span of the seed somewhere else.
                let from = rng.below(seed.len());
                let len = rng.below(64.min(seed.len() - from) + 1);
                let at = rng.below(b.len() + 1);
                let span = seed[from..from + len].to_vec();
                b.splice(at..at, span);
            }
            3 if !b.is_empty() => {
                // Duplicate a span (a repeated field or line).
                let from = rng.below(b.len());
                let len = rng.below(80.min(b.len() - from) + 1);
                let span = b[from..from + len].to_vec();
                b.splice(from..from, span);
            }
            _ => {
                // Replace a run of ASCII digits with an extreme.
                let digits: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii_digit()).collect();
                if digits.is_empty() {
                    continue;
                }
                let start = digits[rng.below(digits.len())];
                let mut end = start;
                while end < b.len() && (b[end].is_ascii_digit() || b[end] == b'.') {
                    end += 1;
                }
                let with = EXTREMES[rng.below(EXTREMES.len())].as_bytes().to_vec();
                b.splice(start..end, with);
            }
        }
    }
    b
}

/// Asserts the contract on a loaded volume: its numbers agree with each other.
fn check_volume(volume: &Volume, case: &str) {
    let [x, y, z] = volume.dims();
    assert_eq!(volume.data().len(), x * y * z, "{case}: voxel count");
    assert!(
        volume.spacing().iter().all(|s| s.is_finite() && *s > 0.0),
        "{case}: spacing {:?}",
        volume.spacing()
    );
    let [lo, hi] = volume.range();
    assert!(lo <= hi || volume.nonfinite() > 0, "{case}: range");
}

/// A reader under test: how it reads a file.
#[derive(Clone, Copy)]
enum Reader {
    Volume,
    Preset(Option<PresetFormat>),
}

struct Seed {
    name: &'static str,
    /// The file the mutations are written to.
    file: &'static str,
    bytes: Vec<u8>,
    reader: Reader,
    /// A file written beside it unchanged (a raw file's sidecar, or the data a sidecar
    /// describes).
    companion: Option<(&'static str, Vec<u8>)>,
    /// The file to read, when it is the companion.
    load: Option<&'static str>,
    /// A folder of `tests/data` copied into the case's folder (an OME-Zarr image); `file` is
    /// then a path inside it, and the folder is what is read.
    folder: Option<&'static str>,
}

fn volume_seed(name: &'static str, file: &'static str, bytes: Vec<u8>) -> Seed {
    Seed {
        name,
        file,
        bytes,
        reader: Reader::Volume,
        companion: None,
        load: None,
        folder: None,
    }
}

/// A seed mutating `file` inside a copy of the `tests/data` folder `folder`.
fn folder_seed(name: &'static str, folder: &'static str, file: &'static str) -> Seed {
    let path = format!(
        "{}/../tests/data/{folder}/{file}",
        env!("CARGO_MANIFEST_DIR")
    );
    Seed {
        folder: Some(folder),
        bytes: std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}")),
        ..volume_seed(name, file, Vec::new())
    }
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(data).unwrap();
    enc.finish().unwrap()
}

fn with_data(header: &str, data: &[u8]) -> Vec<u8> {
    let mut b = header.as_bytes().to_vec();
    b.extend_from_slice(data);
    b
}

/// The NIfTI-1 header of a 4 × 3 × 2 int16 volume, by the specification's byte offsets.
fn nifti_seed() -> Vec<u8> {
    let mut b = vec![0u8; 352];
    let put = |b: &mut Vec<u8>, at: usize, v: &[u8]| b[at..at + v.len()].copy_from_slice(v);
    put(&mut b, 0, &348i32.to_le_bytes());
    for (k, d) in [3i16, 4, 3, 2, 1, 1, 1, 1].iter().enumerate() {
        put(&mut b, 40 + 2 * k, &d.to_le_bytes());
    }
    put(&mut b, 70, &4i16.to_le_bytes()); // datatype: int16
    put(&mut b, 72, &16i16.to_le_bytes()); // bitpix
    for (k, p) in [1.0f32, 0.5, 0.5, 2.0].iter().enumerate() {
        put(&mut b, 76 + 4 * k, &p.to_le_bytes());
    }
    put(&mut b, 108, &352.0f32.to_le_bytes()); // vox_offset
    put(&mut b, 112, &1.0f32.to_le_bytes()); // scl_slope
    put(&mut b, 344, b"n+1\0");
    for v in 0..24i16 {
        b.extend_from_slice(&(v * 100 - 50).to_le_bytes());
    }
    b
}

/// A one-slice DICOM file written by dicom-object.
fn dicom_seed() -> Vec<u8> {
    use dicom_core::{DataElement, PrimitiveValue, VR};
    use dicom_dictionary_std::{tags, uids};
    use dicom_object::{FileMetaTableBuilder, InMemDicomObject};
    let obj = InMemDicomObject::from_element_iter([
        DataElement::new(tags::SOP_CLASS_UID, VR::UI, uids::MR_IMAGE_STORAGE),
        DataElement::new(tags::SOP_INSTANCE_UID, VR::UI, "1.2.3.4.1"),
        DataElement::new(tags::SERIES_INSTANCE_UID, VR::UI, "1.2.3.4"),
        DataElement::new(tags::PATIENT_NAME, VR::PN, "Doe^Jane"),
        DataElement::new(tags::INSTANCE_NUMBER, VR::IS, "1"),
        DataElement::new(tags::SAMPLES_PER_PIXEL, VR::US, PrimitiveValue::from(1u16)),
        DataElement::new(tags::PHOTOMETRIC_INTERPRETATION, VR::CS, "MONOCHROME2"),
        DataElement::new(tags::ROWS, VR::US, PrimitiveValue::from(3u16)),
        DataElement::new(tags::COLUMNS, VR::US, PrimitiveValue::from(4u16)),
        DataElement::new(tags::PIXEL_SPACING, VR::DS, "0.5\\0.25"),
        DataElement::new(tags::IMAGE_POSITION_PATIENT, VR::DS, "0\\0\\7"),
        DataElement::new(tags::IMAGE_ORIENTATION_PATIENT, VR::DS, "1\\0\\0\\0\\1\\0"),
        DataElement::new(tags::RESCALE_SLOPE, VR::DS, "1"),
        DataElement::new(tags::RESCALE_INTERCEPT, VR::DS, "-1024"),
        DataElement::new(tags::BITS_ALLOCATED, VR::US, PrimitiveValue::from(16u16)),
        DataElement::new(tags::BITS_STORED, VR::US, PrimitiveValue::from(16u16)),
        DataElement::new(tags::HIGH_BIT, VR::US, PrimitiveValue::from(15u16)),
        DataElement::new(
            tags::PIXEL_REPRESENTATION,
            VR::US,
            PrimitiveValue::from(1u16),
        ),
        DataElement::new(
            tags::PIXEL_DATA,
            VR::OW,
            PrimitiveValue::U16((0..12u16).map(|v| v * 300).collect()),
        ),
    ]);
    let file = obj
        .with_meta(FileMetaTableBuilder::new().transfer_syntax(uids::EXPLICIT_VR_LITTLE_ENDIAN))
        .unwrap();
    let mut bytes = Vec::new();
    file.write_all(&mut bytes).unwrap();
    bytes
}

fn real(name: &str) -> Vec<u8> {
    let path = format!("{}/../tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn seeds() -> Vec<Seed> {
    let ramp: Vec<u8> = (0..24u16).flat_map(|v| (v * 1000).to_le_bytes()).collect();
    let nrrd_header = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 3 2\nspacings: 1 0.5 2\n\
                       endian: little\n";
    let mha_header = "ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementSpacing = 1 0.5 2\n\
                      ElementType = MET_USHORT\nBinaryDataByteOrderMSB = False\n";
    let mut seeds = vec![
        volume_seed(
            "nrrd raw",
            "seed.nrrd",
            with_data(&format!("{nrrd_header}encoding: raw\n\n"), &ramp),
        ),
        volume_seed(
            "nrrd gzip",
            "seed.nrrd",
            with_data(&format!("{nrrd_header}encoding: gzip\n\n"), &gzip(&ramp)),
        ),
        volume_seed(
            "nrrd ascii",
            "seed.nrrd",
            format!("{nrrd_header}encoding: ascii\n\n{}\n", {
                let v: Vec<String> = (0..24).map(|v| (v * 7).to_string()).collect();
                v.join(" ")
            })
            .into_bytes(),
        ),
        volume_seed(
            "metaimage",
            "seed.mha",
            with_data(&format!("{mha_header}ElementDataFile = LOCAL\n"), &ramp),
        ),
        volume_seed(
            "metaimage compressed",
            "seed.mha",
            with_data(
                &format!("{mha_header}CompressedData = True\nElementDataFile = LOCAL\n"),
                &zlib(&ramp),
            ),
        ),
        volume_seed("nifti", "seed.nii", nifti_seed()),
        volume_seed("nifti gzip", "seed.nii.gz", gzip(&nifti_seed())),
        volume_seed("dicom", "seed.dcm", dicom_seed()),
        volume_seed(
            "tiff imagej",
            "seed.tif",
            real("formats/stack-u16-imagej.tif"),
        ),
        volume_seed(
            "tiff deflate",
            "seed.tif",
            real("formats/stack-f32-deflate.tif"),
        ),
        volume_seed(
            "tiff tiled",
            "seed.tif",
            real("formats/stack-i16-tiled.tif"),
        ),
        volume_seed(
            "vti appended raw",
            "seed.vti",
            real("formats/image-u16-appended-raw.vti"),
        ),
        volume_seed(
            "vti appended zlib",
            "seed.vti",
            real("formats/image-u16-appended-zlib.vti"),
        ),
        volume_seed(
            "vti binary zlib",
            "seed.vti",
            real("formats/image-f32-binary-zlib.vti"),
        ),
        volume_seed(
            "vti appended base64 zlib",
            "seed.vti",
            real("formats/image-i16-appended-base64-zlib.vti"),
        ),
        volume_seed(
            "vtk legacy binary",
            "seed.vtk",
            real("formats/points-u16-binary.vtk"),
        ),
        volume_seed(
            "vtk legacy ascii",
            "seed.vtk",
            real("formats/points-f32-ascii.vtk"),
        ),
    ];
    for (name, file, format) in [
        (
            "paraview json",
            "paraview-colormaps-sample.json",
            Some(PresetFormat::Paraview),
        ),
        ("slicer xml", "presets/slicer-presets.xml", None),
        (
            "slicer vp.json",
            "presets/slicer-volume-property.vp.json",
            None,
        ),
        ("voreen", "presets/voreen-v5.tfi", None),
        ("voreen old", "presets/voreen-old.tfi", None),
        ("inviwo", "presets/inviwo-turbo-like.itf", None),
        ("tuvok", "presets/c60.1dt", None),
    ] {
        let file_name = Path::new(file).file_name().unwrap().to_str().unwrap();
        let leaked: &'static str = Box::leak(file_name.to_owned().into_boxed_str());
        seeds.push(Seed {
            name,
            file: leaked,
            bytes: real(file),
            reader: Reader::Preset(format),
            companion: None,
            load: None,
            folder: None,
        });
    }
    seeds.push(Seed {
        name: "native preset",
        file: "seed.json",
        bytes: br#"{"format": "voltf-preset", "version": 1, "name": "seed",
  "value_range": [0, 255],
  "tf1d": {"colors": [{"x": 0, "rgb": [1, 1, 1]}, {"x": 255, "rgb": [1, 0.5, 0]}],
           "opacity": [{"x": 0, "a": 0}, {"x": 128, "a": 0.3, "midpoint": 0.4, "sharpness": 0.2},
                       {"x": 255, "a": 0.6}]},
  "tf2d": {"widgets": [{"shape": {"kind": "triangle", "value": 120, "gradient_top": 40,
                                   "half_width": 100},
                         "color": [0.2, 1, 0.4], "opacity": 0.6, "softness": 0.25}]},
  "iso": [{"value": 60, "front": [1, 0.9, 0.8, 1], "back": [0.8, 0.2, 0.2, 1]}],
  "render": {"technique": "preintegrated", "step": 1.0, "preintegration": {"size": 128}}}"#
            .to_vec(),
        reader: Reader::Preset(Some(PresetFormat::Native)),
        companion: None,
        load: None,
        folder: None,
    });
    // A headerless raw file and its sidecar: mutate each with the other intact.
    let sidecar = br#"{"dims": [4, 3, 2], "type": "u16", "endian": "little", "spacing": [1, 0.5, 2], "header_bytes": 0}"#;
    seeds.push(Seed {
        companion: Some(("raw.raw.json", sidecar.to_vec())),
        ..volume_seed("raw data", "raw.raw", ramp.clone())
    });
    seeds.push(Seed {
        companion: Some(("side.raw", ramp)),
        load: Some("side.raw"),
        ..volume_seed("raw sidecar", "side.raw.json", sidecar.to_vec())
    });
    // OME-Zarr written by zarr-python: a Blosc chunk and the array and group metadata of NGFF
    // 0.4 on Zarr v2, a zstd chunk and the metadata of NGFF 0.5 on Zarr v3.
    for (name, folder, file) in [
        ("zarr v2 blosc chunk", "formats/ome-v04.zarr", "0/0.0.0"),
        ("zarr v2 .zarray", "formats/ome-v04.zarr", "0/.zarray"),
        ("zarr v2 .zattrs", "formats/ome-v04.zarr", ".zattrs"),
        ("zarr v3 zstd chunk", "formats/ome-v05.zarr", "0/c/0/0/0/0"),
        (
            "zarr v3 array zarr.json",
            "formats/ome-v05.zarr",
            "0/zarr.json",
        ),
        (
            "zarr v3 group zarr.json",
            "formats/ome-v05.zarr",
            "zarr.json",
        ),
        // One chunk per codec and the sharded array's shard (inner chunks and index) and
        // metadata (`make_formats.py codecs`).
        ("zarr v2 zlib chunk", "formats/zarr-v2-zlib.zarr", "0/0.0.0"),
        ("zarr v2 gzip chunk", "formats/zarr-v2-gzip.zarr", "0/1.1.1"),
        (
            "zarr v2 blosc zstd chunk",
            "formats/zarr-v2-blosc-zstd.zarr",
            "0/0.1.0",
        ),
        (
            "zarr v3 gzip chunk",
            "formats/zarr-v3-gzip.zarr",
            "0/c/0/0/1",
        ),
        (
            "zarr v3 blosc chunk",
            "formats/zarr-v3-blosc.zarr",
            "0/c/1/0/0",
        ),
        ("zarr v3 shard", "formats/zarr-v3-sharded.zarr", "0/c/0/1/1"),
        (
            "zarr v3 sharded zarr.json",
            "formats/zarr-v3-sharded.zarr",
            "0/zarr.json",
        ),
    ] {
        seeds.push(folder_seed(name, folder, file));
    }
    seeds
}

fn zlib(data: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(data).unwrap();
    enc.finish().unwrap()
}

/// Reads `path` with `reader`; `Ok(true)` when it was accepted.
fn read(path: &Path, reader: Reader, case: &str) -> bool {
    match reader {
        Reader::Volume => {
            match voltf_core::io::load(
                path.to_str().unwrap(),
                &LoadOptions::default(),
                &Progress::new(),
            ) {
                Ok(volume) => {
                    check_volume(&volume, case);
                    true
                }
                Err(e) => {
                    let text = e.to_string();
                    assert!(!text.contains('\n'), "{case}: a multi-line error: {text}");
                    false
                }
            }
        }
        Reader::Preset(format) => match files::read_file(path, format) {
            Ok(presets) => {
                for imported in presets {
                    imported
                        .preset
                        .validate()
                        .unwrap_or_else(|e| panic!("{case}: accepted an invalid preset: {e}"));
                }
                true
            }
            Err(e) => {
                let text = e.to_string();
                assert!(!text.contains('\n'), "{case}: a multi-line error: {text}");
                false
            }
        },
    }
}

#[test]
fn every_reader_keeps_the_contract_under_mutation() {
    let _turn = measuring();
    let per_seed: usize = std::env::var("VOLTF_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x05EE_D0F7_017F);
    let mut totals = Vec::new();
    for seed in seeds() {
        let mut path: PathBuf = dir.path().join(seed.file);
        if let Some((name, bytes)) = &seed.companion {
            std::fs::write(dir.path().join(name), bytes).unwrap();
        }
        let mut target = seed
            .load
            .map_or_else(|| path.clone(), |l| dir.path().join(l));
        if let Some(folder) = seed.folder {
            let root = dir.path().join(Path::new(folder).file_name().unwrap());
            let from = format!("{}/../tests/data/{folder}", env!("CARGO_MANIFEST_DIR"));
            copy_folder(Path::new(&from), &root);
            path = root.join(seed.file);
            target = root;
        }
        // The seed itself is valid.
        std::fs::write(&path, &seed.bytes).unwrap();
        assert!(
            read(&target, seed.reader, seed.name),
            "{}: the seed",
            seed.name
        );
        let mut accepted = 0;
        for k in 0..per_seed {
            let bytes = mutate(&seed.bytes, &mut rng);
            std::fs::write(&path, &bytes).unwrap();
            let case = format!("{} mutation {k} ({} bytes)", seed.name, bytes.len());
            if std::env::var_os("VOLTF_MUTATION_TRACE").is_some() {
                eprintln!("{case}");
                std::fs::write(std::env::temp_dir().join("voltf-trace-input"), &bytes).unwrap();
            }
            let before = LIVE.load(Ordering::Relaxed);
            PEAK.store(before, Ordering::Relaxed);
            let outcome = std::panic::catch_unwind(|| read(&target, seed.reader, &case));
            let used = PEAK.load(Ordering::Relaxed).saturating_sub(before);
            let budget = (512 << 20) + 16 * bytes.len();
            let keep = || {
                let flat = seed.file.replace('/', "-");
                let keep = std::env::temp_dir().join(format!("voltf-failing-{flat}"));
                std::fs::write(&keep, &bytes).unwrap();
                keep
            };
            if used > budget {
                let kept = keep();
                panic!(
                    "{case}: {used} bytes allocated (budget {budget}); input kept at {}",
                    kept.display()
                );
            }
            match outcome {
                Ok(true) => accepted += 1,
                Ok(false) => {}
                Err(payload) => {
                    // The panic message was printed by the hook; name the input too.
                    drop(payload);
                    panic!("{case}: panicked (input kept at {})", keep().display());
                }
            }
        }
        totals.push(format!(
            "{}: {per_seed} cases, {accepted} accepted",
            seed.name
        ));
    }
    eprintln!("mutation harness: {}", totals.join("; "));
}

/// An NGFF 0.4 image on Zarr v2 in `dir`: one 8³ u16 chunk (1024 bytes decoded) stored as
/// `chunk` with `compressor` (a numcodecs configuration).
fn zarr_v2(dir: &Path, compressor: &str, chunk: &[u8]) -> PathBuf {
    let root = dir.join("bomb.zarr");
    std::fs::create_dir_all(root.join("0")).unwrap();
    std::fs::write(root.join(".zgroup"), r#"{"zarr_format": 2}"#).unwrap();
    std::fs::write(
        root.join(".zattrs"),
        r#"{"multiscales": [{"version": "0.4", "axes": [{"name": "z", "type": "space"},
            {"name": "y", "type": "space"}, {"name": "x", "type": "space"}],
            "datasets": [{"path": "0", "coordinateTransformations":
            [{"type": "scale", "scale": [1, 1, 1]}]}]}]}"#,
    )
    .unwrap();
    std::fs::write(
        root.join("0/.zarray"),
        format!(
            r#"{{"zarr_format": 2, "shape": [8, 8, 8], "chunks": [8, 8, 8], "dtype": "<u2",
                "fill_value": 0, "order": "C", "filters": null, "dimension_separator": ".",
                "compressor": {compressor}}}"#
        ),
    )
    .unwrap();
    std::fs::write(root.join("0/0.0.0"), chunk).unwrap();
    root
}

/// A zstd frame stating a content size of `claimed` bytes and holding 4 raw bytes (RFC 8878:
/// magic, a descriptor with an 8-byte content size and a 1 MiB window, one last raw block).
fn zstd_claiming(claimed: u64) -> Vec<u8> {
    let mut frame = vec![0x28, 0xB5, 0x2F, 0xFD, 0xC0, 10 << 3];
    frame.extend(claimed.to_le_bytes());
    frame.extend([(4 << 3) | 1, 0, 0, 1, 2, 3, 4]);
    frame
}

/// Loads `root` with the allocator's peak measured from here: the result and the peak, bytes.
fn load_measured(root: &Path) -> (Result<Volume, String>, usize) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let loaded = voltf_core::io::load(
        root.to_str().unwrap(),
        &LoadOptions::default(),
        &Progress::new(),
    )
    .map_err(|e| e.to_string());
    (loaded, PEAK.load(Ordering::Relaxed).saturating_sub(before))
}

/// A compressor of a test chunk.
type Compress<'a> = &'a dyn Fn(&[u8]) -> Vec<u8>;

/// A Zarr chunk never decodes past the 1024 bytes its metadata give it: bombs of each codec
/// (64 MiB of zeros behind gzip, zlib and a zstd frame without a stated size; a zstd header
/// claiming 2⁴⁰ bytes; a Blosc header claiming 2³¹ − 1) are refused in one line naming the
/// image, with a peak allocation of a few MiB — not the 64 MiB inflated, nor the claim — while
/// the same codecs' honest chunks read back the voxels.
#[test]
fn zarr_chunks_never_decode_past_their_size() {
    let _turn = measuring();
    let dir = tempfile::tempdir().unwrap();
    let voxels: Vec<u16> = (0..512u16).map(|v| v * 3).collect();
    let honest: Vec<u8> = voxels.iter().flat_map(|v| v.to_le_bytes()).collect();
    let zeros = vec![0u8; 64 << 20];
    let zlib_of = |data: &[u8]| zlib(data);
    let zstd_stream = |data: &[u8]| {
        // Streamed, so the frame states no content size.
        let mut encoder = zstd::stream::write::Encoder::new(Vec::new(), 1).unwrap();
        encoder.include_contentsize(false).unwrap();
        encoder.write_all(data).unwrap();
        encoder.finish().unwrap()
    };
    let codecs: [(&str, &str, Compress); 3] = [
        ("gzip", r#"{"id": "gzip", "level": 1}"#, &gzip),
        ("zlib", r#"{"id": "zlib", "level": 1}"#, &zlib_of),
        ("zstd", r#"{"id": "zstd", "level": 1}"#, &zstd_stream),
    ];
    for (name, compressor, compress) in codecs {
        let root = zarr_v2(dir.path(), compressor, &compress(&honest));
        let (loaded, _) = load_measured(&root);
        let volume = loaded.unwrap_or_else(|e| panic!("{name}: the honest chunk: {e}"));
        assert_eq!(
            volume.data(),
            &voltf_core::VoxelData::U16(voxels.clone()),
            "{name}"
        );

        let bomb = compress(&zeros);
        let root = zarr_v2(dir.path(), compressor, &bomb);
        let (loaded, peak) = load_measured(&root);
        let error = loaded
            .err()
            .unwrap_or_else(|| panic!("{name}: the bomb was accepted"));
        assert!(
            error.contains("bomb.zarr") && !error.contains('\n'),
            "{name}: {error}"
        );
        assert!(error.contains("1024 bytes"), "{name}: {error}");
        assert!(
            peak < 8 << 20,
            "{name}: {peak} bytes allocated for a 1024-byte chunk"
        );
    }
    let claims: [(&str, &str, Vec<u8>); 2] = [
        (
            "zstd claim",
            r#"{"id": "zstd", "level": 1}"#,
            zstd_claiming(1 << 40),
        ),
        (
            "blosc claim",
            r#"{"id": "blosc", "cname": "lz4", "clevel": 5, "shuffle": 1,
            "blocksize": 0}"#,
            {
                let mut chunk = real("formats/ome-v04.zarr/0/0.0.0");
                chunk[4..8].copy_from_slice(&0x7FFF_FFFFu32.to_le_bytes());
                chunk
            },
        ),
    ];
    for (name, compressor, chunk) in claims {
        let root = zarr_v2(dir.path(), compressor, &chunk);
        let (loaded, peak) = load_measured(&root);
        let error = loaded.err().unwrap_or_else(|| panic!("{name}: accepted"));
        assert!(
            error.contains("bomb.zarr") && !error.contains('\n'),
            "{name}: {error}"
        );
        assert!(
            peak < 8 << 20,
            "{name}: {peak} bytes allocated for a 1024-byte chunk"
        );
    }
}

/// A 60 MB native preset of 10⁶ iso-surfaces is refused at the 257th, in one line naming the
/// file, with a peak allocation of the text plus a few MiB (it was 2.5 GB: the whole file as a
/// JSON value, then parsed, before the table's limit).
#[test]
fn a_preset_of_a_million_iso_surfaces_is_refused_as_it_is_read() {
    let _turn = measuring();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("million.json");
    let mut text =
        String::from(r#"{"format": "voltf-preset", "version": 1, "name": "bomb", "iso": ["#);
    for k in 0..1_000_000 {
        if k > 0 {
            text.push(',');
        }
        write!(
            text,
            r#"{{"value": {k}, "front": [1, 1, 1, 1], "back": [1, 1, 1, 1]}}"#
        )
        .unwrap();
    }
    text.push_str("]}");
    assert!(text.len() > 60_000_000, "{}", text.len());
    std::fs::write(&path, &text).unwrap();
    let length = text.len();
    drop(text);
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let error = files::read_file(&path, Some(PresetFormat::Native))
        .map(|presets| presets.len())
        .expect_err("refused")
        .to_string();
    let used = PEAK.load(Ordering::Relaxed).saturating_sub(before);
    assert!(error.contains("million.json"), "{error}");
    assert!(error.contains("more than 256 iso-surfaces"), "{error}");
    assert!(!error.contains('\n'), "{error}");
    assert!(
        used < length + (16 << 20),
        "{used} bytes allocated for a {length}-byte file"
    );
}

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), bit by bit: the checksum of a shard's
/// index (Zarr v3 sharding's default index codecs).
fn crc32c(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0x82F6_3B78
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// An NGFF 0.5 image on Zarr v3 in `dir` whose one 8³ u16 shard holds one inner chunk,
/// `inner` (gzip), followed by the shard's index (offset, size; CRC-32C).
fn sharded_v3(dir: &Path, inner: &[u8]) -> PathBuf {
    let root = dir.join("sharded.zarr");
    std::fs::create_dir_all(root.join("0/c/0/0")).unwrap();
    std::fs::write(
        root.join("zarr.json"),
        r#"{"zarr_format": 3, "node_type": "group", "attributes": {"ome": {"version": "0.5",
            "multiscales": [{"axes": [{"name": "z", "type": "space"},
            {"name": "y", "type": "space"}, {"name": "x", "type": "space"}],
            "datasets": [{"path": "0", "coordinateTransformations":
            [{"type": "scale", "scale": [1, 1, 1]}]}]}]}}}"#,
    )
    .unwrap();
    std::fs::write(
        root.join("0/zarr.json"),
        r#"{"zarr_format": 3, "node_type": "array", "shape": [8, 8, 8], "data_type": "uint16",
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": [8, 8, 8]}},
            "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}},
            "fill_value": 0,
            "codecs": [{"name": "sharding_indexed", "configuration": {
                "chunk_shape": [8, 8, 8],
                "codecs": [{"name": "bytes", "configuration": {"endian": "little"}},
                           {"name": "gzip", "configuration": {"level": 1}}],
                "index_codecs": [{"name": "bytes", "configuration": {"endian": "little"}},
                                 {"name": "crc32c"}],
                "index_location": "end"}}]}"#,
    )
    .unwrap();
    let mut shard = inner.to_vec();
    let mut index = Vec::new();
    index.extend(0u64.to_le_bytes());
    index.extend((inner.len() as u64).to_le_bytes());
    shard.extend(&index);
    shard.extend(crc32c(&index).to_le_bytes());
    std::fs::write(root.join("0/c/0/0/0"), shard).unwrap();
    root
}

/// A shard's inner chunk is bounded too: an honest gzip inner chunk reads back, a 64 MiB bomb
/// inside the shard is refused with a peak allocation of a few MiB.
#[test]
fn a_shards_inner_chunks_never_decode_past_their_size() {
    let _turn = measuring();
    // The checksum against its published check value (RFC 3720, B.4: "123456789").
    assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    let dir = tempfile::tempdir().unwrap();
    let voxels: Vec<u16> = (0..512u16).map(|v| v * 5).collect();
    let honest: Vec<u8> = voxels.iter().flat_map(|v| v.to_le_bytes()).collect();
    let (loaded, _) = load_measured(&sharded_v3(dir.path(), &gzip(&honest)));
    let volume = loaded.unwrap_or_else(|e| panic!("the honest shard: {e}"));
    assert_eq!(volume.data(), &voltf_core::VoxelData::U16(voxels));
    let (loaded, peak) = load_measured(&sharded_v3(dir.path(), &gzip(&vec![0u8; 64 << 20])));
    let error = loaded.map(|v| v.dims()).expect_err("the bomb was accepted");
    assert!(
        error.contains("sharded.zarr") && !error.contains('\n'),
        "{error}"
    );
    assert!(error.contains("1024 bytes"), "{error}");
    assert!(
        peak < 8 << 20,
        "{peak} bytes allocated for a 1024-byte inner chunk"
    );
}

/// A shard whose metadata claim 2³² inner chunks (an index of 64 GiB at the end of a 2 KiB
/// file; the mutation harness's find) is refused in one line without the allocation: the local
/// store checks each byte range against the file first.
#[test]
fn a_shard_index_larger_than_its_file_is_refused_before_it_is_read() {
    let _turn = measuring();
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("sharded.zarr");
    let from = format!(
        "{}/../tests/data/formats/zarr-v3-sharded.zarr",
        env!("CARGO_MANIFEST_DIR")
    );
    copy_folder(Path::new(&from), &root);
    let metadata = root.join("0/zarr.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&metadata).unwrap()).unwrap();
    // The outer chunk (the shard) grows to 2³² along z; the inner chunks stay 4³.
    json["chunk_grid"]["configuration"]["chunk_shape"][0] = serde_json::json!(1u64 << 32);
    std::fs::write(&metadata, json.to_string()).unwrap();
    let (loaded, peak) = load_measured(&root);
    let error = loaded
        .map(|v| v.dims())
        .expect_err("the shard was accepted");
    assert!(
        error.contains("sharded.zarr") && !error.contains('\n'),
        "{error}"
    );
    assert!(peak < 64 << 20, "{peak} bytes allocated: {error}");
    assert!(error.contains("past the end of the file"), "{error}");
}
