//! How the volume's box is turned in the scene the camera orbits, and the named anatomical
//! views.
//!
//! *World* space (the shaders'): the volume's box centred at the origin, axes along the
//! volume's, extents dims × spacing. *Scene* space: where the camera orbits, y up, the default
//! eye on +z. A volume without a patient frame enters the scene unturned (scene = world, as for
//! every simulation or microscopy volume). A patient volume ([`voltf_core::PatientFrame`]) is
//! placed in RAS by its direction cosines (3D Slicer's convention) and RAS is turned so that
//! superior is up (+y), anterior faces the default eye (+z) and the patient's left is on the
//! screen's right (+x): the default view is Slicer's anterior view, head up. A file whose axes
//! form a left-handed frame in RAS turns into a reflection here, so a volume stored with a
//! flipped axis is shown the right way round. The origin only moves the box, and the orbit's
//! centre is the box's centre, so it does not change the picture.
//!
//! Sheared direction cosines (a tilted CT gantry) are made orthogonal (Gram–Schmidt from the x
//! axis): the box stays a box.

use glam::{DMat3, DVec3};
use voltf_core::Volume;

/// `scene_from_ras`: RAS's R, A and S axes go to scene −x, +z and +y.
const SCENE_FROM_RAS: DMat3 = DMat3::from_cols(DVec3::NEG_X, DVec3::Z, DVec3::Y);

/// The volume's turn into the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// `scene_from_world`: orthogonal (determinant ±1).
    pub scene_from_world: DMat3,
    /// Whether the volume is placed in the patient frame (named views and R/A/S labels apply).
    pub patient: bool,
}

impl Default for Placement {
    fn default() -> Self {
        Self {
            scene_from_world: DMat3::IDENTITY,
            patient: false,
        }
    }
}

impl Placement {
    /// The placement of `volume`: patient placement when its file names a patient frame and
    /// gives usable directions, else unturned.
    pub fn of(volume: &Volume) -> Self {
        let Some(ras) = volume
            .orientation()
            .and_then(voltf_core::Orientation::in_ras)
        else {
            return Self::default();
        };
        let Some(ras_from_world) = orthogonal(ras.directions.map(DVec3::from_array)) else {
            return Self::default();
        };
        Self {
            scene_from_world: SCENE_FROM_RAS * ras_from_world,
            patient: true,
        }
    }

    /// `world_from_scene` (the transpose: the turn is orthogonal).
    pub fn world_from_scene(&self) -> DMat3 {
        self.scene_from_world.transpose()
    }

    /// The marker's axes: for a patient volume the scene directions of R, A and S, else those
    /// of the volume's x, y and z axes, with their labels (positive end, negative end).
    pub fn marker_axes(&self) -> [(DVec3, &'static str, &'static str); 3] {
        if self.patient {
            [
                (SCENE_FROM_RAS.x_axis, "R", "L"),
                (SCENE_FROM_RAS.y_axis, "A", "P"),
                (SCENE_FROM_RAS.z_axis, "S", "I"),
            ]
        } else {
            let m = self.scene_from_world;
            [
                (m.x_axis, "x", ""),
                (m.y_axis, "y", ""),
                (m.z_axis, "z", ""),
            ]
        }
    }
}

/// The columns `directions` made orthonormal (Gram–Schmidt, keeping the handedness), or `None`
/// when they are degenerate.
fn orthogonal(directions: [DVec3; 3]) -> Option<DMat3> {
    let [x, y, z] = directions;
    let a = x.try_normalize()?;
    let b = (y - y.dot(a) * a).try_normalize()?;
    let c = a.cross(b);
    let handedness = z.dot(c);
    if !handedness.is_finite() || handedness.abs() < 1e-6 {
        return None;
    }
    Some(DMat3::from_cols(a, b, c * handedness.signum()))
}

/// A view named by the side of the patient the eye looks from (3D Slicer's view buttons).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnatomicalView {
    /// From the front, head up.
    Anterior,
    /// From behind, head up.
    Posterior,
    /// From the patient's left, head up.
    Left,
    /// From the patient's right, head up.
    Right,
    /// From above, anterior up.
    Superior,
    /// From below, anterior up.
    Inferior,
}

