//! `voltf render` of multi-channel images: the preset's `channels` draw each channel with its
//! own TF in one view. zarr-python's OME-Zarr and tifffile's ImageJ hyperstack of the same two
//! channels (tests/data/channels/make_channels.py) give the same image; a channel whose TF is
//! transparent adds nothing, so the view equals the one-channel render of the other (the
//! scalar renderer, a second path); a preset that shows one channel renders it as a scalar
//! volume; bad requests fail in one line.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::{Path, PathBuf};

use voltf_tests::data::test_data;
use voltf_tests::gpu::test_gpu;

fn run_voltf(args: &[&str]) -> std::process::Output {
    voltf_tests::cli::run(voltf_tests::voltf_exe!(), args)
}

fn s(p: &Path) -> &str {
    voltf_tests::cli::arg(p)
}

fn channels_file(name: &str) -> PathBuf {
    test_data().join("channels").join(name)
}

/// The ball (channel 0, 0 or 100) magenta and the ramp (channel 1, 10·x) green, or the ramp
/// transparent when `ramp_opacity` is 0; `visible` lists the shown channels.
fn preset(ramp_opacity: f64, visible: [bool; 2]) -> String {
    format!(
        r#"{{"format": "voltf-preset", "version": 1, "name": "ball and ramp",
  "channels": [
    {{"channel": 0, "name": "ball", "visible": {},
      "tf1d": {{"colors": [{{"x": 0, "rgb": [1, 0.2, 0.8]}}],
               "opacity": [{{"x": 50, "a": 0}}, {{"x": 100, "a": 0.9}}]}}}},
    {{"channel": 1, "name": "ramp", "visible": {},
      "tf1d": {{"colors": [{{"x": 0, "rgb": [0.1, 1, 0.3]}}],
               "opacity": [{{"x": 0, "a": 0}}, {{"x": 190, "a": {ramp_opacity}}}]}}}}
  ],
  "render": {{"technique": "post", "step": 0.5, "jitter": false}}}}"#,
        visible[0], visible[1]
    )
}

/// Renders `image` with the preset text at 48 × 48 and returns the pixels; panics with the
/// error otherwise.
fn render(dir: &Path, image: &Path, preset: &str, extra: &[&str]) -> image::RgbaImage {
    let preset_path = dir.join("p.json");
    std::fs::write(&preset_path, preset).unwrap();
    let out = dir.join("out.png");
    let mut args = vec![
        "render",
        s(image),
        "--preset",
        s(&preset_path),
        "--size",
        "48x48",
        "--adapter",
        "cpu",
        "--out",
        s(&out),
    ];
    args.extend_from_slice(extra);
    let ran = run_voltf(&args);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    image::open(&out).unwrap().to_rgba8()
}

#[test]
fn render_draws_every_channel_the_preset_shows() {
    if test_gpu("render_draws_every_channel_the_preset_shows").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let zarr = channels_file("two-channel.zarr");
    let tif = channels_file("two-channel.tif");
    let both = render(dir.path(), &zarr, &preset(0.15, [true, true]), &[]);
    // Two readers of the same channels, the same view.
    assert_eq!(
        both,
        render(dir.path(), &tif, &preset(0.15, [true, true]), &[])
    );
    // Green (the ramp) shows around the ball, magenta on it.
    let green = both.pixels().filter(|p| p.0[1] > 2 * p.0[0].max(8)).count();
    let magenta = both
        .pixels()
        .filter(|p| p.0[0] > 2 * p.0[1].max(8) && p.0[2] > p.0[1])
        .count();
    assert!(
        green > 200 && magenta > 50,
        "green {green}, magenta {magenta}"
    );

    // A transparent ramp adds nothing: the two-channel view is the ball's own scalar render,
    // drawn from the one-channel file path with --channel 0 and the ball's TF.
    let quiet = render(
        dir.path(),
        &zarr,
        &preset(0.0, [true, true]),
        &["--shading", "off"],
    );
    let ball = r#"{"format": "voltf-preset", "version": 1, "name": "ball",
      "tf1d": {"colors": [{"x": 0, "rgb": [1, 0.2, 0.8]}],
               "opacity": [{"x": 50, "a": 0}, {"x": 100, "a": 0.9}]},
      "render": {"technique": "post", "step": 0.5, "jitter": false}}"#;
    let scalar = render(
        dir.path(),
        &tif,
        ball,
        &["--channel", "0", "--shading", "off"],
    );
    let worst = quiet
        .pixels()
        .zip(scalar.pixels())
        .flat_map(|(a, b)| (0..3).map(move |k| a.0[k].abs_diff(b.0[k])))
        .max()
        .unwrap();
    assert!(
        worst <= 1,
        "the two-channel view differs from channel 0's by {worst}"
    );
    assert!(
        scalar.pixels().any(|p| p.0[0] > 100),
        "the ball is not drawn"
    );

    // A preset that shows only the ramp draws it alone (as a scalar volume: no magenta).
    let ramp = render(dir.path(), &zarr, &preset(0.15, [false, true]), &[]);
    assert!(
        ramp.pixels().all(|p| p.0[0] <= p.0[1]),
        "the hidden ball is drawn"
    );
}

