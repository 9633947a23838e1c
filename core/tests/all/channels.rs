//! Multi-channel images from files other programs wrote (`tests/data/channels/`, written by
//! nibabel and pynrrd with `make_channels.py`): every channel reads, voxel for voxel equal to
//! the script's formula, with the file's spacing; a one-volume load keeps channel 0; a
//! one-channel file is a one-channel image.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure; the spacings are exact"
)]

use voltf_core::io::{LoadOptions, load, load_channels};
use voltf_core::{Progress, Volume};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data");

/// The script's two channels at voxel (x, y, z): a ball of 100 and the ramp 10·x.
fn expected(x: usize, y: usize, z: usize) -> [f64; 2] {
    let d2 = (x as f64 - 9.5).powi(2) + (y as f64 - 7.5).powi(2) + (z as f64 - 5.5).powi(2);
    [if d2 < 25.0 { 100.0 } else { 0.0 }, 10.0 * x as f64]
}

fn check(image: &[Volume]) {
    assert_eq!(image.len(), 2);
    for (c, channel) in image.iter().enumerate() {
        assert_eq!(channel.dims(), [20, 16, 12]);
        assert_eq!(channel.spacing(), [0.5, 0.5, 1.0]);
        for z in 0..12 {
            for y in 0..16 {
                for x in 0..20 {
                    let got = channel.value(x, y, z);
                    let want = expected(x, y, z)[c];
                    assert!(
                        (got - want).abs() < 1e-6,
                        "channel {c} at ({x}, {y}, {z}): {got}, want {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn nibabel_and_pynrrd_two_channel_files_read_every_channel() {
    for name in ["two-channel.nii.gz", "two-channel.nrrd"] {
        let spec = format!("{DATA}/channels/{name}");
        let image = load_channels(&spec, &LoadOptions::default(), &Progress::new()).unwrap();
        check(image.channels());
        let first = load(&spec, &LoadOptions::default(), &Progress::new()).unwrap();
        assert_eq!(&first, &image.channels()[0], "{name}: load keeps channel 0");
    }
    let scalar = format!("{DATA}/ct-head-headsq.nrrd");
    let image = load_channels(&scalar, &LoadOptions::default(), &Progress::new()).unwrap();
    assert_eq!(image.len(), 1);
}
