//! Voreen's intensity transfer functions (`.tfi`): import and export.
//!
//! Followed: Voreen's reader and writer — `TransFuncIntensity::loadTfi`, its old-format converter
//! `convertOldTfi`, `serialize`/`deserialize` and `getMappingForValue` in
//! `src/core/datastructures/transfunc/transfuncintensity.cpp` (Voreen 2.x, as in
//! github.com/bilgili/Voreen), `TransFunc1D::deserialize`/`createTextureData`,
//! `TransFuncBase::deserialize` and `TransFuncMappingKey::deserialize` in
//! `voreen/src/core/datastructures/transfunc/` (Voreen 5, github.com/voreen-project/voreen) —
//! and the `.tfi` files shipped in those repositories. Three layouts occur:
//!
//! 1. Voreen ≥ 4: `<VoreenData version="1"><TransFuncIntensity type="TransFuncIntensity">` with
//!    `<alphaMode value/>`, `<gammaValue value/>`, `<domain x y/>`, `<threshold x y/>` and
//!    `<Keys><key type="TransFuncMappingKey"><intensity value/><split value/>
//!    <colorL r g b a/>[<colorR …/>]</key>…</Keys>`;
//! 2. Voreen 2–3: the same keys, with `<lower value/>` and `<upper value/>` as the threshold and
//!    (sometimes) a `<domain x y/>`;
//! 3. before that: `<TransFuncIntensity>` as the root, `<key intensity split="0|1">` with one or
//!    two `<col4 r g b a/>` children, and `<threshold lower upper/>` — which Voreen's converter
//!    replaces by [0, 1], so it is ignored here too (noted when it is not [0, 1]).
//!
//! Mapping:
//! - key intensities are fractions of the domain; colours and alpha are bytes (0–255) → /255;
//! - a key with `split` true is a jump: a node with the left colour and one with the right colour
//!   at the same x, which voltf evaluates as a step (as Voreen does: between keys it interpolates
//!   from the left key's right colour to the right key's left colour);
//! - the domain: when a file gives one other than [0, 1], positions are absolute data values,
//!   x = lo + intensity·(hi − lo). A missing domain (old files) or exactly [0, 1] (the default
//!   Voreen writes, meaning its normalized range of an integer volume) gives
//!   [`Positions::Relative`];
//! - the threshold window (fractions of the domain; Voreen zeroes colour and alpha outside it) is
//!   kept exactly, as opacity steps to 0 at its ends; the colour outside does not matter once the
//!   opacity is 0;
//! - a gamma other than 1 (Voreen warps the intensity by `intensity^gamma`) and an alpha mode
//!   other than "use alpha" are noted as dropped.
//!
//! [`write()`] writes layout 1 (Voreen ≥ 4): the domain is the preset's value range (or the
//! nodes' span; `[0, 1]` for a relative preset), the threshold `[0, 1]`, and one key per colour
//! or opacity node, Gaussian edge and sampled point, colour and alpha together as Voreen
//! interpolates them (linear RGBA); a step is a split key. Gaussians, shaped opacity and colour
//! spaces other than RGB are sampled (see `export_curve`; the largest difference noted).
//! Colours and alpha are bytes, so every value is rounded to the nearest 1/255 (≤ 0.002).

use super::interchange_util::{
    attr_bool, attr_number, attr_number_opt, byte_unit, child, children, finish, parse_xml,
    window_opacity, xml_path,
};
use std::fmt::Write as _;

use super::export_curve;
use super::interchange_util::push_common_losses;
use super::{Exported, Imported, Positions, Preset, PresetProblem};
use crate::tf::{ColorNode, OpacityNode, Tf1d};

/// One key: position (fraction of the domain) and left/right RGBA in [0, 1].
struct Key {
    intensity: f64,
    left: [f64; 4],
    right: Option<[f64; 4]>,
}

