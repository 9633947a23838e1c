//! Helpers the interchange readers share: checked numbers, XML and JSON access that names the
//! element or key in every error, and the opacity window that Voreen thresholds and Inviwo masks
//! both need.

use std::fmt::Write as _;

use serde_json::Value;

use super::{Imported, Preset, PresetProblem, RenderSettings};
use crate::tf::OpacityNode;

/// How far outside [0, 1] a float colour or opacity may stray and still be taken as the nearest
/// end: files written through float32 (Tuvok, Inviwo) carry round-off such as 1.0000001.
const UNIT_SLACK: f64 = 1e-6;

/// The text without a leading UTF-8 byte-order mark, which neither `serde_json` nor `roxmltree`
/// accepts but Windows editors write.
pub(super) fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// `value` if it is finite, else a [`PresetProblem::Key`] error naming `key`.
pub(super) fn finite(key: &str, value: f64) -> Result<f64, PresetProblem> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PresetProblem::key(
            key,
            format!("{value} is not a finite number"),
        ))
    }
}

/// `value` in [0, 1] (round-off up to 10⁻⁶ outside is taken as the nearest end), else an error
/// naming `key`.
pub(super) fn unit(key: &str, value: f64) -> Result<f64, PresetProblem> {
    let value = finite(key, value)?;
    if (-UNIT_SLACK..=1.0 + UNIT_SLACK).contains(&value) {
        Ok(value.clamp(0.0, 1.0))
    } else {
        Err(PresetProblem::key(
            key,
            format!("{value} is outside [0, 1]"),
        ))
    }
}

/// A byte value (0–255, as Voreen stores colours) scaled to [0, 1].
pub(super) fn byte_unit(key: &str, value: f64) -> Result<f64, PresetProblem> {
    let value = finite(key, value)?;
    if (0.0..=255.0).contains(&value) {
        Ok(value / 255.0)
    } else {
        Err(PresetProblem::key(key, format!("{value} is outside 0–255")))
    }
}

/// Parses a decimal number; Rust's parser also takes "inf" and "NaN", which [`finite`] then
/// refuses.
pub(super) fn parse_number(key: &str, text: &str) -> Result<f64, PresetProblem> {
    let trimmed = text.trim();
    let Ok(value) = trimmed.parse::<f64>() else {
        return Err(PresetProblem::key(
            key,
            format!("{trimmed:?} is not a number"),
        ));
    };
    finite(key, value)
}

/// Wraps a finished preset: sorts its node lists stably and validates it, the form every reader
/// returns.
pub(super) fn finish(preset: Preset, dropped: Vec<String>) -> Result<Imported, PresetProblem> {
    Ok(Imported {
        preset: preset.normalized()?,
        dropped,
    })
}

// ---------------------------------------------------------------------------------------------
// XML

/// Parses an XML document; the error carries roxmltree's message with the line and column.
pub(super) fn parse_xml(text: &str) -> Result<roxmltree::Document<'_>, PresetProblem> {
    roxmltree::Document::parse(strip_bom(text)).map_err(|e| {
        if matches!(e, roxmltree::Error::UnexpectedEndOfStream) {
            // The one roxmltree error without a position: say where the text stopped instead.
            PresetProblem::Xml(
                "the text ends before the document is complete (truncated file?)".to_owned(),
            )
        } else {
            // roxmltree quotes the offending character as it is: a newline or tab would break
            // the one-line error, so control characters are escaped.
            PresetProblem::Xml(one_line(&e.to_string()))
        }
    })
}

/// `text` with its control characters escaped (`\n`, `\t`, `\u{1}`), for one-line errors.
pub(super) fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().collect()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// `path` of an element for error messages: its tag and its line, e.g. `key (line 12)`.
pub(super) fn xml_path(node: roxmltree::Node<'_, '_>, tail: &str) -> String {
    let line = node.document().text_pos_at(node.range().start).row;
    let name = node.tag_name().name();
    if tail.is_empty() {
        format!("{name} (line {line})")
    } else {
        format!("{name}/{tail} (line {line})")
    }
}