#[test]
fn bad_channel_requests_fail_with_one_line() {
    if test_gpu("bad_channel_requests_fail_with_one_line").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let zarr = channels_file("two-channel.zarr");
    let nrrd = channels_file("two-channel.nrrd");
    let preset_path = dir.path().join("p.json");
    let out = dir.path().join("x.png");
    let exe = voltf_tests::voltf_exe!();
    let one_line = |preset: &str, image: &Path, extra: &[&str], must: &str| {
        std::fs::write(&preset_path, preset).unwrap();
        let mut args = vec![
            "render",
            s(image),
            "--preset",
            s(&preset_path),
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        voltf_tests::cli::assert_one_line_error(exe, &args, must);
    };
    let fifth = preset(0.15, [true, true]).replace(r#""channel": 1,"#, r#""channel": 5,"#);
    one_line(
        &fifth,
        &nrrd,
        &[],
        "draws channel 5, but the image has 2 channels",
    );
    one_line(
        &preset(0.15, [true, true]),
        &nrrd,
        &["--channel", "1"],
        "--channel",
    );
    one_line(
        &preset(0.15, [false, false]),
        &nrrd,
        &[],
        "shows none of its channels",
    );
    one_line(
        &preset(0.15, [true, true]),
        &zarr,
        &["--technique", "pre"],
        "classifies one channel",
    );
    let twice = preset(0.15, [true, true]).replace(r#""channel": 1,"#, r#""channel": 0,"#);
    one_line(&twice, &nrrd, &[], "channels[1].channel");
}

/// A 2D TF over two channels (`docs/images/two-channel-pair.json`: the ball coloured by the
/// ramp, the ramp hidden): the ball shows magenta where the ramp is low and yellow where it is
/// high, and no green of the ramp's own; the same widgets over the ball's |∇| instead colour it
/// otherwise (the pair axis is what splits it).
#[test]
fn a_tf_over_two_channels_colours_one_by_the_other() {
    if test_gpu("a_tf_over_two_channels_colours_one_by_the_other").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let zarr = channels_file("two-channel.zarr");
    let pair = std::fs::read_to_string(test_data().join("../../docs/images/two-channel-pair.json"))
        .unwrap();
    let image = render(dir.path(), &zarr, &pair, &[]);
    let count = |image: &image::RgbaImage, want: fn([i32; 3]) -> bool| {
        image
            .pixels()
            .filter(|p| want([p[0], p[1], p[2]].map(i32::from)))
            .count()
    };
    let magenta = |[r, g, b]: [i32; 3]| r > g + 60 && b > g + 30;
    let yellow = |[r, g, b]: [i32; 3]| r > b + 60 && g > b + 60;
    let green = |[r, g, b]: [i32; 3]| g > r + 40 && g > b + 40;
    let (m, y) = (count(&image, magenta), count(&image, yellow));
    assert!(m > 20 && y > 20, "magenta {m} and yellow {y} px");
    assert_eq!(count(&image, green), 0, "the hidden ramp adds no colour");
    let over_gradient = pair.replace(r#""axis": {"channel": 1}, "#, "");
    assert_ne!(over_gradient, pair);
    let other = render(dir.path(), &zarr, &over_gradient, &[]);
    assert_ne!(
        (count(&other, magenta), count(&other, yellow)),
        (m, y),
        "the vertical axis read the ramp"
    );
}
