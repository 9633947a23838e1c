//! `MetaImage` reader: `.mha` and `.mhd` files of every element type, both byte orders, zlib
//! compression, header skips, orientation, and bad inputs (each error must name its file).

#![expect(
    clippy::float_cmp,
    reason = "decoded voxels, spacings and ranges must be bit-exact"
)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use voltf_core::io::metaimage::read;
use voltf_core::{
    Limits, LoadError, Orientation, PatientFrame, Problem, Progress, Volume, VoxelData, VoxelType,
};

fn load(path: &Path) -> Result<Volume, LoadError> {
    read(path, &Limits::default(), &Progress::new())
}

/// Writes `lines` (joined with `\n`, each ending with one) and then `data` to `dir/name`.
fn mha(dir: &Path, name: &str, lines: &[&str], data: &[u8]) -> PathBuf {
    let path = dir.join(name);
    let mut bytes = Vec::new();
    for line in lines {
        bytes.extend_from_slice(line.as_bytes());
        bytes.push(b'\n');
    }
    bytes.extend_from_slice(data);
    std::fs::write(&path, bytes).expect("write the test file");
    path
}

fn zlib(data: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(data).expect("zlib into memory");
    enc.finish().expect("zlib into memory")
}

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

const U8_2X2X2: &[&str] = &[
    "ObjectType = Image",
    "NDims = 3",
    "DimSize = 2 2 2",
    "ElementType = MET_UCHAR",
    "ElementDataFile = LOCAL",
];

#[test]
fn local_raw_u8() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..8).collect();
    let path = mha(dir.path(), "a.mha", U8_2X2X2, &data);
    let v = load(&path).unwrap();
    assert_eq!(v.dims(), [2, 2, 2]);
    assert_eq!(v.data(), &VoxelData::U8(data));
    assert_eq!(v.spacing(), [1.0; 3]);
    assert!(v.orientation().is_none());
    assert_eq!(v.name(), "a.mha");
}

#[test]
fn every_element_type_and_byte_order() {
    let dir = tempfile::tempdir().unwrap();
    let values = [-3.0f64, 0.0, 7.0, 120.0];
    // (name, bytes, signed, float, stored as)
    let cases = [
        ("MET_CHAR", 1, true, false, VoxelType::I16),
        ("MET_UCHAR", 1, false, false, VoxelType::U8),
        ("MET_SHORT", 2, true, false, VoxelType::I16),
        ("MET_USHORT", 2, false, false, VoxelType::U16),
        ("MET_INT", 4, true, false, VoxelType::F32),
        ("MET_UINT", 4, false, false, VoxelType::F32),
        ("MET_LONG", 4, true, false, VoxelType::F32),
        ("MET_ULONG", 4, false, false, VoxelType::F32),
        ("MET_LONG_LONG", 8, true, false, VoxelType::F32),
        ("MET_ULONG_LONG", 8, false, false, VoxelType::F32),
        ("MET_FLOAT", 4, true, true, VoxelType::F32),
        ("MET_DOUBLE", 8, true, true, VoxelType::F32),
    ];
    for (name, size, signed, float, stored) in cases {
        let vals: Vec<f64> = values
            .iter()
            .map(|&v| if signed { v } else { v.abs() })
            .collect();
        for (msb_key, msb) in [
            ("BinaryDataByteOrderMSB", false),
            ("BinaryDataByteOrderMSB", true),
            ("ElementByteOrderMSB", true),
        ] {
            let mut bytes = Vec::new();
            for &v in &vals {
                let le: Vec<u8> = match (size, float) {
                    (4, true) => (v as f32).to_le_bytes().to_vec(),
                    (8, true) => v.to_le_bytes().to_vec(),
                    _ => (v as i64).to_le_bytes()[..size].to_vec(),
                };
                if msb {
                    bytes.extend(le.iter().rev());
                } else {
                    bytes.extend(le);
                }
            }
            let ty = format!("ElementType = {name}");
            let order = format!("{msb_key} = {}", if msb { "True" } else { "False" });
            for compressed in [false, true] {
                let (flag, data) = if compressed {
                    ("CompressedData = True", zlib(&bytes))
                } else {
                    ("CompressedData = False", bytes.clone())
                };
                let lines = [
                    "NDims = 3",
                    "DimSize = 2 2 1",
                    &ty,
                    &order,
                    flag,
                    "ElementDataFile = LOCAL",
                ];
                let path = mha(dir.path(), "t.mha", &lines, &data);
                let v = load(&path).unwrap_or_else(|e| panic!("{name} {order}: {e}"));
                let got: Vec<f64> = (0..4).map(|i| v.data().value_f64(i)).collect();
                assert_eq!(got, vals, "{name} {order} compressed={compressed}");
                assert_eq!(v.voxel_type(), stored, "{name}");
            }
        }
    }
}

