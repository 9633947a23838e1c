//! End-to-end runs of the `voltf` CLI: the JSON contract of `info` and `histogram` on real files
//! and samples, raw flags, `convert`, and one-line errors with exit codes.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::path::Path;

use serde_json::Value;
use voltf_core::{Progress, Volume, io};
use voltf_tests::data::{test_data, test_file};

fn run_voltf(args: &[&str]) -> std::process::Output {
    voltf_tests::cli::run(voltf_tests::voltf_exe!(), args)
}

fn stdout_json(args: &[&str]) -> Value {
    let out = run_voltf(args);
    assert!(
        out.status.success(),
        "voltf {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "info prints one line: {text}");
    serde_json::from_str(&text).unwrap()
}

fn load(spec: &str) -> Volume {
    io::load(spec, &io::LoadOptions::default(), &Progress::new()).unwrap()
}

/// Brute-force min/max over finite voxels, independent of `Volume::range`.
fn brute_range(v: &Volume) -> (f64, f64, u64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut bad = 0;
    for i in 0..v.voxel_count() {
        let x = v.data().value_f64(i);
        if x.is_finite() {
            lo = lo.min(x);
            hi = hi.max(x);
        } else {
            bad += 1;
        }
    }
    (lo, hi, bad)
}

fn assert_info_matches(info: &Value, v: &Volume) {
    let keys: Vec<&str> = info
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    for key in ["dims", "spacing", "type", "range", "nonfinite"] {
        assert!(keys.contains(&key), "info lacks {key}: {info}");
    }
    let dims: Vec<u64> = info["dims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_u64().unwrap())
        .collect();
    assert_eq!(dims, v.dims().map(|d| d as u64));
    let spacing: Vec<f64> = info["spacing"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_f64().unwrap())
        .collect();
    for (a, b) in spacing.iter().zip(v.spacing()) {
        assert!((a - b).abs() < 1e-9, "{spacing:?} vs {:?}", v.spacing());
    }
    assert_eq!(info["type"], v.voxel_type().name());
    let (lo, hi, bad) = brute_range(v);
    assert_eq!(info["range"][0].as_f64().unwrap(), lo);
    assert_eq!(info["range"][1].as_f64().unwrap(), hi);
    assert_eq!(info["nonfinite"].as_u64().unwrap(), bad);
}

#[test]
fn info_on_real_files() {
    let nrrd = test_file("mri-head-128x128x84.nrrd");
    let info = stdout_json(&["info", nrrd.to_str().unwrap()]);
    assert_eq!(info["dims"], serde_json::json!([128, 128, 84]));
    assert_eq!(info["type"], "u8");
    assert_info_matches(&info, &load(nrrd.to_str().unwrap()));

    let nii = test_file("t1-brain.nii.gz");
    let info = stdout_json(&["info", nii.to_str().unwrap()]);
    assert_eq!(info["dims"], serde_json::json!([161, 191, 151]));
    assert_eq!(info["type"], "u8");
    assert_info_matches(&info, &load(nii.to_str().unwrap()));

    let dicom = test_data().join("dicom-brain-series");
    let info = stdout_json(&["info", dicom.to_str().unwrap()]);
    assert_eq!(info["dims"], serde_json::json!([256, 256, 20]));
    assert_eq!(info["type"], "i16");
    // Slices are 5 mm thick but their positions lie about 6.97 mm apart: spacing comes from positions.
    let dz = info["spacing"][2].as_f64().unwrap();
    assert!((6.9..7.05).contains(&dz), "{info}");
    assert_info_matches(&info, &load(dicom.to_str().unwrap()));
}

#[test]
fn info_counts_the_channels_and_gives_each_its_range() {
    // nibabel's, pynrrd's, tifffile's and zarr-python's two-channel files (tests/data/channels/make_channels.py): a ball
    // of 100 and the ramp 10·x over 20 voxels.
    for (name, ty) in [
        ("two-channel.nii.gz", "f32"),
        ("two-channel.nrrd", "u16"),
        ("two-channel.tif", "u16"),
        ("two-channel.zarr", "u16"),
    ] {
        let path = test_data().join("channels").join(name);
        let info = stdout_json(&["info", path.to_str().unwrap()]);
        assert_eq!(info["channels"], 2, "{name}: {info}");
        assert_eq!(info["type"], ty, "{name}");
        assert_eq!(info["dims"], serde_json::json!([20, 16, 12]), "{name}");
        let ranges: Vec<[f64; 2]> = serde_json::from_value(info["channel_ranges"].clone()).unwrap();
        assert_eq!(ranges, [[0.0, 100.0], [0.0, 190.0]], "{name}");
    }
    let scalar = test_file("mri-head-128x128x84.nrrd");
    let info = stdout_json(&["info", scalar.to_str().unwrap()]);
    assert_eq!(info["channels"], 1);
    assert_eq!(info["channel_ranges"], serde_json::json!([info["range"]]));

    // --channel picks one for every subcommand: the ramp's 20 values, 192 voxels each, one
    // per bin of 20 over [0, 190].
    let tif = test_data().join("channels").join("two-channel.tif");
    let tif = tif.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("h.json");
    let out = out.to_str().unwrap();
    let ran = run_voltf(&[
        "histogram",
        tif,
        "--channel",
        "1",
        "--bins",
        "20",
        "--out",
        out,
    ]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let histogram: Value = serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
    assert_eq!(histogram["range"], serde_json::json!([0, 190]));
    assert_eq!(histogram["counts"], serde_json::json!(vec![192; 20]));
    assert_eq!(
        stdout_json(&["info", tif, "--channel", "1"])["range"],
        serde_json::json!([0, 190])
    );
    assert_one_line_error(&["info", tif, "--channel", "2"], "2 channel");
    let zarr = test_data().join("formats").join("ome-v05.zarr");
    let zarr = zarr.to_str().unwrap();
    assert_one_line_error(
        &["histogram", zarr, "--channel", "1", "--out", out],
        "?channel=1",
    );
    // OME-Zarr: every channel's range, or the one the path names.
    let info = stdout_json(&["info", zarr]);
    assert_eq!(info["channels"], 2);
    let one = stdout_json(&["info", &format!("{zarr}?channel=1")]);
    assert_eq!(one["channels"], 1);
    assert_eq!(info["channel_ranges"][1], one["range"]);
    // A list of DICOM files is one channel.
    let series = test_data().join("dicom-brain-series");
    let files: Vec<String> = ["brain_001.dcm", "brain_002.dcm"]
        .iter()
        .map(|f| series.join(f).to_string_lossy().into_owned())
        .collect();
    let mut args = vec!["info", &files[0], &files[1], "--channel", "0"];
    assert_eq!(stdout_json(&args)["channels"], 1);
    args[4] = "1";
    assert_one_line_error(&args, "1 channel");
}

#[test]
fn info_on_samples() {
    for spec in [
        "sample:phantom?size=24",
        "sample:hydrogen?size=20",
        "sample:marschner-lobb?size=16",
    ] {
        let info = stdout_json(&["info", spec]);
        let n = spec.rsplit('=').next().unwrap().parse::<u64>().unwrap();
        assert_eq!(info["dims"], serde_json::json!([n, n, n]), "{spec}");
        assert_info_matches(&info, &load(spec));
    }
}

/// numpy.histogram's rule, brute force: edges by linspace, last bin closed.
fn brute_histogram(values: &[f64], bins: usize, lo: f64, hi: f64) -> Vec<u64> {
    let (lo, hi) = if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    };
    let edges: Vec<f64> = (0..=bins)
        .map(|i| {
            if i == bins {
                hi
            } else {
                lo + (hi - lo) / bins as f64 * i as f64
            }
        })
        .collect();
    let mut counts = vec![0u64; bins];
    for &x in values {
        if !x.is_finite() || x < lo || x > hi {
            continue;
        }
        // The last i with edges[i] <= x, clamped into the last bin.
        let i = edges
            .partition_point(|&e| e <= x)
            .saturating_sub(1)
            .min(bins - 1);
        counts[i] += 1;
    }
    counts
}

#[test]
fn histogram_contract() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("h.json");
    let nrrd = test_file("mri-head-128x128x84.nrrd");
    let run = run_voltf(&[
        "histogram",
        nrrd.to_str().unwrap(),
        "--bins",
        "64",
        "--gradient-bins",
        "32",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let h: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let v = load(nrrd.to_str().unwrap());
    let (lo, hi, _) = brute_range(&v);
    assert_eq!(
        h["range"],
        serde_json::json!([lo as i64, hi as i64]),
        "integer volumes give an integer range"
    );
    assert_eq!(h["bins"], 64);
    let counts: Vec<u64> = h["counts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect();
    let values: Vec<f64> = (0..v.voxel_count())
        .map(|i| v.data().value_f64(i))
        .collect();
    assert_eq!(counts, brute_histogram(&values, 64, lo, hi));

    let g = &h["gradient"];
    assert_eq!(g["bins"], 32);
    assert_eq!(g["range"][0].as_f64().unwrap(), 0.0);
    assert!(g["range"][1].as_f64().unwrap() > 0.0);
    let rows = g["counts"].as_array().unwrap();
    assert_eq!(rows.len(), 32);
    let mut per_value = vec![0u64; 64];
    for row in rows {
        let row = row.as_array().unwrap();
        assert_eq!(row.len(), 64);
        for (v, c) in row.iter().enumerate() {
            per_value[v] += c.as_u64().unwrap();
        }
    }
    // Summing the 2D histogram over gradient bins gives the 1D histogram back.
    assert_eq!(per_value, counts);

    // boundary.g: the mean |∇f| per value bin, numpy.gradient's central differences (one-sided
    // at the borders) in world units, brute force here.
    let b = &h["boundary"];
    let numbers = |key: &str| -> Vec<f64> {
        b[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (g, h_mean) = (numbers("g"), numbers("h"));
    assert_eq!((g.len(), h_mean.len()), (64, 64));
    let dims = v.dims();
    let spacing = v.spacing();
    let edges: Vec<f64> = (0..=64).map(|k| lo + (hi - lo) * k as f64 / 64.0).collect();
    let mut sums = vec![0.0f64; 64];
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let p = [x, y, z];
                let mut g2 = 0.0;
                for a in 0..3 {
                    let (mut lo_q, mut hi_q) = (p, p);
                    lo_q[a] = p[a].saturating_sub(1);
                    hi_q[a] = (p[a] + 1).min(dims[a] - 1);
                    let d = (v.value(hi_q[0], hi_q[1], hi_q[2])
                        - v.value(lo_q[0], lo_q[1], lo_q[2]))
                        / ((hi_q[a] - lo_q[a]) as f64 * spacing[a]);
                    g2 += d * d;
                }
                let value = v.value(x, y, z);
                let bin = edges
                    .partition_point(|&e| e <= value)
                    .saturating_sub(1)
                    .min(63);
                sums[bin] += g2.sqrt();
            }
        }
    }
    // An integer volume's |∇f| is taken in f32 (the README's contract): 1e-6 relative.
    for k in 0..64 {
        if counts[k] > 0 {
            let want = sums[k] / counts[k] as f64;
            assert!(
                (g[k] - want).abs() <= 1e-6 * want.max(1.0),
                "bin {k}: g {} against {want}",
                g[k]
            );
        } else {
            assert_eq!(g[k], 0.0);
        }
    }
    assert!(b["sigma"].as_f64().unwrap() > 0.0);
    assert!(h_mean.iter().all(|x| x.is_finite()));
}

#[test]
fn histogram_defaults_to_256_bins() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("h.json");
    let run = run_voltf(&[
        "histogram",
        "sample:phantom?size=16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let h: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(h["bins"], 256);
    assert_eq!(h["counts"].as_array().unwrap().len(), 256);
    assert_eq!(h["gradient"]["bins"], 256);
    assert_eq!(h["gradient"]["counts"].as_array().unwrap().len(), 256);
    let total: u64 = h["counts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .sum();
    assert_eq!(total, 16 * 16 * 16);
}

#[test]
fn raw_flags_and_convert_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let raw = dir.path().join("ramp.raw");
    let values: Vec<u16> = (0..4 * 3 * 2).map(|i| 1000 + 7 * i).collect();
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    std::fs::write(&raw, bytes).unwrap();
    let raw_s = raw.to_str().unwrap();
    let flags = [
        "--raw-dims",
        "4,3,2",
        "--raw-type",
        "u16",
        "--raw-spacing",
        "0.5,0.5,2",
        "--raw-endian",
        "big",
    ];
    let mut args = vec!["info", raw_s];
    args.extend(flags);
    let info = stdout_json(&args);
    // Two numbers where three are needed: said in words, not as a conversion failure.
    assert_one_line_error(
        &["info", raw_s, "--raw-dims", "4,3", "--raw-type", "u16"],
        "--raw-dims needs three numbers X,Y,Z, got 2",
    );
    assert_one_line_error(
        &[
            "info",
            raw_s,
            "--raw-dims",
            "4,3,2",
            "--raw-type",
            "u16",
            "--raw-spacing",
            "1,1",
        ],
        "--raw-spacing needs three numbers SX,SY,SZ, got 2",
    );
    assert_eq!(info["dims"], serde_json::json!([4, 3, 2]));
    assert_eq!(info["spacing"], serde_json::json!([0.5, 0.5, 2.0]));
    assert_eq!(info["type"], "u16");
    assert_eq!(info["range"], serde_json::json!([1000, 1000 + 7 * 23]));

    let nrrd = dir.path().join("ramp.nrrd");
    let mut args = vec!["convert", raw_s];
    args.extend(flags);
    args.extend(["--out", nrrd.to_str().unwrap(), "--gzip"]);
    let run = run_voltf(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let back = load(nrrd.to_str().unwrap());
    assert_eq!(back.data(), &voltf_core::VoxelData::U16(values));
    assert_eq!(back.spacing(), [0.5, 0.5, 2.0]);
}

fn assert_one_line_error(args: &[&str], must_contain: &str) {
    voltf_tests::cli::assert_one_line_error(voltf_tests::voltf_exe!(), args, must_contain);
}

#[test]
fn bad_input_fails_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    // A truncated attached NRRD.
    let bad = dir.path().join("short.nrrd");
    let mut bytes =
        b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n".to_vec();
    bytes.extend([0u8; 10]);
    std::fs::write(&bad, bytes).unwrap();
    assert_one_line_error(&["info", bad.to_str().unwrap()], "short.nrrd");

    let missing = dir.path().join("nope.nrrd");
    assert_one_line_error(&["info", missing.to_str().unwrap()], "nope.nrrd");
    assert_one_line_error(&["info", "sample:teapot"], "sample:teapot");

    let out_json = dir.path().join("x.json");
    assert_one_line_error(
        &[
            "histogram",
            bad.to_str().unwrap(),
            "--out",
            out_json.to_str().unwrap(),
        ],
        "short.nrrd",
    );
    assert!(!Path::new(&out_json).exists(), "no output on failure");

    // Each axis within its cap, the 2D product not (2³⁹ bytes of counts): refused before the
    // volume is read, not an allocation abort.
    assert_one_line_error(
        &[
            "histogram",
            "sample:hydrogen?size=8",
            "--bins",
            "65536",
            "--gradient-bins",
            "8192",
            "--out",
            out_json.to_str().unwrap(),
        ],
        "--gradient-bins 8192",
    );
    assert!(!Path::new(&out_json).exists(), "no output on failure");

    // A spacing whose world-unit gradients would overflow (|∇f|² past f64 at 10⁻³⁰⁰), or too
    // large for the renderer's f32 extents: one line, no output, from either end of the range.
    for spacing in ["1e-300,1e-300,1e-300", "1e21,1,1", "0.5,1e-21,1"] {
        assert_one_line_error(
            &[
                "histogram",
                "sample:phantom?size=8",
                "--spacing",
                spacing,
                "--out",
                out_json.to_str().unwrap(),
            ],
            "must be from 1e-20 to 1e20",
        );
        assert!(!Path::new(&out_json).exists(), "no output on failure");
    }
    // The bounds themselves are fine, and give finite histograms.
    voltf_tests::cli::run_ok(
        voltf_tests::voltf_exe!(),
        &[
            "histogram",
            "sample:phantom?size=8",
            "--spacing",
            "1e-20,1e-20,1e-20",
            "--out",
            out_json.to_str().unwrap(),
        ],
    );
    let tiny: Value = serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    let gradient_max = tiny["gradient"]["range"][1].as_f64().unwrap();
    assert!(
        gradient_max.is_finite() && gradient_max > 1e20,
        "{gradient_max}"
    );

    // Bad arguments are clap's business: exit code 2.
    let out = run_voltf(&["histogram", "sample:phantom", "--bins", "zero"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn hostile_files_are_refused() {
    let dir = test_data().join("hostile");
    // The control, built like the DICOM files below: readable, so their failures are theirs.
    let control = dir.join("dicom-valid.dcm");
    let info = stdout_json(&["info", control.to_str().unwrap()]);
    assert_eq!(info["dims"], serde_json::json!([4, 3, 1]));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md" && n != "dicom-valid.dcm")
        .collect();
    names.sort();
    assert_eq!(names.len(), 8, "{names:?}");
    for name in names {
        let path = dir.join(&name);
        let path = path.to_str().unwrap();
        let args: Vec<&str> = if Path::new(&name).extension().is_some_and(|e| e == "json") {
            vec!["preset", "show", path]
        } else {
            vec!["info", path]
        };
        assert_one_line_error(&args, &name);
    }
}

#[test]
fn suggest_emphasises_the_phantoms_boundaries_not_its_materials() {
    use voltf_core::sample::phantom::{AIR, BONE, ORGAN, TISSUE};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("suggested.json");
    let run = run_voltf(&[
        "suggest",
        "sample:phantom",
        "--2d",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.starts_with("suggest: sigma "), "{stdout}");
    // The preset reads back, and its opacity is the emphasis: clear at the large homogeneous
    // materials, opaque near the air–tissue boundary's centre (their mean value).
    let presets =
        voltf_core::preset::native::read(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let preset = &presets[0].preset;
    let [lo, hi] = preset.value_range.unwrap();
    let lut = preset.tf1d.lut([lo, hi], 4096);
    let alpha_at = |v: f64| {
        let k = (((v - lo) / (hi - lo)) * 4096.0).floor().clamp(0.0, 4095.0) as usize;
        f64::from(lut.rgba[k][3])
    };
    for material in [AIR, TISSUE, ORGAN, BONE] {
        let a = alpha_at(material);
        assert!(
            a < 0.1 * 0.6,
            "opacity {a} inside the material at {material}"
        );
    }
    let skin = 0.5 * (AIR + TISSUE);
    let best = (-3..=3)
        .map(|k| alpha_at(skin + f64::from(k) * (hi - lo) / 256.0))
        .fold(0.0, f64::max);
    assert!(
        best > 0.5 * 0.6,
        "the air–tissue boundary gets opacity {best}"
    );
    // --2d: one widget per strong boundary line (the output names them), the 2D TF the
    // technique.
    let lines: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("boundary: "))
        .collect();
    let strong = lines.iter().filter(|l| l.ends_with(", strong")).count();
    assert!(lines.len() >= 2 && strong >= 2, "{stdout}");
    assert_eq!(preset.tf2d.widgets.len(), strong);
    assert_eq!(preset.render.technique, voltf_core::preset::Technique::Tf2d);
}

/// `histogram --time`: one line on stdout per run, with the volume's size, the whole time and
/// each pass, in the whole-volume and the streamed path; the JSON is the one written without it.
#[test]
fn histogram_time_reports_each_pass_in_both_paths() {
    let dir = tempfile::tempdir().unwrap();
    let zarr = test_file("formats/ome-v04.zarr");
    for (streamed, passes) in [
        (false, &["load ", "1D ", "2D ", "boundary "][..]),
        (true, &["open ", "range pass ", "counting pass "][..]),
    ] {
        let plain = dir.path().join("plain.json");
        let timed = dir.path().join("timed.json");
        let mut args = vec!["histogram", zarr.to_str().unwrap()];
        if streamed {
            args.push("--streamed");
        }
        let quiet = run_voltf(&[&args[..], &["--out", plain.to_str().unwrap()]].concat());
        assert!(
            quiet.status.success() && quiet.stdout.is_empty(),
            "{quiet:?}"
        );
        let run = run_voltf(&[&args[..], &["--out", timed.to_str().unwrap(), "--time"]].concat());
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let stdout = String::from_utf8(run.stdout).unwrap();
        let lines: Vec<&str> = stdout.lines().collect();
        assert_eq!(lines.len(), 1, "{stdout}");
        assert!(
            lines[0].starts_with("histogram: 32×24×16 voxels in ")
                && lines[0].contains("M voxels/s"),
            "{stdout}"
        );
        for pass in passes {
            assert!(lines[0].contains(pass), "{pass:?} missing: {stdout}");
        }
        assert_eq!(
            std::fs::read_to_string(&plain).unwrap(),
            std::fs::read_to_string(&timed).unwrap()
        );
    }
}

/// `suggest --statistics FILE` takes the histogram and boundary statistics from a `histogram`
/// file (as a cluster writes it) and makes the suggestion the image itself gives; a file
/// without the boundary cells is a one-line error naming it.
#[test]
fn suggest_from_a_statistics_file_equals_suggest_from_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let mri = test_file("mri-head-128x128x84.nrrd");
    let mri = mri.to_str().unwrap();
    let (stats, direct, via) = (
        dir.path().join("h.json"),
        dir.path().join("direct.json"),
        dir.path().join("via.json"),
    );
    let arg = |p: &Path| p.to_str().unwrap().to_owned();
    let ok = |args: &[&str]| {
        let run = run_voltf(args);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        String::from_utf8_lossy(&run.stdout).into_owned()
    };
    ok(&["histogram", mri, "--bins", "128", "--out", &arg(&stats)]);
    let printed = ok(&[
        "suggest",
        mri,
        "--bins",
        "128",
        "--2d",
        "--out",
        &arg(&direct),
    ]);
    let printed_via = ok(&[
        "suggest",
        mri,
        "--2d",
        "--statistics",
        &arg(&stats),
        "--out",
        &arg(&via),
    ]);
    assert_eq!(printed, printed_via);
    assert_eq!(
        std::fs::read_to_string(&direct).unwrap(),
        std::fs::read_to_string(&via).unwrap()
    );
    let old = dir.path().join("old.json");
    std::fs::write(
        &old,
        r#"{"range": [0, 1], "bins": 1, "counts": [3], "boundary": {}}"#,
    )
    .unwrap();
    voltf_tests::cli::assert_one_line_error(
        voltf_tests::voltf_exe!(),
        &[
            "suggest",
            mri,
            "--statistics",
            &arg(&old),
            "--out",
            &arg(&via),
        ],
        "old.json",
    );
}