impl AnatomicalView {
    /// All six, in the order of the view buttons.
    pub const ALL: [Self; 6] = [
        Self::Anterior,
        Self::Posterior,
        Self::Left,
        Self::Right,
        Self::Superior,
        Self::Inferior,
    ];

    /// The letter of the view (A, P, L, R, S, I).
    pub fn letter(self) -> &'static str {
        match self {
            Self::Anterior => "A",
            Self::Posterior => "P",
            Self::Left => "L",
            Self::Right => "R",
            Self::Superior => "S",
            Self::Inferior => "I",
        }
    }

    /// The view of a letter (either case).
    pub fn from_letter(text: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|v| v.letter().eq_ignore_ascii_case(text.trim()))
    }

    /// The orbit camera's azimuth and elevation (degrees) of this view in scene space.
    pub fn angles_deg(self) -> [f64; 2] {
        match self {
            Self::Anterior => [0.0, 0.0],
            Self::Posterior => [180.0, 0.0],
            Self::Left => [90.0, 0.0],
            Self::Right => [-90.0, 0.0],
            Self::Superior => [0.0, 90.0],
            Self::Inferior => [0.0, -90.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use voltf_core::{Orientation, PatientFrame, VoxelData};

    fn volume(directions: [[f64; 3]; 3], frame: Option<PatientFrame>) -> Volume {
        Volume::new("v", [2, 2, 2], [1.0; 3], VoxelData::U8(vec![0; 8]))
            .unwrap_or_else(|e| panic!("{e}"))
            .with_orientation(Orientation {
                origin: [5.0, 6.0, 7.0],
                directions,
                frame,
            })
    }

    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    /// Hand-derived: an LPS volume with identity directions has x towards the patient's left,
    /// which the scene puts on the screen's right (+x); y posterior goes to −z, z superior up.
    #[test]
    fn an_lps_volume_faces_the_default_eye_head_up() {
        let p = Placement::of(&volume(IDENTITY, Some(PatientFrame::Lps)));
        assert!(p.patient);
        let m = p.scene_from_world;
        assert!((m * DVec3::X - DVec3::X).length() < 1e-12, "{m}");
        assert!((m * DVec3::Y - DVec3::NEG_Z).length() < 1e-12, "{m}");
        assert!((m * DVec3::Z - DVec3::Y).length() < 1e-12, "{m}");
        assert!((m.determinant() - 1.0).abs() < 1e-12);
    }

    /// A flipped axis (RAS identity but z stored inferior-first) is a reflection, so the head
    /// is still up.
    #[test]
    fn a_flipped_axis_is_a_reflection_not_a_mirror_image() {
        let flipped = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
        let p = Placement::of(&volume(flipped, Some(PatientFrame::Ras)));
        let m = p.scene_from_world;
        assert!((m * DVec3::Z - DVec3::NEG_Y).length() < 1e-12, "{m}");
        assert!((m.determinant() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn volumes_without_a_patient_frame_are_unturned() {
        assert_eq!(Placement::of(&volume(IDENTITY, None)), Placement::default());
        let degenerate = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(!Placement::of(&volume(degenerate, Some(PatientFrame::Ras))).patient);
    }

    #[test]
    fn sheared_directions_become_orthogonal_with_their_handedness() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let sheared = [[1.0, 0.0, 0.0], [s, s, 0.0], [0.0, 0.0, -1.0]];
        let m = orthogonal(sheared.map(DVec3::from_array)).unwrap_or(DMat3::ZERO);
        assert!((m.transpose() * m - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-12));
        assert!((m.determinant() + 1.0).abs() < 1e-12);
        assert!((m.y_axis - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn view_letters_round_trip() {
        for v in AnatomicalView::ALL {
            assert_eq!(AnatomicalView::from_letter(v.letter()), Some(v));
        }
        assert_eq!(
            AnatomicalView::from_letter("s"),
            Some(AnatomicalView::Superior)
        );
        assert_eq!(AnatomicalView::from_letter("X"), None);
    }
}
