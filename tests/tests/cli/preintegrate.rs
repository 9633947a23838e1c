//! End-to-end runs of `voltf preintegrate`: the raw layout and size, bit-equality with the
//! library's `preintegrate_tf` on the same inputs, a hand-computed entry, the PNG's orientation,
//! the range defaults, an imported ParaView preset, and the one-line errors.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::path::Path;

use voltf_core::Progress;
use voltf_core::preint::{PreintParams, PreintegrationMode, preintegrate_tf};
use voltf_core::preset::files;
use voltf_tests::data::test_file;

fn run_voltf(args: &[&str]) -> std::process::Output {
    voltf_tests::cli::run(voltf_tests::voltf_exe!(), args)
}

fn ok_run(args: &[&str]) -> std::process::Output {
    voltf_tests::cli::run_ok(voltf_tests::voltf_exe!(), args)
}

fn one_line_error(args: &[&str], must_contain: &str) {
    voltf_tests::cli::assert_one_line_error(voltf_tests::voltf_exe!(), args, must_contain);
}

fn s(p: &Path) -> &str {
    voltf_tests::cli::arg(p)
}

fn read_f32s(path: &Path) -> Vec<f32> {
    voltf_tests::cli::read_f32_le(path)
}

/// Entry (i, j) of a raw table of side `n`: offset ((j·N) + i)·4 floats.
fn entry(values: &[f32], n: usize, i: usize, j: usize) -> [f32; 4] {
    let k = (j * n + i) * 4;
    [values[k], values[k + 1], values[k + 2], values[k + 3]]
}

/// Colour red at 0 → blue at 100, opacity 0.6 → 0.9 → 0.5 (uneven): the segment attenuates
/// itself, so the front colour dominates and the table is not symmetric, while α only depends
/// on the (symmetric) optical depth.
const ASYMMETRIC: &str = r#"{"format": "voltf-preset", "version": 1, "name": "asym",
  "value_range": [0, 100],
  "tf1d": {"colors": [{"x": 0, "rgb": [1, 0, 0]}, {"x": 100, "rgb": [0, 0, 1]}],
           "opacity": [{"x": 0, "a": 0.6}, {"x": 60, "a": 0.9}, {"x": 100, "a": 0.5}]}}"#;

/// A constant TF: a = 0.5, colour (1, 0.5, 0.25), over [0, 1].
const CONSTANT: &str = r#"{"format": "voltf-preset", "version": 1, "name": "const",
  "value_range": [0, 1],
  "tf1d": {"colors": [{"x": 0.5, "rgb": [1, 0.5, 0.25]}], "opacity": [{"x": 0.5, "a": 0.5}]}}"#;

