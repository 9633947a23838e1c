//! Colour interpolation spaces: the `ColorSpace` values ParaView presets carry, and the colour
//! conversions they interpolate in.
//!
//! Everything here is a port of VTK, so that a ParaView preset looks the same in voltf:
//! - the conversions (`rgb_to_hsv`, `hsv_to_rgb`, `rgb_to_xyz`, `xyz_to_rgb`, `xyz_to_lab`,
//!   `lab_to_xyz`, `rgb_to_lab`, `lab_to_rgb`) follow `Common/Core/vtkMath.cxx`
//!   (`vtkMath::RGBToHSV` … `vtkMath::LabToRGB`): sRGB gamma curve, the rounded sRGB/XYZ
//!   matrices and the D65 white (0.9505, 1, 1.089) exactly as VTK writes them;
//! - the interpolation of one interval follows `vtkColorTransferFunction::GetTable` in
//!   `Rendering/Core/vtkColorTransferFunction.cxx` on its linear path (sharpness below 0.01,
//!   which is all our colour nodes have): RGB and CIELAB component-wise, HSV with `HSVWrap` on
//!   ([`ColorSpace::Hsv`]) or off ([`ColorSpace::HsvLinear`], what ParaView's lookup tables
//!   use), and Moreland's diverging interpolation in Msh
//!   (`vtkColorTransferFunctionInterpolateDiverging` and its helpers in the same file, as VTK
//!   9.7 writes them: the hue moves by `vtkColorTransferFunctionSignedAngleDiff`, quirk
//!   included, see `signed_angle_diff`).
//!
//! As in VTK, node colours are taken to be sRGB-encoded for the Lab and Diverging spaces (that is
//! what the gamma curve in `RGBToXYZ` assumes); RGB and HSV interpolate the stored numbers.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// The space in which colours are interpolated between two colour nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorSpace {
    /// Straight linear interpolation of r, g, b.
    #[default]
    Rgb,
    /// CIELAB (via XYZ, D65 white, as `vtkMath::RGBToLab`).
    Lab,
    /// Moreland's diverging interpolation in Msh space.
    Diverging,
    /// HSV, hue taking the shorter way round (`vtkColorTransferFunction`'s class default,
    /// `HSVWrap` on).
    Hsv,
    /// HSV, hue interpolated straight between the two hues in [0, 1], never across red
    /// (`HSVWrap` off: ParaView's lookup tables, so "Blue to Red Rainbow" passes through cyan,
    /// green and yellow).
    #[serde(rename = "hsv_linear")]
    HsvLinear,
}

impl ColorSpace {
    /// Every space, in the order the UI lists them.
    pub const ALL: [Self; 5] = [
        Self::Rgb,
        Self::HsvLinear,
        Self::Hsv,
        Self::Lab,
        Self::Diverging,
    ];

    /// The space's name in the UI.
    pub fn label(self) -> &'static str {
        match self {
            Self::Rgb => "RGB",
            Self::Lab => "Lab",
            Self::Diverging => "Diverging",
            Self::Hsv => "HSV (short way)",
            Self::HsvLinear => "HSV (no wrap)",
        }
    }

    /// The colour a fraction `s` ∈ [0, 1] of the way from `rgb1` to `rgb2`, interpolated in this
    /// space. For many evaluations of the same interval, [`ColorSpace::segment`] converts the
    /// end points once.
    pub fn interpolate(self, rgb1: [f64; 3], rgb2: [f64; 3], s: f64) -> [f64; 3] {
        self.segment(rgb1, rgb2).at(s)
    }

    /// The interval from `rgb1` to `rgb2` with its end points converted to this space, ready for
    /// repeated [`ColorSegment::at`] calls (a LUT evaluates every texel of an interval).
    pub fn segment(self, rgb1: [f64; 3], rgb2: [f64; 3]) -> ColorSegment {
        let kind = match self {
            Self::Rgb => Segment::Rgb(rgb1, rgb2),
            Self::Hsv => {
                let mut hsv1 = rgb_to_hsv(rgb1);
                let mut hsv2 = rgb_to_hsv(rgb2);
                // `HSVWrap`: take the hue the short way round the circle by moving the larger hue
                // down one turn (vtkColorTransferFunction::GetTable, VTK_CTF_HSV branch).
                if hsv1[0] - hsv2[0] > 0.5 || hsv2[0] - hsv1[0] > 0.5 {
                    if hsv1[0] > hsv2[0] {
                        hsv1[0] -= 1.0;
                    } else {
                        hsv2[0] -= 1.0;
                    }
                }
                Segment::Hsv(hsv1, hsv2)
            }
            Self::HsvLinear => Segment::Hsv(rgb_to_hsv(rgb1), rgb_to_hsv(rgb2)),
            Self::Lab => Segment::Lab(rgb_to_lab(rgb1), rgb_to_lab(rgb2)),
            Self::Diverging => Segment::Diverging(Diverging::new(rgb1, rgb2)),
        };
        ColorSegment { kind }
    }
}

