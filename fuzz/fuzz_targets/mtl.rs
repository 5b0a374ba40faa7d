//! Any bytes as the MTL library of a fixed OBJ, loaded and built (gloss_fuzz::mtl).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::mtl(data));
