//! Headerless raw volumes: explicit layouts, `.raw.json` sidecars (read, written, refused), and
//! size errors (each must name its file).

#![expect(
    clippy::float_cmp,
    reason = "decoded voxels, spacings and ranges must be bit-exact"
)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use voltf_core::io::raw::{RawSpec, read, read_sidecar, sidecar_path, write_sidecar};
use voltf_core::io::{Endian, LoadOptions, load_path};
use voltf_core::{Limits, Problem, Progress, VoxelData, VoxelType};

fn write(dir: &Path, name: &str, data: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, data).expect("write the test file");
    path
}

#[test]
fn new_has_the_documented_defaults() {
    let spec = RawSpec::new([4, 5, 6], VoxelType::U16);
    assert_eq!(
        spec,
        RawSpec {
            dims: [4, 5, 6],
            ty: VoxelType::U16,
            endian: Endian::Little,
            spacing: [1.0; 3],
            header_bytes: 0,
        }
    );
}

#[test]
fn reads_every_type_and_byte_order() {
    let dir = tempfile::tempdir().unwrap();
    let limits = Limits::default();
    let p = Progress::new();

    let path = write(dir.path(), "u8.raw", &[1, 2, 3, 4, 5, 6, 7, 8]);
    let v = read(&path, &RawSpec::new([2, 2, 2], VoxelType::U8), &limits, &p).unwrap();
    assert_eq!(v.data(), &VoxelData::U8(vec![1, 2, 3, 4, 5, 6, 7, 8]));
    assert_eq!(v.name(), "u8.raw");
    assert_eq!(v.value(1, 1, 1), 8.0);

    let path = write(dir.path(), "u16.raw", &[1, 2, 0, 3]);
    let mut spec = RawSpec::new([2, 1, 1], VoxelType::U16);
    assert_eq!(
        read(&path, &spec, &limits, &p).unwrap().data(),
        &VoxelData::U16(vec![0x0201, 0x0300])
    );
    spec.endian = Endian::Big;
    assert_eq!(
        read(&path, &spec, &limits, &p).unwrap().data(),
        &VoxelData::U16(vec![0x0102, 0x0003])
    );

    let values = [-1000i16, 3000];
    let be: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    let path = write(dir.path(), "i16.raw", &be);
    let mut spec = RawSpec::new([1, 2, 1], VoxelType::I16);
    spec.endian = Endian::Big;
    spec.spacing = [0.5, 0.5, 3.0];
    let v = read(&path, &spec, &limits, &p).unwrap();
    assert_eq!(v.data(), &VoxelData::I16(values.to_vec()));
    assert_eq!(v.spacing(), [0.5, 0.5, 3.0]);

    let floats = [1.5f32, f32::NAN, -7.0, 2.0];
    let mut bytes = b"HEADER".to_vec();
    bytes.extend(floats.iter().flat_map(|v| v.to_le_bytes()));
    let path = write(dir.path(), "f32.raw", &bytes);
    let mut spec = RawSpec::new([2, 2, 1], VoxelType::F32);
    spec.header_bytes = 6;
    let v = read(&path, &spec, &limits, &p).unwrap();
    assert_eq!(v.nonfinite(), 1);
    assert_eq!(v.range(), [-7.0, 2.0]);
}

#[test]
fn size_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let limits = Limits::default();
    let p = Progress::new();
    let spec = RawSpec::new([2, 2, 2], VoxelType::U16);
    let check = |name: &str, len: usize, spec: &RawSpec| {
        let path = write(dir.path(), name, &vec![0; len]);
        let e = read(&path, spec, &limits, &p).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
        e
    };
    let e = check("short.raw", 15, &spec);
    assert!(
        matches!(
            e.problem,
            Problem::Truncated {
                expected: 16,
                found: 15
            }
        ),
        "{e}"
    );
    let e = check("long.raw", 17, &spec);
    assert!(
        matches!(
            e.problem,
            Problem::SizeMismatch {
                expected: 16,
                found: 17
            }
        ),
        "{e}"
    );
    let mut skip = spec.clone();
    skip.header_bytes = 100;
    let e = check("skip.raw", 16, &skip);
    assert!(matches!(e.problem, Problem::Truncated { .. }), "{e}");

    let start = Instant::now();
    let e = check(
        "huge.raw",
        4,
        &RawSpec::new([1 << 32, 1 << 32, 1 << 32], VoxelType::F32),
    );
    assert!(matches!(e.problem, Problem::Dimensions { .. }), "{e}");
    let e = check(
        "big.raw",
        4,
        &RawSpec::new([60_000, 60_000, 60_000], VoxelType::U8),
    );
    assert!(matches!(e.problem, Problem::Dimensions { .. }), "{e}");
    let unlimited = Limits {
        max_voxels: u64::MAX,
        max_dim: u64::MAX,
    };
    let path = dir.path().join("huge.raw");
    let e = read(
        &path,
        &RawSpec::new([1 << 32, 1 << 32, 1 << 32], VoxelType::F32),
        &unlimited,
        &p,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("overflows") && e.to_string().contains("huge.raw"),
        "{e}"
    );
    let e = read(
        &path,
        &RawSpec::new([60_000, 60_000, 60_000], VoxelType::U8),
        &unlimited,
        &p,
    )
    .unwrap_err();
    assert!(matches!(e.problem, Problem::Truncated { .. }), "{e}");
    assert!(start.elapsed().as_secs() < 5);

    let mut bad = spec.clone();
    bad.spacing = [1.0, 0.0, 1.0];
    check("spacing.raw", 16, &bad);
    let missing = dir.path().join("missing.raw");
    let e = read(&missing, &spec, &limits, &p).unwrap_err();
    assert!(e.to_string().contains("missing.raw"), "{e}");
}