#[test]
fn mhd_with_separate_data_file() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<i16> = vec![-1000, -1, 0, 1, 2, 3, 400, 32767];
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    std::fs::create_dir(dir.path().join("data")).unwrap();
    std::fs::write(dir.path().join("data/ct.raw"), &bytes).unwrap();
    let lines = [
        "ObjectType = Image",
        "NDims = 3",
        "BinaryData = True",
        "BinaryDataByteOrderMSB = True",
        "DimSize = 2 2 2",
        "ElementSpacing = 0.5 0.75 2.5",
        "ElementType = MET_SHORT",
        "ElementDataFile = data/ct.raw",
    ];
    let header = mha(dir.path(), "ct.mhd", &lines, &[]);
    let v = load(&header).unwrap();
    assert_eq!(v.data(), &VoxelData::I16(values.clone()));
    assert_eq!(v.spacing(), [0.5, 0.75, 2.5]);
    assert_eq!(v.name(), "ct.mhd");

    // A zlib-compressed separate data file.
    std::fs::write(dir.path().join("ct.zraw"), zlib(&bytes)).unwrap();
    let mut lines = lines.to_vec();
    lines.insert(1, "CompressedData = True");
    *lines.last_mut().unwrap() = "ElementDataFile = ct.zraw";
    let header = mha(dir.path(), "z.mhd", &lines, &[]);
    assert_eq!(load(&header).unwrap().data(), &VoxelData::I16(values));

    // The data file is missing: the error names it.
    *lines.last_mut().unwrap() = "ElementDataFile = gone.zraw";
    let header = mha(dir.path(), "gone.mhd", &lines, &[]);
    let e = fails(&header, "gone.mhd");
    assert!(e.to_string().contains("gone.zraw"), "{e}");
}

#[test]
fn compressed_with_and_without_size() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..64).map(|i| (i * 3) as u8).collect();
    let z = zlib(&data);
    let size = format!("CompressedDataSize = {}", z.len());
    for lines in [
        vec![
            "NDims = 3",
            "DimSize = 4 4 4",
            "ElementType = MET_UCHAR",
            "CompressedData = True",
            &size,
            "ElementDataFile = LOCAL",
        ],
        vec![
            "NDims = 3",
            "DimSize = 4 4 4",
            "ElementType = MET_UCHAR",
            "CompressedData = True",
            "ElementDataFile = LOCAL",
        ],
    ] {
        let path = mha(dir.path(), "c.mha", &lines, &z);
        assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(data.clone()));
    }
    // Bad compressed inputs.
    let base = [
        "NDims = 3",
        "DimSize = 4 4 4",
        "ElementType = MET_UCHAR",
        "CompressedData = True",
        "ElementDataFile = LOCAL",
    ];
    let e = fails(
        &mha(dir.path(), "short.mha", &base, &zlib(&data[..60])),
        "short.mha",
    );
    assert!(matches!(e.problem, Problem::Truncated { .. }), "{e}");
    let mut more = data.clone();
    more.push(1);
    let e = fails(
        &mha(dir.path(), "long.mha", &base, &zlib(&more)),
        "long.mha",
    );
    assert!(matches!(e.problem, Problem::SizeMismatch { .. }), "{e}");
    let e = fails(
        &mha(dir.path(), "cut.mha", &base, &z[..z.len() - 6]),
        "cut.mha",
    );
    assert!(
        matches!(
            e.problem,
            Problem::Truncated { .. } | Problem::Decompress(_)
        ),
        "{e}"
    );
    fails(&mha(dir.path(), "notz.mha", &base, &[0x55; 40]), "notz.mha");
    let mut trailing = z.clone();
    trailing.extend_from_slice(b"junk");
    fails(
        &mha(dir.path(), "trailing.mha", &base, &trailing),
        "trailing.mha",
    );
    // CompressedDataSize disagreeing with what follows.
    let wrong = format!("CompressedDataSize = {}", z.len() + 10);
    let lines = [
        "NDims = 3",
        "DimSize = 4 4 4",
        "ElementType = MET_UCHAR",
        "CompressedData = True",
        &wrong,
        "ElementDataFile = LOCAL",
    ];
    fails(&mha(dir.path(), "size.mha", &lines, &z), "size.mha");
    // gzip is not what MetaImage stores.
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(&data).unwrap();
    fails(
        &mha(dir.path(), "gzip.mha", &base, &gz.finish().unwrap()),
        "gzip.mha",
    );
}

