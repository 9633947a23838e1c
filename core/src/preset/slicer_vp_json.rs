//! 3D Slicer 5's volume-property JSON (`.vp.json`): import and export.
//!
//! Followed: the schema `Modules/Loadable/VolumeRendering/Resources/Schema/
//! volume-property-schema-v1.0.0.json` and its reader and writer,
//! `Modules/Loadable/VolumeRendering/MRML/vtkMRMLVolumePropertyJsonStorageNode.cxx`
//! (github.com/Slicer/Slicer).
//!
//! ```json
//! { "@schema": "…/volume-property-schema-v1.0.0.json#",
//!   "volumeProperties": [ {
//!     "effectiveRange": [lo, hi], "isoSurfaceValues": [], "independentComponents": true,
//!     "interpolationType": "linear", "useClippedVoxelIntensity": false,
//!     "clippedVoxelIntensity": 0, "scatteringAnisotropy": 0,
//!     "components": [ {
//!       "componentWeight": 1, "shade": true,
//!       "lighting": { "diffuse": 0.9, "ambient": 0.1, "specular": 0.2, "specularPower": 10 },
//!       "disableGradientOpacity": false, "scalarOpacityUnitDistance": 1,
//!       "rgbTransferFunction": { "type": "colorTransferFunction",
//!         "points": [ { "x": 0, "color": [r, g, b], "midpoint": 0.5, "sharpness": 0 } ] },
//!       "scalarOpacity": { "type": "piecewiseLinearFunction",
//!         "points": [ { "x": 0, "y": 0, "midpoint": 0.5, "sharpness": 0 } ] },
//!       "gradientOpacity": { "type": "piecewiseLinearFunction", "points": [ … ] } } ] } ] }
//! ```
//!
//! What voltf takes: the first component's colour and scalar-opacity points (opacity midpoint and
//! sharpness too), its shading (`shade` and `lighting`) and `scalarOpacityUnitDistance`. The
//! schema requires `x` and `y`/`color` in every point; a missing one is an error here (Slicer
//! would read 0). What it notes as dropped: colour-point midpoint/sharpness other than 0.5/0
//! (voltf's colour nodes interpolate straight), gradient opacity that is not 1 everywhere (unless
//! `disableGradientOpacity`), iso-surface values, non-linear interpolation, clipped voxel
//! intensity, scattering anisotropy, a grey transfer function, and components after the first.
//! `effectiveRange` is the editor's view range and is ignored; so are `componentWeight` (a single
//! component's weight scales nothing) and `independentComponents`.
//!
//! The format carries no name (Slicer names the node after the file), so the preset is named by
//! a non-standard `"name"` string when one is present, else left empty for the caller to name
//! after the file.
//!
//! [`write()`] writes one property in the layout above (with a `"name"`): colours as RGB points
//! (HSV, Lab and Diverging sampled into linear points, the largest difference noted), the opacity
//! with its midpoint/sharpness (Gaussians sampled likewise), both lists over one span (the
//! `effectiveRange`), shading, `scalarOpacityUnitDistance`, and a gradient opacity of 1.

use serde_json::{Map, Value, json};

use super::export_curve;
use super::interchange_util::{
    Holds, finish, json_array, json_bool, json_number, json_numbers, json_object, json_str,
    push_losses, strip_bom, unit,
};
use super::slicer_xml::SlicerCurves;
use super::{Exported, Imported, Preset, PresetProblem};
use crate::tf::{ColorNode, OpacityNode, Tf1d};

/// Reads every entry of `volumeProperties`, in file order.
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    let root: Value = serde_json::from_str(strip_bom(text))?;
    let root = json_object("(root)", &root)?;
    let Some(list) = root.get("volumeProperties") else {
        return Err(PresetProblem::key(
            "volumeProperties",
            "missing; a Slicer .vp.json holds its presets in a \"volumeProperties\" array",
        ));
    };
    let list = json_array("volumeProperties", list)?;
    if list.is_empty() {
        return Err(PresetProblem::Empty);
    }
    list.iter()
        .enumerate()
        .map(|(i, v)| {
            let key = format!("volumeProperties[{i}]");
            read_property(&key, json_object(&key, v)?)
        })
        .collect()
}

