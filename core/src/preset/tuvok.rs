//! Tuvok / `ImageVis3D` 1D transfer functions (`.1dt`): import and export.
//!
//! Followed: `TransferFunction1D::Load(std::istream&)` and `Save(std::ostream&)` in Tuvok
//! (`Tuvok/Renderer/TransferFunction1D.cpp`, github.com/SCIInstitute/Tuvok, also vendored in
//! ImageVis3D): the entry count N, then N entries of four floats r g b a in [0, 1]. Tuvok writes
//! the count alone on the first line and one entry per line; older versions wrote the first entry
//! on the count's line (`file << size << " "`), which this reader accepts too. Tuvok reads the
//! numbers as a whitespace stream; this reader insists on whole entries per line so that a
//! damaged file fails with the line it is damaged on.
//!
//! Where the entries sit: Tuvok's renderers look the table up at `value · fTransScale` with
//! `fTransScale = 2^bits / N`, i.e. entry k is the colour of data value k — the table is sized to
//! the data's value range, entry 0 its low end, entry N − 1 its high end. The preset is therefore
//! [`Positions::Relative`] with entry k at x = k/(N − 1) (one entry: a constant, at 0). Each entry
//! becomes a colour node and an opacity node; interior entries that lie on the straight line
//! between their neighbours (within 10⁻⁹ in every channel) are left out, which changes no value
//! the table gives by more than that.
//!
//! [`write()`] rasterizes the 1D TF ([`crate::tf::Tf1d::rgba_at`]) at 256 evenly spaced values over
//! the preset's domain — its value range, else the span of its nodes (and Gaussians); for a
//! relative preset, [0, 1] — first and last entry exactly on the ends, so that [`read`] gives back
//! the sampled values.

use std::fmt::Write as _;

use super::interchange_util::{finish, push_common_losses, strip_bom};
use super::{Exported, Imported, Positions, Preset, PresetProblem};
use crate::tf::{ColorNode, OpacityNode, Tf1d};

/// The largest table accepted: Tuvok's tables are sized to the value range of at most 16-bit
/// data.
pub const MAX_ENTRIES: usize = 65536;

/// The number of entries [`write()`] produces.
pub const WRITE_ENTRIES: usize = 256;

/// How far an interior entry may lie off the line through its kept neighbours and still be left
/// out.
const COLLINEAR_TOLERANCE: f64 = 1e-9;

/// Reads a `.1dt` file: one preset.
pub fn read(text: &str) -> Result<Vec<Imported>, PresetProblem> {
    let mut lines = strip_bom(text)
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((count_line, first)) = lines.next() else {
        return Err(PresetProblem::line(
            1,
            "empty file; expected the entry count",
        ));
    };
    let mut tokens = first.split_ascii_whitespace();
    let count_token = tokens.next().unwrap_or_default();
    let Ok(count) = count_token.parse::<u64>() else {
        return Err(PresetProblem::line(
            count_line,
            format!("the entry count {count_token:?} is not a non-negative integer"),
        ));
    };
    if count == 0 {
        return Err(PresetProblem::line(count_line, "the entry count is 0"));
    }
    // The bound comes before any allocation, so a count the file cannot back costs nothing.
    if count > MAX_ENTRIES as u64 {
        return Err(PresetProblem::line(
            count_line,
            format!("the entry count {count} is above the {MAX_ENTRIES} this reader accepts"),
        ));
    }
    let count = count as usize;

    let mut entries: Vec<[f64; 4]> = Vec::with_capacity(count);
    let rest: Vec<&str> = tokens.collect();
    if !rest.is_empty() {
        entries.push(entry(count_line, &rest)?);
    }
    let mut last_line = count_line;
    for (line, text) in lines {
        last_line = line;
        if entries.len() == count {
            return Err(PresetProblem::line(
                line,
                format!("more entries than the count {count} says"),
            ));
        }
        let tokens: Vec<&str> = text.split_ascii_whitespace().collect();
        entries.push(entry(line, &tokens)?);
    }
    if entries.len() < count {
        return Err(PresetProblem::line(
            last_line + 1,
            format!(
                "the file ends after {} of the {count} entries (truncated?)",
                entries.len()
            ),
        ));
    }

    let x_of = |k: usize| {
        if count == 1 {
            0.0
        } else {
            k as f64 / (count - 1) as f64
        }
    };
    let colors = simplify(&entries, 0..3)
        .into_iter()
        .map(|k| {
            let [r, g, b, _] = entries[k];
            ColorNode {
                x: x_of(k),
                rgb: [r, g, b],
            }
        })
        .collect();
    let opacity = simplify(&entries, 3..4)
        .into_iter()
        .map(|k| OpacityNode::linear(x_of(k), entries[k][3]))
        .collect();
    let preset = Preset {
        positions: Positions::Relative,
        tf1d: Tf1d {
            colors,
            opacity,
            ..Tf1d::default()
        },
        ..Preset::default()
    };
    Ok(vec![finish(preset, Vec::new())?])
}