/// One colour interval with its end points already converted to the interpolation space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorSegment {
    kind: Segment,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Segment {
    Rgb([f64; 3], [f64; 3]),
    /// HSV end points, hue already wrapped (one of them may be negative).
    Hsv([f64; 3], [f64; 3]),
    Lab([f64; 3], [f64; 3]),
    Diverging(Diverging),
}

impl ColorSegment {
    /// The colour at fraction `s` ∈ [0, 1] of the interval.
    pub fn at(&self, s: f64) -> [f64; 3] {
        match &self.kind {
            Segment::Rgb(a, b) => lerp3(*a, *b, s),
            Segment::Hsv(a, b) => {
                let mut hsv = lerp3(*a, *b, s);
                if hsv[0] < 0.0 {
                    hsv[0] += 1.0;
                }
                hsv_to_rgb(hsv)
            }
            Segment::Lab(a, b) => lab_to_rgb(lerp3(*a, *b, s)),
            Segment::Diverging(d) => d.at(s),
        }
    }
}

/// `(1 − s)·a + s·b` per component, in VTK's form (so that s = 0 and s = 1 give the end points
/// exactly).
fn lerp3(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [
        (1.0 - s) * a[0] + s * b[0],
        (1.0 - s) * a[1] + s * b[1],
        (1.0 - s) * a[2] + s * b[2],
    ]
}

// ---------------------------------------------------------------------------------------------
// Moreland's diverging interpolation.

/// A diverging interval in Msh, prepared as `vtkColorTransferFunctionInterpolateDiverging`
/// would prepare it for each `s`: the end points and their adjusted hues depend on `s` only
/// through which half of the interval it falls in (when a white midpoint is inserted), so both
/// halves are computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Diverging {
    /// Msh end points used for s < 0.5 (with white inserted: the first colour → white).
    low: [[f64; 3]; 2],
    /// Msh end points used for s ≥ 0.5 (with white inserted: white → the second colour).
    high: [[f64; 3]; 2],
    /// Whether the white midpoint was inserted, so that `s` is rescaled to each half.
    white_midpoint: bool,
}

impl Diverging {
    fn new(rgb1: [f64; 3], rgb2: [f64; 3]) -> Self {
        let msh1 = lab_to_msh(rgb_to_lab(rgb1));
        let msh2 = lab_to_msh(rgb_to_lab(rgb2));
        // If the end points are distinct saturated colours, VTK places white between them by
        // making one end white and rescaling s to the half it falls in.
        let white_midpoint = msh1[1] > 0.05
            && msh2[1] > 0.05
            && signed_angle_diff(msh1[2], msh2[2]).abs() > 0.33 * PI;
        if white_midpoint {
            let m_mid = msh1[0].max(msh2[0]).max(88.0);
            let white = [m_mid, 0.0, 0.0];
            Self {
                low: adjust_hues(msh1, white),
                high: adjust_hues(white, msh2),
                white_midpoint,
            }
        } else {
            let pair = adjust_hues(msh1, msh2);
            Self {
                low: pair,
                high: pair,
                white_midpoint,
            }
        }
    }

    fn at(&self, s: f64) -> [f64; 3] {
        let (pair, s) = if s < 0.5 {
            (&self.low, if self.white_midpoint { 2.0 * s } else { s })
        } else {
            (
                &self.high,
                if self.white_midpoint {
                    2.0 * s - 1.0
                } else {
                    s
                },
            )
        };
        let [a, b] = pair;
        let msh = [
            (1.0 - s) * a[0] + s * b[0],
            (1.0 - s) * a[1] + s * b[1],
            a[2] + s * signed_angle_diff(b[2], a[2]),
        ];
        lab_to_rgb(msh_to_lab(msh))
    }
}

/// If exactly one end has no saturation its hue is meaningless; give it one that makes the
/// interpolation sensible (the two `AdjustHue` calls in
/// `vtkColorTransferFunctionInterpolateDiverging`).
fn adjust_hues(mut msh1: [f64; 3], mut msh2: [f64; 3]) -> [[f64; 3]; 2] {
    if msh1[1] < 0.05 && msh2[1] > 0.05 {
        msh1[2] = adjust_hue(msh2, msh1[0]);
    } else if msh2[1] < 0.05 && msh1[1] > 0.05 {
        msh2[2] = adjust_hue(msh1, msh2[0]);
    }
    [msh1, msh2]
}

