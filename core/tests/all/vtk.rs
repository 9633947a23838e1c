//! The VTK image data readers on files VTK 9.7.2 wrote (`tests/data/formats/make_formats.py`):
//! every voxel against the formula the script wrote, spacing, origin and direction, in each
//! data mode (ascii, inline binary, appended raw and base64; zlib blocks; UInt32 and UInt64
//! headers) and the legacy writer's ASCII and BINARY forms; cut files give one-line errors.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and the formulas are exact in the stored types"
)]

use std::path::{Path, PathBuf};

use voltf_core::io::{LoadOptions, load_path};
use voltf_core::{Progress, Volume, VoxelType};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/formats")
        .join(name)
}

fn load(name: &str) -> Volume {
    load_path(&data(name), &LoadOptions::default(), &Progress::new())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn u16_formula(x: usize, y: usize, z: usize) -> f64 {
    (1000 + 100 * z + 10 * y + x) as f64
}

fn f32_formula(x: usize, y: usize, z: usize) -> f64 {
    f64::from(0.5 * x as f32 - y as f32 + 0.125 * z as f32)
}

fn i16_formula(x: usize, y: usize, z: usize) -> f64 {
    (x * y) as f64 - 40.0 * z as f64 - 100.0
}

fn check(name: &str, ty: VoxelType, formula: fn(usize, usize, usize) -> f64) -> Volume {
    let volume = load(name);
    assert_eq!(volume.dims(), [9, 7, 6], "{name}");
    assert_eq!(volume.voxel_type(), ty, "{name}");
    assert_eq!(volume.spacing(), [0.5, 0.75, 2.0], "{name}");
    let origin = volume.orientation().unwrap().origin;
    assert_eq!(origin, [10.0, -5.0, 3.0], "{name}");
    for z in 0..6 {
        for y in 0..7 {
            for x in 0..9 {
                assert_eq!(
                    volume.value(x, y, z),
                    formula(x, y, z),
                    "{name}: voxel ({x}, {y}, {z})"
                );
            }
        }
    }
    volume
}

#[test]
fn vti_in_every_data_mode() {
    let rotated = check("image-u16-appended-raw.vti", VoxelType::U16, u16_formula);
    // Direction 0 1 0 / −1 0 0 / 0 0 1, row-major: the x axis points along world −y.
    let directions = rotated.orientation().unwrap().directions;
    assert_eq!(
        directions,
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    );
    check("image-u16-appended-zlib.vti", VoxelType::U16, u16_formula);
    check("image-f32-binary-zlib.vti", VoxelType::F32, f32_formula);
    check("image-f32-binary.vti", VoxelType::F32, f32_formula);
    check("image-i16-ascii.vti", VoxelType::I16, i16_formula);
    check(
        "image-i16-appended-base64-zlib.vti",
        VoxelType::I16,
        i16_formula,
    );
}

#[test]
fn legacy_structured_points_binary_and_ascii() {
    check("points-u16-binary.vtk", VoxelType::U16, u16_formula);
    check("points-f32-ascii.vtk", VoxelType::F32, f32_formula);
}

#[test]
fn cut_and_corrupted_files_give_one_line_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "image-u16-appended-raw.vti",
        "image-u16-appended-zlib.vti",
        "image-f32-binary-zlib.vti",
        "points-u16-binary.vtk",
        "points-f32-ascii.vtk",
    ] {
        let bytes = std::fs::read(data(name)).unwrap();
        let ext = Path::new(name).extension().unwrap().to_str().unwrap();
        let mut cases: Vec<(String, Vec<u8>)> = [20, bytes.len() / 2, bytes.len() - 40]
            .into_iter()
            .map(|n| (format!("{name} cut at {n}"), bytes[..n].to_vec()))
            .collect();
        // The extent or dimensions grown past what the data holds.
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let grown = text
            .replacen(
                "WholeExtent=\"0 8 0 6 0 5\"",
                "WholeExtent=\"0 8 0 6 0 500\"",
                1,
            )
            .replacen("DIMENSIONS 9 7 6", "DIMENSIONS 9 7 600", 1);
        let mut grown_bytes = bytes.clone();
        if grown.len() != text.len() {
            // Only the text header changed: splice it over the original bytes' header.
            let at = grown
                .find("<AppendedData")
                .or_else(|| grown.find("LOOKUP_TABLE"));
            grown_bytes = match at {
                Some(at) => {
                    let delta = grown.len() - text.len();
                    let mut b = grown.as_bytes()[..at].to_vec();
                    b.extend_from_slice(&bytes[at - delta..]);
                    b
                }
                // All text: the grown text itself.
                None => grown.into_bytes(),
            };
        }
        cases.push((format!("{name} grown"), grown_bytes));
        for (what, content) in cases {
            let path = dir.path().join(format!("hostile.{ext}"));
            std::fs::write(&path, &content).unwrap();
            let Err(err) = load_path(&path, &LoadOptions::default(), &Progress::new()) else {
                panic!("{what}: read without an error");
            };
            let message = err.to_string();
            assert!(message.contains("hostile."), "{what}: {message}");
            assert!(!message.contains('\n'), "{what}: {message}");
        }
    }
}
