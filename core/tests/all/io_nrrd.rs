//! NRRD reader and writer: the real MRI head in `tests/data`, hand-written files of every
//! type, encoding and layout, bad inputs (each error must name its file), and round trips.

#![expect(
    clippy::float_cmp,
    reason = "decoded voxels, spacings and ranges must be bit-exact"
)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use voltf_core::io::nrrd::read;
use voltf_core::io::nrrd_write::{NrrdEncoding, write};
use voltf_core::{
    Limits, LoadError, Orientation, PatientFrame, Problem, Progress, Volume, VoxelData,
};

const MRI_HEAD: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/data/mri-head-128x128x84.nrrd"
);

fn load(path: &Path) -> Result<Volume, LoadError> {
    read(path, &Limits::default(), &Progress::new())
}

/// Writes `header` (lines joined with `\n`, then a blank line) and `data` to `dir/name`.
fn attached(dir: &Path, name: &str, header: &[&str], data: &[u8]) -> PathBuf {
    let path = dir.join(name);
    let mut bytes = header.join("\n").into_bytes();
    bytes.extend_from_slice(b"\n\n");
    bytes.extend_from_slice(data);
    std::fs::write(&path, bytes).expect("write the test file");
    path
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(data).expect("gzip into memory");
    enc.finish().expect("gzip into memory")
}

/// Asserts that reading `path` fails, that the message names `name`, and returns the error.
fn fails(path: &Path, name: &str) -> LoadError {
    let Err(e) = load(path) else {
        panic!("{} unexpectedly loaded", path.display());
    };
    assert!(
        e.to_string().contains(name),
        "error does not name {name}: {e}"
    );
    e
}

fn u8_header<'a>(sizes: &'a str, encoding: &'a str) -> Vec<&'a str> {
    vec!["NRRD0004", "type: uchar", "dimension: 3", sizes, encoding]
}

#[test]
fn real_mri_head_matches_independent_decode() {
    let path = Path::new(MRI_HEAD);
    let volume = load(path).unwrap();
    assert_eq!(volume.dims(), [128, 128, 84]);
    assert_eq!(volume.voxel_type(), voltf_core::VoxelType::U8);
    assert_eq!(volume.spacing(), [1.0, 1.0, 1.0]);
    assert_eq!(volume.name(), "mri-head-128x128x84.nrrd");
    assert!(volume.orientation().is_none());

    // Independent decode: split the header by hand and gunzip the rest directly.
    let bytes = std::fs::read(path).unwrap();
    let end = bytes.windows(2).position(|w| w == b"\n\n").unwrap();
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    assert!(header.starts_with("NRRD000"));
    assert!(header.lines().any(|l| l == "sizes: 128 128 84"), "{header}");
    assert!(header.lines().any(|l| l == "type: uint8"), "{header}");
    assert!(header.lines().any(|l| l == "encoding: gzip"), "{header}");
    let mut expected = Vec::new();
    flate2::read::MultiGzDecoder::new(&bytes[end + 2..])
        .read_to_end(&mut expected)
        .unwrap();
    assert_eq!(expected.len(), 128 * 128 * 84);
    let VoxelData::U8(voxels) = volume.data() else {
        panic!("not u8");
    };
    assert!(
        voxels == &expected,
        "voxels differ from the independent decode"
    );

    // Known properties of the UNC head (computed with Python's gzip module).
    assert_eq!(volume.range(), [0.0, 202.0]);
    assert_eq!(volume.nonfinite(), 0);
    let sum: u64 = voxels.iter().map(|&v| u64::from(v)).sum();
    assert_eq!(sum, 19_284_185);
    let zeros: usize = voxels.iter().map(|&v| usize::from(v == 0)).sum();
    assert_eq!(zeros, 182_549);
    assert_eq!(volume.value(64, 64, 42), 65.0);
    assert!(volume.value(0, 0, 0) < 10.0, "the corner is background");
}

#[test]
fn attached_raw_and_gzip_u8() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..24).collect();
    let raw = attached(
        dir.path(),
        "raw.nrrd",
        &u8_header("sizes: 2 3 4", "encoding: raw"),
        &data,
    );
    let v = load(&raw).unwrap();
    assert_eq!(v.dims(), [2, 3, 4]);
    assert_eq!(v.data(), &VoxelData::U8(data.clone()));
    assert_eq!(v.value(1, 2, 3), 23.0);
    assert_eq!(v.name(), "raw.nrrd");

    for spelling in ["gzip", "gz"] {
        let enc = format!("encoding: {spelling}");
        let gz = attached(
            dir.path(),
            "gz.nrrd",
            &u8_header("sizes: 2 3 4", &enc),
            &gzip(&data),
        );
        assert_eq!(load(&gz).unwrap().data(), &VoxelData::U8(data.clone()));
    }
    // Several concatenated gzip members are one stream.
    let mut two = gzip(&data[..10]);
    two.extend(gzip(&data[10..]));
    let multi = attached(
        dir.path(),
        "multi.nrrd",
        &u8_header("sizes: 2 3 4", "encoding: gzip"),
        &two,
    );
    assert_eq!(load(&multi).unwrap().data(), &VoxelData::U8(data));
}

