//! Where a volume sits in space: origin, axis directions and, for medical files, the patient
//! frame those are written in.
//!
//! Files state their placement in their own frame: DICOM, ITK's MetaImage and most NRRD files
//! in LPS (+x towards the patient's left, +y posterior, +z superior), NIfTI in RAS (+x right,
//! +y anterior, +z superior). The volume keeps the numbers as the file wrote them and names the
//! frame; [`Orientation::in_ras`] converts to RAS, the one patient frame voxel placement uses
//! (3D Slicer's convention).

/// A patient coordinate system (the NRRD `space` names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatientFrame {
    /// +x right, +y anterior, +z superior (NIfTI, 3D Slicer).
    Ras,
    /// +x left, +y posterior, +z superior (DICOM, ITK, most NRRD files).
    Lps,
    /// +x left, +y anterior, +z superior (NRRD `left-anterior-superior`).
    Las,
}

impl PatientFrame {
    /// The frame of a NRRD `space` value (`right-anterior-superior`, `RAS`, …); `None` for the
    /// frames without anatomical meaning (`scanner-xyz`, `3D-right-handed`, …).
    pub fn from_nrrd_space(value: &str) -> Option<Self> {
        match value.trim().to_ascii_lowercase().as_str() {
            "right-anterior-superior" | "ras" => Some(Self::Ras),
            "left-posterior-superior" | "lps" => Some(Self::Lps),
            "left-anterior-superior" | "las" => Some(Self::Las),
            _ => None,
        }
    }

    /// The NRRD `space` value of this frame.
    pub fn nrrd_space(self) -> &'static str {
        match self {
            Self::Ras => "right-anterior-superior",
            Self::Lps => "left-posterior-superior",
            Self::Las => "left-anterior-superior",
        }
    }

    /// Per axis, the sign that turns a coordinate of this frame into RAS.
    pub fn to_ras_signs(self) -> [f64; 3] {
        match self {
            Self::Ras => [1.0, 1.0, 1.0],
            Self::Lps => [-1.0, -1.0, 1.0],
            Self::Las => [-1.0, 1.0, 1.0],
        }
    }
}

/// Where a volume sits in world (patient / scanner) space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation {
    /// World position of the centre of voxel (0, 0, 0), in `frame`'s coordinates.
    pub origin: [f64; 3],
    /// Unit direction of the volume's x, y and z axes in world space (`directions[axis]`).
    pub directions: [[f64; 3]; 3],
    /// The patient frame `origin` and `directions` are written in; `None` when the file names
    /// none (a scanner or simulation frame without anatomical meaning).
    pub frame: Option<PatientFrame>,
}

impl Default for Orientation {
    fn default() -> Self {
        Self {
            origin: [0.0; 3],
            directions: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            frame: None,
        }
    }
}

impl Orientation {
    /// The same placement in RAS, or `None` without a patient frame.
    pub fn in_ras(&self) -> Option<Self> {
        let signs = self.frame?.to_ras_signs();
        let flip = |v: [f64; 3]| [v[0] * signs[0], v[1] * signs[1], v[2] * signs[2]];
        Some(Self {
            origin: flip(self.origin),
            directions: self.directions.map(flip),
            frame: Some(PatientFrame::Ras),
        })
    }

    /// The patient side each volume axis runs towards (the letter of its direction's largest
    /// RAS component: R/L, A/P, S/I), as nibabel's `aff2axcodes` names it; `None` without a
    /// patient frame.
    pub fn axis_codes(&self) -> Option<[char; 3]> {
        let ras = self.in_ras()?;
        Some(ras.directions.map(|d| {
            let axis = (0..3)
                .max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()))
                .unwrap_or(0);
            let [positive, negative] = [['R', 'L'], ['A', 'P'], ['S', 'I']][axis];
            if d[axis] >= 0.0 { positive } else { negative }
        }))
    }
}

impl PatientFrame {
    /// The frame's short name (RAS, LPS, LAS).
    pub fn short_name(self) -> &'static str {
        match self {
            Self::Ras => "RAS",
            Self::Lps => "LPS",
            Self::Las => "LAS",
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp, reason = "sign flips are exact")]
mod tests {
    use super::*;

    /// Hand-derived: the DICOM point (10, 20, 30) in LPS is (−10, −20, 30) in RAS, and an LPS
    /// +x axis (towards the left) is RAS −x.
    #[test]
    fn lps_and_las_convert_to_ras_by_flipping_axes() {
        let lps = Orientation {
            origin: [10.0, 20.0, 30.0],
            frame: Some(PatientFrame::Lps),
            ..Orientation::default()
        };
        let ras = lps.in_ras().unwrap_or_default();
        assert_eq!(ras.origin, [-10.0, -20.0, 30.0]);
        assert_eq!(ras.directions[0], [-1.0, 0.0, 0.0]);
        assert_eq!(ras.directions[1], [0.0, -1.0, 0.0]);
        assert_eq!(ras.directions[2], [0.0, 0.0, 1.0]);
        let las = Orientation {
            frame: Some(PatientFrame::Las),
            ..lps
        };
        assert_eq!(las.in_ras().unwrap_or_default().origin, [-10.0, 20.0, 30.0]);
        assert_eq!(Orientation::default().in_ras(), None);
    }

    /// Hand-derived: LPS identity axes run towards L, P, S; a NIfTI axis along −S towards I.
    #[test]
    fn axis_codes_name_the_side_each_axis_runs_towards() {
        let lps = Orientation {
            frame: Some(PatientFrame::Lps),
            ..Orientation::default()
        };
        assert_eq!(lps.axis_codes(), Some(['L', 'P', 'S']));
        let lia = Orientation {
            directions: [[-1.0, 0.0, 0.0], [0.0, 0.1, -0.9], [0.0, 1.0, 0.0]],
            frame: Some(PatientFrame::Ras),
            ..Orientation::default()
        };
        assert_eq!(lia.axis_codes(), Some(['L', 'I', 'A']));
        assert_eq!(Orientation::default().axis_codes(), None);
    }

    #[test]
    fn nrrd_space_names_round_trip() {
        for frame in [PatientFrame::Ras, PatientFrame::Lps, PatientFrame::Las] {
            assert_eq!(
                PatientFrame::from_nrrd_space(frame.nrrd_space()),
                Some(frame)
            );
        }
        assert_eq!(
            PatientFrame::from_nrrd_space("LPS"),
            Some(PatientFrame::Lps)
        );
        assert_eq!(PatientFrame::from_nrrd_space("scanner-xyz"), None);
    }
}
