//! The OME-Zarr reader on images zarr-python wrote (`tests/data/formats/make_formats.py`), from
//! the folder and over HTTP from a real server started here on 127.0.0.1: every voxel of every
//! level against the formula the script wrote, spacing and origin from the coordinate
//! transformations, channel selection, the default level under size limits, and errors.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and the formulas are exact in the stored types"
)]

use std::path::{Path, PathBuf};

use crate::common::serve;
use voltf_core::io::{LoadOptions, load};
use voltf_core::{Limits, Progress, Volume, VoxelType};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/formats")
        .join(name)
}

fn open(spec: &str) -> Volume {
    load(spec, &LoadOptions::default(), &Progress::new()).unwrap_or_else(|e| panic!("{e}"))
}

fn check_v04(volume: &Volume, level: usize) {
    let f = 1usize << level;
    assert_eq!(volume.dims(), [32 / f, 24 / f, 16 / f], "level {level}");
    assert_eq!(volume.voxel_type(), VoxelType::U16);
    let s = f as f64;
    assert_eq!(
        volume.spacing(),
        [0.5 * s, 0.5 * s, 2.0 * s],
        "level {level}"
    );
    let [nx, ny, nz] = volume.dims();
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                let want = (1000 + 200 * z * f + 20 * y * f + x * f) as f64;
                assert_eq!(volume.value(x, y, z), want, "level {level} ({x}, {y}, {z})");
            }
        }
    }
}

fn check_v05(volume: &Volume, level: usize, channel: usize) {
    let f = 1usize << level;
    assert_eq!(volume.dims(), [16 / f, 12 / f, 10], "level {level}");
    assert_eq!(volume.voxel_type(), VoxelType::F32);
    // The dataset's scale times the multiscale's (2, 2, 3 along x, y, z).
    let s = f as f64;
    assert_eq!(volume.spacing(), [s, s, 3.0], "level {level}");
    let [nx, ny, nz] = volume.dims();
    let sign = if channel == 0 { 1.0 } else { -1.0 };
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                let v = 0.25 * (x * f) as f32 - (y * f) as f32 + 3.0 * z as f32;
                assert_eq!(
                    volume.value(x, y, z),
                    sign * f64::from(v),
                    "({x}, {y}, {z})"
                );
            }
        }
    }
}

#[test]
fn v04_on_zarr_v2_every_level_from_the_folder() {
    let root = data("ome-v04.zarr");
    let root = root.to_str().unwrap();
    check_v04(&open(root), 0);
    for level in 0..3 {
        check_v04(&open(&format!("{root}?level={level}")), level);
    }
}

#[test]
fn v05_on_zarr_v3_channels_and_levels_from_the_folder() {
    let root = data("ome-v05.zarr");
    let root = root.to_str().unwrap();
    check_v05(&open(root), 0, 0);
    check_v05(&open(&format!("{root}?level=1&channel=1")), 1, 1);
    check_v05(&open(&format!("{root}?level=2")), 2, 0);
}

#[test]
fn every_channel_of_the_c_axis_reads_together_unless_the_query_names_one() {
    let root = data("ome-v05.zarr");
    let root = root.to_str().unwrap();
    let options = LoadOptions::default();
    let image = voltf_core::io::load_channels(root, &options, &Progress::new()).unwrap();
    assert_eq!(image.len(), 2);
    for (c, channel) in image.channels().iter().enumerate() {
        assert_eq!(
            channel,
            &open(&format!("{root}?channel={c}")),
            "channel {c}"
        );
    }
    check_v05(&image.channels()[1], 0, 1);
    let named = format!("{root}?level=1&channel=1");
    let one = voltf_core::io::load_channels(&named, &options, &Progress::new()).unwrap();
    assert_eq!(one.len(), 1);
    check_v05(&one.channels()[0], 1, 1);
    // Limits that hold one channel of level 0 but not two: both channels of level 1.
    let limits = Limits {
        max_voxels: 16 * 12 * 10 * 3 / 2,
        ..Limits::default()
    };
    let options = LoadOptions { limits, ..options };
    let coarser = voltf_core::io::load_channels(root, &options, &Progress::new()).unwrap();
    assert_eq!(coarser.channels()[0].dims(), [8, 6, 10]);
    check_v05(&coarser.channels()[1], 1, 1);
}

/// Every codec fixture (`make_formats.py codecs`): the formula at every voxel, the spacing.
#[test]
fn every_codec_and_a_sharded_array_read_what_zarr_python_wrote() {
    for name in [
        "zarr-v2-zlib.zarr",
        "zarr-v2-gzip.zarr",
        "zarr-v2-blosc-zstd.zarr",
        "zarr-v3-gzip.zarr",
        "zarr-v3-blosc.zarr",
        "zarr-v3-sharded.zarr",
    ] {
        let volume = open(data(name).to_str().unwrap());
        assert_eq!(volume.dims(), [16, 12, 8], "{name}");
        assert_eq!(volume.voxel_type(), VoxelType::U16, "{name}");
        assert_eq!(volume.spacing(), [0.5, 0.5, 2.0], "{name}");
        let [nx, ny, nz] = volume.dims();
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let want = (1000 + 200 * z + 20 * y + x) as f64;
                    assert_eq!(volume.value(x, y, z), want, "{name} ({x}, {y}, {z})");
                }
            }
        }
    }
}