/// Every NRRD type spelling, both byte orders, raw and gzip.
#[test]
fn every_type_and_endian() {
    let dir = tempfile::tempdir().unwrap();
    let values = [-2.0f64, 0.0, 1.0, 100.0];
    let cases: &[(&[&str], usize, bool, bool)] = &[
        // spellings, bytes, signed, float
        (&["signed char", "int8", "int8_t"], 1, true, false),
        (
            &["uchar", "unsigned char", "uint8", "uint8_t"],
            1,
            false,
            false,
        ),
        (
            &[
                "short",
                "short int",
                "signed short",
                "signed short int",
                "int16",
                "int16_t",
            ],
            2,
            true,
            false,
        ),
        (
            &[
                "ushort",
                "unsigned short",
                "unsigned short int",
                "uint16",
                "uint16_t",
            ],
            2,
            false,
            false,
        ),
        (&["int", "signed int", "int32", "int32_t"], 4, true, false),
        (
            &["uint", "unsigned int", "uint32", "uint32_t"],
            4,
            false,
            false,
        ),
        (
            &[
                "longlong",
                "long long",
                "long long int",
                "signed long long",
                "int64",
                "int64_t",
            ],
            8,
            true,
            false,
        ),
        (
            &[
                "ulonglong",
                "unsigned long long",
                "unsigned long long int",
                "uint64",
                "uint64_t",
            ],
            8,
            false,
            false,
        ),
        (&["float"], 4, true, true),
        (&["double"], 8, true, true),
    ];
    for &(spellings, size, signed, float) in cases {
        let vals: Vec<f64> = values
            .iter()
            .map(|&v| if signed { v } else { v.abs() })
            .collect();
        for big in [false, true] {
            let mut bytes = Vec::new();
            for &v in &vals {
                let le: Vec<u8> = match (size, float) {
                    (4, true) => (v as f32).to_le_bytes().to_vec(),
                    (8, true) => v.to_le_bytes().to_vec(),
                    (_, false) => (v as i64).to_le_bytes()[..size].to_vec(),
                    _ => unreachable!(),
                };
                if big {
                    bytes.extend(le.iter().rev());
                } else {
                    bytes.extend(le);
                }
            }
            for spelling in spellings {
                let ty = format!("type: {spelling}");
                let endian = if big { "endian: big" } else { "endian: little" };
                for (encoding, data) in [
                    ("encoding: raw", bytes.clone()),
                    ("encoding: gzip", gzip(&bytes)),
                ] {
                    let path = attached(
                        dir.path(),
                        "t.nrrd",
                        &[
                            "NRRD0005",
                            &ty,
                            "dimension: 3",
                            "sizes: 2 2 1",
                            endian,
                            encoding,
                        ],
                        &data,
                    );
                    let v = load(&path).unwrap_or_else(|e| panic!("{spelling} {endian}: {e}"));
                    let got: Vec<f64> = (0..4).map(|i| v.data().value_f64(i)).collect();
                    assert_eq!(got, vals, "{spelling} {endian} {encoding}");
                    let expected_type = match (size, signed, float) {
                        (1, false, _) => voltf_core::VoxelType::U8,
                        (1 | 2, true, false) => voltf_core::VoxelType::I16,
                        (2, false, _) => voltf_core::VoxelType::U16,
                        _ => voltf_core::VoxelType::F32,
                    };
                    assert_eq!(v.voxel_type(), expected_type, "{spelling}");
                }
            }
        }
    }
}

#[test]
fn endian_is_optional_for_single_bytes_and_text_only() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = attached(
        dir.path(),
        "u8.nrrd",
        &[
            "NRRD0004",
            "type: uchar",
            "dimension: 3",
            "sizes: 2 1 1",
            "encoding: raw",
        ],
        &[1, 2],
    );
    assert_eq!(load(&bytes).unwrap().data(), &VoxelData::U8(vec![1, 2]));
    let text = attached(
        dir.path(),
        "text.nrrd",
        &[
            "NRRD0004",
            "type: ushort",
            "dimension: 3",
            "sizes: 2 1 1",
            "encoding: ascii",
        ],
        b"513 1027\n",
    );
    assert_eq!(
        load(&text).unwrap().data(),
        &VoxelData::U16(vec![513, 1027])
    );
    // Multi-byte binary samples need it, raw or compressed, as teem and pynrrd require.
    for (name, encoding, data) in [
        ("raw.nrrd", "encoding: raw", vec![1, 2, 3, 4]),
        ("gz.nrrd", "encoding: gzip", gzip(&[1, 2, 3, 4])),
    ] {
        let path = attached(
            dir.path(),
            name,
            &[
                "NRRD0004",
                "type: short",
                "dimension: 3",
                "sizes: 2 1 1",
                encoding,
            ],
            &data,
        );
        let error = load(&path).unwrap_err().to_string();
        assert!(
            error.contains(name) && error.contains("`endian`"),
            "{error}"
        );
    }
}

