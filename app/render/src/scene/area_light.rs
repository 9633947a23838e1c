//! The path tracer's area light in the world: a disc placed from the preset's camera-relative
//! direction, size and distance ([`AreaLight`]), its radiance set so that a white Lambertian
//! surface at the centre facing it shows the preset's intensity.

use glam::DVec3;
use voltf_core::preset::AreaLight;

use crate::scene::camera::FrameMatrices;

/// The disc in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedAreaLight {
    /// The disc's centre.
    pub position_world: DVec3,
    /// The disc's unit normal, facing the volume's centre (the side that emits).
    pub normal_world: DVec3,
    /// The disc's radius, world units.
    pub radius_world: f64,
    /// Its radiance, linear RGB.
    pub radiance: [f64; 3],
}

/// `light` for the frame `frame` of a box of `extent_world` centred at the origin.
pub fn place(light: &AreaLight, frame: &FrameMatrices, extent_world: [f64; 3]) -> PlacedAreaLight {
    let world_from_view = frame.view_from_world.inverse();
    let back = world_from_view
        .transform_vector3(DVec3::Z)
        .normalize_or_zero();
    let right = world_from_view
        .transform_vector3(DVec3::X)
        .normalize_or_zero();
    let up = world_from_view
        .transform_vector3(DVec3::Y)
        .normalize_or_zero();
    let (az, el) = (
        light.azimuth_deg.to_radians(),
        light.elevation_deg.to_radians(),
    );
    let towards_light =
        (el.cos() * (az.cos() * back + az.sin() * right) + el.sin() * up).normalize_or_zero();
    let bounding_radius = 0.5 * DVec3::from_array(extent_world).length();
    let distance = light.distance * bounding_radius;
    let half_angle = 0.5 * light.size_deg.to_radians();
    // A disc of half-angle α seen from the centre gives irradiance π L sin²α there, and a
    // white Lambertian surface reflects E / π: L = intensity / sin²α shows the intensity.
    let scale = light.intensity / half_angle.sin().powi(2);
    PlacedAreaLight {
        position_world: towards_light * distance,
        normal_world: -towards_light,
        radius_world: distance * half_angle.tan(),
        radiance: light.rgb.map(|c| c * scale),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::camera::OrbitCamera;
    use crate::scene::placement::Placement;
    use voltf_core::preset::Projection;

    fn frame(azimuth_deg: f64) -> FrameMatrices {
        let camera = OrbitCamera {
            azimuth_deg,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        };
        camera.matrices(
            [2.0; 3],
            &Placement::default(),
            1.0,
            Projection::Perspective,
        )
    }

    #[test]
    fn the_light_stands_where_its_angles_say_seen_from_the_camera() {
        let light = AreaLight {
            azimuth_deg: 90.0,
            elevation_deg: 0.0,
            distance: 2.0,
            size_deg: 90.0,
            intensity: 0.5,
            ..AreaLight::default()
        };
        let placed = place(&light, &frame(0.0), [2.0; 3]);
        // The camera at azimuth 0 looks along −z from +z, its right is +x.
        let radius = 3f64.sqrt();
        assert!((placed.position_world - DVec3::new(2.0 * radius, 0.0, 0.0)).length() < 1e-9);
        assert!((placed.normal_world + DVec3::X).length() < 1e-9);
        assert!(
            (placed.radius_world - 2.0 * radius).abs() < 1e-9,
            "tan 45° = 1"
        );
        // sin² 45° = ½.
        assert!(placed.radiance.iter().all(|c| (c - 1.0).abs() < 1e-9));
        // Orbiting the camera a quarter turn carries the light with it.
        let turned = place(&light, &frame(90.0), [2.0; 3]);
        assert!(turned.position_world.dot(placed.position_world).abs() < 1e-9);
        let above = place(
            &AreaLight {
                elevation_deg: 90.0,
                ..light
            },
            &frame(30.0),
            [2.0; 3],
        );
        assert!(above.normal_world.dot(DVec3::NEG_Y) > 1.0 - 1e-9);
    }
}
