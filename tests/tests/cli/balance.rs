//! `voltf balance`: the shares it prints are checked against `voltf render --visibility` of the
//! preset it wrote (a second, independent measurement), its preset against its input (heights
//! only), on nested shells where the outer hides the inner and on the real head CT.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and unchanged positions are exact"
)]

use std::path::Path;

use voltf_tests::cli::{arg, assert_one_line_error, run_ok};
use voltf_tests::gpu::test_gpu;

/// Two opaque features: the outer shell's value 100 and the inner shell's 200.
const SHELLS_PRESET: &str = r#"{"format": "voltf-preset", "version": 1, "name": "shells",
  "value_range": [0, 255],
  "tf1d": {"colors": [{"x": 0, "rgb": [0.9, 0.5, 0.2]}, {"x": 255, "rgb": [0.2, 0.6, 0.9]}],
           "opacity": [{"x": 0, "a": 0}, {"x": 80, "a": 0}, {"x": 92, "a": 1}, {"x": 108, "a": 1},
                       {"x": 120, "a": 0}, {"x": 180, "a": 0}, {"x": 192, "a": 1},
                       {"x": 208, "a": 1}, {"x": 220, "a": 0}]},
  "render": {"technique": "post", "shading": {"enabled": false}}}"#;

/// Skin, soft tissue and bone of the VTK head CT (values ≈ HU + 1024).
const CT_PRESET: &str = r#"{"format": "voltf-preset", "version": 1, "name": "CT three peaks",
  "tf1d": {"colors": [{"x": 0, "rgb": [0.9, 0.6, 0.5]}, {"x": 1000, "rgb": [0.8, 0.3, 0.3]},
                      {"x": 1600, "rgb": [1, 1, 0.9]}],
           "opacity": [{"x": 0, "a": 0}, {"x": 400, "a": 0}, {"x": 600, "a": 0.3},
                       {"x": 800, "a": 0}, {"x": 950, "a": 0}, {"x": 1050, "a": 0.05},
                       {"x": 1150, "a": 0}, {"x": 1300, "a": 0}, {"x": 1800, "a": 0.8},
                       {"x": 3926, "a": 0.8}]},
  "render": {"technique": "post"}}"#;

/// A 48³ u8 raw volume: an inner shell of 200 (radius 5–9 voxels) inside an outer shell of 100
/// (radius 13–18), 0 elsewhere.
fn write_shells(path: &Path) {
    let n = 48;
    let mut data = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let d = [x, y, z].map(|c| c as f64 - 23.5);
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                data.push(if (5.0..9.0).contains(&r) {
                    200
                } else if (13.0..18.0).contains(&r) {
                    100
                } else {
                    0
                });
            }
        }
    }
    std::fs::write(path, data).unwrap();
}

/// The shares `voltf render --visibility` measures for `preset`'s features (`ranges`), from the
/// JSON `render` writes.
fn measured_shares(volume: &[&str], preset: &Path, ranges: &[[f64; 2]], dir: &Path) -> Vec<f64> {
    let vis = dir.join("vis.json");
    let png = dir.join("frame.png");
    let mut args = vec!["render"];
    args.extend_from_slice(volume);
    args.extend_from_slice(&[
        "--preset",
        arg(preset),
        "--size",
        "128x128",
        "--visibility",
        arg(&vis),
        "--out",
        arg(&png),
    ]);
    run_ok(voltf_tests::voltf_exe!(), &args);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&vis).unwrap()).unwrap();
    let bins: Vec<f64> = v["visibility"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_f64().unwrap())
        .collect();
    let [lo, hi] = [
        v["range"][0].as_f64().unwrap(),
        v["range"][1].as_f64().unwrap(),
    ];
    let width = (hi - lo) / bins.len() as f64;
    let total: f64 = bins.iter().sum();
    // A bin counts with the feature holding its centre, else the nearest.
    let mut sums = vec![0.0; ranges.len()];
    for (k, b) in bins.iter().enumerate() {
        let c = lo + (k as f64 + 0.5) * width;
        let distance = |r: &[f64; 2]| (r[0] - c).max(c - r[1]).max(0.0);
        let i = (0..ranges.len())
            .min_by(|&p, &q| distance(&ranges[p]).total_cmp(&distance(&ranges[q])))
            .unwrap();
        sums[i] += b;
    }
    sums.iter().map(|s| s / total).collect()
}

/// Runs `voltf balance` and returns its JSON.
fn balance(volume: &[&str], preset: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["balance"];
    args.extend_from_slice(volume);
    args.extend_from_slice(&[
        "--preset",
        arg(preset),
        "--out",
        arg(out),
        "--size",
        "128x128",
    ]);
    args.extend_from_slice(extra);
    let output = run_ok(voltf_tests::voltf_exe!(), &args);
    let text = String::from_utf8(output.stdout).unwrap();
    serde_json::from_str(text.lines().next().unwrap()).unwrap()
}

fn feature_ranges(report: &serde_json::Value) -> Vec<[f64; 2]> {
    report["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            [
                f["range"][0].as_f64().unwrap(),
                f["range"][1].as_f64().unwrap(),
            ]
        })
        .collect()
}

