//! Limits checked before any allocation a file asks for.

use crate::error::Problem;

/// Upper bounds on what a file may ask voltf to allocate.
///
/// Dimensions are checked against these *before* allocating, so a lying header cannot make
/// voltf reserve memory the machine (or the file) cannot back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest accepted voxel count (x · y · z).
    pub max_voxels: u64,
    /// Largest accepted extent along any one axis.
    pub max_dim: u64,
}

impl Default for Limits {
    /// 2³¹ voxels (4 GiB as u16) and 65 536 voxels per axis.
    fn default() -> Self {
        Self {
            max_voxels: 1 << 31,
            max_dim: 1 << 16,
        }
    }
}

impl Limits {
    /// Checks `dims` (as written in a file) and returns the voxel count.
    pub fn check_dims(&self, dims: &[u64]) -> Result<u64, Problem> {
        let refuse = |reason: String| Problem::Dimensions {
            dims: dims.to_vec(),
            reason,
        };
        if dims.len() != 3 {
            return Err(refuse(format!("expected 3 axes, found {}", dims.len())));
        }
        let mut count: u64 = 1;
        for &d in dims {
            if d == 0 {
                return Err(refuse("an axis has zero length".to_owned()));
            }
            if d > self.max_dim {
                return Err(refuse(format!(
                    "an axis exceeds the limit of {} voxels",
                    self.max_dim
                )));
            }
            count = count
                .checked_mul(d)
                .ok_or_else(|| refuse("the voxel count overflows 64 bits".to_owned()))?;
        }
        if count > self.max_voxels {
            return Err(refuse(format!(
                "{count} voxels exceed the limit of {} voxels",
                self.max_voxels
            )));
        }
        Ok(count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_and_refuses() {
        let limits = Limits::default();
        assert_eq!(limits.check_dims(&[2, 3, 4]).unwrap(), 24);
        assert!(limits.check_dims(&[0, 3, 4]).is_err());
        assert!(limits.check_dims(&[2, 3]).is_err());
        assert!(limits.check_dims(&[65_536, 65_536, 65_536]).is_err());
        let overflow = Limits {
            max_voxels: u64::MAX,
            max_dim: u64::MAX,
        };
        let err = overflow.check_dims(&[u64::MAX, 2, 1]).unwrap_err();
        assert!(err.to_string().contains("overflows"), "{err}");
    }
}
