//! End-to-end runs of `voltf preset list|show|convert|lut` on the real ParaView file and on
//! presets written here, checked against hand-computed values and the library's own reader.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::path::Path;

use voltf_core::preset::{PresetFormat, files, native};
use voltf_tests::data::test_file;

fn run_voltf(args: &[&str]) -> std::process::Output {
    voltf_tests::cli::run(voltf_tests::voltf_exe!(), args)
}

fn ok_stdout(args: &[&str]) -> String {
    String::from_utf8(voltf_tests::cli::run_ok(voltf_tests::voltf_exe!(), args).stdout).unwrap()
}

fn one_line_error(args: &[&str], must_contain: &str) {
    voltf_tests::cli::assert_one_line_error(voltf_tests::voltf_exe!(), args, must_contain);
}

fn paraview_sample() -> String {
    test_file("paraview-colormaps-sample.json")
        .to_string_lossy()
        .into_owned()
}

fn s(p: &Path) -> &str {
    voltf_tests::cli::arg(p)
}

#[test]
fn list_prints_names_in_file_order() {
    let out = ok_stdout(&["preset", "list", &paraview_sample()]);
    let names: Vec<&str> = out.lines().collect();
    assert_eq!(
        names,
        [
            "Cool to Warm",
            "Black-Body Radiation",
            "X Ray",
            "jet",
            "Viridis (matplotlib)"
        ]
    );
}

#[test]
fn show_prints_the_selected_preset_as_native_json() {
    let out = ok_stdout(&["preset", "show", &paraview_sample(), "--name", "X Ray"]);
    let shown = native::read(&out).unwrap().remove(0).preset;
    assert_eq!(shown.name, "X Ray");
    // X Ray is white at 0 and black at 1 in the file.
    let xs: Vec<(f64, [f64; 3])> = shown.tf1d.colors.iter().map(|c| (c.x, c.rgb)).collect();
    assert_eq!(xs, [(0.0, [1.0; 3]), (1.0, [0.0; 3])]);
    // Without --name, the first preset.
    let out = ok_stdout(&["preset", "show", &paraview_sample()]);
    assert_eq!(native::read(&out).unwrap()[0].preset.name, "Cool to Warm");
}

#[test]
fn convert_paraview_to_native_and_back() {
    let dir = tempfile::tempdir().unwrap();
    let native_path = dir.path().join("jet.json");
    let paraview_path = dir.path().join("jet-paraview.json");
    ok_stdout(&[
        "preset",
        "convert",
        &paraview_sample(),
        s(&native_path),
        "--name",
        "jet",
    ]);
    let expected = files::load(
        &test_file("paraview-colormaps-sample.json"),
        None,
        Some("jet"),
    )
    .unwrap()
    .preset;
    let converted = files::load(&native_path, Some(PresetFormat::Native), None)
        .unwrap()
        .preset;
    assert_eq!(converted, expected);
    ok_stdout(&[
        "preset",
        "convert",
        s(&native_path),
        s(&paraview_path),
        "--to",
        "paraview",
    ]);
    let text = std::fs::read_to_string(&paraview_path).unwrap();
    assert!(
        text.trim_start().starts_with('['),
        "ParaView files are arrays"
    );
    let back = files::load(&paraview_path, None, None).unwrap().preset;
    assert_eq!(back.tf1d, expected.tf1d);
    assert_eq!(back.name, "jet");
}

#[test]
fn convert_writes_each_format_its_extension_names() {
    let dir = tempfile::tempdir().unwrap();
    let source = dir.path().join("ramp.json");
    std::fs::write(&source, RAMP).unwrap();
    for (file, format) in [
        ("ramp.xml", PresetFormat::SlicerXml),
        ("ramp.vp.json", PresetFormat::SlicerVpJson),
        ("ramp.tfi", PresetFormat::Voreen),
        ("ramp.itf", PresetFormat::Inviwo),
    ] {
        let out = dir.path().join(file);
        ok_stdout(&["preset", "convert", s(&source), s(&out)]);
        let text = std::fs::read_to_string(&out).unwrap();
        assert_eq!(
            voltf_core::preset::format::detect(&out, &text).unwrap(),
            format
        );
        // The ramp is linear in RGB: every format holds it (Voreen to the nearest byte).
        let back = files::load(&out, None, None).unwrap().preset;
        for k in 0..=100 {
            let x = f64::from(k);
            let [r, _, _, a] = back.tf1d.rgba_at(x);
            assert!(
                (r - x / 100.0).abs() <= 0.5 / 255.0 + 1e-9,
                "{file} at {x}: {r}"
            );
            assert!(
                (a - x / 100.0).abs() <= 0.5 / 255.0 + 1e-9,
                "{file} at {x}: {a}"
            );
        }
    }
}