fn numbers(report: &serde_json::Value, key: &str) -> Vec<f64> {
    report["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f[key].as_f64().unwrap())
        .collect()
}

/// The output preset keeps every node's position and colour; each height is the input's times
/// its feature's scale (clamped to 1), a node between features counting with the nearest.
fn heights_only(input: &str, output: &Path, report: &serde_json::Value) {
    let a: serde_json::Value = serde_json::from_str(input).unwrap();
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(output).unwrap()).unwrap();
    let colours = |v: &serde_json::Value| -> Vec<f64> {
        v["tf1d"]["colors"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|c| {
                std::iter::once(c["x"].as_f64().unwrap()).chain(
                    c["rgb"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap()),
                )
            })
            .collect()
    };
    assert_eq!(colours(&a), colours(&b));
    let (na, nb) = (
        a["tf1d"]["opacity"].as_array().unwrap(),
        b["tf1d"]["opacity"].as_array().unwrap(),
    );
    assert_eq!(na.len(), nb.len());
    let ranges = feature_ranges(report);
    let scales = numbers(report, "scale");
    for (p, q) in na.iter().zip(nb) {
        let x = p["x"].as_f64().unwrap();
        assert_eq!(x, q["x"].as_f64().unwrap());
        let (ha, hb) = (p["a"].as_f64().unwrap(), q["a"].as_f64().unwrap());
        if ha == 0.0 {
            assert_eq!(hb, 0.0);
            continue;
        }
        // The feature that holds the node, else the nearest (a node past the volume's values).
        let distance = |r: &[f64; 2]| (r[0] - x).max(x - r[1]).max(0.0);
        let i = (0..ranges.len())
            .min_by(|&p, &q| distance(&ranges[p]).total_cmp(&distance(&ranges[q])))
            .unwrap();
        let want = (ha * scales[i]).min(1.0);
        assert!((hb - want).abs() <= 1e-9, "node at {x}: {hb}, want {want}");
    }
}

#[test]
fn nested_shells_balance_to_equal_shares_though_the_outer_hides_the_inner() {
    if test_gpu("nested_shells_balance_to_equal_shares_though_the_outer_hides_the_inner").is_none()
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let raw = dir.path().join("shells.raw");
    write_shells(&raw);
    let preset = dir.path().join("shells.json");
    std::fs::write(&preset, SHELLS_PRESET).unwrap();
    let out = dir.path().join("balanced.json");
    let volume = [arg(&raw), "--raw-dims", "48,48,48", "--raw-type", "u8"];
    let report = balance(&volume, &preset, &out, &[]);
    let before = numbers(&report, "before");
    let after = numbers(&report, "after");
    assert_eq!(before.len(), 2, "{report}");
    assert!(before[1] < 0.1, "the inner shell was not hidden: {report}");
    for s in &after {
        assert!((s - 0.5).abs() <= 0.2 * 0.5, "{report}");
    }
    heights_only(SHELLS_PRESET, &out, &report);
    // `voltf render --visibility` of the written preset measures the same balance.
    let measured = measured_shares(&volume, &out, &feature_ranges(&report), dir.path());
    for s in &measured {
        assert!(
            (s - 0.5).abs() <= 0.2 * 0.5,
            "render --visibility measures {measured:?}"
        );
    }
}

#[test]
fn the_ct_heads_three_features_balance_to_the_weights() {
    if test_gpu("the_ct_heads_three_features_balance_to_the_weights").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ct = voltf_tests::data::test_file("ct-head-headsq.nrrd");
    let preset = dir.path().join("ct.json");
    std::fs::write(&preset, CT_PRESET).unwrap();
    let out = dir.path().join("balanced.json");
    let weights = [1.0, 1.0, 2.0];
    let report = balance(&[arg(&ct)], &preset, &out, &["--weights", "1,1,2"]);
    let after = numbers(&report, "after");
    assert_eq!(after.len(), 3, "{report}");
    let targets: Vec<f64> = weights.iter().map(|w| w / 4.0).collect();
    for (s, t) in after.iter().zip(&targets) {
        assert!((s - t).abs() <= 0.2 * t, "{report}");
    }
    heights_only(CT_PRESET, &out, &report);
    let measured = measured_shares(&[arg(&ct)], &out, &feature_ranges(&report), dir.path());
    for (s, t) in measured.iter().zip(&targets) {
        assert!(
            (s - t).abs() <= 0.2 * t,
            "render --visibility measures {measured:?} for {targets:?}"
        );
    }
}

#[test]
fn balance_refuses_in_one_line() {
    if test_gpu("balance_refuses_in_one_line").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ct = voltf_tests::data::test_file("ct-head-headsq.nrrd");
    let preset = dir.path().join("ct.json");
    std::fs::write(&preset, CT_PRESET).unwrap();
    let out = dir.path().join("balanced.json");
    let exe = voltf_tests::voltf_exe!();
    let base = [
        "balance",
        arg(&ct),
        "--preset",
        arg(&preset),
        "--out",
        arg(&out),
    ];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    assert_one_line_error(exe, &with(&["--weights", "1,2"]), "2 given for 3 features");
    assert_one_line_error(exe, &with(&["--weights", "1,0,2"]), "positive");
    assert_one_line_error(
        exe,
        &with(&["--technique", "tf2d"]),
        "does not classify by the 1D TF",
    );
    assert!(!out.exists(), "a refused balance wrote {}", out.display());
}
