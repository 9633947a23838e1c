//! Label names and colours from the files that travel with segmentations: 3D Slicer's colour
//! table (`.ctbl`, `.txt`: `index name r g b a` per line, 0–255 components, as
//! `vtkMRMLColorTableStorageNode` writes, e.g. Slicer's GenericAnatomyColors) and ITK-SNAP's
//! label description file (`IDX R G B A VIS MSH "LABEL"`, alpha in [0, 1]). Both become
//! [`LabelStyle`]s. Written by hand: no crate reads either format.

use crate::labels::{LabelStyle, MAX_LABEL};

/// The most entries a table may have (one per label).
const MAX_ENTRIES: usize = MAX_LABEL as usize + 1;

/// Why a colour table could not be read: the line and what was wrong.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("line {line}: {message}")]
pub struct ColorTableError {
    /// 1-based line number (0: the file as a whole).
    pub line: usize,
    /// What was wrong.
    pub message: String,
}

fn error(line: usize, message: impl Into<String>) -> ColorTableError {
    ColorTableError {
        line,
        message: message.into(),
    }
}

/// Reads a Slicer colour table or an ITK-SNAP label description file (told apart by ITK-SNAP's
/// quoted label names). Label 0 and fully transparent entries come back hidden.
pub fn read(text: &str) -> Result<Vec<LabelStyle>, ColorTableError> {
    let mut styles: Vec<LabelStyle> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        if styles.len() == MAX_ENTRIES {
            return Err(error(line, format!("more than {MAX_ENTRIES} labels")));
        }
        let style = if content.contains('"') {
            itk_snap_line(content, line)?
        } else {
            slicer_line(content, line)?
        };
        if !seen.insert(style.label) {
            return Err(error(
                line,
                format!("label {} is listed twice", style.label),
            ));
        }
        styles.push(style);
    }
    if styles.is_empty() {
        return Err(error(
            0,
            "no label entries (expected `index name r g b a` lines)",
        ));
    }
    Ok(styles)
}

/// A label index from 0 to [`MAX_LABEL`].
fn label(token: &str, line: usize) -> Result<u32, ColorTableError> {
    let value: u64 = token
        .parse()
        .map_err(|_| error(line, format!("{token:?} is not a label number")))?;
    u32::try_from(value)
        .ok()
        .filter(|&v| v <= MAX_LABEL)
        .ok_or_else(|| error(line, format!("label {value} is outside 0..={MAX_LABEL}")))
}

/// A number in `0..=most`, scaled to [0, 1].
fn unit(token: &str, most: f64, what: &str, line: usize) -> Result<f64, ColorTableError> {
    let value: f64 = token
        .parse()
        .map_err(|_| error(line, format!("{what} {token:?} is not a number")))?;
    if !(0.0..=most).contains(&value) {
        return Err(error(line, format!("{what} {value} is outside 0..={most}")));
    }
    Ok(value / most)
}

/// `index name r g b a` (components 0–255; Slicer may add columns after them).
fn slicer_line(content: &str, line: usize) -> Result<LabelStyle, ColorTableError> {
    let tokens: Vec<&str> = content.split_whitespace().collect();
    if tokens.len() < 6 {
        return Err(error(
            line,
            format!(
                "{} fields; a Slicer colour table line is `index name r g b a`",
                tokens.len()
            ),
        ));
    }
    let index = label(tokens[0], line)?;
    let [r, g, b, a] = [2, 3, 4, 5].map(|i| unit(tokens[i], 255.0, "a colour component", line));
    let (r, g, b, a) = (r?, g?, b?, a?);
    Ok(LabelStyle {
        name: tokens[1].replace('_', " "),
        opacity: a,
        visible: index != 0 && a > 0.0,
        ..LabelStyle::new(index, [r, g, b])
    })
}

/// `IDX R G B A VIS MSH "LABEL"` (R, G, B 0–255, A in [0, 1], VIS 0 or 1).
fn itk_snap_line(content: &str, line: usize) -> Result<LabelStyle, ColorTableError> {
    let Some(quote) = content.find('"') else {
        return Err(error(line, "no quoted label name"));
    };
    let name = content[quote + 1..]
        .trim_end()
        .trim_end_matches('"')
        .to_owned();
    let tokens: Vec<&str> = content[..quote].split_whitespace().collect();
    if tokens.len() != 7 {
        return Err(error(
            line,
            format!(
                "{} fields before the name; an ITK-SNAP line is `IDX R G B A VIS MSH \"LABEL\"`",
                tokens.len()
            ),
        ));
    }
    let index = label(tokens[0], line)?;
    let [r, g, b] = [1, 2, 3].map(|i| unit(tokens[i], 255.0, "a colour component", line));
    let a = unit(tokens[4], 1.0, "the opacity", line)?;
    let visible = match tokens[5] {
        "0" => false,
        "1" => true,
        other => return Err(error(line, format!("visibility {other:?} is not 0 or 1"))),
    };
    Ok(LabelStyle {
        name,
        opacity: a,
        visible: visible && index != 0 && a > 0.0,
        ..LabelStyle::new(index, [r?, g?, b?])
    })
}
