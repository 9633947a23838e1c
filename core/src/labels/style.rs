//! How one label of a segmentation is drawn: [`LabelStyle`] (a preset's `labels` entries, a
//! colour table's lines), and distinct default colours for labels nothing styles.

use serde::{Deserialize, Serialize};

/// One label's name, colour, opacity and visibility.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelStyle {
    /// The label value, 1 to [`MAX_LABEL`](crate::labels::MAX_LABEL) (0 is the background, drawn only when listed).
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
