//! A preset's label styles: how each label of a segmentation is drawn (`"labels"` in the
//! native file). A label the list does not name is hidden.

use serde::{Deserialize, Serialize};

use crate::labels::MAX_LABEL;

use super::error::PresetProblem;

/// One label's name, colour, opacity and visibility.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelStyle {
    /// The label value, 1 to [`MAX_LABEL`] (0 is the background, drawn only when listed).
    pub label: u32,
    /// Shown to the user ("skull").
    #[serde(default)]
    pub name: String,
    /// The surface's colour, linear RGB in [0, 1].
    pub rgb: [f64; 3],
    /// The surface's opacity per crossing, [0, 1] (1: opaque; 0: no surface).
    #[serde(default = "one")]
    pub opacity: f64,
    /// Whether the label's surface is drawn.
    #[serde(default = "yes")]
    pub visible: bool,
    /// Inside this label the intensity TF is drawn; when any label says so, only inside those
    /// labels (the CT's TF inside the skull alone).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub show_intensity: bool,
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

impl LabelStyle {
    /// A visible, opaque label of colour `rgb`.
    pub fn new(label: u32, rgb: [f64; 3]) -> Self {
        Self {
            label,
            name: String::new(),
            rgb,
            opacity: 1.0,
            visible: true,
            show_intensity: false,
        }
    }
}

/// Distinct colours for labels a preset does not style: hues a golden angle apart, so
/// neighbouring label numbers differ clearly (what a segmentation without a colour table is
/// shown with).
pub fn default_label_styles(labels: &[u16]) -> Vec<LabelStyle> {
    labels
        .iter()
        .map(|&l| {
            let hue = (f64::from(l) * 0.618_033_988_75).fract();
            LabelStyle {
                name: format!("label {l}"),
                ..LabelStyle::new(u32::from(l), hsv_to_rgb(hue, 0.65, 0.95))
            }
        })
        .collect()
}

/// HSV (each in [0, 1]) to RGB.
fn hsv_to_rgb(h: f64, s: f64, v: f64) -> [f64; 3] {
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match i as i64 % 6 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    }
}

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