#[test]
fn a_data_file_that_is_a_directory_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("d.raw")).unwrap();
    let path = dir.path().join("dir.nhdr");
    std::fs::write(
        &path,
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: d.raw\n",
    )
    .unwrap();
    let error = load(&path).unwrap_err().to_string();
    assert!(
        error.contains("dir.nhdr") && error.contains("names a directory"),
        "{error}"
    );
}

#[test]
fn detached_headers() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..8).collect();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    std::fs::write(dir.path().join("sub/d.raw"), &data).unwrap();
    std::fs::write(dir.path().join("d.raw.gz"), gzip(&data)).unwrap();
    for (name, lines) in [
        ("a.nhdr", vec!["data file: sub/d.raw", "encoding: raw"]),
        ("b.nhdr", vec!["datafile: ./sub/d.raw", "encoding: raw"]),
        ("c.nhdr", vec!["data file: d.raw.gz", "encoding: gzip"]),
    ] {
        let mut text = String::from("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n");
        for line in lines {
            text.push_str(line);
            text.push('\n');
        }
        let header = dir.path().join(name);
        std::fs::write(&header, text).unwrap();
        let v = load(&header).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(v.data(), &VoxelData::U8(data.clone()), "{name}");
        assert_eq!(v.name(), name);
    }
    // An absolute data file path, and a line skip in the data file.
    let with_text = dir.path().join("skip.raw");
    let mut bytes = b"first line\nsecond\n".to_vec();
    bytes.extend(&data);
    std::fs::write(&with_text, bytes).unwrap();
    let header = dir.path().join("abs.nhdr");
    std::fs::write(
        &header,
        format!(
            "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 2\ndata file: {}\n",
            with_text.display()
        ),
    )
    .unwrap();
    assert_eq!(load(&header).unwrap().data(), &VoxelData::U8(data));
}

#[test]
fn missing_detached_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let header = dir.path().join("lost.nhdr");
    std::fs::write(
        &header,
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: nowhere.raw\n",
    )
    .unwrap();
    let e = fails(&header, "lost.nhdr");
    assert!(e.to_string().contains("nowhere.raw"), "{e}");
}

#[test]
fn spacings_and_space_directions() {
    let dir = tempfile::tempdir().unwrap();
    let data = [0u8; 8];
    let mut header = u8_header("sizes: 2 2 2", "encoding: raw");
    header.push("spacings: 0.5 2 nan");
    let v = load(&attached(dir.path(), "s.nrrd", &header, &data)).unwrap();
    assert_eq!(v.spacing(), [0.5, 2.0, 1.0]);
    assert!(v.orientation().is_none());

    let mut header = u8_header("sizes: 2 2 2", "encoding: raw");
    header.extend([
        "space: left-posterior-superior",
        "space directions: (0,2,0) (-3, 0, 0) (0,0,4)",
        "space origin: (10.5,-20,30)",
    ]);
    let v = load(&attached(dir.path(), "d.nrrd", &header, &data)).unwrap();
    assert_eq!(v.spacing(), [2.0, 3.0, 4.0]);
    assert_eq!(
        v.orientation(),
        Some(&Orientation {
            origin: [10.5, -20.0, 30.0],
            directions: [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            frame: Some(PatientFrame::Lps),
        })
    );

    // Oblique directions: spacing is the length, direction the unit vector.
    let mut header = u8_header("sizes: 2 2 2", "encoding: raw");
    header.extend([
        "space dimension: 3",
        "space directions: (0.6,0.8,0) (0,0,2) (3,0,0)",
    ]);
    let v = load(&attached(dir.path(), "o.nrrd", &header, &data)).unwrap();
    let s = v.spacing();
    assert!((s[0] - 1.0).abs() < 1e-12 && (s[1] - 2.0).abs() < 1e-12 && (s[2] - 3.0).abs() < 1e-12);
    let o = v.orientation().unwrap();
    assert_eq!(o.origin, [0.0; 3]);
    assert!((o.directions[0][0] - 0.6).abs() < 1e-12 && (o.directions[0][1] - 0.8).abs() < 1e-12);

    // A 4D file with a leading axis of size 1 is a 3D volume.
    let header = [
        "NRRD0005",
        "type: uint8",
        "dimension: 4",
        "sizes: 1 2 2 2",
        "encoding: raw",
        "space: RAS",
        "space directions: none (1,0,0) (0,1,0) (0,0,2)",
        "spacings: nan 1 1 2",
    ];
    let v = load(&attached(dir.path(), "4d.nrrd", &header, &data)).unwrap();
    assert_eq!(v.dims(), [2, 2, 2]);
    assert_eq!(v.spacing(), [1.0, 1.0, 2.0]);
}

#[test]
fn comments_key_values_unknown_fields_and_crlf() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..8).collect();
    let header = [
        "NRRD0004",
        "# a comment: with a colon",
        "type: uint8",
        "content: some text: with colons",
        "dimension: 3",
        "modality:=MR",
        "#another",
        "sizes: 2 2 2",
        "kinds: domain domain domain",
        "centers: cell cell cell",
        "units: \"mm\" \"mm\" \"mm\"",
        "encoding: raw",
        "thicknesses: 1 1 1",
    ];
    let path = attached(dir.path(), "c.nrrd", &header, &data);
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data.clone()));

    let mut bytes = header.join("\r\n").into_bytes();
    bytes.extend_from_slice(b"\r\n\r\n");
    bytes.extend_from_slice(&data);
    let path = dir.path().join("crlf.nrrd");
    std::fs::write(&path, bytes).unwrap();
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data));
}

