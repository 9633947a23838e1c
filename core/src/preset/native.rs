//! voltf's own preset file: JSON with `"format": "voltf-preset"`, lossless.
//!
//! The keys are a contract other tools write (schema in `docs/PRESET_FORMAT.md`):
//! `format` and `version` are required, `midpoint`/`sharpness` default to 0.5/0, an absent
//! `value_range` means "the volume's range", and an unknown key anywhere is an error that names it.

use serde::{Deserialize, Serialize};

use super::bounded::{self, ListBound};
use super::channels::ChannelTf;
use super::{Imported, Positions, Preset, PresetProblem, RenderSettings};
use crate::labels::LabelStyle;
use crate::tf::iso::MAX_ISO_SURFACES;
use crate::tf::{IsoSurface, Tf1d, Tf2d};

/// The `format` value of a native preset.
pub const FORMAT_TAG: &str = "voltf-preset";

/// The newest `version` this build reads and the one it writes.
pub const VERSION: u64 = 1;

fn default_unit_distance() -> f64 {
    1.0
}

#[expect(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde's skip_serializing_if passes a reference"
)]
fn is_absolute(p: &Positions) -> bool {
    *p == Positions::Absolute
}

/// The file as serde sees it. Kept apart from [`Preset`] so that the in-memory model can change
/// without changing the contract.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NativeFile {
    format: String,
    version: u64,
    #[serde(default)]
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    value_range: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "is_absolute")]
    positions: Positions,
    #[serde(default = "default_unit_distance")]
    opacity_unit_distance: f64,
    #[serde(default)]
    tf1d: Tf1d,
    #[serde(default)]
    tf2d: Tf2d,
    #[serde(default, deserialize_with = "bounded::at_most")]
    iso: Vec<IsoSurface>,
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "bounded::at_most"
    )]
    channels: Vec<ChannelTf>,
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "bounded::at_most"
    )]
    labels: Vec<LabelStyle>,
    #[serde(default)]
    render: RenderSettings,
}

impl ListBound for IsoSurface {
    const MOST: usize = MAX_ISO_SURFACES;
    const NOUN: &'static str = "iso-surfaces";
    fn why() -> String {
        format!("a table holds at most {MAX_ISO_SURFACES}")
    }
}

/// The two keys read before the schema; every other key is skipped unread.
#[derive(Deserialize)]
struct Tagged {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

/// Reads a native preset. The `format` tag and `version` are checked before the schema, so that
/// a file from a newer voltf says so instead of complaining about a field it does not know.
///
/// Memory stays near the text's size for any file: the tag and version are read without the
/// rest, the schema's lists are bounded as they are read, and the whole file becomes a JSON
/// value (for the array check) only once the schema accepted it.
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    if !text.trim_start().starts_with('{') {
        return Err(PresetProblem::Invalid(
            "a voltf preset is a JSON object".to_owned(),
        ));
    }
    let tagged: Tagged = serde_json::from_str(text)?;
    match &tagged.format {
        None => {
            return Err(PresetProblem::key(
                "format",
                format!("missing; a voltf preset starts with \"format\": \"{FORMAT_TAG}\""),
            ));
        }
        Some(serde_json::Value::String(tag)) if tag == FORMAT_TAG => {}
        Some(other) => {
            return Err(PresetProblem::key(
                "format",
                format!("is {other}, expected \"{FORMAT_TAG}\""),
            ));
        }
    }
    let Some(version) = &tagged.version else {
        return Err(PresetProblem::key("version", "missing"));
    };
    let Some(version) = version.as_u64() else {
        return Err(PresetProblem::key(
            "version",
            format!("is {version}, expected a positive integer"),
        ));
    };
    if version > VERSION {
        return Err(PresetProblem::Version {
            found: version,
            supported: VERSION,
        });
    }
    if version == 0 {
        return Err(PresetProblem::key("version", "is 0; versions start at 1"));
    }
    // The schema from the text, so serde's errors carry line and column.
    let file: NativeFile = serde_json::from_str(text)?;
    let value: serde_json::Value = serde_json::from_str(text)?;
    // serde also fills a struct from a JSON array (its fields in order), which would let
    // `"tf1d": []` or a node `[5, 0.5]` past the unknown-key rule: wherever the file has an
    // array, the format must have one too.
    if let Some(key) = array_for_object(&value, &serde_json::to_value(&file)?, "") {
        return Err(PresetProblem::key(
            key,
            "is an array; the format has an object here",
        ));
    }
    let preset = Preset {
        name: file.name,
        value_range: file.value_range,
        positions: file.positions,
        opacity_unit_distance: file.opacity_unit_distance,
        tf1d: file.tf1d,
        tf2d: file.tf2d,
        iso: file.iso,
        channels: file.channels,
        labels: file.labels,
        render: file.render,
    }
    .normalized()?;
    Ok(vec![Imported {
        preset,
        dropped: Vec::new(),
    }])
}

