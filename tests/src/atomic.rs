//! The two file versions the atomicity test saves in turn (`save-loop`) and recognizes.

/// Two different 1 MiB contents, each with a recognizable header and body, so a torn or
/// half-written file matches neither.
pub fn versions() -> [Vec<u8>; 2] {
    [b'A', b'B'].map(|tag| {
        let mut v = vec![tag; 1 << 20];
        v[..8].copy_from_slice(&[b'v', b'e', b'r', b's', b'i', b'o', b'n', tag]);
        v
    })
}