fn write_preset(dir: &Path, file: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

/// What the CLI should compute, through the library: the preset resolved on `range`, its TF as
/// a table of max(N, 1024) entries, the preset's iso-surfaces and opacity unit distance.
fn library_table(
    preset_path: &Path,
    name: Option<&str>,
    size: usize,
    mode: PreintegrationMode,
    clamp: bool,
    step: f64,
    range: [f64; 2],
) -> Vec<f32> {
    let preset = files::load(preset_path, None, name)
        .unwrap()
        .preset
        .resolved(range);
    let params = PreintParams {
        opacity_unit_distance: preset.opacity_unit_distance,
        mode,
        clamp_fast: clamp,
        ..PreintParams::new(size, range, step)
    };
    preintegrate_tf(&preset.tf1d, &preset.iso, &params, &Progress::new())
        .unwrap()
        .rgba
        .into_iter()
        .flatten()
        .collect()
}

#[test]
fn raw_output_is_the_library_table_in_the_documented_layout() {
    let dir = tempfile::tempdir().unwrap();
    let preset = write_preset(dir.path(), "asym.json", ASYMMETRIC);
    let out = dir.path().join("table.f32");
    let n = 32;
    for (mode, mode_name) in [
        (PreintegrationMode::Exact, "exact"),
        (PreintegrationMode::Fast, "fast"),
    ] {
        ok_run(&[
            "preintegrate",
            "--preset",
            s(&preset),
            "--size",
            "32",
            "--mode",
            mode_name,
            "--step",
            "1.5",
            "--out",
            s(&out),
        ]);
        assert_eq!(std::fs::metadata(&out).unwrap().len(), (n * n * 16) as u64);
        let values = read_f32s(&out);
        let expected = library_table(&preset, None, n, mode, false, 1.5, [0.0, 100.0]);
        assert_eq!(
            values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            expected.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "{mode_name}: bit-equal to the library"
        );
    }
    // Exact: the layout puts (i, j) at j·N + i. Front red, back blue against front blue,
    // back red: the colours differ, the opacities agree.
    ok_run(&[
        "preintegrate",
        "--preset",
        s(&preset),
        "--size",
        "32",
        "--mode",
        "exact",
        "--step",
        "1.5",
        "--out",
        s(&out),
    ]);
    let values = read_f32s(&out);
    let red_front = entry(&values, n, 0, n - 1);
    let blue_front = entry(&values, n, n - 1, 0);
    assert!(
        red_front[0] > red_front[2] && blue_front[2] > blue_front[0],
        "front colour dominates: {red_front:?} {blue_front:?}"
    );
    for j in 0..n {
        for i in 0..n {
            let (a, b) = (entry(&values, n, i, j)[3], entry(&values, n, j, i)[3]);
            assert!(
                (a - b).abs() <= 1e-6,
                "α({i}, {j}) = {a} vs α({j}, {i}) = {b}"
            );
        }
    }
    // Premultiplied: colour never exceeds α in exact mode.
    for k in 0..n * n {
        let e = &values[4 * k..4 * k + 4];
        assert!(e[..3].iter().all(|&c| c <= e[3] + 1e-6), "{e:?}");
    }
}

#[test]
fn constant_tf_matches_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let preset = write_preset(dir.path(), "const.json", CONSTANT);
    let out = dir.path().join("table.f32");
    let run = ok_run(&[
        "preintegrate",
        "--preset",
        s(&preset),
        "--size",
        "8",
        "--mode",
        "exact",
        "--step",
        "2",
        "--time",
        "--out",
        s(&out),
    ]);
    // σ = −ln(1 − 0.5)/1, so α = 1 − exp(−2σ) = 1 − 0.5² = 0.75, and C = c·α for a constant c:
    // within 1e-6 on the diagonal (one bin), and within f32 compositing round-off (1e-5) off it,
    // where an entry composites up to N − 1 bins.
    let values = read_f32s(&out);
    let expected = [0.75f32, 0.375, 0.1875, 0.75];
    for j in 0..8 {
        for i in 0..8 {
            let e = entry(&values, 8, i, j);
            let tolerance = if i == j { 1e-6 } else { 1e-5 };
            for (got, want) in e.iter().zip(expected) {
                assert!((got - want).abs() <= tolerance, "({i}, {j}): {e:?}");
            }
        }
    }
    // --time prints exactly one line on stdout.
    let stdout = String::from_utf8(run.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    let rest = lines[0]
        .strip_prefix("preintegrate: 8×8 exact in ")
        .unwrap_or_else(|| panic!("{stdout}"));
    let ms = rest.strip_suffix(" ms").unwrap();
    assert!(ms.parse::<f64>().unwrap() >= 0.0);
    assert_eq!(ms.split('.').nth(1).map(str::len), Some(2), "{stdout}");
}

#[test]
fn png_puts_front_on_x_and_back_upwards() {
    let dir = tempfile::tempdir().unwrap();
    let preset = write_preset(dir.path(), "asym.json", ASYMMETRIC);
    let raw = dir.path().join("table.f32");
    let png = dir.path().join("table.png");
    let n = 16;
    for out in [&raw, &png] {
        ok_run(&[
            "preintegrate",
            "--preset",
            s(&preset),
            "--size",
            "16",
            "--step",
            "1",
            "--out",
            s(out),
        ]);
    }
    let values = read_f32s(&raw);
    let image = image::open(&png).unwrap();
    assert_eq!(image.color(), image::ColorType::Rgba8);
    let image = image.to_rgba8();
    assert_eq!(image.dimensions(), (16, 16));
    // Pixel (x, y) is entry (x, N − 1 − y) with straight alpha: C/α and α in 8 bits.
    for y in 0..n {
        for x in 0..n {
            let e = entry(&values, n, x, n - 1 - y);
            let alpha = e[3].clamp(0.0, 1.0);
            let level = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round();
            let colour = |c: f32| if alpha > 0.0 { level(c / alpha) } else { 0.0 };
            let want = [colour(e[0]), colour(e[1]), colour(e[2]), level(alpha)];
            let got = image.get_pixel(x as u32, y as u32).0;
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (f32::from(*g) - w).abs() <= 1.0,
                    "pixel ({x}, {y}): {got:?} vs {want:?}"
                );
            }
        }
    }
    // Top left is front low (red), back high: the red-front entry (0, N − 1).
    let top_left = image.get_pixel(0, 0).0;
    let bottom_right = image.get_pixel(15, 15).0;
    assert!(top_left[0] > top_left[2], "{top_left:?}");
    assert!(bottom_right[2] > bottom_right[0], "{bottom_right:?}");
}

