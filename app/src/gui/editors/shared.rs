//! What several editors share: grab distances, zoom fraction and colour helpers.

use egui::Color32;

/// Fraction of the voxels "zoom to data" keeps in view.
pub const ZOOM_FRACTION: f64 = 0.99;

/// How close (in points) the pointer must be to a handle to grab it.
pub const GRAB_RADIUS: f32 = 8.0;

/// Whether a colour picker's `new` value is an edit of `old`: egui's picker keeps its own HSV
/// state and can hand back the same colour re-rounded on the frame after a change, so only a
/// change of at least a tenth of an 8-bit step counts.
pub fn color_moved(old: &[f64], new: &[f32]) -> bool {
    old.iter()
        .zip(new)
        .any(|(&o, &n)| (o - f64::from(n)).abs() > 0.1 / 255.0)
}

/// An egui colour from linear-in-[0, 1] RGB and an alpha, as the TF stores them.
pub fn color32(rgb: [f64; 3], alpha: f64) -> Color32 {
    let [r, g, b] = rgb.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgba_unmultiplied(r, g, b, (alpha.clamp(0.0, 1.0) * 255.0).round() as u8)
}