#[test]
fn both_over_http_from_a_server_on_localhost() {
    let server = serve(data(""));
    check_v04(&open(&format!("{}/ome-v04.zarr?level=1", server.url)), 1);
    check_v05(
        &open(&format!("{}/ome-v05.zarr/?channel=1", server.url)),
        0,
        1,
    );
    assert!(
        server.requests.load(std::sync::atomic::Ordering::SeqCst) > 4,
        "the reads went elsewhere"
    );
    // A missing image is an error naming it.
    let missing = format!("{}/nothing.zarr", server.url);
    let err = load(&missing, &LoadOptions::default(), &Progress::new()).unwrap_err();
    assert!(err.to_string().contains("nothing.zarr"), "{err}");
    assert!(!err.to_string().contains('\n'), "{err}");
}

#[test]
fn the_default_level_is_the_finest_within_the_limits() {
    let options = LoadOptions {
        // Level 0 is 32·24·16 = 12288 voxels, level 1 1536.
        limits: Limits {
            max_voxels: 5000,
            ..Limits::default()
        },
        ..LoadOptions::default()
    };
    let root = data("ome-v04.zarr");
    let volume = load(root.to_str().unwrap(), &options, &Progress::new()).unwrap();
    check_v04(&volume, 1);
    // An explicit level past the limits is refused before reading.
    let err = load(
        &format!("{}?level=0", root.to_str().unwrap()),
        &options,
        &Progress::new(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("limit"), "{err}");
}

#[test]
fn bad_sources_give_one_line_errors() {
    let root = data("ome-v04.zarr");
    let root = root.to_str().unwrap();
    for spec in [
        format!("{root}?level=7"),
        format!("{root}?level=x"),
        format!("{root}?zoom=1"),
        data("missing.zarr").to_str().unwrap().to_owned(),
        format!("{}?channel=5", data("ome-v05.zarr").to_str().unwrap()),
    ] {
        let err = load(&spec, &LoadOptions::default(), &Progress::new()).unwrap_err();
        let message = err.to_string();
        assert!(message.contains(".zarr"), "{spec}: {message}");
        assert!(!message.contains('\n'), "{spec}: {message}");
    }
}

/// NGFF 0.4: "The length of the scale and translation array MUST be the same as the length of
/// axes". A transformation with fewer or more values than the axes, or a value that is not a
/// number, is refused in one line naming its owner — not dropped for a spacing of 1, 1, 1 —
/// for a dataset's transformations and the multiscale's alike.
#[test]
fn transformations_with_a_value_per_axis_or_refused() {
    let original = std::fs::read_to_string(data("ome-v04.zarr/.zattrs")).unwrap();
    let mut attrs: serde_json::Value = serde_json::from_str(&original).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("image.zarr");
    crate::common::copy_folder(&data("ome-v04.zarr"), &copy);
    let cases: [(serde_json::Value, &str); 4] = [
        (serde_json::json!([0.5, 0.5]), "2 values for 3 axes"),
        (
            serde_json::json!([2.0, 0.5, 0.5, 1.0]),
            "4 values for 3 axes",
        ),
        (serde_json::json!([2.0, "0.5", 0.5]), "not a number"),
        (serde_json::json!([2.0, 0.5, 0.0]), "must be positive"),
    ];
    for (scale, expected) in cases {
        attrs["multiscales"][0]["datasets"][0]["coordinateTransformations"][0]["scale"] =
            scale.clone();
        std::fs::write(copy.join(".zattrs"), attrs.to_string()).unwrap();
        let err = load(
            copy.to_str().unwrap(),
            &LoadOptions::default(),
            &Progress::new(),
        )
        .map(|v| v.spacing())
        .unwrap_err()
        .to_string();
        assert!(err.contains("image.zarr"), "{scale}: {err}");
        assert!(err.contains("dataset \"0\"'s scale"), "{scale}: {err}");
        assert!(err.contains(expected), "{scale}: {err}");
        assert!(!err.contains('\n'), "{scale}: {err}");
    }
    // The multiscale's own transformations too.
    let mut attrs: serde_json::Value = serde_json::from_str(&original).unwrap();
    attrs["multiscales"][0]["coordinateTransformations"] =
        serde_json::json!([{"type": "scale", "scale": [1.0, 1.0]}]);
    std::fs::write(copy.join(".zattrs"), attrs.to_string()).unwrap();
    let err = load(
        copy.to_str().unwrap(),
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("the multiscale's scale has 2 values for 3 axes"),
        "{err}"
    );
    // The original reads, with its spacing.
    std::fs::write(copy.join(".zattrs"), &original).unwrap();
    assert_eq!(open(copy.to_str().unwrap()).spacing(), [0.5, 0.5, 2.0]);
}
