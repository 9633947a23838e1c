//! The input as the JSON sidecar `side.raw.json` of a 4 × 3 × 2 u16 raw file, read by
//! `voltf_core::io::load` on the raw file.

#![no_main]

/// 24 little-endian u16 voxels.
const RAW: [u8; 48] = {
    let mut raw = [0; 48];
    let mut k = 0;
    while k < 24 {
        raw[2 * k] = (k * 10) as u8;
        k += 1;
    }
    raw
};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    voltf_fuzz::volume("side.raw.json", data, Some(("side.raw", &RAW)), Some("side.raw"));
});
