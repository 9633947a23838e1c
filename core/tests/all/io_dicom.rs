//! Integration tests of the DICOM series reader (`voltf_core::io::dicom`): the real MR series
//! in `tests/data` checked slice by slice against `dicom-object`'s own reading of each file,
//! and small series written here with `dicom-object` for ordering, rescale, padding, transfer
//! syntaxes and the ways a series can fail to form one volume.

#![expect(
    clippy::float_cmp,
    clippy::unwrap_used,
    reason = "exact values are the point of these tests; helpers outside #[test] fns unwrap as tests do"
)]

use std::path::{Path, PathBuf};

use dicom_core::value::{PixelFragmentSequence, PrimitiveValue};
use dicom_core::{DataElement, VR};
use dicom_dictionary_std::{tags, uids};
use dicom_object::{FileMetaTableBuilder, InMemDicomObject, OpenFileOptions};
use voltf_core::io::dicom;
use voltf_core::{Limits, LoadError, Problem, Progress, Volume, VoxelData, VoxelType};

const BRAIN_SERIES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/data/dicom-brain-series"
);

fn folder(dir: &Path) -> Result<Volume, LoadError> {
    dicom::read_folder(dir, &Limits::default(), &Progress::new())
}

fn series(files: &[PathBuf]) -> Result<Volume, LoadError> {
    dicom::read_series(files, &files[0], &Limits::default(), &Progress::new())
}

fn brain_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(BRAIN_SERIES)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "dcm"))
        .collect();
    files.sort();
    files
}

fn floats(obj: &InMemDicomObject, tag: dicom_core::Tag) -> Vec<f64> {
    obj.element(tag).unwrap().to_multi_float64().unwrap()
}

#[test]
fn real_brain_series_in_position_order() {
    let files = brain_files();
    assert_eq!(files.len(), 20);
    let volume = folder(Path::new(BRAIN_SERIES)).unwrap();
    assert_eq!(volume.dims(), [256, 256, 20]);
    assert_eq!(volume.name(), "dicom-brain-series");

    // Independent reading: each file's attributes up to the pixel data.
    let headers: Vec<InMemDicomObject> = files
        .iter()
        .map(|f| {
            OpenFileOptions::new()
                .read_until(tags::PIXEL_DATA)
                .open_file(f)
                .unwrap()
                .into_inner()
        })
        .collect();
    let ps = floats(&headers[0], tags::PIXEL_SPACING);
    let spacing = volume.spacing();
    assert!((spacing[0] - ps[1]).abs() < 1e-9 && (spacing[1] - ps[0]).abs() < 1e-9);
    assert!((spacing[0] - 0.86).abs() < 0.01, "{spacing:?}");

    let iop = floats(&headers[0], tags::IMAGE_ORIENTATION_PATIENT);
    let normal = [
        iop[1] * iop[5] - iop[2] * iop[4],
        iop[2] * iop[3] - iop[0] * iop[5],
        iop[0] * iop[4] - iop[1] * iop[3],
    ];
    let positions: Vec<Vec<f64>> = headers
        .iter()
        .map(|h| floats(h, tags::IMAGE_POSITION_PATIENT))
        .collect();
    let along = |p: &[f64]| p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2];
    let mut order: Vec<usize> = (0..files.len()).collect();
    order.sort_by(|&a, &b| along(&positions[a]).total_cmp(&along(&positions[b])));

    // z spacing: the median gap between slice centres along the normal. Here that is
    // about 6.97 mm: the slices are 5 mm thick (SliceThickness) with a gap between them, and
    // SpacingBetweenSlices (2) holds only the gap, as some GE scanners write it.
    let mut gaps: Vec<f64> = order
        .windows(2)
        .map(|w| along(&positions[w[1]]) - along(&positions[w[0]]))
        .collect();
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    assert!(
        (spacing[2] - median).abs() < 1e-5,
        "{spacing:?} vs {median}"
    );
    assert!((6.9..7.0).contains(&spacing[2]), "{spacing:?}");
    assert_eq!(floats(&headers[0], tags::SLICE_THICKNESS), [5.0]);

    let o = volume.orientation().expect("the series has positions");
    for (a, b) in o.origin.iter().zip(&positions[order[0]]) {
        assert!(
            (a - b).abs() < 1e-6,
            "origin {:?} vs {:?}",
            o.origin,
            positions[order[0]]
        );
    }
    for (a, b) in o.directions[0].iter().zip(&iop[0..3]) {
        assert!((a - b).abs() < 1e-6);
    }
    assert_eq!(
        o.frame,
        Some(voltf_core::PatientFrame::Lps),
        "DICOM places in LPS"
    );

    // Every slice's voxels against that file's raw pixel data (the full parse works for all
    // but brain_001, whose trailing padding it rejects: that one is checked by elimination).
    let per_slice = 256 * 256;
    let mut checked = 0;
    for (z, &k) in order.iter().enumerate() {
        let Ok(obj) = dicom_object::open_file(&files[k]) else {
            continue;
        };
        let bytes = obj.element(tags::PIXEL_DATA).unwrap().to_bytes().unwrap();
        let slope = obj
            .element_opt(tags::RESCALE_SLOPE)
            .unwrap()
            .map_or(1.0, |e| e.to_float64().unwrap());
        let intercept = obj
            .element_opt(tags::RESCALE_INTERCEPT)
            .unwrap()
            .map_or(0.0, |e| e.to_float64().unwrap());
        for i in 0..per_slice {
            let raw = f64::from(i16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]));
            let want = raw * slope + intercept;
            let got = volume.data().value_f64(z * per_slice + i);
            assert!(
                (got - want).abs() < 1e-3,
                "slice {z} ({}), voxel {i}: {got} vs {want}",
                files[k].display()
            );
        }
        checked += 1;
    }
    assert!(checked >= 19, "only {checked} slices could be checked");
    assert_eq!(volume.voxel_type(), VoxelType::I16);
}

