//! The interchange importers and exporters (ParaView, Slicer XML and `.vp.json`, Voreen, Inviwo,
//! Tuvok) on real files (`tests/data`, provenance in its README) and on
//! files written to each format's layout: what they import, what they say they dropped, exact
//! round trips, and malformed input failing with the key or line instead of panicking.

// Exact comparisons are the point where a reader copies numbers from the file; helpers panic like
// tests.
#![expect(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "tests compare copied numbers exactly and fail by panicking"
)]

use std::time::Instant;

use voltf_core::preset::{
    Imported, Positions, Preset, PresetProblem, inviwo, paraview, slicer_vp_json, slicer_xml,
    tuvok, voreen,
};
use voltf_core::tf::{ColorNode, ColorSpace, Gaussian, OpacityNode, Tf1d};

fn data(name: &str) -> String {
    let path = format!(
        "{}/../tests/data/presets/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn shared(name: &str) -> String {
    let path = format!("{}/../tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn one(mut presets: Vec<Imported>) -> Imported {
    assert_eq!(presets.len(), 1);
    presets.remove(0)
}

fn xs_colors(tf: &Tf1d) -> Vec<f64> {
    tf.colors.iter().map(|c| c.x).collect()
}

fn xa(tf: &Tf1d) -> Vec<(f64, f64)> {
    tf.opacity.iter().map(|o| (o.x, o.a)).collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Asserts a Key error whose key contains `key_part` (and whose message contains `msg_part`).
#[track_caller]
fn assert_key_error<T: std::fmt::Debug>(
    result: Result<T, PresetProblem>,
    key_part: &str,
    msg_part: &str,
) {
    match result {
        Err(PresetProblem::Key { key, message }) => {
            assert!(
                key.contains(key_part) && message.contains(msg_part),
                "wrong key error: {key}: {message} (wanted {key_part:?} / {msg_part:?})"
            );
        }
        other => panic!("expected a Key error about {key_part:?}, got {other:?}"),
    }
}

#[track_caller]
fn assert_line_error<T: std::fmt::Debug>(
    result: Result<T, PresetProblem>,
    want_line: usize,
    msg_part: &str,
) {
    match result {
        Err(PresetProblem::Line { line, message }) => {
            assert!(
                line == want_line && message.contains(msg_part),
                "wrong line error: line {line}: {message} (wanted line {want_line}, {msg_part:?})"
            );
        }
        other => panic!("expected a Line error at line {want_line}, got {other:?}"),
    }
}

#[track_caller]
fn assert_xml_error<T: std::fmt::Debug>(result: Result<T, PresetProblem>) {
    match result {
        Err(PresetProblem::Xml(message)) => assert!(!message.is_empty()),
        other => panic!("expected an XML error, got {other:?}"),
    }
}

// =============================================================================================
// ParaView

#[test]
fn paraview_hsv_wrap_is_off_unless_the_file_says_so() {
    let text = |wrap: &str| {
        format!(
            r#"[{{"Name": "h", "ColorSpace": "HSV", {wrap} "RGBPoints": [0, 1, 0, 0, 1, 0, 0, 1]}}]"#
        )
    };
    for (wrap, space) in [
        ("", ColorSpace::HsvLinear),
        (r#""HSVWrap": 0,"#, ColorSpace::HsvLinear),
        (r#""HSVWrap": false,"#, ColorSpace::HsvLinear),
        (r#""HSVWrap": 1,"#, ColorSpace::Hsv),
        (r#""HSVWrap": true,"#, ColorSpace::Hsv),
    ] {
        let imported = one(paraview::read(&text(wrap)).unwrap());
        assert_eq!(imported.preset.tf1d.color_space, space, "{wrap}");
        assert!(imported.dropped.is_empty(), "{:?}", imported.dropped);
        // Written back, the space survives (the short way as `HSVWrap: 1`).
        let exported = paraview::write(&imported.preset).unwrap();
        assert_eq!(exported.text.contains("HSVWrap"), space == ColorSpace::Hsv);
        let again = one(paraview::read(&exported.text).unwrap());
        assert_eq!(again.preset.tf1d.color_space, space);
    }
}

#[test]
fn paraview_reads_the_shared_sample() {
    let presets = paraview::read(&shared("paraview-colormaps-sample.json")).unwrap();
    let names: Vec<&str> = presets.iter().map(|p| p.preset.name.as_str()).collect();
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

    let cool = &presets[0];
    let tf = &cool.preset.tf1d;
    assert_eq!(tf.color_space, ColorSpace::Diverging);
    assert_eq!(xs_colors(tf), [0.0, 0.5, 1.0]);
    assert_eq!(
        tf.colors[0].rgb,
        [0.231_372_549_02, 0.298_039_215_686, 0.752_941_176_471]
    );
    assert_eq!(
        tf.colors[2].rgb,
        [0.705_882_352_941, 0.015_686_274_509_8, 0.149_019_607_843]
    );
    // A colour map has no opacity function.
    assert!(tf.opacity.is_empty());
    assert_eq!(cool.preset.positions, Positions::Absolute);
    assert_eq!(cool.dropped.len(), 1, "{:?}", cool.dropped);
    assert!(cool.dropped[0].contains("NaN colour"));

    let black_body = &presets[1].preset.tf1d;
    assert_eq!(black_body.color_space, ColorSpace::Rgb);
    assert_eq!(xs_colors(black_body), [0.0, 0.4, 0.8, 1.0]);
    assert_eq!(
        black_body.colors[2].rgb,
        [0.901_960_784_314, 0.901_960_784_314, 0.0]
    );

    let x_ray = &presets[2].preset.tf1d;
    assert_eq!(x_ray.colors.len(), 2);
    assert_eq!(x_ray.colors[0].rgb, [1.0; 3]);
    assert_eq!(x_ray.colors[1].rgb, [0.0; 3]);

    let jet = &presets[3];
    assert_eq!(jet.preset.tf1d.colors.len(), 7);
    assert_eq!(jet.preset.tf1d.colors[0].x, -1.0);
    assert_eq!(jet.preset.tf1d.colors[0].rgb, [0.0, 0.0, 0.5625]);
    assert_eq!(jet.preset.tf1d.colors[6].x, 1.0);
    assert!(
        jet.dropped.is_empty(),
        "jet has no NanColor: {:?}",
        jet.dropped
    );

    // Creator, License and Source are ignored without a note; only the NaN colour is noted.
    let viridis = &presets[4];
    assert_eq!(viridis.preset.tf1d.color_space, ColorSpace::Diverging);
    assert_eq!(viridis.preset.tf1d.colors.len(), 256);
    assert_eq!(
        viridis.preset.tf1d.colors[0].rgb,
        [0.267_004, 0.004_874, 0.329_415]
    );
    assert_eq!(viridis.preset.tf1d.colors[255].x, 1.0);
    assert_eq!(viridis.dropped.len(), 1, "{:?}", viridis.dropped);
}

#[test]
fn paraview_round_trip_is_exact_on_the_sample() {
    for imported in paraview::read(&shared("paraview-colormaps-sample.json")).unwrap() {
        let exported = paraview::write(&imported.preset).unwrap();
        assert!(exported.dropped.is_empty(), "{:?}", exported.dropped);
        let again = one(paraview::read(&exported.text).unwrap());
        assert_eq!(again.preset, imported.preset, "{}", imported.preset.name);
    }
}

#[test]
fn paraview_round_trip_keeps_opacity_shape_and_sorts_points() {
    // A single object (not in an array) with unsorted points: both are accepted, the points
    // come back sorted, stably (the two colour points at 0.5 keep their file order).
    let text = r#"{
        "Name": "tooth",
        "ColorSpace": "Lab",
        "RGBPoints": [1, 1, 1, 1,  0.5, 1, 0, 0,  0, 0, 0, 0,  0.5, 0, 0, 1],
        "Points": [0.7, 0.9, 0.5, 0, 0, 0, 0.3, 0.75, 0.4, 0.2, 0.5, 1]
    }"#;
    let first = one(paraview::read(text).unwrap());
    let tf = &first.preset.tf1d;
    assert_eq!(tf.color_space, ColorSpace::Lab);
    assert_eq!(xs_colors(tf), [0.0, 0.5, 0.5, 1.0]);
    assert_eq!(tf.colors[1].rgb, [1.0, 0.0, 0.0]);
    assert_eq!(tf.colors[2].rgb, [0.0, 0.0, 1.0]);
    assert_eq!(
        tf.opacity,
        [
            OpacityNode {
                x: 0.0,
                a: 0.0,
                midpoint: 0.3,
                sharpness: 0.75
            },
            OpacityNode {
                x: 0.4,
                a: 0.2,
                midpoint: 0.5,
                sharpness: 1.0
            },
            OpacityNode {
                x: 0.7,
                a: 0.9,
                midpoint: 0.5,
                sharpness: 0.0
            },
        ]
    );
    let exported = paraview::write(&first.preset).unwrap();
    let again = one(paraview::read(&exported.text).unwrap());
    // Both lists span the colours' [0, 1]: the opacity gains a flat end node at 1. The step's
    // second colour moves 10⁻⁹ of the span up (ParaView's sort needs distinct positions).
    let colors = &again.preset.tf1d.colors;
    assert_eq!(colors.len(), first.preset.tf1d.colors.len());
    for (got, want) in colors.iter().zip(&first.preset.tf1d.colors) {
        assert_eq!(got.rgb, want.rgb);
        assert!((got.x - want.x).abs() <= 1e-9, "{got:?} vs {want:?}");
    }
    assert_eq!(
        again.preset.tf1d.opacity[..3],
        first.preset.tf1d.opacity[..]
    );
    assert_eq!(
        again.preset.tf1d.opacity[3..],
        [OpacityNode::linear(1.0, 0.9)]
    );
    // What was written is a one-element array with the four keys.
    let value: serde_json::Value = serde_json::from_str(&exported.text).unwrap();
    let object = value.as_array().unwrap()[0].as_object().unwrap();
    let mut keys: Vec<&str> = object.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["ColorSpace", "Name", "Points", "RGBPoints"]);
}

#[test]
fn paraview_notes_what_it_drops() {
    let text = r#"[
        {"Name": "a", "ColorSpace": "Lab/CIEDE2000", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
        {"Name": "b", "ColorSpace": "Step", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
         "UseLogScale": true, "Frobnicate": 3, "Creator": "someone"},
        {"Name": "c", "IndexedColors": [1, 0, 0, 0, 1, 0], "Annotations": ["0", "zero", "1", "one"]},
        {"Name": "d", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
         "AboveRangeColor": [1, 1, 1], "UseAboveRangeColor": true,
         "BelowRangeColor": [0, 0, 0], "UseBelowRangeColor": false}
    ]"#;
    let presets = paraview::read(text).unwrap();
    assert_eq!(presets[0].preset.tf1d.color_space, ColorSpace::Lab);
    assert!(presets[0].dropped[0].contains("CIEDE2000"));

    let b = &presets[1];
    assert_eq!(b.preset.tf1d.color_space, ColorSpace::Rgb);
    assert_eq!(b.dropped.len(), 3, "{:?}", b.dropped);
    assert!(b.dropped.iter().any(|d| d.contains("Step")));
    assert!(b.dropped.iter().any(|d| d.contains("log-scale")));
    assert!(b.dropped.iter().any(|d| d.contains("\"Frobnicate\"")));

    let c = &presets[2];
    assert!(c.preset.tf1d.colors.is_empty());
    assert!(c.dropped.iter().any(|d| d.contains("categorical")));

    let d = &presets[3];
    assert_eq!(d.dropped.len(), 1, "{:?}", d.dropped);
    assert!(d.dropped[0].contains("above-range"));
}

#[test]
fn paraview_refuses_malformed_presets() {
    assert_key_error(
        paraview::read(r#"[{"Name": "x", "RGBPoints": [0, 0, 0, 0, 1, 1, 1]}]"#),
        "[0].RGBPoints",
        "multiple of 4",
    );
    assert_key_error(
        paraview::read(r#"[{"RGBPoints": [0, 0, 0, 0]}, {"RGBPoints": [0, 0, 1.5, 0]}]"#),
        "[1].RGBPoints[2]",
        "outside [0, 1]",
    );
    assert_key_error(
        paraview::read(r#"[{"RGBPoints": [0, 0, 0, 0], "Points": [0, 0.5, 0.5]}]"#),
        "[0].Points",
        "multiple of 4",
    );
    assert_key_error(
        paraview::read(r#"[{"RGBPoints": [0, 0, 0, "red"]}]"#),
        "[0].RGBPoints[3]",
        "not a number",
    );
    assert_key_error(
        paraview::read(r#"[{"RGBPoints": [0, 0, 0, 0], "ColorSpace": "CMYK"}]"#),
        "[0].ColorSpace",
        "CMYK",
    );
    assert_key_error(
        paraview::read(r#"[{"Name": "empty"}]"#),
        "[0].RGBPoints",
        "missing",
    );
    assert_key_error(paraview::read("[3]"), "[0]", "not an object");
    assert!(matches!(paraview::read("[]"), Err(PresetProblem::Empty)));
    // JSON has no NaN or infinity; serde_json refuses them (and out-of-range exponents) with a
    // line and column.
    for bad in [
        r#"[{"RGBPoints": [NaN, 0, 0, 0]}]"#,
        r#"[{"RGBPoints": [1e999, 0, 0, 0]}]"#,
        r#"[{"RGBPoints": [0, 0, 0, 0]"#,
    ] {
        let err = paraview::read(bad).unwrap_err();
        assert!(matches!(err, PresetProblem::Json(_)), "{bad}: {err:?}");
        assert!(err.to_string().contains("line 1"), "{err}");
    }
}

fn designed_preset() -> Preset {
    Preset {
        name: "designed".to_owned(),
        tf1d: Tf1d {
            color_space: ColorSpace::Rgb,
            colors: vec![
                ColorNode {
                    x: -10.0,
                    rgb: [0.0, 0.0, 0.0],
                },
                ColorNode {
                    x: 30.0,
                    rgb: [1.0, 0.5, 0.25],
                },
                ColorNode {
                    x: 90.0,
                    rgb: [1.0, 1.0, 1.0],
                },
            ],
            opacity: vec![
                OpacityNode::linear(0.0, 0.0),
                OpacityNode::linear(100.0, 0.5),
            ],
            gaussians: vec![Gaussian::new(50.0, 0.4, 10.0)],
        },
        ..Preset::default()
    }
}

// =============================================================================================
// Slicer presets.xml

#[test]
fn slicer_xml_reads_slicers_own_presets() {
    let presets = slicer_xml::read(&data("slicer-presets.xml")).unwrap();
    let names: Vec<&str> = presets.iter().map(|p| p.preset.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "CT-AAA",
            "CT-Bone",
            "CT-X-ray",
            "MR-Default",
            "US-Fetal",
            "uCT-Bone-8bit"
        ]
    );

    // CT-AAA: scalarOpacity="12 -3024 0 143.556 0 166.222 0.686275 214.389 0.696078 419.736
    // 0.833333 3071 0.803922", colorTransfer="24 …", shade="1" ambient="0.1" diffuse="0.9"
    // specular="0.2" specularPower="10", gradientOpacity="4 0 1 255 1" (constant 1).
    let aaa = &presets[0];
    assert!(aaa.dropped.is_empty(), "{:?}", aaa.dropped);
    assert_eq!(
        xa(&aaa.preset.tf1d),
        [
            (-3024.0, 0.0),
            (143.556, 0.0),
            (166.222, 0.686_275),
            (214.389, 0.696_078),
            (419.736, 0.833_333),
            (3071.0, 0.803_922)
        ]
    );
    assert_eq!(aaa.preset.tf1d.colors.len(), 6);
    assert_eq!(
        aaa.preset.tf1d.colors[1],
        ColorNode {
            x: 143.556,
            rgb: [0.615_686, 0.356_863, 0.184_314]
        }
    );
    assert_eq!(aaa.preset.tf1d.colors[5].rgb, [0.827_451, 0.658_824, 1.0]);
    let shading = &aaa.preset.render.shading;
    assert!(shading.enabled);
    assert_eq!(
        [
            shading.ambient,
            shading.diffuse,
            shading.specular,
            shading.shininess
        ],
        [0.1, 0.9, 0.2, 10.0]
    );
    assert_eq!(aaa.preset.positions, Positions::Absolute);

    // CT-X-ray has effectiveRange="-250.0.0 1550.0" in Slicer's file; it is ignored, so the
    // preset still reads. Its shade is 0.
    let x_ray = &presets[2];
    assert!(!x_ray.preset.render.shading.enabled);
    assert_eq!(
        xa(&x_ray.preset.tf1d),
        [
            (-3024.0, 0.0),
            (-200.0, 0.0),
            (1500.0, 0.05),
            (3071.0, 0.05)
        ]
    );

    let mr = &presets[3].preset;
    assert_eq!(mr.render.shading.ambient, 0.2);
    assert_eq!(mr.render.shading.specular, 0.0);
    assert_eq!(mr.render.shading.shininess, 1.0);

    // US-Fetal's gradient opacity "8 -10 0 -1 1 20 1 90 1" is not constant.
    let fetal = &presets[4];
    assert_eq!(fetal.dropped.len(), 1, "{:?}", fetal.dropped);
    assert!(fetal.dropped[0].contains("gradient opacity (4 points)"));

    // uCT-Bone-8bit starts with two points at the same x: kept, in file order, as a step.
    let bone = &presets[5].preset.tf1d;
    assert_eq!(bone.opacity[0].x, bone.opacity[1].x);
    assert_eq!(bone.colors[0].x, bone.colors[1].x);
    assert_eq!(bone.colors.len(), 7);
}

fn slicer_property(attributes: &str) -> String {
    format!(
        r#"<MRML><VolumeProperty name="t" {attributes} shade="0" ambient="0.1" diffuse="0.9" specular="0.2" specularPower="10"/></MRML>"#
    )
}

#[test]
fn slicer_xml_refuses_malformed_properties() {
    let color = r#"colorTransfer="8 0 0 0 0 1 1 1 1""#;
    let opacity = r#"scalarOpacity="4 0 0 1 1""#;
    assert_key_error(
        slicer_xml::read(&slicer_property(&format!(
            r#"scalarOpacity="6 0 0 1 1" {color}"#
        ))),
        "VolumeProperty/@scalarOpacity (line 1)",
        "says 6 numbers follow, but 4 do",
    );
    assert_key_error(
        slicer_xml::read(&slicer_property(&format!(
            r#"scalarOpacity="3 0 0 1" {color}"#
        ))),
        "@scalarOpacity",
        "not a multiple of 2",
    );
    assert_key_error(
        slicer_xml::read(&slicer_property(&format!(
            r#"{opacity} colorTransfer="x 0 0 0 0""#
        ))),
        "@colorTransfer",
        "not a non-negative integer",
    );
    assert_key_error(
        slicer_xml::read(&slicer_property(&format!(
            r#"scalarOpacity="4 0 nan 1 1" {color}"#
        ))),
        "(line 1) number 2",
        "not a finite number",
    );
    assert_key_error(
        slicer_xml::read(&slicer_property(&format!(
            r#"{opacity} colorTransfer="4 0 0 2 0""#
        ))),
        "@colorTransfer point 0",
        "outside [0, 1]",
    );
    assert_key_error(
        slicer_xml::read(&slicer_property(opacity)),
        "@colorTransfer",
        "missing attribute",
    );
    // A count the attribute cannot back fails on the count, without allocating for it.
    let start = Instant::now();
    assert_key_error(
        slicer_xml::read(&slicer_property(&format!(
            r#"scalarOpacity="1000000000000 0 0" {color}"#
        ))),
        "@scalarOpacity",
        "1000000000000",
    );
    assert!(start.elapsed().as_secs_f64() < 1.0);

    assert!(matches!(
        slicer_xml::read("<MRML><Other/></MRML>"),
        Err(PresetProblem::Empty)
    ));
    assert_xml_error(slicer_xml::read(r#"<MRML><VolumeProperty name="t""#));
    let err = slicer_xml::read("<MRML>\n  <VolumeProperty></Volume>\n</MRML>").unwrap_err();
    assert!(
        err.to_string().contains("2:"),
        "the XML error gives the position: {err}"
    );
}

// =============================================================================================
// Slicer .vp.json

#[test]
fn slicer_vp_json_reads_the_documented_layout() {
    let presets = slicer_vp_json::read(&data("slicer-volume-property.vp.json")).unwrap();
    assert_eq!(presets.len(), 2);

    // The first property is CT-AAA written by Slicer's JSON writer: it must import exactly as
    // the same preset from presets.xml does (bar the name, which .vp.json does not carry).
    let aaa = &presets[0];
    assert!(aaa.dropped.is_empty(), "{:?}", aaa.dropped);
    let from_xml = slicer_xml::read(&data("slicer-presets.xml"))
        .unwrap()
        .remove(0)
        .preset;
    assert_eq!(aaa.preset.name, "");
    assert_eq!(aaa.preset.tf1d, from_xml.tf1d);
    assert_eq!(aaa.preset.render, from_xml.render);

    let second = &presets[1];
    let tf = &second.preset.tf1d;
    assert_eq!(
        tf.opacity[1],
        OpacityNode {
            x: 100.0,
            a: 0.2,
            midpoint: 0.3,
            sharpness: 0.8
        }
    );
    assert_eq!(second.preset.opacity_unit_distance, 2.5);
    assert!(!second.preset.render.shading.enabled);
    assert_eq!(second.preset.render.shading.ambient, 0.3);
    assert_eq!(second.preset.render.shading.shininess, 40.0);
    assert_eq!(second.dropped.len(), 4, "{:?}", second.dropped);
    for word in [
        "iso-surface",
        "cubic",
        "midpoint/sharpness of 1 colour",
        "gradient opacity",
    ] {
        assert!(
            second.dropped.iter().any(|d| d.contains(word)),
            "no note about {word}: {:?}",
            second.dropped
        );
    }
}

fn vp(component: &str) -> String {
    format!(r#"{{"volumeProperties": [{{"components": [{component}]}}]}}"#)
}

#[test]
fn slicer_vp_json_refuses_malformed_properties() {
    assert_key_error(
        slicer_vp_json::read(r#"{"@schema": "x"}"#),
        "volumeProperties",
        "missing",
    );
    assert!(matches!(
        slicer_vp_json::read(r#"{"volumeProperties": []}"#),
        Err(PresetProblem::Empty)
    ));
    assert_key_error(
        slicer_vp_json::read(r#"{"volumeProperties": [{}]}"#),
        "volumeProperties[0].components",
        "no component",
    );
    assert_key_error(
        slicer_vp_json::read(&vp(
            r#"{"scalarOpacity": {"points": [{"x": 0, "y": 0}, {"y": 1}]}}"#,
        )),
        "volumeProperties[0].components[0].scalarOpacity.points[1].x",
        "missing",
    );
    assert_key_error(
        slicer_vp_json::read(&vp(
            r#"{"rgbTransferFunction": {"points": [{"x": 0, "color": [1, 0]}]}}"#,
        )),
        "rgbTransferFunction.points[0].color",
        "expected 3",
    );
    assert_key_error(
        slicer_vp_json::read(&vp(r#"{"scalarOpacity": {"points": [{"x": 0, "y": 7}]}}"#)),
        "scalarOpacity.points[0].y",
        "outside [0, 1]",
    );
    assert_key_error(
        slicer_vp_json::read(&vp(
            r#"{"scalarOpacity": {"type": "piecewiseLinearFunction"}}"#,
        )),
        "scalarOpacity.points",
        "missing",
    );
    assert_key_error(
        slicer_vp_json::read(&vp(
            r#"{"scalarOpacityUnitDistance": 0, "scalarOpacity": {"points": [{"x": 0, "y": 0}]}}"#,
        )),
        "scalarOpacityUnitDistance",
        "positive",
    );
    assert!(matches!(
        slicer_vp_json::read(r#"{"volumeProperties": [{"#),
        Err(PresetProblem::Json(_))
    ));
}

// =============================================================================================
// Voreen

#[test]
fn voreen_reads_domain_split_keys_and_threshold() {
    let imported = one(voreen::read(&data("voreen-v5.tfi")).unwrap());
    assert!(imported.dropped.is_empty(), "{:?}", imported.dropped);
    let preset = &imported.preset;
    // domain [0, 255]: intensity 0.4 is the data value 102.
    assert_eq!(preset.positions, Positions::Absolute);
    let tf = &preset.tf1d;
    assert_eq!(xs_colors(tf), [0.0, 102.0, 102.0, 255.0]);
    assert_eq!(tf.colors[1].rgb, [1.0, 0.0, 0.0]);
    assert_eq!(tf.colors[2].rgb, [0.0, 0.0, 1.0]);

    // The threshold [0.1, 0.9] of the domain: zero opacity below 25.5 and above 229.5, the
    // key curve between, with the split key's jump from 51/255 to 204/255 at 102.
    let want = [
        (25.5, 0.0),
        (25.5, 0.05),
        (102.0, 0.2),
        (102.0, 0.8),
        (229.5, 0.8 + 0.2 * 127.5 / 153.0),
        (229.5, 0.0),
    ];
    let got = xa(tf);
    assert_eq!(got.len(), want.len(), "{got:?}");
    for ((gx, ga), (wx, wa)) in got.iter().zip(want) {
        assert_eq!(*gx, wx);
        assert!(close(*ga, wa, 1e-12), "{got:?}");
    }
    // Evaluated as Voreen maps values: 0 outside the window, interpolated keys inside.
    assert_eq!(tf.opacity_at(20.0), 0.0);
    assert!(close(tf.opacity_at(51.0), 0.1, 1e-12));
    assert!(close(tf.opacity_at(178.5), 0.9, 1e-12));
    assert_eq!(tf.opacity_at(240.0), 0.0);
}

#[test]
fn voreen_reads_older_layouts_as_relative() {
    // Voreen 2–3: lower/upper thresholds and the default domain [0, 1].
    let v2 = one(voreen::read(&data("voreen-v2.tfi")).unwrap());
    assert!(v2.dropped.is_empty(), "{:?}", v2.dropped);
    assert_eq!(v2.preset.positions, Positions::Relative);
    assert_eq!(
        xa(&v2.preset.tf1d),
        [(0.0, 0.0), (0.5, 128.0 / 255.0), (1.0, 1.0)]
    );
    assert_eq!(v2.preset.tf1d.colors[1].rgb, [1.0, 128.0 / 255.0, 0.0]);

    // The first format: key attributes and col4 children; a split key has two.
    let old = one(voreen::read(&data("voreen-old.tfi")).unwrap());
    assert_eq!(old.preset.positions, Positions::Relative);
    let tf = &old.preset.tf1d;
    assert_eq!(xs_colors(tf), [0.2, 0.5, 0.5, 0.8]);
    assert_eq!(tf.colors[1].rgb, [0.0, 1.0, 0.0]);
    assert_eq!(tf.colors[2].rgb, [1.0, 0.0, 0.0]);
    assert_eq!(xa(tf), [(0.2, 0.0), (0.5, 0.2), (0.5, 0.0), (0.8, 1.0)]);
}

fn voreen_text(head: &str, keys: &str) -> String {
    format!(
        r#"<?xml version="1.0" ?>
<VoreenData version="1">
    <TransFuncIntensity type="TransFuncIntensity">
        {head}
        <Keys>{keys}</Keys>
    </TransFuncIntensity>
</VoreenData>"#
    )
}

const VOREEN_KEY: &str = r#"<key type="TransFuncMappingKey"><intensity value="0.5" /><split value="false" /><colorL r="1" g="2" b="3" a="4" /></key>"#;

#[test]
fn voreen_notes_gamma_and_alpha_mode() {
    let text = voreen_text(
        r#"<alphaMode value="2" /><gammaValue value="2.2" />"#,
        VOREEN_KEY,
    );
    let imported = one(voreen::read(&text).unwrap());
    assert_eq!(imported.dropped.len(), 2, "{:?}", imported.dropped);
    assert!(imported.dropped.iter().any(|d| d.contains("gamma 2.2")));
    assert!(
        imported
            .dropped
            .iter()
            .any(|d| d.contains("alpha mode opaque"))
    );
}

#[test]
fn voreen_refuses_malformed_files() {
    let split_without_right = r#"<key type="TransFuncMappingKey"><intensity value="0.5" /><split value="true" /><colorL r="1" g="2" b="3" a="4" /></key>"#;
    assert_key_error(
        voreen::read(&voreen_text("", split_without_right)),
        "key/colorR (line 5)",
        "split is true",
    );
    assert_key_error(
        voreen::read(&voreen_text(
            "",
            &VOREEN_KEY.replace(r#"g="2""#, r#"g="300""#),
        )),
        "colorL/@g",
        "outside 0–255",
    );
    assert_key_error(
        voreen::read(&voreen_text("", &VOREEN_KEY.replace(r#" b="3""#, ""))),
        "colorL/@b",
        "missing attribute",
    );
    assert_key_error(
        voreen::read(&voreen_text("", &VOREEN_KEY.replace("0.5", "half"))),
        "intensity/@value",
        "not a number",
    );
    assert_key_error(voreen::read(&voreen_text("", "")), "Keys", "no key");
    assert_key_error(
        voreen::read(&voreen_text(r#"<domain x="5" y="1" />"#, VOREEN_KEY)),
        "domain",
        "greater than",
    );
    assert_key_error(
        voreen::read("<VoreenData version=\"1\"><TransFuncIntensity/></VoreenData>"),
        "TransFuncIntensity/Keys",
        "missing",
    );
    assert_key_error(voreen::read("<Workspace/>"), "Workspace", "not a Voreen");
    assert_xml_error(voreen::read("<VoreenData><TransFuncIntensity>"));
    assert_xml_error(voreen::read("not xml at all"));
}

// =============================================================================================
// Inviwo

#[test]
fn inviwo_reads_a_shipped_transfer_function() {
    let imported = one(inviwo::read(&data("inviwo-turbo-like.itf")).unwrap());
    assert!(imported.dropped.is_empty());
    let preset = &imported.preset;
    assert_eq!(preset.positions, Positions::Relative);
    let tf = &preset.tf1d;
    assert_eq!(tf.colors.len(), 17);
    assert_eq!(tf.opacity.len(), 17, "the mask [0, 1] adds no steps");
    assert_eq!(
        tf.colors[0],
        ColorNode {
            x: 0.0,
            rgb: [0.188_235_3, 0.070_588_24, 0.231_372_55]
        }
    );
    assert_eq!(tf.colors[1].x, 0.041_958_041_958_041_96);
    assert_eq!(
        tf.colors[16].rgb,
        [0.478_431_37, 0.015_686_275, 0.011_764_706]
    );
    assert!(tf.opacity.iter().all(|o| o.a == 1.0));
}

#[test]
fn inviwo_reads_the_first_format_and_absolute_masks() {
    // InviwoTreeData 1.0 with maskMin 0.25: no opacity below a quarter of the range.
    let v1 = one(inviwo::read(&data("inviwo-v1.itf")).unwrap());
    assert_eq!(v1.preset.positions, Positions::Relative);
    assert_eq!(xs_colors(&v1.preset.tf1d), [0.0, 0.5, 1.0]);
    assert_eq!(v1.preset.tf1d.colors[1].rgb, [0.0, 1.0, 0.0]);
    assert_eq!(
        xa(&v1.preset.tf1d),
        [(0.25, 0.0), (0.25, 0.25), (0.5, 0.5), (1.0, 1.0)]
    );

    // An absolute TF: the "no mask" lowest double adds nothing, maskMax 300 cuts to 0 there.
    let absolute = one(inviwo::read(&data("inviwo-absolute.itf")).unwrap());
    assert_eq!(absolute.preset.positions, Positions::Absolute);
    assert_eq!(
        xa(&absolute.preset.tf1d),
        [(-100.0, 0.0), (300.0, 0.8), (300.0, 0.0)]
    );
    assert_eq!(absolute.preset.tf1d.opacity_at(350.0), 0.0);
}

fn inviwo_text(head: &str, points: &str) -> String {
    format!(
        r#"<?xml version="1.0" ?>
<InviwoWorkspace version="2">
    <maskMin content="0" />
    <maskMax content="1" />
    {head}
    <Points>{points}</Points>
</InviwoWorkspace>"#
    )
}

const INVIWO_POINT: &str =
    r#"<Point><pos content="0.5" /><rgba x="1" y="0.5" z="0" w="0.25" /></Point>"#;

#[test]
fn inviwo_refuses_malformed_files() {
    assert!(inviwo::read(&inviwo_text("", INVIWO_POINT)).is_ok());
    assert_key_error(
        inviwo::read(&inviwo_text("", &INVIWO_POINT.replace("0.25", "1.5"))),
        "rgba/@w (line 6)",
        "outside [0, 1]",
    );
    assert_key_error(
        inviwo::read(&inviwo_text("", &INVIWO_POINT.replace(r#" y="0.5""#, ""))),
        "rgba/@y",
        "missing attribute",
    );
    assert_key_error(
        inviwo::read(&inviwo_text(
            "",
            r#"<Point><rgba x="1" y="1" z="1" w="1" /></Point>"#,
        )),
        "Point/pos",
        "missing",
    );
    assert_key_error(
        inviwo::read(&inviwo_text(r#"<type content="2" />"#, INVIWO_POINT)),
        "type",
        "neither 0",
    );
    assert_key_error(
        inviwo::read(&inviwo_text("", "")),
        "Points/Point",
        "no point",
    );
    assert_key_error(
        inviwo::read("<InviwoWorkspace version=\"2\"/>"),
        "InviwoWorkspace/Points",
        "missing",
    );
    assert_key_error(
        inviwo::read(&inviwo_text(
            "",
            &INVIWO_POINT.replace("0.5\" />", "inf\" />"),
        )),
        "pos/@content",
        "not a finite number",
    );
    assert_xml_error(inviwo::read("<InviwoWorkspace version=\"2\"><Points>"));
}

// =============================================================================================
// Tuvok .1dt

/// Piecewise-linear interpolation of (x, value) nodes, the first/last value held outside.
fn lerp_nodes(nodes: &[(f64, f64)], x: f64) -> f64 {
    let after = nodes.partition_point(|n| n.0 <= x);
    if after == 0 {
        return nodes[0].1;
    }
    if after == nodes.len() {
        return nodes[nodes.len() - 1].1;
    }
    let (x1, v1) = nodes[after - 1];
    let (x2, v2) = nodes[after];
    v1 + (x - x1) / (x2 - x1) * (v2 - v1)
}

fn table_at(tf: &Tf1d, x: f64) -> [f64; 4] {
    let channel = |c: usize| {
        let nodes: Vec<(f64, f64)> = tf.colors.iter().map(|n| (n.x, n.rgb[c])).collect();
        lerp_nodes(&nodes, x)
    };
    [channel(0), channel(1), channel(2), lerp_nodes(&xa(tf), x)]
}

fn entries(text: &str) -> Vec<[f64; 4]> {
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

#[test]
fn tuvok_reads_imagevis3ds_demo_table() {
    let text = data("c60.1dt");
    let imported = one(tuvok::read(&text).unwrap());
    let preset = &imported.preset;
    assert_eq!(preset.positions, Positions::Relative);
    let table = entries(&text);
    assert_eq!(table.len(), 256);
    let tf = &preset.tf1d;
    // Entries on a straight line between their neighbours are left out; every entry is still
    // given back at x = k / 255 to within 1e-9.
    assert!(tf.colors.len() < 256 && tf.opacity.len() < 256);
    assert_eq!(tf.colors[0].x, 0.0);
    assert_eq!(tf.colors.last().unwrap().x, 1.0);
    for (k, want) in table.iter().enumerate() {
        let got = table_at(tf, k as f64 / 255.0);
        for c in 0..4 {
            assert!(
                close(got[c], want[c], 1e-9),
                "entry {k} channel {c}: {got:?} vs {want:?}"
            );
        }
    }
    // The entry counts near the end of the file (line 257: "0.978125 0 0 1").
    assert_eq!(tf.colors.last().unwrap().rgb, [0.978_125, 0.0, 0.0]);
}

#[test]
fn tuvok_write_then_read_gives_the_rasterized_values() {
    let preset = designed_preset();
    let exported = tuvok::write(&preset).unwrap();
    assert!(exported.text.starts_with("256\n"));
    assert_eq!(exported.text.lines().count(), 257);
    assert!(
        exported
            .dropped
            .iter()
            .any(|d| d.contains("sampled at 256"))
    );
    assert!(exported.dropped.iter().any(|d| d.contains("[-10, 100]")));

    // The domain is the node span (colours from −10, opacity nodes to 100, the Gaussian
    // inside): entry k is the TF at −10 + 110 k / 255, exactly as written.
    let written = entries(&exported.text);
    for (k, entry) in written.iter().enumerate() {
        let x = -10.0 + 110.0 * k as f64 / 255.0;
        assert_eq!(*entry, preset.tf1d.rgba_at(x), "entry {k}");
    }
    let again = one(tuvok::read(&exported.text).unwrap());
    assert_eq!(again.preset.positions, Positions::Relative);
    for (k, want) in written.iter().enumerate() {
        let got = table_at(&again.preset.tf1d, k as f64 / 255.0);
        for c in 0..4 {
            assert!(close(got[c], want[c], 1e-9), "entry {k} channel {c}");
        }
    }

    // A relative preset is sampled over [0, 1], a value range when there is one.
    let mut relative = designed_preset();
    relative.positions = Positions::Relative;
    let exported = tuvok::write(&relative).unwrap();
    assert_eq!(entries(&exported.text)[255], relative.tf1d.rgba_at(1.0));
    let mut ranged = designed_preset();
    ranged.value_range = Some([0.0, 51.0]);
    let exported = tuvok::write(&ranged).unwrap();
    assert_eq!(entries(&exported.text)[5], ranged.tf1d.rgba_at(1.0));

    assert!(matches!(
        tuvok::write(&Preset::default()),
        Err(PresetProblem::Invalid(_))
    ));
}

#[test]
fn tuvok_accepts_the_old_first_line_and_single_entries() {
    // Older Tuvok wrote the first entry on the count's line.
    let imported = one(tuvok::read("2 0 0 0 0\n1 0.5 0.25 1\n").unwrap());
    assert_eq!(
        imported.preset.tf1d.colors,
        [
            ColorNode {
                x: 0.0,
                rgb: [0.0, 0.0, 0.0]
            },
            ColorNode {
                x: 1.0,
                rgb: [1.0, 0.5, 0.25]
            }
        ]
    );
    let single = one(tuvok::read("1\n0.5 0.5 0.5 0.5\n").unwrap());
    assert_eq!(xa(&single.preset.tf1d), [(0.0, 0.5)]);
}

#[test]
fn tuvok_refuses_malformed_tables_by_line() {
    assert_line_error(tuvok::read(""), 1, "empty");
    assert_line_error(tuvok::read("0\n"), 1, "count is 0");
    assert_line_error(
        tuvok::read("abc\n0 0 0 0\n"),
        1,
        "not a non-negative integer",
    );
    assert_line_error(
        tuvok::read("-3\n0 0 0 0\n"),
        1,
        "not a non-negative integer",
    );
    assert_line_error(tuvok::read("65537\n"), 1, "above the 65536");
    assert_line_error(
        tuvok::read("3\n0 0 0 0\n1 1 1 1\n"),
        4,
        "ends after 2 of the 3",
    );
    assert_line_error(tuvok::read("2\n0 0 0 0\n1 1 1\n"), 3, "3 numbers");
    assert_line_error(tuvok::read("2\n0 0 0 0\n1 1 1 1 1\n"), 3, "5 numbers");
    assert_line_error(tuvok::read("2\n0 0 0 0\n1 NaN 1 1\n"), 3, "outside [0, 1]");
    assert_line_error(tuvok::read("2\n0 0 0 0\n1 1 inf 1\n"), 3, "outside [0, 1]");
    assert_line_error(
        tuvok::read("2\n0 0 0 0\n1 1 1 x\n"),
        3,
        "a = \"x\" is not a number",
    );
    assert_line_error(tuvok::read("2\n0 0 0 0\n1 1 1 2\n"), 3, "outside [0, 1]");
    assert_line_error(tuvok::read("1\n0 0 0 0\n1 1 1 1\n"), 3, "more entries");

    // A count of 10^12 fails on line 1 at once: no allocation from a count the text cannot back.
    let start = Instant::now();
    assert_line_error(tuvok::read("1000000000000\n0 0 0 0\n"), 1, "above");
    assert_line_error(
        tuvok::read("99999999999999999999999\n"),
        1,
        "not a non-negative",
    );
    assert!(start.elapsed().as_secs_f64() < 1.0);
}

// =============================================================================================
// Every reader on damaged files

/// Cuts every data file at many places and reads each prefix with its reader: an error or a
/// preset, never a panic.
#[test]
fn truncated_files_never_panic() {
    type Reader = fn(&str) -> Result<Vec<Imported>, PresetProblem>;
    let files: [(&str, String, Reader); 9] = [
        (
            "paraview",
            shared("paraview-colormaps-sample.json"),
            paraview::read,
        ),
        ("slicer-xml", data("slicer-presets.xml"), slicer_xml::read),
        (
            "vp-json",
            data("slicer-volume-property.vp.json"),
            slicer_vp_json::read,
        ),
        ("voreen-v5", data("voreen-v5.tfi"), voreen::read),
        ("voreen-old", data("voreen-old.tfi"), voreen::read),
        ("inviwo", data("inviwo-turbo-like.itf"), inviwo::read),
        ("inviwo-v1", data("inviwo-v1.itf"), inviwo::read),
        ("tuvok", data("c60.1dt"), tuvok::read),
        (
            "tuvok-write",
            tuvok::write(&designed_preset()).unwrap().text,
            tuvok::read,
        ),
    ];
    for (what, text, read) in files {
        assert!(read(&text).is_ok(), "{what}: the whole file reads");
        let cuts = (0..text.len()).step_by(text.len() / 97 + 1);
        for cut in cuts.filter(|&c| text.is_char_boundary(c)) {
            let result = std::panic::catch_unwind(|| read(&text[..cut]));
            assert!(result.is_ok(), "{what} cut at byte {cut} panicked");
        }
    }
}
