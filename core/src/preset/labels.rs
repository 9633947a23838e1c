//! A preset's label styles ([`LabelStyle`], `"labels"` in the native file): their checks and
//! their list's bound. A label the list does not name is hidden.

use crate::labels::{LabelStyle, MAX_LABEL};

use super::error::PresetProblem;

/// Checks a label list: each label at most [`MAX_LABEL`] and listed once, colours and
/// opacities in [0, 1]. The error names the key.
pub fn validate(labels: &[LabelStyle]) -> Result<(), PresetProblem> {
    let mut seen = std::collections::HashSet::new();
    for (k, style) in labels.iter().enumerate() {
        let key = |what: &str| format!("labels[{k}].{what}");
        if style.label > MAX_LABEL {
            return Err(PresetProblem::key(
                key("label"),
                format!("{} is outside 0..={MAX_LABEL}", style.label),
            ));
        }
        if !seen.insert(style.label) {
            return Err(PresetProblem::key(
                key("label"),
                format!("label {} is listed twice", style.label),
            ));
        }
        if let Some(c) = style.rgb.iter().find(|c| !(0.0..=1.0).contains(*c)) {
            return Err(PresetProblem::key(
                key("rgb"),
                format!("{c} is outside [0, 1]"),
            ));
        }
        if !(0.0..=1.0).contains(&style.opacity) {
            return Err(PresetProblem::key(
                key("opacity"),
                format!("{} is outside [0, 1]", style.opacity),
            ));
        }
    }
    Ok(())
}

impl super::bounded::ListBound for LabelStyle {
    const MOST: usize = MAX_LABEL as usize + 1;
    const NOUN: &'static str = "labels";
    fn why() -> String {
        format!("labels run from 0 to {MAX_LABEL}")
    }
}