/// The key path of the first place where `file` holds an array and `canonical` (the parsed
/// file written back) an object.
fn array_for_object(
    file: &serde_json::Value,
    canonical: &serde_json::Value,
    path: &str,
) -> Option<String> {
    use serde_json::Value;
    match (file, canonical) {
        (Value::Array(_), Value::Object(_)) => Some(if path.is_empty() {
            "(the file)".to_owned()
        } else {
            path.to_owned()
        }),
        (Value::Array(items), Value::Array(written)) => items
            .iter()
            .zip(written)
            .enumerate()
            .find_map(|(i, (a, b))| array_for_object(a, b, &format!("{path}[{i}]"))),
        (Value::Object(members), Value::Object(written)) => members.iter().find_map(|(k, v)| {
            let child = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            written.get(k).and_then(|w| array_for_object(v, w, &child))
        }),
        _ => None,
    }
}

/// Writes a native preset: pretty JSON, every field, nothing dropped.
pub fn write(preset: &Preset) -> Result<String, PresetProblem> {
    let file = NativeFile {
        format: FORMAT_TAG.to_owned(),
        version: VERSION,
        name: preset.name.clone(),
        value_range: preset.value_range,
        positions: preset.positions,
        opacity_unit_distance: preset.opacity_unit_distance,
        tf1d: preset.tf1d.clone(),
        tf2d: preset.tf2d.clone(),
        iso: preset.iso.clone(),
        channels: preset.channels.clone(),
        labels: preset.labels.clone(),
        render: preset.render.clone(),
    };
    let value = serde_json::to_value(&file)?;
    let mut text = String::new();
    write_value(&mut text, &value, 0)?;
    text.push('\n');
    Ok(text)
}

/// Widest line a nested value is kept on before it is broken over several lines.
const LINE_WIDTH: usize = 96;

/// Pretty JSON for people: small objects and arrays (a node, a colour) on one line, larger
/// ones one member per line, two-space indents. serde_json's pretty printer puts every number
/// of every colour on its own line, which makes presets unreadable in a diff.
fn write_value(
    out: &mut String,
    value: &serde_json::Value,
    indent: usize,
) -> serde_json::Result<()> {
    use serde_json::Value;
    let compact = one_line(value)?;
    let fits = indent + compact.len() <= LINE_WIDTH;
    match value {
        Value::Array(items) if !(fits || items.is_empty()) => {
            out.push_str("[\n");
            for (k, item) in items.iter().enumerate() {
                push_indent(out, indent + 2);
                write_value(out, item, indent + 2)?;
                out.push_str(if k + 1 < items.len() { ",\n" } else { "\n" });
            }
            push_indent(out, indent);
            out.push(']');
        }
        Value::Object(members) if !(members.is_empty() || fits && indent > 0) => {
            out.push_str("{\n");
            for (k, (key, item)) in members.iter().enumerate() {
                push_indent(out, indent + 2);
                out.push_str(&serde_json::to_string(key)?);
                out.push_str(": ");
                write_value(out, item, indent + 2)?;
                out.push_str(if k + 1 < members.len() { ",\n" } else { "\n" });
            }
            push_indent(out, indent);
            out.push('}');
        }
        _ => out.push_str(&compact),
    }
    Ok(())
}

fn push_indent(out: &mut String, indent: usize) {
    out.extend(std::iter::repeat_n(' ', indent));
}

/// `value` on one line with a space after each comma and colon.
fn one_line(value: &serde_json::Value) -> serde_json::Result<String> {
    use serde_json::Value;
    Ok(match value {
        Value::Array(items) => {
            let parts: serde_json::Result<Vec<String>> = items.iter().map(one_line).collect();
            format!("[{}]", parts?.join(", "))
        }
        Value::Object(members) => {
            let parts: serde_json::Result<Vec<String>> = members
                .iter()
                .map(|(k, v)| Ok(format!("{}: {}", serde_json::to_string(k)?, one_line(v)?)))
                .collect();
            format!("{{{}}}", parts?.join(", "))
        }
        other => serde_json::to_string(other)?,
    })
}
