//! `sample:marschner-lobb`: the Marschner–Lobb test signal, as f32 in [0, 1].
//!
//! ρ(x, y, z) = (1 − sin(πz/2) + α (1 + ρᵣ(√(x² + y²)))) / (2 (1 + α)), with
//! ρᵣ(r) = cos(2π `f_M` cos(πr/2)), `f_M` = 6 and α = 1/4 (Marschner & Lobb 1994), sampled on
//! [−1, 1]³ with both ends included and a spacing of 1 per voxel. The signal lies in [0, 1]
//! and is stored as f32 so that reconstruction filters are judged on the signal, not on
//! quantization. Its iso-surface ρ = ½ shows each filter's aliasing.

use std::f64::consts::PI;

use super::grid::{fill_slices, unit_coordinate};
use crate::{Cancelled, Progress};

/// Voxel spacing (isotropic, 1 per voxel).
pub const SPACING: [f64; 3] = [1.0; 3];

/// The frequency of the radial ripples.
pub const F_M: f64 = 6.0;

/// The weight of the radial ripples against the vertical sine.
pub const ALPHA: f64 = 0.25;

/// The signal at a point of [−1, 1]³.
pub fn signal(x: f64, y: f64, z: f64) -> f64 {
    let r = (x * x + y * y).sqrt();
    let radial = (2.0 * PI * F_M * (PI * r / 2.0).cos()).cos();
    (1.0 - (PI * z / 2.0).sin() + ALPHA * (1.0 + radial)) / (2.0 * (1.0 + ALPHA))
}

/// The voxels of an `n`³ grid (x fastest).
pub fn voxels(n: usize, progress: &Progress) -> Result<Vec<f32>, Cancelled> {
    fill_slices(n, progress, |z, out| {
        let zc = unit_coordinate(z, n);
        for (y, row) in out.chunks_exact_mut(n).enumerate() {
            let yc = unit_coordinate(y, n);
            for (x, voxel) in row.iter_mut().enumerate() {
                *voxel = signal(unit_coordinate(x, n), yc, zc) as f32;
            }
        }
    })
}