#[test]
fn byte_skip_raw_gzip_and_from_the_end() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (10..18).collect();
    let mut padded = vec![0xAA; 5];
    padded.extend(&data);
    let mut header = u8_header("sizes: 2 2 2", "encoding: raw");
    header.push("byte skip: 5");
    let path = attached(dir.path(), "skip.nrrd", &header, &padded);
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data.clone()));

    // gzip: the skip counts decompressed bytes.
    let mut header = u8_header("sizes: 2 2 2", "encoding: gzip");
    header.push("byte skip: 5");
    let path = attached(dir.path(), "skipgz.nrrd", &header, &gzip(&padded));
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data.clone()));

    let mut header = u8_header("sizes: 2 2 2", "encoding: raw");
    header.push("byte skip: -1");
    let path = attached(dir.path(), "end.nrrd", &header, &padded);
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data.clone()));

    // Line skip in an attached file skips lines after the header.
    let mut lined = b"junk\nmore junk\n".to_vec();
    lined.extend(&data);
    let mut header = u8_header("sizes: 2 2 2", "encoding: raw");
    header.push("line skip: 2");
    let path = attached(dir.path(), "lines.nrrd", &header, &lined);
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data));

    let mut header = u8_header("sizes: 2 2 2", "encoding: gzip");
    header.push("byte skip: -1");
    let path = attached(dir.path(), "endgz.nrrd", &header, &gzip(&padded));
    fails(&path, "endgz.nrrd");
}

#[test]
fn text_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let header = [
        "NRRD0004",
        "type: float",
        "dimension: 3",
        "sizes: 2 2 1",
        "encoding: text",
    ];
    let path = attached(dir.path(), "t.nrrd", &header, b"1.5 -2\n3e2, nan\n");
    let v = load(&path).unwrap();
    assert_eq!(v.dims(), [2, 2, 1]);
    assert_eq!(v.nonfinite(), 1);
    assert_eq!(v.range(), [-2.0, 300.0]);

    let header = [
        "NRRD0004",
        "type: short",
        "dimension: 3",
        "sizes: 3 1 1",
        "encoding: ascii",
    ];
    let path = attached(dir.path(), "i.nrrd", &header, b"-7 0 32767");
    assert_eq!(
        load(&path).unwrap().data(),
        &VoxelData::I16(vec![-7, 0, 32767])
    );
    let path = attached(dir.path(), "few.nrrd", &header, b"1 2");
    fails(&path, "few.nrrd");
    let path = attached(dir.path(), "many.nrrd", &header, b"1 2 3 4");
    fails(&path, "many.nrrd");
    let path = attached(dir.path(), "range.nrrd", &header, b"1 2 40000");
    fails(&path, "range.nrrd");
}

#[test]
fn nan_floats_are_counted_and_excluded_from_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let values = [
        1.0f32,
        f32::NAN,
        -4.0,
        f32::INFINITY,
        2.0,
        f32::NEG_INFINITY,
        0.5,
        3.0,
    ];
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let header = [
        "NRRD0004",
        "type: float",
        "dimension: 3",
        "sizes: 2 2 2",
        "endian: little",
        "encoding: raw",
    ];
    let v = load(&attached(dir.path(), "nan.nrrd", &header, &bytes)).unwrap();
    assert_eq!(v.nonfinite(), 3);
    assert_eq!(v.range(), [-4.0, 3.0]);
}