#[test]
fn orientation_spacing_and_case_insensitive_keys() {
    let dir = tempfile::tempdir().unwrap();
    let lines = [
        "objecttype = Image",
        "ndims=3",
        "dimsize = 2 2 2",
        "Offset = -10 20.5 3",
        "TransformMatrix = 0 1 0 -1 0 0 0 0 2",
        "CenterOfRotation = 0 0 0",
        "AnatomicalOrientation = RAI",
        "ElementSize = 3 3 3",
        "elementtype = MET_UCHAR",
        "elementdatafile = local",
    ];
    let v = load(&mha(dir.path(), "o.mha", &lines, &[0; 8])).unwrap();
    assert_eq!(v.spacing(), [3.0; 3], "ElementSize is the fallback spacing");
    assert_eq!(
        v.orientation(),
        Some(&Orientation {
            origin: [-10.0, 20.5, 3.0],
            directions: [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            frame: Some(PatientFrame::Lps),
        })
    );
    for key in ["Position", "Origin"] {
        let origin = format!("{key} = 1 2 3");
        let lines = [
            "NDims = 3",
            "DimSize = 2 2 2",
            &origin,
            "ElementSpacing = 1 2 3",
            "ElementSize = 9 9 9",
            "ElementType = MET_UCHAR",
            "ElementDataFile = LOCAL",
        ];
        let v = load(&mha(dir.path(), "p.mha", &lines, &[0; 8])).unwrap();
        assert_eq!(v.orientation().unwrap().origin, [1.0, 2.0, 3.0]);
        assert_eq!(
            v.orientation().unwrap().directions,
            Orientation::default().directions
        );
        assert_eq!(
            v.spacing(),
            [1.0, 2.0, 3.0],
            "ElementSpacing wins over ElementSize"
        );
    }
    for key in ["Orientation", "Rotation"] {
        let m = format!("{key} = 1 0 0 0 0 1 0 1 0");
        let lines = [
            "NDims = 3",
            "DimSize = 2 2 2",
            &m,
            "ElementType = MET_UCHAR",
            "ElementDataFile = LOCAL",
        ];
        let v = load(&mha(dir.path(), "r.mha", &lines, &[0; 8])).unwrap();
        assert_eq!(
            v.orientation().unwrap().directions,
            [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
        );
    }
}

#[test]
fn header_size_skips_and_data_at_the_end() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (1..=8).collect();
    let mut padded = vec![0xEE; 12];
    padded.extend(&data);
    for skip in ["HeaderSize = 12", "HeaderSize = -1"] {
        let lines = [
            "NDims = 3",
            "DimSize = 2 2 2",
            skip,
            "ElementType = MET_UCHAR",
            "ElementDataFile = LOCAL",
        ];
        let v = load(&mha(dir.path(), "h.mha", &lines, &padded)).unwrap();
        assert_eq!(v.data(), &VoxelData::U8(data.clone()), "{skip}");
    }
    // HeaderSize in a separate data file.
    std::fs::write(dir.path().join("pad.raw"), &padded).unwrap();
    let lines = [
        "NDims = 3",
        "DimSize = 2 2 2",
        "HeaderSize = 12",
        "ElementType = MET_UCHAR",
        "ElementDataFile = pad.raw",
    ];
    let v = load(&mha(dir.path(), "h.mhd", &lines, &[])).unwrap();
    assert_eq!(v.data(), &VoxelData::U8(data));
    let lines = [
        "NDims = 3",
        "DimSize = 2 2 2",
        "HeaderSize = 100",
        "ElementType = MET_UCHAR",
        "ElementDataFile = LOCAL",
    ];
    fails(&mha(dir.path(), "past.mha", &lines, &padded), "past.mha");
}

#[test]
fn four_dims_with_one_time_point_and_ascii_data() {
    let dir = tempfile::tempdir().unwrap();
    let lines = [
        "NDims = 4",
        "DimSize = 2 1 1 1",
        "ElementSpacing = 1 1 1 1",
        "ElementType = MET_USHORT",
        "ElementDataFile = LOCAL",
    ];
    let v = load(&mha(dir.path(), "4d.mha", &lines, &[1, 0, 2, 0])).unwrap();
    assert_eq!(v.data(), &VoxelData::U16(vec![1, 2]));

    let lines = [
        "NDims = 3",
        "DimSize = 3 1 1",
        "BinaryData = False",
        "ElementType = MET_FLOAT",
        "ElementDataFile = LOCAL",
    ];
    let v = load(&mha(dir.path(), "ascii.mha", &lines, b"1.5 nan -2\n")).unwrap();
    assert_eq!(v.nonfinite(), 1);
    assert_eq!(v.range(), [-2.0, 1.5]);
}

#[test]
fn nan_floats_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let values = [f32::NAN, 1.0, 2.0, f32::NEG_INFINITY, 8.0, -1.0, 0.0, 0.0];
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let lines = [
        "NDims = 3",
        "DimSize = 2 2 2",
        "ElementType = MET_FLOAT",
        "ElementDataFile = LOCAL",
    ];
    let v = load(&mha(dir.path(), "nan.mha", &lines, &bytes)).unwrap();
    assert_eq!(v.nonfinite(), 2);
    assert_eq!(v.range(), [-1.0, 8.0]);
}

