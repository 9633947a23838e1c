//! A preset file: the first byte picks the format (0 native, 1 ParaView, 2 Slicer XML,
//! 3 Slicer .vp.json, 4 Voreen, 5 Inviwo, 6 Tuvok; others: detected from the file), read by
//! `voltf_core::preset::files::read_file`.

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| voltf_fuzz::preset(data));