/// A preset whose 1D TF is known in closed form: colour ramps black → white and opacity 0 → 1
/// linearly over [0, 100].
const RAMP: &str = r#"{"format": "voltf-preset", "version": 1, "name": "ramp",
  "tf1d": {"colors": [{"x": 0, "rgb": [0, 0, 0]}, {"x": 100, "rgb": [1, 1, 1]}],
           "opacity": [{"x": 0, "a": 0}, {"x": 100, "a": 1}]}}"#;

fn read_f32s(path: &Path) -> Vec<f32> {
    voltf_tests::cli::read_f32_le(path)
}

#[test]
fn lut_writes_texel_centres_as_little_endian_f32() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, RAMP).unwrap();
    let out = dir.path().join("lut.f32");
    ok_stdout(&[
        "preset",
        "lut",
        s(&preset),
        "--size",
        "4",
        "--range",
        "0",
        "100",
        "--out",
        s(&out),
    ]);
    // Texel centres x = 0 + 100 (k + 0.5) / 4 = 12.5, 37.5, 62.5, 87.5; the ramp's value there
    // is x / 100 on every channel.
    let values = read_f32s(&out);
    let expected: Vec<f32> = [0.125f32, 0.375, 0.625, 0.875]
        .iter()
        .flat_map(|&v| [v; 4])
        .collect();
    assert_eq!(values, expected);
    // A range wider than the nodes clamps to the end values: centres at -50 and 150.
    ok_stdout(&[
        "preset",
        "lut",
        s(&preset),
        "--size",
        "2",
        "--range",
        "-100",
        "200",
        "--out",
        s(&out),
    ]);
    assert_eq!(read_f32s(&out), [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
}

#[test]
fn lut_places_relative_presets_on_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("rel.json");
    std::fs::write(
        &preset,
        RAMP.replace(
            r#""name": "ramp","#,
            r#""name": "rel", "positions": "relative","#,
        )
        .replace(r#""x": 100"#, r#""x": 1"#),
    )
    .unwrap();
    let out = dir.path().join("lut.f32");
    ok_stdout(&[
        "preset",
        "lut",
        s(&preset),
        "--size",
        "2",
        "--range",
        "1000",
        "3000",
        "--out",
        s(&out),
    ]);
    // Nodes at 1000 and 3000; centres at 1500 and 2500 → 0.25 and 0.75.
    assert_eq!(
        read_f32s(&out),
        [0.25, 0.25, 0.25, 0.25, 0.75, 0.75, 0.75, 0.75]
    );
}

#[test]
fn tuvok_export_rasterizes_the_tf() {
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, RAMP).unwrap();
    let out = dir.path().join("ramp.1dt");
    ok_stdout(&["preset", "convert", s(&preset), s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let n: usize = lines.next().unwrap().trim().parse().unwrap();
    assert!(n >= 2);
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), n);
    // A linear ramp stays a linear ramp: every row has equal channels, increasing.
    for pair in rows.windows(2) {
        assert!(pair[1][0] >= pair[0][0]);
    }
    for row in &rows {
        assert_eq!(row.len(), 4);
        assert!((row[0] - row[3]).abs() < 1e-6, "{row:?}");
    }
    assert!(rows[0][3] < 0.01 && rows[n - 1][3] > 0.99);
}

#[test]
fn preset_errors_are_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.json");
    one_line_error(&["preset", "list", s(&missing)], "missing.json");
    one_line_error(
        &["preset", "show", &paraview_sample(), "--name", "Rainbow"],
        "Viridis (matplotlib)",
    );
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{"format": "voltf-preset", "version": 1, "tf1d": {"colours": []}}"#,
    )
    .unwrap();
    one_line_error(&["preset", "show", s(&bad)], "colours");
    let newer = dir.path().join("newer.json");
    std::fs::write(&newer, r#"{"format": "voltf-preset", "version": 9}"#).unwrap();
    one_line_error(&["preset", "show", s(&newer)], "version 9");
    let ramp = dir.path().join("ramp.json");
    std::fs::write(&ramp, RAMP).unwrap();
    let xml = dir.path().join("no-such-folder/out.xml");
    one_line_error(&["preset", "convert", s(&ramp), s(&xml)], "out.xml");
    assert!(!xml.exists(), "nothing written on failure");
    // An unknown format name is a usage error (exit 2).
    let out = run_voltf(&["preset", "list", &paraview_sample(), "--from", "blender"]);
    assert_eq!(out.status.code(), Some(2));
}
