//! Inviwo's transfer functions (`.itf`): import and export.
//!
//! Followed: `TransferFunction::serialize`/`deserialize`/`calcTransferValues` and
//! `TFPrimitiveSet::serialize` (`src/core/datastructures/transferfunction.cpp`,
//! `tfprimitiveset.cpp`, with `enum class TFPrimitiveSetType { Relative, Absolute }` in
//! `tfprimitiveset.h`) across Inviwo's history, and the files in github.com/inviwo/inviwo
//! `data/transferfunctions/` (e.g. `matlab/turbo-like.itf`, `matplotlib/Accent.itf`). Two
//! layouts occur:
//!
//! 1. `<InviwoWorkspace version="2|3">` with `<maskMin content/>`, `<maskMax content/>`,
//!    `<type content="0|1"/>` (0 relative, 1 absolute; absent in files older than the type) and
//!    `<Points><Point><pos content/><rgba x y z w/></Point>…</Points>`;
//! 2. the first format, `<InviwoTreeData version="1.0">` with `<maskMin content/>`,
//!    `<maskMax content/>`, `<dataPoints><point><pos x y/><rgba x y z w/></point>…</dataPoints>`
//!    (`pos` y repeats the alpha) and `<interpolationType_ content/>`, which Inviwo never acted on
//!    (its cubic branch is a TODO), so it is ignored.
//!
//! Every point is one RGBA value: a colour node and an opacity node at `pos`, interpolated
//! linearly as Inviwo does. Relative TFs (positions are fractions of the data range) become
//! [`Positions::Relative`], absolute ones [`Positions::Absolute`]. Inviwo zeroes the alpha below
//! `maskMin` and above `maskMax`; that is kept exactly, as opacity steps to 0 at the mask ends. A
//! mask that covers everything (0 and 1 for a relative TF, ±1.8·10³⁰⁸ as Inviwo's `clearMask`
//! writes for an absolute one) adds nothing. The file has no name; the preset's name is empty for
//! the caller to name after the file.

use super::interchange_util::{
    attr_number, child, children, finish, parse_xml, unit, window_opacity, xml_path,
};
use std::fmt::Write as _;

use super::export_curve;
use super::interchange_util::push_common_losses;
use super::{Exported, Imported, Positions, Preset, PresetProblem};
use crate::tf::{ColorNode, OpacityNode, Tf1d};

/// Masks beyond this magnitude are Inviwo's "no mask" for absolute TFs (`numeric_limits::max`).
const NO_MASK: f64 = 1e300;

/// Reads an Inviwo `.itf`: one preset.
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    let doc = parse_xml(text)?;
    let root = doc.root_element();
    let (list, item) = match (child(root, "Points"), child(root, "dataPoints")) {
        (Some(points), _) => (points, "Point"),
        (None, Some(points)) => (points, "point"),
        (None, None) => {
            return Err(PresetProblem::key(
                xml_path(root, "Points"),
                "missing; an Inviwo transfer function keeps its points in <Points> (or \
                 <dataPoints> in the first format)",
            ));
        }
    };

    let content = |name: &str| -> Result<Option<f64>, PresetProblem> {
        match child(root, name) {
            Some(c) => attr_number(c, "content").map(Some),
            None => Ok(None),
        }
    };
    let positions = match content("type")? {
        None | Some(0.0) => Positions::Relative,
        Some(1.0) => Positions::Absolute,
        Some(other) => {
            return Err(PresetProblem::key(
                "type/@content",
                format!("{other} is neither 0 (relative) nor 1 (absolute)"),
            ));
        }
    };

    let mut colors = Vec::new();
    let mut opacity = Vec::new();
    for point in children(list, item) {
        let Some(pos) = child(point, "pos") else {
            return Err(PresetProblem::key(xml_path(point, "pos"), "missing"));
        };
        // The first format stores the position as `x` (and the alpha again as `y`).
        let x = if pos.has_attribute("content") {
            attr_number(pos, "content")?
        } else {
            attr_number(pos, "x")?
        };
        let Some(rgba) = child(point, "rgba") else {
            return Err(PresetProblem::key(xml_path(point, "rgba"), "missing"));
        };
        let channel = |name: &str| {
            unit(
                &xml_path(rgba, &format!("@{name}")),
                attr_number(rgba, name)?,
            )
        };
        colors.push(ColorNode {
            x,
            rgb: [channel("x")?, channel("y")?, channel("z")?],
        });
        opacity.push(OpacityNode::linear(x, channel("w")?));
    }
    if colors.is_empty() {
        return Err(PresetProblem::key(xml_path(list, item), "no point"));
    }
    // Inviwo sorts its points stably by position; so do we, before windowing.
    colors.sort_by(|p, q| p.x.total_cmp(&q.x));
    opacity.sort_by(|p, q| p.x.total_cmp(&q.x));

    let mask_min = content("maskMin")?;
    let mask_max = content("maskMax")?;
    if let (Some(lo), Some(hi)) = (mask_min, mask_max)
        && lo > hi
    {
        return Err(PresetProblem::key(
            "maskMin",
            format!("{lo} is greater than maskMax {hi}"),
        ));
    }
    let (all_lo, all_hi) = match positions {
        Positions::Relative => (0.0, 1.0),
        Positions::Absolute => (-NO_MASK, NO_MASK),
    };
    window_opacity(
        &mut opacity,
        mask_min.filter(|&lo| lo > all_lo),
        mask_max.filter(|&hi| hi < all_hi),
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
    Ok(vec![finish(preset, Vec::new())?])
}

/// Writes `preset` as an Inviwo `.itf`, saying what the format cannot hold.
pub fn write(preset: &Preset) -> Result<Exported, PresetProblem> {
    let framed = export_curve::frame(preset)?;
    let relative = framed.relative;
    let mut dropped = Vec::new();
    let line = export_curve::rgba_polyline(&framed);
    dropped.extend(export_curve::rgba_note(&framed.tf, &line, "Inviwo"));
    if !preset.name.is_empty() {
        dropped.push("the name is not stored (Inviwo names a TF by its file)".to_owned());
    }
    push_common_losses(preset, &mut dropped);

    // What Inviwo's `TransferFunction::clearMask` writes.
    let (mask_min, mask_max, kind) = if relative {
        ("0", "1", 0)
    } else {
        ("-1.7976931348623157e+308", "1.7976931348623157e+308", 1)
    };
    let mut points = String::new();
    for &(x, [r, g, b, a]) in &line.points {
        let _ = write!(
            points,
            "        <Point>\n            <pos content=\"{x}\" />\n            <rgba x=\"{r}\" \
             y=\"{g}\" z=\"{b}\" w=\"{a}\" />\n        </Point>\n"
        );
    }
    let text = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<InviwoWorkspace version=\"3\">\n    \
         <maskMin content=\"{mask_min}\" />\n    <maskMax content=\"{mask_max}\" />\n    <type \
         content=\"{kind}\" />\n    <Points>\n{points}    </Points>\n</InviwoWorkspace>\n"
    );
    Ok(Exported { text, dropped })
}
