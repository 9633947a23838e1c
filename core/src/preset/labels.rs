//! A preset's label styles ([`LabelStyle`], `"labels"` in the native file): their checks and
//! their bounded reading. A label the list does not name is hidden.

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

/// The `labels` list, refused past [`MAX_LABEL`]` + 1` entries while it is read.
pub(super) fn at_most_max_labels<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> Result<Vec<LabelStyle>, D::Error> {
    struct Bounded;
    impl<'de> serde::de::Visitor<'de> for Bounded {
        type Value = Vec<LabelStyle>;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "a list of at most {} labels", MAX_LABEL + 1)
        }

        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some(style) = seq.next_element::<LabelStyle>()? {
                if out.len() > MAX_LABEL as usize {
                    return Err(serde::de::Error::custom(format!(
                        "more than {} labels; labels run from 0 to {MAX_LABEL}",
                        MAX_LABEL + 1
                    )));
                }
                out.push(style);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_seq(Bounded)
}
