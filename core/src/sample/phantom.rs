//! `sample:phantom`: a CT-like multi-material phantom, as u16 values 0..=4000.
//!
//! A torso-like "tissue" ellipsoid holds an "organ" ellipsoid wrapped in a thin "bone" shell,
//! three contrast-filled "vessels", two "air pockets" and a small dense "calcification". Each
//! boundary is blurred with a tanh profile ([`BLUR_WIDTH`] physical units), so the value ×
//! |∇| histogram shows each material as a blob at low gradient and each boundary as an arc
//! between two blobs; a small deterministic noise (±[`NOISE`]) gives the blobs some width.
//!
//! The spacing is anisotropic, [`SPACING`] = [1, 1, 2] (thick slices, as in CT), and the
//! shapes are defined in physical space, so they are round in world space but squashed in
//! voxel space. Positions are given in "phantom units" q: physical position over half the
//! x extent, so q spans [−1, 1] along x and y and [−2, 2] along z (see [`position`]).

use super::grid::fill_slices;
use crate::{Cancelled, Progress};

/// Voxel spacing: thick slices along z. Powers of two keep gradients exact (see `gradient`).
pub const SPACING: [f64; 3] = [1.0, 1.0, 2.0];

/// Background value.
pub const AIR: f64 = 20.0;
/// The torso ellipsoid.
pub const TISSUE: f64 = 1000.0;
/// The organ inside the bone shell.
pub const ORGAN: f64 = 1300.0;
/// The shell around the organ.
pub const BONE: f64 = 2600.0;
/// The three vessels.
pub const VESSEL: f64 = 1700.0;
/// The two air pockets.
pub const POCKET: f64 = 300.0;
/// The small dense sphere inside the organ.
pub const CALCIFICATION: f64 = 3800.0;
/// Largest value a voxel can hold.
pub const MAX_VALUE: f64 = 4000.0;
/// Amplitude of the uniform noise added to every voxel.
pub const NOISE: f64 = 12.0;
/// Width of the tanh boundary profile, in physical units (voxels along x).
pub const BLUR_WIDTH: f64 = 1.0;

/// A shape with a (near-)signed distance in phantom units: negative inside.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Sphere {
        centre: [f64; 3],
        radius: f64,
    },
    Ellipsoid {
        centre: [f64; 3],
        axes: [f64; 3],
    },
    Shell {
        centre: [f64; 3],
        axes: [f64; 3],
        thickness: f64,
    },
}

/// The organ ellipsoid, shared by the organ and its shell.
const ORGAN_CENTRE: [f64; 3] = [0.0, 0.0, 0.4];
const ORGAN_AXES: [f64; 3] = [0.55, 0.45, 0.9];

/// Shapes painted in order, each over the previous ones, with their material value.
const LAYERS: [(Shape, f64); 10] = [
    (
        Shape::Ellipsoid {
            centre: [0.0; 3],
            axes: [0.85, 0.65, 1.8],
        },
        TISSUE,
    ),
    (
        Shape::Ellipsoid {
            centre: ORGAN_CENTRE,
            axes: ORGAN_AXES,
        },
        ORGAN,
    ),
    (
        Shape::Shell {
            centre: ORGAN_CENTRE,
            axes: ORGAN_AXES,
            thickness: 0.08,
        },
        BONE,
    ),
    (
        Shape::Sphere {
            centre: [0.35, 0.0, -1.0],
            radius: 0.1,
        },
        VESSEL,
    ),
    (
        Shape::Sphere {
            centre: [-0.35, 0.0, -1.0],
            radius: 0.1,
        },
        VESSEL,
    ),
    (
        Shape::Sphere {
            centre: [0.0, 0.3, -1.0],
            radius: 0.1,
        },
        VESSEL,
    ),
    (
        Shape::Sphere {
            centre: [0.3, -0.1, -1.4],
            radius: 0.15,
        },
        POCKET,
    ),
    (
        Shape::Sphere {
            centre: [-0.3, -0.1, -1.4],
            radius: 0.15,
        },
        POCKET,
    ),
    (
        Shape::Sphere {
            centre: [0.15, 0.1, 0.6],
            radius: 0.1,
        },
        CALCIFICATION,
    ),
    // A second, smaller organ-valued sphere inside the tissue gives a tissue–organ arc that
    // no bone interrupts.
    (
        Shape::Sphere {
            centre: [0.0, -0.4, -0.3],
            radius: 0.12,
        },
        ORGAN,
    ),
];

/// Named centres of the shapes (phantom units), for tests and documentation.
pub const CENTRES: [(&str, [f64; 3], f64); 5] = [
    ("organ", ORGAN_CENTRE, ORGAN),
    ("vessel", [0.35, 0.0, -1.0], VESSEL),
    ("air pocket", [0.3, -0.1, -1.4], POCKET),
    ("calcification", [0.15, 0.1, 0.6], CALCIFICATION),
    ("tissue", [0.7, 0.0, 0.0], TISSUE),
];

