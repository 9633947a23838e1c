//! Exports as other tools read them: the files in `tests/data/preset-export/exported` are what
//! voltf writes for the sources beside them (checked byte for byte), and
//! `reference.json`/`reference.f32` hold what ParaView (VTK configured as its `ApplyPreset`,
//! with and without "Use preset range"), Slicer (VTK configured as its volume-property readers),
//! Voreen and Inviwo (readers written from their formats) show for those files — made by
//! `make_reference.py` there. Each is compared with voltf's own evaluation of the source at
//! 2001 positions. Then the ParaView defects one by one, and round trips through each format.

#![expect(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "tests compare copied numbers exactly and fail by panicking"
)]

use std::path::PathBuf;

use voltf_core::preset::{
    Positions, Preset, PresetFormat, inviwo, native, paraview, slicer_vp_json, slicer_xml, voreen,
};
use voltf_core::tf::{ColorNode, ColorSpace, Gaussian, OpacityNode, Tf1d};

const SOURCES: [&str; 6] = [
    "ct-hsv",
    "gaussians",
    "shaped-lab",
    "no-colour",
    "rgb-steps",
    "edges",
];

/// The readers `make_reference.py` models, each case once per source.
const READERS: [&str; 6] = [
    "paraview-preset-range",
    "slicer-xml",
    "slicer-vp-json",
    "voreen",
    "inviwo",
    "paraview-rescaled",
];

/// Each export format and the extension its file has in `exported/`.
const FORMATS: [(PresetFormat, &str); 5] = [
    (PresetFormat::Paraview, "paraview.json"),
    (PresetFormat::SlicerXml, "xml"),
    (PresetFormat::SlicerVpJson, "vp.json"),
    (PresetFormat::Voreen, "tfi"),
    (PresetFormat::Inviwo, "itf"),
];

/// The bisection tolerance of sampled curves (`export_curve::TOLERANCE`).
const SAMPLED: f64 = 2.5e-4;

/// Half a byte step: Voreen's colours and alpha are bytes.
const BYTE: f64 = 0.5 / 255.0;

/// The reference samples are float32.
const F32: f64 = 1e-6;

fn folder() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/data/preset-export")
}

