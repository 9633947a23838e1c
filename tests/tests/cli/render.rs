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
fn a_volume_over_the_texture_budget_is_downsampled_with_a_note() {
    if test_gpu("a_volume_over_the_texture_budget_is_downsampled_with_a_note").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, PRESET).unwrap();
    let out = dir.path().join("small.png");
    // 32³ u8 voxels are 32 KiB; a 10 KiB budget needs a factor of 2 (16³ = 4 KiB).
    let result = run_voltf(&[
        "render",
        "sample:hydrogen?size=32",
        "--preset",
        s(&preset),
        "--technique",
        "post",
        "--size",
        "32x32",
        "--adapter",
        "cpu",
        "--max-texture-mib",
        "0.01",
        "--out",
        s(&out),
    ]);
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("note: ") && l.contains("downsampled by 2 to 16×16×16")),
        "{err}"
    );
    // The gradient texture (eight bytes per voxel) does not fit either: said, not hidden.
    assert!(
        err.lines()
            .any(|l| l.starts_with("note: ") && l.contains("gradients by central differences")),
        "{err}"
    );
    assert_eq!(image::open(&out).unwrap().to_rgba8().dimensions(), (32, 32));
}

#[test]
fn clip_outline_light_and_filter_flags_change_the_frame() {
    if test_gpu("clip_outline_light_and_filter_flags_change_the_frame").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, PRESET).unwrap();
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(format!("{name}.png"));
        let mut args = vec![
            "render",
            "sample:hydrogen?size=32",
            "--preset",
            s(&preset),
            "--technique",
            "post",
            "--size",
            "48x48",
            "--azimuth",
            "0",
            "--elevation",
            "0",
            "--adapter",
            "cpu",
            "--out",
            s(&out),
        ];
        args.extend(extra);
        let result = run_voltf(&args);
        assert!(
            result.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&result.stderr)
        );
        image::open(&out).unwrap().to_rgba8()
    };
    let plain = render("plain", &[]);
    // Rays through the left half of the image stay at x < ½: clipped away.
    let clipped = render("clipped", &["--clip", "0.5,0,0,1,1,1"]);
    let left_content = (0..48)
        .flat_map(|y| (0..24).map(move |x| (x, y)))
        .filter(|&(x, y)| clipped.get_pixel(x, y).0 != [0, 0, 0, 255])
        .count();
    let plain_left = (0..48)
        .flat_map(|y| (0..24).map(move |x| (x, y)))
        .filter(|&(x, y)| plain.get_pixel(x, y).0 != [0, 0, 0, 255])
        .count();
    assert_eq!(left_content, 0);
    assert!(plain_left > 100, "{plain_left}");
    // The outline colours pixels the plain frame leaves black (the box is larger than the
    // orbital).
    let outlined = render("outlined", &["--outline", "0,1,0"]);
    let green = outlined
        .pixels()
        .zip(plain.pixels())
        .filter(|(o, p)| o.0[1] > p.0[1] + 100)
        .count();
    assert!(green > 50, "{green} outline pixels");
    // A side light makes one half brighter than the other; the headlight does not.
    let half_sums = |image: &image::RgbaImage| {
        let sum = |xs: std::ops::Range<u32>| -> u64 {
            xs.flat_map(|x| (0..48).map(move |y| (x, y)))
                .map(|(x, y)| u64::from(image.get_pixel(x, y).0[0]))
                .sum()
        };
        (sum(0..24), sum(24..48))
    };
    let (l, r) = half_sums(&render("left", &["--shading", "on", "--light", "1,0,0"]));
    let (hl, hr) = half_sums(&render(
        "head",
        &["--shading", "on", "--light", "headlight"],
    ));
    eprintln!("light from the left: {l} / {r}; headlight: {hl} / {hr}");
    assert!(l > r + r / 10, "{l} vs {r}");
    assert!(hl.abs_diff(hr) < hl / 10, "{hl} vs {hr}");
    let cubic = render("cubic", &["--filter", "tricubic"]);
    assert!(cubic != plain, "the tricubic filter changed nothing");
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
        ("--clip", "0.6,0,0,0.4,1,1"),
        ("--clip", "0,0,0,1,1"),
        ("--light", "0,0,0"),
        ("--filter", "cubic"),
        ("--outline", "1,1"),
        ("--max-texture-mib", "0"),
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

