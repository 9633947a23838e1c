//! End-to-end runs of `voltf render`: a PNG of the requested size showing the volume on the
//! requested background, for each technique, and one-line errors for bad requests.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::Path;

use voltf_tests::gpu::test_gpu;

/// A ramp TF over the hydrogen orbital's u8 values, one 2D TF widget and one iso-surface.
const PRESET: &str = r#"{"format": "voltf-preset", "version": 1, "name": "ramp",
  "value_range": [0, 255],
  "tf1d": {"colors": [{"x": 0, "rgb": [1, 1, 1]}, {"x": 255, "rgb": [1, 0.5, 0]}],
           "opacity": [{"x": 0, "a": 0}, {"x": 255, "a": 0.6}]},
  "tf2d": {"widgets": [{"shape": {"kind": "triangle", "value": 120, "gradient_top": 40,
                                   "half_width": 100},
                         "color": [0.2, 1, 0.4], "opacity": 0.6, "softness": 0.25}]},
  "iso": [{"value": 60, "front": [1, 0.9, 0.8, 1], "back": [0.8, 0.2, 0.2, 1]}],
  "render": {"technique": "preintegrated", "step": 1.0,
             "preintegration": {"size": 128}}}"#;

fn run_voltf(args: &[&str]) -> std::process::Output {
    voltf_tests::cli::run(voltf_tests::voltf_exe!(), args)
}

fn s(p: &Path) -> &str {
    voltf_tests::cli::arg(p)
}

#[test]
fn render_writes_a_png_of_the_volume() {
    // The CLI makes its own device; this only decides whether an adapter exists.
    if test_gpu("render_writes_a_png_of_the_volume").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, PRESET).unwrap();
    for technique in [
        None,
        Some("pre"),
        Some("post"),
        Some("preintegrated"),
        Some("tf2d"),
        Some("iso"),
    ] {
        let out = dir
            .path()
            .join(format!("{}.png", technique.unwrap_or("default")));
        let mut args = vec![
            "render",
            "sample:hydrogen?size=32",
            "--preset",
            s(&preset),
            "--size",
            "64x48",
            "--background",
            "0,0,1",
            "--adapter",
            "cpu",
            "--out",
            s(&out),
        ];
        if let Some(t) = technique {
            args.extend(["--technique", t]);
        }
        let result = run_voltf(&args);
        assert!(
            result.status.success(),
            "voltf {args:?} failed: {}",
            String::from_utf8_lossy(&result.stderr)
        );
        let image = image::open(&out).unwrap().to_rgba8();
        assert_eq!(image.dimensions(), (64, 48), "{technique:?}");
        assert_eq!(image.get_pixel(0, 0).0, [0, 0, 255, 255], "{technique:?}");
        let content = image
            .pixels()
            .filter(|p| p.0[0] > 10 || p.0[1] > 10)
            .count();
        eprintln!("{technique:?}: {content} of 3072 pixels show the volume");
        assert!(content > 150, "{technique:?}: only {content} pixels");
    }
}

#[test]
fn bad_requests_fail_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, PRESET).unwrap();
    let out = dir.path().join("x.png");
    // Rejected by the argument parser (exit code 2) before any GPU work.
    for (flag, value) in [
        ("--technique", "slices"),
        ("--size", "64"),
        ("--background", "2,0,0"),
        ("--step", "0"),
    ] {
        let result = run_voltf(&[
            "render",
            "sample:hydrogen?size=8",
            "--preset",
            s(&preset),
            flag,
            value,
            "--out",
            s(&out),
        ]);
        assert_eq!(result.status.code(), Some(2), "{flag} {value}");
        assert!(!out.exists());
    }
    // A missing preset file is a one-line error (exit code 1).
    let result = run_voltf(&[
        "render",
        "sample:hydrogen?size=8",
        "--preset",
        s(&dir.path().join("missing.json")),
        "--out",
        s(&out),
    ]);
    assert_eq!(result.status.code(), Some(1));
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(err.lines().any(|l| l.starts_with("error: ")), "{err}");
    assert!(!out.exists());
}
