//! ParaView colour-map / transfer-function presets (JSON): import and export.
//!
//! Followed: the preset files ParaView ships and exports (`Remoting/Views/ColorMaps.json`, the
//! "Export" button of its Choose Preset dialog; read by `vtkSMTransferFunctionPresets` and
//! applied by `vtkSMTransferFunctionProxy::ApplyPreset`) and vtk.js's copy of them
//! (`Rendering/Core/ColorTransferFunction/ColorMaps.json`). A file is a JSON array of objects
//! (a single object is accepted too), each with:
//! - `Name`;
//! - `ColorSpace`: `RGB`, `HSV`, `Lab`, `Diverging`, which voltf has; `Lab/CIEDE2000` is read as
//!   `Lab` and `Step` as `RGB`, each with a note; absent means `RGB` (ParaView would keep the
//!   colour map's current space);
//! - `RGBPoints`: flat x, r, g, b, … (colours in [0, 1]);
//! - `Points`: flat x, a, midpoint, sharpness, … — the opacity function. Colour maps have none;
//!   they import with no opacity nodes;
//! - `NanColor`/`NanOpacity`, `AboveRangeColor`/`BelowRangeColor` when their `Use…` flag is on,
//!   `IndexedColors`/`Annotations` (categorical maps) and `UseLogScale` true are noted as dropped
//!   (voltf has no NaN colour, no out-of-range colours, no categorical or log mapping);
//! - `Creator`, `License`, `Source`, `DefaultMap`, `AbsoluteRange` are ignored; any other key is
//!   noted.
//!
//! Positions are read as the data values the file holds ([`super::Positions::Absolute`]). ParaView
//! rescales a preset onto the data range when it applies one, so a colour map spanning [0, 1]
//! may need "fit to data" in voltf.
//!
//! [`write()`] writes one preset as a one-element array with `Name`, `ColorSpace`, `HSVWrap` (the
//! integer 1, for voltf's short-way HSV), `RGBPoints` and `Points` (omitted when there are no
//! opacity nodes and no Gaussians, as in a colour map). So that ParaView shows it as voltf does,
//! whether "Use preset range" is ticked or not:
//! - both lists span the same values — the preset's value range (`[0, 1]` for a relative preset
//!   without one), widened to the nodes — with end points holding the end values, because the
//!   default Apply rescales each list from its own first-to-last span onto the data range;
//! - no colour nodes is written as black over that span (an empty `RGBPoints` ParaView refuses);
//! - Gaussians have no ParaView form: the whole opacity (nodes plus Gaussians) is written as
//!   linear points, with a step to the value outside at each Gaussian's edge and bisection
//!   inside until linear interpolation is within 2.5·10⁻⁴, the largest difference being noted.

use serde_json::{Map, Value, json};

use super::export_curve;
use super::interchange_util::{
    finish, json_bool, json_numbers, json_object, json_str, push_common_losses, strip_bom, unit,
};
use super::{Exported, Imported, Preset, PresetProblem};
use crate::tf::{ColorNode, ColorSpace, OpacityNode, Tf1d};

/// Keys that carry nothing voltf renders and are skipped without a note.
const IGNORED_KEYS: [&str; 5] = [
    "Creator",
    "License",
    "Source",
    "DefaultMap",
    "AbsoluteRange",
];

/// Keys handled below (read, or noted when they change the rendering).
const KNOWN_KEYS: [&str; 15] = [
    "Name",
    "ColorSpace",
    "HSVWrap",
    "RGBPoints",
    "Points",
    "NanColor",
    "NanOpacity",
    "IndexedColors",
    "IndexedOpacities",
    "Annotations",
    "UseLogScale",
    "AboveRangeColor",
    "BelowRangeColor",
    "UseAboveRangeColor",
    "UseBelowRangeColor",
];

/// Reads every preset in a ParaView preset file, in file order.
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    let root: Value = serde_json::from_str(strip_bom(text))?;
    match &root {
        Value::Array(items) => {
            if items.is_empty() {
                return Err(PresetProblem::Empty);
            }
            items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    let key = format!("[{i}]");
                    read_one(&key, json_object(&key, item)?)
                })
                .collect()
        }
        Value::Object(object) => Ok(vec![read_one("", object)?]),
        _ => Err(PresetProblem::Invalid(
            "a ParaView preset file is a JSON array of presets (or one preset object)".to_owned(),
        )),
    }
}

