//! The orientation marker: the scene's labelled axes in the viewport's lower-left corner,
//! turned with the camera (R, A, S for a patient volume, as in 3D Slicer; the volume's x, y, z
//! otherwise).

use voltf_render::glam::DVec3;
use voltf_render::{OrbitCamera, Placement};

/// The marker's arm length, points.
const ARM_PT: f32 = 26.0;
/// Distance of the marker's centre from the viewport's left and bottom edges, points.
const INSET_PT: f32 = 40.0;
/// Colours of the three axes (R / x red, A / y green, S / z blue).
const COLORS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(230, 80, 80),
    egui::Color32::from_rgb(90, 200, 90),
    egui::Color32::from_rgb(100, 140, 255),
];

/// Draws the marker for `camera` over the viewport `rect`.
pub fn orientation_marker_ui(
    painter: &egui::Painter,
    rect: egui::Rect,
    camera: &OrbitCamera,
    placement: &Placement,
) {
    if rect.width() < 3.0 * INSET_PT || rect.height() < 3.0 * INSET_PT {
        return;
    }
    let centre = egui::pos2(rect.left() + INSET_PT, rect.bottom() - INSET_PT);
    let view_from_scene = camera.view_from_scene_rotation();
    let mut arms: Vec<(f64, DVec3, &str, egui::Color32)> = Vec::with_capacity(6);
    for ((axis, positive, negative), color) in placement.marker_axes().into_iter().zip(COLORS) {
        let v = view_from_scene * axis;
        arms.push((v.z, v, positive, color));
        if !negative.is_empty() {
            arms.push((-v.z, -v, negative, color.gamma_multiply(0.55)));
        }
    }
    // Far arms first, so the near ones are drawn over them.
    arms.sort_by(|a, b| a.0.total_cmp(&b.0));
    let font = egui::FontId::proportional(12.0);
    for (depth, v, label, color) in arms {
        let color = if depth < 0.0 {
            color.gamma_multiply(0.6)
        } else {
            color
        };
        let tip = centre + ARM_PT * egui::vec2(v.x as f32, -(v.y as f32));
        painter.line_segment([centre, tip], egui::Stroke::new(2.0, color));
        // An arm pointing at the eye (or away) is a dot: its label would sit on the others.
        if v.x.hypot(v.y) < 0.3 {
            continue;
        }
        let label_at = centre + (ARM_PT + 8.0) * egui::vec2(v.x as f32, -(v.y as f32));
        painter.text(
            label_at,
            egui::Align2::CENTER_CENTER,
            label,
            font.clone(),
            color,
        );
    }
}