/// The first child element called `name`.
pub(super) fn child<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    name: &str,
) -> Option<roxmltree::Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// The child elements called `name`, in document order.
pub(super) fn children<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    name: &'a str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'input>> + 'a {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// A required numeric attribute.
pub(super) fn attr_number(node: roxmltree::Node<'_, '_>, name: &str) -> Result<f64, PresetProblem> {
    let key = xml_path(node, &format!("@{name}"));
    let Some(text) = node.attribute(name) else {
        return Err(PresetProblem::key(key, "missing attribute"));
    };
    parse_number(&key, text)
}

/// An optional numeric attribute.
pub(super) fn attr_number_opt(
    node: roxmltree::Node<'_, '_>,
    name: &str,
) -> Result<Option<f64>, PresetProblem> {
    match node.attribute(name) {
        None => Ok(None),
        Some(text) => parse_number(&xml_path(node, &format!("@{name}")), text).map(Some),
    }
}

/// A required boolean attribute written as `true`/`false` or `1`/`0`.
pub(super) fn attr_bool(node: roxmltree::Node<'_, '_>, name: &str) -> Result<bool, PresetProblem> {
    let key = xml_path(node, &format!("@{name}"));
    match node.attribute(name).map(str::trim) {
        None => Err(PresetProblem::key(key, "missing attribute")),
        Some("true" | "1") => Ok(true),
        Some("false" | "0") => Ok(false),
        Some(other) => Err(PresetProblem::key(
            key,
            format!("{other:?} is not a boolean (true/false or 1/0)"),
        )),
    }
}

/// `text` escaped for an XML attribute value in double quotes; characters XML 1.0 does not allow
/// at all (control characters but tab, newline and carriage return; U+FFFE, U+FFFF) become
/// U+FFFD.
pub(super) fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => {
                let _ = write!(out, "&#{};", u32::from(c));
            }
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// JSON

/// A JSON value that must be a number.
pub(super) fn json_number(key: &str, value: &Value) -> Result<f64, PresetProblem> {
    let Some(number) = value.as_f64() else {
        return Err(PresetProblem::key(key, format!("{value} is not a number")));
    };
    finite(key, number)
}

/// A JSON value that must be a boolean.
pub(super) fn json_bool(key: &str, value: &Value) -> Result<bool, PresetProblem> {
    value
        .as_bool()
        .ok_or_else(|| PresetProblem::key(key, format!("{value} is not true or false")))
}

/// A JSON value that must be a string.
pub(super) fn json_str<'a>(key: &str, value: &'a Value) -> Result<&'a str, PresetProblem> {
    value
        .as_str()
        .ok_or_else(|| PresetProblem::key(key, format!("{value} is not a string")))
}

/// A JSON value that must be an array.
pub(super) fn json_array<'a>(key: &str, value: &'a Value) -> Result<&'a [Value], PresetProblem> {
    value
        .as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| PresetProblem::key(key, "is not an array"))
}

/// A JSON value that must be an object.
pub(super) fn json_object<'a>(
    key: &str,
    value: &'a Value,
) -> Result<&'a serde_json::Map<String, Value>, PresetProblem> {
    value
        .as_object()
        .ok_or_else(|| PresetProblem::key(key, "is not an object"))
}