/// `--view` on the two writers' files of one object (`tests/data/orientation`): the same
/// picture from the same named view, a different one from another view; a bad letter is a
/// one-line error.
#[test]
fn render_view_shows_a_patient_volume_from_the_named_side() {
    if test_gpu("render_view_shows_a_patient_volume_from_the_named_side").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("object.json");
    std::fs::write(
        &preset,
        r#"{"format": "voltf-preset", "version": 1, "name": "object", "value_range": [0, 1600],
            "tf1d": {"colors": [{"x": 400, "rgb": [0.3, 0.5, 1]}, {"x": 1600, "rgb": [1, 0.3, 0.2]}],
                     "opacity": [{"x": 300, "a": 0}, {"x": 1600, "a": 0.8}]},
            "render": {"technique": "post", "step": 1.0}}"#,
    )
    .unwrap();
    let nifti = voltf_tests::data::test_file("orientation/object.nii.gz");
    let dicom = voltf_tests::data::test_file("orientation/object-dicom");
    let render = |volume: &Path, view: &str, name: &str| {
        let out = dir.path().join(name);
        let mut args = vec![
            "render",
            s(volume),
            "--preset",
            s(&preset),
            "--size",
            "48x48",
            "--adapter",
            "cpu",
            "--out",
            s(&out),
        ];
        if !view.is_empty() {
            args.extend(["--view", view]);
        }
        let output = run_voltf(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        image::open(&out).unwrap().to_rgba8()
    };
    let close = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.as_raw()
            .iter()
            .zip(b.as_raw())
            .all(|(p, q)| p.abs_diff(*q) <= 2)
    };
    let superior = render(&nifti, "S", "n_s.png");
    assert!(close(&superior, &render(&dicom, "s", "d_s.png")));
    // Without --view a patient volume is seen from the front.
    let front = render(&nifti, "A", "n_a.png");
    assert!(close(&front, &render(&dicom, "", "d_default.png")));
    assert!(!close(&front, &superior), "A and S differ");

    let output = run_voltf(&[
        "render",
        s(&nifti),
        "--preset",
        s(&preset),
        "--view",
        "X",
        "--out",
        s(&dir.path().join("x.png")),
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("expected A, P, L, R, S or I"), "{stderr}");
}

/// `--projection orthographic` changes the picture (the same view with parallel rays);
/// an unknown projection is a one-line usage error.
#[test]
fn render_projection_switches_to_parallel_rays() {
    if test_gpu("render_projection_switches_to_parallel_rays").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, PRESET).unwrap();
    let render = |projection: &str| {
        let out = dir.path().join(format!("{projection}.png"));
        let output = run_voltf(&[
            "render",
            "sample:hydrogen?size=32",
            "--preset",
            s(&preset),
            "--technique",
            "post",
            "--size",
            "48x48",
            "--adapter",
            "cpu",
            "--projection",
            projection,
            "--out",
            s(&out),
        ]);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        image::open(&out).unwrap().to_rgba8()
    };
    assert_ne!(render("orthographic"), render("perspective"));
    let output = run_voltf(&[
        "render",
        "sample:hydrogen?size=32",
        "--preset",
        s(&preset),
        "--projection",
        "fisheye",
        "--out",
        s(&dir.path().join("x.png")),
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("expected perspective or orthographic"),
        "{stderr}"
    );
}

/// `--clip-plane` keeps the side its normal points to: the plane x ≥ ½ renders exactly what
/// `--clip 0.5,0,0,1,1,1` does; a zero normal is a usage error and seven planes too many.
#[test]
fn render_clip_plane_matches_the_clip_box_half() {
    if test_gpu("render_clip_plane_matches_the_clip_box_half").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("ramp.json");
    std::fs::write(&preset, PRESET).unwrap();
    let run = |extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        let mut args = vec![
            "render",
            "sample:hydrogen?size=32",
            "--preset",
            s(&preset),
            "--technique",
            "post",
            "--size",
            "48x48",
            "--adapter",
            "cpu",
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        (run_voltf(&args), out)
    };
    let (boxed, box_png) = run(&["--clip", "0.5,0,0,1,1,1"], "box.png");
    let (planed, plane_png) = run(&["--clip-plane", "0.5,0.5,0.5,1,0,0"], "plane.png");
    assert!(boxed.status.success() && planed.status.success());
    assert_eq!(
        image::open(&box_png).unwrap().to_rgba8(),
        image::open(&plane_png).unwrap().to_rgba8()
    );
    let (zero, _) = run(&["--clip-plane", "0.5,0.5,0.5,0,0,0"], "zero.png");
    assert_eq!(zero.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&zero.stderr).contains("non-zero normal"));
    let seven: Vec<&str> = (0..7)
        .flat_map(|_| ["--clip-plane", "0.5,0.5,0.5,1,0,0"])
        .collect();
    let (many, _) = run(&seven, "many.png");
    assert!(!many.status.success());
    assert!(String::from_utf8_lossy(&many.stderr).contains("at most 6"));
}

