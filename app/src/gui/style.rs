//! Colours the workbench's parts share, so a mark means the same everywhere.

use egui::Color32;

/// The colour of the probe's marks, in the viewport and the editors.
pub const PROBE_COLOR: Color32 = Color32::from_rgb(80, 220, 255);
