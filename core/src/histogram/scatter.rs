//! The 2D histogram's scatter: where a voxel's (value bin, gradient bin) cell lives in the
//! per-thread tables, and the loop that counts a row into them.
//!
//! In the common case — both axes at most [`SMALL_SIDE`] bins and at least a quarter of
//! 256 × 256 cells, as the 256 × 256 every view and command uses — cell (v, g) is keyed `g · 256 + v` in tables of 65 536 entries and the
//! value bin of an integer key is a byte: every index is a `u16`, so the scatter indexes
//! fixed-size arrays and needs no bounds check, and the key table is 64 KiB instead of
//! 256 KiB. The counts are moved to `g · N + v` once, at the end. Other grids key cells
//! `g · N + v` directly (a small grid in 65 536-entry tables would multiply the memory a
//! streamed pass documents for its tables).

use super::keys::IntegerKey;

/// Bins per axis up to which cells take 16-bit keys.
pub(super) const SMALL_SIDE: usize = 256;

/// Entries of a table with 16-bit keys.
const SMALL_CELLS: usize = SMALL_SIDE * SMALL_SIDE;

/// How a plan's cells are keyed, with the value bin of every integer key.
pub(super) enum CellKeys {
    /// Both axes ≤ [`SMALL_SIDE`], at least a quarter of its square: key `g << 8 | v`, value
    /// bins as bytes.
    Small {
        /// Value bin per integer key (all 65 536; an 8-bit type uses the first 256).
        value_bin: Box<[u8; SMALL_CELLS]>,
        value_bins: usize,
        gradient_bins: usize,
    },
    /// Key `g · value_bins + v`.
    General {
        value_bin: Vec<u32>,
        value_bins: usize,
        gradient_bins: usize,
    },
}

impl CellKeys {
    /// The keys for `value_bins × gradient_bins` cells, `value_bin[key]` the value bin of each
    /// integer key (as `two_d::value_lut` gives them).
    pub(super) fn new(value_bin: Vec<u32>, value_bins: usize, gradient_bins: usize) -> Self {
        let small = value_bins <= SMALL_SIDE
            && gradient_bins <= SMALL_SIDE
            && 4 * value_bins * gradient_bins >= SMALL_CELLS;
        if small {
            let mut bytes = vec![0u8; SMALL_CELLS];
            for (b, &v) in bytes.iter_mut().zip(&value_bin) {
                *b = u8::try_from(v).expect("a value bin below 256");
            }
            Self::Small {
                value_bin: bytes.into_boxed_slice().try_into().expect("65 536 entries"),
                value_bins,
                gradient_bins,
            }
        } else {
            Self::General {
                value_bin,
                value_bins,
                gradient_bins,
            }
        }
    }

    /// Entries of one counting table.
    pub(super) fn table_len(&self) -> usize {
        match self {
            Self::Small { .. } => SMALL_CELLS,
            Self::General {
                value_bins,
                gradient_bins,
                ..
            } => value_bins * gradient_bins,
        }
    }

    /// Counts a row: voxel x into cell (its value bin, gradient bin `codes[x]`), voxel x in
    /// table x mod 4 (see `counter`). Every code is below the gradient bins.
    #[inline]
    pub(super) fn count_row<T: IntegerKey>(
        &self,
        tables: [&mut [u32]; 4],
        codes: &[u32],
        row: &[T],
    ) {
        match self {
            Self::Small { value_bin, .. } => count_small(tables, value_bin, codes, row),
            Self::General {
                value_bin,
                value_bins,
                ..
            } => count_general(tables, value_bin, *value_bins, codes, row),
        }
    }

    /// Counts keyed as these keys key them, as `g · value_bins + v` (row g: gradient bin g).
    pub(super) fn unpack(&self, counts: Vec<u64>) -> Vec<u64> {
        match self {
            Self::General { .. } => counts,
            Self::Small {
                value_bins,
                gradient_bins,
                ..
            } => {
                if counts.is_empty() {
                    return counts;
                }
                let (n, m) = (*value_bins, *gradient_bins);
                let mut cells = Vec::with_capacity(n * m);
                for g in 0..m {
                    cells.extend_from_slice(&counts[g * SMALL_SIDE..][..n]);
                }
                cells
            }
        }
    }
}

