//! `sample:hydrogen`: the probability density |ψ|² of a hydrogen `3d_z²` orbital, as u8.
//!
//! ψ₃₂₀ ∝ r² e^(−r/3) (3cos²θ − 1) = e^(−r/3) (3z² − r²) in Bohr radii, so
//! |ψ|² ∝ e^(−2r/3) (3z² − r²)²: two lobes along z, a torus around the equator, and two nodal
//! cones (cos²θ = 1/3) where the density is exactly zero. The grid spans [−24, 24]³ Bohr radii,
//! both ends included, with a spacing of 1 per voxel.
//!
//! The density spans many decades, so it is stored on a log scale:
//! `255 · (1 + log10(ρ/ρ_max) / 5)`, rounded and clamped to 0..=255: 255 at the densest point
//! (r = 6 on the z axis), 0 on the nodal surfaces and where ρ < 10⁻⁵ `ρ_max`.

use super::grid::{fill_slices, unit_coordinate};
use crate::{Cancelled, Progress};

/// Voxel spacing (isotropic, 1 per voxel).
pub const SPACING: [f64; 3] = [1.0; 3];

/// Half the grid's extent, in Bohr radii.
pub const HALF_EXTENT_BOHR: f64 = 24.0;

/// Decades of density the u8 log scale shows below the maximum.
pub const DECADES: f64 = 5.0;

/// Unnormalized density e^(−2r/3) (3z² − r²)² at a point in Bohr radii.
pub fn density(x_bohr: f64, y_bohr: f64, z_bohr: f64) -> f64 {
    let r2 = x_bohr * x_bohr + y_bohr * y_bohr + z_bohr * z_bohr;
    let angular = 3.0 * z_bohr * z_bohr - r2;
    (-2.0 * r2.sqrt() / 3.0).exp() * angular * angular
}

/// The largest value of [`density`]: on the z axis it is 4 r⁴ e^(−2r/3), maximal at r = 6.
pub fn max_density() -> f64 {
    4.0 * 6f64.powi(4) * (-4f64).exp()
}

/// The stored u8 for a density (see the module docs for the log scale).
pub fn encode(density: f64) -> u8 {
    if density <= 0.0 {
        return 0;
    }
    let scaled = 255.0 * (1.0 + (density / max_density()).log10() / DECADES);
    scaled.round().clamp(0.0, 255.0) as u8
}

/// The voxels of an `n`³ grid (x fastest).
pub fn voxels(n: usize, progress: &Progress) -> Result<Vec<u8>, Cancelled> {
    let bohr = |i: usize| unit_coordinate(i, n) * HALF_EXTENT_BOHR;
    fill_slices(n, progress, |z, out| {
        let z_bohr = bohr(z);
        for (y, row) in out.chunks_exact_mut(n).enumerate() {
            let y_bohr = bohr(y);
            for (x, voxel) in row.iter_mut().enumerate() {
                *voxel = encode(density(bohr(x), y_bohr, z_bohr));
            }
        }
    })
}