#[test]
fn sidecar_full_and_minimal() {
    let dir = tempfile::tempdir().unwrap();
    let raw = write(dir.path(), "head.raw", &[0; 24]);
    assert_eq!(sidecar_path(&raw), dir.path().join("head.raw.json"));
    std::fs::write(
        dir.path().join("head.raw.json"),
        r#"{"dims":[2,3,2],"type":"u16","endian":"big","spacing":[0.5,1,2],"header_bytes":0}"#,
    )
    .unwrap();
    let spec = read_sidecar(&raw).unwrap();
    assert_eq!(
        spec,
        RawSpec {
            dims: [2, 3, 2],
            ty: VoxelType::U16,
            endian: Endian::Big,
            spacing: [0.5, 1.0, 2.0],
            header_bytes: 0,
        }
    );
    std::fs::write(
        dir.path().join("head.raw.json"),
        r#" { "type": "i16", "dims": [3, 2, 2] } "#,
    )
    .unwrap();
    assert_eq!(
        read_sidecar(&raw).unwrap(),
        RawSpec::new([3, 2, 2], VoxelType::I16)
    );

    // `load_path` picks the sidecar up for a `.raw` file.
    let v = load_path(&raw, &LoadOptions::default(), &Progress::new()).unwrap();
    assert_eq!(v.dims(), [3, 2, 2]);
    assert_eq!(v.voxel_type(), VoxelType::I16);
}

#[test]
fn sidecar_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..16).collect();
    let raw = write(dir.path(), "v.raw", &[&[9u8; 3][..], &data].concat());
    let spec = RawSpec {
        dims: [2, 2, 2],
        ty: VoxelType::U16,
        endian: Endian::Big,
        spacing: [0.25, 1.5, 3.0],
        header_bytes: 3,
    };
    let sidecar = write_sidecar(&spec, &raw).unwrap();
    assert_eq!(sidecar, dir.path().join("v.raw.json"));
    assert_eq!(read_sidecar(&raw).unwrap(), spec);
    let v = load_path(&raw, &LoadOptions::default(), &Progress::new()).unwrap();
    let expected: Vec<u16> = data
        .chunks(2)
        .map(|c| u16::from_be_bytes([c[0], c[1]]))
        .collect();
    assert_eq!(v.data(), &VoxelData::U16(expected));
    assert_eq!(v.spacing(), [0.25, 1.5, 3.0]);

    let e = write_sidecar(&spec, &dir.path().join("nowhere/x.raw")).unwrap_err();
    assert!(e.to_string().contains("x.raw.json"), "{e}");
}

#[test]
fn bad_sidecars_name_the_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let raw = write(dir.path(), "b.raw", &[0; 8]);
    let e = read_sidecar(&raw).unwrap_err();
    assert!(e.to_string().contains("b.raw.json"), "missing sidecar: {e}");
    for (json, what) in [
        (
            r#"{"dims":[2,2,2],"type":"u8","colour":"red"}"#,
            "unknown field",
        ),
        (r#"{"dims":[2,2],"type":"u8"}"#, "two dims"),
        (r#"{"dims":[2,2,2]}"#, "no type"),
        (r#"{"dims":[2,2,2],"type":"u32"}"#, "bad type"),
        (
            r#"{"dims":[2,2,2],"type":"u8","endian":"middle"}"#,
            "bad endian",
        ),
        (
            r#"{"dims":[2,2,2],"type":"u8","spacing":[1,0,1]}"#,
            "zero spacing",
        ),
        (r#"{"dims":[2,-2,2],"type":"u8"}"#, "negative dim"),
        (
            r#"{"dims":[2,2,2],"type":"u8","header_bytes":-1}"#,
            "negative header",
        ),
        (r#"{"dims":[2,2,2],"type":"u8""#, "truncated JSON"),
        ("", "empty"),
    ] {
        std::fs::write(dir.path().join("b.raw.json"), json).unwrap();
        let e = read_sidecar(&raw).unwrap_err();
        assert!(e.to_string().contains("b.raw.json"), "{what}: {e}");
    }
    std::fs::write(dir.path().join("b.raw.json"), vec![b' '; 100_000]).unwrap();
    let e = read_sidecar(&raw).unwrap_err();
    assert!(e.to_string().contains("b.raw.json"), "{e}");
    // Without a sidecar, loading a .raw file fails naming the sidecar it wanted.
    std::fs::remove_file(dir.path().join("b.raw.json")).unwrap();
    let e = load_path(&raw, &LoadOptions::default(), &Progress::new()).unwrap_err();
    assert!(e.to_string().contains("b.raw.json"), "{e}");
}
