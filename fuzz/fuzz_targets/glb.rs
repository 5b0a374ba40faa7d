//! Any bytes as a GLB file (gloss_fuzz::glb).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::glb(data));