fn read_property(key: &str, object: &Map<String, Value>) -> Result<Imported, PresetProblem> {
    let mut dropped = Vec::new();
    let at = |name: &str| format!("{key}.{name}");

    let name = match object.get("name") {
        Some(v) => json_str(&at("name"), v)?.to_owned(),
        None => String::new(),
    };
    if let Some(v) = object.get("isoSurfaceValues") {
        let values = json_numbers(&at("isoSurfaceValues"), v)?;
        if !values.is_empty() {
            dropped.push(format!(
                "{} iso-surface value(s) {values:?} are not carried over (the file gives them no \
                 colours; add them in voltf's iso table)",
                values.len()
            ));
        }
    }
    if let Some(v) = object.get("interpolationType") {
        let kind = json_str(&at("interpolationType"), v)?;
        if kind != "linear" {
            dropped.push(format!(
                "{kind} interpolation is not carried over; voltf interpolates linearly"
            ));
        }
    }
    if let Some(v) = object.get("useClippedVoxelIntensity")
        && json_bool(&at("useClippedVoxelIntensity"), v)?
    {
        dropped.push("clipped voxel intensity is not carried over".to_owned());
    }
    if let Some(v) = object.get("scatteringAnisotropy") {
        let g = json_number(&at("scatteringAnisotropy"), v)?;
        if g != 0.0 {
            dropped.push(format!(
                "scattering anisotropy {g} is not carried over; voltf renders emission-absorption"
            ));
        }
    }

    let components = match object.get("components") {
        Some(v) => json_array(&at("components"), v)?,
        None => &[],
    };
    let Some(first) = components.first() else {
        return Err(PresetProblem::key(
            at("components"),
            "no component, so no transfer function to import",
        ));
    };
    if components.len() > 1 {
        dropped.push(format!(
            "components 2–{} are not carried over; voltf renders one scalar component",
            components.len()
        ));
    }
    let ckey = at("components[0]");
    let mut preset = read_component(&ckey, json_object(&ckey, first)?, &mut dropped)?;
    preset.name = name;
    finish(preset, dropped)
}

fn read_component(
    key: &str,
    object: &Map<String, Value>,
    dropped: &mut Vec<String>,
) -> Result<Preset, PresetProblem> {
    let at = |name: &str| format!("{key}.{name}");
    let mut preset = Preset::default();

    // Slicer's reader defaults for a component that leaves them out.
    let shading = &mut preset.render.shading;
    shading.enabled = match object.get("shade") {
        Some(v) => json_bool(&at("shade"), v)?,
        None => true,
    };
    shading.ambient = 0.1;
    shading.diffuse = 0.7;
    shading.specular = 0.2;
    shading.shininess = 10.0;
    if let Some(v) = object.get("lighting") {
        let lkey = at("lighting");
        let lighting = json_object(&lkey, v)?;
        let number = |name: &str, default: f64| match lighting.get(name) {
            Some(v) => json_number(&format!("{lkey}.{name}"), v),
            None => Ok(default),
        };
        shading.ambient = number("ambient", 0.1)?;
        shading.diffuse = number("diffuse", 0.7)?;
        shading.specular = number("specular", 0.2)?;
        shading.shininess = number("specularPower", 10.0)?;
    }
    if let Some(v) = object.get("scalarOpacityUnitDistance") {
        let k = at("scalarOpacityUnitDistance");
        let unit_distance = json_number(&k, v)?;
        if unit_distance <= 0.0 {
            return Err(PresetProblem::key(
                k,
                format!("{unit_distance} is not a positive distance"),
            ));
        }
        preset.opacity_unit_distance = unit_distance;
    }

    let colors = match object.get("rgbTransferFunction") {
        Some(v) => read_colors(&at("rgbTransferFunction"), v, dropped)?,
        None => Vec::new(),
    };
    if object.contains_key("grayTransferFunction") {
        dropped.push("the grey transfer function is not carried over".to_owned());
    }
    let opacity = match object.get("scalarOpacity") {
        Some(v) => read_opacity(&at("scalarOpacity"), v)?,
        None => Vec::new(),
    };
    if colors.is_empty() && opacity.is_empty() {
        return Err(PresetProblem::key(
            key,
            "neither rgbTransferFunction nor scalarOpacity holds any point",
        ));
    }

    let gradient_disabled = match object.get("disableGradientOpacity") {
        Some(v) => json_bool(&at("disableGradientOpacity"), v)?,
        None => false,
    };
    if let Some(v) = object.get("gradientOpacity") {
        let gradient = read_opacity(&at("gradientOpacity"), v)?;
        if !gradient_disabled && gradient.iter().any(|n| (n.a - 1.0).abs() > 1e-9) {
            dropped.push(format!(
                "gradient opacity ({} points) is not carried over; voltf's 1D TF has no \
                 gradient-magnitude factor (use a 2D TF widget instead)",
                gradient.len()
            ));
        }
    }

    preset.tf1d = Tf1d {
        colors,
        opacity,
        ..Tf1d::default()
    };
    Ok(preset)
}