/// `a1 − a2` brought into [−π, π] as `vtkColorTransferFunctionSignedAngleDiff` (VTK 9.7) does:
/// a difference in (π, 2π) becomes `2π − d` — positive, where the true signed difference is
/// `d − 2π`. So from a hue just below +π to one just above −π (a teal that crosses Lab's −a
/// axis, as in "Viridis (matplotlib)") the hue moves the short distance but in the mirrored
/// direction, and the interval does not end exactly on its second colour. ParaView shows this;
/// so does voltf.
fn signed_angle_diff(a1: f64, a2: f64) -> f64 {
    let mut adiff = a1 - a2;
    if adiff >= 0.0 {
        while adiff >= 2.0 * PI {
            adiff -= 2.0 * PI;
        }
        if adiff > PI {
            adiff = 2.0 * PI - adiff;
        }
    } else {
        while adiff <= -2.0 * PI {
            adiff += 2.0 * PI;
        }
        if adiff < -PI {
            adiff += 2.0 * PI;
        }
    }
    adiff
}

/// A hue for the unsaturated end (magnitude `unsat_m`) of an interval from the saturated colour
/// `msh` (`vtkColorTransferFunctionAdjustHue`): the hue spins so that the perceptual change
/// along the interpolation stays close to constant.
fn adjust_hue(msh: [f64; 3], unsat_m: f64) -> f64 {
    if msh[0] >= unsat_m - 0.1 {
        // The best we can do is hold the hue constant.
        msh[2]
    } else {
        let hue_spin =
            msh[1] * (unsat_m * unsat_m - msh[0] * msh[0]).sqrt() / (msh[0] * msh[1].sin());
        // Spin the hue away from 0 except in purple hues.
        if msh[2] > -0.3 * PI {
            msh[2] + hue_spin
        } else {
            msh[2] - hue_spin
        }
    }
}

/// CIELAB → Msh, the polar form of Lab used for diverging maps
/// (`vtkColorTransferFunctionLabToMsh`).
pub fn lab_to_msh(lab: [f64; 3]) -> [f64; 3] {
    let [l, a, b] = lab;
    let m = (l * l + a * a + b * b).sqrt();
    let s = if m > 0.001 { (l / m).acos() } else { 0.0 };
    let h = if s > 0.001 { b.atan2(a) } else { 0.0 };
    [m, s, h]
}

/// Msh → CIELAB (`vtkColorTransferFunctionMshToLab`).
pub fn msh_to_lab(msh: [f64; 3]) -> [f64; 3] {
    let [m, s, h] = msh;
    [m * s.cos(), m * s.sin() * h.cos(), m * s.sin() * h.sin()]
}

// ---------------------------------------------------------------------------------------------
// vtkMath conversions.

/// RGB → HSV, all in [0, 1] (`vtkMath::RGBToHSV`; grey gives hue 0 and saturation 0).
#[expect(
    clippy::float_cmp,
    reason = "VTK picks the hue sector by exact equality with the max"
)]
pub fn rgb_to_hsv(rgb: [f64; 3]) -> [f64; 3] {
    let [r, g, b] = rgb;
    let one_third = 1.0 / 3.0;
    let one_sixth = 1.0 / 6.0;
    let two_third = 2.0 / 3.0;
    // VTK's max/min search, `else if` included (it is correct because cmin starts at r).
    let mut cmax = r;
    let mut cmin = r;
    if g > cmax {
        cmax = g;
    } else if g < cmin {
        cmin = g;
    }
    if b > cmax {
        cmax = b;
    } else if b < cmin {
        cmin = b;
    }
    let v = cmax;
    let s = if v > 0.0 { (cmax - cmin) / cmax } else { 0.0 };
    let h = if s > 0.0 {
        let mut h = if r == cmax {
            one_sixth * (g - b) / (cmax - cmin)
        } else if g == cmax {
            one_third + one_sixth * (b - r) / (cmax - cmin)
        } else {
            two_third + one_sixth * (r - g) / (cmax - cmin)
        };
        if h < 0.0 {
            h += 1.0;
        }
        h
    } else {
        0.0
    };
    [h, s, v]
}

