//! 3D Slicer's volume-rendering presets file (`presets.xml`): import and export.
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
//!
//! [`write()`] writes an `<MRML>` root with one `<VolumeProperty>` as Slicer's file has them. The
//! strings hold (x, a) and (x, r, g, b) points only, interpolated linearly in RGB: Gaussians,
//! shaped opacity intervals and colours in HSV, Lab or Diverging are written as linear points
//! (see `export_curve`; the largest difference noted). Both lists span the preset's value
//! range (or the nodes'), which is also the `effectiveRange`. Shading is kept; the gradient
//! opacity is 1 everywhere; the opacity unit distance has no attribute here (the `.vp.json`
//! holds it).

use super::export_curve;
use super::interchange_util::{
    Holds, attr_number_opt, finish, parse_number, parse_xml, push_losses, unit, xml_escape,
    xml_path,
};
use super::{Exported, Imported, Preset, PresetProblem};
use crate::tf::{ColorNode, ColorSpace, OpacityNode, Tf1d};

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

/// Writes `preset` as a Slicer `presets.xml` with one `<VolumeProperty>`, saying what the format
/// cannot hold.
pub fn write(preset: &Preset) -> Result<Exported, PresetProblem> {
    let curves = SlicerCurves::new(preset, false)?;
    let mut dropped = curves.dropped;
    push_losses(
        preset,
        Holds {
            shading: true,
            unit_distance: false,
        },
        &mut dropped,
    );

    let list = |values: Vec<f64>| {
        let mut text = values.len().to_string();
        for v in values {
            text.push(' ');
            text.push_str(&v.to_string());
        }
        text
    };
    let opacity = list(curves.opacity.iter().flat_map(|o| [o.x, o.a]).collect());
    let colors = list(
        curves
            .colors
            .iter()
            .flat_map(|c| [c.x, c.rgb[0], c.rgb[1], c.rgb[2]])
            .collect(),
    );
    let shading = &preset.render.shading;
    let [lo, hi] = curves.span;
    let text = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<MRML>\n  <VolumeProperty selected=\"false\" \
         hideFromEditors=\"false\" name=\"{name}\" gradientOpacity=\"4 0 1 255 1\" userTags=\"\" \
         specularPower=\"{power}\" scalarOpacity=\"{opacity}\" id=\"vtkMRMLVolumePropertyNode1\" \
         specular=\"{specular}\" shade=\"{shade}\" ambient=\"{ambient}\" colorTransfer=\"{colors}\" \
         selectable=\"true\" diffuse=\"{diffuse}\" interpolation=\"1\" effectiveRange=\"{lo} {hi}\"/>\n\
         </MRML>\n",
        name = xml_escape(&preset.name),
        power = shading.shininess,
        specular = shading.specular,
        shade = u8::from(shading.enabled),
        ambient = shading.ambient,
        diffuse = shading.diffuse,
    );
    Ok(Exported { text, dropped })
}

/// The colour and opacity points both Slicer formats write, over one span, with the notes of
/// what had to be sampled.
pub(super) struct SlicerCurves {
    /// The span both lists cover.
    pub span: [f64; 2],
    /// RGB colour points.
    pub colors: Vec<ColorNode>,
    /// Opacity points (with shapes only where `shapes` was asked and no Gaussian is present).
    pub opacity: Vec<OpacityNode>,
    /// What the export changed.
    pub dropped: Vec<String>,
}

impl SlicerCurves {
    /// The curves of `preset`; `shapes` keeps opacity midpoint/sharpness (the `.vp.json` holds
    /// them, `presets.xml` does not).
    pub(super) fn new(preset: &Preset, shapes: bool) -> Result<Self, PresetProblem> {
        let framed = export_curve::frame(preset)?;
        let (tf, span, relative) = (&framed.tf, framed.span, framed.relative);
        let mut dropped = Vec::new();
        let opacity = if shapes && tf.gaussians.is_empty() {
            export_curve::extend_opacity(&tf.opacity, span)
        } else {
            let line = export_curve::opacity_polyline(&framed, false);
            if line.sampled {
                let why = if tf.gaussians.is_empty() {
                    "the format has no midpoint/sharpness"
                } else {
                    "Slicer has no Gaussians"
                };
                dropped.push(export_curve::sampled_note(
                    "the opacity",
                    why,
                    line.points.len(),
                    line.max_error,
                ));
            }
            line.points
                .iter()
                .map(|&(x, [a])| OpacityNode::linear(x, a))
                .collect()
        };
        let line = export_curve::color_polyline(&framed);
        if line.sampled && tf.color_space != ColorSpace::Rgb {
            dropped.push(export_curve::sampled_note(
                "the colour",
                &format!("Slicer interpolates in RGB, not {}", tf.color_space.label()),
                line.points.len(),
                line.max_error,
            ));
        }
        let colors = line
            .points
            .iter()
            .map(|&(x, rgb)| ColorNode { x, rgb })
            .collect();
        if relative {
            dropped.push(
                "positions are fractions of the value range and are written as they are (Slicer \
                 reads them as data values)"
                    .to_owned(),
            );
        }
        Ok(Self {
            span,
            colors,
            opacity,
            dropped,
        })
    }
}