fn source(name: &str) -> Preset {
    let path = folder().join(format!("sources/{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap();
    native::read(&text).unwrap().remove(0).preset
}

/// The TF as the exporters place it: a relative preset with a value range resolved onto it.
fn placed(preset: &Preset) -> Tf1d {
    match (preset.positions, preset.value_range) {
        (Positions::Relative, Some(range)) => preset.resolved(range).tf1d,
        _ => preset.tf1d.clone(),
    }
}

#[test]
fn exports_are_the_files_the_reference_was_made_from() {
    let bless = std::env::var_os("VOLTF_BLESS_EXPORTS").is_some();
    for name in SOURCES {
        let preset = source(name);
        for (format, ext) in FORMATS {
            let path = folder().join(format!("exported/{name}.{ext}"));
            let text = format.encode(&preset).unwrap().text;
            if bless {
                std::fs::write(&path, &text).unwrap();
                continue;
            }
            let committed = std::fs::read_to_string(&path).unwrap();
            assert!(
                text == committed,
                "{}: voltf now writes something else; if that is meant, run this test with \
                 VOLTF_BLESS_EXPORTS=1, then python3 make_reference.py in tests/data/preset-export",
                path.display()
            );
        }
    }
}

/// One case of `reference.json`.
#[derive(serde::Deserialize)]
struct Case {
    source: String,
    file: String,
    reader: String,
    positions: [f64; 2],
    data_range: Option<[f64; 2]>,
    span: Option<[f64; 2]>,
}

#[derive(serde::Deserialize)]
struct Reference {
    count: usize,
    cases: Vec<Case>,
}

/// The positions `make_reference.py` samples: x_k = lo + (k + φ)/n · (hi − lo).
fn positions([lo, hi]: [f64; 2], n: usize) -> impl Iterator<Item = f64> {
    let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
    (0..n).map(move |k| lo + (k as f64 + phi) / n as f64 * (hi - lo))
}

#[test]
fn other_tools_show_the_exported_tf_as_voltf_does() {
    let dir = folder();
    let meta: Reference =
        serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).unwrap())
            .unwrap();
    let blob = std::fs::read(dir.join("reference.f32")).unwrap();
    let values: Vec<f64> = blob
        .chunks_exact(4)
        .map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))
        .collect();
    assert_eq!(values.len(), meta.cases.len() * meta.count * 4);
    assert!(meta.count >= 2000);
    // Every source read by every reader, nothing missing.
    for name in SOURCES {
        for reader in READERS {
            let cases = meta
                .cases
                .iter()
                .filter(|c| c.source == name && c.reader == reader)
                .count();
            assert_eq!(cases, 1, "{name} read as {reader}");
        }
    }

    let mut report = Vec::new();
    for (i, case) in meta.cases.iter().enumerate() {
        let preset = source(&case.source);
        let format = if case.reader.starts_with("paraview") {
            PresetFormat::Paraview
        } else {
            PresetFormat::from_extension(std::path::Path::new(&case.file)).unwrap()
        };
        let exported = format.encode(&preset).unwrap();
        let sampled = exported.dropped.iter().any(|d| d.contains("is sampled"));
        let tf = placed(&preset);
        // ParaView's default Apply stretches both lists from their span onto the data range.
        let tf = match (case.data_range, case.span) {
            (Some(data), Some(span)) => tf.rescaled(span, data),
            _ => tf,
        };
        let samples = &values[i * meta.count * 4..(i + 1) * meta.count * 4];
        let (mut color_err, mut opacity_err) = (0.0_f64, 0.0_f64);
        for (x, got) in positions(case.positions, meta.count).zip(samples.chunks_exact(4)) {
            let want = tf.rgba_at(x);
            for c in 0..3 {
                color_err = color_err.max((want[c] - got[c]).abs());
            }
            opacity_err = opacity_err.max((want[3] - got[3]).abs());
        }
        let mut bound = F32;
        if sampled {
            bound += SAMPLED;
        }
        if format == PresetFormat::Voreen {
            bound += BYTE;
        }
        report.push(format!(
            "{:<11} {:<22} colour {color_err:.1e} opacity {opacity_err:.1e} (bound {bound:.1e})",
            case.source, case.reader
        ));
        assert!(
            color_err <= bound && opacity_err <= bound,
            "{} read as {}: colour error {color_err:.2e}, opacity error {opacity_err:.2e}, \
             bound {bound:.2e}",
            case.file,
            case.reader
        );
    }
    // The figures the README's export table quotes (`cargo test … -- --nocapture`).
    println!("{}", report.join("\n"));
}

// ---------------------------------------------------------------------------------------------
// ParaView's four defects

fn points(text: &str, key: &str) -> Vec<f64> {
    let value: serde_json::Value = serde_json::from_str(text).unwrap();
    value[0][key]
        .as_array()
        .map(|a| a.iter().map(|v| v.as_f64().unwrap()).collect())
        .unwrap_or_default()
}

#[test]
fn paraview_hsv_wrap_is_the_integer_paraview_reads() {
    let mut preset = source("ct-hsv");
    assert_eq!(preset.tf1d.color_space, ColorSpace::Hsv);
    let text = paraview::write(&preset).unwrap().text;
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(value[0]["HSVWrap"], serde_json::json!(1));
    // Straight HSV is ParaView's default: no flag.
    preset.tf1d.color_space = ColorSpace::HsvLinear;
    let text = paraview::write(&preset).unwrap().text;
    assert!(!text.contains("HSVWrap"));
}

