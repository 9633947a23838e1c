//! The local Zarr store: `zarrs`' filesystem store, with every partial read checked against the
//! file's size first.
//!
//! The filesystem store allocates each byte range's buffer before it reads, so a range past the
//! end of the file — a shard index whose size comes from a hostile `chunk_shape`, a suffix of
//! 2³⁶ bytes of a 1 KiB shard — aborts the process on the allocation instead of failing the
//! read. The wrapper refuses such a range in one line naming the key and the file's size (one
//! `stat` per partial read; whole reads pass through unchanged).

use zarrs::filesystem::FilesystemStore;
use zarrs::storage::byte_range::{ByteRange, ByteRangeIterator};
use zarrs::storage::{MaybeBytesIterator, ReadableStorageTraits, StorageError, StoreKey};

/// A filesystem store whose byte ranges never reach past the file they read.
pub struct LocalStore {
    inner: FilesystemStore,
}

impl LocalStore {
    /// The store rooted at the folder `path`.
    pub fn new(path: &str) -> Result<Self, String> {
        FilesystemStore::new(path)
            .map(|inner| Self { inner })
            .map_err(|e| e.to_string())
    }
}

/// Whether `range` lies inside a value of `size` bytes (also the HTTP store's check of what a
/// server sent).
pub(super) fn within(range: &ByteRange, size: u64) -> bool {
    match *range {
        ByteRange::FromStart(start, None) => start <= size,
        ByteRange::FromStart(start, Some(length)) => {
            start.checked_add(length).is_some_and(|end| end <= size)
        }
        ByteRange::Suffix(length) => length <= size,
    }
}

impl ReadableStorageTraits for LocalStore {
    fn get_partial_many<'a>(
        &'a self,
        key: &StoreKey,
        byte_ranges: ByteRangeIterator<'a>,
    ) -> Result<MaybeBytesIterator<'a>, StorageError> {
        let ranges: Vec<ByteRange> = byte_ranges.collect();
        let whole = ranges
            .iter()
            .all(|r| matches!(r, ByteRange::FromStart(0, None)));
        if !whole {
            let Some(size) = self.inner.size_key(key)? else {
                return Ok(None);
            };
            if let Some(bad) = ranges.iter().find(|r| !within(r, size)) {
                return Err(StorageError::Other(format!(
                    "{key}: the byte range {bad} reaches past the end of the file ({size} bytes)"
                )));
            }
        }
        self.inner
            .get_partial_many(key, Box::new(ranges.into_iter()))
    }

    fn size_key(&self, key: &StoreKey) -> Result<Option<u64>, StorageError> {
        self.inner.size_key(key)
    }

    fn supports_get_partial(&self) -> bool {
        self.inner.supports_get_partial()
    }
}