fn read_one(prefix: &str, object: &Map<String, Value>) -> Result<Imported, PresetProblem> {
    let key = |name: &str| {
        if prefix.is_empty() {
            name.to_owned()
        } else {
            format!("{prefix}.{name}")
        }
    };
    let mut dropped = Vec::new();

    let name = match object.get("Name") {
        Some(v) => json_str(&key("Name"), v)?.to_owned(),
        None => String::new(),
    };

    let color_space = match object.get("ColorSpace") {
        None => ColorSpace::Rgb,
        Some(v) => match json_str(&key("ColorSpace"), v)? {
            "RGB" => ColorSpace::Rgb,
            // ParaView's lookup-table proxy leaves `HSVWrap` off (VTK's class default is on).
            "HSV" => match object.get("HSVWrap") {
                Some(v) if truthy(&key("HSVWrap"), v)? => ColorSpace::Hsv,
                _ => ColorSpace::HsvLinear,
            },
            // One preset of ParaView's own set ("Linear Green (Gr4L)") spells Lab this way.
            "Lab" | "CIELAB" => ColorSpace::Lab,
            "Diverging" => ColorSpace::Diverging,
            "Lab/CIEDE2000" => {
                dropped.push(
                    "colour space Lab/CIEDE2000 is read as Lab (voltf interpolates straight in \
                     CIELAB, not along CIEDE2000 distances)"
                        .to_owned(),
                );
                ColorSpace::Lab
            }
            "Step" => {
                dropped.push(
                    "colour space Step (constant colour between points) is read as RGB \
                     interpolation"
                        .to_owned(),
                );
                ColorSpace::Rgb
            }
            other => {
                return Err(PresetProblem::key(
                    key("ColorSpace"),
                    format!(
                        "{other:?} is not one of RGB, HSV, Lab, Diverging, Lab/CIEDE2000, Step"
                    ),
                ));
            }
        },
    };

    let colors = match object.get("RGBPoints") {
        Some(v) => {
            let k = key("RGBPoints");
            let numbers = json_numbers(&k, v)?;
            groups(&k, &numbers, 4, "x, r, g, b")?
                .enumerate()
                .map(|(i, p)| {
                    let channel = |c: usize| unit(&format!("{k}[{}]", 4 * i + c), p[c]);
                    Ok(ColorNode {
                        x: p[0],
                        rgb: [channel(1)?, channel(2)?, channel(3)?],
                    })
                })
                .collect::<Result<Vec<_>, PresetProblem>>()?
        }
        None => Vec::new(),
    };
    let opacity = match object.get("Points") {
        Some(v) => {
            let k = key("Points");
            let numbers = json_numbers(&k, v)?;
            groups(&k, &numbers, 4, "x, a, midpoint, sharpness")?
                .enumerate()
                .map(|(i, p)| {
                    let field = |c: usize| unit(&format!("{k}[{}]", 4 * i + c), p[c]);
                    Ok(OpacityNode {
                        x: p[0],
                        a: field(1)?,
                        midpoint: field(2)?,
                        sharpness: field(3)?,
                    })
                })
                .collect::<Result<Vec<_>, PresetProblem>>()?
        }
        None => Vec::new(),
    };

    note_extras(&key, object, &mut dropped)?;
    if colors.is_empty() && opacity.is_empty() && !object.contains_key("IndexedColors") {
        return Err(PresetProblem::key(
            key("RGBPoints"),
            "missing, and there are no Points either: nothing to import",
        ));
    }

    let preset = Preset {
        name,
        tf1d: Tf1d {
            color_space,
            colors,
            opacity,
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    finish(preset, dropped)
}

/// The flat `numbers` as groups of `size`; `what` names the fields of a group for the error.
fn groups<'a>(
    key: &str,
    numbers: &'a [f64],
    size: usize,
    what: &str,
) -> Result<std::slice::ChunksExact<'a, f64>, PresetProblem> {
    if !numbers.len().is_multiple_of(size) {
        return Err(PresetProblem::key(
            key,
            format!(
                "{} values is not a multiple of {size} ({what} per point)",
                numbers.len()
            ),
        ));
    }
    Ok(numbers.chunks_exact(size))
}

/// Notes what the preset has that voltf drops: NaN and out-of-range colours, categorical and
/// log mapping, unknown keys.
fn note_extras(
    key: &dyn Fn(&str) -> String,
    object: &Map<String, Value>,
    dropped: &mut Vec<String>,
) -> Result<(), PresetProblem> {
    if let Some(v) = object.get("NanColor") {
        let rgb = json_numbers(&key("NanColor"), v)?;
        dropped.push(format!(
            "the NaN colour {rgb:?} is not carried over (voltf has no NaN colour)"
        ));
    }
    if object.contains_key("NanOpacity") {
        dropped.push("the NaN opacity is not carried over".to_owned());
    }
    for (flag, color, side) in [
        ("UseAboveRangeColor", "AboveRangeColor", "above"),
        ("UseBelowRangeColor", "BelowRangeColor", "below"),
    ] {
        let used = match object.get(flag) {
            Some(v) => truthy(&key(flag), v)?,
            None => false,
        };
        if used && object.contains_key(color) {
            dropped.push(format!(
                "the {side}-range colour is not carried over; voltf holds the end colour"
            ));
        }
    }
    if object.contains_key("IndexedColors") || object.contains_key("Annotations") {
        dropped.push(
            "the categorical colours (IndexedColors/Annotations) are not carried over; voltf \
             interpolates RGBPoints"
                .to_owned(),
        );
    }
    if let Some(v) = object.get("UseLogScale")
        && truthy(&key("UseLogScale"), v)?
    {
        dropped.push(
            "the log-scale mapping is not carried over; positions are mapped linearly".to_owned(),
        );
    }
    for name in object.keys() {
        if !KNOWN_KEYS.contains(&name.as_str()) && !IGNORED_KEYS.contains(&name.as_str()) {
            dropped.push(format!(
                "the key {name:?} is not known to voltf and was skipped"
            ));
        }
    }
    Ok(())
}

