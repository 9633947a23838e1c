//! The native preset format: the issue's example parses as written, every field round-trips
//! exactly, and bad files get errors that name the key.

#![expect(clippy::float_cmp, reason = "tests compare exact round trips")]
#![allow(
    clippy::unwrap_used,
    reason = "tests panic on failure, helpers included"
)]

use voltf_core::preset::{
    AmbientOcclusion, AreaLight, EnvironmentLight, Light, Positions, PreintegrationMode, Preset,
    PresetProblem, Shadows, Technique, native,
};
use voltf_core::tf::{
    ColorNode, ColorSpace, Gaussian, IsoSurface, OpacityNode, Tf1d, Tf2d, Widget2d, WidgetShape,
};

/// The example from the issue, verbatim: other tools write exactly this.
const ISSUE_EXAMPLE: &str = r#"{
  "format": "voltf-preset", "version": 1, "name": "CT bone and skin",
  "value_range": [-1024, 3071],
  "opacity_unit_distance": 1.0,
  "tf1d": {
    "color_space": "rgb",
    "colors":  [{"x": -1024, "rgb": [0, 0, 0]}, {"x": 3071, "rgb": [1, 1, 1]}],
    "opacity": [{"x": -1024, "a": 0}, {"x": 3071, "a": 1, "midpoint": 0.5, "sharpness": 0}],
    "gaussians": []
  },
  "tf2d": { "widgets": [] },
  "iso": [{"value": 500, "front": [1, 0.9, 0.8, 1], "back": [0.8, 0.2, 0.2, 1], "enabled": true}],
  "render": { "technique": "preintegrated", "step": 0.5, "shading": {} }
}"#;

fn read_one(text: &str) -> Result<Preset, PresetProblem> {
    let mut all = native::read(text)?;
    assert_eq!(all.len(), 1);
    let imported = all.remove(0);
    assert!(imported.dropped.is_empty(), "native drops nothing");
    Ok(imported.preset)
}

fn rich_preset() -> Preset {
    let mut p = Preset {
        name: "every field — ünïcode too".to_owned(),
        value_range: Some([-1024.0, 3071.0]),
        opacity_unit_distance: 2.5,
        ..Preset::default()
    };
    p.tf1d = Tf1d {
        color_space: ColorSpace::Diverging,
        colors: vec![
            ColorNode {
                x: -1024.0,
                rgb: [0.1 + 0.2, 0.0, 1.0 / 3.0],
            },
            ColorNode {
                x: 3071.0,
                rgb: [1.0, 0.5, 0.25],
            },
        ],
        opacity: vec![
            OpacityNode::linear(-1024.0, 0.0),
            OpacityNode {
                x: 200.125,
                a: 0.3,
                midpoint: 0.25,
                sharpness: 0.75,
            },
            OpacityNode::linear(3071.0, 1.0),
        ],
        gaussians: vec![Gaussian {
            position: 400.0,
            height: 0.6,
            width: 120.0,
            x_bias: -0.2,
            y_bias: 1.5,
        }],
    };
    let color = [0.9, 0.8, 0.7];
    p.tf2d = Tf2d {
        widgets: vec![
            Widget2d {
                shape: WidgetShape::Triangle {
                    value: 300.0,
                    gradient_top: 80.0,
                    half_width: 50.0,
                    gradient_bottom: 5.0,
                },
                color,
                opacity: 0.5,
                softness: 0.25,
                window: None,
            },
            Widget2d {
                shape: WidgetShape::Box {
                    value: [0.0, 100.0],
                    gradient: [0.0, 10.0],
                },
                color,
                opacity: 1.0,
                softness: 0.0,
                window: None,
            },
            Widget2d {
                shape: WidgetShape::Ellipse {
                    center: [1000.0, 30.0],
                    radii: [200.0, 12.0],
                    rotation: 0.7,
                },
                color,
                opacity: 0.2,
                softness: 1.0,
                window: None,
            },
            Widget2d {
                shape: WidgetShape::Polygon {
                    points: vec![[0.0, 0.0], [10.0, 0.0], [5.0, 7.5]],
                },
                color,
                opacity: 0.9,
                softness: 0.1,
                window: None,
            },
        ],
        ..Tf2d::default()
    };
    p.iso = vec![
        IsoSurface {
            value: -500.0,
            front: [0.0, 0.5, 1.0, 0.25],
            back: [1.0, 1.0, 1.0, 1.0],
            enabled: false,
        },
        IsoSurface {
            value: 500.0,
            front: [1.0, 0.9, 0.8, 1.0],
            back: [0.8, 0.2, 0.2, 1.0],
            enabled: true,
        },
    ];
    p.render.technique = Technique::Tf2d;
    p.render.step = 0.25;
    p.render.jitter = Some(true);
    p.render.background = [0.1, 0.2, 0.3];
    p.render.shading.enabled = true;
    p.render.shading.shininess = 64.0;
    p.render.shading.light = Light::Fixed {
        direction: [0.0, -1.0, 0.5],
    };
    p.render.shading.shadows = Shadows {
        enabled: true,
        strength: 0.75,
        softness: 0.3,
    };
    p.render.shading.ambient_occlusion = AmbientOcclusion {
        enabled: true,
        radius: 4.5,
        strength: 0.6,
    };
    p.render.preintegration.mode = PreintegrationMode::Fast;
    p.render.preintegration.size = 1024;
    p
}

