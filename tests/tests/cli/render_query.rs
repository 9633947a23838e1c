//! `voltf render --probe X,Y --visibility FILE.json`: the JSON contract, checked against the
//! rendered image itself. With a white TF, no shading and a black background a pixel's grey
//! level is its accumulated opacity, so the visibility histogram's total (the mean opacity of
//! a pass of the same size) is the image's mean grey, and the probe reaches ½ exactly where a
//! pixel is at least half white.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use voltf_tests::gpu::test_gpu;

const PRESET: &str = r#"{"format": "voltf-preset", "version": 1, "name": "white",
  "value_range": [0, 255],
  "tf1d": {"colors": [{"x": 0, "rgb": [1, 1, 1]}],
           "opacity": [{"x": 0, "a": 0}, {"x": 40, "a": 0}, {"x": 255, "a": 0.9}]},
  "render": {"technique": "post", "step": 0.5, "shading": {"enabled": false}}}"#;

#[test]
fn render_prints_the_probe_and_writes_the_visibility_histogram() {
    if test_gpu("render_prints_the_probe_and_writes_the_visibility_histogram").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("white.json");
    std::fs::write(&preset, PRESET).unwrap();
    let out = dir.path().join("f.png");
    let vis = dir.path().join("vis.json");
    let run = |probe: &str| {
        let output = voltf_tests::cli::run_ok(
            voltf_tests::voltf_exe!(),
            &[
                "render",
                "sample:hydrogen?size=32",
                "--preset",
                voltf_tests::cli::arg(&preset),
                "--size",
                "64x48",
                "--background",
                "0,0,0",
                "--jitter",
                "off",
                "--adapter",
                "cpu",
                "--probe",
                probe,
                "--visibility",
                voltf_tests::cli::arg(&vis),
                "--out",
                voltf_tests::cli::arg(&out),
            ],
        );
        let line = String::from_utf8(output.stdout).unwrap();
        serde_json::from_str::<serde_json::Value>(line.trim()).unwrap()
    };
    let centre = run("32,24");
    let image = image::open(&out).unwrap().to_rgba8();
    let grey = |x: u32, y: u32| f64::from(image.get_pixel(x, y)[0]) / 255.0;

    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&vis).unwrap()).unwrap();
    assert_eq!(v["bins"], 256);
    assert_eq!(v["size"], serde_json::json!([64, 48]));
    let bins: Vec<f64> = v["visibility"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_f64().unwrap())
        .collect();
    assert_eq!(bins.len(), 256);
    let total: f64 = bins.iter().sum();
    let mean_opacity = v["mean_opacity"].as_f64().unwrap();
    assert!((total - mean_opacity).abs() <= 1e-9);
    let mean_grey = (0..48)
        .flat_map(|y| (0..64).map(move |x| (x, y)))
        .map(|(x, y)| grey(x, y))
        .sum::<f64>()
        / f64::from(64 * 48);
    assert!(
        (mean_opacity - mean_grey).abs() <= 0.005,
        "visibility total {mean_opacity}, the image's mean grey {mean_grey}"
    );
    // Values the TF makes transparent (below 40 of 255) are invisible.
    let invisible: f64 = bins[..39].iter().sum();
    assert!(invisible == 0.0, "{invisible} visible below 40");

    // The probe: the centre of the orbital is at least half opaque here, and its value is
    // one the TF shows; a corner ray meets nothing.
    let hit = &centre["hit"];
    assert_eq!(centre["probe"], serde_json::json!([32.0, 24.0]));
    let half = hit["kind"] == "half_opacity";
    assert_eq!(
        half,
        grey(32, 24) >= 0.5,
        "probe {hit}, grey {}",
        grey(32, 24)
    );
    assert!(hit["value"].as_f64().unwrap() > 40.0, "probe {hit}");
    let corner = run("0.5,0.5");
    assert!(
        grey(0, 0) == 0.0 && corner["hit"].is_null(),
        "corner probe {corner}"
    );
}
