//! 3D Slicer's volume-rendering presets file (`presets.xml`), import only.
//!
//! Followed: Slicer's own file, `Modules/Loadable/VolumeRendering/Resources/presets.xml`
//! (github.com/Slicer/Slicer), and the parser it goes through,
//! `vtkMRMLVolumePropertyNode::DataFromString`/`NodesFromString` in
//! `Modules/Loadable/VolumeRendering/MRML/vtkMRMLVolumePropertyNode.cxx`.
//!
//! The root element (`<MRML>` in Slicer's file) holds one `<VolumeProperty>` element per preset,
//! each with attributes:
//! - `name` → [`Preset::name`];
//! - `scalarOpacity`, `colorTransfer`, `gradientOpacity`: a count, then that many numbers — the
//!   count is of numbers, not of points: 2 per opacity point (x, a), 4 per colour point
//!   (x, r, g, b). Slicer rejects a count that is not a multiple of the point size; so do we, and
//!   also a count that does not match the numbers that follow;
//! - `shade`, `ambient`, `diffuse`, `specular`, `specularPower` → [`Preset::render`]'s shading
//!   (enabled, ambient, diffuse, specular, shininess);
//! - `interpolation` (1 linear, 0 nearest): voltf always interpolates linearly, so nearest is
//!   noted as dropped;
//! - `effectiveRange` is ignored: it is the range Slicer's editor zooms to, outside of which the
//!   functions are constant anyway (and one of Slicer's own presets, `CT-X-ray`, holds the
//!   malformed `-250.0.0` there, which Slicer parses leniently).
//!
//! A gradient opacity that is 1 everywhere (`4 0 1 255 1` in most presets) changes nothing and is
//! dropped silently; any other gradient opacity is noted as dropped. Two points at the same x (as
//! in `uCT-Bone-8bit`) are kept as a step; Slicer nudges the second one up by a few float32 ulps,
//! which renders the same.

use super::interchange_util::{attr_number_opt, finish, parse_number, parse_xml, unit, xml_path};
use super::{Imported, Preset, PresetProblem};
use crate::tf::{ColorNode, OpacityNode, Tf1d};

/// Reads every `<VolumeProperty>` in a Slicer `presets.xml`, in file order.
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    let doc = parse_xml(text)?;
    let presets: Vec<Imported> = doc
        .descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == "VolumeProperty")
        .map(read_property)
        .collect::<Result<_, _>>()?;
    if presets.is_empty() {
        return Err(PresetProblem::Empty);
    }
    Ok(presets)
}

fn read_property(node: roxmltree::Node<'_, '_>) -> Result<Imported, PresetProblem> {
    let mut dropped = Vec::new();
    let name = node.attribute("name").unwrap_or_default().to_owned();

    let opacity = points(node, "scalarOpacity", 2)?
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let key = xml_path(node, &format!("@scalarOpacity point {i}"));
            Ok(OpacityNode::linear(p[0], unit(&key, p[1])?))
        })
        .collect::<Result<Vec<_>, PresetProblem>>()?;
    let colors = points(node, "colorTransfer", 4)?
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let key = xml_path(node, &format!("@colorTransfer point {i}"));
            Ok(ColorNode {
                x: p[0],
                rgb: [unit(&key, p[1])?, unit(&key, p[2])?, unit(&key, p[3])?],
            })
        })
        .collect::<Result<Vec<_>, PresetProblem>>()?;

    if node.attribute("gradientOpacity").is_some() {
        let gradient = points(node, "gradientOpacity", 2)?;
        if gradient.iter().any(|p| (p[1] - 1.0).abs() > 1e-9) {
            dropped.push(format!(
                "gradient opacity ({} points) is not carried over; voltf's 1D TF has no \
                 gradient-magnitude factor (use a 2D TF widget instead)",
                gradient.len()
            ));
        }
    }

    let mut preset = Preset {
        name,
        tf1d: Tf1d {
            colors,
            opacity,
            ..Tf1d::default()
        },
        ..Preset::default()
    };

    // Slicer writes every lighting attribute; the defaults are vtkVolumeProperty's for a file
    // that leaves one out.
    let shading = &mut preset.render.shading;
    shading.enabled = attr_number_opt(node, "shade")?.is_some_and(|s| s != 0.0);
    shading.ambient = attr_number_opt(node, "ambient")?.unwrap_or(0.1);
    shading.diffuse = attr_number_opt(node, "diffuse")?.unwrap_or(0.7);
    shading.specular = attr_number_opt(node, "specular")?.unwrap_or(0.2);
    shading.shininess = attr_number_opt(node, "specularPower")?.unwrap_or(10.0);

    if attr_number_opt(node, "interpolation")? == Some(0.0) {
        dropped.push(
            "nearest-neighbour interpolation is not carried over; voltf interpolates linearly"
                .to_owned(),
        );
    }
    finish(preset, dropped)
}

/// The points of a count-prefixed attribute: `count` numbers follow, `size` per point.
fn points(
    node: roxmltree::Node<'_, '_>,
    attribute: &str,
    size: usize,
) -> Result<Vec<Vec<f64>>, PresetProblem> {
    let key = xml_path(node, &format!("@{attribute}"));
    let Some(text) = node.attribute(attribute) else {
        return Err(PresetProblem::key(key, "missing attribute"));
    };
    let mut tokens = text.split_ascii_whitespace();
    let Some(first) = tokens.next() else {
        return Err(PresetProblem::key(
            key,
            "empty; expected a count and the numbers",
        ));
    };
    let Ok(count) = first.parse::<usize>() else {
        return Err(PresetProblem::key(
            key,
            format!("the leading count {first:?} is not a non-negative integer"),
        ));
    };
    if !count.is_multiple_of(size) {
        return Err(PresetProblem::key(
            key,
            format!("the count {count} is not a multiple of {size} (numbers per point)"),
        ));
    }
    // Count the numbers before collecting them, so that a huge count never becomes an allocation.
    let found = tokens.clone().count();
    if found != count {
        return Err(PresetProblem::key(
            key,
            format!("the count says {count} numbers follow, but {found} do"),
        ));
    }
    let numbers = tokens
        .enumerate()
        .map(|(i, t)| parse_number(&format!("{key} number {}", i + 1), t))
        .collect::<Result<Vec<f64>, _>>()?;
    Ok(numbers.chunks_exact(size).map(<[f64]>::to_vec).collect())
}