/// The `points` array of a transfer-function object.
fn points<'a>(key: &str, value: &'a Value) -> Result<&'a [Value], PresetProblem> {
    let object = json_object(key, value)?;
    let Some(points) = object.get("points") else {
        return Err(PresetProblem::key(format!("{key}.points"), "missing"));
    };
    json_array(&format!("{key}.points"), points)
}

/// A required number in a point object.
fn field(key: &str, point: &Map<String, Value>, name: &str) -> Result<f64, PresetProblem> {
    let k = format!("{key}.{name}");
    match point.get(name) {
        Some(v) => json_number(&k, v),
        None => Err(PresetProblem::key(k, "missing")),
    }
}

/// An optional number in a point object, checked to lie in [0, 1].
fn shape(
    key: &str,
    point: &Map<String, Value>,
    name: &str,
    default: f64,
) -> Result<f64, PresetProblem> {
    match point.get(name) {
        Some(v) => {
            let k = format!("{key}.{name}");
            unit(&k, json_number(&k, v)?)
        }
        None => Ok(default),
    }
}

fn read_colors(
    key: &str,
    value: &Value,
    dropped: &mut Vec<String>,
) -> Result<Vec<ColorNode>, PresetProblem> {
    let mut shaped = 0_usize;
    let nodes = points(key, value)?
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let pkey = format!("{key}.points[{i}]");
            let point = json_object(&pkey, p)?;
            let x = field(&pkey, point, "x")?;
            let ckey = format!("{pkey}.color");
            let Some(color) = point.get("color") else {
                return Err(PresetProblem::key(ckey, "missing"));
            };
            let color = json_numbers(&ckey, color)?;
            let [r, g, b] = color[..] else {
                return Err(PresetProblem::key(
                    ckey,
                    format!("has {} numbers, expected 3 (r, g, b)", color.len()),
                ));
            };
            let midpoint = shape(&pkey, point, "midpoint", 0.5)?;
            let sharpness = shape(&pkey, point, "sharpness", 0.0)?;
            if (midpoint - 0.5).abs() > 1e-9 || sharpness != 0.0 {
                shaped += 1;
            }
            Ok(ColorNode {
                x,
                rgb: [
                    unit(&format!("{ckey}[0]"), r)?,
                    unit(&format!("{ckey}[1]"), g)?,
                    unit(&format!("{ckey}[2]"), b)?,
                ],
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if shaped > 0 {
        dropped.push(format!(
            "midpoint/sharpness of {shaped} colour point(s) are not carried over; voltf \
             interpolates colours straight between nodes"
        ));
    }
    Ok(nodes)
}

fn read_opacity(key: &str, value: &Value) -> Result<Vec<OpacityNode>, PresetProblem> {
    points(key, value)?
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let pkey = format!("{key}.points[{i}]");
            let point = json_object(&pkey, p)?;
            Ok(OpacityNode {
                x: field(&pkey, point, "x")?,
                a: unit(&format!("{pkey}.y"), field(&pkey, point, "y")?)?,
                midpoint: shape(&pkey, point, "midpoint", 0.5)?,
                sharpness: shape(&pkey, point, "sharpness", 0.0)?,
            })
        })
        .collect()
}