#[test]
fn paraview_gaussians_stay_inside_their_support_and_narrow_ones_survive() {
    let preset = source("gaussians");
    let text = paraview::write(&preset).unwrap().text;
    let flat = points(&text, "Points");
    let nodes: Vec<OpacityNode> = flat
        .chunks_exact(4)
        .map(|p| OpacityNode {
            x: p[0],
            a: p[1],
            midpoint: p[2],
            sharpness: p[3],
        })
        .collect();
    let written = Tf1d {
        opacity: nodes,
        ..Tf1d::default()
    };
    let nodes_only = Tf1d {
        gaussians: Vec::new(),
        ..preset.tf1d.clone()
    };
    // Outside every support the written opacity is the node curve: nothing leaks (each edge's
    // step is a ramp 10⁻⁶ wide, as ParaView's sort needs distinct positions).
    for x in [
        0.0, 50.0, 200.0, 293.9, 306.1, 500.0, 559.0, 741.0, 950.0, 1000.0,
    ] {
        let (got, want) = (written.opacity_at(x), nodes_only.opacity_at(x));
        assert!((got - want).abs() < 1e-9, "x = {x}: {got} vs {want}");
    }
    // The 12-unit-wide bump is there, within the sampling tolerance everywhere.
    // (Off the grid of edges: exactly on an edge the step's two values disagree by design.)
    let worst = positions([0.0, 1000.0], 20_000)
        .map(|x| (written.opacity_at(x) - preset.tf1d.opacity_at(x)).abs())
        .fold(0.0, f64::max);
    assert!(worst <= SAMPLED + 1e-9, "largest difference {worst}");
    assert!(written.opacity_at(300.0) > 0.49);
}

#[test]
fn paraview_lists_share_one_span_so_rescaling_keeps_them_in_register() {
    for name in SOURCES {
        let preset = source(name);
        let text = paraview::write(&preset).unwrap().text;
        let (rgb, opacity) = (points(&text, "RGBPoints"), points(&text, "Points"));
        let ends = |flat: &[f64]| [flat[0], flat[flat.len() - 4]];
        let [a, b] = ends(&rgb);
        let [c, d] = ends(&opacity);
        let width = b - a;
        assert!(
            (a - c).abs() <= width * 2e-9 && (b - d).abs() <= width * 2e-9,
            "{name}: colour over [{a}, {b}], opacity over [{c}, {d}]"
        );
        let span = match (preset.positions, preset.value_range) {
            (_, Some(range)) => range,
            (Positions::Relative, None) => [0.0, 1.0],
            (Positions::Absolute, None) => {
                let [lo, hi] = preset.tf1d.node_span().unwrap();
                preset.tf1d.gaussians.iter().fold([lo, hi], |[lo, hi], g| {
                    [lo.min(g.position - g.width), hi.max(g.position + g.width)]
                })
            }
        };
        // The last point of a step at the end sits 10⁻⁹ of the span above it.
        let width = span[1] - span[0];
        for (got, want) in ends(&rgb).into_iter().zip(span) {
            assert!(
                (got - want).abs() <= width * 2e-9,
                "{name}: {got} vs {want}"
            );
        }
        // No two points at one position: ParaView's std::sort could swap them.
        for flat in [&rgb, &opacity] {
            let xs: Vec<f64> = flat.chunks_exact(4).map(|p| p[0]).collect();
            assert!(xs.windows(2).all(|w| w[0] < w[1]), "{name}: {xs:?}");
        }
    }
}

#[test]
fn paraview_no_colour_nodes_is_black_not_an_empty_list() {
    let preset = source("no-colour");
    assert!(preset.tf1d.colors.is_empty());
    let text = paraview::write(&preset).unwrap().text;
    assert_eq!(
        points(&text, "RGBPoints"),
        [20.0, 0.0, 0.0, 0.0, 140.0, 0.0, 0.0, 0.0]
    );
}

// ---------------------------------------------------------------------------------------------
// Round trips

/// The largest colour and opacity differences between two TFs over `span` (widened 5 %).
fn tf_difference(a: &Tf1d, b: &Tf1d, [lo, hi]: [f64; 2]) -> (f64, f64) {
    let pad = 0.05 * (hi - lo);
    positions([lo - pad, hi + pad], 4001).fold((0.0, 0.0), |(c, o), x| {
        let (p, q) = (a.rgba_at(x), b.rgba_at(x));
        let color = (0..3).map(|i| (p[i] - q[i]).abs()).fold(c, f64::max);
        (color, o.max((p[3] - q[3]).abs()))
    })
}

