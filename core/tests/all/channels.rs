//! Multi-channel images from files other programs wrote (`tests/data/channels/`, written by
//! nibabel, pynrrd and tifffile (an ImageJ hyperstack) with `make_channels.py`): every channel reads, voxel for voxel equal to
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
fn nibabel_pynrrd_and_tifffile_two_channel_files_read_every_channel() {
    for name in ["two-channel.nii.gz", "two-channel.nrrd", "two-channel.tif"] {
        let spec = format!("{DATA}/channels/{name}");
        let image = load_channels(&spec, &LoadOptions::default(), &Progress::new()).unwrap();
        check(image.channels());
        let first = load(&spec, &LoadOptions::default(), &Progress::new()).unwrap();
        assert_eq!(&first, &image.channels()[0], "{name}: load keeps channel 0");
    }
    let scalar = format!("{DATA}/ct-head-headsq.nrrd");
    let image = load_channels(&scalar, &LoadOptions::default(), &Progress::new()).unwrap();
    assert_eq!(image.len(), 1);
    // tifffile's two samples per pixel (SamplesPerPixel 2, contiguous; no spacing): the same
    // voxels as the hyperstack's two channels.
    let options = LoadOptions::default();
    let hyperstack = load_channels(
        &format!("{DATA}/channels/two-channel.tif"),
        &options,
        &Progress::new(),
    )
    .unwrap();
    let samples = load_channels(
        &format!("{DATA}/channels/two-sample.tif"),
        &options,
        &Progress::new(),
    )
    .unwrap();
    assert_eq!(samples.len(), 2);
    for (a, b) in samples.channels().iter().zip(hyperstack.channels()) {
        assert_eq!(a.dims(), b.dims());
        assert_eq!(a.data(), b.data());
    }
}

/// `bytes` with the first `from` replaced by `to` (of the same length).
fn patched(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    assert_eq!(from.len(), to.len());
    let at = bytes
        .windows(from.len())
        .position(|w| w == from.as_bytes())
        .unwrap_or_else(|| panic!("{from:?} is not in the file"));
    let mut out = bytes.to_vec();
    out[at..at + to.len()].copy_from_slice(to.as_bytes());
    out
}

#[test]
fn an_imagej_description_that_does_not_fit_its_pages_is_refused_in_one_line() {
    let bytes = std::fs::read(format!("{DATA}/channels/two-channel.tif")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // 24 pages: 3 channels of 8 slices read; 5 channels do not divide them, 0 is none, and
    // time frames are not read.
    let three = dir.path().join("three.tif");
    std::fs::write(&three, patched(&bytes, "channels=2", "channels=3")).unwrap();
    let image = load_channels(
        three.to_str().unwrap(),
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap();
    assert_eq!((image.len(), image.channels()[0].dims()), (3, [20, 16, 8]));
    for (what, from, to) in [
        ("five", "channels=2", "channels=5"),
        ("zero", "channels=2", "channels=0"),
        ("frames", "slices=12", "frames=12"),
    ] {
        let path = dir.path().join(format!("{what}.tif"));
        std::fs::write(&path, patched(&bytes, from, to)).unwrap();
        let err = load_channels(
            path.to_str().unwrap(),
            &LoadOptions::default(),
            &Progress::new(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains(&format!("{what}.tif")) && !err.contains('\n'),
            "{what}: {err}"
        );
    }
}

/// A new preset's channels for the script's image: both listed and drawn, each transparent at
/// its background and 0.6 at its top, in one colour each (green, magenta) — the ramp channel's
/// flat histogram included, whose most common value is no background.
#[test]
fn a_new_presets_channels_ramp_up_from_each_channels_background() {
    use voltf_core::histogram::histogram_1d;
    use voltf_core::preset::{channel_color, default_channels};
    let progress = Progress::new();
    let image = load_channels(
        &format!("{DATA}/channels/two-channel.zarr"),
        &LoadOptions::default(),
        &progress,
    )
    .unwrap()
    .into_channels();
    let histograms: Vec<_> = image
        .iter()
        .map(|c| histogram_1d(c, 256, &progress).unwrap())
        .collect();
    let entries = default_channels(&histograms, 10.0);
    assert_eq!(entries.len(), 2);
    for (c, entry) in entries.iter().enumerate() {
        let [lo, hi] = image[c].range();
        assert_eq!(entry.channel, c);
        assert!(entry.visible);
        let tf = &entry.tf1d;
        assert_eq!(
            tf.opacity_at(lo),
            0.0,
            "channel {c}: its background is clear"
        );
        assert!(
            (tf.opacity_at(hi) - 0.6).abs() < 1e-9,
            "channel {c}: its top is drawn ({})",
            tf.opacity_at(hi)
        );
        // Between, the opacity never falls.
        let mut last = 0.0;
        for k in 0..=100 {
            let a = tf.opacity_at(lo + (hi - lo) * f64::from(k) / 100.0);
            assert!(a >= last - 1e-12, "channel {c}: opacity falls at {k} %");
            last = a;
        }
        assert_eq!(tf.color_at(0.5 * (lo + hi)), channel_color(c));
    }
    assert_eq!(channel_color(0), [0.0, 1.0, 0.0]);
    assert_eq!(channel_color(1), [1.0, 0.0, 1.0]);
    // One channel: no channel list.
    assert!(default_channels(&histograms[..1], 10.0).is_empty());
}