#[test]
fn truncated_and_oversized_data() {
    let dir = tempfile::tempdir().unwrap();
    let header = u8_header("sizes: 2 2 2", "encoding: raw");
    let e = fails(
        &attached(dir.path(), "short.nrrd", &header, &[0; 7]),
        "short.nrrd",
    );
    assert!(
        matches!(
            e.problem,
            Problem::Truncated {
                expected: 8,
                found: 7
            }
        ),
        "{e}"
    );
    let e = fails(
        &attached(dir.path(), "long.nrrd", &header, &[0; 9]),
        "long.nrrd",
    );
    assert!(
        matches!(
            e.problem,
            Problem::SizeMismatch {
                expected: 8,
                found: 9
            }
        ),
        "{e}"
    );

    let header = u8_header("sizes: 2 2 2", "encoding: gzip");
    let e = fails(
        &attached(dir.path(), "shortgz.nrrd", &header, &gzip(&[0; 7])),
        "shortgz.nrrd",
    );
    assert!(matches!(e.problem, Problem::Truncated { .. }), "{e}");
    let e = fails(
        &attached(dir.path(), "longgz.nrrd", &header, &gzip(&[0; 9])),
        "longgz.nrrd",
    );
    assert!(matches!(e.problem, Problem::SizeMismatch { .. }), "{e}");
    // A gzip stream cut in the middle.
    let cut = gzip(&(0..=255).cycle().take(4096).collect::<Vec<u8>>());
    let header = u8_header("sizes: 16 16 16", "encoding: gzip");
    let e = fails(
        &attached(dir.path(), "cut.nrrd", &header, &cut[..cut.len() / 2]),
        "cut.nrrd",
    );
    assert!(
        matches!(
            e.problem,
            Problem::Decompress(_) | Problem::Truncated { .. }
        ),
        "{e}"
    );
    // Not gzip at all.
    fails(
        &attached(dir.path(), "notgz.nrrd", &header, &[7; 100]),
        "notgz.nrrd",
    );

    // Detached: the error names the data file.
    std::fs::write(dir.path().join("short.raw"), [0u8; 5]).unwrap();
    let nhdr = dir.path().join("short.nhdr");
    std::fs::write(
        &nhdr,
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: short.raw\n",
    )
    .unwrap();
    fails(&nhdr, "short.raw");
}

#[test]
fn huge_and_overflowing_dimensions_fail_fast() {
    let dir = tempfile::tempdir().unwrap();
    let header = u8_header("sizes: 4294967296 4294967296 4294967296", "encoding: raw");
    let path = attached(dir.path(), "huge.nrrd", &header, &[0; 16]);
    let start = Instant::now();
    let e = fails(&path, "huge.nrrd");
    assert!(matches!(e.problem, Problem::Dimensions { .. }), "{e}");
    // Without limits the count overflows 64 bits.
    let unlimited = Limits {
        max_voxels: u64::MAX,
        max_dim: u64::MAX,
    };
    let e = read(&path, &unlimited, &Progress::new()).unwrap_err();
    assert!(
        e.to_string().contains("overflows") && e.to_string().contains("huge.nrrd"),
        "{e}"
    );

    // Within the per-axis limit but over the voxel limit; gzip cannot back it either.
    let header = u8_header("sizes: 60000 60000 60000", "encoding: gzip");
    let path = attached(dir.path(), "big.nrrd", &header, &gzip(&[0; 16]));
    let e = fails(&path, "big.nrrd");
    assert!(matches!(e.problem, Problem::Dimensions { .. }), "{e}");
    // Under generous limits the tiny compressed stream still cannot back the claim.
    let e = read(&path, &unlimited, &Progress::new()).unwrap_err();
    assert!(e.to_string().contains("big.nrrd"), "{e}");
    let header = u8_header("sizes: 60000 60000 60000", "encoding: raw");
    let path = attached(dir.path(), "bigraw.nrrd", &header, &[0; 16]);
    let e = read(&path, &unlimited, &Progress::new()).unwrap_err();
    assert!(matches!(e.problem, Problem::Truncated { .. }), "{e}");
    assert!(start.elapsed().as_secs() < 5, "took {:?}", start.elapsed());

    let header = u8_header("sizes: 2 0 2", "encoding: raw");
    fails(
        &attached(dir.path(), "zero.nrrd", &header, &[]),
        "zero.nrrd",
    );
    let header = u8_header("sizes: 2 99999999999999999999999 2", "encoding: raw");
    fails(
        &attached(dir.path(), "toolong.nrrd", &header, &[]),
        "toolong.nrrd",
    );
}

