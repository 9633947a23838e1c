//! Integer voxel types keyed for table lookups: a key per value, ascending with the values.

use crate::voxel::Voxel;

/// An integer voxel type, its values keyed for table lookups (keys ascending with values).
pub(super) trait IntegerKey: Voxel {
    /// Distinct keys.
    const KEYS: usize;
    /// The voxel's key as 16 bits (every key fits).
    fn key16(self) -> u16;
    /// The value of a key.
    fn key_value(key: usize) -> f64;

    /// The voxel's key, as an index.
    #[inline]
    fn key(self) -> usize {
        usize::from(self.key16())
    }
}

impl IntegerKey for u8 {
    const KEYS: usize = 256;
    #[inline]
    fn key16(self) -> u16 {
        u16::from(self)
    }
    fn key_value(key: usize) -> f64 {
        key as f64
    }
}

impl IntegerKey for u16 {
    const KEYS: usize = 65_536;
    #[inline]
    fn key16(self) -> u16 {
        self
    }
    fn key_value(key: usize) -> f64 {
        key as f64
    }
}

impl IntegerKey for i16 {
    const KEYS: usize = 65_536;
    #[inline]
    fn key16(self) -> u16 {
        self.cast_unsigned() ^ 0x8000
    }
    fn key_value(key: usize) -> f64 {
        key as f64 - 32_768.0
    }
}