/// The 16-bit key of value bin `v` and gradient bin `g` (both below 256: the sure-bin kernel
/// and the exact fallback give codes below the gradient bins, at most 256 here, so the
/// truncation to 16 bits never drops a bit).
#[inline]
fn small_key(g: u32, v: u8) -> usize {
    debug_assert!(g < SMALL_SIDE as u32, "gradient bin {g}");
    usize::from(((g as u16) << 8) | u16::from(v))
}

/// [`CellKeys::count_row`] with 16-bit keys: fixed-size tables, no bounds checks.
fn count_small<T: IntegerKey>(
    tables: [&mut [u32]; 4],
    value_bin: &[u8; SMALL_CELLS],
    codes: &[u32],
    row: &[T],
) {
    let [a, b, c, d] = tables
        .map(|t| -> &mut [u32; SMALL_CELLS] { t.try_into().expect("tables of 65 536 entries") });
    let bin = |v: T| value_bin[usize::from(v.key16())];
    let quads = codes.chunks_exact(4).zip(row.chunks_exact(4));
    for (g, v) in quads {
        a[small_key(g[0], bin(v[0]))] += 1;
        b[small_key(g[1], bin(v[1]))] += 1;
        c[small_key(g[2], bin(v[2]))] += 1;
        d[small_key(g[3], bin(v[3]))] += 1;
    }
    let done = row.len() / 4 * 4;
    for (&g, &v) in codes[done..].iter().zip(&row[done..]) {
        a[small_key(g, bin(v))] += 1;
    }
}

/// [`CellKeys::count_row`] with keys `g · n + v`.
fn count_general<T: IntegerKey>(
    tables: [&mut [u32]; 4],
    value_bin: &[u32],
    n: usize,
    codes: &[u32],
    row: &[T],
) {
    let [a, b, c, d] = tables;
    let quads = codes.chunks_exact(4).zip(row.chunks_exact(4));
    for (g, v) in quads {
        a[g[0] as usize * n + value_bin[v[0].key()] as usize] += 1;
        b[g[1] as usize * n + value_bin[v[1].key()] as usize] += 1;
        c[g[2] as usize * n + value_bin[v[2].key()] as usize] += 1;
        d[g[3] as usize * n + value_bin[v[3].key()] as usize] += 1;
    }
    let done = row.len() / 4 * 4;
    for (&g, &v) in codes[done..].iter().zip(&row[done..]) {
        a[g as usize * n + value_bin[v.key()] as usize] += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::histogram::counter::Counter;

    /// Both keyings give the same counts as a direct count, for a grid each way.
    #[test]
    fn small_and_general_keys_count_alike() {
        let row: Vec<u16> = (0..37u16).map(|i| i.wrapping_mul(7919) % 300).collect();
        for (n, m) in [(256, 256), (200, 90), (5, 3), (300, 2)] {
            let value_bin: Vec<u32> = (0..65_536u32).map(|k| k % n as u32).collect();
            let codes: Vec<u32> = (0..row.len() as u32).map(|x| (x * 7) % m as u32).collect();
            let keys = CellKeys::new(value_bin.clone(), n, m);
            assert_eq!(
                matches!(keys, CellKeys::Small { .. }),
                n <= 256 && m <= 256 && n * m >= 16_384
            );
            let mut counter = Counter::<4>::new(keys.table_len());
            keys.count_row(counter.tables(row.len()), &codes, &row);
            let got = keys.unpack(counter.finish());
            let mut want = vec![0u64; n * m];
            for (&g, &v) in codes.iter().zip(&row) {
                want[g as usize * n + value_bin[usize::from(v)] as usize] += 1;
            }
            assert_eq!(got, want, "{n} × {m}");
        }
    }
}