#[test]
fn unsupported_type_encoding_and_dimension() {
    let dir = tempfile::tempdir().unwrap();
    let header = [
        "NRRD0004",
        "type: quaternion",
        "dimension: 3",
        "sizes: 1 1 1",
        "encoding: raw",
    ];
    let e = fails(
        &attached(dir.path(), "type.nrrd", &header, &[0]),
        "type.nrrd",
    );
    assert!(
        matches!(e.problem, Problem::Unsupported(_)) && e.to_string().contains("quaternion"),
        "{e}"
    );
    for encoding in ["bzip2", "hex", "zstd"] {
        let enc = format!("encoding: {encoding}");
        let e = fails(
            &attached(
                dir.path(),
                "enc.nrrd",
                &u8_header("sizes: 1 1 1", &enc),
                &[0],
            ),
            "enc.nrrd",
        );
        assert!(
            matches!(e.problem, Problem::Unsupported(_)) && e.to_string().contains(encoding),
            "{e}"
        );
    }
    let header = [
        "NRRD0004",
        "type: uchar",
        "dimension: 2",
        "sizes: 2 2",
        "encoding: raw",
    ];
    fails(
        &attached(dir.path(), "2d.nrrd", &header, &[0; 4]),
        "2d.nrrd",
    );
    // A 4th axis reads as channels only when the first or the last has 1 to 16 samples.
    let header = [
        "NRRD0004",
        "type: uchar",
        "dimension: 4",
        "sizes: 17 2 2 17",
        "encoding: raw",
    ];
    fails(
        &attached(dir.path(), "4d.nrrd", &header, &[0; 17 * 4 * 17]),
        "4d.nrrd",
    );
    let header = [
        "NRRD0004",
        "type: uchar",
        "dimension: 5",
        "sizes: 2 2 2 2 2",
        "encoding: raw",
    ];
    fails(
        &attached(dir.path(), "5d.nrrd", &header, &[0; 32]),
        "5d.nrrd",
    );
}

#[test]
fn a_leading_or_trailing_axis_of_few_samples_holds_channels() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..16).collect();
    let channels = |header: &[&str], name: &str| {
        voltf_core::io::nrrd::read_channels(
            &attached(dir.path(), name, header, &data),
            &Limits::default(),
            &Progress::new(),
        )
        .unwrap()
        .into_channels()
        .into_iter()
        .map(|v| v.data().clone())
        .collect::<Vec<_>>()
    };
    // Leading: a voxel's two channels side by side.
    let leading = [
        "NRRD0004",
        "type: uchar",
        "dimension: 4",
        "sizes: 2 2 2 2",
        "encoding: raw",
    ];
    assert_eq!(
        channels(&leading, "leading.nrrd"),
        [
            VoxelData::U8(vec![0, 2, 4, 6, 8, 10, 12, 14]),
            VoxelData::U8(vec![1, 3, 5, 7, 9, 11, 13, 15])
        ]
    );
    // Trailing (the first axis too long for channels): one volume after the other.
    let data: Vec<u8> = (0..68).map(|v| v as u8).collect();
    let trailing = [
        "NRRD0004",
        "type: uchar",
        "dimension: 4",
        "sizes: 17 2 1 2",
        "encoding: raw",
    ];
    let got = voltf_core::io::nrrd::read_channels(
        &attached(dir.path(), "trailing.nrrd", &trailing, &data),
        &Limits::default(),
        &Progress::new(),
    )
    .unwrap();
    assert_eq!(got.len(), 2);
    assert_eq!(got.channels()[1].data(), &VoxelData::U8((34..68).collect()));
    // A last axis of size 1 is a 3D volume's layout, however short the first; `kinds` names
    // the channel axis where the sizes alone would guess the first.
    let flat = [
        "NRRD0004",
        "type: uchar",
        "dimension: 4",
        "sizes: 8 2 1 1",
        "encoding: raw",
    ];
    let got = channels(&flat, "flat.nrrd");
    assert_eq!(got, [VoxelData::U8((0..16).collect())]);
    let marked = [
        "NRRD0004",
        "type: uchar",
        "dimension: 4",
        "sizes: 2 2 2 2",
        "kinds: domain domain domain vector",
        "encoding: raw",
    ];
    assert_eq!(
        channels(&marked, "marked.nrrd"),
        [
            VoxelData::U8((0..8).collect()),
            VoxelData::U8((8..16).collect())
        ]
    );
    // Channels the limits do not allow are refused before reading.
    let small = Limits {
        max_voxels: 10,
        ..Limits::default()
    };
    let err = voltf_core::io::nrrd::read_channels(
        &attached(
            dir.path(),
            "limited.nrrd",
            &leading,
            &(0..16).collect::<Vec<u8>>(),
        ),
        &small,
        &Progress::new(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("channels"), "{err}");
}