/// HSV → RGB, all in [0, 1] (`vtkMath::HSVToRGB`).
pub fn hsv_to_rgb(hsv: [f64; 3]) -> [f64; 3] {
    let [h, s, v] = hsv;
    let one_third = 1.0 / 3.0;
    let one_sixth = 1.0 / 6.0;
    let two_third = 2.0 / 3.0;
    let five_sixth = 5.0 / 6.0;
    let (r, g, b) = if h > one_sixth && h <= one_third {
        // green/red
        ((one_third - h) / one_sixth, 1.0, 0.0)
    } else if h > one_third && h <= 0.5 {
        // green/blue
        (0.0, 1.0, (h - one_third) / one_sixth)
    } else if h > 0.5 && h <= two_third {
        // blue/green
        (0.0, (two_third - h) / one_sixth, 1.0)
    } else if h > two_third && h <= five_sixth {
        // blue/red
        ((h - two_third) / one_sixth, 0.0, 1.0)
    } else if h > five_sixth && h <= 1.0 {
        // red/blue
        (1.0, 0.0, (1.0 - h) / one_sixth)
    } else {
        // red/green
        (1.0, h / one_sixth, 0.0)
    };
    [
        (s * r + (1.0 - s)) * v,
        (s * g + (1.0 - s)) * v,
        (s * b + (1.0 - s)) * v,
    ]
}

/// The D65 reference white VTK uses (observer 2°), as `ref_X`, `ref_Y`, `ref_Z` in vtkMath.
const REF_WHITE: [f64; 3] = [0.9505, 1.000, 1.089];

/// sRGB-encoded RGB → CIE XYZ (`vtkMath::RGBToXYZ`: the sRGB gamma curve, then VTK's rounded
/// matrix).
pub fn rgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    let lin = |c: f64| {
        if c > 0.04045 {
            ((c + 0.055) / 1.055).powf(2.4)
        } else {
            c / 12.92
        }
    };
    let [r, g, b] = rgb.map(lin);
    [
        r * 0.4124 + g * 0.3576 + b * 0.1805,
        r * 0.2126 + g * 0.7152 + b * 0.0722,
        r * 0.0193 + g * 0.1192 + b * 0.9505,
    ]
}

/// CIE XYZ → sRGB-encoded RGB (`vtkMath::XYZToRGB`), brought into gamut as VTK does: divided by
/// the largest component when that exceeds 1, then negatives set to 0.
pub fn xyz_to_rgb(xyz: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = xyz;
    let enc = |c: f64| {
        if c > 0.003_130_8 {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        } else {
            12.92 * c
        }
    };
    let mut r = enc(x * 3.2406 + y * -1.5372 + z * -0.4986);
    let mut g = enc(x * -0.9689 + y * 1.8758 + z * 0.0415);
    let mut b = enc(x * 0.0557 + y * -0.2040 + z * 1.0570);
    let max = r.max(g).max(b);
    if max > 1.0 {
        r /= max;
        g /= max;
        b /= max;
    }
    [r.max(0.0), g.max(0.0), b.max(0.0)]
}

/// CIE XYZ → CIELAB relative to VTK's D65 white (`vtkMath::XYZToLab`).
pub fn xyz_to_lab(xyz: [f64; 3]) -> [f64; 3] {
    let f = |v: f64| {
        if v > 0.008_856 {
            v.powf(1.0 / 3.0)
        } else {
            7.787 * v + 16.0 / 116.0
        }
    };
    let fx = f(xyz[0] / REF_WHITE[0]);
    let fy = f(xyz[1] / REF_WHITE[1]);
    let fz = f(xyz[2] / REF_WHITE[2]);
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// CIELAB → CIE XYZ relative to VTK's D65 white (`vtkMath::LabToXYZ`).
pub fn lab_to_xyz(lab: [f64; 3]) -> [f64; 3] {
    let [l, a, b] = lab;
    let f_inv = |v: f64| {
        let cube = v.powf(3.0);
        if cube > 0.008_856 {
            cube
        } else {
            (v - 16.0 / 116.0) / 7.787
        }
    };
    let var_y = (l + 16.0) / 116.0;
    let var_x = a / 500.0 + var_y;
    let var_z = var_y - b / 200.0;
    [
        REF_WHITE[0] * f_inv(var_x),
        REF_WHITE[1] * f_inv(var_y),
        REF_WHITE[2] * f_inv(var_z),
    ]
}

/// sRGB-encoded RGB → CIELAB (`vtkMath::RGBToLab`). Pure red gives
/// (53.233, 80.105, 67.223) with VTK's constants (textbook D65: 53.24, 80.09, 67.20).
pub fn rgb_to_lab(rgb: [f64; 3]) -> [f64; 3] {
    xyz_to_lab(rgb_to_xyz(rgb))
}

/// CIELAB → sRGB-encoded RGB, brought into gamut (`vtkMath::LabToRGB`).
pub fn lab_to_rgb(lab: [f64; 3]) -> [f64; 3] {
    xyz_to_rgb(lab_to_xyz(lab))
}