#[test]
fn real_brain_series_from_a_shuffled_list_is_the_same_volume() {
    let files = brain_files();
    let mut shuffled = files.clone();
    // A fixed shuffle: stride 7 through 20 files visits each once.
    for (i, slot) in shuffled.iter_mut().enumerate() {
        *slot = files[(i * 7 + 3) % files.len()].clone();
    }
    shuffled.reverse();
    let a = folder(Path::new(BRAIN_SERIES)).unwrap();
    let label = Path::new(BRAIN_SERIES);
    let b = dicom::read_series(&shuffled, label, &Limits::default(), &Progress::new()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn the_padded_real_file_reads_alone() {
    let file = Path::new(BRAIN_SERIES).join("brain_001.dcm");
    let v = series(&[file]).unwrap();
    assert_eq!(v.dims(), [256, 256, 1]);
    assert!(v.range()[1] > v.range()[0]);
}

/// One synthetic slice file.
#[derive(Clone)]
struct Slice {
    series: &'static str,
    rows: u16,
    columns: u16,
    /// z of `ImagePositionPatient` (`None`: no position/orientation attributes).
    z: Option<f64>,
    instance: i32,
    rescale: Option<(f64, f64)>,
    bits: u16,
    signed: bool,
    /// Sample values, rows × columns.
    pixels: Vec<i32>,
    transfer_syntax: &'static str,
    /// Write the pixels RLE-compressed (16-bit only), under the RLE Lossless syntax.
    rle: bool,
}

/// RLE Lossless (PS3.5 annex G) of 16-bit samples: two segments (high bytes, then low
/// bytes), each a series of literal runs.
fn rle_encode(samples: &[u16]) -> Vec<u8> {
    let segment = |bytes: Vec<u8>| {
        let mut out = Vec::new();
        for run in bytes.chunks(128) {
            out.push((run.len() - 1) as u8);
            out.extend_from_slice(run);
        }
        if out.len() % 2 == 1 {
            out.push(0);
        }
        out
    };
    let high = segment(samples.iter().map(|v| (v >> 8) as u8).collect());
    let low = segment(samples.iter().map(|&v| v as u8).collect());
    let mut header = [0u32; 16];
    header[0] = 2;
    header[1] = 64;
    header[2] = 64 + high.len() as u32;
    let mut out: Vec<u8> = header.iter().flat_map(|v| v.to_le_bytes()).collect();
    out.extend(high);
    out.extend(low);
    out
}

impl Slice {
    fn new(z: f64, instance: i32, fill: i32) -> Self {
        let (rows, columns) = (3, 4);
        Self {
            series: "1.2.3.4",
            rows,
            columns,
            z: Some(z),
            instance,
            rescale: None,
            bits: 16,
            signed: true,
            pixels: (0..i32::from(rows) * i32::from(columns))
                .map(|i| fill + i)
                .collect(),
            transfer_syntax: uids::EXPLICIT_VR_LITTLE_ENDIAN,
            rle: false,
        }
    }

    fn write(&self, path: &Path) {
        let strs = |v: &[String]| PrimitiveValue::Strs(v.to_vec().into());
        let mut obj = InMemDicomObject::from_element_iter([
            DataElement::new(tags::SOP_CLASS_UID, VR::UI, uids::MR_IMAGE_STORAGE),
            DataElement::new(
                tags::SOP_INSTANCE_UID,
                VR::UI,
                format!("1.2.3.4.{}", self.instance),
            ),
            DataElement::new(tags::SERIES_INSTANCE_UID, VR::UI, self.series),
            DataElement::new(tags::MODALITY, VR::CS, "MR"),
            DataElement::new(tags::INSTANCE_NUMBER, VR::IS, self.instance.to_string()),
            DataElement::new(tags::SAMPLES_PER_PIXEL, VR::US, PrimitiveValue::from(1u16)),
            DataElement::new(tags::PHOTOMETRIC_INTERPRETATION, VR::CS, "MONOCHROME2"),
            DataElement::new(tags::ROWS, VR::US, PrimitiveValue::from(self.rows)),
            DataElement::new(tags::COLUMNS, VR::US, PrimitiveValue::from(self.columns)),
            DataElement::new(
                tags::PIXEL_SPACING,
                VR::DS,
                strs(&["0.5".into(), "0.25".into()]),
            ),
            DataElement::new(tags::SLICE_THICKNESS, VR::DS, "9"),
            DataElement::new(
                tags::BITS_ALLOCATED,
                VR::US,
                PrimitiveValue::from(self.bits),
            ),
            DataElement::new(tags::BITS_STORED, VR::US, PrimitiveValue::from(self.bits)),
            DataElement::new(tags::HIGH_BIT, VR::US, PrimitiveValue::from(self.bits - 1)),
            DataElement::new(
                tags::PIXEL_REPRESENTATION,
                VR::US,
                PrimitiveValue::from(u16::from(self.signed)),
            ),
        ]);
        if let Some(z) = self.z {
            obj.put(DataElement::new(
                tags::IMAGE_POSITION_PATIENT,
                VR::DS,
                strs(&["-10".into(), "20.5".into(), format!("{z}")]),
            ));
            let cosines = ["1", "0", "0", "0", "1", "0"].map(String::from);
            obj.put(DataElement::new(
                tags::IMAGE_ORIENTATION_PATIENT,
                VR::DS,
                strs(&cosines),
            ));
        }
        if let Some((slope, intercept)) = self.rescale {
            obj.put(DataElement::new(
                tags::RESCALE_SLOPE,
                VR::DS,
                format!("{slope}"),
            ));
            obj.put(DataElement::new(
                tags::RESCALE_INTERCEPT,
                VR::DS,
                format!("{intercept}"),
            ));
        }
        let pixel = if self.rle {
            let samples: Vec<u16> = self.pixels.iter().map(|&v| v as u16).collect();
            DataElement::new(
                tags::PIXEL_DATA,
                VR::OB,
                PixelFragmentSequence::new_fragments(vec![rle_encode(&samples)]),
            )
        } else if self.bits == 8 {
            DataElement::new(
                tags::PIXEL_DATA,
                VR::OB,
                PrimitiveValue::U8(self.pixels.iter().map(|&v| v as u8).collect()),
            )
        } else {
            DataElement::new(
                tags::PIXEL_DATA,
                VR::OW,
                PrimitiveValue::U16(self.pixels.iter().map(|&v| v as u16).collect()),
            )
        };
        obj.put(pixel);
        let syntax = if self.rle {
            uids::RLE_LOSSLESS
        } else {
            self.transfer_syntax
        };
        let file = obj
            .with_meta(FileMetaTableBuilder::new().transfer_syntax(syntax))
            .unwrap();
        file.write_to_file(path).unwrap();
    }
}

/// Writes `slices` into a fresh folder as `names[i]`.
fn write_series(slices: &[Slice], names: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (s, name) in slices.iter().zip(names) {
        s.write(&dir.path().join(name));
    }
    dir
}

fn assert_names(err: &LoadError, what: &Path) {
    let name = what.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        err.to_string().contains(&name),
        "error does not name {name}: {err}"
    );
}

fn slice_values(v: &Volume, z: usize) -> Vec<f64> {
    let n = v.dims()[0] * v.dims()[1];
    (0..n).map(|i| v.data().value_f64(z * n + i)).collect()
}

#[test]
fn slices_are_ordered_by_position_not_file_name() {
    // File names in one order, positions (descending z) and instance numbers in others.
    let slices = [
        Slice::new(-4.0, 3, 300),
        Slice::new(8.0, 1, 100),
        Slice::new(2.0, 5, 200),
        Slice::new(-10.0, 2, 400),
    ];
    let dir = write_series(&slices, &["a.dcm", "b.dcm", "c.dcm", "d.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.dims(), [4, 3, 4]);
    assert_eq!(v.voxel_type(), VoxelType::I16);
    assert_eq!(v.spacing(), [0.25, 0.5, 6.0]);
    for (z, fill) in [400, 300, 200, 100].into_iter().enumerate() {
        let want: Vec<f64> = (0..12).map(|i| f64::from(fill + i)).collect();
        assert_eq!(slice_values(&v, z), want, "slice {z}");
    }
    let o = v.orientation().unwrap();
    assert_eq!(o.origin, [-10.0, 20.5, -10.0]);
    assert_eq!(
        o.directions,
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    );
    assert_eq!(v.value(3, 0, 0), 403.0, "x runs along a row");
    assert_eq!(v.value(0, 1, 0), 404.0, "y runs down the columns");

    // The same files in any list order give the same volume.
    let mut files: Vec<PathBuf> = ["c.dcm", "a.dcm", "d.dcm", "b.dcm"]
        .iter()
        .map(|n| dir.path().join(n))
        .collect();
    assert_eq!(series(&files).unwrap().data(), v.data());
    files.reverse();
    assert_eq!(series(&files).unwrap().data(), v.data());
}

#[test]
fn without_positions_instance_numbers_order_the_slices() {
    let mut slices = [
        Slice::new(0.0, 2, 20),
        Slice::new(0.0, 1, 10),
        Slice::new(0.0, 3, 30),
    ];
    for s in &mut slices {
        s.z = None;
    }
    let dir = write_series(&slices, &["x1.dcm", "x2.dcm", "x3.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.value(0, 0, 0), 10.0);
    assert_eq!(v.value(0, 0, 1), 20.0);
    assert_eq!(v.value(0, 0, 2), 30.0);
    assert_eq!(v.spacing()[2], 9.0, "SliceThickness is the fallback");
    assert!(v.orientation().is_none());
}

#[test]
fn shared_rescale_keeps_integers_and_differing_rescale_gives_f32() {
    let mut slices = [Slice::new(0.0, 1, 0), Slice::new(1.0, 2, 100)];
    for s in &mut slices {
        s.rescale = Some((1.0, -1024.0));
    }
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.voxel_type(), VoxelType::I16);
    assert_eq!(v.value(0, 0, 0), -1024.0);
    assert_eq!(v.value(1, 0, 1), 101.0 - 1024.0);

    slices[1].rescale = Some((0.5, 10.0));
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.voxel_type(), VoxelType::F32);
    assert_eq!(v.value(2, 0, 0), 2.0 - 1024.0);
    assert_eq!(v.value(2, 0, 1), 102.0 * 0.5 + 10.0);
}

#[test]
fn a_malformed_rescale_is_an_error_naming_the_tag() {
    let slices = [Slice::new(0.0, 1, 0), Slice::new(1.0, 2, 100)];
    for (tag, name) in [
        (tags::RESCALE_SLOPE, "RescaleSlope"),
        (tags::RESCALE_INTERCEPT, "RescaleIntercept"),
    ] {
        let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
        // Rewrite one slice with a decimal string that is no number.
        let path = dir.path().join("2.dcm");
        let mut obj = OpenFileOptions::new().open_file(&path).unwrap();
        obj.put(DataElement::new(tag, VR::DS, "abc"));
        obj.write_to_file(&path).unwrap();
        let error = folder(dir.path()).unwrap_err().to_string();
        assert!(
            error.contains("2.dcm") && error.contains(name) && error.contains("abc"),
            "{error}"
        );
    }
    // Absent or empty still means the default (slope 1, intercept 0).
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    let path = dir.path().join("1.dcm");
    let mut obj = OpenFileOptions::new().open_file(&path).unwrap();
    obj.put(DataElement::new(tags::RESCALE_SLOPE, VR::DS, ""));
    obj.write_to_file(&path).unwrap();
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.value(1, 0, 1), 101.0);
}

#[test]
fn an_unknown_value_representation_is_refused_before_parsing() {
    // SeriesInstanceUID (0020,000E), explicit VR little endian: tag bytes, then "UI".
    let pattern = [0x20, 0x00, 0x0E, 0x00, b'U', b'I'];
    for garbage in [[0x01, 0x02], *b"ZZ", [0xFF, 0xFF]] {
        let dir = write_series(&[Slice::new(0.0, 1, 0)], &["1.dcm"]);
        let path = dir.path().join("1.dcm");
        let mut bytes = std::fs::read(&path).unwrap();
        let at = bytes
            .windows(pattern.len())
            .position(|w| w == pattern)
            .expect("the series UID element");
        bytes[at + 4..at + 6].copy_from_slice(&garbage);
        std::fs::write(&path, &bytes).unwrap();
        let error = folder(dir.path()).unwrap_err().to_string();
        assert!(
            error.contains("1.dcm")
                && error.contains("(0020,000E)")
                && error.contains("unknown value representation"),
            "{garbage:?}: {error}"
        );
    }
}

#[test]
fn unsigned_and_8_bit_samples() {
    let mut a = Slice::new(0.0, 1, 60_000);
    a.signed = false;
    let mut b = a.clone();
    b.z = Some(2.0);
    b.instance = 2;
    let dir = write_series(&[a, b], &["1.dcm", "2.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.voxel_type(), VoxelType::U16);
    assert_eq!(v.value(0, 0, 1), 60_000.0);

    let mut a = Slice::new(0.0, 1, 250);
    a.bits = 8;
    a.signed = false;
    a.pixels = (0..12).map(|i| 244 + i).collect();
    let dir = write_series(&[a.clone()], &["1.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.voxel_type(), VoxelType::U8);
    assert_eq!(v.data(), &VoxelData::U8((244..=255).collect()));

    a.signed = true;
    a.pixels = (0..12).map(|i| i - 6).collect();
    let dir = write_series(&[a], &["1.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.data(), &VoxelData::I16((-6..6).collect()));
}

#[test]
fn implicit_vr_and_trailing_padding_are_read() {
    let mut slices = [Slice::new(0.0, 1, -50), Slice::new(3.0, 2, 50)];
    slices[0].transfer_syntax = uids::IMPLICIT_VR_LITTLE_ENDIAN;
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    // Zero padding after the pixel data, as in real archives: dicom-object's full parse
    // rejects such a file.
    let padded = dir.path().join("2.dcm");
    let mut bytes = std::fs::read(&padded).unwrap();
    bytes.extend(std::iter::repeat_n(0u8, 100_003));
    std::fs::write(&padded, &bytes).unwrap();
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.value(0, 0, 0), -50.0);
    assert_eq!(v.value(0, 0, 1), 50.0);
    assert_eq!(v.spacing()[2], 3.0);
}

#[test]
fn compressed_slices_are_decoded() {
    let mut slices = [Slice::new(1.0, 2, -300), Slice::new(0.0, 1, 1000)];
    slices[0].rle = true;
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.voxel_type(), VoxelType::I16);
    let want: Vec<f64> = (0..12).map(|i| f64::from(-300 + i)).collect();
    assert_eq!(slice_values(&v, 1), want);
    assert_eq!(v.value(0, 0, 0), 1000.0);
}

#[test]
fn non_dicom_files_in_a_folder_are_skipped() {
    let slices = [Slice::new(0.0, 1, 1), Slice::new(1.0, 2, 2)];
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    std::fs::write(dir.path().join("README"), "slices of a test").unwrap();
    std::fs::write(dir.path().join("DICOMDIR.bak"), [0u8; 10]).unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let v = folder(dir.path()).unwrap();
    assert_eq!(v.dims(), [4, 3, 2]);
    // In an explicit list a non-DICOM file is an error naming it.
    let files = [dir.path().join("1.dcm"), dir.path().join("README")];
    let err = series(&files).unwrap_err();
    assert_names(&err, &files[1]);
}

#[test]
fn a_duplicate_position_is_an_error() {
    let slices = [
        Slice::new(0.0, 1, 1),
        Slice::new(5.0, 2, 2),
        Slice::new(5.0, 3, 3),
    ];
    let dir = write_series(&slices, &["1.dcm", "2.dcm", "3.dcm"]);
    let err = folder(dir.path()).unwrap_err();
    assert!(matches!(err.problem, Problem::Series(_)), "{err}");
    assert_names(&err, dir.path());
    assert!(
        err.to_string().contains("2.dcm") && err.to_string().contains("3.dcm"),
        "{err}"
    );
}

#[test]
fn mismatched_rows_are_an_error() {
    let mut slices = [Slice::new(0.0, 1, 1), Slice::new(1.0, 2, 2)];
    slices[1].rows = 2;
    slices[1].pixels.truncate(8);
    let dir = write_series(&slices, &["1.dcm", "odd.dcm"]);
    let err = folder(dir.path()).unwrap_err();
    assert!(matches!(err.problem, Problem::Series(_)), "{err}");
    assert_names(&err, &dir.path().join("odd.dcm"));
    assert!(err.to_string().contains("Rows"), "{err}");
}

#[test]
fn several_series_are_listed() {
    let mut slices = [
        Slice::new(0.0, 1, 1),
        Slice::new(1.0, 2, 2),
        Slice::new(2.0, 3, 3),
    ];
    slices[2].series = "9.9.9";
    let dir = write_series(&slices, &["1.dcm", "2.dcm", "3.dcm"]);
    let err = folder(dir.path()).unwrap_err();
    let text = err.to_string();
    assert_names(&err, dir.path());
    assert!(
        text.contains("1.2.3.4 (2 slices)") && text.contains("9.9.9 (1 slices)"),
        "{text}"
    );
}

#[test]
fn a_missing_slice_is_an_error() {
    let slices = [
        Slice::new(0.0, 1, 1),
        Slice::new(2.0, 2, 2),
        Slice::new(4.0, 3, 3),
        Slice::new(8.0, 4, 4),
    ];
    let dir = write_series(&slices, &["1.dcm", "2.dcm", "3.dcm", "4.dcm"]);
    let err = folder(dir.path()).unwrap_err();
    assert!(err.to_string().contains("uneven"), "{err}");
    assert_names(&err, dir.path());
}

#[test]
fn empty_and_imageless_folders_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let err = folder(dir.path()).unwrap_err();
    assert_names(&err, dir.path());
    std::fs::write(dir.path().join("notes.txt"), "nothing here").unwrap();
    let err = folder(dir.path()).unwrap_err();
    assert!(matches!(err.problem, Problem::Series(_)), "{err}");
    assert_names(&err, dir.path());
    let missing = dir.path().join("missing");
    let err = folder(&missing).unwrap_err();
    assert_names(&err, &missing);
}

#[test]
fn truncated_pixel_data_is_an_error() {
    let dir = write_series(&[Slice::new(0.0, 1, 1)], &["cut.dcm"]);
    let path = dir.path().join("cut.dcm");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 5]).unwrap();
    let err = folder(dir.path()).unwrap_err();
    assert_names(&err, &path);
    // A file cut inside its attributes.
    std::fs::write(&path, &bytes[..200]).unwrap();
    let err = folder(dir.path()).unwrap_err();
    assert_names(&err, &path);
}

#[test]
fn limits_and_cancellation() {
    let slices = [Slice::new(0.0, 1, 1), Slice::new(1.0, 2, 2)];
    let dir = write_series(&slices, &["1.dcm", "2.dcm"]);
    let tight = Limits {
        max_voxels: 23,
        max_dim: 100,
    };
    let err = dicom::read_folder(dir.path(), &tight, &Progress::new()).unwrap_err();
    assert!(matches!(err.problem, Problem::Dimensions { .. }), "{err}");
    assert_names(&err, dir.path());

    let progress = Progress::new();
    progress.cancel();
    let err = dicom::read_folder(dir.path(), &Limits::default(), &progress).unwrap_err();
    assert!(matches!(err.problem, Problem::Cancelled), "{err}");

    let progress = Progress::new();
    dicom::read_folder(dir.path(), &Limits::default(), &progress).unwrap();
    assert!((progress.fraction() - 1.0).abs() < 1e-6);
}

/// One explicit-VR little-endian element (long form for the VRs that have it).
fn explicit_element(group: u16, element: u16, vr: [u8; 2], value: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend(group.to_le_bytes());
    out.extend(element.to_le_bytes());
    out.extend(vr);
    if matches!(&vr, b"OB" | b"OW" | b"UN" | b"SQ" | b"UT") {
        out.extend([0, 0]);
        out.extend((value.len() as u32).to_le_bytes());
    } else {
        out.extend((value.len() as u16).to_le_bytes());
    }
    out.extend(value);
    out
}

#[test]
fn a_lying_element_length_is_refused_before_allocating() {
    // A 300-byte file whose private UN element claims 4 GiB: the reader must say so, not try
    // to allocate it (dicom-object would).
    let sop = b"1.2.840.10008.5.1.4.1.1.4\0";
    let mut meta_body = explicit_element(0x0002, 0x0001, *b"OB", &[0, 1]);
    meta_body.extend(explicit_element(0x0002, 0x0002, *b"UI", sop));
    meta_body.extend(explicit_element(0x0002, 0x0003, *b"UI", b"1.2.3.4\0"));
    meta_body.extend(explicit_element(
        0x0002,
        0x0010,
        *b"UI",
        b"1.2.840.10008.1.2.1\0",
    ));
    let mut bytes = vec![0u8; 128];
    bytes.extend(b"DICM");
    bytes.extend(explicit_element(
        0x0002,
        0x0000,
        *b"UL",
        &(meta_body.len() as u32).to_le_bytes(),
    ));
    bytes.extend(meta_body);
    bytes.extend(explicit_element(0x0008, 0x0016, *b"UI", sop));
    bytes.extend([0x09, 0x00, 0x10, 0x10]);
    bytes.extend(b"UN\0\0");
    bytes.extend(0xFFFF_FFF0u32.to_le_bytes());
    bytes.extend(b"abc");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lying.dcm");
    std::fs::write(&path, &bytes).unwrap();
    let err = series(std::slice::from_ref(&path)).unwrap_err();
    assert_names(&err, &path);
    let text = err.to_string();
    assert!(
        text.contains("(0009,1010) declares 4294967280 bytes"),
        "{text}"
    );
}
