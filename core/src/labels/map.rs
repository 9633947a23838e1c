//! [`LabelMap`]: the labels of a segmentation on the grid of the volume it segments.

use crate::Volume;
use crate::orientation::Orientation;
use crate::voxel::VoxelData;

/// The largest label a map may hold (labels are stored as 16-bit integers on the GPU, and a
/// table of 65 536 entries is the most a segmentation needs).
pub const MAX_LABEL: u32 = 65_535;

/// Why a volume is not a label map, or does not fit the volume it should segment.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LabelError {
    /// A voxel is not a whole number from 0 to [`MAX_LABEL`].
    #[error("voxel ({x}, {y}, {z}) is {value}: labels are whole numbers from 0 to {MAX_LABEL}")]
    NotALabel {
        /// The voxel.
        x: usize,
        /// See `x`.
        y: usize,
        /// See `x`.
        z: usize,
        /// Its value.
        value: f64,
    },
    /// The label map and the volume share no placement: different grids and no way to put one
    /// on the other.
    #[error(
        "the label map's grid ({label_dims:?} voxels of {label_spacing:?}) is not the volume's \
         ({dims:?} of {spacing:?}), and one of them has no position in a patient frame to \
         resample it by"
    )]
    Grid {
        /// The label map's dimensions.
        label_dims: [usize; 3],
        /// Its spacing.
        label_spacing: [f64; 3],
        /// The volume's dimensions.
        dims: [usize; 3],
        /// Its spacing.
        spacing: [f64; 3],
    },
    /// A placement's axes are not perpendicular unit vectors (a sheared, gantry-tilted grid):
    /// nearest-neighbour resampling through it is not supported.
    #[error(
        "the label map's or the volume's axes are not perpendicular (a sheared grid); resample \
         the label map onto the volume's grid first"
    )]
    Sheared,
    /// Resampled onto the volume's grid, the label map covers none of it.
    #[error("the label map lies outside the volume: resampled onto its grid it labels no voxel")]
    Outside,
}

/// A segmentation on one grid: one label per voxel (x fastest), 0 the background.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelMap {
    dims: [usize; 3],
    labels: Vec<u16>,
    /// The labels besides 0 that `labels` holds, ascending (counted once, when made).
    present: Vec<u16>,
}

