//! Clip planes in the viewport, as ParaView's and Slicer's volume clipping: up to
//! [`MAX_CLIP_PLANES`] oriented planes in volume-normalized coordinates, each added through the
//! volume's centre facing away from the viewer (it cuts away the near half), moved along its
//! normal, flipped, switched off or removed, and drawn as the outline where it cuts the volume
//! box. View state like the camera (not a preset setting, not an undo step); compare views share
//! the main view's planes.

use voltf_render::glam::{DMat4, DVec3, DVec4};
use voltf_render::scene::camera;
use voltf_render::{ClipPlane, MAX_CLIP_PLANES, OrbitCamera, Placement, Projection};

/// The farthest a plane moves from the box's centre along its normal: half the unit cube's
/// diagonal.
const MAX_OFFSET: f64 = 0.866;

/// The viewport's clip planes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClipPlanes {
    /// The planes, at most [`MAX_CLIP_PLANES`].
    pub planes: Vec<ClipPlane>,
}

impl ClipPlanes {
    /// The planes as a frame takes them (unused slots disabled).
    pub fn params(&self) -> [ClipPlane; MAX_CLIP_PLANES] {
        let mut out = [ClipPlane::default(); MAX_CLIP_PLANES];
        for (slot, plane) in out.iter_mut().zip(&self.planes) {
            *slot = *plane;
        }
        out
    }

    /// Adds a plane through the box's centre with its normal along the view direction (so it
    /// keeps the far half), unless there are [`MAX_CLIP_PLANES`] already.
    pub fn add_facing_away(
        &mut self,
        camera: &OrbitCamera,
        extent_world: [f64; 3],
        placement: &Placement,
    ) {
        if self.planes.len() >= MAX_CLIP_PLANES {
            return;
        }
        let frame = camera.matrices(extent_world, placement, 1.0, Projection::Perspective);
        let forward_world = (-frame.eye_world).normalize_or(DVec3::Z);
        // A world normal n_w is n_v / extent in volume coordinates, so n_v = n_w · extent.
        let normal = forward_world * DVec3::from_array(extent_world);
        self.planes.push(ClipPlane {
            point: [0.5; 3],
            normal: normal.normalize_or(DVec3::Z).to_array(),
            enabled: true,
        });
    }

    /// The control rows: add, and per plane on/off, its offset along the normal (drag), the
    /// normal's axis, flip and remove. Returns whether anything changed.
    pub fn controls_ui(
        &mut self,
        ui: &mut egui::Ui,
        id: u64,
        camera: &OrbitCamera,
        extent_world: [f64; 3],
        placement: &Placement,
    ) -> bool {
        let before = self.clone();
        ui.horizontal(|ui| {
            ui.label("clip planes");
            let full = self.planes.len() >= MAX_CLIP_PLANES;
            if ui
                .add_enabled(!full, egui::Button::new("+ plane"))
                .on_hover_text(
                    "Add a plane through the centre facing away from you: it cuts away the near \
                     half (drag its offset to move it)",
                )
                .clicked()
            {
                self.add_facing_away(camera, extent_world, placement);
            }
        });
        let mut remove = None;
        for (i, plane) in self.planes.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                ui.push_id((id, "clip", i), |ui| {
                    plane_row_ui(ui, i, plane, &mut remove);
                });
            });
        }
        if let Some(i) = remove {
            self.planes.remove(i);
        }
        *self != before
    }

    /// Draws each enabled plane's section of the volume box over the viewport `rect`, as the
    /// frame's camera sees it.
    pub fn outline_ui(
        &self,
        painter: &egui::Painter,
        rect: egui::Rect,
        camera: &OrbitCamera,
        extent_world: [f64; 3],
        placement: &Placement,
        projection: Projection,
    ) {
        let aspect = f64::from(rect.width().max(1.0)) / f64::from(rect.height().max(1.0));
        let frame = camera.matrices(extent_world, placement, aspect, projection);
        let clip_from_volume =
            frame.clip_from_view * frame.view_from_world * camera::world_from_volume(extent_world);
        let stroke = egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 200, 60));
        for plane in self.planes.iter().filter(|p| p.enabled) {
            let section = box_section(plane);
            let points: Vec<egui::Pos2> = section
                .iter()
                .filter_map(|&p| to_screen(&clip_from_volume, p, rect))
                .collect();
            if points.len() == section.len() && points.len() >= 3 {
                painter.add(egui::Shape::closed_line(points, stroke));
            }
        }
    }
}

