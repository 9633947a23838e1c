//! `voltf render --labels`: the real head CT with a label map nibabel wrote for it
//! (tests/data/labels/make_labels.py: 1 soft tissue, 2 bone, by CT thresholds). The bone label
//! lands where the CT's own values say bone (the map's RAS affine against the CT's LPS
//! header), the Slicer colour table and the ITK-SNAP file give the same picture, hidden labels
//! leave the frame as without the map, skipping leaves it unchanged, and bad label files fail
//! in one line.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::{Path, PathBuf};

use voltf_tests::data::{test_data, test_file};
use voltf_tests::gpu::test_gpu;

fn s(p: &Path) -> &str {
    voltf_tests::cli::arg(p)
}

fn labels_file(name: &str) -> PathBuf {
    test_data().join("labels").join(name)
}

/// A preset with the intensity TF `tf1d` (JSON) and the label list `labels` (JSON).
fn preset(tf1d: &str, labels: &str) -> String {
    format!(
        r#"{{"format": "voltf-preset", "version": 1, "name": "labels", "tf1d": {tf1d},
  "labels": {labels}, "render": {{"technique": "post", "step": 0.5, "jitter": false}}}}"#
    )
}

const CLEAR: &str = r#"{"colors": [{"x": 0, "rgb": [1, 1, 1]}], "opacity": [{"x": 0, "a": 0}]}"#;

/// Renders the CT at 64 × 64 with `preset` and the extra flags; the pixels.
fn render(dir: &Path, preset: &str, extra: &[&str]) -> image::RgbaImage {
    let preset_path = dir.join("p.json");
    std::fs::write(&preset_path, preset).unwrap();
    let out = dir.join("out.png");
    let ct = test_file("ct-head-headsq.nrrd");
    let mut args = vec![
        "render",
        s(&ct),
        "--preset",
        s(&preset_path),
        "--size",
        "64x64",
        "--adapter",
        "cpu",
        "--shading",
        "off",
        "--out",
        s(&out),
    ];
    args.extend_from_slice(extra);
    let ran = voltf_tests::cli::run(voltf_tests::voltf_exe!(), &args);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    image::open(&out).unwrap().to_rgba8()
}

fn drawn(image: &image::RgbaImage) -> Vec<bool> {
    image.pixels().map(|p| p.0[..3] != [0, 0, 0]).collect()
}

#[test]
fn a_ct_label_map_draws_its_labels_where_the_ct_says() {
    if test_gpu("a_ct_label_map_draws_its_labels_where_the_ct_says").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let map = labels_file("ct-head-labels.nii.gz");
    let map = s(&map);
    // Bone (label 2) as an opaque white surface, against the CT's own values above 1450.
    let bone = r#"[{"label": 2, "rgb": [1, 1, 1]}]"#;
    let labelled = render(dir.path(), &preset(CLEAR, bone), &["--labels", map]);
    let threshold = r#"{"colors": [{"x": 0, "rgb": [1, 1, 1]}],
        "opacity": [{"x": 1449, "a": 0}, {"x": 1451, "a": 1}]}"#;
    let direct = render(dir.path(), &preset(threshold, "[]"), &[]);
    let (a, b) = (drawn(&labelled), drawn(&direct));
    let both = a.iter().zip(&b).filter(|(x, y)| **x && **y).count();
    let either = a.iter().zip(&b).filter(|(x, y)| **x || **y).count();
    assert!(either > 500, "{either} pixels drawn");
    let iou = both as f64 / either as f64;
    assert!(
        iou > 0.9,
        "the bone label and the CT's bone overlap by {iou:.3}"
    );

    // Slicer's colour table and ITK-SNAP's label file name the same colours.
    let ctbl = labels_file("ct-head-labels.ctbl");
    let itk = labels_file("ct-head-labels.txt");
    let by_ctbl = render(
        dir.path(),
        &preset(CLEAR, "[]"),
        &["--labels", map, "--label-colors", s(&ctbl)],
    );
    let by_itk = render(
        dir.path(),
        &preset(CLEAR, "[]"),
        &["--labels", map, "--label-colors", s(&itk)],
    );
    assert_eq!(by_ctbl, by_itk);
    assert!(
        by_ctbl
            .pixels()
            .any(|p| p.0[..3] == [240, 240, 225] || p.0[..3] == [230, 180, 150])
    );

    // Hidden labels leave the frame as it is without the map; skipping changes nothing.
    let faint = r#"{"colors": [{"x": 0, "rgb": [1, 0.5, 0.2]}],
        "opacity": [{"x": 800, "a": 0}, {"x": 1200, "a": 0.05}]}"#;
    let hidden = r#"[{"label": 1, "rgb": [1, 0, 0], "visible": false},
                     {"label": 2, "rgb": [0, 1, 0], "visible": false}]"#;
    let plain = render(dir.path(), &preset(faint, "[]"), &[]);
    assert_eq!(
        render(dir.path(), &preset(faint, hidden), &["--labels", map]),
        plain
    );
    let shown =
        r#"[{"label": 1, "rgb": [1, 0.7, 0.6], "opacity": 0.3}, {"label": 2, "rgb": [1, 1, 1]}]"#;
    let skipped = render(dir.path(), &preset(faint, shown), &["--labels", map]);
    let unskipped = render(
        dir.path(),
        &preset(faint, shown),
        &["--labels", map, "--empty-space-skipping", "off"],
    );
    assert_eq!(skipped, unskipped);
    assert_ne!(skipped, plain);
}