#[test]
fn range_defaults_to_value_range_then_node_span() {
    let dir = tempfile::tempdir().unwrap();
    let with_range = write_preset(dir.path(), "asym.json", ASYMMETRIC);
    let spanless = write_preset(
        dir.path(),
        "span.json",
        &ASYMMETRIC
            .replace(r#""value_range": [0, 100],"#, "")
            .replace(r#""x": 0, "rgb""#, r#""x": 10, "rgb""#)
            .replace(r#""x": 0, "a""#, r#""x": 20, "a""#),
    );
    let default_out = dir.path().join("default.f32");
    let explicit_out = dir.path().join("explicit.f32");
    for (preset, lo, hi) in [(&with_range, "0", "100"), (&spanless, "10", "100")] {
        let base = [
            "preintegrate",
            "--preset",
            s(preset),
            "--size",
            "8",
            "--step",
            "1",
        ];
        ok_run(&[&base[..], &["--out", s(&default_out)]].concat());
        ok_run(&[&base[..], &["--range", lo, hi, "--out", s(&explicit_out)]].concat());
        assert_eq!(
            std::fs::read(&default_out).unwrap(),
            std::fs::read(&explicit_out).unwrap(),
            "{}",
            preset.display()
        );
    }
    // The node span of `span.json` is [10, 100] (colour nodes at 10 and 100, opacity from
    // 20): another range gives another table.
    ok_run(&[
        "preintegrate",
        "--preset",
        s(&spanless),
        "--size",
        "8",
        "--step",
        "1",
        "--range",
        "0",
        "100",
        "--out",
        s(&explicit_out),
    ]);
    assert_ne!(
        std::fs::read(&default_out).unwrap(),
        std::fs::read(&explicit_out).unwrap()
    );
    // Nodes all at one value and no value_range: no range to default to.
    let point = write_preset(
        dir.path(),
        "point.json",
        &CONSTANT.replace(r#""value_range": [0, 1],"#, ""),
    );
    one_line_error(
        &[
            "preintegrate",
            "--preset",
            s(&point),
            "--step",
            "1",
            "--out",
            s(&default_out),
        ],
        "--range",
    );
}

#[test]
fn paraview_colour_map_without_opacity_is_transparent() {
    let dir = tempfile::tempdir().unwrap();
    let paraview = test_file("paraview-colormaps-sample.json");
    let out = dir.path().join("jet.f32");
    ok_run(&[
        "preintegrate",
        "--preset",
        s(&paraview),
        "--name",
        "jet",
        "--size",
        "16",
        "--step",
        "1",
        "--out",
        s(&out),
    ]);
    let values = read_f32s(&out);
    assert_eq!(values.len(), 16 * 16 * 4);
    // No opacity nodes: σ = 0 everywhere, so nothing is emitted or absorbed.
    assert!(values.iter().all(|&v| v == 0.0));
    let preset = files::load(&paraview, None, Some("jet")).unwrap().preset;
    let range = preset.value_range.or(preset.tf1d.node_span()).unwrap();
    let expected = library_table(
        &paraview,
        Some("jet"),
        16,
        PreintegrationMode::Exact,
        false,
        1.0,
        range,
    );
    assert_eq!(values, expected);
}

#[test]
fn fast_mode_notes_bleeding_and_clamps_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let preset = write_preset(dir.path(), "const.json", CONSTANT);
    let out = dir.path().join("fast.f32");
    let base = [
        "preintegrate",
        "--preset",
        s(&preset),
        "--size",
        "8",
        "--mode",
        "fast",
        "--step",
        "2",
    ];
    for clamp in [false, true] {
        let flags: &[&str] = if clamp { &["--clamp"] } else { &[] };
        let run = ok_run(&[&base[..], flags, &["--out", s(&out)]].concat());
        assert!(run.stdout.is_empty());
        let stderr = String::from_utf8(run.stderr).unwrap();
        assert!(
            stderr.lines().any(|l| l.contains("of 64 entries bleed")),
            "{stderr}"
        );
        let expected = library_table(
            &preset,
            None,
            8,
            PreintegrationMode::Fast,
            clamp,
            2.0,
            [0.0, 1.0],
        );
        assert_eq!(read_f32s(&out), expected, "clamp {clamp}");
        if clamp {
            for e in read_f32s(&out).chunks_exact(4) {
                assert!(e[..3].iter().all(|&c| c <= e[3]), "{e:?}");
            }
        }
    }
}

#[test]
fn preintegrate_errors() {
    let dir = tempfile::tempdir().unwrap();
    let preset = write_preset(dir.path(), "const.json", CONSTANT);
    let out = dir.path().join("out.f32");
    let missing = dir.path().join("missing.json");
    one_line_error(
        &[
            "preintegrate",
            "--preset",
            s(&missing),
            "--step",
            "1",
            "--out",
            s(&out),
        ],
        "missing.json",
    );
    one_line_error(
        &[
            "preintegrate",
            "--preset",
            s(&preset),
            "--step",
            "1",
            "--range",
            "5",
            "1",
            "--out",
            s(&out),
        ],
        "--range 5 1",
    );
    one_line_error(
        &[
            "preintegrate",
            "--preset",
            s(&test_file("paraview-colormaps-sample.json")),
            "--name",
            "Rainbow",
            "--step",
            "1",
            "--out",
            s(&out),
        ],
        "Viridis (matplotlib)",
    );
    // Numbers whose arithmetic overflows: an error, never a table of NaN or ∞ with exit 0.
    for (extra, must) in [
        (&["--step", "1e300", "--mode", "exact"][..], "not be finite"),
        (&["--step", "1e39", "--mode", "fast"][..], "not be finite"),
        (&["--step", "1", "--range", "-1e308", "1e308"][..], "range"),
    ] {
        let mut args = vec!["preintegrate", "--preset", s(&preset), "--size", "16"];
        args.extend(extra);
        args.extend(["--out", s(&out)]);
        one_line_error(&args, must);
    }
    // Ten thousand iso-surfaces: refused at load with the cap, not a gigabyte allocation.
    let many: Vec<String> = (0..10_000)
        .map(|k| {
            format!(
                r#"{{"value": {}, "front": [1, 0, 0, 1], "back": [0, 0, 1, 1]}}"#,
                f64::from(k) / 100.0
            )
        })
        .collect();
    let crowded = write_preset(
        dir.path(),
        "crowded.json",
        &ASYMMETRIC.replace(
            r#""tf1d""#,
            &format!(r#""iso": [{}], "tf1d""#, many.join(", ")),
        ),
    );
    one_line_error(
        &[
            "preintegrate",
            "--preset",
            s(&crowded),
            "--size",
            "16",
            "--step",
            "1",
            "--out",
            s(&out),
        ],
        "at most 256",
    );
    assert!(!out.exists(), "nothing written on failure");
    // Usage errors exit 2: sizes outside 2..=4096, a non-positive step, an unknown mode.
    for bad in [
        ["--size", "1"],
        ["--size", "5000"],
        ["--step", "-1"],
        ["--mode", "slow"],
    ] {
        let mut args = vec!["preintegrate", "--preset", s(&preset), "--out", s(&out)];
        if bad[0] != "--step" {
            args.extend(["--step", "1"]);
        }
        args.extend(bad);
        let run = run_voltf(&args);
        assert_eq!(run.status.code(), Some(2), "{bad:?}");
    }
    assert!(!out.exists());
}

#[test]
fn iso_surfaces_are_painted_unless_no_iso() {
    let dir = tempfile::tempdir().unwrap();
    let preset = write_preset(
        dir.path(),
        "iso.json",
        &ASYMMETRIC.replace(
            r#""tf1d""#,
            r#""iso": [{"value": 50, "front": [0, 1, 0, 1], "back": [1, 1, 0, 1], "enabled": true}],
  "tf1d""#,
        ),
    );
    let out = dir.path().join("iso.f32");
    let base = [
        "preintegrate",
        "--preset",
        s(&preset),
        "--size",
        "16",
        "--step",
        "1",
    ];
    ok_run(&[&base[..], &["--out", s(&out)]].concat());
    let with_iso = read_f32s(&out);
    let expected = library_table(
        &preset,
        None,
        16,
        PreintegrationMode::Exact,
        false,
        1.0,
        [0.0, 100.0],
    );
    assert_eq!(with_iso, expected);
    ok_run(&[&base[..], &["--no-iso", "--out", s(&out)]].concat());
    let without = read_f32s(&out);
    let plain = write_preset(dir.path(), "plain.json", ASYMMETRIC);
    let expected = library_table(
        &plain,
        None,
        16,
        PreintegrationMode::Exact,
        false,
        1.0,
        [0.0, 100.0],
    );
    assert_eq!(without, expected);
    // Segments that cross 50 (front below, back above) show the opaque iso-surface.
    assert_ne!(with_iso, without);
    let crossing = entry(&with_iso, 16, 0, 15);
    assert!((crossing[3] - 1.0).abs() < 1e-6, "{crossing:?}");
}