impl LabelMap {
    /// The labels of `volume`: every voxel must be a whole number from 0 to [`MAX_LABEL`]
    /// (integer voxel types, or floats holding integers, as many NIfTI segmentations do).
    pub fn from_volume(volume: &Volume) -> Result<Self, LabelError> {
        let dims = volume.dims();
        let bad = |i: usize, value: f64| {
            let (nx, ny) = (dims[0], dims[1]);
            LabelError::NotALabel {
                x: i % nx,
                y: (i / nx) % ny,
                z: i / (nx * ny),
                value,
            }
        };
        let labels: Vec<u16> = match volume.data() {
            VoxelData::U8(v) => v.iter().map(|&x| u16::from(x)).collect(),
            VoxelData::U16(v) => v.clone(),
            VoxelData::I16(v) => v
                .iter()
                .enumerate()
                .map(|(i, &x)| u16::try_from(x).map_err(|_| bad(i, f64::from(x))))
                .collect::<Result<_, _>>()?,
            VoxelData::F32(v) => v
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    let whole = x.is_finite() && x.fract() == 0.0 && (0.0..=65_535.0).contains(&x);
                    if whole {
                        Ok(x as u16)
                    } else {
                        Err(bad(i, f64::from(x)))
                    }
                })
                .collect::<Result<_, _>>()?,
        };
        Ok(Self::new(dims, labels))
    }

    /// A map of `labels` on `dims`, its present labels counted.
    fn new(dims: [usize; 3], labels: Vec<u16>) -> Self {
        let mut seen = vec![false; MAX_LABEL as usize + 1];
        for &l in &labels {
            seen[usize::from(l)] = true;
        }
        let present = (1..=MAX_LABEL as usize)
            .filter(|&l| seen[l])
            .map(|l| l as u16)
            .collect();
        Self {
            dims,
            labels,
            present,
        }
    }

    /// `labels` put on `volume`'s grid: as they are when the grids match (same dimensions and
    /// spacing, and the same placement when both have a patient frame; `true`: no
    /// resampling), else resampled by nearest neighbour through both volumes' placements in the
    /// patient frame (`false`; a flipped or coarser map lands where it belongs). An error when
    /// the grids differ and either has no patient frame, or when no voxel of `volume` falls
    /// inside the label map.
    pub fn on_grid_of(labels: &Volume, volume: &Volume) -> Result<(Self, bool), LabelError> {
        let map = Self::from_volume(labels)?;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        let same_spacing = labels
            .spacing()
            .iter()
            .zip(volume.spacing())
            .all(|(&a, b)| close(a, b));
        let frames = (
            labels.orientation().and_then(Orientation::in_ras),
            volume.orientation().and_then(Orientation::in_ras),
        );
        let same_grid = labels.dims() == volume.dims() && same_spacing;
        let (from, to) = match frames {
            (Some(from), Some(to)) => {
                let same_place = (0..3).all(|r| {
                    close(from.origin[r], to.origin[r])
                        && (0..3).all(|a| close(from.directions[a][r], to.directions[a][r]))
                });
                if same_grid && same_place {
                    return Ok((map, true));
                }
                if !(orthonormal(&from) && orthonormal(&to)) {
                    return Err(LabelError::Sheared);
                }
                (from, to)
            }
            // Without a frame on both sides the voxels can only be taken as they are.
            _ if labels.dims() == volume.dims() => return Ok((map, true)),
            _ => {
                return Err(LabelError::Grid {
                    label_dims: labels.dims(),
                    label_spacing: labels.spacing(),
                    dims: volume.dims(),
                    spacing: volume.spacing(),
                });
            }
        };
        let resampled = map.resampled(
            &from,
            labels.spacing(),
            &to,
            volume.dims(),
            volume.spacing(),
        );
        if resampled.labels.iter().all(|&l| l == 0) && map.labels.iter().any(|&l| l != 0) {
            return Err(LabelError::Outside);
        }
        Ok((resampled, false))
    }

    /// Nearest-neighbour resampling onto a grid of `dims` × `spacing` placed by `to` (RAS),
    /// from this map placed by `from` with `spacing_from`; voxels outside the map are 0.
    fn resampled(
        &self,
        from: &Orientation,
        spacing_from: [f64; 3],
        to: &Orientation,
        dims: [usize; 3],
        spacing: [f64; 3],
    ) -> Self {
        let world = |o: &Orientation, s: [f64; 3], idx: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|r| {
                o.origin[r]
                    + (0..3)
                        .map(|a| o.directions[a][r] * s[a] * idx[a])
                        .sum::<f64>()
            })
        };
        // The label map's voxel index of a world point: its directions are orthonormal.
        let index_in_map = |p: [f64; 3]| -> [f64; 3] {
            let d: [f64; 3] = std::array::from_fn(|r| p[r] - from.origin[r]);
            std::array::from_fn(|a| {
                (0..3).map(|r| from.directions[a][r] * d[r]).sum::<f64>() / spacing_from[a]
            })
        };
        let [nx, ny, nz] = dims;
        let mut labels = vec![0u16; nx * ny * nz];
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let p = world(to, spacing, [x as f64, y as f64, z as f64]);
                    let q = index_in_map(p).map(f64::round);
                    if q.iter()
                        .zip(self.dims)
                        .all(|(&c, n)| c >= 0.0 && c < n as f64)
                    {
                        let [i, j, k] = q.map(|c| c as usize);
                        labels[(z * ny + y) * nx + x] =
                            self.labels[(k * self.dims[1] + j) * self.dims[0] + i];
                    }
                }
            }
        }
        Self::new(dims, labels)
    }

    /// The dimensions, voxels.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The labels, x fastest.
    pub fn labels(&self) -> &[u16] {
        &self.labels
    }

    /// The label of voxel (x, y, z).
    pub fn label(&self, x: usize, y: usize, z: usize) -> u16 {
        self.labels[(z * self.dims[1] + y) * self.dims[0] + x]
    }

    /// The label a point at voxel coordinates `voxel` (centres at integers) shows: its
    /// nearest voxel's, or where that is 0 (the point lies just outside a surface, between
    /// voxels) the label most voxels of the 3 × 3 × 3 block around it hold (the smaller on a
    /// tie); `None` outside the map or with only 0 around.
    pub fn label_near(&self, voxel: [f64; 3]) -> Option<u16> {
        let inside = |c: f64, n: usize| c.is_finite() && c > -0.5 && c < n as f64 - 0.5;
        if !voxel.iter().zip(self.dims).all(|(&c, n)| inside(c, n)) {
            return None;
        }
        let [x, y, z] = voxel.map(|c| c.round() as usize);
        let here = self.label(x, y, z);
        if here != 0 {
            return Some(here);
        }
        let mut counts: Vec<(u16, usize)> = Vec::new();
        let around = |c: usize, n: usize| c.saturating_sub(1)..=(c + 1).min(n - 1);
        for k in around(z, self.dims[2]) {
            for j in around(y, self.dims[1]) {
                for i in around(x, self.dims[0]) {
                    let l = self.label(i, j, k);
                    if l == 0 {
                        continue;
                    }
                    match counts.iter_mut().find(|(m, _)| *m == l) {
                        Some((_, n)) => *n += 1,
                        None => counts.push((l, 1)),
                    }
                }
            }
        }
        counts
            .into_iter()
            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
            .map(|(l, _)| l)
    }

    /// The labels the map holds besides 0, ascending, each once.
    pub fn present(&self) -> &[u16] {
        &self.present
    }
}

/// Whether `o`'s axes are perpendicular unit vectors (within 10⁻³, as DICOM's rounded
/// orientation text allows).
fn orthonormal(o: &Orientation) -> bool {
    let d = &o.directions;
    (0..3).all(|a| {
        (0..3).all(|b| {
            let dot: f64 = (0..3).map(|r| d[a][r] * d[b][r]).sum();
            let want = if a == b { 1.0 } else { 0.0 };
            (dot - want).abs() <= 1e-3
        })
    })
}