/// The schema Slicer 5 names in every `.vp.json` it writes.
const SCHEMA: &str = "https://raw.githubusercontent.com/slicer/slicer/main/Modules/Loadable/\
                      VolumeRendering/Resources/Schema/volume-property-schema-v1.0.0.json#";

/// Writes `preset` as a Slicer `.vp.json` with one volume property, saying what the format
/// cannot hold.
pub fn write(preset: &Preset) -> Result<Exported, PresetProblem> {
    let curves = SlicerCurves::new(preset, true)?;
    let mut dropped = curves.dropped;
    push_losses(
        preset,
        Holds {
            shading: true,
            unit_distance: true,
        },
        &mut dropped,
    );
    // Slicer adds these points to VTK functions that do not allow two at one x (the second
    // would replace the first): a step is written a hair apart.
    let separated = |xs: Vec<f64>| {
        let mut xs = xs;
        export_curve::strictly_increasing(&mut xs, curves.span);
        xs
    };
    let color_xs = separated(curves.colors.iter().map(|c| c.x).collect());
    let colors: Vec<Value> = curves
        .colors
        .iter()
        .zip(color_xs)
        .map(|(c, x)| json!({"x": x, "color": c.rgb, "midpoint": 0.5, "sharpness": 0.0}))
        .collect();
    let opacity_xs = separated(curves.opacity.iter().map(|o| o.x).collect());
    let opacity: Vec<Value> = curves
        .opacity
        .iter()
        .zip(opacity_xs)
        .map(|(o, x)| json!({"x": x, "y": o.a, "midpoint": o.midpoint, "sharpness": o.sharpness}))
        .collect();
    let [lo, hi] = curves.span;
    let gradient = [
        json!({"x": 0.0, "y": 1.0, "midpoint": 0.5, "sharpness": 0.0}),
        json!({"x": 255.0, "y": 1.0, "midpoint": 0.5, "sharpness": 0.0}),
    ];
    let shading = &preset.render.shading;
    let root = json!({
        "@schema": SCHEMA,
        "volumeProperties": [{
            "name": preset.name,
            "effectiveRange": [lo, hi],
            "isoSurfaceValues": [],
            "independentComponents": true,
            "interpolationType": "linear",
            "useClippedVoxelIntensity": false,
            "clippedVoxelIntensity": 0.0,
            "scatteringAnisotropy": 0.0,
            "components": [{
                "componentWeight": 1.0,
                "shade": shading.enabled,
                "lighting": {
                    "diffuse": shading.diffuse,
                    "ambient": shading.ambient,
                    "specular": shading.specular,
                    "specularPower": shading.shininess,
                },
                "disableGradientOpacity": false,
                "scalarOpacityUnitDistance": preset.opacity_unit_distance,
                "rgbTransferFunction": {"type": "colorTransferFunction", "points": colors},
                "scalarOpacity": {"type": "piecewiseFunction", "points": opacity},
                "gradientOpacity": {"type": "piecewiseFunction", "points": gradient},
            }],
        }],
    });
    let text = serde_json::to_string_pretty(&root)? + "\n";
    Ok(Exported { text, dropped })
}