/// One entry line: exactly four numbers in [0, 1].
fn entry(line: usize, tokens: &[&str]) -> Result<[f64; 4], PresetProblem> {
    let &[r, g, b, a] = tokens else {
        return Err(PresetProblem::line(
            line,
            format!("{} numbers; an entry is four (r g b a)", tokens.len()),
        ));
    };
    let mut out = [0.0; 4];
    for ((slot, token), channel) in out.iter_mut().zip([r, g, b, a]).zip(["r", "g", "b", "a"]) {
        let Ok(value) = token.parse::<f64>() else {
            return Err(PresetProblem::line(
                line,
                format!("{channel} = {token:?} is not a number"),
            ));
        };
        // Tuvok writes float32 values that were clamped to [0, 1]; allow float round-off.
        if !(value.is_finite() && (-1e-6..=1.0 + 1e-6).contains(&value)) {
            return Err(PresetProblem::line(
                line,
                format!("{channel} = {value} is outside [0, 1]"),
            ));
        }
        *slot = value.clamp(0.0, 1.0);
    }
    Ok(out)
}

/// The indices of the entries to keep so that the piecewise-linear curve through them (over the
/// channels `channels`, entries evenly spaced) stays within [`COLLINEAR_TOLERANCE`] of every
/// entry: the first and last always, and every entry the straight run from the last kept one
/// cannot skip.
///
/// For a run from kept entry `a`, the slope to a later entry `j` keeps entry `k` (a < k < j)
/// within the tolerance exactly when it lies in `[(v[k] − v[a] − tol)/(k − a),
/// (v[k] − v[a] + tol)/(k − a)]`; intersecting these intervals as the run grows gives each test
/// in constant time.
fn simplify(entries: &[[f64; 4]], channels: std::ops::Range<usize>) -> Vec<usize> {
    let n = entries.len();
    let mut kept = vec![0];
    if n < 2 {
        return kept;
    }
    let mut anchor = 0;
    let mut low = [f64::NEG_INFINITY; 4];
    let mut high = [f64::INFINITY; 4];
    let mut j = 1;
    while j < n {
        let steps = (j - anchor) as f64;
        let fits = channels.clone().all(|c| {
            let slope = (entries[j][c] - entries[anchor][c]) / steps;
            slope >= low[c] && slope <= high[c]
        });
        if fits {
            // Entry j can end the run; as an interior entry of a longer run it constrains the
            // slope too.
            for c in channels.clone() {
                let rise = entries[j][c] - entries[anchor][c];
                low[c] = low[c].max((rise - COLLINEAR_TOLERANCE) / steps);
                high[c] = high[c].min((rise + COLLINEAR_TOLERANCE) / steps);
            }
            j += 1;
        } else {
            // The run ends at j − 1, which becomes the new anchor; j is tested again from there.
            anchor = j - 1;
            kept.push(anchor);
            low = [f64::NEG_INFINITY; 4];
            high = [f64::INFINITY; 4];
        }
    }
    if kept.last() != Some(&(n - 1)) {
        kept.push(n - 1);
    }
    kept
}

/// Writes `preset`'s 1D TF as a 256-entry `.1dt` table, saying what the table cannot hold.
pub fn write(preset: &Preset) -> Result<Exported, PresetProblem> {
    let tf = &preset.tf1d;
    let mut dropped = Vec::new();
    let [lo, hi] = match (preset.positions, preset.value_range) {
        (Positions::Relative, _) => [0.0, 1.0],
        (Positions::Absolute, Some(range)) => range,
        (Positions::Absolute, None) => node_span(tf).ok_or_else(|| {
            PresetProblem::Invalid(
                "the 1D TF has no colour nodes, opacity nodes or Gaussians to rasterize".to_owned(),
            )
        })?,
    };
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(PresetProblem::Invalid(format!(
            "cannot rasterize over [{lo}, {hi}]"
        )));
    }

    let mut text = format!("{WRITE_ENTRIES}\n");
    let mut sampler = tf.sampler();
    for k in 0..WRITE_ENTRIES {
        let x = lo + (hi - lo) * k as f64 / (WRITE_ENTRIES - 1) as f64;
        let [r, g, b, a] = sampler.rgba_at(x).map(|v| v.clamp(0.0, 1.0));
        // `{}` prints the shortest text that reads back as the same f64.
        let _ = writeln!(text, "{r} {g} {b} {a}");
    }

    dropped.push(format!(
        "the 1D TF is sampled at {WRITE_ENTRIES} evenly spaced values; its nodes, midpoints and \
         Gaussians are not kept as such"
    ));
    if preset.positions == Positions::Absolute {
        dropped.push(format!(
            "a .1dt has no value range: its entries span [{lo}, {hi}], which a reader (Tuvok, \
             voltf) maps onto the volume's value range instead"
        ));
    }
    push_common_losses(preset, &mut dropped);
    Ok(Exported { text, dropped })
}

/// The range the nodes and Gaussians cover, or `None` if there are none.
fn node_span(tf: &Tf1d) -> Option<[f64; 2]> {
    let xs = tf
        .colors
        .iter()
        .map(|c| [c.x, c.x])
        .chain(tf.opacity.iter().map(|o| [o.x, o.x]))
        .chain(
            tf.gaussians
                .iter()
                .map(|g| [g.position - g.width.max(0.0), g.position + g.width.max(0.0)]),
        );
    xs.reduce(|[a, b], [c, d]| [a.min(c), b.max(d)])
}
