//! The input as `data.nii.gz`, read by `voltf_core::io::load`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| voltf_fuzz::volume("data.nii.gz", data, None, None));