/// Reads a Voreen `.tfi`: one preset.
#[expect(
    clippy::float_cmp,
    reason = "the values compared are the file's own constants (defaults, byte colours), not results of arithmetic"
)]
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    let doc = parse_xml(text)?;
    let root = doc.root_element();
    let mut dropped = Vec::new();
    let (keys, domain, threshold) = match root.tag_name().name() {
        "VoreenData" => {
            let Some(tf) = root.children().find(roxmltree::Node::is_element) else {
                return Err(PresetProblem::key(
                    "VoreenData",
                    "holds no transfer-function element (TransFuncIntensity)",
                ));
            };
            read_serialized(tf, &mut dropped)?
        }
        "TransFuncIntensity" | "TransFuncIntensityKeys" => read_old(root, &mut dropped)?,
        other => {
            return Err(PresetProblem::key(
                other,
                "is not a Voreen transfer function (expected VoreenData or TransFuncIntensity \
                 as the root element)",
            ));
        }
    };
    if keys.is_empty() {
        return Err(PresetProblem::key("Keys", "holds no key"));
    }

    let (positions, [lo, hi]) = match domain {
        Some(d) if d != [0.0, 1.0] => (Positions::Absolute, d),
        _ => (Positions::Relative, [0.0, 1.0]),
    };
    let at = |t: f64| lo + t * (hi - lo);

    let mut colors = Vec::with_capacity(keys.len());
    let mut opacity = Vec::with_capacity(keys.len());
    for key in &keys {
        let x = at(key.intensity);
        let [r, g, b, a] = key.left;
        colors.push(ColorNode { x, rgb: [r, g, b] });
        opacity.push(OpacityNode::linear(x, a));
        if let Some([r2, g2, b2, a2]) = key.right {
            if [r2, g2, b2] != [r, g, b] {
                colors.push(ColorNode {
                    x,
                    rgb: [r2, g2, b2],
                });
            }
            if a2 != a {
                opacity.push(OpacityNode::linear(x, a2));
            }
        }
    }
    // Voreen keeps its keys sorted; a hand-edited file may not be. Sorting stably keeps a split
    // key's left node before its right one.
    colors.sort_by(|p, q| p.x.total_cmp(&q.x));
    opacity.sort_by(|p, q| p.x.total_cmp(&q.x));

    let [t_lo, t_hi] = threshold;
    window_opacity(
        &mut opacity,
        (t_lo > 0.0).then(|| at(t_lo)),
        (t_hi < 1.0).then(|| at(t_hi)),
    );

    let preset = Preset {
        positions,
        tf1d: Tf1d {
            colors,
            opacity,
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    Ok(vec![finish(preset, dropped)?])
}

/// The `value` attribute of child `name`, if the child is there.
fn value_of(node: roxmltree::Node<'_, '_>, name: &str) -> Result<Option<f64>, PresetProblem> {
    match child(node, name) {
        Some(c) => attr_number(c, "value").map(Some),
        None => Ok(None),
    }
}

/// An `x`/`y` pair element (`domain`, `threshold`), if present.
fn pair_of(node: roxmltree::Node<'_, '_>, name: &str) -> Result<Option<[f64; 2]>, PresetProblem> {
    let Some(c) = child(node, name) else {
        return Ok(None);
    };
    let pair = [attr_number(c, "x")?, attr_number(c, "y")?];
    if pair[0] > pair[1] {
        return Err(PresetProblem::key(
            xml_path(c, ""),
            format!("x = {} is greater than y = {}", pair[0], pair[1]),
        ));
    }
    Ok(Some(pair))
}

type Parsed = (Vec<Key>, Option<[f64; 2]>, [f64; 2]);

/// Layouts 1 and 2: a serialized `TransFuncIntensity` element (or a newer name for it).
#[expect(
    clippy::float_cmp,
    reason = "the values compared are the file's own constants (defaults, byte colours), not results of arithmetic"
)]
fn read_serialized(
    tf: roxmltree::Node<'_, '_>,
    dropped: &mut Vec<String>,
) -> Result<Parsed, PresetProblem> {
    if let Some(mode) = value_of(tf, "alphaMode")?
        && mode != 1.0
    {
        let what = if mode == 0.0 {
            "transparent (alpha 0)"
        } else {
            "opaque (alpha 1 where not 0)"
        };
        dropped.push(format!(
            "alpha mode {what} is not carried over; the keys' own alpha is used"
        ));
    }
    if let Some(child) = child(tf, "ignoreAlpha")
        && attr_bool(child, "value")?
    {
        dropped
            .push("\"ignore alpha\" is not carried over; the keys' own alpha is used".to_owned());
    }
    if let Some(gamma) = value_of(tf, "gammaValue")?
        && gamma != 1.0
    {
        dropped.push(format!(
            "gamma {gamma} (intensity warped as intensity^gamma) is not carried over"
        ));
    }
    let domain = pair_of(tf, "domain")?;
    if let Some([lo, hi]) = domain
        && lo == hi
    {
        return Err(PresetProblem::key(
            "domain",
            format!("is empty ([{lo}, {hi}]); keys cannot be placed"),
        ));
    }
    let threshold = match pair_of(tf, "threshold")? {
        Some(t) => t,
        None => [
            value_of(tf, "lower")?.unwrap_or(0.0),
            value_of(tf, "upper")?.unwrap_or(1.0),
        ],
    };

    let Some(list) = child(tf, "Keys") else {
        return Err(PresetProblem::key(
            xml_path(tf, "Keys"),
            "missing; a Voreen intensity TF keeps its keys there",
        ));
    };
    let keys = children(list, "key")
        .map(|key| {
            let Some(intensity) = child(key, "intensity") else {
                return Err(PresetProblem::key(xml_path(key, "intensity"), "missing"));
            };
            let intensity = attr_number(intensity, "value")?;
            let split = match child(key, "split") {
                Some(s) => attr_bool(s, "value")?,
                None => false,
            };
            let Some(left) = child(key, "colorL") else {
                return Err(PresetProblem::key(xml_path(key, "colorL"), "missing"));
            };
            let right = if split {
                let Some(right) = child(key, "colorR") else {
                    return Err(PresetProblem::key(
                        xml_path(key, "colorR"),
                        "missing, although split is true",
                    ));
                };
                Some(rgba(right)?)
            } else {
                None
            };
            Ok(Key {
                intensity,
                left: rgba(left)?,
                right,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((keys, domain, threshold))
}

/// Layout 3: `<TransFuncIntensity><key intensity split><col4/>[<col4/>]</key>…`.
#[expect(
    clippy::float_cmp,
    reason = "the values compared are the file's own constants (defaults, byte colours), not results of arithmetic"
)]
fn read_old(
    root: roxmltree::Node<'_, '_>,
    dropped: &mut Vec<String>,
) -> Result<Parsed, PresetProblem> {
    if let Some(t) = child(root, "threshold") {
        let lower = attr_number_opt(t, "lower")?.unwrap_or(0.0);
        let upper = attr_number_opt(t, "upper")?.unwrap_or(1.0);
        if lower != 0.0 || upper != 1.0 {
            dropped.push(format!(
                "the threshold [{lower}, {upper}] of this old-format file is not carried over \
                 (Voreen itself resets it to [0, 1] when it converts the file)"
            ));
        }
    }
    let keys = children(root, "key")
        .map(|key| {
            let intensity = attr_number(key, "intensity")?;
            let split = attr_number_opt(key, "split")?.is_some_and(|s| s != 0.0);
            let mut colors = children(key, "col4");
            let Some(left) = colors.next() else {
                return Err(PresetProblem::key(xml_path(key, "col4"), "missing"));
            };
            let right = match (split, colors.next()) {
                (true, Some(right)) => Some(rgba(right)?),
                (true, None) => {
                    return Err(PresetProblem::key(
                        xml_path(key, "col4"),
                        "a split key needs two col4 elements; it has one",
                    ));
                }
                (false, _) => None,
            };
            Ok(Key {
                intensity,
                left: rgba(left)?,
                right,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((keys, None, [0.0, 1.0]))
}

/// The `r g b a` byte attributes of a colour element, in [0, 1].
fn rgba(node: roxmltree::Node<'_, '_>) -> Result<[f64; 4], PresetProblem> {
    let channel = |name: &str| {
        byte_unit(
            &xml_path(node, &format!("@{name}")),
            attr_number(node, name)?,
        )
    };
    Ok([channel("r")?, channel("g")?, channel("b")?, channel("a")?])
}

/// Writes `preset` as a Voreen `.tfi`, saying what the format cannot hold.
#[expect(
    clippy::float_cmp,
    reason = "[0, 1] exactly is what the reader takes for Voreen's normalized domain"
)]
pub fn write(preset: &Preset) -> Result<Exported, PresetProblem> {
    let framed = export_curve::frame(preset)?;
    let (span, relative) = (framed.span, framed.relative);
    let mut dropped = Vec::new();
    let line = export_curve::rgba_polyline(&framed);
    dropped.extend(export_curve::rgba_note(&framed.tf, &line, "Voreen"));
    dropped.push(
        "colours and opacities are stored as bytes (0–255): each is rounded to the nearest \
         1/255"
            .to_owned(),
    );
    if !relative && span[0] == 0.0 && span[1] == 1.0 {
        dropped.push(
            "the domain [0, 1] is Voreen's normalized range: voltf reads the file back as \
             relative positions"
                .to_owned(),
        );
    }
    if !preset.name.is_empty() {
        dropped.push("the name is not stored (Voreen names a TF by its file)".to_owned());
    }
    push_common_losses(preset, &mut dropped);

    let [lo, hi] = span;
    let byte = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round();
    let color = |tag: &str, [r, g, b, a]: [f64; 4]| {
        format!(
            "                <{tag} r=\"{}\" g=\"{}\" b=\"{}\" a=\"{}\" />\n",
            byte(r),
            byte(g),
            byte(b),
            byte(a)
        )
    };
    let mut keys = String::new();
    for key in export_curve::keys(&line.points) {
        let intensity = (key.x - lo) / (hi - lo);
        keys.push_str("            <key type=\"TransFuncMappingKey\">\n");
        let _ = write!(
            keys,
            "                <intensity value=\"{intensity}\" />\n                <split \
             value=\"{}\" />\n",
            key.right.is_some()
        );
        keys.push_str(&color("colorL", key.left));
        if let Some(right) = key.right {
            keys.push_str(&color("colorR", right));
        }
        keys.push_str("            </key>\n");
    }
    let text = format!(
        "<?xml version=\"1.0\" ?>\n<VoreenData version=\"1\">\n    <TransFuncIntensity \
         type=\"TransFuncIntensity\">\n        <alphaMode value=\"1\" />\n        \
         <gammaValue value=\"1\" />\n        <domain x=\"{lo}\" y=\"{hi}\" />\n        <threshold \
         x=\"0\" y=\"1\" />\n        <Keys>\n{keys}        </Keys>\n    </TransFuncIntensity>\n\
         </VoreenData>\n"
    );
    Ok(Exported { text, dropped })
}
