//! The preset — 1D TF, 2D TF, iso-surfaces and render settings in one value — and what the
//! importers and exporters return with it (what they dropped).

use super::channels::ChannelTf;
use super::render::RenderSettings;
use crate::labels::LabelStyle;
use crate::tf::{IsoSurface, Tf1d, Tf2d};

/// Whether the positions in a preset are data values or fractions of the value range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Positions {
    /// Node positions, Gaussian positions and widths, 2D widget values and iso values are data
    /// values.
    #[default]
    Absolute,
    /// They are fractions of the value range: 0 is its low end, 1 its high end (Inviwo's
    /// relative TFs, Tuvok `.1dt` files, normalized colour maps). [`Preset::resolved`] turns
    /// them into data values.
    Relative,
}

/// Everything one preset holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// Name shown to the user.
    pub name: String,
    /// The data-value range the tables span; `None` means the volume's range.
    pub value_range: Option<[f64; 2]>,
    /// Whether positions are data values or fractions of the value range.
    pub positions: Positions,
    /// World distance over which an opacity `a` is reached (VTK's ScalarOpacityUnitDistance).
    pub opacity_unit_distance: f64,
    /// The 1D TF.
    pub tf1d: Tf1d,
    /// The 2D TF.
    pub tf2d: Tf2d,
    /// Iso-surfaces, sorted by value.
    pub iso: Vec<IsoSurface>,
    /// Per-channel TFs of a multi-channel image; empty: channel 0 with `tf1d`/`tf2d`.
    pub channels: Vec<ChannelTf>,
    /// How a label map's labels are drawn; labels not listed are hidden (empty: every label
    /// the map holds, in default colours).
    pub labels: Vec<LabelStyle>,
    /// How to render.
    pub render: RenderSettings,
}

impl Default for Preset {
    fn default() -> Self {
        Self {
            name: String::new(),
            value_range: None,
            positions: Positions::Absolute,
            opacity_unit_distance: 1.0,
            tf1d: Tf1d::default(),
            tf2d: Tf2d::default(),
            iso: Vec::new(),
            channels: Vec::new(),
            labels: Vec::new(),
            render: RenderSettings::default(),
        }
    }
}

/// A preset read from a file that holds one or more, with what the reader could not carry over.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    /// The preset.
    pub preset: Preset,
    /// One sentence per thing the file had that voltf dropped (e.g. "gradient opacity").
    pub dropped: Vec<String>,
}

/// A preset written in some format, with what that format could not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Exported {
    /// The file's contents.
    pub text: String,
    /// One sentence per thing the format cannot hold and the export left out.
    pub dropped: Vec<String>,
}