/// A flag ParaView writes as `true`/`false` (or, in older exports, 1/0).
fn truthy(key: &str, value: &Value) -> Result<bool, PresetProblem> {
    match value.as_f64() {
        Some(n) => Ok(n != 0.0),
        None => json_bool(key, value),
    }
}

/// Writes `preset` as a ParaView preset file (an array with one preset), saying what the format
/// cannot hold.
pub fn write(preset: &Preset) -> Result<Exported, PresetProblem> {
    let framed = export_curve::frame(preset)?;
    let (tf, span, relative) = (&framed.tf, framed.span, framed.relative);
    let mut dropped = Vec::new();

    let color_space = match tf.color_space {
        ColorSpace::Rgb => "RGB",
        ColorSpace::Lab => "Lab",
        ColorSpace::Diverging => "Diverging",
        ColorSpace::Hsv | ColorSpace::HsvLinear => "HSV",
    };
    // ParaView's "Choose Preset" rescales RGBPoints and Points separately, each from its own
    // first-to-last span onto the data range: both lists span `span`, so they stay in register.
    // No colour nodes is black in voltf; an empty list ParaView refuses.
    // ParaView's rescale sorts the points by x with `std::sort`, which may swap the two points
    // of a step: they are written a hair apart.
    let mut colors = export_curve::extend_colors(&tf.colors, span);
    let mut xs: Vec<f64> = colors.iter().map(|c| c.x).collect();
    export_curve::strictly_increasing(&mut xs, span);
    for (c, x) in colors.iter_mut().zip(xs) {
        c.x = x;
    }
    let rgb_points: Vec<f64> = colors
        .iter()
        .flat_map(|c| [c.x, c.rgb[0], c.rgb[1], c.rgb[2]])
        .collect();

    let mut object = Map::new();
    object.insert("Name".to_owned(), json!(preset.name));
    object.insert("ColorSpace".to_owned(), json!(color_space));
    if tf.color_space == ColorSpace::Hsv {
        // ParaView writes and reads the flag as an integer (a JSON boolean loads as 0).
        object.insert("HSVWrap".to_owned(), json!(1));
    }
    object.insert("RGBPoints".to_owned(), json!(rgb_points));

    // A colour map (no opacity at all) has no Points, as ParaView's own colour maps.
    let opacity: Option<Vec<OpacityNode>> = if tf.gaussians.is_empty() {
        (!tf.opacity.is_empty()).then(|| export_curve::extend_opacity(&tf.opacity, span))
    } else {
        let line = export_curve::opacity_polyline(&framed, false);
        dropped.push(export_curve::sampled_note(
            "the opacity",
            &format!("{} Gaussian(s) have no ParaView form", tf.gaussians.len()),
            line.points.len(),
            line.max_error,
        ));
        Some(
            line.points
                .iter()
                .map(|&(x, [a])| OpacityNode::linear(x, a))
                .collect(),
        )
    };
    if let Some(mut nodes) = opacity {
        let mut xs: Vec<f64> = nodes.iter().map(|o| o.x).collect();
        export_curve::strictly_increasing(&mut xs, span);
        for (o, x) in nodes.iter_mut().zip(xs) {
            o.x = x;
        }
        let points: Vec<f64> = nodes
            .iter()
            .flat_map(|o| [o.x, o.a, o.midpoint, o.sharpness])
            .collect();
        object.insert("Points".to_owned(), json!(points));
    }

    if relative {
        dropped.push(
            "positions are fractions of the value range and are written over [0, 1] (ParaView's \
             default Apply rescales them onto the data range)"
                .to_owned(),
        );
    } else if let Some([lo, hi]) = preset.value_range {
        dropped.push(format!(
            "the value range [{lo}, {hi}] is kept only as the span both lists cover; ParaView \
             presets have no range of their own"
        ));
    }
    push_common_losses(preset, &mut dropped);

    let text = serde_json::to_string_pretty(&Value::Array(vec![Value::Object(object)]))?;
    Ok(Exported {
        text: text + "\n",
        dropped,
    })
}
