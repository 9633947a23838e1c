//! The input as `data.dcm`, read by `voltf_core::io::load`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| voltf_fuzz::volume("data.dcm", data, None, None));