#[test]
fn the_issue_example_reads_as_written() {
    let p = read_one(ISSUE_EXAMPLE).unwrap();
    assert_eq!(p.name, "CT bone and skin");
    assert_eq!(p.value_range, Some([-1024.0, 3071.0]));
    assert_eq!(p.opacity_unit_distance, 1.0);
    assert_eq!(p.positions, Positions::Absolute);
    assert_eq!(p.tf1d.color_space, ColorSpace::Rgb);
    assert_eq!(p.tf1d.colors.len(), 2);
    assert_eq!(p.tf1d.colors[1].rgb, [1.0, 1.0, 1.0]);
    // midpoint/sharpness default to 0.5/0 where the file leaves them out.
    assert_eq!(p.tf1d.opacity[0], OpacityNode::linear(-1024.0, 0.0));
    assert_eq!(p.tf1d.opacity[1], OpacityNode::linear(3071.0, 1.0));
    assert_eq!(p.iso.len(), 1);
    assert_eq!(p.iso[0].front, [1.0, 0.9, 0.8, 1.0]);
    assert!(p.iso[0].enabled);
    assert_eq!(p.render.technique, Technique::Preintegrated);
    assert_eq!(p.render.step, 0.5);
    // "shading": {} takes every default.
    assert_eq!(p.render.shading, voltf_core::preset::Shading::default());
}

#[test]
fn minimal_file_takes_documented_defaults() {
    let p = read_one(r#"{"format": "voltf-preset", "version": 1}"#).unwrap();
    assert_eq!(
        p.value_range, None,
        "absent value_range means the volume's range"
    );
    assert_eq!(p.opacity_unit_distance, 1.0);
    assert!(p.tf1d.colors.is_empty() && p.tf2d.widgets.is_empty() && p.iso.is_empty());
    assert_eq!(p, Preset::default());
}

#[test]
fn every_field_round_trips_exactly() {
    let original = rich_preset();
    let text = native::write(&original).unwrap();
    let back = read_one(&text).unwrap();
    assert_eq!(back, original);
    // And the text is a fixed point: writing what was read gives the same bytes.
    assert_eq!(native::write(&back).unwrap(), text);
}

#[test]
fn shadows_and_occlusion_read_as_written_and_older_presets_stay_as_they_were() {
    let text = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"enabled": true,
            "shadows": {"enabled": true, "strength": 0.5, "softness": 0.25},
            "ambient_occlusion": {"enabled": true, "radius": 3.0, "strength": 0.4}}}}"#;
    let shading = read_one(text).unwrap().render.shading;
    assert_eq!(
        shading.shadows,
        Shadows {
            enabled: true,
            strength: 0.5,
            softness: 0.25
        }
    );
    assert_eq!(
        shading.ambient_occlusion,
        AmbientOcclusion {
            enabled: true,
            radius: 3.0,
            strength: 0.4
        }
    );
    // A key left out takes its default; an unknown key is an error naming it.
    let partial = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"shadows": {"enabled": true}}}}"#;
    let shadows = read_one(partial).unwrap().render.shading.shadows;
    assert!(shadows.enabled);
    assert_eq!((shadows.strength, shadows.softness), (1.0, 0.0));
    let unknown = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"shadows": {"hardness": 1}}}}"#;
    assert!(error_of(unknown).contains("hardness"));
    let outside = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"ambient_occlusion": {"radius": -2}}}}"#;
    assert!(error_of(outside).contains("render.shading.ambient_occlusion.radius"));
    let strength = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"shadows": {"strength": 2}}}}"#;
    assert!(error_of(strength).contains("render.shading.shadows.strength"));
    // A preset written before shadows existed reads with both off and writes back without
    // their keys: its bytes do not change.
    let older = read_one(ISSUE_EXAMPLE).unwrap();
    assert!(!older.render.shading.shadows.enabled);
    assert!(!older.render.shading.ambient_occlusion.enabled);
    let written = native::write(&older).unwrap();
    assert!(!written.contains("shadows") && !written.contains("ambient_occlusion"));
}

