//! The input as `data.nrrd`, read by `voltf_core::io::load`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| voltf_fuzz::volume("data.nrrd", data, None, None));
