//! The orbit camera and the volume's box in world space.
//!
//! World space: the volume's box centred at the origin with extents dims × spacing (so the
//! spacing gives the true aspect), axes along the volume's. Volume space: texture coordinates,
//! the box is [0, 1]³. The camera orbits in scene space (y up), which [`Placement`] turns the
//! box into.

use glam::{DMat3, DMat4, DVec3, Mat4};

use crate::scene::placement::{AnatomicalView, Placement};
use voltf_core::preset::Projection;

/// The vertical field of view, degrees.
pub const FOV_Y_DEG: f64 = 30.0;

/// An orbit around the volume's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Rotation about the vertical (y) axis, degrees; 0 looks along −z.
    pub azimuth_deg: f64,
    /// Angle above the horizontal plane, degrees.
    pub elevation_deg: f64,
    /// 1 fits the volume's bounding sphere in the view; larger comes closer (and may enter the
    /// volume).
    pub zoom: f64,
    /// Pan: the orbit's centre moved in the view plane (x right, y up), in half view heights
    /// at the orbit's distance, so (0.5, 0) shifts the volume's centre a quarter of the view
    /// height to the left. The camera moves with it, so a panned view is rendered anew, not
    /// shifted.
    pub pan: [f64; 2],
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            azimuth_deg: 30.0,
            elevation_deg: 20.0,
            zoom: 1.0,
            pan: [0.0; 2],
        }
    }
}

/// `world_from_volume`: [0, 1]³ onto the box of `extent_world` centred at the origin.
pub fn world_from_volume(extent_world: [f64; 3]) -> DMat4 {
    let e = DVec3::from_array(extent_world);
    DMat4::from_translation(-0.5 * e) * DMat4::from_scale(e)
}

/// The matrices of one frame.
#[derive(Clone, Copy, Debug)]
pub struct FrameMatrices {
    /// `view_from_world`.
    pub view_from_world: DMat4,
    /// `clip_from_view` (right-handed, depth in [0, 1]).
    pub clip_from_view: DMat4,
    /// The eye position in world space.
    pub eye_world: DVec3,
    /// The view's height per unit of distance from the eye at the orbit's centre (with
    /// perspective 2·tan(fov/2) at any depth; orthographic, the constant height over the
    /// centre's distance): times distance over the image height gives a pixel's world size.
    pub view_height_per_distance: f64,
}

impl FrameMatrices {
    /// `world_from_clip` in f32, for unprojecting pixels in the shader.
    pub fn world_from_clip_f32(&self) -> Mat4 {
        (self.clip_from_view * self.view_from_world)
            .inverse()
            .as_mat4()
    }
}

impl OrbitCamera {
    /// The camera looking from `view`, framing the volume (no pan, zoom 1).
    pub fn looking_from(view: AnatomicalView) -> Self {
        let [azimuth_deg, elevation_deg] = view.angles_deg();
        Self {
            azimuth_deg,
            elevation_deg,
            ..Self::default()
        }
    }

    /// The default camera for a volume placed by `placement`: the anterior view for a patient
    /// volume, else [`OrbitCamera::default`].
    pub fn default_for(placement: &Placement) -> Self {
        if placement.patient {
            Self::looking_from(AnatomicalView::Anterior)
        } else {
            Self::default()
        }
    }

    /// `view_from_scene`'s rotation: where the scene's axes point on screen (x right, y up,
    /// z towards the eye). Independent of pan, zoom and the volume's size.
    pub fn view_from_scene_rotation(&self) -> DMat3 {
        let f = self.matrices(
            [1.0; 3],
            &Placement::default(),
            1.0,
            Projection::Perspective,
        );
        DMat3::from_mat4(f.view_from_world)
    }