#[test]
fn the_environment_reads_as_written_and_older_presets_stay_as_they_were() {
    let text = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"enabled": true,
            "environment": {"enabled": true, "map": "maps/hall.hdr", "strength": 1.5,
                            "rotation_deg": -30, "follow_camera": true}}}}"#;
    let preset = read_one(text).unwrap();
    assert_eq!(
        preset.render.shading.environment,
        EnvironmentLight {
            enabled: true,
            map: "maps/hall.hdr".to_owned(),
            strength: 1.5,
            rotation_deg: -30.0,
            follow_camera: true,
        }
    );
    // Written and read back unchanged.
    let again = read_one(&native::write(&preset).unwrap()).unwrap();
    assert_eq!(
        again.render.shading.environment,
        preset.render.shading.environment
    );
    // Keys left out take their defaults: the studio at strength 1, unturned, with the scene.
    let partial = r#"{"format": "voltf-preset", "version": 1,
        "render": {"shading": {"environment": {"enabled": true}}}}"#;
    let environment = read_one(partial).unwrap().render.shading.environment;
    assert_eq!(
        (environment.map.as_str(), environment.strength),
        ("studio", 1.0)
    );
    for (bad, key) in [
        (r#"{"strength": -1}"#, "render.shading.environment.strength"),
        (r#"{"map": ""}"#, "render.shading.environment.map"),
        (r#"{"blur": 2}"#, "blur"),
    ] {
        let text = format!(
            r#"{{"format": "voltf-preset", "version": 1,
                "render": {{"shading": {{"environment": {bad}}}}}}}"#
        );
        assert!(error_of(&text).contains(key), "{bad}: {}", error_of(&text));
    }
    let older = read_one(ISSUE_EXAMPLE).unwrap();
    assert!(!older.render.shading.environment.enabled);
    assert!(!native::write(&older).unwrap().contains("environment"));
}