#[test]
fn truncated_extra_and_huge() {
    let dir = tempfile::tempdir().unwrap();
    let e = fails(
        &mha(dir.path(), "short.mha", U8_2X2X2, &[0; 7]),
        "short.mha",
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
    let e = fails(&mha(dir.path(), "long.mha", U8_2X2X2, &[0; 9]), "long.mha");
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

    std::fs::write(dir.path().join("short.raw"), [0u8; 3]).unwrap();
    let lines = [
        "NDims = 3",
        "DimSize = 2 2 2",
        "ElementType = MET_UCHAR",
        "ElementDataFile = short.raw",
    ];
    fails(&mha(dir.path(), "short.mhd", &lines, &[]), "short.raw");

    let start = Instant::now();
    let lines = [
        "NDims = 3",
        "DimSize = 4294967296 4294967296 4294967296",
        "ElementType = MET_DOUBLE",
        "ElementDataFile = LOCAL",
    ];
    let e = fails(&mha(dir.path(), "huge.mha", &lines, &[0; 16]), "huge.mha");
    assert!(matches!(e.problem, Problem::Dimensions { .. }), "{e}");
    let unlimited = Limits {
        max_voxels: u64::MAX,
        max_dim: u64::MAX,
    };
    let path = dir.path().join("huge.mha");
    let e = read(&path, &unlimited, &Progress::new()).unwrap_err();
    assert!(
        e.to_string().contains("overflows") && e.to_string().contains("huge.mha"),
        "{e}"
    );
    let lines = [
        "NDims = 3",
        "DimSize = 50000 50000 50000",
        "ElementType = MET_UCHAR",
        "CompressedData = True",
        "ElementDataFile = LOCAL",
    ];
    let path = mha(dir.path(), "big.mha", &lines, &zlib(&[0; 8]));
    let e = fails(&path, "big.mha");
    assert!(matches!(e.problem, Problem::Dimensions { .. }), "{e}");
    let e = read(&path, &unlimited, &Progress::new()).unwrap_err();
    assert!(e.to_string().contains("big.mha"), "{e}");
    assert!(start.elapsed().as_secs() < 5);
}

#[test]
fn channels_side_by_side_read_as_channels() {
    let dir = tempfile::tempdir().unwrap();
    let path = mha(
        dir.path(),
        "two.mha",
        &[
            "NDims = 3",
            "DimSize = 3 1 1",
            "ElementNumberOfChannels = 2",
            "ElementType = MET_UCHAR",
            "ElementDataFile = LOCAL",
        ],
        &[1, 10, 2, 20, 3, 30],
    );
    let image =
        voltf_core::io::metaimage::read_channels(&path, &Limits::default(), &Progress::new())
            .unwrap();
    let data: Vec<&VoxelData> = image.channels().iter().map(Volume::data).collect();
    assert_eq!(
        data,
        [
            &VoxelData::U8(vec![1, 2, 3]),
            &VoxelData::U8(vec![10, 20, 30])
        ]
    );
    assert_eq!(load(&path).unwrap().data(), &VoxelData::U8(vec![1, 2, 3]));
    // Five bytes for two channels of three voxels: truncated.
    let short = mha(
        dir.path(),
        "short.mha",
        &[
            "NDims = 3",
            "DimSize = 3 1 1",
            "ElementNumberOfChannels = 2",
            "ElementType = MET_UCHAR",
            "ElementDataFile = LOCAL",
        ],
        &[1, 10, 2, 20, 3],
    );
    assert!(load(&short).is_err());
}

#[test]
fn unsupported_and_malformed() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &[&str], bool)] = &[
        // (name, lines, unsupported)
        (
            "type.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "ElementType = MET_COMPLEX",
                "ElementDataFile = LOCAL",
            ],
            true,
        ),
        (
            "channels.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "ElementNumberOfChannels = 17",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            true,
        ),
        (
            "2d.mha",
            &[
                "NDims = 2",
                "DimSize = 1 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            true,
        ),
        (
            "list.mhd",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LIST",
            ],
            true,
        ),
        (
            "pattern.mhd",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = slice%03d.raw 1 10 1",
            ],
            true,
        ),
        (
            "noline.mha",
            &[
                "NDims = 3",
                "this has no equals sign",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "nodims.mha",
            &[
                "NDims = 3",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "notype.mha",
            &["NDims = 3", "DimSize = 1 1 1", "ElementDataFile = LOCAL"],
            false,
        ),
        (
            "ndims.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "nodata.mha",
            &["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR"],
            false,
        ),
        (
            "bool.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "BinaryDataByteOrderMSB = maybe",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "dimsize.mha",
            &[
                "NDims = 3",
                "DimSize = 1 one 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "spacing.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "ElementSpacing = 1 -1 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "spacing2.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "ElementSpacing = 1 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "matrix.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "TransformMatrix = 1 0 0 0 1 0",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "matrix0.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "TransformMatrix = 1 0 0 0 0 0 0 0 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "offset.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "Offset = 1 2",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "hsize.mha",
            &[
                "NDims = 3",
                "DimSize = 1 1 1",
                "HeaderSize = -3",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
        (
            "zero.mha",
            &[
                "NDims = 3",
                "DimSize = 1 0 1",
                "ElementType = MET_UCHAR",
                "ElementDataFile = LOCAL",
            ],
            false,
        ),
    ];
    for &(name, lines, unsupported) in cases {
        let e = fails(&mha(dir.path(), name, lines, &[0]), name);
        assert_eq!(
            matches!(e.problem, Problem::Unsupported(_)),
            unsupported,
            "{name}: {e}"
        );
    }
    let e = fails(
        &mha(dir.path(), "noline.mha", cases[5].1, &[0]),
        "no equals sign",
    );
    assert!(e.to_string().contains("line 2"), "{e}");
    let empty = dir.path().join("empty.mha");
    std::fs::write(&empty, b"").unwrap();
    fails(&empty, "empty.mha");
    fails(&dir.path().join("missing.mha"), "missing.mha");
}
