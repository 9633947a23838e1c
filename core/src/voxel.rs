//! Voxel storage types: a volume keeps the type its file stored (u8, u16, i16 or f32).

/// The stored type of a volume's voxels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VoxelType {
    /// Unsigned 8-bit integer.
    U8,
    /// Unsigned 16-bit integer.
    U16,
    /// Signed 16-bit integer (CT Hounsfield units, most DICOM).
    I16,
    /// 32-bit float (simulations; also integer files whose values need a rescale).
    F32,
}

impl VoxelType {
    /// The short name used by the CLI (`u8`, `u16`, `i16`, `f32`).
    pub fn name(self) -> &'static str {
        match self {
            Self::U8 => "u8",
            Self::U16 => "u16",
            Self::I16 => "i16",
            Self::F32 => "f32",
        }
    }

    /// Parses a CLI name (`u8`, `u16`, `i16`, `f32`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "u8" => Some(Self::U8),
            "u16" => Some(Self::U16),
            "i16" => Some(Self::I16),
            "f32" => Some(Self::F32),
            _ => None,
        }
    }

    /// Bytes per voxel.
    pub fn size_bytes(self) -> usize {
        match self {
            Self::U8 => 1,
            Self::U16 | Self::I16 => 2,
            Self::F32 => 4,
        }
    }
}

impl std::fmt::Display for VoxelType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A scalar type a volume can store. Implemented for `u8`, `u16`, `i16` and `f32`.
pub trait Voxel: Copy + Send + Sync + bytemuck::Pod + PartialOrd + 'static {
    /// The matching [`VoxelType`].
    const TYPE: VoxelType;
    /// The value as f64 (exact for every implementing type).
    fn to_f64(self) -> f64;
    /// The value as f32 (exact for every implementing type).
    fn to_f32(self) -> f32;
    /// Whether the value is finite (always true for integers).
    fn is_finite(self) -> bool;
    /// The smallest and largest finite value of `values` (`None` when none is finite) and how
    /// many are not finite, compared in the stored type (a loop that vectorizes).
    fn finite_extremes(values: &[Self]) -> (Option<[Self; 2]>, u64);
}

macro_rules! impl_int_voxel {
    ($t:ty, $v:ident) => {
        impl Voxel for $t {
            const TYPE: VoxelType = VoxelType::$v;
            #[inline]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
            #[inline]
            fn to_f32(self) -> f32 {
                f32::from(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                true
            }
            #[inline]
            fn finite_extremes(values: &[Self]) -> (Option<[Self; 2]>, u64) {
                let (lo, hi) = values.iter().fold((<$t>::MAX, <$t>::MIN), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
                ((!values.is_empty()).then_some([lo, hi]), 0)
            }
        }
    };
}
impl_int_voxel!(u8, U8);
impl_int_voxel!(u16, U16);
impl_int_voxel!(i16, I16);

impl Voxel for f32 {
    const TYPE: VoxelType = VoxelType::F32;
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    #[expect(
        clippy::needless_bitwise_bool,
        reason = "branch-free `&` so the loop vectorizes"
    )]
    fn finite_extremes(values: &[Self]) -> (Option<[Self; 2]>, u64) {
        let (mut lo, mut hi, mut bad) = (f32::INFINITY, f32::NEG_INFINITY, 0u64);
        for &v in values {
            let finite = v.is_finite();
            lo = if finite & (v < lo) { v } else { lo };
            hi = if finite & (v > hi) { v } else { hi };
            bad += u64::from(!finite);
        }
        ((lo <= hi).then_some([lo, hi]), bad)
    }
}

/// Voxel values in their stored type, x fastest, then y, then z.
#[derive(Clone, Debug, PartialEq)]
pub enum VoxelData {
    /// Unsigned 8-bit voxels.
    U8(Vec<u8>),
    /// Unsigned 16-bit voxels.
    U16(Vec<u16>),
    /// Signed 16-bit voxels.
    I16(Vec<i16>),
    /// 32-bit float voxels.
    F32(Vec<f32>),
}

/// Runs `$body` with `$v` bound to the typed slice inside a [`VoxelData`] (or `&VoxelData`),
/// so one generic function serves all four voxel types.
#[macro_export]
macro_rules! with_voxels {
    ($data:expr, $v:ident => $body:expr) => {
        match $data {
            $crate::voxel::VoxelData::U8($v) => $body,
            $crate::voxel::VoxelData::U16($v) => $body,
            $crate::voxel::VoxelData::I16($v) => $body,
            $crate::voxel::VoxelData::F32($v) => $body,
        }
    };
}

impl VoxelData {
    /// The stored type.
    pub fn voxel_type(&self) -> VoxelType {
        match self {
            Self::U8(_) => VoxelType::U8,
            Self::U16(_) => VoxelType::U16,
            Self::I16(_) => VoxelType::I16,
            Self::F32(_) => VoxelType::F32,
        }
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        with_voxels!(self, v => v.len())
    }

    /// Whether there are no voxels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value at linear index `i` as f64.
    pub fn value_f64(&self, i: usize) -> f64 {
        with_voxels!(self, v => v[i].to_f64())
    }

    /// The raw bytes in native endianness.
    pub fn as_bytes(&self) -> &[u8] {
        with_voxels!(self, v => bytemuck::cast_slice(v.as_slice()))
    }

    /// A zero-filled buffer of `len` voxels of type `ty`.
    pub fn zeroed(ty: VoxelType, len: usize) -> Self {
        match ty {
            VoxelType::U8 => Self::U8(vec![0; len]),
            VoxelType::U16 => Self::U16(vec![0; len]),
            VoxelType::I16 => Self::I16(vec![0; len]),
            VoxelType::F32 => Self::F32(vec![0.0; len]),
        }
    }

    /// The buffer as mutable native-endian bytes (to read a file straight into it).
    pub fn as_bytes_mut(&mut self) -> &mut [u8] {
        with_voxels!(self, v => bytemuck::cast_slice_mut(v.as_mut_slice()))
    }
}