#[test]
fn empty_space_skipping_changes_the_time_not_the_image() {
    if test_gpu("empty_space_skipping_changes_the_time_not_the_image").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("thin.json");
    // A thin peak of opacity: most of the head is transparent.
    std::fs::write(
        &preset,
        r#"{"format": "voltf-preset", "version": 1, "name": "thin", "value_range": [0, 255],
            "tf1d": {"colors": [{"x": 0, "rgb": [1, 1, 1]}, {"x": 255, "rgb": [1, 0.5, 0]}],
                     "opacity": [{"x": 150, "a": 0}, {"x": 160, "a": 0.8}, {"x": 170, "a": 0}]},
            "render": {"technique": "post", "step": 1.0}}"#,
    )
    .unwrap();
    let head = voltf_tests::data::test_file("mri-head-128x128x84.nrrd");
    let mut images = Vec::new();
    for (skipping, technique) in [
        ("on", "post"),
        ("off", "post"),
        ("on", "preintegrated"),
        ("off", "preintegrated"),
    ] {
        let out = dir.path().join(format!("{technique}-{skipping}.png"));
        let output = run_voltf(&[
            "render",
            s(&head),
            "--preset",
            s(&preset),
            "--technique",
            technique,
            "--size",
            "64x64",
            "--adapter",
            "cpu",
            "--empty-space-skipping",
            skipping,
            "--time",
            "--out",
            s(&out),
        ]);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let stdout = String::from_utf8_lossy(&output.stdout);
        // With skipping the report names the empty share, which this TF makes large.
        let empty = stdout
            .lines()
            .find_map(|l| l.strip_prefix("empty space: "))
            .and_then(|l| l.split(' ').next())
            .and_then(|p| p.parse::<f64>().ok());
        match skipping {
            "on" => assert!(empty.is_some_and(|p| p > 50.0), "{stdout}"),
            _ => assert_eq!(empty, None, "{stdout}"),
        }
        images.push(image::open(&out).unwrap().to_rgba8());
    }
    assert!(
        images[0].pixels().any(|p| p.0[..3] != [0, 0, 0]),
        "an empty image"
    );
    assert_eq!(images[0], images[1], "post: skipping changed the image");
    assert_eq!(
        images[2], images[3],
        "pre-integrated: skipping changed the image"
    );
    let bad = run_voltf(&[
        "render",
        s(&head),
        "--preset",
        s(&preset),
        "--empty-space-skipping",
        "maybe",
        "--out",
        s(&dir.path().join("x.png")),
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn shadows_on_the_real_ct_darken_it_and_the_preset_decides_by_default() {
    if test_gpu("shadows_on_the_real_ct_darken_it_and_the_preset_decides_by_default").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let head = voltf_tests::data::test_file("ct-head-headsq.nrrd");
    // The README's preset: shadows and ambient occlusion on.
    let preset = voltf_tests::data::workspace_root().join("docs/images/ct-head.json");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(format!("{name}.png"));
        let mut args = vec![
            "render",
            s(&head),
            "--preset",
            s(&preset),
            "--view",
            "A",
            "--size",
            "96x96",
            "--adapter",
            "cpu",
            "--time",
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        let output = run_voltf(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        (image::open(&out).unwrap().to_rgba8(), stdout)
    };
    let (default, default_out) = render("default", &[]);
    let (lit, _) = render("on", &["--shadows", "on", "--ao", "on"]);
    let (unlit, unlit_out) = render("off", &["--shadows", "off", "--ao", "off"]);
    // The preset has both on: the default is the lit frame.
    assert_eq!(
        default.as_raw(),
        lit.as_raw(),
        "the preset's settings were not the default"
    );
    assert!(
        default_out.contains("lighting: light volume and occlusion volume built in"),
        "{default_out}"
    );
    assert!(!unlit_out.contains("lighting:"), "{unlit_out}");
    // Shadows and occlusion only take light away.
    let sum = |img: &image::RgbaImage| img.pixels().map(|p| u64::from(p.0[0])).sum::<u64>();
    assert!(
        sum(&lit) * 100 < sum(&unlit) * 95,
        "lit {} against unlit {}",
        sum(&lit),
        sum(&unlit)
    );
    let brighter = lit
        .pixels()
        .zip(unlit.pixels())
        .filter(|(a, b)| {
            a.0[..3]
                .iter()
                .zip(&b.0[..3])
                .any(|(x, y)| x > &y.saturating_add(2))
        })
        .count();
    assert!(
        brighter < 20,
        "{brighter} pixels grew brighter with shadows"
    );
    // A strength outside [0, 1] is refused, naming the range.
    let output = run_voltf(&[
        "render",
        s(&head),
        "--preset",
        s(&preset),
        "--shadow-strength",
        "1.5",
        "--out",
        s(&dir.path().join("x.png")),
    ]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("not a number in [0, 1]"));
}

#[test]
fn an_environment_lights_the_phantom_from_above_and_below() {
    if test_gpu("an_environment_lights_the_phantom_from_above_and_below").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // An ellipsoid of soft tissue around a bone shell, through the CT's preset.
    let head = std::path::PathBuf::from("sample:phantom?size=48");
    let preset = voltf_tests::data::workspace_root().join("docs/images/ct-head.json");
    let blue_over_red = voltf_tests::data::test_file("environment/blue-over-red.png");
    let render_with = |name: &str, preset: &Path, extra: &[&str]| {
        let out = dir.path().join(format!("{name}.png"));
        let mut args = vec![
            "render",
            s(&head),
            "--preset",
            s(preset),
            "--azimuth",
            "0",
            "--elevation",
            "0",
            "--size",
            "96x96",
            "--adapter",
            "cpu",
            "--shadows",
            "off",
            "--ao",
            "off",
            "--time",
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        let output = run_voltf(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        (image::open(&out).unwrap().to_rgba8(), stdout)
    };
    let render = |name: &str, extra: &[&str]| render_with(name, &preset, extra);
    let (headlight, headlight_out) = render("headlight", &[]);
    assert!(!headlight_out.contains("environment:"), "{headlight_out}");
    let (lit, lit_out) = render("blue-red", &["--environment", s(&blue_over_red)]);
    assert!(
        lit_out.contains("environment: ") && lit_out.contains("(64×32) read in"),
        "{lit_out}"
    );
    assert_ne!(headlight.as_raw(), lit.as_raw());
    // The ellipsoid's upper part faces the upper hemisphere and its lower part the lower:
    // against the same frame under the map upside down, its upper third is bluer and its
    // lower third redder.
    let red_over_blue = voltf_tests::data::test_file("environment/red-over-blue.png");
    let (flipped, _) = render("red-blue", &["--environment", s(&red_over_blue)]);
    let background = headlight.get_pixel(0, 0).0;
    let rows: Vec<u32> = (0..96)
        .filter(|&y| (0..96).any(|x| headlight.get_pixel(x, y).0 != background))
        .collect();
    let (first, last) = (rows[0], rows[rows.len() - 1]);
    let third = (last - first) / 3;
    // Mean blue minus red of `image` over the rows, less the flipped frame's.
    let bluer = |rows: std::ops::Range<u32>| {
        let mut sum = 0i64;
        for y in rows {
            for x in 0..96 {
                let (a, b) = (lit.get_pixel(x, y).0, flipped.get_pixel(x, y).0);
                sum += (i64::from(a[2]) - i64::from(a[0])) - (i64::from(b[2]) - i64::from(b[0]));
            }
        }
        sum
    };
    let (top, bottom) = (bluer(first..first + third), bluer(last - third..last + 1));
    assert!(top > 0 && bottom < 0, "top {top}, bottom {bottom}");
    // Twice the strength is brighter; off is the headlight frame exactly.
    let (bright, _) = render(
        "bright",
        &[
            "--environment",
            s(&blue_over_red),
            "--environment-strength",
            "2",
        ],
    );
    let sum = |img: &image::RgbaImage| img.pixels().map(|p| u64::from(p.0[2])).sum::<u64>();
    assert!(
        sum(&bright) > sum(&lit) * 11 / 10,
        "{} vs {}",
        sum(&bright),
        sum(&lit)
    );
    let mut with_sky: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&preset).unwrap()).unwrap();
    with_sky["render"]["shading"]["environment"] =
        serde_json::json!({"enabled": true, "map": "sky"});
    let sky_preset = dir.path().join("sky.json");
    std::fs::write(&sky_preset, with_sky.to_string()).unwrap();
    let (sky, _) = render_with("sky", &sky_preset, &[]);
    assert_ne!(
        sky.as_raw(),
        headlight.as_raw(),
        "the preset's environment was ignored"
    );
    let (off, _) = render_with("off", &sky_preset, &["--environment", "off"]);
    assert_eq!(off.as_raw(), headlight.as_raw());
    // A file that is not there: one line naming it.
    let missing = dir.path().join("hall.hdr");
    voltf_tests::cli::assert_one_line_error(
        voltf_tests::voltf_exe!(),
        &[
            "render",
            s(&head),
            "--preset",
            s(&preset),
            "--environment",
            s(&missing),
            "--adapter",
            "cpu",
            "--out",
            s(&dir.path().join("x.png")),
        ],
        s(&missing),
    );
}

#[test]
fn pathtraced_frames_are_lit_by_the_environment_and_repeat_with_their_seed() {
    if test_gpu("pathtraced_frames_are_lit_by_the_environment_and_repeat_with_their_seed").is_none()
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let preset = voltf_tests::data::workspace_root().join("docs/images/ct-head.json");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(format!("{name}.png"));
        let mut args = vec![
            "render",
            "sample:phantom?size=32",
            "--preset",
            s(&preset),
            "--size",
            "40x40",
            "--adapter",
            "cpu",
            "--time",
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        let output = run_voltf(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        (image::open(&out).unwrap().to_rgba8(), stdout)
    };
    let traced = ["--technique", "pathtraced", "--samples", "8"];
    let (first, out) = render("a", &traced);
    assert!(
        out.contains("pathtraced (post classification, 8 paths per pixel"),
        "{out}"
    );
    // Lit by the studio by default: the phantom shows, not only the background.
    let background = first.get_pixel(0, 0).0;
    let lit = first.pixels().filter(|p| p.0 != background).count();
    assert!(lit > 100, "{lit} pixels differ from the background");
    // The same seed draws the same paths; twice the light, a brighter frame.
    let (again, _) = render("b", &traced);
    assert_eq!(first.as_raw(), again.as_raw());
    let mut brighter = traced.to_vec();
    brighter.extend_from_slice(&["--environment-strength", "2"]);
    let (bright, _) = render("c", &brighter);
    let sum = |img: &image::RgbaImage| img.pixels().map(|p| u64::from(p.0[1])).sum::<u64>();
    assert!(
        sum(&bright) > sum(&first),
        "{} vs {}",
        sum(&bright),
        sum(&first)
    );
    // An area light from the camera's right in a dark studio: the right half is the
    // brighter, and from the left the left half.
    let side = |direction: &str, name: &str| {
        let mut args = traced.to_vec();
        args.extend_from_slice(&[
            "--environment-strength",
            "0",
            "--area-light-direction",
            direction,
            "--area-light-intensity",
            "2",
        ]);
        let (img, _) = render(name, &args);
        let half = |right: bool| {
            img.enumerate_pixels()
                .filter(|(x, _, _)| (*x >= 20) == right)
                .map(|(_, _, p)| u64::from(p.0[1]))
                .sum::<u64>()
        };
        (half(false), half(true))
    };
    let (left, right) = side("90,0", "right");
    assert!(
        right > 2 * left && right > 0,
        "lit from the right: {left} | {right}"
    );
    let (left, right) = side("-90,0", "left");
    assert!(
        left > 2 * right && left > 0,
        "lit from the left: {left} | {right}"
    );
    // --samples and the area light belong to path tracing.
    for flag in [["--area-light", "on"], ["--area-light-size", "10"]] {
        voltf_tests::cli::assert_one_line_error(
            voltf_tests::voltf_exe!(),
            &[
                "render",
                "sample:phantom?size=16",
                "--preset",
                s(&preset),
                flag[0],
                flag[1],
                "--adapter",
                "cpu",
                "--out",
                s(&dir.path().join("x.png")),
            ],
            "--technique pathtraced",
        );
    }
    voltf_tests::cli::assert_one_line_error(
        voltf_tests::voltf_exe!(),
        &[
            "render",
            "sample:phantom?size=16",
            "--preset",
            s(&preset),
            "--samples",
            "4",
            "--adapter",
            "cpu",
            "--out",
            s(&dir.path().join("x.png")),
        ],
        "--technique pathtraced",
    );
}
