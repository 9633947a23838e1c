//! The TIFF reader on files tifffile wrote (`tests/data/formats/make_formats.py`): every voxel
//! against the formula the script wrote, the spacing from ImageJ metadata, a sidecar or the
//! caller, natural slice order, and hostile cuts of a real file.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and the formulas are exact in the stored types"
)]

use std::path::{Path, PathBuf};

use voltf_core::io::{LoadOptions, load_path};
use voltf_core::{Progress, Volume};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/formats")
        .join(name)
}

fn load(path: &Path) -> Volume {
    load_path(path, &LoadOptions::default(), &Progress::new()).unwrap()
}

fn assert_voxels(volume: &Volume, formula: impl Fn(usize, usize, usize) -> f64) {
    let [nx, ny, nz] = volume.dims();
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                assert_eq!(
                    volume.value(x, y, z),
                    formula(x, y, z),
                    "voxel ({x}, {y}, {z}) of {}",
                    volume.name()
                );
            }
        }
    }
}

#[test]
fn multipage_u16_with_imagej_spacing() {
    let volume = load(&data("stack-u16-imagej.tif"));
    assert_eq!(volume.dims(), [11, 9, 7]);
    assert_eq!(volume.voxel_type(), voltf_core::VoxelType::U16);
    assert_eq!(volume.spacing(), [0.5, 0.5, 2.0]);
    assert_voxels(&volume, |x, y, z| (100 * z + 10 * y + x) as f64);
}

#[test]
fn multipage_f32_deflate() {
    let volume = load(&data("stack-f32-deflate.tif"));
    assert_eq!(volume.dims(), [8, 6, 5]);
    assert_eq!(volume.voxel_type(), voltf_core::VoxelType::F32);
    assert_eq!(volume.spacing(), [1.0; 3]);
    assert_voxels(&volume, |x, y, z| {
        f64::from((x as f32) - 2.5 * (y as f32) + 0.25 * (z as f32))
    });
}

#[test]
fn multipage_i16_tiled() {
    let volume = load(&data("stack-i16-tiled.tif"));
    assert_eq!(volume.dims(), [40, 24, 3]);
    assert_eq!(volume.voxel_type(), voltf_core::VoxelType::I16);
    assert_voxels(&volume, |x, y, z| (x * y) as f64 - 300.0 - 50.0 * z as f64);
}

#[test]
fn a_folder_of_slices_in_natural_order_with_a_sidecar_spacing() {
    let volume = load(&data("slices-u8"));
    assert_eq!(volume.dims(), [6, 5, 12]);
    assert_eq!(volume.voxel_type(), voltf_core::VoxelType::U8);
    assert_eq!(volume.spacing(), [0.8, 0.8, 3.0]);
    // slice_10.tif is z = 9, after slice_9.tif: natural order, not byte order.
    assert_voxels(&volume, |x, y, z| (20 * z + 3 * x + y) as f64);
}

#[test]
fn the_callers_spacing_wins_over_file_and_sidecar() {
    let options = LoadOptions {
        spacing: Some([0.25, 0.5, 4.0]),
        ..LoadOptions::default()
    };
    for name in ["stack-u16-imagej.tif", "slices-u8"] {
        let volume = load_path(&data(name), &options, &Progress::new()).unwrap();
        assert_eq!(volume.spacing(), [0.25, 0.5, 4.0], "{name}");
    }
    let bad = LoadOptions {
        spacing: Some([1.0, 0.0, 1.0]),
        ..LoadOptions::default()
    };
    let err = load_path(&data("stack-f32-deflate.tif"), &bad, &Progress::new()).unwrap_err();
    assert!(err.to_string().contains("stack-f32-deflate.tif"), "{err}");
}

/// `bytes` (a little-endian TIFF) with the LONG value of each of `tags` in the first IFD set
/// to `value`.
fn with_tags(bytes: &[u8], tags: &[u16], value: u32) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let ifd = u32::from_le_bytes(out[4..8].try_into().unwrap()) as usize;
    let entries = u16::from_le_bytes(out[ifd..ifd + 2].try_into().unwrap()) as usize;
    for e in 0..entries {
        let at = ifd + 2 + 12 * e;
        let tag = u16::from_le_bytes(out[at..at + 2].try_into().unwrap());
        if tags.contains(&tag) {
            out[at + 8..at + 12].copy_from_slice(&value.to_le_bytes());
        }
    }
    out
}

#[test]
fn cut_and_corrupted_files_give_one_line_errors_naming_the_file() {
    let bytes = std::fs::read(data("stack-u16-imagej.tif")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut cases: Vec<(String, Vec<u8>)> = [8, 100, bytes.len() / 2, bytes.len() - 200]
        .into_iter()
        .map(|n| (format!("cut at {n}"), bytes[..n].to_vec()))
        .collect();
    // The first IFD offset pointing far past the end.
    let mut far = bytes.clone();
    far[4..8].copy_from_slice(&0x7fff_fff0_u32.to_le_bytes());
    cases.push(("IFD past the end".into(), far));
    // Width and height tags claiming 60000 × 60000 (a 7 GB page in a 3 kB file).
    cases.push(("60000² page".into(), with_tags(&bytes, &[256, 257], 60_000)));
    // One page claiming 40000 × 40000 (within the voxel limit, 3.2 GB as u16) in a 3 kB file:
    // refused before the decoder allocates (the file cannot back it). Rows per strip (278)
    // too, so that the one strip stays consistent.
    let backed = with_tags(&bytes, &[256, 257, 278], 40_000);
    // As a folder's slice (the same check applies to every page of a multi-page file).
    let slices = dir.path().join("slices");
    std::fs::create_dir(&slices).unwrap();
    std::fs::write(slices.join("hostile.tif"), &backed).unwrap();
    let err = load_path(&slices, &LoadOptions::default(), &Progress::new()).unwrap_err();
    assert!(err.to_string().contains("hostile.tif"), "{err}");
    assert!(err.to_string().contains("truncated"), "{err}");
    for (what, content) in cases {
        let path = dir.path().join("hostile.tif");
        std::fs::write(&path, &content).unwrap();
        let Err(err) = load_path(&path, &LoadOptions::default(), &Progress::new()) else {
            panic!("{what}: read without an error");
        };
        let message = err.to_string();
        assert!(message.contains("hostile.tif"), "{what}: {message}");
        assert!(!message.contains('\n'), "{what}: {message}");
    }
}