#[test]
fn bad_label_maps_fail_with_one_line() {
    if test_gpu("bad_label_maps_fail_with_one_line").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset_path = dir.path().join("p.json");
    std::fs::write(&preset_path, preset(CLEAR, "[]")).unwrap();
    let out = dir.path().join("x.png");
    let ct = test_file("ct-head-headsq.nrrd");
    let exe = voltf_tests::voltf_exe!();
    let nrrd = |name: &str, values: &str, sizes: &str| {
        let path = dir.path().join(name);
        std::fs::write(
            &path,
            format!(
                "NRRD0004\ntype: float\ndimension: 3\nsizes: {sizes}\nencoding: ascii\n\n{values}\n"
            ),
        )
        .unwrap();
        path
    };
    let cases = [
        (
            nrrd("half.nrrd", &"0.5 ".repeat(64 * 64 * 93), "64 64 93"),
            "labels are whole numbers",
        ),
        (
            nrrd("huge.nrrd", &"2147483648 ".repeat(64 * 64 * 93), "64 64 93"),
            "labels are whole numbers",
        ),
        (
            nrrd("small.nrrd", &"1 ".repeat(27), "3 3 3"),
            "is not the volume's",
        ),
    ];
    for (path, must) in &cases {
        let args = [
            "render",
            s(&ct),
            "--preset",
            s(&preset_path),
            "--labels",
            s(path),
            "--out",
            s(&out),
        ];
        voltf_tests::cli::assert_one_line_error(exe, &args, must);
    }
    // Frames that draw no label surfaces refuse them.
    let map = labels_file("ct-head-labels.nii.gz");
    for extra in [
        &["--technique", "mip"][..],
        &["--technique", "pathtraced", "--samples", "1"],
    ] {
        let mut args = vec![
            "render",
            s(&ct),
            "--preset",
            s(&preset_path),
            "--labels",
            s(&map),
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        voltf_tests::cli::assert_one_line_error(exe, &args, "not in an intensity projection");
    }
    // A colour table past the last label, and one that is not one.
    let table = dir.path().join("t.ctbl");
    for (text, must) in [
        (
            "0 Background 0 0 0 0\n2147483648 big 1 2 3 255\n",
            "outside 0..=65535",
        ),
        ("just words here\n", "fields"),
    ] {
        std::fs::write(&table, text).unwrap();
        let args = [
            "render",
            s(&ct),
            "--preset",
            s(&preset_path),
            "--labels",
            s(&map),
            "--label-colors",
            s(&table),
            "--out",
            s(&out),
        ];
        voltf_tests::cli::assert_one_line_error(exe, &args, must);
    }
}