#[test]
fn every_format_reads_back_what_it_wrote() {
    for name in SOURCES {
        let preset = source(name);
        let tf = placed(&preset);
        let span = preset.value_range.unwrap_or(
            tf.node_span()
                .filter(|_| preset.positions == Positions::Absolute)
                .unwrap_or([0.0, 1.0]),
        );
        for (format, _) in FORMATS {
            let exported = format.encode(&preset).unwrap();
            let again = format.parse(&exported.text).unwrap().remove(0).preset;
            let sampled = exported.dropped.iter().any(|d| d.contains("is sampled"));
            // The .vp.json moves the second point of a step 10⁻⁹ of its value up.
            let mut bound = 1e-6;
            if sampled {
                bound += SAMPLED;
            }
            if format == PresetFormat::Voreen {
                bound += BYTE;
            }
            let back = placed(&again);
            let (color, opacity) = tf_difference(&tf, &back, span);
            assert!(
                color <= bound && opacity <= bound,
                "{name} through {format}: colour {color:.2e}, opacity {opacity:.2e}"
            );
        }
    }
}

#[test]
fn slicer_keeps_shading_and_the_vp_json_the_unit_distance() {
    let mut preset = source("rgb-steps");
    preset.opacity_unit_distance = 2.5;
    let shading = &mut preset.render.shading;
    (
        shading.ambient,
        shading.diffuse,
        shading.specular,
        shading.shininess,
    ) = (0.15, 0.8, 0.25, 24.0);
    for format in [PresetFormat::SlicerXml, PresetFormat::SlicerVpJson] {
        let exported = format.encode(&preset).unwrap();
        let again = format.parse(&exported.text).unwrap().remove(0).preset;
        assert_eq!(again.render.shading, preset.render.shading, "{format}");
        assert_eq!(again.name, preset.name, "{format}");
        let held = format == PresetFormat::SlicerVpJson;
        assert_eq!(again.opacity_unit_distance == 2.5, held, "{format}");
        assert_eq!(
            exported.dropped.iter().any(|d| d.contains("unit distance")),
            !held,
            "{format}: {:?}",
            exported.dropped
        );
    }
}

#[test]
fn voreen_and_inviwo_keep_relative_positions_and_steps() {
    let preset = source("shaped-lab");
    assert_eq!(preset.positions, Positions::Relative);
    for format in [PresetFormat::Voreen, PresetFormat::Inviwo] {
        let text = format.encode(&preset).unwrap().text;
        let again = format.parse(&text).unwrap().remove(0).preset;
        assert_eq!(again.positions, Positions::Relative, "{format}");
    }
    // A colour step comes back as a step: a split key in Voreen, two points in Inviwo.
    let preset = source("rgb-steps");
    let tfi = voreen::write(&preset).unwrap().text;
    assert!(tfi.contains("<split value=\"true\" />"));
    let itf = inviwo::write(&preset).unwrap().text;
    let again = inviwo::read(&itf).unwrap().remove(0).preset;
    let left = again.tf1d.color_at(100.0 - 1e-6);
    let right = again.tf1d.color_at(100.0 + 1e-6);
    assert!(left[0] > 0.99 && right[1] > 0.99, "{left:?} {right:?}");
}