#[test]
fn malformed_headers() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &[&str])] = &[
        (
            "magic.nrrd",
            &[
                "NRRX0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "encoding: raw",
            ],
        ),
        (
            "noline.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "this line has no colon",
                "dimension: 3",
            ],
        ),
        (
            "notype.nrrd",
            &["NRRD0004", "dimension: 3", "sizes: 1 1 1", "encoding: raw"],
        ),
        (
            "nosizes.nrrd",
            &["NRRD0004", "type: uchar", "dimension: 3", "encoding: raw"],
        ),
        (
            "noenc.nrrd",
            &["NRRD0004", "type: uchar", "dimension: 3", "sizes: 1 1 1"],
        ),
        (
            "nodim.nrrd",
            &["NRRD0004", "type: uchar", "sizes: 1 1 1", "encoding: raw"],
        ),
        (
            "dimsizes.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1",
                "encoding: raw",
            ],
        ),
        (
            "badsize.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 x 1",
                "encoding: raw",
            ],
        ),
        (
            "negsize.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 -1 1",
                "encoding: raw",
            ],
        ),
        (
            "endian.nrrd",
            &[
                "NRRD0004",
                "type: short",
                "dimension: 3",
                "sizes: 1 1 1",
                "endian: middle",
                "encoding: raw",
            ],
        ),
        (
            "spacing.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "spacings: 1 0 1",
                "encoding: raw",
            ],
        ),
        (
            "spacings2.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "spacings: 1 1",
                "encoding: raw",
            ],
        ),
        (
            "dirs.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "space directions: (1,0,0) (0,1,0)",
                "encoding: raw",
            ],
        ),
        (
            "dirzero.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "space directions: (1,0,0) (0,0,0) (0,0,1)",
                "encoding: raw",
            ],
        ),
        (
            "dirsyntax.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "space directions: (1,0,0 (0,1,0) (0,0,1)",
                "encoding: raw",
            ],
        ),
        (
            "dir2.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "space directions: (1,0) (0,1) (0,0)",
                "encoding: raw",
            ],
        ),
        (
            "origin.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "space origin: 1 2 3",
                "encoding: raw",
            ],
        ),
        (
            "skip.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "byte skip: -5",
                "encoding: raw",
            ],
        ),
        (
            "space.nrrd",
            &[
                "NRRD0004",
                "type: uchar",
                "dimension: 3",
                "sizes: 1 1 1",
                "space: somewhere",
                "encoding: raw",
            ],
        ),
    ];
    for (name, header) in cases {
        let e = fails(&attached(dir.path(), name, header, &[0]), name);
        assert!(
            matches!(
                e.problem,
                Problem::Header(_) | Problem::Unsupported(_) | Problem::Dimensions { .. }
            ),
            "{name}: {e}"
        );
    }
    let e = fails(
        &attached(dir.path(), "noline.nrrd", cases[1].1, &[0]),
        "this line has no colon",
    );
    assert!(e.to_string().contains("line 3"), "{e}");

    let empty = dir.path().join("empty.nrrd");
    std::fs::write(&empty, b"").unwrap();
    fails(&empty, "empty.nrrd");
    // Binary garbage with no newline at all.
    let garbage = dir.path().join("garbage.nrrd");
    std::fs::write(&garbage, vec![0xFFu8; 3 << 20]).unwrap();
    fails(&garbage, "garbage.nrrd");
    let missing = dir.path().join("missing.nrrd");
    fails(&missing, "missing.nrrd");
}

#[test]
fn cancelled_load_stops() {
    let progress = Progress::new();
    progress.cancel();
    let e = read(Path::new(MRI_HEAD), &Limits::default(), &progress).unwrap_err();
    assert!(matches!(e.problem, Problem::Cancelled), "{e}");
}

/// Compares volumes, treating NaN voxels as equal to themselves.
fn assert_same(a: &Volume, b: &Volume) {
    assert_eq!(a.dims(), b.dims());
    assert_eq!(a.voxel_type(), b.voxel_type());
    assert_eq!(a.data().as_bytes(), b.data().as_bytes());
    assert_eq!(a.range(), b.range());
    assert_eq!(a.nonfinite(), b.nonfinite());
    for (x, y) in a.spacing().iter().zip(b.spacing()) {
        assert!(
            (x - y).abs() < 1e-12 * x.abs().max(1.0),
            "{:?} {:?}",
            a.spacing(),
            b.spacing()
        );
    }
    match (a.orientation(), b.orientation()) {
        (None, None) => {}
        (Some(p), Some(q)) => {
            assert_eq!(p.origin, q.origin);
            for (u, v) in p
                .directions
                .iter()
                .flatten()
                .zip(q.directions.iter().flatten())
            {
                assert!((u - v).abs() < 1e-12, "{p:?} {q:?}");
            }
        }
        (p, q) => panic!("orientation {p:?} vs {q:?}"),
    }
}