/// A JSON array of numbers, each checked finite, errors naming the element (`key[i]`).
pub(super) fn json_numbers(key: &str, value: &Value) -> Result<Vec<f64>, PresetProblem> {
    json_array(key, value)?
        .iter()
        .enumerate()
        .map(|(i, v)| json_number(&format!("{key}[{i}]"), v))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Opacity windows

/// The opacity of piecewise-linear `nodes` (sorted) just right of `x`: at a step (two nodes at
/// `x`) the later node's value.
fn linear_right_of(nodes: &[OpacityNode], x: f64) -> f64 {
    let after = nodes.partition_point(|n| n.x <= x);
    match (
        after.checked_sub(1).and_then(|i| nodes.get(i)),
        nodes.get(after),
    ) {
        (None, Some(first)) => first.a,
        (Some(last), None) => last.a,
        (Some(n1), Some(n2)) => lerp_nodes(n1, n2, x),
        (None, None) => 0.0,
    }
}

/// The opacity of piecewise-linear `nodes` (sorted) just left of `x`: at a step the earlier
/// node's value.
fn linear_left_of(nodes: &[OpacityNode], x: f64) -> f64 {
    let before = nodes.partition_point(|n| n.x < x);
    match (
        before.checked_sub(1).and_then(|i| nodes.get(i)),
        nodes.get(before),
    ) {
        (None, Some(first)) => first.a,
        (Some(last), None) => last.a,
        (Some(n1), Some(n2)) => lerp_nodes(n1, n2, x),
        (None, None) => 0.0,
    }
}

fn lerp_nodes(n1: &OpacityNode, n2: &OpacityNode, x: f64) -> f64 {
    let span = n2.x - n1.x;
    if span <= 0.0 {
        return n2.a;
    }
    let t = ((x - n1.x) / span).clamp(0.0, 1.0);
    n1.a + t * (n2.a - n1.a)
}

/// Makes piecewise-linear opacity `nodes` (sorted by `x`, every node linear) zero below `lo` and
/// above `hi` and leaves it unchanged between them, exactly: the nodes outside go, and a step
/// (two nodes at the same value) from 0 to the curve's value is put at each end.
///
/// This is how Voreen's threshold and Inviwo's mask act: both zero the alpha outside a window.
pub(super) fn window_opacity(nodes: &mut Vec<OpacityNode>, lo: Option<f64>, hi: Option<f64>) {
    if nodes.is_empty() {
        return;
    }
    if let Some(lo) = lo {
        let a = linear_right_of(nodes, lo);
        nodes.retain(|n| n.x > lo);
        let mut head = vec![OpacityNode::linear(lo, 0.0)];
        if a != 0.0 {
            head.push(OpacityNode::linear(lo, a));
        }
        head.append(nodes);
        *nodes = head;
    }
    if let Some(hi) = hi {
        let a = linear_left_of(nodes, hi);
        nodes.retain(|n| n.x < hi);
        if a != 0.0 {
            nodes.push(OpacityNode::linear(hi, a));
        }
        nodes.push(OpacityNode::linear(hi, 0.0));
    }
}

// ---------------------------------------------------------------------------------------------
// Exports

/// What a 1D-TF format holds besides the TF itself.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Holds {
    /// Shading on/off and its ambient, diffuse, specular and shininess.
    pub shading: bool,
    /// The opacity unit distance.
    pub unit_distance: bool,
}

/// The losses every export to a 1D-TF format shares: the 2D TF, iso-surfaces, render settings and
/// the opacity unit distance.
pub(super) fn push_common_losses(preset: &Preset, dropped: &mut Vec<String>) {
    push_losses(preset, Holds::default(), dropped);
}

/// [`push_common_losses`] for a format that holds what `holds` says.
#[expect(
    clippy::float_cmp,
    reason = "1 is the default a preset holds exactly unless someone changed it"
)]
pub(super) fn push_losses(preset: &Preset, holds: Holds, dropped: &mut Vec<String>) {
    if !preset.tf2d.widgets.is_empty() {
        dropped.push(format!(
            "the 2D TF ({} widget(s)) is not exported; the format holds a 1D TF only",
            preset.tf2d.widgets.len()
        ));
    }
    if !preset.iso.is_empty() {
        dropped.push(format!(
            "{} iso-surface(s) are not exported",
            preset.iso.len()
        ));
    }
    if !preset.channels.is_empty() {
        dropped.push(format!(
            "the per-channel TFs ({} channel(s)) are not exported; the format holds one TF",
            preset.channels.len()
        ));
    }
    if !preset.labels.is_empty() {
        dropped.push(format!(
            "the label styles ({} label(s)) are not exported",
            preset.labels.len()
        ));
    }
    let defaults = RenderSettings::default();
    let mut render = preset.render.clone();
    if holds.shading {
        let kept = &mut render.shading;
        kept.enabled = defaults.shading.enabled;
        kept.ambient = defaults.shading.ambient;
        kept.diffuse = defaults.shading.diffuse;
        kept.specular = defaults.shading.specular;
        kept.shininess = defaults.shading.shininess;
    }
    if render != defaults {
        let what = if holds.shading {
            "render settings other than shading (technique, step, shadows, ambient occlusion, \
             environment lighting, pre-integration, background) are not exported"
        } else {
            "render settings (technique, step, shading, environment lighting, pre-integration, \
             background) are not exported"
        };
        dropped.push(what.to_owned());
    }
    if !holds.unit_distance && preset.opacity_unit_distance != 1.0 {
        dropped.push(format!(
            "the opacity unit distance {} is not exported",
            preset.opacity_unit_distance
        ));
    }
}