#[test]
fn slicer_names_and_escapes_what_it_writes() {
    let preset = Preset {
        name: "a \"quoted\" <name> & more".to_owned(),
        tf1d: Tf1d {
            colors: vec![ColorNode {
                x: 0.0,
                rgb: [1.0, 0.0, 0.0],
            }],
            opacity: vec![
                OpacityNode::linear(0.0, 0.0),
                OpacityNode::linear(10.0, 1.0),
            ],
            gaussians: vec![Gaussian::new(5.0, 0.2, 0.0)],
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    let text = slicer_xml::write(&preset).unwrap().text;
    let again = slicer_xml::read(&text).unwrap().remove(0).preset;
    assert_eq!(again.name, preset.name);
    let text = slicer_vp_json::write(&preset).unwrap().text;
    let again = slicer_vp_json::read(&text).unwrap().remove(0).preset;
    assert_eq!(again.name, preset.name);
}

#[test]
fn exports_note_what_they_leave_out() {
    let mut preset = source("gaussians");
    preset.iso = vec![voltf_core::tf::IsoSurface {
        value: 40.0,
        front: [1.0, 0.0, 0.0, 1.0],
        back: [0.0, 0.0, 1.0, 1.0],
        enabled: true,
    }];
    preset.render.shading.shadows.enabled = true;
    preset.opacity_unit_distance = 2.0;
    for (format, _) in FORMATS {
        let dropped = format.encode(&preset).unwrap().dropped;
        let has = |word: &str| dropped.iter().any(|d| d.contains(word));
        assert!(has("iso-surface"), "{format}: {dropped:?}");
        assert!(has("render settings"), "{format}: {dropped:?}");
        assert!(has("is sampled"), "{format}: {dropped:?}");
        let holds_unit = format == PresetFormat::SlicerVpJson;
        assert_eq!(has("unit distance"), !holds_unit, "{format}: {dropped:?}");
    }
    let dropped = paraview::write(&preset).unwrap().dropped;
    assert!(
        dropped.iter().any(|d| d.contains("value range")),
        "{dropped:?}"
    );
}

#[test]
fn a_gaussian_past_the_value_range_is_cut_there_not_widening_the_span() {
    // A relative preset whose Gaussian reaches below 0: the lists still span [0, 1] (ParaView
    // maps 0 onto the data minimum), and Voreen's domain stays the normalized [0, 1].
    let preset = Preset {
        positions: Positions::Relative,
        tf1d: Tf1d {
            colors: vec![
                ColorNode {
                    x: 0.0,
                    rgb: [0.0; 3],
                },
                ColorNode {
                    x: 1.0,
                    rgb: [1.0; 3],
                },
            ],
            gaussians: vec![Gaussian::new(0.02, 0.6, 0.05)],
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    let text = paraview::write(&preset).unwrap().text;
    for key in ["RGBPoints", "Points"] {
        let flat = points(&text, key);
        assert_eq!(flat[0], 0.0, "{key}");
        assert!((flat[flat.len() - 4] - 1.0).abs() < 1e-8, "{key}");
    }
    let tfi = voreen::write(&preset).unwrap().text;
    let again = voreen::read(&tfi).unwrap().remove(0).preset;
    assert_eq!(again.positions, Positions::Relative);
    // Inside [0, 1] the curve is the TF's.
    for x in [0.0, 0.01, 0.05, 0.5] {
        let want = preset.tf1d.opacity_at(x);
        assert!((again.tf1d.opacity_at(x) - want).abs() < 3e-3, "x = {x}");
    }
}

#[test]
fn degenerate_spans_are_written_readably_or_refused() {
    let one_node = Preset {
        tf1d: Tf1d {
            opacity: vec![OpacityNode::linear(1e17, 0.5)],
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    for (format, _) in FORMATS {
        let text = format.encode(&one_node).unwrap().text;
        let again = format.parse(&text).unwrap().remove(0).preset;
        let got = placed(&again).opacity_at(1e17);
        assert!((got - 0.5).abs() <= 0.5 / 255.0 + 1e-9, "{format}: {got}");
    }
    let too_wide = Preset {
        tf1d: Tf1d {
            opacity: vec![
                OpacityNode::linear(-1e308, 0.0),
                OpacityNode::linear(1e308, 1.0),
            ],
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    for (format, _) in FORMATS {
        let err = format.encode(&too_wide).unwrap_err().to_string();
        assert!(err.contains("cannot be written"), "{format}: {err}");
        assert!(!err.contains('\n'));
    }
}

#[test]
fn names_xml_cannot_hold_are_replaced_not_written_raw() {
    let preset = Preset {
        name: "ctl\u{1}char \u{FFFE}".to_owned(),
        tf1d: Tf1d {
            opacity: vec![OpacityNode::linear(0.0, 0.0), OpacityNode::linear(1.0, 1.0)],
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    let text = slicer_xml::write(&preset).unwrap().text;
    let again = slicer_xml::read(&text).unwrap().remove(0).preset;
    assert_eq!(again.name, "ctl\u{FFFD}char \u{FFFD}");
}