#[test]
fn round_trip_raw_and_gzip() {
    let dir = tempfile::tempdir().unwrap();
    let dims = [5, 4, 3];
    let n = 60;
    let volumes = [
        Volume::new(
            "u8",
            dims,
            [1.0, 2.0, 3.5],
            VoxelData::U8((0..n).map(|i| i as u8 * 4).collect()),
        )
        .unwrap(),
        Volume::new(
            "u16",
            dims,
            [0.1, 0.2, 0.3],
            VoxelData::U16((0..n).map(|i| i as u16 * 1000).collect()),
        )
        .unwrap(),
        Volume::new(
            "i16",
            dims,
            [1.0; 3],
            VoxelData::I16((0..n).map(|i| i as i16 * 500 - 15000).collect()),
        )
        .unwrap(),
        Volume::new(
            "f32",
            dims,
            [0.7, 1e-3, 12.0],
            VoxelData::F32(
                (0..n)
                    .map(|i| match i {
                        7 => f32::NAN,
                        8 => f32::INFINITY,
                        _ => i as f32 * 0.37 - 5.0,
                    })
                    .collect(),
            ),
        )
        .unwrap(),
        Volume::new(
            "oriented",
            dims,
            [0.5, 2.0, 3.0],
            VoxelData::I16((0..n).map(|i| -(i as i16)).collect()),
        )
        .unwrap()
        .with_orientation(Orientation {
            origin: [-12.25, 3.5, 100.0],
            directions: [[0.6, 0.8, 0.0], [-0.8, 0.6, 0.0], [0.0, 0.0, -1.0]],
            frame: None,
        }),
        Volume::new(
            "ras",
            [2, 3, 2],
            [1.0, 1.5, 2.0],
            VoxelData::U8((0..12).collect()),
        )
        .unwrap()
        .with_orientation(Orientation {
            origin: [1.0, 2.0, 3.0],
            directions: [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
            frame: Some(PatientFrame::Ras),
        }),
    ];
    for volume in &volumes {
        for encoding in [NrrdEncoding::Raw, NrrdEncoding::Gzip] {
            let path = dir
                .path()
                .join(format!("{}-{encoding:?}.nrrd", volume.name()));
            write(volume, &path, encoding).unwrap();
            let back = load(&path).unwrap();
            assert_same(volume, &back);
            assert_eq!(back.name(), path.file_name().unwrap().to_string_lossy());
            // Overwriting an existing file works too.
            write(volume, &path, encoding).unwrap();
            assert_same(volume, &load(&path).unwrap());
        }
    }
    // The real head survives a gzip round trip byte for byte.
    let head = load(Path::new(MRI_HEAD)).unwrap();
    let path = dir.path().join("head.nrrd");
    write(&head, &path, NrrdEncoding::Gzip).unwrap();
    assert_same(&head, &load(&path).unwrap());
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_none_or(|x| x != "nrrd"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn written_header_is_plain_nrrd() {
    let dir = tempfile::tempdir().unwrap();
    let volume = Volume::new("v", [2, 1, 1], [1.5, 1.0, 1.0], VoxelData::U16(vec![1, 2])).unwrap();
    let path = dir.path().join("v.nrrd");
    write(&volume, &path, NrrdEncoding::Raw).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    for line in [
        "type: uint16",
        "dimension: 3",
        "sizes: 2 1 1",
        "spacings: 1.5 1.0 1.0",
        "endian: little",
        "encoding: raw",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing `{line}` in {text}"
        );
    }
    assert!(bytes.ends_with(&[1, 0, 2, 0]));
}

#[test]
fn write_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let volume = Volume::new("v", [1, 1, 1], [1.0; 3], VoxelData::U8(vec![1])).unwrap();
    let path = dir.path().join("no-such-folder").join("out.nrrd");
    let e = write(&volume, &path, NrrdEncoding::Gzip).unwrap_err();
    assert!(e.to_string().contains("out.nrrd"), "{e}");
    assert_eq!(e.path, path);
}

#[test]
fn reader_is_reachable_through_load() {
    let options = voltf_core::io::LoadOptions::default();
    let v = voltf_core::io::load(MRI_HEAD, &options, &Progress::new()).unwrap();
    assert_eq!(
        v,
        read(Path::new(MRI_HEAD), &Limits::default(), &Progress::new()).unwrap()
    );
}

/// A raw file of several read chunks (8 MiB each, read in parallel at their offsets) after a
/// header of odd length: every voxel equals its bytes decoded here, big-endian.
#[test]
fn a_raw_file_of_several_chunks_reads_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let [nx, ny, nz] = [256usize, 256, 81];
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let values: Vec<u16> = (0..nx * ny * nz)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 48) as u16
        })
        .collect();
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    let sizes = format!("sizes: {nx} {ny} {nz}");
    let header = [
        "NRRD0004",
        "type: uint16",
        "dimension: 3",
        &sizes,
        "endian: big",
        "encoding: raw",
        "# an odd-length comment",
    ];
    let path = attached(dir.path(), "chunks.nrrd", &header, &data);
    let volume = load(&path).unwrap();
    let VoxelData::U16(got) = volume.data() else {
        panic!("not u16");
    };
    assert_eq!(got.len(), values.len());
    assert!(got == &values, "a voxel differs");
    // One byte short: truncated, named.
    let short = attached(dir.path(), "short.nrrd", &header, &data[..data.len() - 1]);
    let e = fails(&short, "short.nrrd");
    assert!(matches!(e.problem, Problem::Truncated { .. }), "{e}");
}