#[test]
fn the_path_tracer_and_its_area_light_read_as_written() {
    let text = r#"{"format": "voltf-preset", "version": 1,
        "render": {"path_tracing": {"enabled": true, "samples": 64, "bounces": 4,
            "light": {"enabled": true, "intensity": 2.5, "rgb": [1, 0.9, 0.8],
                      "azimuth_deg": 30, "elevation_deg": -10, "size_deg": 40,
                      "distance": 6}}}}"#;
    let preset = read_one(text).unwrap();
    let tracing = preset.render.path_tracing;
    assert_eq!(
        (tracing.enabled, tracing.samples, tracing.bounces),
        (true, 64, 4)
    );
    assert_eq!(
        tracing.light,
        AreaLight {
            enabled: true,
            intensity: 2.5,
            rgb: [1.0, 0.9, 0.8],
            azimuth_deg: 30.0,
            elevation_deg: -10.0,
            size_deg: 40.0,
            distance: 6.0,
        }
    );
    let again = read_one(&native::write(&preset).unwrap()).unwrap();
    assert_eq!(again.render.path_tracing, tracing);
    // Without a light key the light is off, and an unlit tracer writes no light key.
    let unlit = read_one(
        r#"{"format": "voltf-preset", "version": 1,
            "render": {"path_tracing": {"enabled": true}}}"#,
    )
    .unwrap();
    assert!(!unlit.render.path_tracing.light.enabled);
    let written: serde_json::Value = serde_json::from_str(&native::write(&unlit).unwrap()).unwrap();
    assert!(
        written["render"]["path_tracing"].get("light").is_none(),
        "{written}"
    );
    for (bad, key) in [
        (r#"{"size_deg": 0}"#, "render.path_tracing.light.size_deg"),
        (r#"{"size_deg": 171}"#, "render.path_tracing.light.size_deg"),
        (r#"{"distance": 0.5}"#, "render.path_tracing.light.distance"),
        (
            r#"{"intensity": -1}"#,
            "render.path_tracing.light.intensity",
        ),
        (r#"{"rgb": [2, 0, 0]}"#, "render.path_tracing.light.rgb"),
        (r#"{"power": 2}"#, "power"),
    ] {
        let text = format!(
            r#"{{"format": "voltf-preset", "version": 1,
                "render": {{"path_tracing": {{"light": {bad}}}}}}}"#
        );
        assert!(error_of(&text).contains(key), "{bad}: {}", error_of(&text));
    }
}

#[test]
fn reading_sorts_nodes_and_iso_surfaces() {
    let text = r#"{"format": "voltf-preset", "version": 1,
        "tf1d": {"opacity": [{"x": 5, "a": 1}, {"x": 1, "a": 0}],
                 "colors": [{"x": 9, "rgb": [1, 1, 1]}, {"x": -3, "rgb": [0, 0, 0]}]},
        "iso": [{"value": 7, "front": [1,1,1,1], "back": [1,1,1,1]},
                {"value": 2, "front": [0,0,0,1], "back": [0,0,0,1]}]}"#;
    let p = read_one(text).unwrap();
    let xs: Vec<f64> = p.tf1d.opacity.iter().map(|n| n.x).collect();
    assert_eq!(xs, [1.0, 5.0]);
    let xs: Vec<f64> = p.tf1d.colors.iter().map(|n| n.x).collect();
    assert_eq!(xs, [-3.0, 9.0]);
    let vs: Vec<f64> = p.iso.iter().map(|n| n.value).collect();
    assert_eq!(vs, [2.0, 7.0]);
    assert!(p.iso.iter().all(|i| i.enabled), "enabled defaults to true");
}

fn error_of(text: &str) -> String {
    match native::read(text) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn missing_format_is_a_clear_error() {
    let e = error_of(r#"{"version": 1, "name": "x"}"#);
    assert!(e.contains("format") && e.contains("missing"), "{e}");
    let e = error_of(r#"{"format": "something-else", "version": 1}"#);
    assert!(e.contains("format") && e.contains("something-else"), "{e}");
}

#[test]
fn newer_version_is_a_clear_error() {
    let Err(PresetProblem::Version { found, supported }) =
        native::read(r#"{"format": "voltf-preset", "version": 2, "future_field": 1}"#)
    else {
        panic!("a newer version must be refused as such");
    };
    assert_eq!((found, supported), (2, 1));
    let e = error_of(r#"{"format": "voltf-preset"}"#);
    assert!(e.contains("version"), "{e}");
    let e = error_of(r#"{"format": "voltf-preset", "version": "one"}"#);
    assert!(e.contains("version"), "{e}");
}

#[test]
fn unknown_fields_are_errors_naming_the_field() {
    for (text, field) in [
        (
            r#"{"format": "voltf-preset", "version": 1, "colour_map": 3}"#,
            "colour_map",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1, "tf1d": {"colours": []}}"#,
            "colours",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1,
                "tf1d": {"opacity": [{"x": 0, "a": 0, "alpha": 1}]}}"#,
            "alpha",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1, "render": {"shading": {"glossy": true}}}"#,
            "glossy",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1, "tf2d": {"widgets": [{"shape":
                {"kind": "box", "value": [0, 1], "gradient": [0, 1], "angle": 3},
                "color": [1, 1, 1], "opacity": 1}]}}"#,
            "angle",
        ),
    ] {
        let e = error_of(text);
        assert!(e.contains(field), "{field}: {e}");
        assert!(e.contains("line"), "serde names the line: {e}");
    }
}

#[test]
fn arrays_where_the_format_has_objects_are_refused_naming_the_key() {
    for (body, key) in [
        (r#""tf1d": ["hsv"]"#, "tf1d"),
        (r#""tf1d": []"#, "tf1d"),
        (r#""render": ["post"]"#, "render"),
        (
            r#""tf1d": {"opacity": [{"x": 0, "a": 0}, [5, 0.5]]}"#,
            "tf1d.opacity[1]",
        ),
        (r#""render": {"shading": [true]}"#, "render.shading"),
        (r#""iso": [[1, [1, 1, 1, 1], [1, 1, 1, 1]]]"#, "iso[0]"),
    ] {
        let text = format!(r#"{{"format": "voltf-preset", "version": 1, {body}}}"#);
        let e = error_of(&text);
        assert!(e.contains(key) && e.contains("array"), "{body}: {e}");
    }
    // Arrays where the format has arrays stay fine.
    let ok = r#"{"format": "voltf-preset", "version": 1, "value_range": [0, 10],
        "tf1d": {"colors": [{"x": 0, "rgb": [1, 0, 0]}]}}"#;
    assert!(native::read(ok).is_ok());
}

#[test]
fn malformed_and_invalid_values_are_refused() {
    let e = error_of(r#"{"format": "voltf-preset", "version": 1, "name": "x""#);
    assert!(e.contains("line 1"), "{e}");
    for (text, key) in [
        (
            r#"{"format": "voltf-preset", "version": 1, "value_range": [5, 1]}"#,
            "value_range",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1, "opacity_unit_distance": 0}"#,
            "opacity_unit_distance",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1, "render": {"step": -1}}"#,
            "render.step",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1,
                "render": {"preintegration": {"size": 100000}}}"#,
            "render.preintegration.size",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1,
                "iso": [{"value": 1, "front": [1, 1, 2, 1], "back": [0, 0, 0, 0]}]}"#,
            "iso",
        ),
        (
            r#"{"format": "voltf-preset", "version": 1, "render": {"technique": "raytrace"}}"#,
            "raytrace",
        ),
    ] {
        let e = error_of(text);
        assert!(e.contains(key), "{key}: {e}");
    }
}

#[test]
fn relative_positions_resolve_against_the_value_range() {
    let mut p = rich_preset();
    p.positions = Positions::Relative;
    p.value_range = None;
    p.tf1d.colors = vec![
        ColorNode {
            x: 0.0,
            rgb: [0.0; 3],
        },
        ColorNode {
            x: 0.25,
            rgb: [1.0; 3],
        },
    ];
    p.tf1d.gaussians[0].position = 0.5;
    p.tf1d.gaussians[0].width = 0.125;
    p.iso[1].value = 0.75;
    let text = native::write(&p).unwrap();
    assert!(text.contains(r#""positions": "relative""#), "{text}");
    let p = read_one(&text).unwrap();
    let r = p.resolved([100.0, 500.0]);
    assert_eq!(r.positions, Positions::Absolute);
    assert_eq!(r.tf1d.colors[0].x, 100.0);
    assert_eq!(r.tf1d.colors[1].x, 200.0);
    assert_eq!(r.tf1d.gaussians[0].position, 300.0);
    assert_eq!(r.tf1d.gaussians[0].width, 50.0);
    assert_eq!(r.iso[1].value, 400.0);
    let WidgetShape::Box { value, gradient } = r.tf2d.widgets[1].shape else {
        panic!("box stays a box");
    };
    assert_eq!(value, [100.0, 100.0 + 100.0 * 400.0]);
    assert_eq!(gradient, [0.0, 10.0], "gradients are not value positions");
    // Absolute presets are left alone.
    let a = rich_preset();
    assert_eq!(a.resolved([0.0, 1.0]), a);
}

#[test]
fn window_level_moves_every_position_and_scales_every_opacity() {
    let p = rich_preset();
    let moved = p.window_leveled(100.0, 0.5);
    for (a, b) in p.tf1d.colors.iter().zip(&moved.tf1d.colors) {
        assert_eq!(b.x, a.x + 100.0);
        assert_eq!(b.rgb, a.rgb);
    }
    for (a, b) in p.tf1d.opacity.iter().zip(&moved.tf1d.opacity) {
        assert_eq!((b.x, b.a), (a.x + 100.0, a.a * 0.5));
    }
    for (a, b) in p.tf1d.gaussians.iter().zip(&moved.tf1d.gaussians) {
        assert_eq!(
            (b.position, b.height, b.width),
            (a.position + 100.0, a.height * 0.5, a.width)
        );
    }
    for (a, b) in p.iso.iter().zip(&moved.iso) {
        assert_eq!(b.value, a.value + 100.0);
        assert_eq!(b.front, a.front);
    }
    assert_eq!(moved.tf2d.widgets.len(), p.tf2d.widgets.len());
    for (a, b) in p.tf2d.widgets.iter().zip(&moved.tf2d.widgets) {
        assert_eq!(b.opacity, a.opacity * 0.5);
        let mut shifted = a.clone();
        shifted.translate([100.0, 0.0]);
        assert_eq!(b.shape, shifted.shape);
    }
    // Opacities clamp at 1; the identity changes nothing.
    let doubled = p.window_leveled(0.0, 1e6);
    assert!(doubled.tf1d.opacity.iter().all(|n| n.a <= 1.0));
    assert_eq!(p.window_leveled(0.0, 1.0), p);
}