impl Shape {
    /// The centre and a radius (in the max norm) outside which the shape is surely absent.
    fn bounds(&self) -> ([f64; 3], f64) {
        match *self {
            Self::Sphere { centre, radius } => (centre, radius),
            Self::Ellipsoid { centre, axes } => (centre, axes[0].max(axes[1]).max(axes[2])),
            Self::Shell {
                centre,
                axes,
                thickness,
            } => (centre, axes[0].max(axes[1]).max(axes[2]) + thickness),
        }
    }

    fn distance(&self, q: [f64; 3]) -> f64 {
        match *self {
            Self::Sphere { centre, radius } => length(sub(q, centre)) - radius,
            Self::Ellipsoid { centre, axes } => ellipsoid_distance(sub(q, centre), axes),
            Self::Shell {
                centre,
                axes,
                thickness,
            } => ellipsoid_distance(sub(q, centre), axes).abs() - thickness / 2.0,
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn length(p: [f64; 3]) -> f64 {
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

/// Approximate signed distance to an axis-aligned ellipsoid (Quílez's k0·(k0−1)/k1 bound,
/// exact on the axes and close elsewhere: good enough for a blur profile).
fn ellipsoid_distance(p: [f64; 3], axes: [f64; 3]) -> f64 {
    let k0 = length([p[0] / axes[0], p[1] / axes[1], p[2] / axes[2]]);
    let k1 = length([
        p[0] / (axes[0] * axes[0]),
        p[1] / (axes[1] * axes[1]),
        p[2] / (axes[2] * axes[2]),
    ]);
    if k1 == 0.0 {
        return -axes.iter().copied().fold(f64::INFINITY, f64::min);
    }
    k0 * (k0 - 1.0) / k1
}

/// Phantom units of voxel (x, y, z) in an `n`³ grid: the grid centre is the origin and one
/// unit is half the x extent between the first and last voxel centres.
pub fn position(x: usize, y: usize, z: usize, n: usize) -> [f64; 3] {
    let half = (n as f64 - 1.0) / 2.0;
    let unit = half.max(0.5);
    [
        (x as f64 - half) * SPACING[0] / unit,
        (y as f64 - half) * SPACING[1] / unit,
        (z as f64 - half) * SPACING[2] / unit,
    ]
}

/// The noise-free value at `q` (phantom units) when one phantom unit is `unit_physical`
/// physical units (sets how sharp the blurred boundaries are).
pub fn material(q: [f64; 3], unit_physical: f64) -> f64 {
    // Past 9 widths tanh is within 3·10⁻⁸ of ±1: skip it (most voxels) without a visible change.
    let cutoff = 9.0 * BLUR_WIDTH / unit_physical;
    let mut value = AIR;
    for (shape, material) in &LAYERS {
        // A cheap box test first: most voxels are far from most shapes.
        let (centre, radius) = shape.bounds();
        let reach = radius + cutoff;
        if (0..3).any(|a| (q[a] - centre[a]).abs() > reach) {
            continue;
        }
        let d = shape.distance(q);
        if d > cutoff {
            continue;
        }
        let occupancy = if d < -cutoff {
            1.0
        } else {
            0.5 * (1.0 - (d * unit_physical / BLUR_WIDTH).tanh())
        };
        value += (material - value) * occupancy;
    }
    value
}

/// Deterministic noise in [−1, 1) from the voxel coordinates (a `SplitMix64` finalizer).
pub fn noise(x: usize, y: usize, z: usize) -> f64 {
    let mut h = (x as u64) ^ ((y as u64) << 21) ^ ((z as u64) << 42);
    h = h.wrapping_add(0x9E37_79B9_7F4A_7C15);
    h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    h ^= h >> 31;
    // The top 53 bits as a fraction in [0, 1), then onto [−1, 1).
    (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

/// The stored value of voxel (x, y, z) in an `n`³ grid.
pub fn voxel(x: usize, y: usize, z: usize, n: usize) -> u16 {
    let unit = ((n as f64 - 1.0) / 2.0).max(0.5);
    let value = material(position(x, y, z, n), unit) + NOISE * noise(x, y, z);
    value.round().clamp(0.0, MAX_VALUE) as u16
}

/// The voxels of an `n`³ grid (x fastest).
pub fn voxels(n: usize, progress: &Progress) -> Result<Vec<u16>, Cancelled> {
    fill_slices(n, progress, |z, out| {
        for (y, row) in out.chunks_exact_mut(n).enumerate() {
            for (x, v) in row.iter_mut().enumerate() {
                *v = voxel(x, y, z, n);
            }
        }
    })
}