    /// The view and projection for a box of `extent_world` turned into the scene by
    /// `placement`, and a viewport aspect (width / height). Orthographic shows what the
    /// perspective view shows at the orbit's centre, parallel; its eye stays outside the
    /// bounding sphere whatever the zoom.
    pub fn matrices(
        &self,
        extent_world: [f64; 3],
        placement: &Placement,
        aspect: f64,
        projection: Projection,
    ) -> FrameMatrices {
        let radius = (0.5 * DVec3::from_array(extent_world).length()).max(1e-9);
        let half_fov_y = (0.5 * FOV_Y_DEG).to_radians();
        // The sphere must fit the narrower of the two fields of view.
        let half_fov_x = (half_fov_y.tan() * aspect).atan();
        let half_fov = half_fov_y.min(half_fov_x);
        let zoom = if self.zoom.is_finite() && self.zoom > 0.0 {
            self.zoom
        } else {
            1.0
        };
        let distance = radius / half_fov.sin() / zoom;
        let (az, el) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        let orthographic = projection == Projection::Orthographic;
        let eye_distance = if orthographic {
            distance * zoom
        } else {
            distance
        };
        let orbit = eye_distance * DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
        // Straight above or below, y cannot be "up": use z.
        let up = if el.cos().abs() < 1e-6 {
            DVec3::Z
        } else {
            DVec3::Y
        };
        // Pan in the view plane: right and true up of the unpanned view, scaled by half the
        // visible height at the orbit's distance. Perpendicular to the view direction, so the
        // centre's depth (and the near and far planes below) stay as they are.
        let forward = -orbit.normalize_or_zero();
        let right = forward.cross(up).normalize_or_zero();
        let view_up = right.cross(forward);
        let half_height = distance * half_fov_y.tan();
        let pan = |p: f64| if p.is_finite() { p } else { 0.0 };
        let target = half_height * (pan(self.pan[0]) * right + pan(self.pan[1]) * view_up);
        let eye = orbit + target;
        let view_from_scene = DMat4::look_at_rh(eye, target, up);
        let view_from_world = view_from_scene * DMat4::from_mat3(placement.scene_from_world);
        let near = (eye_distance - radius).max(radius * 1e-3);
        let far = eye_distance + radius;
        let (clip_from_view, view_height_per_distance) = if orthographic {
            let (h, w) = (half_height, half_height * aspect);
            (
                DMat4::orthographic_rh(-w, w, -h, h, near, far),
                2.0 * half_height / eye_distance,
            )
        } else {
            (
                DMat4::perspective_rh(2.0 * half_fov_y, aspect, near, far),
                2.0 * half_fov_y.tan(),
            )
        };
        FrameMatrices {
            view_from_world,
            clip_from_view,
            eye_world: placement.world_from_scene() * eye,
            view_height_per_distance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_is_centred_with_its_aspect() {
        let m = world_from_volume([2.0, 4.0, 8.0]);
        let lo = m.transform_point3(DVec3::ZERO);
        let hi = m.transform_point3(DVec3::ONE);
        assert!((lo - DVec3::new(-1.0, -2.0, -4.0)).length() < 1e-12);
        assert!((hi - DVec3::new(1.0, 2.0, 4.0)).length() < 1e-12);
    }

    #[test]
    fn the_centre_projects_to_the_middle() {
        let cam = OrbitCamera::default();
        let f = cam.matrices(
            [1.0, 1.0, 1.0],
            &Placement::default(),
            1.0,
            Projection::Perspective,
        );
        let c = (f.clip_from_view * f.view_from_world).project_point3(DVec3::ZERO);
        assert!(c.x.abs() < 1e-9 && c.y.abs() < 1e-9);
        assert!(c.z > 0.0 && c.z < 1.0);
    }

    /// Hand-derived: the view's half height at the orbit distance is one NDC unit, so panning
    /// the centre by (0.5, 0.25) half heights puts the volume's centre at (−0.5/aspect, −0.25).
    #[test]
    fn pan_moves_the_centre_in_the_view_plane() {
        let aspect = 1.5;
        let cam = OrbitCamera {
            pan: [0.5, 0.25],
            ..OrbitCamera::default()
        };
        let f = cam.matrices(
            [1.0, 2.0, 3.0],
            &Placement::default(),
            aspect,
            Projection::Perspective,
        );
        let c = (f.clip_from_view * f.view_from_world).project_point3(DVec3::ZERO);
        assert!((c.x + 0.5 / aspect).abs() < 1e-9, "{c}");
        assert!((c.y + 0.25).abs() < 1e-9, "{c}");
        let unpanned = OrbitCamera::default().matrices(
            [1.0, 2.0, 3.0],
            &Placement::default(),
            aspect,
            Projection::Perspective,
        );
        let depth =
            (unpanned.clip_from_view * unpanned.view_from_world).project_point3(DVec3::ZERO);
        assert!((c.z - depth.z).abs() < 1e-9);
    }

    /// Hand-derived: from the anterior view the eye sits on scene +z, so a world point on the
    /// volume's x axis (LPS: the patient's left) projects to the right half of the image, and
    /// the eye in world space lies on the posterior-to-anterior axis, in front (world −y).
    #[test]
    fn the_anterior_view_of_an_lps_volume_shows_its_left_on_the_right() {
        let placement = Placement {
            scene_from_world: DMat3::from_cols(DVec3::X, DVec3::NEG_Z, DVec3::Y),
            patient: true,
        };
        let cam = OrbitCamera::default_for(&placement);
        let f = cam.matrices([2.0; 3], &placement, 1.0, Projection::Perspective);
        let clip_from_world = f.clip_from_view * f.view_from_world;
        let left = clip_from_world.project_point3(DVec3::new(0.5, 0.0, 0.0));
        assert!(left.x > 0.1 && left.y.abs() < 1e-9, "{left}");
        let superior = clip_from_world.project_point3(DVec3::new(0.0, 0.0, 0.5));
        assert!(superior.y > 0.1 && superior.x.abs() < 1e-9, "{superior}");
        let e = f.eye_world.normalize();
        assert!((e - DVec3::NEG_Y).length() < 1e-9, "{e}");
    }

    /// Orthographic: depth does not change where a point lands; the view shows the height the
    /// perspective view shows at the centre (2·d·tan 15° at distance d = r / sin 15°, zoom 1),
    /// and zoom scales it.
    #[test]
    fn orthographic_rays_are_parallel_and_frame_the_centre_plane() {
        let cam = OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        };
        let extent = [2.0, 2.0, 2.0];
        let f = cam.matrices(extent, &Placement::default(), 1.0, Projection::Orthographic);
        let clip_from_world = f.clip_from_view * f.view_from_world;
        let near = clip_from_world.project_point3(DVec3::new(0.5, 0.25, 1.0));
        let far = clip_from_world.project_point3(DVec3::new(0.5, 0.25, -1.0));
        assert!((near.x - far.x).abs() < 1e-12 && (near.y - far.y).abs() < 1e-12);
        let radius = 3f64.sqrt();
        let half_fov = 15f64.to_radians();
        let half_height = radius / half_fov.sin() * half_fov.tan();
        assert!((near.x - 0.5 / half_height).abs() < 1e-9, "{near}");
        let zoomed = OrbitCamera { zoom: 2.0, ..cam }.matrices(
            extent,
            &Placement::default(),
            1.0,
            Projection::Orthographic,
        );
        let p = (zoomed.clip_from_view * zoomed.view_from_world)
            .project_point3(DVec3::new(0.5, 0.25, 1.0));
        assert!((p.x - 1.0 / half_height).abs() < 1e-9, "{p}");
        // The eye stays outside the bounding sphere.
        assert!(zoomed.eye_world.length() > radius);
    }
}
