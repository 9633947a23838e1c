//! Presets: one value holds everything a user designs — 1D TF, 2D TF, iso-surfaces and render
//! settings — and the file formats that carry them.
//!
//! - [`native`]: voltf's own JSON (`"format": "voltf-preset"`), lossless; schema in
//!   `docs/PRESET_FORMAT.md`.
//! - Interchange, each read and written: [`paraview`], [`slicer_xml`] and [`slicer_vp_json`],
//!   [`voreen`], [`inviwo`], [`tuvok`] (`.1dt`). `export_curve` puts a TF in the terms a format
//!   holds (one span for every list; linear points where it has no Gaussians, shapes or colour
//!   spaces).
//! - [`mod@format`]: format names, detection by extension and content, and reading/writing files
//!   (atomic saves).
//! - [`default_preset()`]: the preset a freshly opened volume starts with, from its histogram.
//!
//! Importers and exporters say what they could not carry over ([`Imported::dropped`],
//! [`Exported::dropped`]) rather than losing it silently.

mod bounded;
pub mod channels;
mod default_channels;
mod default_preset;
mod definition;
pub mod error;
mod export_curve;
pub mod files;
pub mod format;
mod interchange_util;
pub mod inviwo;
pub mod labels;
pub mod library;
mod model;
pub mod native;
pub mod paraview;
pub mod path_tracing;
pub mod render;
pub mod slicer_vp_json;
pub mod slicer_xml;
pub mod tuvok;
pub mod voreen;
mod window_level;

pub use error::{PresetError, PresetProblem};
pub use format::PresetFormat;
pub use path_tracing::{AreaLight, PathTracing};
pub use render::{
    AmbientOcclusion, EnvironmentLight, Light, PreintegrationMode, PreintegrationSettings,
    Projection, RenderSettings, Shading, Shadows, Technique,
};

pub use crate::labels::{LabelStyle, default_label_styles};
pub use channels::{ChannelTf, MAX_DRAWN_CHANNELS, drawn_channels};
pub use default_channels::{CHANNEL_COLORS, channel_color, default_channel, default_channels};
pub use default_preset::default_preset;
pub use definition::{Exported, Imported, Positions, Preset};
pub use model::MAX_TABLE_SIZE;
