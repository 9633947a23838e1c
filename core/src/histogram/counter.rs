//! Per-thread counting tables: interleaved u32 sub-tables that spill into u64 before they
//! could overflow.
//!
//! A histogram scatter `table[key] += 1` is a load-add-store; when neighbouring voxels share
//! a key (constant regions, which real volumes are full of) each increment waits for the
//! previous store. Spreading consecutive voxels over `WAYS` copies of the table breaks that
//! chain into independent ones; the copies are summed once at the end.

/// `WAYS` interleaved u32 copies of a `bins`-entry table, plus the u64 totals they spill into.
#[derive(Debug)]
pub(crate) struct Counter<const WAYS: usize> {
    bins: usize,
    /// `WAYS` tables of `bins` entries, one after the other.
    ways: Vec<u32>,
    /// Counts already moved out of `ways` (allocated at the first spill).
    spilled: Vec<u64>,
    /// Increments since the last spill: while this stays ≤ `u32::MAX` no entry can overflow.
    pending: u64,
}

impl<const WAYS: usize> Counter<WAYS> {
    /// An all-zero counter for `bins` keys.
    pub(crate) fn new(bins: usize) -> Self {
        Self {
            bins,
            ways: vec![0; WAYS * bins],
            spilled: Vec::new(),
            pending: 0,
        }
    }

    /// The `WAYS` tables, to count up to `increments` more keys into (spilling first if that
    /// many could overflow an entry).
    #[inline]
    pub(crate) fn tables(&mut self, increments: usize) -> [&mut [u32]; WAYS] {
        let increments = increments as u64;
        if self.pending + increments > u64::from(u32::MAX) {
            self.spill();
        }
        assert!(
            u32::try_from(increments).is_ok(),
            "count at most u32::MAX keys at once"
        );
        self.pending += increments;
        let mut rest = self.ways.as_mut_slice();
        std::array::from_fn(|_| {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(self.bins);
            rest = tail;
            head
        })
    }

    fn spill(&mut self) {
        if self.spilled.is_empty() {
            self.spilled = vec![0; self.bins];
        }
        for way in self.ways.chunks_exact_mut(self.bins) {
            for (total, count) in self.spilled.iter_mut().zip(way.iter_mut()) {
                *total += u64::from(std::mem::take(count));
            }
        }
        self.pending = 0;
    }

    /// The summed counts.
    pub(crate) fn finish(mut self) -> Vec<u64> {
        self.spill();
        self.spilled
    }
}

/// Adds `b` into `a` entry by entry (the reduce step of a parallel count).
pub(crate) fn add_counts(mut a: Vec<u64>, b: Vec<u64>) -> Vec<u64> {
    if a.is_empty() {
        return b;
    }
    for (x, y) in a.iter_mut().zip(&b) {
        *x += y;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spills_without_losing_counts() {
        let mut c = Counter::<2>::new(3);
        let [a, b] = c.tables(3);
        a[0] += 2;
        b[0] += 1;
        c.pending = u64::from(u32::MAX) - 1;
        let [a, _] = c.tables(5);
        a[2] += 5;
        assert_eq!(c.finish(), [3, 0, 5]);
        assert_eq!(add_counts(vec![1, 2], vec![3, 4]), [4, 6]);
        assert_eq!(add_counts(Vec::new(), vec![3, 4]), [3, 4]);
    }
}