fn plane_row_ui(ui: &mut egui::Ui, i: usize, plane: &mut ClipPlane, remove: &mut Option<usize>) {
    ui.checkbox(&mut plane.enabled, format!("{}", i + 1))
        .on_hover_text("Clip with this plane");
    let n = DVec3::from_array(plane.normal).normalize_or(DVec3::X);
    let centre = DVec3::splat(0.5);
    let mut offset = (DVec3::from_array(plane.point) - centre).dot(n);
    if ui
        .add(
            egui::DragValue::new(&mut offset)
                .range(-MAX_OFFSET..=MAX_OFFSET)
                .speed(0.002)
                .fixed_decimals(3)
                .prefix("offset "),
        )
        .on_hover_text(
            "Where the plane lies along its normal from the volume's centre (volume-normalized: \
             the box is 1 across); drag to move it",
        )
        .changed()
    {
        plane.point = (centre + offset * n).to_array();
    }
    for (label, axis) in [("X", DVec3::X), ("Y", DVec3::Y), ("Z", DVec3::Z)] {
        if ui
            .small_button(label)
            .on_hover_text(format!("Normal along +{label} (keeps the +{label} side)"))
            .clicked()
        {
            plane.normal = axis.to_array();
            plane.point = (centre + offset * axis).to_array();
        }
    }
    if ui
        .small_button("flip")
        .on_hover_text("Keep the other side")
        .clicked()
    {
        plane.normal = (-n).to_array();
    }
    ui.label(format!("n = ({:.2}, {:.2}, {:.2})", n.x, n.y, n.z));
    if ui
        .small_button("x")
        .on_hover_text("Remove the plane")
        .clicked()
    {
        *remove = Some(i);
    }
}

/// The polygon where `plane` cuts the unit cube (volume coordinates), in order around it;
/// empty when it misses the cube.
pub fn box_section(plane: &ClipPlane) -> Vec<DVec3> {
    let n = DVec3::from_array(plane.normal);
    let p = DVec3::from_array(plane.point);
    if !(n.is_finite() && p.is_finite() && n.length() > 0.0) {
        return Vec::new();
    }
    let side = |q: DVec3| n.dot(q - p);
    let corner =
        |i: usize| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64);
    let mut points = Vec::new();
    for a in 0..8 {
        for axis in 0..3 {
            let b = a | (1 << axis);
            if b == a {
                continue;
            }
            let (qa, qb) = (corner(a), corner(b));
            let (sa, sb) = (side(qa), side(qb));
            if (sa <= 0.0) != (sb <= 0.0) {
                points.push(qa + (qb - qa) * (sa / (sa - sb)));
            }
        }
    }
    if points.len() < 3 {
        return Vec::new();
    }
    // Around the centroid, by angle in the plane.
    let centroid = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let u = n.any_orthonormal_vector();
    let v = n.normalize().cross(u);
    points.sort_by(|a, b| {
        let angle = |q: &DVec3| (q - centroid).dot(v).atan2((q - centroid).dot(u));
        angle(a).total_cmp(&angle(b))
    });
    points
}

/// A volume-space point on the screen, `None` behind the eye.
fn to_screen(clip_from_volume: &DMat4, p: DVec3, rect: egui::Rect) -> Option<egui::Pos2> {
    let c: DVec4 = *clip_from_volume * p.extend(1.0);
    if c.w <= 1e-9 {
        return None;
    }
    let ndc = c.truncate() / c.w;
    Some(egui::pos2(
        rect.left() + ((ndc.x + 1.0) * 0.5) as f32 * rect.width(),
        rect.top() + ((1.0 - ndc.y) * 0.5) as f32 * rect.height(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane through the centre along an axis cuts a unit square; a corner plane a triangle.
    #[test]
    fn sections_of_the_box() {
        let square = box_section(&ClipPlane {
            point: [0.5; 3],
            normal: [0.0, 0.0, 1.0],
            enabled: true,
        });
        assert_eq!(square.len(), 4);
        assert!(square.iter().all(|q| (q.z - 0.5).abs() < 1e-12));
        let triangle = box_section(&ClipPlane {
            point: [0.1, 0.0, 0.0],
            normal: [1.0, 1.0, 1.0],
            enabled: true,
        });
        assert_eq!(triangle.len(), 3);
        let hexagon = box_section(&ClipPlane {
            point: [0.5; 3],
            normal: [1.0, 1.0, 1.0],
            enabled: true,
        });
        assert_eq!(hexagon.len(), 6);
        // In order: consecutive points share a face of the cube (a coordinate at 0 or 1).
        for (i, a) in hexagon.iter().enumerate() {
            let b = hexagon[(i + 1) % 6];
            let shared = (0..3).any(|k| {
                let (x, y) = (a[k], b[k]);
                (x.abs() < 1e-12 && y.abs() < 1e-12)
                    || ((x - 1.0).abs() < 1e-12 && (y - 1.0).abs() < 1e-12)
            });
            assert!(shared, "{a} → {b}");
        }
        assert!(
            box_section(&ClipPlane {
                point: [2.0, 0.5, 0.5],
                normal: [1.0, 0.0, 0.0],
                enabled: true,
            })
            .is_empty()
        );
    }
}
